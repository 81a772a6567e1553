#pragma once
// The matrix M of the audio path (paper Sec. 3.2): for each of the 39 CMU phones and silence, the
// FACS unit coefficients of its mouth shape, plus a 47th channel for FaceState::tongue_out.
// Data, not code: assets/phoneme_map/phone_to_units.json (format in docs/animation.md).
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "persona/core/blendshapes.h"
#include "persona/core/error.h"
#include "persona/tracker/phones.h"

namespace persona::animation {

// Rows of M: the 46 units in Unit order, then tongue_out.
inline constexpr std::size_t kNumChannels = kNumUnits + 1;
inline constexpr std::size_t kTongueChannel = kNumUnits;
// Columns of M: the 39 phones in kPhoneNames order, then silence (kSilence).
inline constexpr std::size_t kNumPhoneColumns = kNumPhones + 1;

using ChannelVector = Eigen::Matrix<double, static_cast<int>(kNumChannels), 1>;

struct PhonemeMap {
  // M(c, j): channel c for phone j, each in [0, 1]. The silence column is the rest pose.
  Eigen::Matrix<double, static_cast<int>(kNumChannels), static_cast<int>(kNumPhoneColumns)> M =
      decltype(M)::Zero();
  // What each column encodes, in words (from the data file).
  std::array<std::string, kNumPhoneColumns> articulation{};

  ChannelVector column(std::size_t phone) const { return M.col(static_cast<Eigen::Index>(phone)); }
  double at(std::size_t phone, Unit u) const {
    return M(static_cast<Eigen::Index>(u), static_cast<Eigen::Index>(phone));
  }
  double tongue(std::size_t phone) const {
    return M(static_cast<Eigen::Index>(kTongueChannel), static_cast<Eigen::Index>(phone));
  }
};

// Phone name -> column: CMU phones in any case, stress digits ignored; "SIL", "sil", "pau", "sp" and
// "" are silence. A local look-up over kPhoneNames (persona_speech owns persona::phone_index).
std::optional<std::size_t> phone_column(std::string_view phone);

// Parses the JSON text of a phone-to-units table. Every one of the 39 phones must appear exactly once
// with an "articulation" text; SIL may be omitted (rest). Unknown phones or units, values outside
// [0, 1] and duplicates are errors (ErrorCode::invalid_data, `where` = source).
Result<PhonemeMap> parse_phoneme_map(std::string_view json_text, std::string_view source = "phoneme map");
Result<PhonemeMap> load_phoneme_map(const std::string& path);

}  // namespace persona::animation

// The phone-to-unit matrix M on the reference head: each phone's column, applied at full weight to
// the face model's units (the exact sums of the avatar's ARKit targets), must give the articulation
// its row documents, measured in millimetres at the iBUG lip landmarks.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include <glm/glm.hpp>

#include "persona/assets/face_model.h"
#include "persona/tracker/phoneme_map.h"

namespace persona {
namespace {

using animation::PhonemeMap;

// iBUG 68 (0-based): outer mouth corners, outer lip middles, inner lip middles.
constexpr int kCornerR = 48, kCornerL = 54, kUpperOuter = 51, kLowerOuter = 57, kUpperInner = 62, kLowerInner = 66;

struct Mouth {
  double gap_mm;         // inner lip opening, upper minus lower inner middle, along y
  double width_mm;       // corner to corner
  double protrusion_mm;  // forward (z) travel of the upper lip's outer middle against the rest pose
  double lower_back_mm;  // backward (-z) travel of the lower lip's inner middle against the rest pose
  double max_move_mm;    // largest landmark travel against the rest pose
};

const FaceModel& model() {
  static const FaceModel m = load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin").value();
  return m;
}
const PhonemeMap& phone_map() {
  static const PhonemeMap m =
      animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  return m;
}

Mouth mouth(std::size_t column) {
  const FaceModel& f = model();
  Eigen::VectorXf beta(static_cast<Eigen::Index>(kNumUnits));
  for (std::size_t u = 0; u < kNumUnits; ++u)
    beta[static_cast<Eigen::Index>(u)] = static_cast<float>(phone_map().at(column, static_cast<Unit>(u)));
  const Eigen::VectorXf alpha = Eigen::VectorXf::Zero(f.identity.cols());
  const Eigen::VectorXf shape = f.shape(alpha, beta);
  auto at = [&](const Eigen::VectorXf& s, int landmark) {
    const auto v = static_cast<Eigen::Index>(3 * f.landmarks[static_cast<std::size_t>(landmark)]);
    return glm::dvec3(s[v], s[v + 1], s[v + 2]) * 1000.0;  // mm
  };
  Mouth m{};
  m.gap_mm = at(shape, kUpperInner).y - at(shape, kLowerInner).y;
  m.width_mm = glm::length(at(shape, kCornerL) - at(shape, kCornerR));
  // The upper lip: the jaw carries the lower one down and back whatever the lips do.
  m.protrusion_mm = at(shape, kUpperOuter).z - at(f.neutral, kUpperOuter).z;
  m.lower_back_mm = at(f.neutral, kLowerInner).z - at(shape, kLowerInner).z;
  for (int l = 0; l < 68; ++l) m.max_move_mm = std::max(m.max_move_mm, glm::length(at(shape, l) - at(f.neutral, l)));
  return m;
}

Mouth mouth(const char* phone) { return mouth(animation::phone_column(phone).value()); }

TEST(Visemes, TableOfEveryPhone) {
  std::printf("| phone | lip gap mm | mouth width mm | upper lip forward mm | lower lip back mm |\n|---|---|---|---|---|\n");
  for (std::size_t c = 0; c < animation::kNumPhoneColumns; ++c) {
    const Mouth m = mouth(c);
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f |\n", c == kSilence ? "SIL" : std::string(kPhoneNames[c]).c_str(),
                m.gap_mm, m.width_mm, m.protrusion_mm, m.lower_back_mm);
    // Only the pressed closures (P B M) may bring the inner lip edges past each other, by up to 1 mm
    // (hidden inside the closed lips); every other shape keeps them apart.
    const bool pressed = c == animation::phone_column("P") || c == animation::phone_column("B") ||
                         c == animation::phone_column("M");
    EXPECT_GE(m.gap_mm, pressed ? -1.0 : 0.0) << "the lips cross for column " << c;
  }
  EXPECT_LT(mouth(kSilence).max_move_mm, 1e-3) << "silence is the rest pose";
}

TEST(Visemes, BilabialsCloseTheLips) {
  for (const char* p : {"P", "B", "M"}) EXPECT_LE(mouth(p).gap_mm, 1.0) << p;
}

TEST(Visemes, OpenVowelsOpenTheMouthByOpenness) {
  for (const char* p : {"AA", "AE", "AH", "AO", "AW", "AY"}) EXPECT_GE(mouth(p).gap_mm, 8.0) << p;
  EXPECT_GT(mouth("AA").gap_mm, mouth("EH").gap_mm);
  EXPECT_GT(mouth("EH").gap_mm, mouth("IY").gap_mm);
}

TEST(Visemes, RoundedPhonesNarrowAndPushTheLipsForward) {
  const double rest = mouth(kSilence).width_mm;
  for (const char* p : {"UW", "OW", "W", "OY"}) {
    EXPECT_LE(mouth(p).width_mm, rest - 5.0) << p;
    EXPECT_GE(mouth(p).protrusion_mm, 2.0) << p;
  }
}

TEST(Visemes, SpreadVowelsWiden) {
  const double rest = mouth(kSilence).width_mm;
  for (const char* p : {"IY", "IH", "EY"}) EXPECT_GE(mouth(p).width_mm, rest + 2.0) << p;
}

TEST(Visemes, LabiodentalsTuckTheLowerLipUnderTheUpperTeeth) {
  for (const char* p : {"F", "V"}) {
    EXPECT_LE(mouth(p).gap_mm, 4.0) << p;
    EXPECT_GE(mouth(p).lower_back_mm, 1.0) << p;
  }
}

}  // namespace
}  // namespace persona

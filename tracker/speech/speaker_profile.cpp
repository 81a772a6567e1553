// Speaker profiles on disk: JSON around PocketSphinx's MLLR text (checked against the model when set).
#include <fstream>

#include <nlohmann/json.hpp>

#include "persona/tracker/speech.h"

namespace persona {
namespace {
constexpr const char* kFormat = "persona-speaker-profile";
}

Result<void> save_speaker_profile(const SpeakerProfile& profile, const std::filesystem::path& file) {
  const nlohmann::json j = {{"format", kFormat}, {"version", 1}, {"lines", profile.lines},
                            {"frames", profile.frames}, {"mllr", profile.transform}};
  std::ofstream out(file);
  if (!out) return Error{ErrorCode::io, "cannot write the speaker profile", file.string()};
  out << j.dump(1) << '\n';
  if (!out) return Error{ErrorCode::io, "writing the speaker profile failed", file.string()};
  return {};
}

Result<SpeakerProfile> load_speaker_profile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return Error{ErrorCode::not_found, "cannot open the speaker profile", file.string()};
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return Error{ErrorCode::invalid_data, "the speaker profile is not JSON", file.string()};
  if (!j.is_object() || j.value("format", "") != kFormat)
    return Error{ErrorCode::invalid_data, std::string("not a speaker profile (\"format\" is not \"") + kFormat + "\")", file.string()};
  if (j.value("version", 0) != 1)
    return Error{ErrorCode::invalid_data, "unknown speaker profile version (this build reads version 1)", file.string()};
  const auto mllr = j.find("mllr");
  const auto lines = j.find("lines");
  const auto frames = j.find("frames");
  if (mllr == j.end() || !mllr->is_string() || mllr->get<std::string>().empty() || lines == j.end() ||
      !lines->is_number_unsigned() || frames == j.end() || !frames->is_number())
    return Error{ErrorCode::invalid_data, "the speaker profile needs \"mllr\" (text), \"lines\" and \"frames\"", file.string()};
  SpeakerProfile p;
  p.transform = mllr->get<std::string>();
  p.lines = lines->get<std::size_t>();
  p.frames = frames->get<double>();
  return p;
}

}  // namespace persona

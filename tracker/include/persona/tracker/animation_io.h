#pragma once
// Files of the audio path's animation stage: the alignment JSON that `persona align` writes (input)
// and per-frame coefficients as JSON or CSV (output; readers for round trips and tools).
//
// Alignment: {"words": [{"word", "start", "end"[, "confidence"]}], "phones": [{"phone", "start", "end"}]}
// Frames JSON: {"fps", "unit_names": [46], "arkit_names": [52],
//               "frames": [{"frame", "time", "units": [46], "tongue_out", "arkit": [52]}]}
// Frames CSV: header "frame,time,<46 unit names>,tongue_out,<52 ARKit names>", one row per frame.
// Times are written in seconds rounded to the millisecond (round_ms), values in their shortest exact form.
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/tracker/phones.h"

namespace persona::animation {

// Seconds rounded to the millisecond, as every JSON file of the tools writes times (1.465, not
// 1.4649999999999999): finer digits are below what any stage resolves.
double round_ms(double t);

Result<Alignment> parse_alignment_json(std::string_view text, std::string_view source = "alignment");
Result<Alignment> read_alignment_json(const std::string& path);
// The alignment as `persona align` writes it (words with confidences, then phones).
nlohmann::json alignment_to_json(const Alignment& alignment);

std::string frames_to_json(const std::vector<FaceState>& frames, double fps);
std::string frames_to_csv(const std::vector<FaceState>& frames);
Result<std::vector<FaceState>> parse_frames_json(std::string_view text, std::string_view source = "frames");
Result<std::vector<FaceState>> parse_frames_csv(std::string_view text, std::string_view source = "frames");
// Writes JSON or CSV by the file's extension (.json / .csv, any case).
Result<void> write_frames(const std::string& path, const std::vector<FaceState>& frames, double fps);

}  // namespace persona::animation

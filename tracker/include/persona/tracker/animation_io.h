#pragma once
// Files of the audio path's animation stage: the alignment JSON that `persona align` writes (input)
// and per-frame coefficients as JSON or CSV (output; readers for round trips and tools).
//
// Alignment: {"words": [{"word", "start", "end"[, "confidence"]}], "phones": [{"phone", "start", "end"}]}
// Frames JSON: {"fps", "unit_names": [46], "arkit_names": [52],
//               "frames": [{"frame", "time", "units": [46], "tongue_out", "arkit": [52]}]}
// Frames CSV: header "frame,time,<46 unit names>,tongue_out,<52 ARKit names>", one row per frame.
// ARKit CSV: the columns of a Live Link Face recording (frames_to_arkit_csv below).
// Times are written in seconds rounded to the millisecond (round_ms), values in their shortest exact form.
#include <array>
#include <span>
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
// ARKit CSV in the layout of Live Link Face recordings, so that importers of those (Unreal's Live Link
// Face importer, Blender and Maya add-ons) read ours:
//   Timecode,BlendShapeCount,<52 shapes in Live Link Face's order, PascalCase: EyeBlinkLeft ...>,
//   HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll
// BlendShapeCount is 61, the value columns after it. Timecode HH:MM:SS:FF.mmm (live_link_timecode).
// Head angles in radians from the pose (head_yaw_pitch_roll), 0 for frames without one. The six eye
// angles are always 0: persona tracks gaze as the eyeLook* weights, not as eye rotations.
inline constexpr std::size_t kLiveLinkFaceValueCount = 61;
// The 52 shapes in the order Live Link Face writes them.
std::span<const Arkit, kNumArkit> live_link_face_order();
// "eyeBlinkLeft" -> "EyeBlinkLeft".
std::string live_link_face_name(Arkit shape);
// t seconds at `fps` as Live Link Face writes it: hours, minutes, seconds, the frame within the second
// (counted at the rate rounded to a whole number, without drop frames) and the frame's fraction in
// thousandths: 1.5 s at 30 fps is "00:00:01:15.000".
std::string live_link_timecode(double t, double fps);
// Yaw (about y), pitch (about x), roll (about z) of the pose's rotation in FaceState's camera frame,
// radians, composed R = Ry(yaw) Rx(pitch) Rz(roll).
std::array<float, 3> head_yaw_pitch_roll(const HeadPose& pose);
std::string frames_to_arkit_csv(const std::vector<FaceState>& frames, double fps);

// Writes JSON or CSV by the file's extension (.json / .csv, any case).
Result<void> write_frames(const std::string& path, const std::vector<FaceState>& frames, double fps);
// Writes `body` to `path` (io when it cannot be opened or written).
Result<void> write_text_file(const std::string& path, std::string_view body);

}  // namespace persona::animation

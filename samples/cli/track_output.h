#pragma once
// What `persona track` writes per frame, built in one place (track_record) for both formats:
//   JSON {"fps", "mode", "frames": [{"t", "confidence", "speech" (the phoneme term was used), "landmarks":
//         68 x [x, y] pixels (empty without a face), "rotation": [w, x, y, z], "translation": [x, y, z],
//         "coefficients": 46, "arkit": {name: w}}]}
//   CSV  header t,confidence,rot_w,rot_x,rot_y,rot_z,tx,ty,tz,<46 unit names>,arkit_<52 ARKit names>;
//        one row per frame, the pose and weight cells empty before the first frame with a face.
// Pose in FaceState's camera frame (x right, y up, z toward the viewer, metres; facing the camera is the
// identity); times in seconds rounded to the millisecond.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "persona/core/blendshapes.h"
#include "persona/core/error.h"
#include "persona/tracker/tracker.h"
#include "frames_output.h"

namespace persona::cli {

struct TrackRecord {
  double t = 0.0;
  float confidence = 0.0f;
  bool speech = false;               // the phoneme term was part of the solve
  std::vector<glm::vec2> landmarks;  // 68, or none without a face
  struct Solved {
    std::array<float, 4> rotation{};  // w, x, y, z
    std::array<float, 3> translation{};
    std::array<float, kNumUnits> coefficients{};
    std::array<float, kNumArkit> arkit{};
  };
  std::optional<Solved> solved;  // absent before the first frame with a face
};

TrackRecord track_record(const face::TrackedFrame& frame);

// Writes the JSON or CSV above (`format` json or csv; invalid_argument for another), io when writing fails.
// The other formats are face-state exports (frames_output.h).
Result<void> write_track(const std::string& path, const std::vector<TrackRecord>& records, double fps,
                         const std::string& mode, OutputFormat format);

}  // namespace persona::cli

#pragma once
// 2D facial landmarks per frame (paper section 4.1): the 68 iBUG points of one face. The detector is an
// interface so that a game can ship its own: the dlib implementation below uses dlib's 68-point model,
// trained on iBUG 300-W, whose terms exclude commercial use (the code itself is Boost-licensed).
#include <array>
#include <memory>
#include <string>

#include <glm/glm.hpp>

#include "persona/core/error.h"
#include "persona/tracker/video.h"

namespace persona {

inline constexpr int kLandmarkCount = 68;
using Landmarks68 = std::array<glm::vec2, kLandmarkCount>;

// An axis-aligned box in pixels.
struct FaceBox {
  float left = 0, top = 0, width = 0, height = 0;
  glm::vec2 centre() const { return {left + 0.5f * width, top + 0.5f * height}; }
  float area() const { return width * height; }
};

enum class LandmarkMode {
  none,      // no face in this frame
  acquired,  // found by the face detector (first frame, or the tracked fit degraded)
  tracked,   // predicted from the previous frame's landmarks, no detection
};
const char* to_string(LandmarkMode mode);

struct FrameLandmarks {
  double time_s = 0.0;  // the frame's
  LandmarkMode mode = LandmarkMode::none;
  // Pixels, x right, y down, pixel centres at +0.5 (project_landmarks' convention); dlib/iBUG order.
  Landmarks68 points{};
  FaceBox box;              // the box the shape predictor started from
  float confidence = 0.0f;  // in [0, 1]; 0 when there is no face
  bool has_face() const { return mode != LandmarkMode::none; }
};

class LandmarkDetector {
 public:
  virtual ~LandmarkDetector() = default;
  // The landmarks of the one face this detector follows (the largest at acquisition, then the
  // tracked one); a frame without a face is a result with mode none, not an error.
  virtual Result<FrameLandmarks> process(const VideoFrame& frame) = 0;
  // Forgets the tracked face: the next frame acquires.
  virtual void reset() = 0;
};

struct DlibLandmarkConfig {
  std::string model_path;  // empty: the packaged 68-point model (PERSONA_DLIB_LANDMARK_MODEL at build time)
  // Acquisition runs the HOG detector on the frame downscaled to at most this width (its cost grows
  // with the area; its smallest face is about 80 pixels wide at that scale) ...
  int acquire_width = 320;
  // ... and, when that finds no face, on the full frame (a face of 80 to 160 pixels in a 640-pixel frame).
  bool acquire_full_frame_fallback = true;
  // A tracked frame whose confidence falls below this re-acquires (in the same frame).
  float min_confidence = 0.5f;
  // The detector checks a tracked face at least every this many tracked frames, and in between on any
  // frame whose face no longer looks like the last checked one (tracker/video/README.md); 1: every frame.
  int check_every = 4;
};

// Loads the model (not_found when it is missing, invalid_data when it does not deserialise).
Result<std::unique_ptr<LandmarkDetector>> make_dlib_landmark_detector(const DlibLandmarkConfig& config = {});

// How tracking turns landmarks into the box the predictor wants. The predictor was trained on the
// HOG detector's boxes, so the box from the previous landmarks is mapped to the same statistics: a
// square of side scale * w centred at c + (dx, dy) * w, with w the width of the 68 points' bounds and c
// the mean of the nose and eye points (27-47; it follows the detector's box under yaw, where the
// bounds' centre moves with the jaw line, and does not move with the jaw). The figures were measured
// on engine renders of the reference head (tracker/video/README.md).
struct BoxMapping {
  float dx = 0, dy = 0, scale = 1;
};
BoxMapping detector_box_mapping();
FaceBox landmark_bounds(const Landmarks68& points);
glm::vec2 landmark_centre(const Landmarks68& points);  // the mean of points 27-47
FaceBox tracking_box(const Landmarks68& points, const BoxMapping& mapping = detector_box_mapping());

}  // namespace persona

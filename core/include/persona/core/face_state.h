#pragma once
// FaceState: the one contract between the tracker and the engine. The tracker (audio, video or
// both) produces one per output frame; retargeting turns it into an avatar's morph weights and head
// transform; the engine never sees anything else from the tracker.
#include <array>
#include <cstdint>

#include "persona/core/blendshapes.h"

namespace persona {

// Rigid head pose in the camera frame, right-handed, metres: x right, y up, z toward the viewer.
struct HeadPose {
  std::array<float, 4> rotation{0, 0, 0, 1};  // unit quaternion (x, y, z, w)
  std::array<float, 3> translation{0, 0, 0};
};

struct FaceState {
  double time_s = 0.0;             // presentation time on the input's clock
  std::uint64_t frame = 0;         // output frame index
  std::array<float, kNumUnits> units{};  // the paper's b: 46 FACS unit coefficients in [0, 1]
  float tongue_out = 0.0f;         // no FaceWarehouse unit; driven by the audio path (TH, L ...)
  HeadPose pose;                   // identity when the input has no video
  bool has_pose = false;           // false: the audio-only path does not move the head

  float& unit(Unit u) { return units[static_cast<std::size_t>(u)]; }
  float unit(Unit u) const { return units[static_cast<std::size_t>(u)]; }
  std::array<float, kNumArkit> arkit() const { return units_to_arkit(units, tongue_out); }
};

}  // namespace persona

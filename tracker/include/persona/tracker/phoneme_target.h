#pragma once
// The audio side's term in the joint tracker's per-frame solve, on its own so that the streaming
// audio path (streaming.h) can hand it over without the face tracker's headers.
#include <Eigen/Core>

namespace persona::face {

// The phoneme term at one time: its target M p^t on the 46 units and how much a closure phone holds
// the lips and jaw there (animation::PhoneWeights::closure), which weighs the term (frame_solver.h);
// how much the line's final rest holds them (PhoneWeights::rest), which weighs it only in frames
// without a face.
struct PhonemeTarget {
  Eigen::VectorXd units;
  double closure = 0.0;
  double rest = 0.0;
};

}  // namespace persona::face

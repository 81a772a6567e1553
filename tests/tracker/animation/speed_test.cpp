// A smoke check against a gross slowdown of the per-frame animation solve. Its speed belongs to the
// benchmarks; here animate() is timed against a fixed reference pass in the same process: one dense
// LDLT factorisation and solve of a system of the frame's size (Eigen, untouched by persona's
// code) per output frame. The ratio, not the time, is bounded: a loaded machine slows both, a 10x
// regression of the coarticulation or the box solver fails.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "persona/tracker/animation.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/phones.h"
#include "support/cpu_time.h"

namespace persona::animation {
namespace {


TEST(AnimationSpeed, FrameSolveStaysWithinItsRatioToADenseSolve) {
  const PhonemeMap map = load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  // 20 s of speech: every phone in turn, 40-160 ms each, a pause every 12 phones.
  Alignment a;
  double t = 0;
  for (std::size_t i = 0; t < 20.0; ++i) {
    const double d = 0.04 + 0.01 * double(i % 13);
    a.phones.push_back({i % 12 == 11 ? std::string("SIL") : std::string(kPhoneNames[i % kNumPhones]), t, t + d});
    t += d;
  }
  AnimationConfig cfg;
  cfg.fps = 60.0;
  std::size_t frames = 0;
  const double anim = test::median_cpu_s([&] { frames = animate(a, map, cfg).value().size(); }, 7);
  ASSERT_GT(frames, 1150u);

  const auto n = static_cast<Eigen::Index>(kNumChannels);
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXd H = A.transpose() * A + Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Random(n), x(n);
  double sink = 0;
  const double reference = test::median_cpu_s([&] {
    for (std::size_t k = 0; k < frames; ++k) {
      g[0] = double(k);
      x = Eigen::LDLT<Eigen::MatrixXd>(H).solve(g);
      sink += x[1];
    }
  }, 7);
  ASSERT_TRUE(std::isfinite(sink));
  std::printf("%zu frames: animate %.4f s CPU, reference dense solves %.4f s, ratio %.2f\n", frames, anim, reference,
              anim / reference);
  // Measured when the bound was set: 1.17-1.60 in three runs (2-core x86-64, RelWithDebInfo, a
  // build running beside it). Bound: about 3x the highest; a 10x regression (12 and more) fails.
  EXPECT_LE(anim / reference, 5.0);
}

}  // namespace
}  // namespace persona::animation

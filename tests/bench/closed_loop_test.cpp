// The closed loop (bench/closed_loop) on its first 60 frames (2 s): the reference head rendered with a
// known identity and known coefficients, tracked back in the three modes. With a perfect detector
// it checks the solver and the fusion; with dlib, the whole pipeline. Every figure is deterministic
// here (seeded truth, lavapipe renders); the bounds are the measured figure plus the stated margin.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <iostream>
#include <string_view>

#include "closed_loop.h"
#include "persona/core/log.h"

namespace persona::bench {
namespace {

// The engine inside the loop runs with validation on (PERSONA_VALIDATION=1 under CTest); its
// messages reach the log as "vulkan validation: ..." and fail the test.
class ClosedLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    set_log_sink([this](LogLevel level, std::string_view msg) {
      if (msg.find("vulkan validation:") != std::string_view::npos && level >= LogLevel::warn) ++validation_messages_;
      if (level >= LogLevel::warn) std::cerr << msg << "\n";
    });
  }
  void TearDown() override {
    set_log_sink(nullptr);
    EXPECT_EQ(validation_messages_.load(), 0) << "Vulkan validation messages (see the log above)";
  }

 private:
  std::atomic<int> validation_messages_{0};
};

// The default solver (the paper's energy), or with the sparsity prior in video mode
// (FrameSolverConfig::sparsity_weight) at the weight docs/closed_loop.md measured.
constexpr double kSparsityWeight = 3.0;
ClosedLoopResult run(bool exact, double sparsity_weight = 0.0) {
  ClosedLoopConfig c;
  c.max_frames = 60;
  c.exact_landmarks = exact;
  c.sparsity_weight = sparsity_weight;
  auto r = run_closed_loop(c);
  EXPECT_TRUE(r.ok()) << r.error().describe();
  if (!r) return {};
  std::printf("%s landmarks, sparsity weight %.0f, %d frames (%d with a face): identity %.2f mm; face audio %.3f video %.3f joint %.3f mm; "
              "mouth audio %.3f video %.3f joint %.3f mm; video jitter %.3f mm (truth %.3f)\n",
              exact ? "exact" : "dlib", sparsity_weight, r->frames, r->frames_with_face, r->identity_mm, r->audio.face, r->video.face,
              r->joint.face, r->audio.mouth, r->video.mouth, r->joint.mouth, r->jitter_mm, r->truth_jitter_mm);
  return *r;
}

TEST_F(ClosedLoop, WithAPerfectDetectorJointBeatsVideoBeatsAudio) {
  const ClosedLoopResult r = run(true);
  ASSERT_EQ(r.frames, 60);
  EXPECT_EQ(r.frames_with_face, 60);
  // Landmark error kExactLandmarkError. Measured: identity 1.11 mm; face audio 1.415, video 1.018, joint
  // 0.931 mm; mouth joint 0.929 vs video 1.080. The paper's order holds; bounds 8-10% above each figure.
  EXPECT_LE(r.identity_mm, 1.2);
  EXPECT_LE(r.audio.face, 1.52);
  EXPECT_LE(r.video.face, 1.12);
  EXPECT_LE(r.joint.face, 1.0);
  EXPECT_LT(r.joint.face, r.video.face);
  EXPECT_LT(r.video.face, r.audio.face);
  EXPECT_LT(r.joint.mouth, r.video.mouth);

  // With the sparsity prior in video mode: measured video 0.919 mm (0.90 x without), audio and joint
  // unchanged (the prior is off with a phoneme term). Joint is then 1% worse than video (0.931): with
  // exact landmarks the audio path adds nothing the prior does not. Bound: video at most 0.95 x
  // without; joint and audio as they were.
  const ClosedLoopResult d = run(true, kSparsityWeight);
  EXPECT_LE(d.video.face, 0.95 * r.video.face);
  EXPECT_EQ(d.joint.face, r.joint.face);
  EXPECT_EQ(d.audio.face, r.audio.face);
}

TEST_F(ClosedLoop, WithDlibEveryFrameIsTrackedAndJointBeatsVideo) {
  const ClosedLoopResult r = run(false);
  ASSERT_EQ(r.frames, 60);
  EXPECT_EQ(r.frames_with_face, 60);
  // Landmark error face::kDlibLandmarkError. Measured: identity 1.66 mm; face audio 1.900, video 4.119,
  // joint 3.088 mm (0.75 x video); mouth video 5.126, joint 3.926 mm (0.77 x). dlib's landmarks on the
  // rendered head (3-6% of the eye distance off, tests/assets) make video-only worse than audio-only
  // here; the fusion must improve on video by the goal (joint <= 0.8 x video). Its mouth goal
  // (0.7 x) is not met; the bound guards the measured 0.77. Bounds 10% above each figure.
  EXPECT_LE(r.identity_mm, 1.83);
  EXPECT_LE(r.audio.face, 2.09);
  EXPECT_LE(r.video.face, 4.55);
  EXPECT_LE(r.joint.face, 3.41);
  EXPECT_LE(r.joint.face, 0.8 * r.video.face);
  EXPECT_LE(r.joint.mouth, 0.84 * r.video.mouth);

  // With the sparsity prior in video mode: measured video 3.522 mm (0.86 x without), mouth 4.497
  // (0.88 x); joint and audio unchanged, joint 0.88 x this video. Bounds: video at most 0.9 x without,
  // joint still below it.
  const ClosedLoopResult d = run(false, kSparsityWeight);
  EXPECT_EQ(d.frames_with_face, 60);
  EXPECT_LE(d.video.face, 0.9 * r.video.face);
  EXPECT_EQ(d.joint.face, r.joint.face);
  EXPECT_LT(d.joint.face, d.video.face);
}

}  // namespace
}  // namespace persona::bench

// ARKit name binding: exporters' prefixes, case and separators; missing targets; unknown names.
#include <gtest/gtest.h>

#include <atomic>

#include "persona/core/log.h"
#include "persona/engine/retarget.h"
#include "support/test_avatars.h"

namespace persona {
namespace {

std::size_t arkit(Arkit a) { return static_cast<std::size_t>(a); }

TEST(Retarget, NormalizesExporterNames) {
  EXPECT_EQ(normalize_target_name("blendShape1.jawOpen"), "jawopen");
  EXPECT_EQ(normalize_target_name("jaw_open"), "jawopen");
  EXPECT_EQ(normalize_target_name("JawOpen"), "jawopen");
  EXPECT_EQ(normalize_target_name("Face.mouthSmile_L"), "mouthsmilel");
  EXPECT_EQ(normalize_target_name("eye-blink Left"), "eyeblinkleft");
  EXPECT_EQ(normalize_target_name(""), "");
}

// The test avatar's mesh twice, with exporter-style names.
AvatarAsset decorated() {
  AvatarAsset a = test::make_test_avatar();
  a.meshes[0].target_names = {"blendShape1.jawOpen", "Face.mouthSmile_L", "EYE_BLINK_RIGHT"};
  Mesh second = a.meshes[0];
  second.target_names = {"jaw_open", "MouthFunnel", "eyeBlink_R"};
  a.meshes.push_back(second);
  Node n;
  n.name = "second";
  n.mesh = 1;
  a.nodes.push_back(n);
  a.scene_roots.push_back(static_cast<int>(a.nodes.size() - 1));
  return a;
}

TEST(Retarget, BindsPrefixedCasedAndSuffixedNames) {
  const AvatarAsset a = decorated();
  const ArkitBinding b = bind_arkit(a);
  EXPECT_EQ(b.targets[arkit(Arkit::jawOpen)], (std::vector<TargetRef>{{0, 0}, {1, 0}}));
  EXPECT_EQ(b.targets[arkit(Arkit::mouthSmileLeft)], (std::vector<TargetRef>{{0, 1}}));
  EXPECT_EQ(b.targets[arkit(Arkit::eyeBlinkRight)], (std::vector<TargetRef>{{0, 2}, {1, 2}}));
  EXPECT_EQ(b.targets[arkit(Arkit::mouthFunnel)], (std::vector<TargetRef>{{1, 1}}));
  // "mouthFunnel" ends in "l" but is not a Left shape: nothing binds to a "mouthFunne" left.
  EXPECT_TRUE(b.targets[arkit(Arkit::mouthSmileRight)].empty());
  EXPECT_EQ(b.bound(), 4u);
  EXPECT_EQ(b.missing.size(), kNumArkit - 4);
  EXPECT_NE(std::find(b.missing.begin(), b.missing.end(), "tongueOut"), b.missing.end());
  EXPECT_EQ(std::find(b.missing.begin(), b.missing.end(), "jawOpen"), b.missing.end());
}

TEST(Retarget, BenchmarkAvatarBindsAll52) {
  const AvatarAsset a = test::make_benchmark_avatar(2000, 52);
  const ArkitBinding b = bind_arkit(a);
  EXPECT_TRUE(b.missing.empty());
  for (std::size_t i = 0; i < kNumArkit; ++i) {
    ASSERT_EQ(b.targets[i].size(), 1u) << arkit_names()[i];
    EXPECT_EQ(b.targets[i][0].target, static_cast<int>(i));
  }
}

TEST(Retarget, AppliesWeightsAndAnAvatarMissingTargetsStillDeforms) {
  const AvatarAsset a = decorated();
  const ArkitBinding b = bind_arkit(a);
  AvatarPose pose = AvatarPose::rest(a);
  std::array<float, kNumArkit> w{};
  w[arkit(Arkit::jawOpen)] = 0.7f;
  w[arkit(Arkit::mouthFunnel)] = 0.2f;
  w[arkit(Arkit::tongueOut)] = 1.0f;  // unbound: ignored
  apply_arkit_weights(b, w, pose);
  EXPECT_EQ(pose.weights[0], (std::vector<float>{0.7f, 0.0f, 0.0f}));
  EXPECT_EQ(pose.weights[1], (std::vector<float>{0.7f, 0.2f, 0.0f}));
  const auto d = deform_cpu(a, pose);
  ASSERT_EQ(d.size(), 2u);
  const glm::vec3 rest = a.meshes[0].primitives[0].positions[4];
  EXPECT_FLOAT_EQ(d[0].primitives[0].positions[4].z, 0.7f * rest.x);
}

TEST(Retarget, UnknownNamesAreReportedOnce) {
  const AvatarAsset a = decorated();
  std::atomic<int> warnings{0};
  set_log_sink([&](LogLevel level, std::string_view msg) {
    if (level == LogLevel::warn && msg.find("noSuchShape") != std::string_view::npos) ++warnings;
  });
  NamedWeights named(a);
  AvatarPose pose = AvatarPose::rest(a);
  const std::map<std::string, float> in = {{"jawOpen", 0.5f}, {"noSuchShape", 1.0f}, {"mouthSmileLeft", 0.25f}};
  EXPECT_EQ(named.set(pose, in), (std::vector<std::string>{"noSuchShape"}));
  EXPECT_TRUE(named.set(pose, in).empty());  // already reported
  set_log_sink(nullptr);
  EXPECT_EQ(warnings.load(), 1);
  EXPECT_EQ(pose.weights[0], (std::vector<float>{0.5f, 0.25f, 0.0f}));
  EXPECT_EQ(pose.weights[1][0], 0.5f);

  // Exact names win, and the one-shot form reports too.
  AvatarPose p2 = AvatarPose::rest(a);
  EXPECT_EQ(set_weights_by_name(a, p2, {{"EYE_BLINK_RIGHT", 1.0f}, {"x", 0.0f}}), (std::vector<std::string>{"x"}));
  EXPECT_EQ(p2.weights[0][2], 1.0f);
  EXPECT_EQ(p2.weights[1][2], 0.0f);  // an exact match wins over the normalised key of "eyeBlink_R"
  AvatarPose p3 = AvatarPose::rest(a);
  EXPECT_TRUE(set_weights_by_name(a, p3, {{"eyeBlinkRight", 1.0f}}).empty());
  EXPECT_EQ(p3.weights[0][2], 1.0f);
  EXPECT_EQ(p3.weights[1][2], 1.0f);
}

}  // namespace
}  // namespace persona

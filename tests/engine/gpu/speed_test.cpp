// A smoke check against a gross slowdown of the deformation pass. Its speed is measured by
// bench_engine (docs/perf.md); here the pass is timed against the memory traffic it must cause,
// divided by a memcpy bandwidth measured in the same run (support/memory_traffic.h), so a loaded
// machine moves both and a 10x regression of the shader or its dispatch fails.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "device_test.h"
#include "memory_traffic.h"
#include "test_avatars.h"

namespace persona::test {
namespace {

using GpuSpeed = DeviceTest;

TEST_F(GpuSpeed, DeformationPassStaysNearItsMemoryBound) {
  auto asset = std::make_shared<AvatarAsset>(make_benchmark_avatar(20000, 52));
  auto id = engine->add_avatar(asset);
  ASSERT_TRUE(id.ok()) << id.error().describe();
  std::vector<int> active;
  AvatarPose& pose = *engine->pose(*id);
  for (int t = 0; t < 52; ++t) {
    pose.weights[0][static_cast<std::size_t>(t)] = 0.2f + 0.01f * static_cast<float>(t);
    active.push_back(t);
  }
  std::vector<double> ms;
  for (int i = 0; i < 7; ++i) {
    auto c = engine->measure_deform_ms(*id, 20);
    ASSERT_TRUE(c.ok()) << c.error().describe();
    ms.push_back(*c);
  }
  std::sort(ms.begin(), ms.end());
  const double bound_ms = deform_pass_bytes(*asset, active) / memcpy_bandwidth(5) * 1e3;
  const double ratio = ms[ms.size() / 2] / bound_ms;
  std::printf("deformation pass, 52 targets: %.3f ms (median of 7), memory bound %.3f ms, ratio %.2f\n",
              ms[ms.size() / 2], bound_ms, ratio);
  // docs/perf.md: 2.2-2.5 unloaded, up to 5.5 on a shared machine (bench_engine, validation off);
  // here, with validation on and a build beside it, 5.0. Bound: about 3x the loaded figure, so that
  // load does not fail it and a 10x slower pass (22 and more) does.
  EXPECT_LE(ratio, 15.0);
}

}  // namespace
}  // namespace persona::test

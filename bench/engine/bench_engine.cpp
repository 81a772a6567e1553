// bench_engine: medians of the engine's frame time and of the deformation compute pass on the
// 20k-vertex, 52-target benchmark avatar, and the compute pass's memory-bandwidth bound (bytes it
// must move divided by a memcpy bandwidth measured in the same run). Results: docs/perf.md.
//
//   bench_engine [--iterations N]      (validation off; VK_ICD_FILENAMES selects the driver)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "persona/core/log.h"
#include "persona/engine/engine.h"
#include "memory_traffic.h"
#include "test_avatars.h"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace persona;
  int iterations = 40;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--iterations") == 0) iterations = std::max(3, std::atoi(argv[i + 1]));
  set_log_level(LogLevel::warn);

  EngineConfig config;
  config.validation = false;
  auto engine = Engine::create(config);
  if (!engine) {
    std::fprintf(stderr, "bench_engine: %s\n", engine.error().describe().c_str());
    return 1;
  }
  auto asset = std::make_shared<AvatarAsset>(test::make_benchmark_avatar(20000, 52));
  auto id = (*engine)->add_avatar(asset);
  if (!id) {
    std::fprintf(stderr, "bench_engine: %s\n", id.error().describe().c_str());
    return 1;
  }
  std::size_t triangles = 0;
  for (const auto& p : asset->meshes[0].primitives) triangles += p.indices.size() / 3;
  const double bandwidth = test::memcpy_bandwidth(9);
  std::printf("device: %s\n", (*engine)->device_name().c_str());
  std::printf("avatar: %zu vertices, %zu triangles, %zu targets; %d iterations per row (medians)\n",
              asset->vertex_count(), triangles, asset->meshes[0].target_names.size(), iterations);
  std::printf("memcpy bandwidth (read + write): %.2f GB/s\n\n", bandwidth * 1e-9);
  std::printf("| size | active targets | frame wall ms (median / min) | fps (median) | compute pass ms (median / min) | raster timestamps ms (median / min) | compute bound ms | compute / bound (median / min) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");

  struct Size {
    std::uint32_t w, h;
  };
  // 64x64 shows the per-vertex/per-triangle part of the raster cost (few pixels).
  for (Size size : {Size{64, 64}, Size{512, 512}, Size{1280, 720}}) {
    for (int active : {8, 52}) {
      AvatarPose& pose = *(*engine)->pose(*id);
      std::fill(pose.weights[0].begin(), pose.weights[0].end(), 0.0f);
      std::vector<int> list;
      for (int t = 0; t < active; ++t) {
        const int target = (t * 52) / active;  // spread over the face
        pose.weights[0][static_cast<std::size_t>(target)] = 0.2f + 0.01f * static_cast<float>(t);
        list.push_back(target);
      }
      RenderView view;
      view.width = size.w;
      view.height = size.h;
      view.yaw_deg = 20.0f;
      std::vector<double> wall, compute, raster;
      for (int i = 0; i < iterations + 3; ++i) {
        const auto t0 = Clock::now();
        auto img = (*engine)->render_offscreen(*id, view);
        const double ms = ms_since(t0);
        if (!img) {
          std::fprintf(stderr, "bench_engine: %s\n", img.error().describe().c_str());
          return 1;
        }
        if (i < 3) continue;  // warm-up: pipelines, first-touch of memory
        wall.push_back(ms);
        raster.push_back((*engine)->last_timings().raster_ms);
      }
      // The compute pass alone: wall clock over 20 back-to-back dispatches (engine.h says why).
      for (int i = 0; i < iterations; ++i) {
        auto c = (*engine)->measure_deform_ms(*id, 20);
        if (!c) {
          std::fprintf(stderr, "bench_engine: %s\n", c.error().describe().c_str());
          return 1;
        }
        compute.push_back(*c);
      }
      const double bound_ms = test::deform_pass_bytes(*asset, list) / bandwidth * 1e3;
      const double c = median(compute), cmin = *std::min_element(compute.begin(), compute.end());
      std::printf("| %ux%u | %d | %.2f / %.2f | %.1f | %.3f / %.3f | %.2f / %.2f | %.3f | %.2f / %.2f |\n", size.w, size.h,
                  active, median(wall), *std::min_element(wall.begin(), wall.end()), 1000.0 / median(wall), c, cmin,
                  median(raster), *std::min_element(raster.begin(), raster.end()), bound_ms, c / bound_ms,
                  cmin / bound_ms);
    }
  }
  return 0;
}

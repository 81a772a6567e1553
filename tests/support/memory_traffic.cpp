#include "memory_traffic.h"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace persona::test {

double memcpy_bandwidth(int iterations) {
  using Clock = std::chrono::steady_clock;
  const std::size_t bytes = std::size_t{256} << 20;
  std::vector<char> a(bytes, 1), b(bytes, 2);
  std::vector<double> t;
  for (int i = 0; i < std::max(1, iterations); ++i) {
    const auto t0 = Clock::now();
    std::memcpy(b.data(), a.data(), bytes);
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    a[static_cast<std::size_t>(i)] = b[static_cast<std::size_t>(i) + 1];  // keep the copies observable
  }
  std::sort(t.begin(), t.end());
  return 2.0 * static_cast<double>(bytes) / t[t.size() / 2];
}

double deform_pass_bytes(const AvatarAsset& asset, const std::vector<int>& active_targets) {
  auto chunk_bytes = [](const std::vector<glm::vec3>& d) {
    double bytes = 0.0;
    for (std::size_t first = 0; first < d.size(); first += 64) {
      const std::size_t end = std::min(d.size(), first + 64);
      bool nonzero = false;
      for (std::size_t v = first; v < end && !nonzero; ++v) nonzero = d[v] != glm::vec3(0.0f);
      if (nonzero) bytes += 16.0 * static_cast<double>(end - first);
    }
    return bytes;
  };
  double bytes = 0.0;
  for (const auto& mesh : asset.meshes)
    for (const auto& prim : mesh.primitives) {
      const double n = static_cast<double>(prim.positions.size());
      bytes += n * 32.0 + n * 32.0;
      if (!prim.joints.empty()) bytes += n * 32.0;
      for (int t : active_targets) {
        const auto& d = prim.targets[static_cast<std::size_t>(t)];
        bytes += chunk_bytes(d.positions) + chunk_bytes(d.normals);
      }
    }
  return bytes;
}

}  // namespace persona::test

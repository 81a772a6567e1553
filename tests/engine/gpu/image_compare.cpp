#include "image_compare.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include <stb_image.h>

namespace persona::test {

Comparison compare_with_golden(const RenderedImage& image, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path golden = fs::path(PERSONA_GOLDEN_DIR) / (name + ".png");
  const fs::path out_dir = fs::path(PERSONA_TEST_OUTPUT_DIR);
  const char* bless = std::getenv("PERSONA_BLESS");
  Comparison c;
  if (bless && std::strcmp(bless, "1") == 0) {
    // A blessing run passes by construction: never in CI, where it would hide every difference.
    if (const char* ci = std::getenv("CI"); ci && *ci) {
      c.message = "PERSONA_BLESS=1 is refused when CI is set: goldens are blessed by hand (tests/engine/gpu/README.md)";
      return c;
    }
    Result<void> w = write_png(golden.string(), image);
    c.pass = w.ok();
    c.message = w.ok() ? "blessed " + golden.string() : w.error().describe();
    return c;
  }
  int w = 0, h = 0, n = 0;
  stbi_uc* data = stbi_load(golden.string().c_str(), &w, &h, &n, 4);
  if (!data) {
    c.message = "no golden " + golden.string() + "; create it with PERSONA_BLESS=1 (tests/engine/gpu/README.md)";
    fs::create_directories(out_dir);
    (void)write_png((out_dir / (name + "-actual.png")).string(), image);
    return c;
  }
  std::vector<std::uint8_t> expected(data, data + std::size_t(w) * std::size_t(h) * 4);
  stbi_image_free(data);
  if (static_cast<std::uint32_t>(w) != image.width || static_cast<std::uint32_t>(h) != image.height) {
    c.message = "size " + std::to_string(image.width) + "x" + std::to_string(image.height) + " != golden " +
                std::to_string(w) + "x" + std::to_string(h);
    return c;
  }
  RenderedImage diff = image;
  std::size_t differing = 0;
  int max_diff = 0;
  for (std::size_t p = 0; p < expected.size() / 4; ++p) {
    int d = 0;
    for (int k = 0; k < 4; ++k) d = std::max(d, std::abs(int(expected[4 * p + k]) - int(image.rgba8[4 * p + k])));
    if (d > 0) ++differing;
    max_diff = std::max(max_diff, d);
    const auto v = static_cast<std::uint8_t>(std::min(255, d * 32));
    diff.rgba8[4 * p] = v;
    diff.rgba8[4 * p + 1] = v;
    diff.rgba8[4 * p + 2] = v;
    diff.rgba8[4 * p + 3] = 255;
  }
  const double fraction = double(differing) / double(expected.size() / 4);
  c.exact = differing == 0;
  c.pass = c.exact || (max_diff <= kMaxChannelDiff && fraction <= kMaxDifferingFraction);
  c.message = name + ": " + std::to_string(differing) + " pixels differ (" + std::to_string(100.0 * fraction) +
              "%), largest channel difference " + std::to_string(max_diff) + "/255";
  if (!c.pass) {
    fs::create_directories(out_dir);
    const fs::path a = out_dir / (name + "-actual.png"), d = out_dir / (name + "-difference.png");
    (void)write_png(a.string(), image);
    (void)write_png(d.string(), diff);
    c.message += "; wrote " + a.string() + " and " + d.string();
  }
  return c;
}

}  // namespace persona::test

// The runtime's own device on lavapipe with validation on: the avatar drawn in the newest face state.
#include "persona/runtime/runtime.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "persona/tracker/synth.h"

namespace persona::runtime {
namespace {

// Mean absolute difference of two images' RGB over the lower half (the mouth and jaw).
double lower_half_difference(const RenderedImage& a, const RenderedImage& b) {
  double sum = 0;
  std::size_t n = 0;
  for (std::uint32_t y = a.height / 2; y < a.height; ++y)
    for (std::uint32_t x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = (std::size_t(y) * a.width + x) * 4 + std::size_t(c);
        sum += std::abs(int(a.rgba8[i]) - int(b.rgba8[i]));
        ++n;
      }
  return sum / double(n);
}

TEST(RuntimeRender, TheMouthOpensOnTheRenderedAvatarAsTheLineIsPushed) {
  RuntimeConfig c;
  c.mode = Mode::audio;
  c.rendering = Rendering::offscreen;
  c.validation = true;
  auto rt = Runtime::create(c);
  ASSERT_TRUE(rt) << rt.error().describe();
  RenderView view;
  view.width = view.height = 128;
  auto rest = (*rt)->render(view);
  ASSERT_TRUE(rest) << rest.error().describe();

  auto u = synth::synthesize("Father saw a large hot pot.", "slt", 16000);
  ASSERT_TRUE(u) << u.error().describe();
  // Push up to the first open vowel's middle plus the look-ahead: its state is then out.
  double vowel = -1;
  for (const auto& p : u->phones)
    if (p.phone == "AA") {
      vowel = 0.5 * (p.start + p.end);
      break;
    }
  ASSERT_GT(vowel, 0) << "the line has an AA";
  const std::size_t upto = std::size_t((vowel + 0.2) * 16000);
  ASSERT_TRUE((*rt)->push_audio({u->samples.data(), upto}, 16000, 1, 0.0));
  ASSERT_TRUE((*rt)->wait_idle(30.0));
  auto state = (*rt)->latest();
  ASSERT_TRUE(state);
  auto open = (*rt)->render(view);
  ASSERT_TRUE(open) << open.error().describe();
  ASSERT_EQ(open->rgba8.size(), rest->rgba8.size());
  EXPECT_GT(lower_half_difference(*rest, *open), 1.0) << "jawOpen " << state->arkit[24];
  EXPECT_EQ((*rt)->engine()->validation_counts().total(), 0u);
}

}  // namespace
}  // namespace persona::runtime

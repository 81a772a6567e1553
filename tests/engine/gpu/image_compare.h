#pragma once
// Golden-image comparison. Exact first; otherwise passes when at most 0.1% of the pixels differ and
// no channel differs by more than 2/255. On failure writes <name>-actual.png and
// <name>-difference.png into the build folder and names them. PERSONA_BLESS=1 rewrites the golden
// instead (tests/engine/gpu/README.md).
#include <string>

#include "persona/engine/engine.h"

namespace persona::test {

inline constexpr int kMaxChannelDiff = 2;
inline constexpr double kMaxDifferingFraction = 0.001;

struct Comparison {
  bool pass = false;
  bool exact = false;
  std::string message;
};

// `name` is the golden's file name without folder or extension, e.g. "morph_cube_w10".
Comparison compare_with_golden(const RenderedImage& image, const std::string& name);

}  // namespace persona::test

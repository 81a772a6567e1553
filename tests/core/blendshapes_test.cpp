#include <gtest/gtest.h>

#include <set>

#include "persona/core/blendshapes.h"
#include "persona/core/face_state.h"

namespace persona {
namespace {

TEST(Blendshapes, NamesAreUniqueAndRoundTrip) {
  std::set<std::string_view> units(unit_names().begin(), unit_names().end());
  std::set<std::string_view> arkit(arkit_names().begin(), arkit_names().end());
  EXPECT_EQ(units.size(), kNumUnits);
  EXPECT_EQ(arkit.size(), kNumArkit);
  for (std::size_t i = 0; i < kNumUnits; ++i) EXPECT_EQ(find_unit(unit_names()[i]), static_cast<Unit>(i));
  for (std::size_t i = 0; i < kNumArkit; ++i) EXPECT_EQ(find_arkit(arkit_names()[i]), static_cast<Arkit>(i));
  EXPECT_FALSE(find_arkit("JawOpen"));  // canonical look-up is exact; fuzzy matching is the engine's
}

TEST(Blendshapes, EveryUnitDrivesAtLeastOneArkitShape) {
  std::set<Unit> used;
  for (std::size_t a = 0; a < kNumArkit; ++a) {
    if (auto u = arkit_source(static_cast<Arkit>(a))) used.insert(*u);
  }
  EXPECT_EQ(used.size(), kNumUnits);
  EXPECT_FALSE(arkit_source(Arkit::tongueOut));
}

TEST(Blendshapes, UnitsToArkitIsExact) {
  FaceState s;
  for (std::size_t i = 0; i < kNumUnits; ++i) s.units[i] = static_cast<float>(i + 1) / 64.0f;
  s.tongue_out = 0.25f;
  auto a = s.arkit();
  for (std::size_t i = 0; i < kNumArkit; ++i) {
    auto src = arkit_source(static_cast<Arkit>(i));
    float expected = src ? s.unit(*src) : s.tongue_out;
    EXPECT_EQ(a[i], expected) << name(static_cast<Arkit>(i));
  }
  EXPECT_EQ(a[static_cast<std::size_t>(Arkit::jawOpen)], s.unit(Unit::jawOpen));
  EXPECT_EQ(a[static_cast<std::size_t>(Arkit::noseSneerLeft)], s.unit(Unit::sneer));
  EXPECT_EQ(a[static_cast<std::size_t>(Arkit::noseSneerRight)], s.unit(Unit::sneer));
}

}  // namespace
}  // namespace persona

#include <gtest/gtest.h>

#include "persona/tracker/phone_scoring.h"

using namespace persona;
using namespace persona::scoring;

namespace {
// Contiguous phones from names and durations (ms), starting at 0.
std::vector<TimedPhone> seq(std::initializer_list<std::pair<const char*, double>> phones) {
  std::vector<TimedPhone> out;
  double t = 0;
  for (auto [p, ms] : phones) {
    out.push_back({p, t, t + ms / 1000.0});
    t += ms / 1000.0;
  }
  return out;
}
}  // namespace

TEST(PhoneScoring, EditPathCountsEachKindOfError) {
  auto p = edit_path({"K", "AE", "T"}, {"K", "AE", "T"});
  EXPECT_EQ(p.matches, 3u);
  EXPECT_EQ(p.substitutions + p.deletions + p.insertions, 0u);
  p = edit_path({"K", "AE", "T"}, {"K", "AH", "T"});
  EXPECT_EQ(p.substitutions, 1u);
  EXPECT_EQ(p.ref_to_hyp[1], 1);
  p = edit_path({"K", "AE", "T"}, {"K", "T"});
  EXPECT_EQ(p.deletions, 1u);
  EXPECT_EQ(p.ref_to_hyp[1], -1);
  EXPECT_EQ(p.ref_to_hyp[2], 1);
  p = edit_path({"K", "AE", "T"}, {"S", "K", "AE", "T", "S"});
  EXPECT_EQ(p.insertions, 2u);
  EXPECT_EQ(p.matches, 3u);
  p = edit_path({}, {"A"});
  EXPECT_EQ(p.insertions, 1u);
  p = edit_path({"A", "B"}, {});
  EXPECT_EQ(p.deletions, 2u);
}

TEST(PhoneScoring, PerIgnoresSilenceAndMapsFlitePhones) {
  const auto ref = seq({{"SIL", 100}, {"DH", 50}, {"ax", 60}, {"K", 70}, {"AE", 120}, {"T", 80}, {"pau", 200}});
  const auto hyp = seq({{"SIL", 80}, {"DH", 70}, {"AH0", 60}, {"K", 70}, {"EH", 120}, {"T", 80}, {"SIL", 100}, {"S", 20}});
  const auto s = score_phones(ref, hyp);
  EXPECT_EQ(s.ref_phones, 5u);
  EXPECT_EQ(s.substitutions, 1u);  // AE -> EH
  EXPECT_EQ(s.insertions, 1u);     // trailing S
  EXPECT_EQ(s.deletions, 0u);
  EXPECT_DOUBLE_EQ(s.per(), 2.0 / 5.0);
}

TEST(PhoneScoring, BoundaryShareCountsSharedBoundariesOnce) {
  // Reference: SIL 100, DH 100..150, AH 150..210, SIL. Boundaries: 100, 150, 210 (three, not four).
  const auto ref = seq({{"SIL", 100}, {"DH", 50}, {"AH", 60}, {"SIL", 100}});
  auto s = score_phones(ref, ref);
  EXPECT_EQ(s.boundaries, 3u);
  EXPECT_EQ(s.boundaries_within, 3u);
  EXPECT_DOUBLE_EQ(s.boundary_share(), 1.0);
  EXPECT_NEAR(s.mean_abs_error(), 0.0, 1e-12);
  // Shift the DH/AH boundary by 30 ms: one of three misses; the others are exact.
  const auto hyp = seq({{"SIL", 100}, {"DH", 80}, {"AH", 30}, {"SIL", 100}});
  s = score_phones(ref, hyp);
  EXPECT_EQ(s.boundaries_within, 2u);
  EXPECT_NEAR(s.mean_abs_error(), 0.030 / 3, 1e-9);
  EXPECT_NEAR(s.mean_signed_error(), 0.030 / 3, 1e-9);  // late
  EXPECT_NEAR(score_phones(ref, seq({{"SIL", 100}, {"DH", 20}, {"AH", 90}, {"SIL", 100}})).mean_signed_error(), -0.010,
              1e-9);  // early
  // 15 ms is inside the tolerance, 25 ms is not.
  EXPECT_EQ(score_phones(ref, seq({{"SIL", 115}, {"DH", 35}, {"AH", 60}, {"SIL", 100}})).boundaries_within, 3u);
  EXPECT_EQ(score_phones(ref, seq({{"SIL", 125}, {"DH", 25}, {"AH", 60}, {"SIL", 100}})).boundaries_within, 2u);
}

TEST(PhoneScoring, DeletedPhonesMissTheirBoundariesButNeighboursStillMatch) {
  const auto ref = seq({{"SIL", 100}, {"K", 50}, {"AE", 100}, {"T", 50}, {"SIL", 100}});
  // AE deleted; K stretched to cover it. Boundaries: 100 (K start), 150 (K/AE), 250 (AE/T), 300 (T end).
  std::vector<TimedPhone> hyp = {{"SIL", 0, 0.1}, {"K", 0.1, 0.25}, {"T", 0.25, 0.3}, {"SIL", 0.3, 0.4}};
  const auto s = score_phones(ref, hyp);
  EXPECT_EQ(s.deletions, 1u);
  EXPECT_EQ(s.boundaries, 4u);
  // K start exact; K end is 100 ms off (the shared K/AE boundary has no AE counterpart); the AE/T
  // boundary is matched through T's start (exact); T end exact.
  EXPECT_EQ(s.boundaries_within, 3u);
}

TEST(PhoneScoring, NonContiguousReferenceCountsBothEdges) {
  std::vector<TimedPhone> ref = {{"AA", 0.10, 0.20}, {"B", 0.25, 0.30}};
  const auto s = score_phones(ref, ref);
  EXPECT_EQ(s.boundaries, 4u);
  EXPECT_EQ(s.boundaries_within, 4u);
  EXPECT_EQ(score_phones({}, {}).boundaries, 0u);
  EXPECT_DOUBLE_EQ(score_phones({}, {}).per(), 0.0);
}

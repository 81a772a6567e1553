// The audio path's articulation on the reference head (bench/lip_sync), on a few generated
// sentences rich in P, B, M, F and V: the lips meet inside every bilabial, the open vowels keep
// their opening, every line ends with the mouth at rest. Bounds sit a margin from what the full harness
// measures (docs/lip_sync.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "lip_sync.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/synth.h"

namespace persona {
namespace {

const bench::MouthGauge& gauge() {
  static const bench::MouthGauge g =
      bench::MouthGauge::load(std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb").value();
  return g;
}

const animation::PhonemeMap& phone_map() {
  static const animation::PhonemeMap m =
      animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  return m;
}

// A phone's column of M at full weight, as a face.
FaceState pose_of(const char* phone) {
  FaceState f;
  const std::size_t j = animation::phone_column(phone).value();
  for (std::size_t u = 0; u < kNumUnits; ++u) f.units[u] = float(phone_map().at(j, static_cast<Unit>(u)));
  return f;
}

// The gauge itself: the rest pose has closed lips and the lower lip in front of the teeth, an open vowel
// parts both, a labiodental brings the lower lip to the upper incisors, rounding narrows the mouth.
TEST(MouthGauge, MeasuresRestVowelsAndContacts) {
  const bench::Mouth rest = gauge().measure(FaceState{});
  std::printf("rest: gap %.2f width %.2f lip-teeth %.2f\n", rest.lip_gap, rest.width, rest.lip_to_teeth);
  for (const char* p : {"AA", "IY", "UW", "F", "V", "P", "M"}) {
    const bench::Mouth m = gauge().measure(pose_of(p));
    std::printf("%s: gap %.2f width %.2f lip-teeth %.2f\n", p, m.lip_gap, m.width, m.lip_to_teeth);
  }
  EXPECT_NEAR(rest.lip_gap, 0.0, 0.05);
  EXPECT_GT(rest.lip_to_teeth, bench::kLipToTeethMm + 1.0);
  const bench::Mouth aa = gauge().measure(pose_of("AA"));
  EXPECT_GT(aa.lip_gap, 15.0);
  EXPECT_GT(aa.lip_to_teeth, bench::kLipToTeethMm + 1.0);
  EXPECT_LE(gauge().measure(pose_of("F")).lip_to_teeth, bench::kLipToTeethMm);
  EXPECT_LE(gauge().measure(pose_of("P")).lip_gap, bench::kClosedGapMm);
  EXPECT_LT(gauge().measure(pose_of("UW")).width, rest.width - 5.0);
  EXPECT_GT(gauge().measure(pose_of("IY")).width, rest.width + 2.0);
}

struct Case {
  const char* voice;
  double fps;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.voice << " at " << c.fps << " fps"; }

class LipSync : public ::testing::TestWithParam<Case> {};

// The harness's sentences through the stage as a user gets it (the voice's energy from flite's audio,
// its level times `gain`).
bench::LipSyncTally run(const Case& c, float gain = 1.0f) {
  bench::LipSyncTally tally;
  for (const char* text : {"Bob bought a map of the bay from a vendor.", "Mom made plum jam, a fine brown mix.",
                           "Five people moved above the pub."}) {
    auto u = synth::synthesize(text, c.voice).value();
    for (float& x : u.samples) x *= gain;
    Alignment a;
    a.phones = u.phones;
    animation::AnimationConfig cfg;
    cfg.fps = c.fps;
    const auto frames = animation::animate_speech(a, phone_map(), cfg, u.samples, u.sample_rate).value();
    std::vector<bench::Mouth> mouths;
    for (const FaceState& f : frames) mouths.push_back(gauge().measure(f));
    bench::score_utterance(u.phones, mouths, c.fps, text, tally);
  }
  return tally;
}

TEST_P(LipSync, BilabialsCloseLabiodentalsTouchAndVowelsStayOpen) {
  const bench::LipSyncTally t = run(GetParam());
  ASSERT_GE(t.bilabials, 15);
  EXPECT_EQ(t.bilabials_closed, t.bilabials) << "worst: " << t.worst_bilabial_gap << " mm, " << t.worst_bilabial;
  ASSERT_GE(t.labiodentals, 4);
  EXPECT_EQ(t.labiodentals_touching, t.labiodentals) << "worst: " << t.worst_labiodental << " mm";
  ASSERT_TRUE(t.vowel_opening.count("AA"));
  EXPECT_GE(bench::LipSyncTally::mean(t.vowel_opening.at("AA")), 8.0);
  ASSERT_GE(t.pauses, 3);
  EXPECT_EQ(t.pauses_closed, t.pauses) << "worst rest: " << t.worst_pause;
  std::printf("bilabials %d, worst gap %.2f mm; labiodentals %d, worst %.2f mm; AA %.1f mm; line ends %d / %d closed\n",
              t.bilabials, t.worst_bilabial_gap, t.labiodentals, t.worst_labiodental,
              bench::LipSyncTally::mean(t.vowel_opening.at("AA")), t.pauses_closed, t.pauses);
}

// JALI's energy: the same lines said 20 dB softer open less, and their bilabials still close.
TEST_P(LipSync, ASofterLineOpensLessAndStillCloses) {
  const bench::LipSyncTally loud = run(GetParam()), soft = run(GetParam(), 0.1f);
  const double aa_loud = bench::LipSyncTally::mean(loud.vowel_opening.at("AA"));
  const double aa_soft = bench::LipSyncTally::mean(soft.vowel_opening.at("AA"));
  std::printf("AA: %.1f mm as flite says it, %.1f mm 20 dB softer\n", aa_loud, aa_soft);
  EXPECT_LT(aa_soft, 0.85 * aa_loud);
  EXPECT_EQ(soft.bilabials_closed, soft.bilabials) << "worst: " << soft.worst_bilabial_gap << " mm";
  EXPECT_EQ(soft.labiodentals_touching, soft.labiodentals) << "worst: " << soft.worst_labiodental << " mm";
}

INSTANTIATE_TEST_SUITE_P(VoicesAndRates, LipSync,
                         ::testing::Values(Case{"slt", 30}, Case{"kal16", 30}, Case{"slt", 60}, Case{"kal16", 60}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.voice) + "_" + std::to_string(int(i.param.fps)) + "fps";
                         });

}  // namespace
}  // namespace persona

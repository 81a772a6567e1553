// The voice's energy (voice_energy.h) on audio made here: harmonic "vowels" of known pitch and level,
// noise for whispered ones, and what the animation stage does with the scales.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "persona/tracker/animation.h"
#include "persona/tracker/voice_energy.h"

using namespace persona;
using namespace persona::animation;

namespace {

constexpr int kRate = 16000;

const PhonemeMap& bundled() {
  static const PhonemeMap m =
      load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  return m;
}

// A line built segment by segment: each a phone (one word per vowel and its consonants around it) with
// its audio: a voiced sound (harmonics of f0, amplitude `level`), noise (f0 = 0) or silence (level 0).
struct Line {
  std::vector<float> audio;
  Alignment alignment;
  std::mt19937 rng{7};

  void add(const char* phone, double seconds, double level, double f0, bool new_word = false) {
    const double start = double(audio.size()) / kRate;
    const auto n = static_cast<std::size_t>(seconds * kRate);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = double(audio.size()) / kRate;
      double v = 0.0;
      if (f0 > 0.0) {
        for (int k = 1; k * f0 < 3500.0; ++k) v += std::sin(2.0 * std::numbers::pi * k * f0 * t) / k;
        v *= 0.6;
      } else {
        v = 0.4 * noise(rng);
      }
      audio.push_back(static_cast<float>(level * v));
    }
    const double end = double(audio.size()) / kRate;
    alignment.phones.push_back({phone, start, end});
    if (std::string_view(phone) == "SIL") return;
    if (new_word || alignment.words.empty()) alignment.words.push_back({"w", start, end});
    alignment.words.back().end = end;
  }
};

}  // namespace

TEST(VoiceEnergy, FindsThePitchOfVoicedVowelsAndNoneInNoise) {
  for (double f0 : {85.0, 120.0, 180.0, 260.0}) {
    Line line;
    line.add("SIL", 0.2, 0.0, 0.0);
    line.add("AA", 0.2, 0.3, f0, true);
    line.add("S", 0.1, 0.05, 0.0);
    line.add("IY", 0.15, 0.3, 0.0, true);  // whispered
    line.add("SIL", 0.2, 0.0, 0.0);
    auto e = measure_voice_energy(line.audio, kRate, line.alignment);
    ASSERT_TRUE(e.ok()) << e.error().describe();
    ASSERT_EQ(e->syllables.size(), 2u);
    EXPECT_NEAR(e->syllables[0].f0_hz, f0, 0.02 * f0);
    EXPECT_EQ(e->syllables[1].f0_hz, 0.0) << "noise has no pitch";
    EXPECT_NEAR(e->line_f0_hz, f0, 0.02 * f0);
  }
}

TEST(VoiceEnergy, LouderAndHigherSyllablesOpenWiderAndTheirConsonantsFollow) {
  Line line;
  line.add("SIL", 0.2, 0.0, 0.0);
  line.add("B", 0.06, 0.02, 0.0, true);
  line.add("AA", 0.2, 0.1, 120.0);
  line.add("T", 0.06, 0.02, 0.0);
  line.add("AA", 0.2, 0.3, 120.0, true);  // +9.5 dB
  line.add("D", 0.06, 0.02, 0.0);
  line.add("AA", 0.2, 0.1, 120.0, true);
  line.add("AA", 0.2, 0.1, 160.0, true);  // +5 semitones
  line.add("SIL", 0.2, 0.0, 0.0);
  const VoiceEnergyConfig c;
  auto e = measure_voice_energy(line.audio, kRate, line.alignment, c);
  ASSERT_TRUE(e.ok()) << e.error().describe();
  ASSERT_EQ(e->syllables.size(), 4u);
  const auto& s = e->syllables;
  EXPECT_NEAR(s[1].level_db - s[0].level_db, 20 * std::log10(3.0), 0.2);
  // Relative to the line (its median syllable is a quiet one), times the line's own level's factor.
  const double line_jaw = 1.0 + c.line_jaw_per_db * std::clamp(e->line_db - c.nominal_db, -c.line_range_db, c.line_range_db);
  EXPECT_NEAR(s[0].scale.jaw, line_jaw, 1e-3);
  EXPECT_NEAR(s[1].scale.jaw - s[0].scale.jaw, c.jaw_per_db * (s[1].level_db - s[0].level_db) * line_jaw, 1e-3);
  EXPECT_GT(s[1].scale.lips, s[0].scale.lips + 0.1);
  EXPECT_NEAR(s[0].scale.jaw, s[2].scale.jaw, 1e-3);
  const double semitones = 12 * std::log2(160.0 / 120.0);
  EXPECT_NEAR(s[3].scale.jaw - s[2].scale.jaw, c.jaw_per_semitone * semitones * line_jaw, 0.01);
  // Each consonant takes its word's vowel: B and T the first, D the second word's.
  const auto& p = e->phones;
  EXPECT_EQ(p[0].jaw, 1.0);  // silence
  EXPECT_DOUBLE_EQ(p[1].jaw, s[0].scale.jaw);
  EXPECT_DOUBLE_EQ(p[3].jaw, s[0].scale.jaw);
  EXPECT_DOUBLE_EQ(p[5].jaw, s[1].scale.jaw);
}

TEST(VoiceEnergy, AWhisperedLineMovesLessThanAShoutedOne) {
  auto line_at = [](double level, bool voiced) {
    Line line;
    line.add("SIL", 0.2, 0.0, 0.0);
    for (const char* v : {"AA", "EH", "AO"}) line.add(v, 0.2, level, voiced ? 140.0 : 0.0, true);
    line.add("SIL", 0.2, 0.0, 0.0);
    return line;
  };
  const VoiceEnergyConfig c;
  Line shouted = line_at(0.5, true), normal = line_at(0.12, true), whispered = line_at(0.03, false);
  auto es = measure_voice_energy(shouted.audio, kRate, shouted.alignment);
  auto en = measure_voice_energy(normal.audio, kRate, normal.alignment);
  auto ew = measure_voice_energy(whispered.audio, kRate, whispered.alignment);
  ASSERT_TRUE(es.ok() && en.ok() && ew.ok());
  EXPECT_GT(es->phones[1].jaw, en->phones[1].jaw + 0.1);
  EXPECT_LT(ew->phones[1].jaw, en->phones[1].jaw - 0.2);
  EXPECT_GE(ew->phones[1].jaw, c.min_scale);

  // Through the animation stage: the shouted AA opens the jaw more than the whispered one.
  AnimationConfig cfg;
  auto loud = animate_speech(shouted.alignment, bundled(), cfg, shouted.audio, kRate);
  auto soft = animate_speech(whispered.alignment, bundled(), cfg, whispered.audio, kRate);
  cfg.voice_energy = false;
  auto plain = animate_speech(whispered.alignment, bundled(), cfg, whispered.audio, kRate);
  ASSERT_TRUE(loud.ok() && soft.ok() && plain.ok());
  auto peak_jaw = [](const std::vector<FaceState>& f) {
    double m = 0;
    for (const FaceState& s : f) m = std::max(m, double(s.unit(Unit::jawOpen)));
    return m;
  };
  EXPECT_GT(peak_jaw(*loud), peak_jaw(*plain) + 0.05);
  EXPECT_LT(peak_jaw(*soft), peak_jaw(*plain) - 0.1);
}

TEST(VoiceEnergy, ClosuresKeepFullStrengthAndScalesReachTheTarget) {
  Alignment a;
  a.phones = {{"SIL", 0.0, 0.3}, {"AA", 0.3, 0.5}, {"B", 0.5, 0.6}, {"AA", 0.6, 0.8}, {"SIL", 0.8, 1.1}};
  const std::vector<ArticulationScale> weak(a.phones.size(), ArticulationScale{0.4, 0.4});
  auto full = Coarticulator::create(a).value();
  auto soft = Coarticulator::create(a, {}, weak).value();
  const ChannelVector b_full = phoneme_target(bundled(), full.weights(0.55));
  const ChannelVector b_soft = phoneme_target(bundled(), soft.weights(0.55));
  EXPECT_LT((b_full - b_soft).cwiseAbs().maxCoeff(), 1e-9) << "in the middle of B nothing is scaled";
  const ChannelVector v_full = phoneme_target(bundled(), full.weights(0.35));
  const ChannelVector v_soft = phoneme_target(bundled(), soft.weights(0.35));
  const auto jaw = static_cast<Eigen::Index>(Unit::jawOpen);
  EXPECT_NEAR(v_soft[jaw], 0.4 * v_full[jaw], 1e-6) << "in the middle of AA the jaw is scaled";
  // Above 1 the target saturates at 1.
  const std::vector<ArticulationScale> strong(a.phones.size(), ArticulationScale{5.0, 5.0});
  auto loud = Coarticulator::create(a, {}, strong).value();
  EXPECT_DOUBLE_EQ(phoneme_target(bundled(), loud.weights(0.35))[jaw], 1.0);
}

TEST(VoiceEnergy, RejectsBadInput) {
  Line line;
  line.add("AA", 0.2, 0.2, 120.0, true);
  EXPECT_EQ(measure_voice_energy(line.audio, 4000, line.alignment).error().code, ErrorCode::invalid_argument);
  VoiceEnergyConfig bad;
  bad.min_scale = 0.0;
  EXPECT_EQ(measure_voice_energy(line.audio, kRate, line.alignment, bad).error().code, ErrorCode::invalid_argument);
  auto nan = line.audio;
  nan[100] = std::numeric_limits<float>::quiet_NaN();
  auto e = measure_voice_energy(nan, kRate, line.alignment);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().where.find("sample 100"), std::string::npos);
  // Scales of another count than the phones, or negative.
  EXPECT_EQ(Coarticulator::create(line.alignment, {}, std::vector<ArticulationScale>(2)).error().code,
            ErrorCode::invalid_argument);
  EXPECT_EQ(Coarticulator::create(line.alignment, {}, std::vector<ArticulationScale>{{-1.0, 1.0}}).error().code,
            ErrorCode::invalid_argument);
  // Empty audio or no vowels: every phone at the line's own scale, no error.
  Alignment consonants;
  consonants.phones = {{"S", 0.0, 0.1}, {"T", 0.1, 0.2}};
  auto none = measure_voice_energy(std::vector<float>{}, kRate, consonants);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->phones.size(), 2u);
  EXPECT_TRUE(none->syllables.empty());
}

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "persona/tracker/synth.h"
#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/phoneme_map.h"

using namespace persona;
using namespace persona::synth;
using namespace persona::scoring;

TEST(Synth, FliteGivesContiguousCmuPhonesCoveringTheAudio) {
  for (const char* voice : {"kal", "slt"}) {
    auto u = synthesize("The cat sat on the mat.", voice, 16000);
    ASSERT_TRUE(u.ok()) << u.error().describe();
    EXPECT_EQ(u->sample_rate, 16000);
    EXPECT_GT(u->duration(), 0.8);
    EXPECT_LT(u->duration(), 4.0);
    ASSERT_FALSE(u->phones.empty());
    EXPECT_EQ(u->phones.front().phone, "SIL");
    EXPECT_DOUBLE_EQ(u->phones.front().start, 0.0);
    EXPECT_NEAR(u->phones.back().end, u->duration(), 0.02);
    for (std::size_t i = 0; i < u->phones.size(); ++i) {
      const auto& p = u->phones[i];
      EXPECT_TRUE(animation::phone_column(p.phone).has_value()) << p.phone;
      EXPECT_GT(p.end, p.start);
      if (i > 0) {
        EXPECT_DOUBLE_EQ(p.start, u->phones[i - 1].end);
      }
    }
    // "the cat sat on the mat": DH AH K AE T S AE T AA N DH AH M AE T (flite's lexicon).
    std::vector<std::string> names;
    for (const auto& p : speech_phones(u->phones)) names.push_back(p.phone);
    const std::vector<std::string> expected = {"DH", "AH", "K", "AE", "T", "S", "AE", "T", "AA", "N", "DH", "AH", "M", "AE", "T"};
    const auto path = edit_path(expected, names);
    EXPECT_LE(path.substitutions + path.deletions + path.insertions, 2u) << voice;
    // The speech is audible where the phones say so.
    double speech = 0, silence = 0;
    std::size_t ns = 0, nq = 0;
    for (const auto& p : u->phones) {
      for (auto i = static_cast<std::size_t>(p.start * 16000); i < static_cast<std::size_t>(p.end * 16000) && i < u->samples.size(); ++i) {
        (p.phone == "SIL" ? silence : speech) += u->samples[i] * u->samples[i];
        ++(p.phone == "SIL" ? nq : ns);
      }
    }
    EXPECT_GT(speech / static_cast<double>(ns), 10.0 * silence / static_cast<double>(std::max<std::size_t>(nq, 1)));
  }
  EXPECT_FALSE(synthesize("hello", "nobody").ok());
}

// The same text and voice give the same samples whatever was synthesised before (slt's excitation
// noise comes from rand()).
TEST(Synth, SameTextSameSpeechAfterOtherSynthesis) {
  const std::string text = "The birch canoe slid on the smooth planks.";
  for (const char* voice : {"slt", "kal16"}) {
    auto a = synthesize(text, voice, 16000);
    ASSERT_TRUE(a);
    ASSERT_TRUE(synthesize("Glue the sheet to the dark blue background.", "kal", 8000));
    ASSERT_TRUE(synthesize("Rice is often served in round bowls.", voice, 16000));
    auto b = synthesize(text, voice, 16000);
    ASSERT_TRUE(b);
    EXPECT_EQ(a->samples, b->samples) << voice;
  }
}

TEST(Synth, NoiseHitsTheRequestedSnr) {
  auto clean = synthesize("A cold wind blew across the frozen lake.", "slt").value();
  auto noisy = clean;
  add_noise(noisy, 20.0, 42);
  double ps = 0, pn = 0;
  std::size_t n = 0;
  for (const auto& p : clean.phones) {
    if (p.phone == "SIL") continue;
    for (auto i = static_cast<std::size_t>(p.start * 16000); i < static_cast<std::size_t>(p.end * 16000); ++i) {
      ps += clean.samples[i] * clean.samples[i];
      const double d = noisy.samples[i] - clean.samples[i];
      pn += d * d;
      ++n;
    }
  }
  ASSERT_GT(n, 1000u);
  EXPECT_NEAR(10.0 * std::log10(ps / pn), 20.0, 0.5);
  auto again = clean;
  add_noise(again, 20.0, 42);
  EXPECT_EQ(again.samples, noisy.samples) << "deterministic for a seed";
}

// On flite's own phone timings (real durations, down to ~35 ms), every bilabial and labiodental
// reaches most of its shape inside its interval at 30 fps, despite the smoothing term.
TEST(Synth, ClosuresAreReachedOnSyntheticSpeechTimings) {
  const auto map = animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  const char* sentences[] = {"She packed two sandwiches and an apple for lunch.", "The baker sold fresh bread every morning at six.",
                             "My sister plays the violin in the school band.", "Bright stars filled the sky over the desert.",
                             "A small boat drifted down the wide river.", "He fixed the broken chair with glue and a clamp."};
  std::size_t checked = 0;
  for (const char* text : sentences) {
    auto u = synthesize(text, "kal").value();
    Alignment a;
    a.phones = u.phones;
    const auto frames = animation::animate(a, map, {}, u.duration()).value();
    for (const auto& p : u.phones) {
      const bool bilabial = p.phone == "P" || p.phone == "B" || p.phone == "M";
      const bool labiodental = p.phone == "F" || p.phone == "V";
      if (!bilabial && !labiodental) continue;
      const std::size_t j = *animation::phone_column(p.phone);
      const Unit key = bilabial ? Unit::chinLowerRaise : Unit::lipsLowerClose;
      float best = 0, min_jaw = 1;
      for (const auto& f : frames) {
        if (f.time_s < p.start || f.time_s > p.end) continue;
        best = std::max(best, f.unit(key));
        min_jaw = std::min(min_jaw, f.unit(Unit::jawOpen));
      }
      EXPECT_GE(best, 0.55 * map.at(j, key)) << p.phone << " at " << p.start << " in '" << text << "'";
      EXPECT_LE(min_jaw, 0.2f) << p.phone << " at " << p.start;
      ++checked;
    }
  }
  EXPECT_GE(checked, 12u);
}

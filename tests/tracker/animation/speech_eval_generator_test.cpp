#include <gtest/gtest.h>

#include <cmath>

#include "generator.h"
#include "metrics.h"
#include "persona/tracker/phoneme_map.h"

using namespace persona;
using namespace persona::speech_eval;

TEST(SpeechEvalGenerator, FliteGivesContiguousCmuPhonesCoveringTheAudio) {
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

TEST(SpeechEvalGenerator, NoiseHitsTheRequestedSnr) {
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

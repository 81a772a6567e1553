// Transcript mode on audio longer than one alignment: pieces cut at pauses, the script anchored to
// them by recognition, each piece aligned to its slice (flite speech with exact truth).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "persona/core/log.h"
#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/synth.h"

namespace persona {
namespace {

const char* const kLines[] = {
    "The little boat drifted slowly toward the rocky shore.",
    "Please put the blue folder on the top shelf.",
    "A warm breeze carried the smell of fresh bread.",
    "He counted the coins twice before paying the driver.",
    "The children laughed at the clumsy puppy.",
    "Our train leaves the station at seven sharp.",
    "She painted the old fence a bright shade of green.",
    "Thick fog rolled in over the quiet harbour.",
};
constexpr std::size_t kCount = sizeof(kLines) / sizeof(kLines[0]);

struct LongSpeech {
  AudioClip clip;
  std::vector<TimedPhone> truth;
};

// The lines spoken one after another with 0.6 s pauses, faint noise throughout (40 dB SNR).
const LongSpeech& long_speech() {
  static const LongSpeech s = [] {
    synth::SynthUtterance all;
    all.sample_rate = kSpeechRate;
    const std::size_t pause = kSpeechRate * 6 / 10;
    for (const char* line : kLines) {
      auto u = synth::synthesize(line, "slt", kSpeechRate);
      if (!u) throw Exception(u.error());
      const double offset = static_cast<double>(all.samples.size()) / kSpeechRate;
      for (auto p : u->phones) all.phones.push_back({p.phone, p.start + offset, p.end + offset});
      all.samples.insert(all.samples.end(), u->samples.begin(), u->samples.end());
      const double gap_start = static_cast<double>(all.samples.size()) / kSpeechRate;
      all.samples.insert(all.samples.end(), pause, 0.0f);
      all.phones.push_back({"SIL", gap_start, static_cast<double>(all.samples.size()) / kSpeechRate});
    }
    synth::add_noise(all, 40.0, 7);
    auto clip = convert_audio(all.samples, kSpeechRate, 1);
    if (!clip) throw Exception(clip.error());
    return LongSpeech{std::move(clip.value()), all.phones};
  }();
  return s;
}

SpeechEngine& engine() {
  static SpeechEngine e = [] {
    if (std::getenv("PERSONA_TEST_DEBUG")) set_log_level(LogLevel::debug);
    SpeechConfig cfg;
    cfg.max_utterance_s = 8.0;  // ~30 s of speech: four or more pieces
    auto r = SpeechEngine::create(cfg);
    if (!r) throw Exception(r.error());
    return std::move(r.value());
  }();
  return e;
}

std::string script(std::size_t replace = kCount, const char* with = "") {
  std::string s;
  for (std::size_t i = 0; i < kCount; ++i) s += std::string(i == replace ? with : kLines[i]) + " ";
  return s;
}

TEST(LongScript, PiecesAlignAsExactlyAsShortAudio) {
  const LongSpeech& s = long_speech();
  ASSERT_GT(s.clip.duration(), 2 * engine().config().max_utterance_s);
  AlignReport rep;
  auto a = engine().align_transcript(s.clip, script(), &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.script_mismatch);
  EXPECT_FALSE(rep.used_recognition);
  EXPECT_EQ(rep.route.find("recognition"), std::string::npos) << rep.route;
  std::vector<std::string> got;
  for (const auto& w : a->words) got.push_back(w.word);
  EXPECT_EQ(got, normalize_text(script()));
  const scoring::PhoneScore sc = scoring::score_phones(s.truth, a->phones);
  std::printf("long script (%.1f s, route %s): PER %.1f%%, %.1f%% of %zu boundaries within 20 ms\n", s.clip.duration(),
              rep.route.c_str(), 100 * sc.per(), 100 * sc.boundary_share(), sc.boundaries);
  // The bounds of the short-audio transcript test (Speech.TranscriptBoundariesOnFliteSpeech).
  EXPECT_LE(sc.per(), 0.02);  // measured 0.8% (2 of 251 phones); a one-word slip adds ~1%
  EXPECT_GE(sc.boundary_share(), 0.80);
  EXPECT_NEAR(a->phones.back().end, s.clip.duration(), 1e-6);
}

TEST(LongScript, AWrongLineFallsBackToRecognitionThereOnly) {
  const LongSpeech& s = long_speech();
  AlignReport rep;
  auto a = engine().align_transcript(s.clip, script(4, "Nobody expected the weather to change so quickly that day."), &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_TRUE(rep.script_mismatch);
  EXPECT_TRUE(rep.used_recognition);
  ASSERT_FALSE(rep.warnings.empty());
  EXPECT_NE(rep.warnings.front().find("does not match the audio at"), std::string::npos) << rep.warnings.front();
  // Lines well away from the wrong one are still the script's, aligned.
  const auto head = normalize_text(std::string(kLines[0]) + " " + kLines[1] + " " + kLines[2]);
  const auto tail = normalize_text(std::string(kLines[6]) + " " + kLines[7]);
  ASSERT_GE(a->words.size(), head.size() + tail.size());
  for (std::size_t i = 0; i < head.size(); ++i) EXPECT_EQ(a->words[i].word, head[i]) << i;
  for (std::size_t i = 0; i < tail.size(); ++i)
    EXPECT_EQ(a->words[a->words.size() - tail.size() + i].word, tail[i]) << i;
}

}  // namespace
}  // namespace persona

// Speaker profiles: recognition of a flite voice before and after learning it, and bad calls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/synth.h"

namespace persona {
namespace {

// Lines a speaker profile learns from, none of them among the test sentences.
const char* const kTrainingLines[] = {
    "Keep your head down and follow me through the old mill.",
    "I told you the bridge would not hold, but nobody listens to me.",
    "We have three hours until the caravan leaves the valley.",
    "If the captain asks, you never saw me near the harbour.",
    "Bring the lantern closer so I can read what is written here.",
    "The guards change at midnight, and that is our only chance.",
    "My brother went north last winter and never came back.",
    "There is a reward for anyone who finds the missing miners.",
    "The storm is getting worse, so we should find shelter soon.",
    "Listen carefully, because I am only going to say this once.",
    "The map shows a cave behind the waterfall on the eastern ridge.",
    "Hurry up, the ship is about to leave without us.",
};
const char* const kTestSentences[] = {
    "The old barn stood at the end of a muddy road.",
    "She packed two sandwiches and an apple for lunch.",
    "A thin layer of ice covered the frozen lake.",
    "The children laughed at the clown with the red nose.",
    "He fixed the broken chair with a bit of glue.",
    "Please close the window before the rain comes in.",
    "The baker sold every loaf before noon.",
    "My neighbour grows tomatoes behind her garage.",
};

AudioClip speak(const char* text, std::vector<TimedPhone>* truth = nullptr) {
  auto u = synth::synthesize(text, "slt", kSpeechRate);
  if (!u) throw Exception(u.error());
  if (truth) *truth = u->phones;
  auto c = convert_audio(u->samples, u->sample_rate, 1);
  if (!c) throw Exception(c.error());
  return std::move(c.value());
}

TEST(Speaker, ProfileLowersRecognitionErrorsOnItsVoice) {
  auto engine = SpeechEngine::create();
  ASSERT_TRUE(engine) << engine.error().describe();
  std::vector<AudioClip> lines;
  std::vector<std::string> scripts;
  for (const char* l : kTrainingLines) {
    lines.push_back(speak(l));
    scripts.emplace_back(l);
  }
  std::vector<AudioClip> tests;
  std::vector<std::vector<TimedPhone>> truths;
  for (const char* s : kTestSentences) {
    truths.emplace_back();
    tests.push_back(speak(s, &truths.back()));
  }
  auto run = [&](std::vector<std::string>* texts) {
    scoring::PhoneScore total;
    for (std::size_t i = 0; i < tests.size(); ++i) {
      auto a = engine->recognize(tests[i]);
      EXPECT_TRUE(a) << a.error().describe();
      if (!a) continue;
      total += scoring::score_phones(truths[i], a->phones, 0.02);
      std::string t;
      for (const auto& w : a->words) t += w.word + " ";
      texts->push_back(t);
    }
    return total.per();
  };
  std::vector<std::string> before, adapted, after;
  const double per_before = run(&before);

  auto profile = engine->learn_speaker(lines, scripts);
  ASSERT_TRUE(profile) << profile.error().describe();
  EXPECT_EQ(profile->lines, lines.size());
  EXPECT_GT(profile->frames, 2000);  // ~12 lines of ~3 s of speech
  ASSERT_TRUE(engine->set_speaker(*profile));
  const double per_adapted = run(&adapted);
  std::printf("recognition PER on slt: %.1f%% speaker-independent, %.1f%% with a profile from %zu lines (%.0f s)\n",
              100 * per_before, 100 * per_adapted, profile->lines, profile->frames * 0.01);
  // Measured 16.9% -> 10.1% (40% fewer errors; seeded flite speech). A profile must still remove a
  // quarter of them.
  EXPECT_LT(per_adapted, 0.75 * per_before);

  // Back to the speaker-independent model: exactly the first run's words again.
  ASSERT_TRUE(engine->set_speaker(std::nullopt));
  run(&after);
  EXPECT_EQ(after, before);
}

TEST(Speaker, LinesThatDoNotFitAreSkippedAndBadCallsAreErrors) {
  auto engine = SpeechEngine::create();
  ASSERT_TRUE(engine) << engine.error().describe();
  std::vector<AudioClip> lines{speak(kTrainingLines[0]), speak(kTrainingLines[1]), speak(kTrainingLines[2])};
  AudioClip silent = lines[0];
  std::fill(silent.samples.begin(), silent.samples.end(), 0.0f);
  lines.push_back(silent);
  // The second line gets another line's script; the silent one has nothing to learn from.
  std::vector<std::string> scripts{kTrainingLines[0], kTestSentences[3], kTrainingLines[2], kTrainingLines[3]};
  auto profile = engine->learn_speaker(lines, scripts);
  ASSERT_TRUE(profile) << profile.error().describe();
  EXPECT_EQ(profile->lines, 2u);

  auto mismatched = engine->learn_speaker(lines, {kTrainingLines[0]});
  ASSERT_FALSE(mismatched);
  EXPECT_EQ(mismatched.error().code, ErrorCode::invalid_argument);
  auto none = engine->learn_speaker({silent}, {kTrainingLines[0]});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::invalid_data);
  auto empty = engine->set_speaker(SpeakerProfile{});
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().code, ErrorCode::invalid_argument);
  // A profile in effect still recognises, and a garbled one is refused without harm.
  ASSERT_TRUE(engine->set_speaker(*profile));
  auto a = engine->recognize(lines[2]);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(a->words.empty());
  SpeakerProfile garbled = *profile;
  garbled.transform.resize(garbled.transform.size() / 2);
  for (const SpeakerProfile& bad : {garbled, SpeakerProfile{"1\n3\nnot numbers", 0, 0}}) {
    auto r = engine->set_speaker(bad);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
    EXPECT_NE(r.error().describe().find("speaker profile"), std::string::npos) << r.error().describe();
  }
  auto b = engine->recognize(lines[2]);  // the good profile is still in effect
  ASSERT_TRUE(b) << b.error().describe();
  EXPECT_EQ(b->words.size(), a->words.size());
  ASSERT_TRUE(engine->set_speaker(std::nullopt));
  auto c = engine->recognize(lines[2]);
  ASSERT_TRUE(c) << c.error().describe();
}

}  // namespace
}  // namespace persona

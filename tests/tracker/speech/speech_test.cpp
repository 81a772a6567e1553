// Speech modes on flite speech with exact truth (real models, no mocks).
#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "flite_speech.h"
#include "persona/core/log.h"
#include "persona/tracker/speech.h"

namespace persona {
namespace {

const char* const kSentences[] = {
    "The birch canoe slid on the smooth planks.",
    "Glue the sheet to the dark blue background.",
    "It's easy to tell the depth of a well.",
    "These days a chicken leg is a rare dish.",
    "The juice of lemons makes fine punch.",
    "Rice is often served in round bowls.",
    "The box was thrown beside the parked truck.",
    "The hogs were fed chopped corn and garbage.",
    "Four hours of steady work faced us.",
    "A large size in stockings is hard to sell.",
};

SpeechEngine& engine() { return test::default_engine(); }

std::string joined_words(const Alignment& a) {
  std::string s;
  for (const auto& w : a.words) s += (s.empty() ? "" : " ") + w.word;
  return s;
}

void expect_contiguous(const Alignment& a, double duration) {
  ASSERT_FALSE(a.phones.empty());
  EXPECT_NEAR(a.phones.front().start, 0.0, 1e-9);
  EXPECT_NEAR(a.phones.back().end, duration, 0.011);
  for (std::size_t i = 0; i < a.phones.size(); ++i) {
    EXPECT_LT(a.phones[i].start, a.phones[i].end) << i;
    EXPECT_TRUE(phone_index(a.phones[i].phone).has_value()) << a.phones[i].phone;
    if (i) {
      EXPECT_NEAR(a.phones[i].start, a.phones[i - 1].end, 1e-9) << i;
    }
  }
}

TEST(Speech, InternalAlignmentLayoutHolds) {
  // Debian's 0.8+5prealpha matches the r13216 layout; if this fails the grammar route is in use.
  EXPECT_TRUE(engine().internal_alignment_available());
}

TEST(Speech, TranscriptBoundariesWithin20ms) {
  test::BoundaryScore total;
  for (const char* voice : {"slt", "kal"}) {
    for (const char* text : kSentences) {
      auto s = test::speak(text, voice);
      AudioClip clip = test::to_clip(s);
      AlignReport rep;
      auto a = engine().align_transcript(clip, text, &rep);
      ASSERT_TRUE(a) << a.error().describe();
      EXPECT_FALSE(rep.script_mismatch) << text << " gap " << rep.score_gap_per_frame;
      expect_contiguous(*a, clip.duration());
      auto sc = test::score_boundaries(s.phones, a->phones, 0.020);
      EXPECT_LT(rep.unaligned_speech, 0.1) << text;
      std::printf("%s | %s: %s gap %.0f, %zu/%zu within 20 ms, PER %.3f, offset %+.1f ms\n", voice, text,
                  rep.route.c_str(), rep.score_gap_per_frame, sc.within, sc.boundaries, sc.per(), 1000 * sc.mean_signed);
      total.boundaries += sc.boundaries;
      total.within += sc.within;
      total.ref_phones += sc.ref_phones;
      total.errors += sc.errors;
    }
  }
  std::printf("transcript: %.1f%% of %zu boundaries within 20 ms, PER %.1f%%\n", 100 * total.share(), total.boundaries,
              100 * total.per());
  // Measured 83.2% and PER 2.0% (seeded flite speech, so the same on every run here); the margins
  // are for other builds of the libraries.
  EXPECT_GE(total.share(), 0.80);
  EXPECT_LE(total.per(), 0.03);
}

// The first three sentences aligned to their scripts by `e`, each result given to `check`; their
// boundaries within 20 ms of flite's.
template <class Check>
test::BoundaryScore first_sentences(SpeechEngine& e, Check&& check) {
  test::BoundaryScore total;
  for (int k = 0; k < 3; ++k) {
    auto s = test::speak(kSentences[k]);
    AudioClip clip = test::to_clip(s);
    AlignReport rep;
    auto a = e.align_transcript(clip, kSentences[k], &rep);
    if (!a) {
      ADD_FAILURE() << a.error().describe();
      continue;
    }
    SCOPED_TRACE(kSentences[k]);
    check(*a, clip, rep);
    auto sc = test::score_boundaries(s.phones, a->phones, 0.020);
    total.boundaries += sc.boundaries;
    total.within += sc.within;
  }
  return total;
}

TEST(Speech, PublicGrammarRouteWhenInternalIsOff) {
  // The route taken when the layout check fails.
  SpeechConfig cfg;
  cfg.internal_alignment = false;
  auto e = SpeechEngine::create(cfg);
  ASSERT_TRUE(e) << e.error().describe();
  EXPECT_FALSE(e->internal_alignment_available());
  const test::BoundaryScore total = first_sentences(*e, [](const Alignment& a, const AudioClip& clip, const AlignReport& rep) {
    EXPECT_EQ(rep.route, "phone-grammar");
    expect_contiguous(a, clip.duration());
  });
  EXPECT_GE(total.share(), 0.7);
}

// Where the word grammar's beams lose every path (a voice the model scores badly throughout, such
// as speech-dev's falsetto), it runs again with wider ones instead of giving up on the script.
// Narrow beams here make clean speech such a voice: without the retry every sentence falls back.
TEST(Speech, ScriptHoldsWhereTheGrammarsBeamsLoseEveryPath) {
  SpeechConfig cfg;
  cfg.aligner_args = {"-beam", "1e-1", "-pbeam", "1e-1", "-wbeam", "1e-1"};
  auto e = SpeechEngine::create(cfg);
  ASSERT_TRUE(e) << e.error().describe();
  const test::BoundaryScore total = first_sentences(*e, [](const Alignment&, const AudioClip&, const AlignReport& rep) {
    EXPECT_FALSE(rep.used_recognition);
    EXPECT_TRUE(rep.reference_scored) << "a path found with wider beams is always checked against free decoding";
  });
  std::printf("narrow beams: %.1f%% of %zu boundaries within 20 ms\n", 100 * total.share(), total.boundaries);
  EXPECT_GE(total.share(), 0.80);
}

TEST(Speech, MismatchedScriptIsDetectedAndFallsBack) {
  auto s = test::speak(kSentences[0]);
  AudioClip clip = test::to_clip(s);
  AlignReport rep;
  auto a = engine().align_transcript(clip, "The hogs were fed chopped corn and garbage on Wednesday morning.", &rep);
  ASSERT_TRUE(a) << a.error().describe();
  std::printf("mismatch gap %.0f\n", rep.score_gap_per_frame);
  EXPECT_TRUE(rep.script_mismatch);
  EXPECT_TRUE(rep.used_recognition);
  EXPECT_EQ(rep.route, "recognition");
  EXPECT_FALSE(rep.warnings.empty());
  expect_contiguous(*a, clip.duration());
}

TEST(Speech, RecognizesClearSentence) {
  auto s = test::speak("Glue the sheet to the dark blue background.");
  AudioClip clip = test::to_clip(s);
  auto a = engine().recognize(clip);
  ASSERT_TRUE(a) << a.error().describe();
  std::printf("recognised: %s\n", joined_words(*a).c_str());
  EXPECT_NE(joined_words(*a).find("dark blue background"), std::string::npos) << joined_words(*a);
  expect_contiguous(*a, clip.duration());
  for (const auto& w : a->words) {
    EXPECT_GE(w.confidence, 0.0);
    EXPECT_LE(w.confidence, 1.0);
    EXPECT_LT(w.start, w.end);
  }
}

// The recogniser loaded at start-up decodes as the one made on first use.
TEST(Speech, PreparedRecognitionGivesTheSameWords) {
  AudioClip clip = test::to_clip(test::speak("Glue the sheet to the dark blue background."));
  auto fresh = SpeechEngine::create();
  ASSERT_TRUE(fresh) << fresh.error().describe();
  auto ready = fresh->prepare_recognition();
  ASSERT_TRUE(ready) << ready.error().describe();
  auto a = fresh->recognize(clip);
  auto b = engine().recognize(clip);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(joined_words(*a), joined_words(*b));
  ASSERT_EQ(a->phones.size(), b->phones.size());
  for (std::size_t i = 0; i < a->phones.size(); ++i) EXPECT_DOUBLE_EQ(a->phones[i].start, b->phones[i].start);
}

TEST(Speech, PhoneDecodingGivesPhones) {
  auto s = test::speak(kSentences[0]);
  AudioClip clip = test::to_clip(s);
  auto a = engine().decode_phones(clip);
  ASSERT_TRUE(a) << a.error().describe();
  expect_contiguous(*a, clip.duration());
  EXPECT_TRUE(a->words.empty());
  auto sc = test::score_boundaries(s.phones, a->phones, 0.020);
  std::printf("phones: PER %.3f, %zu/%zu within 20 ms\n", sc.per(), sc.within, sc.boundaries);
  EXPECT_LT(sc.per(), 0.40);  // measured 0.296 on this one sentence
}

TEST(Speech, RecognitionAndPhoneModesOnFliteSpeech) {
  // The figures of docs/speech.md for the two modes without a script.
  test::BoundaryScore rec, ph;
  double audio = 0, rec_cpu = 0, ph_cpu = 0;
  auto add = [](test::BoundaryScore& t, const test::BoundaryScore& x) {
    t.boundaries += x.boundaries;
    t.within += x.within;
    t.ref_phones += x.ref_phones;
    t.errors += x.errors;
  };
  for (const char* voice : {"slt", "kal"}) {
    for (const char* text : kSentences) {
      auto s = test::speak(text, voice);
      AudioClip clip = test::to_clip(s);
      audio += clip.duration();
      auto c0 = std::clock();
      auto r = engine().recognize(clip);
      auto c1 = std::clock();
      auto p = engine().decode_phones(clip);
      auto c2 = std::clock();
      ASSERT_TRUE(r && p);
      rec_cpu += double(c1 - c0) / CLOCKS_PER_SEC;
      ph_cpu += double(c2 - c1) / CLOCKS_PER_SEC;
      add(rec, test::score_boundaries(s.phones, r->phones, 0.020));
      add(ph, test::score_boundaries(s.phones, p->phones, 0.020));
    }
  }
  std::printf("recognize: PER %.1f%%, %.1f%% of %zu boundaries within 20 ms, %.3f x real time (CPU)\n",
              100 * rec.per(), 100 * rec.share(), rec.boundaries, rec_cpu / audio);
  std::printf("phones: PER %.1f%%, %.1f%% of %zu boundaries within 20 ms, %.3f x real time (CPU)\n",
              100 * ph.per(), 100 * ph.share(), ph.boundaries, ph_cpu / audio);
  // Measured: recognition 39.8%, phones 41.0% (20 sentences, two voices). Each is bounded 5 points
  // above its figure. Which of the two is lower is not asserted: 1.2 points on 530 phones is within
  // what one sentence more or less changes.
  EXPECT_LT(rec.per(), 0.45);
  EXPECT_LT(ph.per(), 0.46);
}

TEST(Speech, PartlyWrongScriptStillAligns) {
  // One word differs: the script still fits the audio closely enough to align.
  auto s = test::speak(kSentences[1]);
  AudioClip clip = test::to_clip(s);
  AlignReport rep;
  auto a = engine().align_transcript(clip, "Glue the sheet to the dark red background.", &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.used_recognition) << rep.score_gap_per_frame;
  ASSERT_EQ(a->words.size(), 8u);
  EXPECT_EQ(a->words[6].word, "red");
}

TEST(Speech, ShortScriptForLongSpeechIsAMismatch) {
  // "hi" fits anything with long silences around it; the unaligned speech gives it away.
  auto clip = test::to_clip(test::speak(kSentences[0]));
  AlignReport rep;
  auto a = engine().align_transcript(clip, "hi", &rep);
  ASSERT_TRUE(a) << a.error().describe();
  std::printf("short script: gap %.1f, unaligned %.2f\n", rep.score_gap_per_frame, rep.unaligned_speech);
  EXPECT_TRUE(rep.script_mismatch);
  EXPECT_GT(rep.unaligned_speech, 0.5);
}

TEST(Speech, ScriptWithExtraSentenceIsAMismatch) {
  auto s = test::speak(kSentences[2]);
  AudioClip clip = test::to_clip(s);
  AlignReport rep;
  std::string text = std::string(kSentences[2]) + " " + kSentences[3];
  auto a = engine().align_transcript(clip, text, &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_TRUE(rep.script_mismatch);
  EXPECT_TRUE(rep.used_recognition);
}

TEST(Speech, WordsNotInCmudictUseLetterToSound) {
  const std::string text = "The zorblax canoe slid on the smooth flimbertons.";
  auto s = test::speak(text);
  AudioClip clip = test::to_clip(s);
  AlignReport rep;
  auto a = engine().align_transcript(clip, text, &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.script_mismatch) << rep.score_gap_per_frame;
  ASSERT_EQ(rep.lts_words.size(), 2u);
  EXPECT_EQ(rep.lts_words[0], "zorblax");
  EXPECT_EQ(rep.lts_words[1], "flimbertons");
  ASSERT_EQ(a->words.size(), 8u);
  EXPECT_EQ(a->words[1].word, "zorblax");
  // flite speaks the same LTS pronunciation, so the boundaries hold there too.
  auto sc = test::score_boundaries(s.phones, a->phones, 0.020);
  EXPECT_GE(sc.share(), 0.7);
}

TEST(Speech, SpokenPronunciationVariantIsChosen) {
  // cmudict: wind W AY N D, wind(2) W IH N D; flite says W IH N D. The word grammar must pick the
  // second variant, and the phones must be that variant's.
  const std::string text = "The cold wind blew across the field.";
  auto s = test::speak(text);
  AudioClip clip = test::to_clip(s);
  AlignReport rep;
  auto a = engine().align_transcript(clip, text, &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.script_mismatch);
  ASSERT_EQ(a->words.size(), 7u);
  ASSERT_EQ(a->words[2].word, "wind");
  std::vector<std::string> got;
  for (const auto& p : a->phones)
    if (p.phone != "SIL" && p.start >= a->words[2].start - 1e-9 && p.end <= a->words[2].end + 1e-9) got.push_back(p.phone);
  EXPECT_EQ(got, (std::vector<std::string>{"W", "IH", "N", "D"}));
}

TEST(Speech, CleanMatchingScriptSkipsTheReferencePass) {
  // A script that scores well on its own needs no free phone decoding to be trusted.
  auto s = test::speak(kSentences[4]);
  AudioClip clip = test::to_clip(s);
  AlignReport rep;
  auto a = engine().align_transcript(clip, kSentences[4], &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.script_mismatch);
  EXPECT_FALSE(rep.reference_scored) << rep.score_per_frame;
  EXPECT_GE(rep.score_per_frame, engine().config().reference_below_per_frame);
}

// flite sentences one after another (each with flite's own pauses), truth on the joint clock.
test::FliteSpeech concatenated(const std::vector<std::string>& texts, const std::string& voice, std::string& script) {
  test::FliteSpeech all;
  for (const auto& t : texts) {
    auto s = test::speak(t, voice);
    const double off = double(all.samples.size()) / s.rate;
    all.rate = s.rate;
    all.samples.insert(all.samples.end(), s.samples.begin(), s.samples.end());
    for (auto p : s.phones) all.phones.push_back({p.phone, p.start + off, p.end + off});
    script += (script.empty() ? "" : " ") + t;
  }
  return all;
}

// The ten sentences and the first four again (~35 s, slt): longer than one piece. Made once.
struct FourteenSentences {
  std::vector<std::string> texts;
  std::string script;
  test::FliteSpeech speech;
  AudioClip clip;
};
const FourteenSentences& fourteen_sentences() {
  static const FourteenSentences f = [] {
    FourteenSentences x;
    x.texts.assign(std::begin(kSentences), std::end(kSentences));
    x.texts.insert(x.texts.end(), std::begin(kSentences), std::begin(kSentences) + 4);
    x.speech = concatenated(x.texts, "slt", x.script);
    x.clip = test::to_clip(x.speech);
    return x;
  }();
  return f;
}

TEST(Speech, TranscriptLongerThanOnePieceIsCutAtPauses) {
  // Longer than max_utterance_s: cut at pauses, the pieces aligned apart, boundaries as good as for
  // the sentences aligned one by one.
  const auto& [texts, script, s, clip] = fourteen_sentences();
  ASSERT_GT(clip.duration(), engine().config().max_utterance_s);
  AlignReport rep;
  auto a = engine().align_transcript(clip, script, &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.script_mismatch) << rep.score_per_frame << " " << rep.score_gap_per_frame;
  EXPECT_FALSE(rep.used_recognition);
  EXPECT_EQ(rep.route, "state-alignment");
  EXPECT_TRUE(rep.warnings.empty());
  expect_contiguous(*a, clip.duration());
  EXPECT_EQ(a->words.size(), normalize_text(script).size());
  for (std::size_t i = 1; i < a->words.size(); ++i) EXPECT_GE(a->words[i].start, a->words[i - 1].end - 1e-9) << i;
  auto sc = test::score_boundaries(s.phones, a->phones, 0.020);
  test::BoundaryScore one;
  for (const auto& t : texts) {
    auto u = test::speak(t, "slt");
    auto b = engine().align_transcript(test::to_clip(u), t);
    ASSERT_TRUE(b);
    auto x = test::score_boundaries(u.phones, b->phones, 0.020);
    one.boundaries += x.boundaries;
    one.within += x.within;
    one.ref_phones += x.ref_phones;
    one.errors += x.errors;
  }
  std::printf("long (%.0f s): %.1f%% of %zu boundaries within 20 ms, PER %.1f%%; one by one: %.1f%%, PER %.1f%%\n",
              clip.duration(), 100 * sc.share(), sc.boundaries, 100 * sc.per(), 100 * one.share(), 100 * one.per());
  EXPECT_GE(sc.share(), one.share() - 0.02);
  EXPECT_LE(sc.per(), one.per() + 0.01);
}

TEST(Speech, LongTranscriptWithSmallPiecesAndLetterToSound) {
  // Many pieces (8 s at most) on several threads; a letter-to-sound word must reach every decoder.
  SpeechConfig cfg;
  cfg.max_utterance_s = 8;
  cfg.threads = 2;
  auto e = SpeechEngine::create(cfg);
  ASSERT_TRUE(e) << e.error().describe();
  std::vector<std::string> texts(std::begin(kSentences), std::begin(kSentences) + 6);
  texts.push_back("The zorblax canoe slid on the smooth flimbertons.");
  std::string script;
  auto s = concatenated(texts, "slt", script);
  AudioClip clip = test::to_clip(s);
  AlignReport rep;
  auto a = e->align_transcript(clip, script, &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.used_recognition);
  EXPECT_EQ(rep.lts_words.size(), 2u);
  expect_contiguous(*a, clip.duration());
  EXPECT_EQ(a->words.size(), normalize_text(script).size());
  auto sc = test::score_boundaries(s.phones, a->phones, 0.020);
  std::printf("long, 8 s pieces: %.1f%% of %zu boundaries within 20 ms\n", 100 * sc.share(), sc.boundaries);
  EXPECT_GE(sc.share(), 0.8);
}

TEST(Speech, TenMinuteTranscriptKeepsTimingToTheEnd) {
  // The word grammar spans the whole file: its frame counts must not wrap, and the last sentence's
  // boundaries must be as good as the first's.
  std::vector<std::string> texts;
  while (texts.size() < 240) texts.push_back(kSentences[texts.size() % 10]);
  std::string script;
  auto s = concatenated(texts, "slt", script);
  AudioClip clip = test::to_clip(s);
  ASSERT_GE(clip.duration(), 540.0);
  AlignReport rep;
  const auto c0 = std::clock();
  auto a = engine().align_transcript(clip, script, &rep);
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.used_recognition);
  expect_contiguous(*a, clip.duration());
  ASSERT_EQ(a->words.size(), normalize_text(script).size());
  // The last 20 sentences on their own.
  const double from = a->words[a->words.size() - 160].start - 0.3;
  std::vector<TimedPhone> truth, hyp;
  for (const auto& p : s.phones)
    if (p.start >= from) truth.push_back(p);
  for (const auto& p : a->phones)
    if (p.start >= from) hyp.push_back(p);
  auto sc = test::score_boundaries(truth, hyp, 0.020);
  auto all = test::score_boundaries(s.phones, a->phones, 0.020);
  std::printf("10 min transcript (%.0f s): %.1f%% within 20 ms overall, %.1f%% at the end; %.3f x real time CPU; score %.1f/frame%s\n",
              clip.duration(), 100 * all.share(), 100 * sc.share(), cpu / clip.duration(), rep.score_per_frame,
              rep.reference_scored ? ", reference scored" : "");
  EXPECT_GE(all.share(), 0.8);
  EXPECT_GE(sc.share(), 0.8);
}

TEST(Speech, LongAudioWithWrongScriptIsAMismatch) {
  const AudioClip& clip = fourteen_sentences().clip;
  AlignReport rep;
  std::string wrong;
  for (int k = 0; k < 14; ++k) wrong += std::string(kSentences[(k + 5) % 10]) + " ";
  auto a = engine().align_transcript(clip, wrong, &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_TRUE(rep.script_mismatch);
  EXPECT_TRUE(rep.used_recognition);
}

TEST(Speech, NonAsciiScriptIsTransliteratedWithWarning) {
  const std::string spoken = "The cafe serves a fine creme brulee.";
  auto s = test::speak(spoken);
  AudioClip clip = test::to_clip(s);
  AlignReport rep;
  auto a = engine().align_transcript(clip, "The caf\u00e9 serves a fine cr\u00e8me br\u00fbl\u00e9e. \u2603", &rep);
  ASSERT_TRUE(a) << a.error().describe();
  EXPECT_FALSE(rep.script_mismatch) << rep.score_gap_per_frame;
  ASSERT_FALSE(rep.warnings.empty());  // the snowman has no pronunciation
  ASSERT_EQ(a->words.size(), 7u);
  EXPECT_EQ(a->words[1].word, "cafe");
}

TEST(Speech, EmptyScriptIsAClearError) {
  auto clip = test::to_clip(test::speak("Hello there."));
  for (const char* text : {"", "   ", "?!...", "\u2603"}) {
    auto a = engine().align_transcript(clip, text);
    ASSERT_FALSE(a) << text;
    EXPECT_EQ(a.error().code, ErrorCode::invalid_argument);
  }
}

AudioClip synthetic(double seconds, double amplitude) {
  std::vector<float> s(static_cast<std::size_t>(seconds * kSpeechRate));
  unsigned x = 7;
  for (auto& v : s) {
    x = x * 1664525u + 1013904223u;
    v = static_cast<float>(amplitude * ((x >> 8) / double(1u << 24) * 2.0 - 1.0));
  }
  return std::move(convert_audio(s, kSpeechRate, 1).value());
}

TEST(Speech, PureSilenceGivesNoWords) {
  AudioClip clip = synthetic(3.0, 0.0);
  auto r = engine().recognize(clip);
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_TRUE(r->words.empty());
  expect_contiguous(*r, clip.duration());
  auto p = engine().decode_phones(clip);
  ASSERT_TRUE(p) << p.error().describe();
  expect_contiguous(*p, clip.duration());
  AlignReport rep;
  auto t = engine().align_transcript(clip, "Hello world.", &rep);
  ASSERT_TRUE(t) << t.error().describe();
  EXPECT_TRUE(rep.script_mismatch);
  EXPECT_TRUE(t->words.empty());
}

TEST(Speech, WhiteNoiseDoesNotCrash) {
  AudioClip clip = synthetic(3.0, 0.5);
  auto r = engine().recognize(clip);
  ASSERT_TRUE(r) << r.error().describe();
  expect_contiguous(*r, clip.duration());
  auto p = engine().decode_phones(clip);
  ASSERT_TRUE(p) << p.error().describe();
  expect_contiguous(*p, clip.duration());
  AlignReport rep;
  auto t = engine().align_transcript(clip, kSentences[0], &rep);
  ASSERT_TRUE(t) << t.error().describe();
  EXPECT_TRUE(rep.script_mismatch);
}

TEST(Speech, EmptyClipIsAnError) {
  AudioClip clip;
  EXPECT_FALSE(engine().recognize(clip));
  EXPECT_FALSE(engine().decode_phones(clip));
  EXPECT_FALSE(engine().align_transcript(clip, "hello"));
}

TEST(Speech, TenMinutesKeepTimingToTheEnd) {
  // One sentence repeated with pauses for 10 minutes; the phones of the last repetition must sit
  // where flite put them (int16 frame counts would overflow after 327 s without chunking).
  auto s = test::speak(kSentences[0]);
  AudioClip one = test::to_clip(s);
  const std::size_t gap = kSpeechRate / 2, period = one.samples.size() + gap;
  const std::size_t reps = (10 * 60 * kSpeechRate) / period + 1;
  AudioClip clip;
  clip.samples.reserve(reps * period);
  for (std::size_t r = 0; r < reps; ++r) {
    clip.samples.insert(clip.samples.end(), one.samples.begin(), one.samples.end());
    clip.samples.insert(clip.samples.end(), gap, 0.0f);
  }
  clip.source_duration = clip.duration();
  ASSERT_GE(clip.duration(), 600.0);
  const auto t0 = std::chrono::steady_clock::now();
  auto a = engine().decode_phones(clip);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(a) << a.error().describe();
  expect_contiguous(*a, clip.duration());
  std::printf("10 min phone decoding: %.1f s wall, %zu phones\n", secs, a->phones.size());
  // Truth of the last repetition, shifted to its place.
  const double off = double((reps - 1) * period) / kSpeechRate;
  std::vector<TimedPhone> truth, hyp;
  for (auto p : s.phones) truth.push_back({p.phone, p.start + off, p.end + off});
  for (const auto& p : a->phones)
    if (p.end > off && p.start < off + one.duration()) hyp.push_back(p);
  // The first speech phone of the last repetition starts where flite's does.
  auto first = std::find_if(hyp.begin(), hyp.end(), [](const TimedPhone& p) { return p.phone != "SIL"; });
  ASSERT_NE(first, hyp.end());
  EXPECT_NEAR(first->start, truth[1].start, 0.05);
  auto sc = test::score_boundaries(truth, hyp, 0.020);
  std::printf("10 min phone decoding, last repetition: %zu/%zu boundaries within 20 ms\n", sc.within, sc.boundaries);
  // Measured 27 of 28 (the first repetition's own share); a drift after minutes shows as several misses.
  EXPECT_GE(sc.share(), 0.85);
}


// The same clip and script give the same phones whatever the decoders did before: other audio,
// other modes, letter-to-sound words added to their dictionaries, a noisy clip that runs the
// reference pass.
// The same phones at the same times.
bool same_phones(const Alignment& x, const Alignment& y) {
  if (x.phones.size() != y.phones.size()) return false;
  for (std::size_t i = 0; i < x.phones.size(); ++i)
    if (x.phones[i].phone != y.phones[i].phone || std::abs(x.phones[i].start - y.phones[i].start) > 1e-9) return false;
  return true;
}

TEST(Speech, SameScriptSameResultAfterOtherWork) {
  const AudioClip a = test::to_clip(test::speak(kSentences[3]));
  AudioClip b = test::to_clip(test::speak(kSentences[5], "kal"));
  for (auto& x : b.samples) x *= 0.2f;
  AudioClip noisy = a;
  unsigned seed = 1;
  for (auto& x : noisy.samples) {
    seed = seed * 1103515245u + 12345u;
    x += 0.05f * (static_cast<float>((seed >> 16) & 0x7fff) / 16384.0f - 1.0f);
  }
  auto first = engine().align_transcript(a, kSentences[3]);
  ASSERT_TRUE(first) << first.error().describe();
  auto again = engine().align_transcript(a, kSentences[3]);
  ASSERT_TRUE(again);
  EXPECT_TRUE(same_phones(*first, *again)) << "twice in a row";
  ASSERT_TRUE(engine().align_transcript(b, kSentences[5]));
  ASSERT_TRUE(engine().decode_phones(b));
  ASSERT_TRUE(engine().recognize(b));
  ASSERT_TRUE(engine().align_transcript(a, "These days a zorblax leg is a flimberton dish."));
  AlignReport rep;
  ASSERT_TRUE(engine().align_transcript(noisy, kSentences[3], &rep));
  EXPECT_TRUE(rep.reference_scored) << rep.score_per_frame;
  auto later = engine().align_transcript(a, kSentences[3]);
  ASSERT_TRUE(later);
  EXPECT_TRUE(same_phones(*first, *later)) << "after other audio, modes, LTS words and a referenced noisy clip";
}

// Each clip is its own stream: a clip's phones are exactly those a fresh engine gives it, also
// right after a loud noisy clip on the same decoders (PocketSphinx carries its noise estimate from
// utterance to utterance within a stream).
TEST(Speech, EachClipDecodesAsOnAFreshEngine) {
  SpeechConfig one;
  one.threads = 1;
  auto shared = SpeechEngine::create(one);
  ASSERT_TRUE(shared) << shared.error().describe();
  for (std::size_t k = 0; k < 6; ++k) {
    const AudioClip clip = test::to_clip(test::speak(kSentences[k]));
    AudioClip noisy = clip;
    unsigned seed = static_cast<unsigned>(k) + 1;
    for (auto& x : noisy.samples) {
      seed = seed * 1103515245u + 12345u;
      x += 0.1f * (static_cast<float>((seed >> 16) & 0x7fff) / 16384.0f - 1.0f);
    }
    auto fresh = SpeechEngine::create(one);
    ASSERT_TRUE(fresh) << fresh.error().describe();
    auto ft = fresh->align_transcript(clip, kSentences[k]);
    auto fr = fresh->recognize(clip);
    ASSERT_TRUE(ft && fr);
    ASSERT_TRUE(shared->align_transcript(noisy, kSentences[k]));
    auto st = shared->align_transcript(clip, kSentences[k]);
    ASSERT_TRUE(shared->recognize(noisy));
    auto sr = shared->recognize(clip);
    ASSERT_TRUE(st && sr);
    EXPECT_TRUE(same_phones(*ft, *st)) << "transcript, sentence " << k;
    EXPECT_TRUE(same_phones(*fr, *sr)) << "recognition, sentence " << k;
  }
}

}  // namespace
}  // namespace persona

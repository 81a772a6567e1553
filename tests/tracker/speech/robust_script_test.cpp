// Known-script mode on speech that is not clean read speech: flite phrases with breaths, clicks,
// coughs, hesitations and pauses of seconds spliced between and inside the words, and scripts
// that differ from the audio by a few words. Truth is flite's own phone times, shifted by what was
// spliced in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "flite_speech.h"
#include "persona/core/log.h"
#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/streaming.h"
#include "persona/tracker/synth.h"
#include "script_edits.h"

namespace persona {
namespace {

// Each line in three phrases, spoken apart so that things can be spliced between them.
struct Line {
  const char* phrases[3];
};
const Line kLines[] = {
    {{"The birch canoe", "slid on the smooth", "planks near the shore."}},
    {{"Glue the sheet", "to the dark blue", "background behind it."}},
    {{"Four hours of", "steady work", "faced us all that day."}},
    {{"The juice of lemons", "makes a fine", "punch for the party."}},
};

std::string script_of(const Line& l) { return std::string(l.phrases[0]) + " " + l.phrases[1] + " " + l.phrases[2]; }

// Audio with its truth, built piece by piece.
struct Spliced {
  std::vector<float> samples;
  std::vector<TimedPhone> truth;  // SIL over pauses and non-speech
  std::vector<double> phrase_at;  // where each script phrase starts
  double now() const { return double(samples.size()) / kSpeechRate; }
  void speech(const synth::SynthUtterance& u, bool scripted = true) {
    const double t0 = now();
    if (scripted) phrase_at.push_back(t0);
    for (const auto& p : u.phones) truth.push_back({p.phone, p.start + t0, p.end + t0});
    samples.insert(samples.end(), u.samples.begin(), u.samples.end());
  }
  void nonspeech(const std::vector<float>& x) {
    const double t0 = now();
    samples.insert(samples.end(), x.begin(), x.end());
    truth.push_back({"SIL", t0, now()});
  }
  // Faint noise throughout (45 dB SNR), as a recording has.
  void add_floor(std::uint32_t seed) {
    synth::SynthUtterance u;
    u.samples = std::move(samples);
    u.sample_rate = kSpeechRate;
    u.phones = truth;
    synth::add_noise(u, 45.0, seed);
    samples = std::move(u.samples);
  }
  // `x` inserted at `t` (inside a phone, which it lengthens): later phones move by its length.
  void insert_at(double t, const std::vector<float>& x) {
    const auto at = static_cast<std::size_t>(t * kSpeechRate);
    const double d = double(x.size()) / kSpeechRate;
    const double ta = double(at) / kSpeechRate;
    samples.insert(samples.begin() + static_cast<std::ptrdiff_t>(at), x.begin(), x.end());
    for (auto& p : truth) {
      if (p.start >= ta) p.start += d;
      if (p.end > ta) p.end += d;
    }
  }
};

synth::SynthUtterance say(const std::string& text, const char* voice = "slt") {
  auto u = synth::synthesize(text, voice, kSpeechRate);
  if (!u) throw Exception(u.error());
  return std::move(u.value());
}

// Shaped noise: white noise through a one-pole low-pass (`smooth` in [0, 1)), under a raised
// cosine (`attack` 0.5: symmetric, a breath) or a fast attack and exponential decay (a cough), at
// `rms` (full scale 1).
std::vector<float> noise(double seconds, double rms, double smooth, bool cough, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto n = static_cast<std::size_t>(seconds * kSpeechRate);
  std::vector<float> out(n);
  double y = 0, acc = 0;
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    y = smooth * y + (1 - smooth) * g(rng);
    const double x = double(i) / double(n);
    const double env = cough ? (x < 0.05 ? x / 0.05 : std::exp(-(x - 0.05) * 5)) : 0.5 - 0.5 * std::cos(2 * M_PI * x);
    v[i] = y * env;
    acc += v[i] * v[i];
  }
  const double scale = acc > 0 ? rms / std::sqrt(acc / double(n)) : 0.0;
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(v[i] * scale);
  return out;
}

// A lip-smack-like click: a few ms of a decaying 2 kHz burst.
std::vector<float> click(double peak) {
  std::vector<float> out(kSpeechRate * 6 / 1000);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double t = double(i) / kSpeechRate;
    out[i] = static_cast<float>(peak * std::exp(-t / 0.0015) * std::sin(2 * M_PI * 2000 * t));
  }
  return out;
}

std::vector<float> quiet(double seconds) { return std::vector<float>(static_cast<std::size_t>(seconds * kSpeechRate), 0.0f); }

double speech_rms(const synth::SynthUtterance& u) {
  double acc = 0;
  for (float s : u.samples) acc += double(s) * s;
  return u.samples.empty() ? 0.0 : std::sqrt(acc / double(u.samples.size()));
}

// Line `i` with non-speech between and inside its words: a click inside a vowel of the first
// phrase, then a pause of `pause1` s with a breath in it, then one of `pause2` s with a cough and a
// noise burst; faint noise throughout (45 dB SNR), as a recording has.
Spliced noisy_line(std::size_t i, double pause1, double pause2, const char* voice = "slt") {
  Spliced s;
  const auto p0 = say(kLines[i].phrases[0], voice), p1 = say(kLines[i].phrases[1], voice), p2 = say(kLines[i].phrases[2], voice);
  const double level = speech_rms(p1);
  s.speech(p0);
  s.nonspeech(quiet(0.5 * (pause1 - 0.45)));
  s.nonspeech(noise(0.45, 0.5 * level, 0.6, false, 11 + static_cast<std::uint32_t>(i)));  // a breath
  s.nonspeech(quiet(0.5 * (pause1 - 0.45)));
  s.speech(p1);
  s.nonspeech(quiet(0.4 * (pause2 - 0.55)));
  s.nonspeech(noise(0.3, 1.2 * level, 0.3, true, 23 + static_cast<std::uint32_t>(i)));  // a cough
  s.nonspeech(quiet(0.3 * (pause2 - 0.55)));
  s.nonspeech(noise(0.25, 0.4 * level, 0.0, false, 31 + static_cast<std::uint32_t>(i)));  // a noise burst
  s.nonspeech(quiet(0.3 * (pause2 - 0.55)));
  s.speech(p2);
  // The click inside the first vowel of the first phrase (past its first 20 ms).
  for (const auto& p : s.truth) {
    if (is_vowel(p.phone) && p.end - p.start > 0.06) {
      s.insert_at(p.start + 0.02, click(3.0 * level));
      break;
    }
  }
  s.add_floor(5 + static_cast<std::uint32_t>(i));
  return s;
}

// The line's phrases 0.3 s apart, nothing else: the unmodified line.
Spliced clean_line(std::size_t i, const char* voice = "slt") {
  Spliced s;
  for (std::size_t k = 0; k < 3; ++k) {
    if (k) s.nonspeech(quiet(0.3));
    s.speech(say(kLines[i].phrases[k], voice));
  }
  s.add_floor(5 + static_cast<std::uint32_t>(i));
  return s;
}

// An alignment of `from` moved onto the clock of `to` (the same phrases elsewhere), phrase by
// phrase; what lies between phrases becomes silence.
std::vector<TimedPhone> moved(const std::vector<TimedPhone>& phones, const Spliced& from, const Spliced& to) {
  std::vector<TimedPhone> out;
  for (auto p : phones) {
    std::size_t k = 0;
    while (k + 1 < from.phrase_at.size() && from.phrase_at[k + 1] <= p.start + 1e-6) ++k;
    const double d = to.phrase_at[k] - from.phrase_at[k];
    p.start += d;
    p.end += d;
    if (!out.empty() && p.start > out.back().end + 1e-6) out.push_back({"SIL", out.back().end, p.start});
    out.push_back(p);
  }
  return out;
}

AudioClip clip_of(const Spliced& s) {
  auto c = convert_audio(s.samples, kSpeechRate, 1);
  if (!c) throw Exception(c.error());
  return std::move(c.value());
}

SpeechEngine& engine() { return test::default_engine(); }

std::size_t count_in_audio(const Alignment& a, bool in_audio) {
  return static_cast<std::size_t>(
      std::count_if(a.words.begin(), a.words.end(), [&](const TimedWord& w) { return w.in_audio == in_audio; }));
}

// Adds one score to another.
void add(scoring::PhoneScore& total, const scoring::PhoneScore& s) {
  total.boundaries += s.boundaries;
  total.boundaries_within += s.boundaries_within;
}

// The phones of `s` as a stream with its script has them, pushed in 10 ms chunks.
std::vector<TimedPhone> streamed(const Spliced& s, const std::string& script) {
  static const animation::PhonemeMap map =
      animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  StreamingConfig config;
  config.script = script;
  auto st = AudioStream::create(engine(), map, config);
  if (!st) throw Exception(st.error());
  for (std::size_t b = 0; b < s.samples.size(); b += 160) {
    const std::size_t n = std::min<std::size_t>(160, s.samples.size() - b);
    if (auto ok = st->push(std::span<const float>(s.samples).subspan(b, n), kSpeechRate, 1); !ok) throw Exception(ok.error());
  }
  if (auto ok = st->finish(); !ok) throw Exception(ok.error());
  return st->alignment().phones;
}

// The same noisy lines streamed with their scripts (streaming.h): breaths, coughs and noise between
// the words are absorbed as they are offline, and the boundaries hold against the clean line's stream.
TEST(RobustScript, AStreamedScriptHoldsThroughNoiseAndPauses) {
  scoring::PhoneScore total, truth_noisy, truth_clean;
  const double pauses[][2] = {{1.0, 5.0}, {2.0, 3.0}, {3.0, 1.5}, {1.5, 4.0}};
  for (std::size_t i = 0; i < std::size(kLines); ++i) {
    const Spliced s = noisy_line(i, pauses[i][0], pauses[i][1]);
    const Spliced c = clean_line(i);
    const auto noisy = streamed(s, script_of(kLines[i]));
    const auto clean = streamed(c, script_of(kLines[i]));
    const scoring::PhoneScore sc = scoring::score_phones(moved(clean, c, s), noisy, 0.020);
    const scoring::PhoneScore tn = scoring::score_phones(s.truth, noisy, 0.020);
    const scoring::PhoneScore tc = scoring::score_phones(c.truth, clean, 0.020);
    std::printf("streamed line %zu: PER %.1f%% (clean %.1f%%), %.1f%% of %zu within 20 ms of the clean line's "
                "stream; truth: %.1f%% (clean %.1f%%)\n",
                i, 100 * tn.per(), 100 * tc.per(), 100 * sc.boundary_share(), sc.boundaries,
                100 * tn.boundary_share(), 100 * tc.boundary_share());
    add(total, sc);
    add(truth_noisy, tn);
    add(truth_clean, tc);
  }
  std::printf("streamed noisy lines: %.1f%% of %zu boundaries within 20 ms of the clean lines' stream; truth %.1f%% "
              "(clean %.1f%%)\n",
              100 * total.boundary_share(), total.boundaries, 100 * truth_noisy.boundary_share(),
              100 * truth_clean.boundary_share());
  // Measured 94.0% (truth 84.9%, clean 84.2%): the stream's optional silences take the breaths,
  // coughs and bursts (filler loops of [NOISE] and [SPEECH] there, as offline, changed nothing). The
  // issue's goal for the offline aligner, 85%, holds for the stream too.
  EXPECT_GE(total.boundary_share(), 0.85);
  EXPECT_GE(truth_noisy.boundary_share(), truth_clean.boundary_share() - 0.05);
}

// A streamed script with a word the actor did not say ("quietly" put into each line's script): the
// stream's grammar skips it, and the line's boundaries are those of the right script's stream.
TEST(RobustScript, AStreamedScriptSkipsAWordNotSpoken) {
  scoring::PhoneScore total;
  for (std::size_t i = 0; i < std::size(kLines); ++i) {
    const Spliced c = clean_line(i);
    auto w = normalize_text(script_of(kLines[i]));
    w.insert(w.begin() + 3, "quietly");
    std::string edited;
    for (const auto& x : w) edited += x + " ";
    const auto with_extra = streamed(c, edited);
    const auto clean = streamed(c, script_of(kLines[i]));
    const scoring::PhoneScore sc = scoring::score_phones(clean, with_extra, 0.020);
    std::printf("streamed line %zu with 'quietly' unspoken: %.1f%% of %zu within 20 ms of the right script's stream\n", i,
                100 * sc.boundary_share(), sc.boundaries);
    add(total, sc);
  }
  std::printf("streamed scripts with a word unspoken: %.1f%% of %zu boundaries within 20 ms\n",
              100 * total.boundary_share(), total.boundaries);
  // Measured 100.0% (28.9% before the stream's grammar could skip a word: its phones were forced in).
  EXPECT_GE(total.boundary_share(), 0.85);
}

// "um" and "hmm" the script lacks, streamed: the stream has no hesitation paths, so their sound
// stretches the script's phones next to them. Measured 69.1% of 149 boundaries within 20 ms of the
// clean line's stream (offline, with the robust grammar's hesitation paths: 84.9%). Hesitation loops
// in the stream's grammar were tried: 77.2% here at 1e-10, but real speech lost by them (speech-dev:
// 16.8% of the streamed phones off the offline ones against 13.7%), so the stream has none and this
// guards what it does.
TEST(RobustScript, AStreamedScriptWithHesitations) {
  scoring::PhoneScore total;
  for (std::size_t i = 0; i < std::size(kLines); ++i) {
    Spliced s;
    s.speech(say(kLines[i].phrases[0]));
    s.speech(say("um,"), false);
    s.speech(say(kLines[i].phrases[1]));
    s.speech(say("hmm,"), false);
    s.nonspeech(quiet(1.0));
    s.speech(say(kLines[i].phrases[2]));
    s.add_floor(3);
    const Spliced c = clean_line(i);
    const auto hes = streamed(s, script_of(kLines[i]));
    const auto clean = streamed(c, script_of(kLines[i]));
    const scoring::PhoneScore sc = scoring::score_phones(moved(clean, c, s), hes, 0.020);
    std::printf("streamed line %zu with hesitations: %.1f%% of %zu within 20 ms of the clean line's stream\n", i,
                100 * sc.boundary_share(), sc.boundaries);
    add(total, sc);
  }
  std::printf("streamed lines with hesitations: %.1f%% of %zu\n", 100 * total.boundary_share(), total.boundaries);
  EXPECT_GE(total.boundary_share(), 0.65);
}

TEST(RobustScript, NoiseAndLongPausesBetweenAndInsideWordsAreAbsorbed) {
  // Against the unmodified line's alignment (the clean phrases 0.3 s apart) moved onto the noisy
  // line's clock; against flite's truth, printed for both.
  scoring::PhoneScore total, truth_noisy, truth_clean;
  const double pauses[][2] = {{1.0, 5.0}, {2.0, 3.0}, {3.0, 1.5}, {1.5, 4.0}};
  for (const char* voice : {"slt", "kal16"}) {
    for (std::size_t i = 0; i < std::size(kLines); ++i) {
      const Spliced s = noisy_line(i, pauses[i][0], pauses[i][1], voice);
      const Spliced c = clean_line(i, voice);
      const AudioClip clip = clip_of(s);
      AlignReport rep, clean_rep;
      auto a = engine().align_transcript(clip, script_of(kLines[i]), &rep);
      auto ref = engine().align_transcript(clip_of(c), script_of(kLines[i]), &clean_rep);
      ASSERT_TRUE(a && ref);
      ASSERT_FALSE(clean_rep.script_mismatch);
      const scoring::PhoneScore sc = scoring::score_phones(moved(ref->phones, c, s), a->phones, 0.020);
      const scoring::PhoneScore tn = scoring::score_phones(s.truth, a->phones, 0.020);
      const scoring::PhoneScore tc = scoring::score_phones(c.truth, ref->phones, 0.020);
      std::printf("%s line %zu (%.1f s): %s, gap %.1f, %.0f%% unaligned, %zu unscripted; %.1f%% of %zu within 20 ms "
                  "of the clean line's; truth: %.1f%% (clean %.1f%%)\n",
                  voice, i, clip.duration(), rep.route.c_str(), rep.score_gap_per_frame, 100 * rep.unaligned_speech,
                  a->unscripted.size(), 100 * sc.boundary_share(), sc.boundaries, 100 * tn.boundary_share(),
                  100 * tc.boundary_share());
      EXPECT_FALSE(rep.script_mismatch) << voice << " " << i;
      EXPECT_EQ(a->script_matched, std::optional<bool>(true));
      EXPECT_EQ(count_in_audio(*a, false), 0u) << voice << " " << i;
      // Breaths, coughs and noise are not words outside the script (a cough may score as the
      // hesitation "uh", listed, with the face at rest).
      for (const auto& u : a->unscripted)
        if (u.heard != "uh" && u.heard != "um" && u.heard != "hmm")
          ADD_FAILURE() << voice << " " << i << ": heard '" << u.heard << "' at " << u.start;
      // ... and rest the face: no phone but silence in the spliced non-speech.
      for (const auto& p : a->phones)
        for (const auto& t : s.truth)
          if (t.phone == "SIL" && t.end - t.start > 0.2 && p.phone != "SIL" && p.start > t.start + 0.06 &&
              p.end < t.end - 0.06)
            ADD_FAILURE() << voice << " " << i << ": " << p.phone << " at " << p.start << " in non-speech";
      add(total, sc);
      add(truth_noisy, tn);
      add(truth_clean, tc);
    }
  }
  std::printf("noisy lines: %.1f%% of %zu boundaries within 20 ms of the clean lines' alignment; flite truth: %.1f%% "
              "(clean lines %.1f%%)\n",
              100 * total.boundary_share(), total.boundaries, 100 * truth_noisy.boundary_share(),
              100 * truth_clean.boundary_share());
  EXPECT_GE(total.boundary_share(), 0.85);
}

// `s` (line `i` with things spliced in) and its clean line `c` aligned to the line's script.
struct WithClean {
  Alignment a, ref;
  AlignReport rep;
};
WithClean with_clean_line(const Spliced& s, const Spliced& c, std::size_t i) {
  WithClean out;
  auto a = engine().align_transcript(clip_of(s), script_of(kLines[i]), &out.rep);
  auto ref = engine().align_transcript(clip_of(c), script_of(kLines[i]));
  if (!a || !ref) throw Exception(a ? ref.error() : a.error());
  out.a = std::move(a.value());
  out.ref = std::move(ref.value());
  return out;
}

// Line `i`'s phones against its clean line's moved onto its clock, printed with what was listed.
scoring::PhoneScore scored_against_clean(std::size_t i, const WithClean& w, const Spliced& s, const Spliced& c) {
  std::string heard;
  for (const auto& x : w.a.unscripted) heard += fmt::format("[{:.2f}-{:.2f} {}] ", x.start, x.end, x.heard);
  const scoring::PhoneScore sc = scoring::score_phones(moved(w.ref.phones, c, s), w.a.phones, 0.020);
  std::printf("line %zu: %s, unscripted %s; %.1f%% within 20 ms of the clean line's\n", i, w.rep.route.c_str(),
              heard.c_str(), 100 * sc.boundary_share());
  return sc;
}

TEST(RobustScript, HesitationsTheScriptLacksAreSpokenAndReported) {
  // "um" and "hmm" between the phrases, in the audio only; the script's words align as on the
  // clean line, and the hesitations are listed as speech outside the script.
  scoring::PhoneScore total;
  std::size_t hesitations = 0, hesitations_listed = 0;
  for (std::size_t i = 0; i < std::size(kLines); ++i) {
    Spliced s;
    s.speech(say(kLines[i].phrases[0]));
    const double um_at = s.now();
    s.speech(say("um,"), false);
    s.speech(say(kLines[i].phrases[1]));
    const double hmm_at = s.now();
    s.speech(say("hmm,"), false);
    s.nonspeech(quiet(1.0));
    s.speech(say(kLines[i].phrases[2]));
    s.add_floor(3);
    const Spliced c = clean_line(i);
    const WithClean w = with_clean_line(s, c, i);
    const auto& [a, ref, rep] = w;
    EXPECT_FALSE(rep.script_mismatch) << i;
    EXPECT_EQ(count_in_audio(a, false), 0u) << i;
    std::string heard;
    for (const auto& x : a.unscripted) heard += fmt::format("[{:.2f}-{:.2f} {}] ", x.start, x.end, x.heard);
    for (double at : {um_at, hmm_at}) {
      const bool listed = std::any_of(a.unscripted.begin(), a.unscripted.end(), [&](const UnscriptedSpeech& x) {
        return x.start < at + 0.6 && x.end > at;
      });
      if (listed) ++hesitations_listed;
      else std::printf("line %zu: nothing listed near %.2f s\n", i, at);
      ++hesitations;
    }
    // The hesitations' own phones are no boundaries of the clean line: a hypothesis phone there
    // is an insertion.
    add(total, scored_against_clean(i, w, s, c));
  }
  std::printf("lines with hesitations: %zu of %zu listed, %.1f%% of %zu boundaries within 20 ms of the clean lines' "
              "alignment\n",
              hesitations_listed, hesitations, 100 * total.boundary_share(), total.boundaries);
  // Measured 8 of 8 listed, 90.4% within 20 ms (before retakes: 7 of 8, 84.9%). One "hmm" is
  // listed by the name of the word after it ("background"), as a take of it before the one that
  // counts: the second round's retakes beat the hesitation's prior there.
  EXPECT_GE(hesitations_listed, hesitations - 1);
  EXPECT_GE(total.boundary_share(), 0.80);
}

// `b` after `a`, `gap` s of quiet between.
Spliced joined(Spliced a, const Spliced& b, double gap) {
  a.nonspeech(quiet(gap));
  const double t0 = a.now();
  a.samples.insert(a.samples.end(), b.samples.begin(), b.samples.end());
  for (auto p : b.truth) a.truth.push_back({p.phone, p.start + t0, p.end + t0});
  for (double t : b.phrase_at) a.phrase_at.push_back(t + t0);
  return a;
}

TEST(RobustScript, ALongTakeWithNoiseAndPausesHoldsInWindows) {
  // The four noisy lines one after another, 1 s apart: 40 s, past max_utterance_s, so the script
  // is aligned in windows and pieces (README "Long audio"), against the four clean lines together.
  Spliced s = noisy_line(0, 1.0, 5.0), c = clean_line(0);
  std::string script = script_of(kLines[0]);
  const double pauses[][2] = {{2.0, 3.0}, {3.0, 1.5}, {1.5, 4.0}};
  for (std::size_t i = 1; i < std::size(kLines); ++i) {
    s = joined(s, noisy_line(i, pauses[i - 1][0], pauses[i - 1][1]), 1.0);
    c = joined(c, clean_line(i), 1.0);
    script += " " + script_of(kLines[i]);
  }
  const AudioClip clip = clip_of(s);
  ASSERT_GT(clip.duration(), engine().config().max_utterance_s);
  AlignReport rep, clean_rep;
  auto a = engine().align_transcript(clip, script, &rep);
  auto ref = engine().align_transcript(clip_of(c), script, &clean_rep);
  ASSERT_TRUE(a && ref);
  ASSERT_FALSE(clean_rep.script_mismatch);
  const scoring::PhoneScore sc = scoring::score_phones(moved(ref->phones, c, s), a->phones, 0.020);
  std::string heard;
  for (const auto& x : a->unscripted) heard += fmt::format("[{:.2f}-{:.2f} {}] ", x.start, x.end, x.heard);
  std::printf("long take (%.1f s): %s, %.0f%% unaligned, unscripted %s; %.1f%% of %zu within 20 ms of the clean "
              "lines'\n",
              clip.duration(), rep.route.c_str(), 100 * rep.unaligned_speech, heard.c_str(), 100 * sc.boundary_share(),
              sc.boundaries);
  EXPECT_FALSE(rep.script_mismatch) << (rep.warnings.empty() ? "" : rep.warnings.front());
  EXPECT_EQ(count_in_audio(*a, false), 0u);
  // Measured 97.3%, 5% unaligned, the three coughs listed as "uh" (with the plain grammar in the
  // pieces: 96.6%, 23% unaligned, nothing listed).
  EXPECT_GE(sc.boundary_share(), 0.85);
  EXPECT_LE(rep.unaligned_speech, 0.10);
  for (const auto& u : a->unscripted)
    if (u.heard != "uh" && u.heard != "um" && u.heard != "hmm") ADD_FAILURE() << "heard '" << u.heard << "' at " << u.start;
}

// The start of `u` up to the end of its second spoken phone: a word cut off ("pl-" of "planks").
synth::SynthUtterance cut_off(synth::SynthUtterance u) {
  std::size_t spoken = 0;
  for (std::size_t k = 0; k < u.phones.size(); ++k) {
    if (u.phones[k].phone == "SIL" || ++spoken < 2) continue;
    u.samples.resize(std::min(u.samples.size(), static_cast<std::size_t>(u.phones[k].end * kSpeechRate)));
    u.phones.resize(k + 1);
    break;
  }
  return u;
}

TEST(RobustScript, RetakesOfWordsAndCutOffStartsAreAbsorbed) {
  // The last word of the second phrase said again on its own, and the third phrase's first word
  // started and cut off after two phones, before the third phrase: the script's words align as on
  // the clean line, and the repeated word is listed as speech outside the script (at either take:
  // the last one is the script's). The cut-off start may be listed, or absorbed as non-speech.
  scoring::PhoneScore total;
  std::size_t repeats_listed = 0, cut_offs_listed = 0;
  for (std::size_t i = 0; i < std::size(kLines); ++i) {
    const std::string middle = kLines[i].phrases[1];
    const std::string again = middle.substr(middle.rfind(' ') + 1);
    Spliced s;
    s.speech(say(kLines[i].phrases[0]));
    s.nonspeech(quiet(0.4));
    s.speech(say(kLines[i].phrases[1]));
    s.nonspeech(quiet(0.5));
    s.speech(say(again), false);
    s.nonspeech(quiet(0.3));
    const double cut_from = s.now();
    s.speech(cut_off(say(kLines[i].phrases[2])), false);
    const std::pair<double, double> at_cut{cut_from, s.now()};
    s.nonspeech(quiet(0.3));
    s.speech(say(kLines[i].phrases[2]));
    s.add_floor(7);
    const Spliced c = clean_line(i);
    const WithClean w = with_clean_line(s, c, i);
    const auto& [a, ref, rep] = w;
    EXPECT_FALSE(rep.script_mismatch) << i << ": " << (rep.warnings.empty() ? "" : rep.warnings.front());
    EXPECT_EQ(count_in_audio(a, false), 0u) << i;
    std::string heard;
    for (const auto& x : a.unscripted) heard += fmt::format("[{:.2f}-{:.2f} {}] ", x.start, x.end, x.heard);
    if (std::any_of(a.unscripted.begin(), a.unscripted.end(), [&](const UnscriptedSpeech& x) { return x.heard == again; }))
      ++repeats_listed;
    else
      ADD_FAILURE() << "line " << i << ": '" << again << "' said again is not listed: " << heard;
    if (std::any_of(a.unscripted.begin(), a.unscripted.end(),
                    [&](const UnscriptedSpeech& x) { return x.start < at_cut.second && x.end > at_cut.first; }))
      ++cut_offs_listed;
    add(total, scored_against_clean(i, w, s, c));
  }
  std::printf("retakes: %zu of %zu repeated words and %zu of %zu cut-off starts listed; %.1f%% of %zu boundaries "
              "within 20 ms of the clean lines' alignment\n",
              repeats_listed, std::size(kLines), cut_offs_listed, std::size(kLines), 100 * total.boundary_share(),
              total.boundaries);
  EXPECT_GE(total.boundary_share(), 0.85);
}

// A script edited by a few words against the audio of the unedited line.
struct Edit {
  std::size_t line;
  std::vector<std::string> script;       // the edited script's words
  std::vector<std::string> not_in_audio;  // script words the audio lacks
  std::vector<std::string> unscripted;    // spoken words the script lacks
};

std::vector<std::string> words_of(const Line& l) { return normalize_text(script_of(l)); }

using reference::joined;
using reference::listed_over;

TEST(RobustScript, WordsAddedDroppedOrChangedAreReportedAndTheRestAligned) {
  std::vector<Edit> edits;
  {
    // Script has words the audio lacks (one, two, three).
    auto w = words_of(kLines[0]);  // the birch canoe slid on the smooth planks near the shore
    w.insert(w.begin() + 3, "quietly");
    edits.push_back({0, w, {"quietly"}, {}});
    w = words_of(kLines[1]);  // glue the sheet to the dark blue background behind it
    w.insert(w.begin() + 5, "very");
    w.insert(w.begin() + 1, "all");
    edits.push_back({1, w, {"all", "very"}, {}});
    // Two words the audio lacks at the end of the line, where the audio ends with the line: the
    // word grammar's search cannot skip two in a row (its word beam drops the second skip), so
    // the plain grammar with wider beams squeezed them into the line's last 0.12 s and they were
    // aligned as spoken (on clean flite speech ending the same way no grammar had a path, and the
    // script fell back to recognition). At full resolution only the line without them has a path.
    // (The same words at the line's start or inside it, and fillers the script has where the
    // audio has a breath, are not all reported yet: docs/speech.md.)
    w = words_of(kLines[0]);  // the birch canoe slid on the smooth planks near the shore
    w.insert(w.end(), {"you", "know"});
    edits.push_back({0, w, {"you", "know"}, {}});
    // Audio has words the script lacks.
    w = words_of(kLines[2]);  // four hours of steady work faced us all that day
    w.erase(w.begin() + 3);   // steady
    edits.push_back({2, w, {}, {"steady"}});
    w = words_of(kLines[3]);  // the juice of lemons makes a fine punch for the party
    w.erase(w.begin() + 7, w.begin() + 9);  // punch for
    w.erase(w.begin() + 1);                 // juice
    edits.push_back({3, w, {}, {"juice", "punch", "for"}});
    // A changed word: aligned over the spoken one and not reported where the script fits without
    // doubt (recognition's second opinion runs only where it is in doubt, docs/speech.md); only
    // that it holds the rest of the line is asserted.
    w = words_of(kLines[1]);
    w[6] = "green";  // blue
    edits.push_back({1, w, {}, {}});
  }
  scoring::PhoneScore total;
  std::size_t fallbacks = 0, spoken = 0, spoken_listed = 0;
  for (const Edit& e : edits) {
    const Spliced s = noisy_line(e.line, 1.0, 1.5);
    const AudioClip clip = clip_of(s);
    AlignReport ref_rep, rep;
    auto ref = engine().align_transcript(clip, script_of(kLines[e.line]), &ref_rep);
    auto a = engine().align_transcript(clip, joined(e.script), &rep);
    ASSERT_TRUE(ref && a);
    ASSERT_FALSE(ref_rep.script_mismatch);
    if (rep.used_recognition || a->words.size() != e.script.size()) {
      std::printf("'%s' fell back to recognition: %s\n", joined(e.script).c_str(), rep.warnings.front().c_str());
      ++fallbacks;
      continue;
    }
    std::vector<std::string> missing;
    for (const auto& w : a->words)
      if (!w.in_audio) missing.push_back(w.word);
    std::string heard;
    for (const auto& x : a->unscripted) heard += fmt::format("[{:.2f}-{:.2f} {}] ", x.start, x.end, x.heard);
    std::printf("'%s': not in audio '%s', unscripted %s(gap %.1f/frame)\n", joined(e.script).c_str(),
                joined(missing).c_str(), heard.c_str(), rep.score_gap_per_frame);
    std::vector<std::string> want_missing = e.not_in_audio;
    std::sort(want_missing.begin(), want_missing.end());
    std::sort(missing.begin(), missing.end());
    EXPECT_EQ(missing, want_missing) << joined(e.script);
    // A spoken word the script lacks should lie in (or touch) a listed stretch, by the unedited
    // line's times.
    for (const auto& u : e.unscripted) {
      const auto w = std::find_if(ref->words.begin(), ref->words.end(), [&](const TimedWord& x) { return x.word == u; });
      ASSERT_NE(w, ref->words.end());
      const bool listed = listed_over(*a, *w);
      ++spoken;
      if (listed) ++spoken_listed;
      else std::printf("'%s' at %.2f-%.2f s not listed\n", u.c_str(), w->start, w->end);
    }
    // The words both share, against the unedited line's alignment: the phones of words the script
    // lacks become silence there.
    std::vector<TimedPhone> truth = ref->phones;
    for (const auto& w : ref->words) {
      if (std::find(e.unscripted.begin(), e.unscripted.end(), w.word) == e.unscripted.end() &&
          std::find(e.script.begin(), e.script.end(), w.word) != e.script.end())
        continue;
      for (auto& p : truth)
        if (p.start >= w.start - 1e-6 && p.end <= w.end + 1e-6) p.phone = "SIL";
    }
    const scoring::PhoneScore sc = scoring::score_phones(truth, a->phones, 0.020);
    add(total, sc);
  }
  std::printf("edited scripts: %zu of %zu fell back; %zu of %zu spoken words the script lacks listed; %.1f%% of %zu "
              "boundaries within 20 ms of the unedited alignment\n",
              fallbacks, edits.size(), spoken_listed, spoken, 100 * total.boundary_share(), total.boundaries);
  // Every script word the audio lacks is found (asserted above, per edit). Spoken words the script
  // lacks: measured 3 of 4 listed ("juice" is taken by its neighbours, and recognition does not
  // hear it either), and no edit falls back. Before recognition's second opinion
  // (with_heard_words), dropping "steady" from the script fell back (19/frame below free phone
  // decoding, over the 15 of the test).
  EXPECT_EQ(fallbacks, 0u);
  EXPECT_GE(spoken_listed + 1, spoken);
  EXPECT_GE(total.boundary_share(), 0.85);
}

// A word the script lacks, said 12 dB quieter than the rest over a faint noise floor: the word
// grammar calls it silence, between two words the script has. Free phone decoding puts speech
// phones on most of that silence, so recognition names it and it is listed as speech outside the
// script (slt's "ten" heard as "n.", "steady" as "daddy"); the others are put on a hesitation
// ("um", listed too) or on their neighbours.
TEST(RobustScript, AQuietWordTheScriptLacksIsListed) {
  const std::pair<const char*, const char*> cases[] = {{"go forward ten meters", "ten"},
                                                       {"the birch canoe slid on the smooth planks", "smooth"},
                                                       {"four hours of steady work faced us", "steady"},
                                                       {"glue the sheet to the dark blue background", "dark"},
                                                       {"the juice of lemons makes a fine punch", "fine"}};
  std::size_t listed = 0, trials = 0;
  for (const char* voice : {"slt", "kal"}) {
    for (const auto& [text, word] : cases) {
      const synth::SynthUtterance u = say(text, voice);
      AudioClip clip;
      clip.samples = u.samples;
      auto ref = engine().align_transcript(clip, text);
      ASSERT_TRUE(ref) << ref.error().describe();
      const auto w = std::find_if(ref->words.begin(), ref->words.end(), [&](const TimedWord& x) { return x.word == word; });
      ASSERT_NE(w, ref->words.end());
      std::mt19937 rng(1);
      std::normal_distribution<double> floor(0.0, 1e-3);
      const double quieter = std::pow(10.0, -12.0 / 20.0);
      for (std::size_t i = 0; i < clip.samples.size(); ++i) {
        const double t = double(i) / kSpeechRate;
        const double g = t >= w->start && t < w->end ? quieter : 1.0;
        clip.samples[i] = static_cast<float>(g * clip.samples[i] + floor(rng));
      }
      std::vector<std::string> script = normalize_text(text);
      script.erase(std::find(script.begin(), script.end(), word));
      AlignReport rep;
      auto a = engine().align_transcript(clip, joined(script), &rep);
      ASSERT_TRUE(a) << a.error().describe();
      EXPECT_FALSE(rep.script_mismatch) << voice << ": " << joined(script);
      ++trials;
      const bool heard = listed_over(*a, *w);
      if (heard) ++listed;
      std::printf("%s '%s' at %.2f-%.2f s: %s\n", voice, word, w->start, w->end, heard ? "listed" : "not listed");
    }
  }
  std::printf("quiet words the script lacks: %zu of %zu listed\n", listed, trials);
  // Measured 6 of 10; 4 before quiet silences were checked (only the hesitations).
  EXPECT_GE(listed, 6u);
}

// A voice the model scores badly throughout, as speech-dev's creaky line is: flite's slt a quarter
// faster, so its pitch and formants are a quarter higher (a child's or a cartoon's voice). Every
// script fails the mismatch test as the model stands (9-23/frame below free phone decoding after
// both rounds) and holds with the model adapted to its own line (adapted_to_line); another
// sentence's script stays caught, adapted or not.
TEST(RobustScript, AVoiceTheModelScoresBadlyHoldsAdaptedToItsLine) {
  const char* const texts[] = {"The birch canoe slid on the smooth planks.", "Glue the sheet to the dark blue background.",
                               "It's easy to tell the depth of a well.", "These days a chicken leg is a rare dish.",
                               "The juice of lemons makes fine punch.", "Rice is often served in round bowls."};
  constexpr double kFaster = 1.25;
  std::vector<AudioClip> clips;
  std::size_t held = 0, adapted = 0;
  scoring::PhoneScore total;
  for (const char* text : texts) {
    // Its samples read as if taken a quarter faster, and resampled to the engine's rate.
    const synth::SynthUtterance u = say(text);
    auto clip = convert_audio(u.samples, static_cast<int>(kSpeechRate * kFaster), 1);
    ASSERT_TRUE(clip) << clip.error().describe();
    std::vector<TimedPhone> truth = u.phones;
    for (auto& p : truth) {
      p.start /= kFaster;
      p.end /= kFaster;
    }
    AlignReport rep;
    auto a = engine().align_transcript(*clip, text, &rep);
    ASSERT_TRUE(a) << a.error().describe();
    EXPECT_FALSE(rep.script_mismatch) << text << ": gap " << rep.score_gap_per_frame << ", found " << rep.words_found;
    const scoring::PhoneScore sc = scoring::score_phones(truth, a->phones, 0.020);
    if (!rep.script_mismatch) {
      ++held;
      add(total, sc);
    }
    if (rep.adapted_to_line) ++adapted;
    std::printf("%s: %s%s, gap %.1f, %zu/%zu boundaries within 20 ms of flite's\n", text, rep.route.c_str(),
                rep.adapted_to_line ? " (adapted to the line)" : "", rep.score_gap_per_frame, sc.boundaries_within,
                sc.boundaries);
    clips.push_back(std::move(*clip));
  }
  std::size_t caught = 0;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const char* other = texts[(i + 1) % clips.size()];
    AlignReport rep;
    auto a = engine().align_transcript(clips[i], other, &rep);
    ASSERT_TRUE(a) << a.error().describe();
    if (rep.script_mismatch) ++caught;
    else ADD_FAILURE() << "'" << texts[i] << "' took the script '" << other << "' (gap " << rep.score_gap_per_frame
                       << (rep.adapted_to_line ? ", adapted" : "") << ")";
  }
  const double share = total.boundaries ? double(total.boundaries_within) / double(total.boundaries) : 0.0;
  std::printf("a voice a quarter higher: %zu of %zu held (%zu adapted to their line), %.1f%% of %zu boundaries within "
              "20 ms of flite's; other sentences' scripts caught: %zu of %zu\n",
              held, clips.size(), adapted, 100 * share, total.boundaries, caught, clips.size());
  // Measured: 6 of 6 adapted; without adaptation all 6 fall back to recognition.
  EXPECT_EQ(adapted, clips.size());
  EXPECT_GE(share, 0.7);
}

TEST(RobustScript, AnotherLinesScriptStaysCaught) {
  std::size_t caught = 0, n = 0;
  for (std::size_t i = 0; i < std::size(kLines); ++i) {
    const Spliced s = noisy_line(i, 1.0, 2.0);
    const AudioClip clip = clip_of(s);
    for (std::size_t j = 0; j < std::size(kLines); ++j) {
      if (j == i) continue;
      AlignReport rep;
      auto a = engine().align_transcript(clip, script_of(kLines[j]), &rep);
      ASSERT_TRUE(a) << a.error().describe();
      ++n;
      if (rep.script_mismatch) {
        ++caught;
        EXPECT_EQ(a->script_matched, std::optional<bool>(false));
      } else {
        ADD_FAILURE() << "audio of line " << i << " took the script of line " << j << " (found " << rep.words_found
                      << ", gap " << rep.score_gap_per_frame << ", unaligned " << rep.unaligned_speech << ")";
      }
    }
  }
  std::printf("other lines' scripts caught: %zu of %zu\n", caught, n);
}

}  // namespace
}  // namespace persona

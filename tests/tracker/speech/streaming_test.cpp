// Streaming audio -> face states (streaming.h): the frame side against animate() on fixed phones,
// and the whole stream on flite speech pushed in small chunks (real models, no mocks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <string>
#include <vector>

#include "flite_speech.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/streaming.h"
#include "stream_frames.h"

namespace persona {
namespace {

// Everyday sentences in the style of the evaluation's (bench/speech_eval/sentences.txt).
const char* const kSentences[] = {
    "A tall man carried the heavy box up the stairs.",
    "Fresh snow covered the roofs of the sleeping town.",
    "She poured warm milk into a blue cup.",
    "The farmer sold his best horse at the fair.",
    "Bright lamps lit the long hall of the museum.",
};

const animation::PhonemeMap& phoneme_map() {
  static const animation::PhonemeMap map =
      animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  return map;
}

double max_difference(const std::vector<FaceState>& a, const std::vector<FaceState>& b) {
  double worst = a.size() == b.size() ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    for (std::size_t u = 0; u < kNumUnits; ++u) worst = std::max(worst, double(std::abs(a[k].units[u] - b[k].units[u])));
    worst = std::max(worst, double(std::abs(a[k].tongue_out - b[k].tongue_out)));
  }
  return worst;
}

// The phones a decoder could have given by audio_end: the truth cut there.
std::vector<TimedPhone> heard_by(const std::vector<TimedPhone>& truth, double audio_end) {
  std::vector<TimedPhone> out;
  for (TimedPhone p : truth) {
    if (p.start >= audio_end) break;
    p.end = std::min(p.end, audio_end);
    out.push_back(p);
  }
  return out;
}

// StreamFrames fed the truth as it would be heard, 10 ms at a time, against animate() on all of it.
std::vector<FaceState> stream_truth(const test::FliteSpeech& s, double lookahead, bool all_firm_at_once) {
  animation::AnimationConfig config;
  auto frames = speech::StreamFrames::create(phoneme_map(), config, lookahead);
  EXPECT_TRUE(frames) << frames.error().describe();
  const double duration = double(s.samples.size()) / s.rate;
  if (all_firm_at_once) frames->add_firm(heard_by(s.phones, duration));  // as a decoder gives them: to the audio's end
  std::vector<FaceState> out;
  for (double end = 0.01; end < duration; end += 0.01) {
    if (!all_firm_at_once) frames->set_tentative(heard_by(s.phones, end));
    auto due = frames->advance(end, false);
    EXPECT_TRUE(due);
    out.insert(out.end(), due->begin(), due->end());
  }
  if (!all_firm_at_once) frames->set_tentative(s.phones);
  auto due = frames->advance(duration, true);
  EXPECT_TRUE(due);
  out.insert(out.end(), due->begin(), due->end());
  return out;
}

TEST(StreamFrames, GivenTheSamePhonesFramesEqualAnimate) {
  for (const char* text : kSentences) {
    const auto s = test::speak(text);
    Alignment truth;
    truth.phones = s.phones;
    const double duration = double(s.samples.size()) / s.rate;
    auto offline = animation::animate(truth, phoneme_map(), {}, duration);
    ASSERT_TRUE(offline);
    // Every phone known from the start: only the order of the solves differs from animate().
    EXPECT_LE(max_difference(stream_truth(s, 0.15, true), *offline), 1e-6) << text;
    // Heard as it is spoken, with a look-ahead that covers every phone's reach (flite's phones are
    // far shorter than 0.65 s, and a phone's envelope reaches 0.35 s): the same frames.
    EXPECT_LE(max_difference(stream_truth(s, 1.0, false), *offline), 1e-6) << text;
  }
}

TEST(StreamFrames, ShortLookaheadDiffersOnlyByWhatIsNotHeardYet) {
  // At 0.15 s, a frame's phone vector can depend on what is not heard yet: an onset of 0.15 s (lip
  // protrusion) reaches back from a phone's start to the frame, the open phone's sustain is cut
  // short, a silence at the end of what is heard is taken as the line's end. Measured over the five
  // sentences: max 0.0035, mean of the per-frame max 9.6e-6.
  double worst = 0.0, sum = 0.0;
  std::size_t n = 0;
  for (const char* text : kSentences) {
    const auto s = test::speak(text);
    Alignment truth;
    truth.phones = s.phones;
    auto offline = animation::animate(truth, phoneme_map(), {}, double(s.samples.size()) / s.rate);
    ASSERT_TRUE(offline);
    const auto streamed = stream_truth(s, 0.15, false);
    ASSERT_EQ(streamed.size(), offline->size());
    worst = std::max(worst, max_difference(streamed, *offline));
    for (std::size_t k = 0; k < streamed.size(); ++k) {
      double d = 0.0;
      for (std::size_t u = 0; u < kNumUnits; ++u) d = std::max(d, double(std::abs(streamed[k].units[u] - (*offline)[k].units[u])));
      sum += d;
      ++n;
    }
  }
  std::printf("lookahead 0.15 s on the truth: max %.3g, mean of per-frame max %.3g\n", worst, sum / double(n));
  EXPECT_LT(worst, 0.005);
  EXPECT_LT(sum / double(n), 2e-5);
}

struct Streamed {
  std::vector<FaceState> frames;
  Alignment alignment;
  bool on_time = true;  // every frame due after a push came out of that push, none early
};

Streamed stream(const test::FliteSpeech& s, const StreamingConfig& config, double chunk_s) {
  auto st = AudioStream::create(test::default_engine(), phoneme_map(), config);
  EXPECT_TRUE(st) << st.error().describe();
  Streamed out;
  const auto chunk = static_cast<std::size_t>(std::lround(chunk_s * s.rate));
  for (std::size_t b = 0; b < s.samples.size(); b += chunk) {
    const std::size_t e = std::min(s.samples.size(), b + chunk);
    auto r = st->push(std::span<const float>(s.samples).subspan(b, e - b), s.rate, 1);
    EXPECT_TRUE(r) << r.error().describe();
    auto frames = st->take_frames();
    const double heard = st->audio_seconds();
    for (const FaceState& f : frames)
      if (f.time_s + config.lookahead_s > heard + 1e-9) out.on_time = false;
    out.frames.insert(out.frames.end(), frames.begin(), frames.end());
    // Every frame whose look-ahead is in has come out.
    const double last_due = heard - config.lookahead_s;
    const auto due = last_due < 0 ? 0 : static_cast<std::size_t>(std::floor(last_due * config.animation.fps + 1e-9)) + 1;
    if (out.frames.size() != due) out.on_time = false;
  }
  EXPECT_TRUE(st->finish());
  auto rest = st->take_frames();
  out.frames.insert(out.frames.end(), rest.begin(), rest.end());
  out.alignment = st->alignment();
  return out;
}

TEST(AudioStream, ScriptBoundariesAndFramesOnTime) {
  test::BoundaryScore total, offline_total;
  for (const char* text : kSentences) {
    const auto s = test::speak(text);
    StreamingConfig config;
    config.script = text;
    const Streamed st = stream(s, config, 0.010);
    EXPECT_TRUE(st.on_time) << text;
    const double duration = double(s.samples.size()) / s.rate;
    EXPECT_EQ(st.frames.size(), static_cast<std::size_t>(std::ceil(duration * config.animation.fps - 1e-9))) << text;
    for (std::size_t k = 0; k < st.frames.size(); ++k) {
      EXPECT_EQ(st.frames[k].frame, k);
      EXPECT_NEAR(st.frames[k].time_s, double(k) / config.animation.fps, 1e-12);
      EXPECT_FALSE(st.frames[k].has_pose);
    }
    const auto score = test::score_boundaries(s.phones, st.alignment.phones, 0.020);
    total.boundaries += score.boundaries;
    total.within += score.within;
    auto offline = test::default_engine().align_transcript(test::to_clip(s), text);
    ASSERT_TRUE(offline);
    const auto o = test::score_boundaries(s.phones, offline->phones, 0.020);
    offline_total.boundaries += o.boundaries;
    offline_total.within += o.within;
  }
  std::printf("script, 10 ms chunks: %.1f%% of boundaries within 20 ms (offline %.1f%%)\n", 100 * total.share(),
              100 * offline_total.share());
  // Measured: 79.6% (offline 85.5%).
  EXPECT_GE(total.share(), 0.77);
}

TEST(AudioStream, PhoneDecodingWithoutScript) {
  test::BoundaryScore total;
  for (const char* text : kSentences) {
    const auto s = test::speak(text);
    const Streamed st = stream(s, StreamingConfig{}, 0.010);
    EXPECT_TRUE(st.on_time) << text;
    const auto score = test::score_boundaries(s.phones, st.alignment.phones, 0.020);
    total.ref_phones += score.ref_phones;
    total.errors += score.errors;
  }
  std::printf("no script, 10 ms chunks: phone error rate %.1f%%\n", 100 * total.per());
  EXPECT_LT(total.per(), 0.45);  // measured: 42.2%
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The phones that start in [from, to).
std::vector<TimedPhone> phones_in(const std::vector<TimedPhone>& phones, double from, double to) {
  std::vector<TimedPhone> out;
  for (const auto& p : phones)
    if (p.start >= from && p.start < to) out.push_back(p);
  return out;
}

struct LongRun {
  std::vector<double> cpu_per_minute = std::vector<double>(11, 0.0);
  test::BoundaryScore first_minute, tenth_minute;
  bool all_frames = false;
};

// The five sentences with 0.6 s pauses, thirty times over (10 minutes), pushed in 100 ms chunks;
// `with_script`: the script is all of it.
LongRun ten_minutes(bool with_script) {
  test::FliteSpeech block;
  block.rate = 16000;
  std::string block_text;
  for (const char* text : kSentences) {
    const auto s = test::speak(text);
    const double at = double(block.samples.size()) / block.rate;
    for (auto p : s.phones) block.phones.push_back({p.phone, p.start + at, p.end + at});
    block.samples.insert(block.samples.end(), s.samples.begin(), s.samples.end());
    block.phones.push_back({"SIL", double(block.samples.size()) / block.rate, double(block.samples.size()) / block.rate + 0.6});
    block.samples.resize(block.samples.size() + 9600, 0.0f);
    block_text += std::string(text) + " ";
  }
  const double block_s = double(block.samples.size()) / block.rate;
  const int repeats = static_cast<int>(std::ceil(600.0 / block_s));
  StreamingConfig config;
  if (with_script)
    for (int r = 0; r < repeats; ++r) config.script += block_text;
  LongRun run;
  auto st = AudioStream::create(test::default_engine(), phoneme_map(), config);
  EXPECT_TRUE(st);
  if (!st) return run;
  std::vector<TimedPhone> truth;
  std::size_t frames = 0;
  for (int r = 0; r < repeats; ++r) {
    for (const auto& p : block.phones) truth.push_back({p.phone, p.start + r * block_s, p.end + r * block_s});
    for (std::size_t b = 0; b < block.samples.size(); b += 1600) {
      const std::size_t e = std::min(block.samples.size(), b + 1600);
      const double minute = st->audio_seconds() / 60.0;
      const double t0 = thread_cpu_s();
      EXPECT_TRUE(st->push(std::span<const float>(block.samples).subspan(b, e - b), block.rate, 1));
      run.cpu_per_minute[std::min<std::size_t>(10, static_cast<std::size_t>(minute))] += thread_cpu_s() - t0;
      frames += st->take_frames().size();
    }
  }
  EXPECT_TRUE(st->finish());
  frames += st->take_frames().size();
  run.all_frames = frames == static_cast<std::size_t>(std::ceil(repeats * block_s * config.animation.fps - 1e-9));
  const Alignment heard = st->alignment();
  run.first_minute = test::score_boundaries(phones_in(truth, 0, 60), phones_in(heard.phones, 0, 60), 0.020);
  run.tenth_minute = test::score_boundaries(phones_in(truth, 540, 600), phones_in(heard.phones, 540, 600), 0.020);
  std::printf("10 minutes (%s): CPU %.2f s in the first minute, %.2f s in the tenth; PER %.1f%% then %.1f%%, "
              "within 20 ms %.1f%% then %.1f%%\n",
              with_script ? "script" : "free phones", run.cpu_per_minute[0], run.cpu_per_minute[9],
              100 * run.first_minute.per(), 100 * run.tenth_minute.per(), 100 * run.first_minute.share(),
              100 * run.tenth_minute.share());
  return run;
}

TEST(AudioStream, TenMinutesAtFlatCost) {
  const LongRun run = ten_minutes(false);
  EXPECT_TRUE(run.all_frames);
  // The tenth minute costs what the first did (a decoder whose work grows with the stream fails).
  EXPECT_LT(run.cpu_per_minute[9], 1.5 * run.cpu_per_minute[0]);  // measured: 0.96-1.02 times
  EXPECT_LT(run.tenth_minute.per(), run.first_minute.per() + 0.05);
}

TEST(AudioStream, TenMinuteScriptAtFlatCost) {
  const LongRun run = ten_minutes(true);
  EXPECT_TRUE(run.all_frames);
  EXPECT_LT(run.cpu_per_minute[9], 1.5 * run.cpu_per_minute[0]);  // measured: 0.88-1.04 times
  // Still on the script in the tenth minute, as good as in the first (measured: PER 0.0% then 0.2%,
  // 81.7% then 82.0% within 20 ms).
  EXPECT_GE(run.tenth_minute.share(), run.first_minute.share() - 0.05);
  EXPECT_LT(run.tenth_minute.per(), 0.01);
}

TEST(AudioStream, SpeechPastTheScriptIsDecodedPhoneByPhone) {
  // The script holds the first sentence; the second follows after a short pause.
  const auto a = test::speak(kSentences[0]), b = test::speak(kSentences[1]);
  test::FliteSpeech both = a;
  const double second_at = double(a.samples.size()) / a.rate + 0.2;
  both.samples.resize(both.samples.size() + 3200, 0.0f);
  both.samples.insert(both.samples.end(), b.samples.begin(), b.samples.end());
  for (auto p : b.phones) both.phones.push_back({p.phone, p.start + second_at, p.end + second_at});
  StreamingConfig config;
  config.script = kSentences[0];
  const Streamed st = stream(both, config, 0.010);
  EXPECT_TRUE(st.on_time);
  const auto first = test::score_boundaries(phones_in(a.phones, 0, second_at), phones_in(st.alignment.phones, 0, second_at), 0.020);
  const auto second = test::score_boundaries(phones_in(both.phones, second_at, 1e9),
                                             phones_in(st.alignment.phones, second_at, 1e9), 0.020);
  std::printf("past the script: PER %.1f%% on the script, %.1f%% after it\n", 100 * first.per(), 100 * second.per());
  // Measured: 0.0% and 29.0%: phone decoding's error rate after the script, not a script that ended
  // leaving the rest silent (100%).
  EXPECT_LT(first.per(), 0.05);
  EXPECT_LT(second.per(), 0.35);
}

TEST(AudioStream, ANewLineFollowsItsOwnScript) {
  // Two lines with a pause between; the stream starts on the first's script and is told of the
  // second in the pause. Without the change, the second line would be phone-decoded (29% PER above).
  const auto a = test::speak(kSentences[0]), b = test::speak(kSentences[2]);
  const double second_at = double(a.samples.size()) / a.rate + 0.6;
  StreamingConfig config;
  config.script = kSentences[0];
  auto st = AudioStream::create(test::default_engine(), phoneme_map(), config);
  ASSERT_TRUE(st);
  std::size_t frames = 0;
  auto push = [&](const std::vector<float>& samples) {
    for (std::size_t i = 0; i < samples.size(); i += 160) {
      const std::size_t n = std::min<std::size_t>(160, samples.size() - i);
      ASSERT_TRUE(st->push(std::span<const float>(samples).subspan(i, n), 16000, 1));
      frames += st->take_frames().size();
    }
  };
  push(a.samples);
  push(std::vector<float>(9600, 0.0f));
  // Nothing pronounceable: refused, and the stream goes on.
  EXPECT_EQ(st->set_script(test::default_engine(), "... !!!").error().code, ErrorCode::invalid_argument);
  ASSERT_TRUE(st->set_script(test::default_engine(), kSentences[2]));
  push(b.samples);
  // recent_phones is the alignment's tail, copied alone.
  const Alignment now = st->alignment();
  const double end = st->audio_seconds();
  std::vector<TimedPhone> tail;
  for (const auto& p : now.phones)
    if (p.end >= end - 1.0) tail.push_back(p);
  const std::vector<TimedPhone> recent = st->recent_phones(1.0);
  ASSERT_EQ(recent.size(), tail.size());
  for (std::size_t k = 0; k < tail.size(); ++k) {
    EXPECT_EQ(recent[k].phone, tail[k].phone);
    EXPECT_DOUBLE_EQ(recent[k].start, tail[k].start);
    EXPECT_DOUBLE_EQ(recent[k].end, tail[k].end);
  }
  ASSERT_TRUE(st->finish());
  frames += st->take_frames().size();
  EXPECT_EQ(st->set_script(test::default_engine(), kSentences[1]).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(frames, static_cast<std::size_t>(std::ceil(end * config.animation.fps - 1e-9)));
  const Alignment heard = st->alignment();
  std::vector<TimedPhone> truth_b;
  for (auto p : b.phones) truth_b.push_back({p.phone, p.start + second_at, p.end + second_at});
  const auto first = test::score_boundaries(a.phones, phones_in(heard.phones, 0, second_at), 0.020);
  const auto second = test::score_boundaries(truth_b, phones_in(heard.phones, second_at - 0.3, 1e9), 0.020);
  std::printf("a new line: PER %.1f%% on the first line, %.1f%% on the second; within 20 ms %.1f%% and %.1f%%\n",
              100 * first.per(), 100 * second.per(), 100 * first.share(), 100 * second.share());
  EXPECT_LT(first.per(), 0.05);
  EXPECT_LT(second.per(), 0.05);
  EXPECT_GE(second.share(), 0.7);
}

TEST(AudioStream, ChunkSizeBarelyMatters) {
  double worst = 0.0;
  for (const char* text : {kSentences[0], kSentences[1]}) {
    const auto s = test::speak(text);
    StreamingConfig config;
    config.script = text;
    const Streamed small = stream(s, config, 0.010);
    const Streamed large = stream(s, config, 0.100);
    ASSERT_EQ(small.frames.size(), large.frames.size());
    worst = std::max(worst, max_difference(small.frames, large.frames));
  }
  std::printf("10 ms vs 100 ms chunks: max coefficient difference %.3f\n", worst);
  EXPECT_LE(worst, 0.10);  // measured: 0.089 (frames solved with up to 90 ms more of the phones heard)
}

TEST(AudioStream, RejectsBadInputAndKeepsWorking) {
  const auto s = test::speak(kSentences[2], "kal");  // 8 kHz: resampled
  StreamingConfig config;
  config.script = kSentences[2];
  auto st = AudioStream::create(test::default_engine(), phoneme_map(), config);
  ASSERT_TRUE(st) << st.error().describe();
  const std::span<const float> all(s.samples);
  const std::size_t half = all.size() / 2;
  ASSERT_TRUE(st->push(all.subspan(0, half), s.rate, 1));
  EXPECT_TRUE(st->push({}, s.rate, 1));
  const double heard = st->audio_seconds();
  // The resampler holds back its filter's delay and part of a block: 30.3 ms here (over a run of
  // 10 ms pushes at most 52 ms at 8 kHz; 115 ms in soxr's default DFT blocks).
  std::printf("soxr holds back %.1f ms of 8 kHz input\n", 1000 * (double(half) / s.rate - heard));
  EXPECT_LT(double(half) / s.rate - heard, 0.035);
  std::vector<float> bad(all.begin(), all.begin() + 800);
  bad[400] = std::numeric_limits<float>::quiet_NaN();
  auto r = st->push(bad, s.rate, 1);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
  bad[400] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(st->push(bad, s.rate, 1).error().code, ErrorCode::invalid_data);
  EXPECT_EQ(st->push(all.subspan(half, 800), 16000, 1).error().code, ErrorCode::invalid_argument);  // rate change
  EXPECT_EQ(st->push(all.subspan(half, 800), s.rate, 2).error().code, ErrorCode::invalid_argument);  // channels change
  EXPECT_EQ(st->push(all.subspan(half, 800), 0, 1).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(st->push(all.subspan(half, 800), s.rate, 0).error().code, ErrorCode::invalid_argument);
  EXPECT_DOUBLE_EQ(st->audio_seconds(), heard);  // nothing of the rejected pushes was taken
  ASSERT_TRUE(st->push(all.subspan(half), s.rate, 1));
  ASSERT_TRUE(st->finish());
  EXPECT_EQ(st->push(all.subspan(0, 80), s.rate, 1).error().code, ErrorCode::invalid_argument);  // after finish
  const auto frames = st->take_frames();
  const double duration = double(s.samples.size()) / s.rate;
  EXPECT_NEAR(st->audio_seconds(), duration, 1e-4);
  EXPECT_EQ(frames.size(), static_cast<std::size_t>(std::ceil(duration * config.animation.fps - 1e-9)));
  // The stream after the rejected pushes aligned the script as one without them.
  const auto score = test::score_boundaries(s.phones, st->alignment().phones, 0.020);
  EXPECT_LT(score.per(), 0.2);
  EXPECT_GT(score.share(), 0.5);
  EXPECT_TRUE(st->phoneme_target(0.5).has_value());
  EXPECT_FALSE(st->phoneme_target(duration + 1.0).has_value());
}

TEST(AudioStream, PhonemeTargetOnlyOnceItsLookaheadIsIn) {
  const auto s = test::speak(kSentences[3]);
  StreamingConfig config;
  config.script = kSentences[3];
  config.solve_frames = false;  // as joint tracking reads it: the phoneme term alone
  auto st = AudioStream::create(test::default_engine(), phoneme_map(), config);
  ASSERT_TRUE(st);
  ASSERT_TRUE(st->push(std::span<const float>(s.samples).subspan(0, 16000), s.rate, 1));  // 1 s
  EXPECT_TRUE(st->take_frames().empty());
  EXPECT_TRUE(st->phoneme_target(0.5).has_value());
  EXPECT_TRUE(st->phoneme_target(0.85).has_value());
  EXPECT_FALSE(st->phoneme_target(0.9).has_value());
  EXPECT_FALSE(st->phoneme_target(-0.1).has_value());
  const auto t = st->phoneme_target(0.5);
  EXPECT_EQ(t->units.size(), static_cast<Eigen::Index>(kNumUnits));
  ASSERT_TRUE(st->push(std::span<const float>(s.samples).subspan(16000), s.rate, 1));
  ASSERT_TRUE(st->finish());
  // After the end, the term is the offline one (face::PhonemeTargets) on the stream's phones.
  auto offline = animation::Coarticulator::create(st->alignment(), {}, {}, st->audio_seconds());
  ASSERT_TRUE(offline);
  for (double time : {0.3, 0.8, 1.4, st->audio_seconds() - 0.05}) {
    const auto streamed = st->phoneme_target(time);
    ASSERT_TRUE(streamed.has_value()) << time;
    const animation::PhoneWeights p = offline->weights(time);
    EXPECT_LE((streamed->units - animation::phoneme_target(phoneme_map(), p).head(kNumUnits)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(streamed->closure, p.closure, 1e-12);
    EXPECT_NEAR(streamed->rest, p.rest, 1e-12);
  }
}

TEST(AudioStream, CreateRejectsBadSettings) {
  StreamingConfig config;
  config.lookahead_s = -1;
  EXPECT_EQ(AudioStream::create(test::default_engine(), phoneme_map(), config).error().code, ErrorCode::invalid_argument);
  config = {};
  config.animation.fps = 0;
  EXPECT_EQ(AudioStream::create(test::default_engine(), phoneme_map(), config).error().code, ErrorCode::invalid_argument);
  config = {};
  config.script = "...";
  EXPECT_EQ(AudioStream::create(test::default_engine(), phoneme_map(), config).error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace persona

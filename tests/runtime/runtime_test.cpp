// The runtime's C++ API on real speech (flite) and the real PocketSphinx models, tracking only (no
// Vulkan): what reaches the face, when, and what is refused.
#include "persona/runtime/runtime.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <thread>

#include "persona/core/edit_path.h"
#include "persona/tracker/synth.h"

namespace persona::runtime {
namespace {

constexpr double kOrigin = 100.0;  // the host clock's time of the first sample
constexpr double kLookahead = 0.2 - kProcessingMargin_s;  // the default budget's

RuntimeConfig audio_config() {
  RuntimeConfig c;
  c.mode = Mode::audio;
  c.rendering = Rendering::none;
  return c;
}

const synth::SynthUtterance& line() {
  static const synth::SynthUtterance u = [] {
    auto s = synth::synthesize("Bring the map to the old harbour before dark.", "slt", 48000);
    if (!s) throw Exception(s.error());
    return std::move(*s);
  }();
  return u;
}

// The line as stereo 16-bit samples: what a game's audio thread holds.
std::vector<std::int16_t> stereo_s16(const std::vector<float>& mono) {
  std::vector<std::int16_t> out(mono.size() * 2);
  for (std::size_t i = 0; i < mono.size(); ++i)
    out[2 * i] = out[2 * i + 1] = std::int16_t(std::clamp(mono[i], -1.0f, 1.0f) * 32767.0f);
  return out;
}

std::size_t jaw_open() {
  const auto names = arkit_names();
  return std::size_t(std::find(names.begin(), names.end(), "jawOpen") - names.begin());
}

TEST(Runtime, AudioPushedInTenMillisecondChunksMovesTheJawAndEndsAtRest) {
  auto rt = Runtime::create(audio_config());
  ASSERT_TRUE(rt) << rt.error().describe();
  const auto& u = line();
  const auto pcm = stereo_s16(u.samples);
  const std::size_t chunk = 480;  // 10 ms at 48 kHz
  float max_jaw = 0.0f;
  double late = 0.0;  // how far the newest state trails the audio pushed, once the worker caught up
  for (std::size_t f = 0; f < u.samples.size(); f += chunk) {
    const std::size_t n = std::min(chunk, u.samples.size() - f);
    ASSERT_TRUE((*rt)->push_audio_s16({pcm.data() + 2 * f, 2 * n}, 48000, 2, kOrigin + double(f) / 48000.0));
    const double pushed = double(f + n) / 48000.0;
    if ((f / chunk) % 10 == 9 && pushed > kLookahead) {
      ASSERT_TRUE((*rt)->wait_idle(30.0));
      auto s = (*rt)->latest();
      ASSERT_TRUE(s) << "a state once the audio is past the look-ahead";
      max_jaw = std::max(max_jaw, s->arkit[jaw_open()]);
      late = std::max(late, kOrigin + pushed - s->face.time_s);
    }
  }
  ASSERT_TRUE((*rt)->finish());
  ASSERT_TRUE((*rt)->wait_idle(30.0));
  EXPECT_FALSE((*rt)->tracker_error()) << (*rt)->tracker_error()->describe();
  EXPECT_GT(max_jaw, 0.15f) << "the vowels open the jaw";
  // Each state comes once the audio reaches its look-ahead: at most the look-ahead, a frame and the
  // resampler's delay (soxr's high-quality filter holds back 17 ms of 48 kHz audio) behind the audio.
  EXPECT_LE(late, kLookahead + 1.0 / 30.0 + 0.020);
  auto last = (*rt)->latest();
  ASSERT_TRUE(last);
  const auto stats = (*rt)->stats();
  EXPECT_EQ(stats.states_published, std::size_t(std::ceil(u.duration() * 30.0 - 1e-9)))
      << "one state per output frame of the audio";
  EXPECT_EQ(last->sequence, stats.states_published);
  EXPECT_NEAR(last->face.time_s, kOrigin + double(stats.states_published - 1) / 30.0, 1e-9)
      << "states are timed on the host clock";
  EXPECT_LT(last->arkit[jaw_open()], 0.05f) << "the line ends at rest";
  EXPECT_FALSE(last->face.has_pose) << "audio alone does not move the head";
}

TEST(Runtime, RefusesTimestampsThatGoBackAndFillsGapsWithSilence) {
  auto rt = Runtime::create(audio_config());
  ASSERT_TRUE(rt) << rt.error().describe();
  std::vector<float> ten_ms(160, 0.0f);
  ASSERT_TRUE((*rt)->push_audio(ten_ms, 16000, 1, 5.0));
  ASSERT_TRUE((*rt)->push_audio(ten_ms, 16000, 1, 5.010));
  auto dup = (*rt)->push_audio(ten_ms, 16000, 1, 5.010);
  ASSERT_FALSE(dup) << "the same chunk pushed twice";
  EXPECT_EQ(dup.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(dup.error().message.find("before the audio already pushed ends"), std::string::npos) << dup.error().message;
  EXPECT_FALSE((*rt)->push_audio(ten_ms, 16000, 1, 4.0)) << "out of order";
  EXPECT_FALSE((*rt)->push_audio(ten_ms, 16000, 1, std::nan(""))) << "not a time";
  EXPECT_FALSE((*rt)->push_audio(ten_ms, 44100, 1, 5.020)) << "another rate within one stream";
  EXPECT_FALSE((*rt)->push_audio(ten_ms, 16000, 2, 5.020)) << "another channel count";
  EXPECT_FALSE((*rt)->push_audio(ten_ms, 0, 1, 5.020));
  EXPECT_FALSE((*rt)->push_audio(ten_ms, 16000, 1, 60.0)) << "a gap over 10 s";
  std::vector<float> odd(161, 0.0f);
  EXPECT_FALSE((*rt)->push_audio(odd, 16000, 2, 5.020)) << "not whole frames";
  const double before = (*rt)->stats().audio_seconds;
  ASSERT_TRUE((*rt)->push_audio(ten_ms, 16000, 1, 5.520)) << "a 500 ms dropout";
  EXPECT_NEAR((*rt)->stats().audio_seconds - before, 0.510, 1e-9) << "the gap is filled with silence";
  ASSERT_TRUE((*rt)->push_audio(ten_ms, 16000, 1, 5.5323)) << "2.3 ms of clock jitter continues the stream";
  EXPECT_FALSE((*rt)->push_frame(HostImage{}, 5.6)) << "audio mode takes no frames";
  ASSERT_TRUE((*rt)->finish());
  EXPECT_FALSE((*rt)->push_audio(ten_ms, 16000, 1, 5.6)) << "after the end";
}

// A failure inside the tracker (samples that are not numbers reach the decoder's stream) is reported
// through the API; the runtime keeps the last good state and goes on with the next audio.
TEST(Runtime, AnErrorInsideTheTrackerIsReportedAndTheLastGoodStateServed) {
  auto rt = Runtime::create(audio_config());
  ASSERT_TRUE(rt) << rt.error().describe();
  const auto& u = line();
  const std::size_t half = u.samples.size() / 2;
  ASSERT_TRUE((*rt)->push_audio({u.samples.data(), half}, 48000, 1, 0.0));
  ASSERT_TRUE((*rt)->wait_idle(30.0));
  const auto good = (*rt)->latest();
  ASSERT_TRUE(good);
  std::vector<float> bad(480, std::nanf(""));
  ASSERT_TRUE((*rt)->push_audio(bad, 48000, 1, double(half) / 48000.0)) << "accepted: the worker finds it out";
  ASSERT_TRUE((*rt)->wait_idle(30.0));
  const auto error = (*rt)->tracker_error();
  ASSERT_TRUE(error) << "the bad chunk is reported";
  EXPECT_EQ(error->code, ErrorCode::invalid_data) << error->describe();
  EXPECT_EQ((*rt)->stats().tracker_errors, 1u);
  const auto after = (*rt)->latest();
  ASSERT_TRUE(after);
  EXPECT_EQ(after->sequence, good->sequence) << "nothing new was made from the bad chunk";
  ASSERT_TRUE((*rt)->push_audio({u.samples.data() + half, u.samples.size() - half}, 48000, 1,
                                double(half + 480) / 48000.0));
  ASSERT_TRUE((*rt)->finish());
  ASSERT_TRUE((*rt)->wait_idle(30.0));
  EXPECT_GT((*rt)->latest()->sequence, good->sequence) << "the stream goes on after the error";
  EXPECT_EQ((*rt)->stats().tracker_errors, 1u);
}

TEST(Runtime, DestroyingItWhileTheWorkerIsBusyReturns) {
  auto rt = Runtime::create(audio_config());
  ASSERT_TRUE(rt) << rt.error().describe();
  const auto& u = line();
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE((*rt)->push_audio(u.samples, 48000, 1, double(i) * u.duration()));
  EXPECT_FALSE((*rt)->stats().idle);
  rt->reset();  // joins the worker mid-stream
  SUCCEED();
}

// A frame of another size than the first reaches the tracker, which refuses it; the error is reported and
// the next frames are tracked.
TEST(Runtime, VideoModeReportsAFrameOfAnotherSize) {
  RuntimeConfig c;
  c.mode = Mode::video;
  c.rendering = Rendering::none;
  auto rt = Runtime::create(c);
  ASSERT_TRUE(rt) << rt.error().describe();
  std::vector<std::uint8_t> grey(320 * 240, 128), other(160 * 120, 128);
  ASSERT_TRUE((*rt)->push_frame({grey.data(), grey.size(), 320, 240, 0, PixelFormat::grey8}, 0.0));
  ASSERT_TRUE((*rt)->wait_idle(30.0));
  EXPECT_FALSE((*rt)->tracker_error());
  EXPECT_FALSE((*rt)->latest()) << "no face yet";
  ASSERT_TRUE((*rt)->push_frame({other.data(), other.size(), 160, 120, 0, PixelFormat::grey8}, 0.04));
  ASSERT_TRUE((*rt)->wait_idle(30.0));
  auto error = (*rt)->tracker_error();
  ASSERT_TRUE(error);
  EXPECT_EQ(error->code, ErrorCode::invalid_argument) << error->describe();
  EXPECT_FALSE((*rt)->push_frame({grey.data(), grey.size(), 320, 240, 0, PixelFormat::grey8}, 0.04))
      << "a frame not after the last one";
  EXPECT_FALSE((*rt)->push_frame({grey.data(), 100, 320, 240, 0, PixelFormat::grey8}, 0.08)) << "a short buffer";
  EXPECT_FALSE((*rt)->push_audio(std::vector<float>(160), 16000, 1, 0.0)) << "video mode takes no audio";
}

double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// A soak: four minutes of speech through one runtime. What it holds does not grow with the stream (the
// phones shown, the arrival times and the decoder's utterances are bounded): resident memory after the
// fourth minute is within a few megabytes of after the first.
TEST(Runtime, MemoryDoesNotGrowOverAStreamOfMinutes) {
  auto rt = Runtime::create(audio_config());
  ASSERT_TRUE(rt) << rt.error().describe();
  std::vector<float> minute;
  const char* lines[] = {"Bring the map to the old harbour before dark.", "Nobody told me the bridge was closed.",
                         "We will meet again when the tide turns."};
  for (int i = 0; minute.size() < std::size_t(60 * kSpeechRate); ++i) {
    auto u = synth::synthesize(lines[i % 3], "slt", kSpeechRate);
    ASSERT_TRUE(u) << u.error().describe();
    minute.insert(minute.end(), u->samples.begin(), u->samples.end());
    minute.insert(minute.end(), std::size_t(kSpeechRate / 4), 0.0f);
  }
  minute.resize(std::size_t(60 * kSpeechRate));
  double t = 0.0, after_first = 0.0;
  for (int m = 0; m < 4; ++m) {
    for (std::size_t k = 0; k + 1600 <= minute.size(); k += 1600, t += 0.1)
      ASSERT_TRUE((*rt)->push_audio({minute.data() + k, 1600}, kSpeechRate, 1, t));
    ASSERT_TRUE((*rt)->wait_idle(300.0));
    if (m == 0) after_first = resident_mb();
  }
  const double after_last = resident_mb();
  std::printf("resident: %.1f MB after the first minute, %.1f MB after the fourth\n", after_first, after_last);
  EXPECT_LT(after_last - after_first, 4.0) << "resident " << after_first << " MB after the first minute, "
                                           << after_last << " MB after the fourth";
  EXPECT_EQ((*rt)->stats().tracker_errors, 0u);
  EXPECT_EQ((*rt)->stats().states_published, 4u * 60u * 30u - 4u) << "every frame but the look-ahead's";
}

// Phones (SIL aside) of `phones` that start in [from, to).
std::vector<std::string> spoken(const std::vector<TimedPhone>& phones, double from, double to) {
  std::vector<std::string> out;
  for (const auto& p : phones)
    if (p.phone != "SIL" && p.start >= from && p.start < to) out.push_back(p.phone);
  return out;
}

TEST(Runtime, ANewLineOnTheLiveStreamFollowsItsScript) {
  RuntimeConfig c = audio_config();
  c.script = "Bring the map to the old harbour before dark.";
  auto rt = Runtime::create(c);
  ASSERT_TRUE(rt) << rt.error().describe();
  auto second = synth::synthesize("Wait here until the rain stops.", "slt", 48000);
  ASSERT_TRUE(second) << second.error().describe();
  double t = kOrigin;
  auto push = [&](const std::vector<float>& mono) {
    const auto pcm = stereo_s16(mono);
    for (std::size_t f = 0; f < mono.size(); f += 480) {
      const std::size_t n = std::min<std::size_t>(480, mono.size() - f);
      ASSERT_TRUE((*rt)->push_audio_s16({pcm.data() + 2 * f, 2 * n}, 48000, 2, t));
      t += double(n) / 48000.0;
    }
  };
  push(line().samples);
  push(std::vector<float>(48000 * 6 / 10, 0.0f));
  const double second_at = t - kOrigin;
  ASSERT_TRUE((*rt)->begin_line("... !!!")) << "queued; the worker finds nothing to pronounce";
  ASSERT_TRUE((*rt)->begin_line("Wait here until the rain stops."));
  push(second->samples);
  ASSERT_TRUE((*rt)->finish());
  ASSERT_TRUE((*rt)->wait_idle(30.0));
  const auto error = (*rt)->tracker_error();
  ASSERT_TRUE(error) << "the unpronounceable script is reported";
  EXPECT_EQ(error->code, ErrorCode::invalid_argument);
  EXPECT_EQ((*rt)->stats().tracker_errors, 1u);
  const auto phones = (*rt)->recent_phones(30.0);
  std::vector<TimedPhone> truth;
  for (const auto& p : second->phones) truth.push_back({p.phone, p.start + second_at, p.end + second_at});
  const auto heard = spoken(phones, kOrigin + second_at - 0.3, 1e9);
  const auto want = spoken(truth, second_at, 1e9);
  const double per = double(edit_distance(want, heard)) / double(want.size());
  std::printf("second line: %zu phones heard, %zu in the truth, PER %.1f%%\n", heard.size(), want.size(), 100 * per);
  // On its script the second line's phones are the script's (phone decoding would give ~30-40%).
  EXPECT_LT(per, 0.1);
  EXPECT_EQ((*rt)->stats().states_published, std::size_t(std::ceil((t - kOrigin) * 30.0 - 1e-9)))
      << "one state per frame across both lines";
  EXPECT_EQ((*rt)->begin_line("too late").error().code, ErrorCode::invalid_argument) << "after finish()";
}

TEST(Runtime, RefusesSettingsOutOfRange) {
  RuntimeConfig c = audio_config();
  c.fps = 0;
  EXPECT_FALSE(Runtime::create(c));
  c = audio_config();
  c.latency_budget_s = 0.01;
  EXPECT_FALSE(Runtime::create(c));
  c = audio_config();
  c.rendering = Rendering::host_device;
  EXPECT_FALSE(Runtime::create(c)) << "host_device without the host's device";
  c = audio_config();
  c.data.phoneme_map = "/nonexistent/phone_to_units.json";
  auto r = Runtime::create(c);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_NE(r.error().where.find("/nonexistent/phone_to_units.json"), std::string::npos);
}

}  // namespace
}  // namespace persona::runtime

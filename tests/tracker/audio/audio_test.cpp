// Audio loading (every format/rate/channel/sample type, bad files) and voice activity.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "persona/tracker/audio.h"
#include "support/test_env.h"

namespace persona {
namespace {

namespace fs = std::filesystem;

std::string read_bytes(const fs::path& p) {
  std::string bytes(static_cast<std::size_t>(fs::file_size(p)), '\0');
  std::ifstream(p, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

fs::path temp_dir() { return test::test_temp_dir(); }

// A tone of `freq` Hz at `rate` with `channels` (channel c scaled by 1/(c+1)), written by libsndfile.
fs::path write_tone(const std::string& name, int format, int rate, int channels, double seconds, double freq = 440.0,
                    double amp = 0.5) {
  fs::path p = temp_dir() / name;
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = format;
  SNDFILE* f = sf_open(p.c_str(), SFM_WRITE, &info);
  EXPECT_NE(f, nullptr) << sf_strerror(nullptr);
  if (!f) return p;
  const auto frames = static_cast<std::size_t>(seconds * rate);
  std::vector<float> buf(4096 * static_cast<std::size_t>(channels));
  for (std::size_t f0 = 0; f0 < frames; f0 += 4096) {
    std::size_t n = std::min<std::size_t>(4096, frames - f0);
    for (std::size_t i = 0; i < n; ++i) {
      double t = double(f0 + i) / rate;
      for (int c = 0; c < channels; ++c)
        buf[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)] =
            static_cast<float>(amp * std::sin(2 * std::numbers::pi * freq * t) / (c + 1));
    }
    sf_writef_float(f, buf.data(), static_cast<sf_count_t>(n));
  }
  sf_close(f);
  return p;
}

double rms(const std::vector<float>& v, std::size_t b, std::size_t e) {
  double s = 0;
  for (std::size_t i = b; i < e; ++i) s += double(v[i]) * v[i];
  return std::sqrt(s / double(std::max<std::size_t>(1, e - b)));
}

// Frequency estimate by zero crossings.
double frequency(const std::vector<float>& v, std::size_t b, std::size_t e, int rate) {
  int crossings = 0;
  for (std::size_t i = b + 1; i < e; ++i)
    if ((v[i - 1] < 0) != (v[i] < 0)) ++crossings;
  return crossings / 2.0 / (double(e - b) / rate);
}

struct FormatCase {
  const char* name;
  int format;
  int rate;
  int channels;
};

// Printed by name in the test log (else gtest dumps the struct's bytes).
void PrintTo(const FormatCase& c, std::ostream* os) { *os << c.name << " (" << c.rate << " Hz, " << c.channels << " ch)"; }

class AudioFormats : public ::testing::TestWithParam<FormatCase> {};

TEST_P(AudioFormats, LoadsAs16kMono) {
  const auto& c = GetParam();
  fs::path p = write_tone(c.name, c.format, c.rate, c.channels, 1.5);
  auto clip = load_audio(p);
  ASSERT_TRUE(clip) << clip.error().describe();
  EXPECT_EQ(clip->sample_rate, kSpeechRate);
  EXPECT_EQ(clip->source_rate, c.rate);
  EXPECT_EQ(clip->source_channels, c.channels);
  EXPECT_NEAR(clip->source_duration, 1.5, 1e-3);
  EXPECT_EQ(clip->samples.size(), static_cast<std::size_t>(1.5 * kSpeechRate));
  // Mono = mean of the channels: amplitude 0.5 * mean(1, 1/2, ...); RMS of a sine is amp / sqrt(2).
  double mean_gain = 0;
  for (int ch = 0; ch < c.channels; ++ch) mean_gain += 1.0 / (ch + 1);
  mean_gain /= c.channels;
  const double expect_rms = 0.5 * mean_gain / std::sqrt(2.0);
  const std::size_t b = 4000, e = 20000;  // away from the resampler's edges
  EXPECT_NEAR(rms(clip->samples, b, e), expect_rms, 0.02 * expect_rms + 0.002) << c.name;
  EXPECT_NEAR(frequency(clip->samples, b, e, kSpeechRate), 440.0, 3.0) << c.name;
  auto pcm = clip->to_int16();
  EXPECT_EQ(pcm.size(), clip->samples.size());
}

INSTANTIATE_TEST_SUITE_P(
    All, AudioFormats,
    ::testing::Values(FormatCase{"pcm16_16k.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1},
                      FormatCase{"pcm16_8k.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 8000, 1},
                      FormatCase{"pcm24_48k_stereo.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_24, 48000, 2},
                      FormatCase{"float_44k.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 44100, 1},
                      FormatCase{"double_22k_3ch.wav", SF_FORMAT_WAV | SF_FORMAT_DOUBLE, 22050, 3},
                      FormatCase{"pcm16_48k.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 48000, 1},
                      FormatCase{"vorbis_32k_stereo.ogg", SF_FORMAT_OGG | SF_FORMAT_VORBIS, 32000, 2}),
    [](const auto& test_info) {
      std::string n = test_info.param.name;
      for (auto& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

TEST(Audio, MissingFileIsNotFound) {
  auto r = load_audio(temp_dir() / "does_not_exist.wav");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
}

TEST(Audio, EmptyFileIsInvalid) {
  fs::path p = temp_dir() / "empty.wav";
  std::ofstream(p).close();
  auto r = load_audio(p);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
  EXPECT_NE(r.error().message.find("empty"), std::string::npos) << r.error().message;
}

TEST(Audio, TruncatedHeaderIsInvalid) {
  fs::path full = write_tone("full.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, 0.5);
  std::string bytes = read_bytes(full);
  fs::path p = temp_dir() / "truncated_header.wav";
  std::ofstream(p, std::ios::binary).write(bytes.data(), 20);
  auto r = load_audio(p);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
}

TEST(Audio, TruncatedDataKeepsWhatIsThere) {
  fs::path full = write_tone("full2.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, 1.0);
  std::string bytes = read_bytes(full);
  fs::path p = temp_dir() / "truncated_data.wav";
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  auto r = load_audio(p);
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_GT(r->source_duration, 0.4);
  EXPECT_LT(r->source_duration, 0.6);
}

TEST(Audio, ZeroSamplesIsInvalid) {
  fs::path p = write_tone("zero.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, 0.0);
  auto r = load_audio(p);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
  EXPECT_NE(r.error().message.find("no samples"), std::string::npos) << r.error().message;
}

TEST(Audio, NonAudioFileIsInvalid) {
  fs::path p = temp_dir() / "notes.wav";
  std::ofstream(p) << "this is a text file, not a RIFF/WAVE file\n";
  auto r = load_audio(p);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
}

TEST(Audio, FolderIsInvalidArgument) {
  auto r = load_audio(temp_dir());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
}

TEST(Audio, ConvertRejectsBadInput) {
  std::vector<float> s(10, 0.1f);
  EXPECT_FALSE(convert_audio(s, 0, 1));
  EXPECT_FALSE(convert_audio(s, 16000, 3));  // 10 is not a multiple of 3
  EXPECT_FALSE(convert_audio({}, 16000, 1));
  auto ok = convert_audio(s, 8000, 2);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->samples.size(), 10u);  // 5 frames at 8 kHz -> 10 samples at 16 kHz
}

// Peak resident memory of this process (VmHWM, kB), and a reset of that peak to the current size.
long peak_resident_kb() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}
bool reset_peak_resident() { return static_cast<bool>(std::ofstream("/proc/self/clear_refs") << "5"); }

TEST(Audio, TenMinuteFileStreamsWithBoundedMemory) {
  // 10 minutes of 48 kHz stereo float: 230 MB read whole as float, 460 MB as doubles; the loader
  // streams blocks, so the peak grows by little more than the 38 MB of 16 kHz mono output.
  const double minutes = 10;
  fs::path p = write_tone("long.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 48000, 2, minutes * 60, 300.0);
  ASSERT_TRUE(reset_peak_resident()) << "cannot reset the peak resident size (/proc/self/clear_refs)";
  const long before_kb = peak_resident_kb();
  ASSERT_GT(before_kb, 0) << "no VmHWM in /proc/self/status";
  auto r = load_audio(p);
  const long growth_kb = peak_resident_kb() - before_kb;
  ASSERT_TRUE(r) << r.error().describe();
  ASSERT_EQ(r->samples.size(), static_cast<std::size_t>(minutes * 60 * kSpeechRate));
  const long output_kb = static_cast<long>(r->samples.capacity() * sizeof(float) / 1024);
  // Measured: growth = the output + ~1 MB (soxr's state, one block). A 16 MB margin is far below
  // reading the file whole (230 MB) or a doubled output vector (38 MB).
  std::printf("peak resident growth while loading: %.1f MB for %.1f MB of output\n", growth_kb / 1024.0,
              output_kb / 1024.0);
  EXPECT_LE(growth_kb, output_kb + 16 * 1024);
  EXPECT_LE(r->samples.capacity(), r->samples.size() + 2048);  // no slack beyond the output
  // The tone is intact at the very end (timing kept).
  const std::size_t n = r->samples.size();
  EXPECT_NEAR(frequency(r->samples, n - 32000, n - 1000, kSpeechRate), 300.0, 2.0);
}

AudioClip bursts(const std::vector<std::pair<double, double>>& on, double total, double noise = 0.001) {
  std::vector<float> s(static_cast<std::size_t>(total * kSpeechRate));
  unsigned x = 1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    x = x * 1664525u + 1013904223u;
    s[i] = static_cast<float>(noise * ((x >> 8) / double(1u << 24) - 0.5));
    double t = double(i) / kSpeechRate;
    for (auto [b, e] : on)
      if (t >= b && t < e) s[i] += static_cast<float>(0.3 * std::sin(2 * std::numbers::pi * 200 * t));
  }
  auto c = convert_audio(s, kSpeechRate, 1);
  return std::move(c.value());
}

TEST(Vad, SplitsAtPausesOnTheOriginalClock) {
  AudioClip clip = bursts({{0.5, 2.0}, {2.1, 3.0}, {4.0, 5.5}}, 6.0);
  auto u = split_at_pauses(clip);
  ASSERT_EQ(u.size(), 2u);  // the 100 ms gap does not split, the 1 s pause does
  EXPECT_NEAR(u[0].start(), 0.5 - 0.15, 0.03);
  EXPECT_NEAR(u[0].stop(), 3.0 + 0.2 + 0.15, 0.05);
  EXPECT_NEAR(u[1].start(), 4.0 - 0.15, 0.03);
  EXPECT_LE(u[1].stop(), 6.0);
  EXPECT_GE(u[1].stop(), 5.5);
}

TEST(Vad, SilenceHasNoUtterances) {
  AudioClip clip = bursts({}, 3.0, 0.0);
  EXPECT_TRUE(split_at_pauses(clip).empty());
  auto pieces = split_for_decoding(clip, 30.0);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].end, clip.samples.size());
}

TEST(Vad, LongSpeechIsCutAndPiecesTileTheClip) {
  AudioClip clip = bursts({{0.2, 75.0}, {76.0, 80.0}}, 81.0);
  VadConfig cfg;
  cfg.max_utterance_s = 20.0;
  for (const auto& u : split_at_pauses(clip, cfg)) EXPECT_LE(u.stop() - u.start(), 20.0 + 1e-6);
  auto pieces = split_for_decoding(clip, 20.0);
  ASSERT_FALSE(pieces.empty());
  EXPECT_EQ(pieces.front().begin, 0u);
  EXPECT_EQ(pieces.back().end, clip.samples.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    EXPECT_LE(pieces[i].stop() - pieces[i].start(), 20.0 + 1e-6);
    EXPECT_LT(pieces[i].begin, pieces[i].end);
    if (i) {
      EXPECT_EQ(pieces[i].begin, pieces[i - 1].end);
    }
  }
}

}  // namespace
}  // namespace persona

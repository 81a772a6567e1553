// A video file's own audio track (load_video_audio): the same clip as the track extracted to a WAV by
// ffmpeg and read by load_audio; a track that starts after the video is preceded by silence; files
// without an audio stream, corrupt, truncated or missing give clear errors. The videos are made here
// with ffmpeg (scripts/packages.txt), from its test sources.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "persona/tracker/audio.h"
#include "support/test_env.h"

namespace persona {
namespace {

namespace fs = std::filesystem;

// Runs ffmpeg with `args` (quiet, no stdin); true when it succeeds.
bool ffmpeg(const std::string& args) {
  const std::string cmd = "ffmpeg -nostdin -hide_banner -loglevel error -y " + args;
  return std::system(cmd.c_str()) == 0;
}

// 2 s of 160x120 test pattern at 25 fps; `audio` (lavfi source text) muxed when not empty.
fs::path make_video(const std::string& name, const std::string& audio, const std::string& codecs) {
  const fs::path p = test::test_temp_dir() / name;
  std::string args = "-f lavfi -i testsrc=size=160x120:rate=25:duration=2 ";
  if (!audio.empty()) args += "-f lavfi -i \"" + audio + "\" ";
  args += codecs + " \"" + p.string() + "\"";
  EXPECT_TRUE(ffmpeg(args)) << args;
  return p;
}

// The start of a file's first stream of `kind` (v or a), in seconds, by ffprobe.
double stream_start_s(const fs::path& file, const std::string& kind) {
  const fs::path out = test::test_temp_dir() / (file.filename().string() + "." + kind + ".start");
  const std::string cmd = "ffprobe -v error -select_streams " + kind + ":0 -show_entries stream=start_time -of csv=p=0 \"" +
                          file.string() + "\" > \"" + out.string() + "\"";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  double start = 0.0;
  std::ifstream(out) >> start;
  return start;
}

const char* kStereoTone = "sine=frequency=330:sample_rate=44100:duration=1.5[a];sine=frequency=550:sample_rate=44100:"
                          "duration=1.5[b];[a][b]amerge=inputs=2";

// A stereo 44.1 kHz track in MP4 (AAC) and in MPEG-PS (MP2, like the GRID clips): decoded, down-mixed and
// resampled exactly as the same samples in a float WAV (ffmpeg's own decode of the track) through
// load_audio. Measured: identical, sample for sample (max difference 0).
TEST(VideoAudio, MatchesTheTrackExtractedToAWav) {
  for (const std::string codecs : {"-c:v libx264 -pix_fmt yuv420p -c:a aac", "-c:v mpeg1video -c:a mp2 -f mpeg"}) {
    SCOPED_TRACE(codecs);
    const std::string ext = codecs.find("mpeg1video") != std::string::npos ? ".mpg" : ".mp4";
    const fs::path video = make_video("tone" + ext, kStereoTone, codecs);
    const fs::path wav = test::test_temp_dir() / ("tone" + ext + ".wav");
    // The clip is on the video stream's clock: MPEG-PS starts its video a little after its audio, so
    // the extraction drops the same source samples (ffmpeg -vn keeps the audio's own start).
    const double lead_s = stream_start_s(video, "v") - stream_start_s(video, "a");
    ASSERT_GE(lead_s, 0.0) << "these muxers start the audio first";
    const std::string trim = " -af atrim=start_sample=" + std::to_string(std::llround(lead_s * 44100));
    ASSERT_TRUE(ffmpeg("-i \"" + video.string() + "\" -vn" + trim + " -c:a pcm_f32le \"" + wav.string() + "\""));
    auto own = load_video_audio(video);
    ASSERT_TRUE(own.ok()) << own.error().describe();
    auto extracted = load_audio(wav);
    ASSERT_TRUE(extracted.ok()) << extracted.error().describe();
    EXPECT_EQ(own->sample_rate, kSpeechRate);
    EXPECT_EQ(own->source_rate, 44100);
    EXPECT_EQ(own->source_channels, 2);
    EXPECT_NEAR(own->duration(), 1.5, 0.05);
    ASSERT_EQ(own->samples.size(), extracted->samples.size());
    float worst = 0.0f, peak = 0.0f;
    for (std::size_t i = 0; i < own->samples.size(); ++i) {
      worst = std::max(worst, std::abs(own->samples[i] - extracted->samples[i]));
      peak = std::max(peak, std::abs(own->samples[i]));
    }
    EXPECT_EQ(worst, 0.0f);
    EXPECT_GT(peak, 0.05f) << "the tone is there";
  }
}

// An audio stream that starts 0.5 s into the video: its first half second is silence on the video's clock.
TEST(VideoAudio, ALateTrackStartsWithSilence) {
  const fs::path late = test::test_temp_dir() / "late.mkv";
  ASSERT_TRUE(ffmpeg("-f lavfi -i testsrc=size=160x120:rate=25:duration=2 -itsoffset 0.5 -f lavfi -i "
                     "sine=frequency=440:sample_rate=16000:duration=1 -map 0:v -map 1:a -c:v mpeg4 -c:a flac \"" +
                     late.string() + "\""));
  auto clip = load_video_audio(late);
  ASSERT_TRUE(clip.ok()) << clip.error().describe();
  EXPECT_NEAR(clip->duration(), 1.5, 0.03);
  auto rms = [&](double from, double to) {
    double sum = 0;
    std::size_t n = 0;
    for (auto i = std::size_t(from * kSpeechRate); i < std::size_t(to * kSpeechRate); ++i, ++n)
      sum += double(clip->samples[i]) * clip->samples[i];
    return std::sqrt(sum / double(n));
  };
  EXPECT_LT(rms(0.0, 0.45), 1e-4);
  EXPECT_GT(rms(0.6, 1.4), 0.06);  // lavfi sine: amplitude 1/8, rms 0.088
}

TEST(VideoAudio, NoAudioStreamIsNotFound) {
  const fs::path video = make_video("silent.mp4", "", "-c:v libx264 -pix_fmt yuv420p");
  auto clip = load_video_audio(video);
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.error().code, ErrorCode::not_found);
  EXPECT_NE(clip.error().message.find("no audio stream"), std::string::npos) << clip.error().describe();
}

TEST(VideoAudio, MissingCorruptAndEmptyFilesAreClearErrors) {
  auto missing = load_video_audio(test::test_temp_dir() / "nope.mp4");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::not_found);

  const fs::path empty = test::test_temp_dir() / "empty.mp4";
  std::ofstream(empty).close();
  auto e = load_video_audio(empty);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ErrorCode::invalid_data) << e.error().describe();

  const fs::path junk = test::test_temp_dir() / "junk.mp4";
  std::ofstream(junk, std::ios::binary) << std::string(5000, '\x5a');
  auto j = load_video_audio(junk);
  ASSERT_FALSE(j.ok());
  EXPECT_EQ(j.error().code, ErrorCode::invalid_data) << j.error().describe();

  auto folder = load_video_audio(test::test_temp_dir());
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().code, ErrorCode::invalid_argument);
}

// An MPEG-PS file cut in the middle: the audio that is there decodes (a warning says the file is
// damaged); cut inside its header, nothing decodes: invalid_data.
TEST(VideoAudio, TruncatedFileKeepsWhatDecodes) {
  const fs::path video = make_video("whole.mpg", kStereoTone, "-c:v mpeg1video -c:a mp2 -f mpeg");
  const auto size = fs::file_size(video);
  std::string bytes(size, '\0');
  std::ifstream(video, std::ios::binary).read(bytes.data(), std::streamsize(size));
  const fs::path half = test::test_temp_dir() / "half.mpg";
  std::ofstream(half, std::ios::binary).write(bytes.data(), std::streamsize(size / 2));
  auto clip = load_video_audio(half);
  ASSERT_TRUE(clip.ok()) << clip.error().describe();
  EXPECT_GT(clip->duration(), 0.2);
  EXPECT_LT(clip->duration(), 1.5);
  const fs::path head = test::test_temp_dir() / "head.mpg";
  std::ofstream(head, std::ios::binary).write(bytes.data(), 20);
  auto none = load_video_audio(head);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::invalid_data) << none.error().describe();
}

}  // namespace
}  // namespace persona

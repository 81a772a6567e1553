// Frame sources: a video file written here with OpenCV, image sequences, host buffers in every pixel
// format; and the bad input each must turn into an error, not a crash: corrupt, truncated and empty
// files, a video without frames, a file without a video stream, absurd host-buffer sizes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "persona/tracker/audio.h"
#include "persona/tracker/video.h"
#include "support/test_env.h"

namespace persona {
namespace {

namespace fs = std::filesystem;

// A folder of its own for each test, removed after it.
class VideoFiles : public testing::Test {
 protected:
  fs::path path(const std::string& name) const { return dir_ / name; }

  // `frames` frames of 160x120 at 25 fps: a grey ramp with a bright square moving right by 4 px a frame.
  fs::path write_video(const std::string& name, int frames, const std::string& codec = "mp4v") {
    const fs::path p = path(name);
    cv::VideoWriter writer(p.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]),
                           25.0, cv::Size(160, 120));
    EXPECT_TRUE(writer.isOpened()) << "OpenCV cannot write " << p;
    for (int i = 0; i < frames; ++i) writer.write(test_image(i));
    writer.release();
    return p;
  }
  static cv::Mat test_image(int i) {
    cv::Mat image(120, 160, CV_8UC3, cv::Scalar(40, 80, 120));  // BGR
    cv::rectangle(image, cv::Rect(20 + 4 * i, 40, 32, 32), cv::Scalar(230, 230, 230), cv::FILLED);
    return image;
  }

  test::TempDir dir_;
};

// The colour of pixel (x, y) of a frame.
cv::Vec3b rgb_at(const VideoFrame& f, int x, int y) {
  const std::uint8_t* p = &f.rgb[(std::size_t(y) * std::size_t(f.width) + std::size_t(x)) * 3];
  return {p[0], p[1], p[2]};
}

TEST_F(VideoFiles, ReadsEveryFrameWithItsTime) {
  const fs::path p = write_video("clip.mp4", 20);
  auto source = open_video_file(p);
  ASSERT_TRUE(source.ok()) << source.error().describe();
  EXPECT_EQ((*source)->width(), 160);
  EXPECT_EQ((*source)->height(), 120);
  EXPECT_NEAR((*source)->fps(), 25.0, 0.01);
  int n = 0;
  double last = -1;
  while (true) {
    auto f = (*source)->next();
    ASSERT_TRUE(f.ok()) << f.error().describe();
    if (!f->has_value()) break;
    const VideoFrame& frame = **f;
    EXPECT_NEAR(frame.time_s, n / 25.0, 1e-3) << "frame " << n;
    EXPECT_GT(frame.time_s, last);
    last = frame.time_s;
    // The square (lossy codec: within a few levels) and the background, in RGB order.
    const cv::Vec3b square = rgb_at(frame, 20 + 4 * n + 16, 56), background = rgb_at(frame, 150, 10);
    EXPECT_GT(square[0], 200);
    EXPECT_NEAR(background[0], 120, 12);
    EXPECT_NEAR(background[2], 40, 12);
    ++n;
  }
  EXPECT_EQ(n, 20);
  auto after = (*source)->next();  // the end stays the end
  ASSERT_TRUE(after.ok());
  EXPECT_FALSE(after->has_value());
}

TEST_F(VideoFiles, MissingFileIsNotFound) {
  auto r = open_video_file(path("nothing_here.mp4"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
}

TEST_F(VideoFiles, EmptyFileIsInvalid) {
  std::ofstream(path("empty.mp4")).close();
  auto r = open_video_file(path("empty.mp4"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
}

TEST_F(VideoFiles, CorruptFileIsInvalid) {
  std::mt19937 rng(3);
  std::ofstream out(path("noise.mp4"), std::ios::binary);
  for (int i = 0; i < 64 * 1024; ++i) out.put(char(rng() & 0xff));
  out.close();
  auto r = open_video_file(path("noise.mp4"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
  std::printf("corrupt: %s\n", r.error().describe().c_str());
}

// An mp4 cut in half loses its index (written at the end): nothing decodes.
TEST_F(VideoFiles, TruncatedMp4IsInvalid) {
  const fs::path p = write_video("cut.mp4", 20);
  fs::resize_file(p, fs::file_size(p) / 2);
  auto r = open_video_file(p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
  std::printf("truncated mp4: %s\n", r.error().describe().c_str());
}

// An AVI cut in half keeps its frames up to the cut: what decodes is read, then the stream ends (or
// reports one error), never a crash.
TEST_F(VideoFiles, TruncatedAviEndsEarly) {
  const fs::path p = write_video("cut.avi", 40, "MJPG");
  fs::resize_file(p, fs::file_size(p) / 2);
  auto source = open_video_file(p);
  if (!source.ok()) {
    EXPECT_EQ(source.error().code, ErrorCode::invalid_data);
    std::printf("truncated avi: %s\n", source.error().describe().c_str());
    return;
  }
  int n = 0;
  for (;;) {
    auto f = (*source)->next();
    if (!f.ok() || !f->has_value()) break;
    ++n;
  }
  std::printf("truncated avi: %d of 40 frames decoded\n", n);
  EXPECT_GT(n, 0);
  EXPECT_LT(n, 40);
}

// A container with a header and no frames.
TEST_F(VideoFiles, VideoWithoutFramesIsInvalid) {
  const fs::path p = write_video("no_frames.mp4", 0);
  auto r = open_video_file(p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, fs::exists(p) && fs::file_size(p) > 0 ? ErrorCode::invalid_data : ErrorCode::not_found);
  std::printf("no frames: %s\n", r.error().describe().c_str());
}

// Audio only: a WAV file has no video stream.
TEST_F(VideoFiles, FileWithoutVideoStreamIsInvalid) {
  std::vector<float> tone(16000);
  for (std::size_t i = 0; i < tone.size(); ++i) tone[i] = 0.3f * float(std::sin(double(i) * 0.1));
  ASSERT_TRUE(save_wav(path("speech.wav"), tone, 16000).ok());
  auto r = open_video_file(path("speech.wav"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
  std::printf("audio only: %s\n", r.error().describe().c_str());
}

TEST_F(VideoFiles, ImageSequenceInNameOrder) {
  fs::create_directories(path("seq"));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(cv::imwrite(path("seq/frame_" + std::to_string(i) + ".png").string(), test_image(i)));
  std::ofstream(path("seq/notes.txt")) << "not an image";
  auto source = open_image_sequence(path("seq"), 10.0);
  ASSERT_TRUE(source.ok()) << source.error().describe();
  for (int i = 0; i < 3; ++i) {
    auto f = (*source)->next();
    ASSERT_TRUE(f.ok() && f->has_value());
    EXPECT_DOUBLE_EQ((*f)->time_s, i / 10.0);
    EXPECT_EQ(rgb_at(**f, 20 + 4 * i + 16, 56), cv::Vec3b(230, 230, 230));  // lossless: exact
    EXPECT_EQ(rgb_at(**f, 150, 10), cv::Vec3b(120, 80, 40));
  }
  auto end = (*source)->next();
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
}

TEST_F(VideoFiles, ImageSequenceErrors) {
  EXPECT_EQ(open_image_sequence(path("absent"), 25.0).error().code, ErrorCode::not_found);
  fs::create_directories(path("text"));
  std::ofstream(path("text/a.txt")) << "x";
  EXPECT_EQ(open_image_sequence(path("text"), 25.0).error().code, ErrorCode::invalid_data);
  fs::create_directories(path("seq"));
  ASSERT_TRUE(cv::imwrite(path("seq/a.png").string(), test_image(0)));
  EXPECT_EQ(open_image_sequence(path("seq"), 0.0).error().code, ErrorCode::invalid_argument);
  // A second image of another size, then a file that only claims to be an image.
  ASSERT_TRUE(cv::imwrite(path("seq/b.png").string(), cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0))));
  std::ofstream(path("seq/c.png")) << "not a png";
  auto source = open_image_sequence(path("seq"), 25.0);
  ASSERT_TRUE(source.ok());
  EXPECT_TRUE((*source)->next().ok());
  auto b = (*source)->next();
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().code, ErrorCode::invalid_data);
  auto c = (*source)->next();
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code, ErrorCode::invalid_data);
}

// A 5x3 image in each format with padded rows; pixel (x, y) has red 10x + y, green 100 + y, blue 200 - x.
TEST(HostFrames, EveryFormatWithStride) {
  const int w = 5, h = 3;
  for (PixelFormat format : {PixelFormat::rgb8, PixelFormat::bgr8, PixelFormat::rgba8, PixelFormat::grey8}) {
    const int bpp = bytes_per_pixel(format);
    const std::size_t stride = std::size_t(w * bpp + 7);
    std::vector<std::uint8_t> buffer(stride * h, 0xEE);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        std::uint8_t* p = &buffer[std::size_t(y) * stride + std::size_t(x * bpp)];
        const std::uint8_t r = std::uint8_t(10 * x + y), g = std::uint8_t(100 + y), b = std::uint8_t(200 - x);
        switch (format) {
          case PixelFormat::rgb8: p[0] = r, p[1] = g, p[2] = b; break;
          case PixelFormat::bgr8: p[0] = b, p[1] = g, p[2] = r; break;
          case PixelFormat::rgba8: p[0] = r, p[1] = g, p[2] = b, p[3] = 7; break;
          case PixelFormat::grey8: p[0] = r; break;
        }
      }
    auto f = frame_from_host({buffer.data(), buffer.size(), w, h, stride, format}, 1.25);
    ASSERT_TRUE(f.ok()) << f.error().describe();
    EXPECT_EQ(f->time_s, 1.25);
    ASSERT_EQ(f->rgb.size(), std::size_t(w * h * 3));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const cv::Vec3b got = rgb_at(*f, x, y);
        const cv::Vec3b want = format == PixelFormat::grey8
                                   ? cv::Vec3b(std::uint8_t(10 * x + y), std::uint8_t(10 * x + y), std::uint8_t(10 * x + y))
                                   : cv::Vec3b(std::uint8_t(10 * x + y), std::uint8_t(100 + y), std::uint8_t(200 - x));
        EXPECT_EQ(got, want) << "format " << int(format) << " at " << x << "," << y;
      }
  }
}

// No camera at that index (or a negative index) is a clear error, not an empty stream. A real camera is
// not part of the test machines; opening one is the same VideoCapture path as a file.
TEST(Camera, MissingCameraIsAnError) {
  int tried = 0;
  for (int index = 60; index < 64; ++index) {
    if (std::filesystem::exists("/dev/video" + std::to_string(index))) continue;
    ++tried;
    auto missing = open_camera(index);
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::not_found);
    EXPECT_NE(missing.error().message.find("/dev/video" + std::to_string(index)), std::string::npos)
        << missing.error().describe();
    break;
  }
  EXPECT_EQ(tried, 1) << "/dev/video60-63 all exist: no index to try";
  auto negative = open_camera(-1);
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.error().code, ErrorCode::invalid_argument);
}

TEST(HostFrames, AbsurdSizesAreErrors) {
  std::vector<std::uint8_t> buffer(64 * 64 * 4);
  const auto code = [&](HostImage image) {
    auto r = frame_from_host(image, 0.0);
    return r.ok() ? std::string("ok") : std::string(to_string(r.error().code));
  };
  const std::string bad = to_string(ErrorCode::invalid_argument);
  EXPECT_EQ(code({buffer.data(), buffer.size(), 64, 64, 0, PixelFormat::rgba8}), "ok");
  EXPECT_EQ(code({nullptr, buffer.size(), 64, 64, 0, PixelFormat::rgba8}), bad);
  EXPECT_EQ(code({buffer.data(), buffer.size(), 0, 64, 0, PixelFormat::rgb8}), bad);
  EXPECT_EQ(code({buffer.data(), buffer.size(), -5, 64, 0, PixelFormat::rgb8}), bad);
  EXPECT_EQ(code({buffer.data(), buffer.size(), 64, -1, 0, PixelFormat::rgb8}), bad);
  EXPECT_EQ(code({buffer.data(), buffer.size(), 1 << 20, 1, 0, PixelFormat::grey8}), bad);    // above kMaxFrameSide
  EXPECT_EQ(code({buffer.data(), buffer.size(), 16384, 16384, 0, PixelFormat::rgba8}), bad);  // 1 GiB claimed of 16 KiB
  EXPECT_EQ(code({buffer.data(), buffer.size(), 64, 64, 100, PixelFormat::rgb8}), bad);      // stride < row
  EXPECT_EQ(code({buffer.data(), buffer.size(), 64, 64, std::size_t(1) << 40, PixelFormat::grey8}), bad);
  EXPECT_EQ(code({buffer.data(), buffer.size() - 1, 64, 64, 0, PixelFormat::rgba8}), bad);   // one byte short
  EXPECT_EQ(code({buffer.data(), buffer.size(), 64, 64, 0, PixelFormat(42)}), bad);
  auto inf = frame_from_host({buffer.data(), buffer.size(), 8, 8, 0, PixelFormat::grey8}, HUGE_VAL);
  EXPECT_FALSE(inf.ok());
}

}  // namespace
}  // namespace persona

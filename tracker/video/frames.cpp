// Frames from OpenCV: VideoCapture (FFmpeg backend) for files, imread for image sequences, and a
// checked copy for host buffers. Everything is converted to packed RGB once, here.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "persona/core/log.h"
#include "persona/tracker/video.h"

namespace persona {
namespace {

// A frame of width x height RGB pixels and an OpenCV header over its pixels, for OpenCV to write into.
VideoFrame packed_frame(int width, int height, double time_s, cv::Mat& pixels) {
  VideoFrame f;
  f.time_s = time_s;
  f.width = width;
  f.height = height;
  f.rgb.resize(std::size_t(width) * std::size_t(height) * 3);
  pixels = cv::Mat(height, width, CV_8UC3, f.rgb.data());
  return f;
}

// Any 1-, 3- or 4-channel OpenCV image (BGR order, 8 or 16 bit) as packed RGB.
VideoFrame to_frame(const cv::Mat& image, double time_s, const std::string& where) {
  cv::Mat eight = image;
  if (image.depth() == CV_16U) image.convertTo(eight, CV_8U, 1.0 / 257.0);
  else if (image.depth() != CV_8U) fail(ErrorCode::unsupported, "pixel depth other than 8 or 16 bit", where);
  cv::Mat out;
  VideoFrame f = packed_frame(eight.cols, eight.rows, time_s, out);
  switch (eight.channels()) {
    case 1: cv::cvtColor(eight, out, cv::COLOR_GRAY2RGB); break;
    case 3: cv::cvtColor(eight, out, cv::COLOR_BGR2RGB); break;
    case 4: cv::cvtColor(eight, out, cv::COLOR_BGRA2RGB); break;
    default: fail(ErrorCode::unsupported, std::to_string(eight.channels()) + "-channel images", where);
  }
  return f;
}

class VideoFileSource final : public FrameSource {
 public:
  // `live`: a camera, whose frames are timed by the clock from its first frame (its driver's
  // timestamps are not on any clock a caller knows).
  VideoFileSource(cv::VideoCapture capture, std::string path, bool live = false)
      : capture_(std::move(capture)), path_(std::move(path)), live_(live) {
    fps_ = capture_.get(cv::CAP_PROP_FPS);
    if (!std::isfinite(fps_) || fps_ <= 0.0 || fps_ > 1000.0) fps_ = 0.0;
  }

  // Decodes the first frame (kept for the first next()); false when none decodes.
  bool start() {
    cv::Mat image;
    if (!read(image)) return false;
    pending_ = to_frame(image, time_of_last(), path_);
    width_ = pending_->width;
    height_ = pending_->height;
    return true;
  }

  Result<std::optional<VideoFrame>> next() override {
    return capture([&]() -> std::optional<VideoFrame> {
      if (pending_) {
        std::optional<VideoFrame> f = std::move(pending_);
        pending_.reset();
        return f;
      }
      if (ended_) return std::nullopt;
      cv::Mat image;
      if (!read(image)) {
        ended_ = true;
        return std::nullopt;
      }
      if (image.cols != width_ || image.rows != height_) {
        ended_ = true;
        fail(ErrorCode::invalid_data, "frame " + std::to_string(index_ - 1) + " changes the video's size", path_);
      }
      return to_frame(image, time_of_last(), path_);
    });
  }
  double fps() const override { return fps_; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  std::size_t frame_count() const override {
    if (live_) return 0;
    const double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    return std::isfinite(n) && n > 0.0 ? std::size_t(n) : 0;
  }

 private:
  // One frame; OpenCV may throw on a broken stream, which ends it.
  bool read(cv::Mat& image) {
    try {
      if (!capture_.read(image) || image.empty()) return false;
    } catch (const cv::Exception& e) {
      log::warn("{}: decoding stopped after {} frames: {}", path_, index_, e.what());
      return false;
    }
    ++index_;
    return true;
  }

  // The presentation time of the frame just read; frame index / fps where the container gives none.
  double time_of_last() {
    if (live_) {
      const auto now = std::chrono::steady_clock::now();
      if (index_ == 1) live_start_ = now;
      return std::chrono::duration<double>(now - live_start_).count();
    }
    const double ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    const double by_index = fps_ > 0.0 ? double(index_ - 1) / fps_ : double(index_ - 1);
    double t = std::isfinite(ms) && ms >= 0.0 ? ms / 1000.0 : by_index;
    // Containers without timestamps report 0 for every frame: keep time moving.
    if (index_ > 1 && t <= last_time_) t = by_index > last_time_ ? by_index : last_time_ + (fps_ > 0 ? 1.0 / fps_ : 1.0);
    last_time_ = t;
    return t;
  }

  cv::VideoCapture capture_;
  std::string path_;
  bool live_ = false;
  std::chrono::steady_clock::time_point live_start_;
  std::optional<VideoFrame> pending_;
  double fps_ = 0.0;
  int width_ = 0;
  int height_ = 0;
  long index_ = 0;
  double last_time_ = -1.0;
  bool ended_ = false;
};

VideoFrame read_image(const std::filesystem::path& path, double time_s) {
  cv::Mat image;
  try {
    image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    fail(ErrorCode::invalid_data, std::string("the image does not decode: ") + e.what(), path.string());
  }
  if (image.empty()) fail(ErrorCode::invalid_data, "the image does not decode", path.string());
  return to_frame(image, time_s, path.string());
}

class ImageSequenceSource final : public FrameSource {
 public:
  ImageSequenceSource(std::vector<std::filesystem::path> files, double fps, VideoFrame first)
      : files_(std::move(files)), fps_(fps), width_(first.width), height_(first.height), pending_(std::move(first)) {}

  Result<std::optional<VideoFrame>> next() override {
    return capture([&]() -> std::optional<VideoFrame> {
      if (pending_) {
        std::optional<VideoFrame> f = std::move(pending_);
        pending_.reset();
        return f;
      }
      if (index_ >= files_.size()) return std::nullopt;
      const std::size_t i = index_++;
      VideoFrame f = read_image(files_[i], double(i) / fps_);
      if (f.width != width_ || f.height != height_)
        fail(ErrorCode::invalid_data, "the image's size differs from the first image's", files_[i].string());
      return f;
    });
  }
  double fps() const override { return fps_; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  std::size_t frame_count() const override { return files_.size(); }

 private:
  std::vector<std::filesystem::path> files_;
  double fps_;
  int width_;
  int height_;
  std::optional<VideoFrame> pending_;
  std::size_t index_ = 1;
};

bool is_image_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm", ".tif", ".tiff", ".webp"})
    if (ext == e) return true;
  return false;
}

}  // namespace

Result<std::unique_ptr<FrameSource>> open_video_file(const std::filesystem::path& path) {
  return capture([&]() -> std::unique_ptr<FrameSource> {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) fail(ErrorCode::not_found, "no such video file", path.string());
    if (std::filesystem::file_size(path, ec) == 0) fail(ErrorCode::invalid_data, "the file is empty", path.string());
    cv::VideoCapture cap;
    bool opened = false;
    try {
      // FFmpeg only: OpenCV's other backends (image sequences, MJPEG) would take files not meant for them.
      opened = cap.open(path.string(), cv::CAP_FFMPEG) && cap.isOpened();
    } catch (const cv::Exception& e) {
      fail(ErrorCode::invalid_data, std::string("the video does not open: ") + e.what(), path.string());
    }
    if (!opened)
      fail(ErrorCode::invalid_data, "no video stream that decodes (not a video, corrupt or truncated)", path.string());
    auto source = std::make_unique<VideoFileSource>(std::move(cap), path.string());
    if (!source->start()) fail(ErrorCode::invalid_data, "the video has no frames that decode", path.string());
    log::debug("{}: video {}x{} at {:.3f} fps", path.string(), source->width(), source->height(), source->fps());
    return source;
  });
}

Result<std::unique_ptr<FrameSource>> open_camera(int index) {
  return capture([&]() -> std::unique_ptr<FrameSource> {
    const std::string where = "camera " + std::to_string(index);
    if (index < 0) fail(ErrorCode::invalid_argument, "a camera index is not negative", where);
    cv::VideoCapture cap;
    bool opened = false;
    try {
      opened = cap.open(index, cv::CAP_V4L2) && cap.isOpened();
    } catch (const cv::Exception& e) {
      fail(ErrorCode::device, std::string("the camera does not open: ") + e.what(), where);
    }
    if (!opened) fail(ErrorCode::not_found, "no such camera, or it is in use (/dev/video" + std::to_string(index) + ")", where);
    auto source = std::make_unique<VideoFileSource>(std::move(cap), where, true);
    if (!source->start()) fail(ErrorCode::device, "the camera gives no frames", where);
    log::info("{}: {}x{} at {:.1f} fps", where, source->width(), source->height(), source->fps());
    return source;
  });
}

Result<std::unique_ptr<FrameSource>> open_image_sequence(std::vector<std::filesystem::path> files, double fps) {
  return capture([&]() -> std::unique_ptr<FrameSource> {
    if (!(fps > 0.0) || !std::isfinite(fps))
      fail(ErrorCode::invalid_argument, "an image sequence needs a frame rate above 0");
    if (files.empty()) fail(ErrorCode::invalid_argument, "an image sequence needs at least one image");
    VideoFrame first = read_image(files.front(), 0.0);
    return std::make_unique<ImageSequenceSource>(std::move(files), fps, std::move(first));
  });
}

Result<std::unique_ptr<FrameSource>> open_image_sequence(const std::filesystem::path& folder, double fps) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    return Error{ErrorCode::not_found, "no such folder", folder.string()};
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (entry.is_regular_file(ec) && is_image_file(entry.path())) files.push_back(entry.path());
  if (ec) return Error{ErrorCode::io, "cannot list the folder: " + ec.message(), folder.string()};
  if (files.empty()) return Error{ErrorCode::invalid_data, "the folder holds no image files", folder.string()};
  std::sort(files.begin(), files.end());
  return open_image_sequence(std::move(files), fps);
}

int bytes_per_pixel(PixelFormat format) {
  switch (format) {
    case PixelFormat::rgb8:
    case PixelFormat::bgr8: return 3;
    case PixelFormat::rgba8: return 4;
    case PixelFormat::grey8: return 1;
  }
  return 0;
}

Result<VideoFrame> frame_from_host(const HostImage& image, double time_s) {
  const int bpp = bytes_per_pixel(image.format);
  auto bad = [](std::string message) { return Error{ErrorCode::invalid_argument, std::move(message), "host image"}; };
  if (bpp == 0) return bad("unknown pixel format");
  if (image.data == nullptr) return bad("no pixel data");
  if (image.width <= 0 || image.height <= 0 || image.width > kMaxFrameSide || image.height > kMaxFrameSide)
    return bad("size " + std::to_string(image.width) + "x" + std::to_string(image.height) + " is outside 1.." +
               std::to_string(kMaxFrameSide));
  if (!std::isfinite(time_s)) return bad("the timestamp is not finite");
  // Both sides are below 2^14, so row and buffer sizes cannot overflow once the stride is bounded.
  const std::size_t row = std::size_t(image.width) * std::size_t(bpp);
  const std::size_t stride = image.stride == 0 ? row : image.stride;
  if (stride < row) return bad("stride " + std::to_string(stride) + " is shorter than a row of " + std::to_string(row));
  if (stride > row + (std::size_t(1) << 20)) return bad("stride " + std::to_string(stride) + " is absurd");
  const std::size_t needed = stride * std::size_t(image.height - 1) + row;
  if (image.size < needed)
    return bad("buffer of " + std::to_string(image.size) + " bytes is shorter than the " + std::to_string(needed) +
               " its size and stride need");
  return capture([&] {
    const int type = bpp == 1 ? CV_8UC1 : bpp == 3 ? CV_8UC3 : CV_8UC4;
    // OpenCV does not write through this header; the const_cast only satisfies its constructor.
    cv::Mat src(image.height, image.width, type, const_cast<std::uint8_t*>(image.data), stride);
    cv::Mat out;
    VideoFrame f = packed_frame(image.width, image.height, time_s, out);
    switch (image.format) {
      case PixelFormat::rgb8: src.copyTo(out); break;
      case PixelFormat::bgr8: cv::cvtColor(src, out, cv::COLOR_BGR2RGB); break;
      case PixelFormat::rgba8: cv::cvtColor(src, out, cv::COLOR_RGBA2RGB); break;
      case PixelFormat::grey8: cv::cvtColor(src, out, cv::COLOR_GRAY2RGB); break;
    }
    return f;
  });
}

}  // namespace persona

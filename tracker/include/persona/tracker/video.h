#pragma once
// Video in: frames from files (anything OpenCV's FFmpeg backend reads: mp4, avi, webm, mpg ...), image
// sequences, and pixel buffers a host already holds, each frame with a timestamp. What comes out is
// always 8-bit RGB, top row first, tightly packed: the landmark stage and any later drawing need
// nothing else. OpenCV stays behind this header.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/error.h"

namespace persona {

struct VideoFrame {
  double time_s = 0.0;  // on the source's clock (a file: its presentation time)
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3

  bool empty() const { return width <= 0 || height <= 0; }
};

// A stream of frames. next() gives the following frame, std::nullopt at the end, or an error when the
// source breaks mid-way (a decode failure is reported once, then the stream ends).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual Result<std::optional<VideoFrame>> next() = 0;
  // Nominal frames per second (0 when the source does not say).
  virtual double fps() const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // How many frames the source expects to give (a file's container may only estimate it); 0 when it
  // does not say. For progress reports, not for loop bounds.
  virtual std::size_t frame_count() const { return 0; }
};

// A video file. Opening decodes the first frame, so that a file OpenCV cannot decode is an error here
// rather than an empty stream: not_found (no such file), invalid_data (not a video, corrupt or
// truncated so that nothing decodes, no video stream, no frames).
Result<std::unique_ptr<FrameSource>> open_video_file(const std::filesystem::path& path);

// A camera (V4L2 device /dev/video<index>), frames timed from the first one: not_found when there is no
// such camera or it is in use, device when it opens but gives no frames. The stream ends only when the
// camera stops.
Result<std::unique_ptr<FrameSource>> open_camera(int index);

// The image files of a folder (png, jpg, jpeg, bmp, ppm, pgm, tif, tiff, webp), in name order, or an
// explicit list, at `fps` (frame i at i / fps). Every image must decode and have the first one's size.
Result<std::unique_ptr<FrameSource>> open_image_sequence(const std::filesystem::path& folder, double fps);
Result<std::unique_ptr<FrameSource>> open_image_sequence(std::vector<std::filesystem::path> files, double fps);

enum class PixelFormat { rgb8, bgr8, rgba8, grey8 };
int bytes_per_pixel(PixelFormat format);

// Pixels a host holds: `height` rows of `stride` bytes, the first `width * bytes_per_pixel` of each
// row used; `size` is the length of the whole buffer (checked against width, height and stride).
struct HostImage {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  int width = 0;
  int height = 0;
  std::size_t stride = 0;  // 0: tightly packed
  PixelFormat format = PixelFormat::rgb8;
};

// Frames are at most this many pixels a side: beyond it a size is a caller's mistake, not a camera.
inline constexpr int kMaxFrameSide = 16384;

// Copies a host image into a frame. invalid_argument for a null buffer, a size of zero or above
// kMaxFrameSide, a stride shorter than a row, or a buffer shorter than width, height and stride say.
Result<VideoFrame> frame_from_host(const HostImage& image, double time_s);

}  // namespace persona

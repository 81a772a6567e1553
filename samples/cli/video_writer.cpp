#include "video_writer.h"

#include <sys/wait.h>

#include <string>

#include "persona/core/log.h"

namespace persona::cli {
namespace {

// Single-quotes a path for /bin/sh.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

Result<VideoWriter> VideoWriter::open(const std::filesystem::path& out, std::uint32_t width, std::uint32_t height,
                                      double fps, const std::filesystem::path& audio_wav, AudioLength audio_length) {
  if (width == 0 || height == 0 || width % 2 || height % 2)
    return Error{ErrorCode::invalid_argument, "video size must be even and non-zero", out.string()};
  std::string cmd = "ffmpeg -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgba -s " + std::to_string(width) +
                    "x" + std::to_string(height) + " -r " + std::to_string(fps) + " -i -";
  if (!audio_wav.empty()) {
    cmd += " -i " + shell_quote(audio_wav.string()) + " -map 0:v:0 -map 1:a:0 -c:a aac -b:a 128k";
    if (audio_length == AudioLength::of_video) cmd += " -af apad -shortest";
  }
  cmd += " -c:v libx264 -preset veryfast -crf 18 -pix_fmt yuv420p -movflags +faststart " + shell_quote(out.string());
  log::debug("video: {}", cmd);
  std::FILE* pipe = popen(cmd.c_str(), "w");
  if (!pipe) return Error{ErrorCode::io, "could not start ffmpeg (is the ffmpeg package installed?)", out.string()};
  return VideoWriter(pipe, std::size_t{width} * height * 4);
}

VideoWriter::~VideoWriter() {
  if (pipe_) (void)close();
}

Result<void> VideoWriter::write(std::span<const std::uint8_t> rgba8) {
  if (!pipe_) return Error{ErrorCode::invalid_argument, "video writer is closed", {}};
  if (rgba8.size() != bytes_per_frame_) return Error{ErrorCode::invalid_argument, "frame size does not match the video", {}};
  if (std::fwrite(rgba8.data(), 1, rgba8.size(), pipe_) != rgba8.size())
    return Error{ErrorCode::io, "ffmpeg stopped reading frames", {}};
  return {};
}

Result<void> VideoWriter::close() {
  if (!pipe_) return {};
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return Error{ErrorCode::io, "ffmpeg failed to write the video (exit status " + std::to_string(status) + ")", {}};
  return {};
}

}  // namespace persona::cli

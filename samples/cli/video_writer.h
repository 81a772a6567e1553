#pragma once
// Writes rendered frames (RGBA8) and an optional WAV track to a video file by piping raw frames into
// ffmpeg (Debian's ffmpeg package): H.264 in MP4, yuv420p so that every player shows it.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>

#include "persona/core/error.h"

namespace persona::cli {

// How long the audio track of the file is: the WAV's own length, or the frames' (the WAV padded with
// silence or cut at the last frame).
enum class AudioLength { of_audio, of_video };

class VideoWriter {
 public:
  static Result<VideoWriter> open(const std::filesystem::path& out, std::uint32_t width, std::uint32_t height,
                                  double fps, const std::filesystem::path& audio_wav,
                                  AudioLength audio_length = AudioLength::of_audio);
  VideoWriter(VideoWriter&& o) noexcept : pipe_(o.pipe_), bytes_per_frame_(o.bytes_per_frame_) { o.pipe_ = nullptr; }
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  VideoWriter& operator=(VideoWriter&&) = delete;
  ~VideoWriter();

  Result<void> write(std::span<const std::uint8_t> rgba8);
  // Waits for ffmpeg; an error when it failed.
  Result<void> close();

 private:
  VideoWriter(std::FILE* pipe, std::size_t bytes) : pipe_(pipe), bytes_per_frame_(bytes) {}
  std::FILE* pipe_ = nullptr;
  std::size_t bytes_per_frame_ = 0;
};

}  // namespace persona::cli

#pragma once
// `persona track --render-out`: what a person wants to see of a track. Each input frame with its 68
// landmarks drawn as small dots, beside the avatar driven by that frame's FaceState (the ARKit weights,
// and the head turned by the pose's rotation about the face's centre; the translation is left out so
// that the avatar stays framed), rendered offscreen by the engine and muxed with the audio.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "persona/tracker/tracker.h"
#include "persona/tracker/video.h"
#include "video_writer.h"

namespace persona::cli {

class TrackRenderer {
 public:
  // The video is the frame's width plus a square avatar panel of the frame's height (both rounded up to
  // even sizes), at `fps`, with `audio_wav` (empty: none) padded or cut to the frames' length. Errors:
  // not_found for a missing avatar; invalid_data for an avatar without ARKit-named targets; the
  // engine's and ffmpeg's.
  static Result<TrackRenderer> open(const std::filesystem::path& out, const std::string& avatar, int frame_width,
                                    int frame_height, double fps, const std::filesystem::path& audio_wav);

  // One frame: the input with its landmarks, and the avatar showing `tracked.face` (the rest pose
  // before the first face).
  Result<void> add(const VideoFrame& frame, const face::TrackedFrame& tracked);
  // Waits for ffmpeg to finish the file.
  Result<void> close();

 private:
  TrackRenderer() = default;
  std::shared_ptr<const AvatarAsset> asset_;
  std::unique_ptr<Engine> engine_;
  AvatarId avatar_ = 0;
  std::optional<ArkitBinding> binding_;
  RenderView view_;
  Camera camera_;          // the orbit camera framing the face at rest
  glm::vec3 face_centre_{0.0f};
  int frame_width_ = 0, frame_height_ = 0, width_ = 0, height_ = 0;
  std::optional<VideoWriter> writer_;
  std::vector<std::uint8_t> canvas_;  // RGBA, width_ x height_
};

}  // namespace persona::cli

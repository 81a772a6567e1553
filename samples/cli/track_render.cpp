#include "track_render.h"

#include <algorithm>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "persona/core/log.h"

namespace persona::cli {
namespace {

int even(int n) { return n + (n % 2); }

// A filled disc of radius r (pixels) at p in an RGBA canvas `stride` pixels wide, clipped to [0, w) x [0, h).
void dot(std::vector<std::uint8_t>& rgba, int stride, int w, int h, glm::vec2 p, int r) {
  // Landmarks put pixel centres at +0.5.
  const int cx = int(std::floor(p.x)), cy = int(std::floor(p.y));
  for (int y = std::max(0, cy - r); y <= std::min(h - 1, cy + r); ++y)
    for (int x = std::max(0, cx - r); x <= std::min(w - 1, cx + r); ++x) {
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) > r * r) continue;
      std::uint8_t* px = &rgba[(std::size_t(y) * std::size_t(stride) + std::size_t(x)) * 4];
      px[0] = 40;
      px[1] = 255;
      px[2] = 40;
    }
}

}  // namespace

Result<TrackRenderer> TrackRenderer::open(const std::filesystem::path& out, const std::string& avatar, int frame_width,
                                          int frame_height, double fps, const std::filesystem::path& audio_wav) {
  std::error_code ec;
  if (!std::filesystem::exists(avatar, ec)) return Error{ErrorCode::not_found, "avatar file not found", avatar};
  if (frame_width <= 0 || frame_height <= 0 || fps <= 0.0)
    return Error{ErrorCode::invalid_argument, "the frames need a size and a rate", out.string()};
  TrackRenderer r;
  auto asset = load_gltf(avatar);
  if (!asset) return asset.error();
  r.asset_ = *asset;
  r.binding_ = bind_arkit(*r.asset_);
  if (r.binding_->bound() == 0) return Error{ErrorCode::invalid_data, "the avatar has no ARKit-named morph targets", avatar};
  auto engine = Engine::create();
  if (!engine) return engine.error();
  r.engine_ = std::move(*engine);
  auto id = r.engine_->add_avatar(r.asset_);
  if (!id) return id.error();
  r.avatar_ = *id;

  r.frame_width_ = frame_width;
  r.frame_height_ = frame_height;
  r.height_ = even(frame_height);
  const int panel = r.height_ + (frame_width + r.height_) % 2;  // keeps the total width even
  r.width_ = frame_width + panel;
  r.view_.width = std::uint32_t(panel);
  r.view_.height = std::uint32_t(r.height_);
  // Frame the face (what the targets move), as the demo does.
  const Bounds face = world_bounds(*r.asset_, AvatarPose::rest(*r.asset_), true);
  if (!face.empty()) {
    r.view_.frame = face;
    r.face_centre_ = 0.5f * (face.min + face.max);
  }
  auto camera = r.engine_->camera_for(r.avatar_, r.view_);
  if (!camera) return camera.error();
  r.camera_ = *camera;
  r.canvas_.assign(std::size_t(r.width_) * std::size_t(r.height_) * 4, 0);
  for (std::size_t i = 3; i < r.canvas_.size(); i += 4) r.canvas_[i] = 255;
  auto writer = VideoWriter::open(out, std::uint32_t(r.width_), std::uint32_t(r.height_), fps, audio_wav,
                                  AudioLength::of_video);
  if (!writer) return writer.error();
  r.writer_.emplace(std::move(*writer));
  return r;
}

Result<void> TrackRenderer::add(const VideoFrame& frame, const face::TrackedFrame& tracked) {
  if (frame.width != frame_width_ || frame.height != frame_height_)
    return Error{ErrorCode::invalid_argument, "a frame of another size than the video's", "--render-out"};
  AvatarPose& pose = *engine_->pose(avatar_);
  std::array<float, kNumArkit> weights{};
  RenderView view = view_;
  view.camera = camera_;
  if (tracked.face) {
    weights = tracked.face->arkit();
    // Turning the head by R about the face's centre is turning the world under the same camera.
    const auto& q = tracked.face->pose.rotation;  // x, y, z, w
    const glm::mat4 turn = glm::translate(glm::mat4(1.0f), face_centre_) *
                           glm::mat4_cast(glm::quat(q[3], q[0], q[1], q[2])) *
                           glm::translate(glm::mat4(1.0f), -face_centre_);
    view.camera->view = camera_.view * turn;
  }
  apply_arkit_weights(*binding_, weights, pose);
  auto image = engine_->render_offscreen(avatar_, view);
  if (!image) return image.error();

  const auto w = std::size_t(width_);
  for (int y = 0; y < frame_height_; ++y)
    for (int x = 0; x < frame_width_; ++x) {
      const std::uint8_t* src = &frame.rgb[(std::size_t(y) * std::size_t(frame_width_) + std::size_t(x)) * 3];
      std::uint8_t* dst = &canvas_[(std::size_t(y) * w + std::size_t(x)) * 4];
      dst[0] = src[0];
      dst[1] = src[1];
      dst[2] = src[2];
    }
  if (tracked.landmarks.has_face()) {
    const int radius = std::max(1, frame_height_ / 240);
    for (const glm::vec2& p : tracked.landmarks.points) dot(canvas_, width_, frame_width_, frame_height_, p, radius);
  }
  const auto panel = std::size_t(image->width);
  for (std::size_t y = 0; y < std::size_t(image->height); ++y)
    std::copy_n(&image->rgba8[y * panel * 4], panel * 4, &canvas_[(y * w + std::size_t(frame_width_)) * 4]);
  return writer_->write(canvas_);
}

Result<void> TrackRenderer::close() {
  if (!writer_) return {};
  auto closed = writer_->close();
  writer_.reset();
  return closed;
}

}  // namespace persona::cli

// persona render: one image of an avatar at given morph weights and orbit angles.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "command.h"
#include "persona/core/log.h"
#include "persona/assets/rendered_landmarks.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "render_support.h"

namespace persona::cli {

std::string default_avatar_path() {
  return std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb";
}

int render_to_png(const RenderRequest& r) {
  if (!std::filesystem::exists(r.avatar)) {
    log::error("avatar file not found: {}", r.avatar);
    return kMissingFile;
  }
  auto asset = load_gltf(r.avatar);
  if (!asset) {
    log::error("{}", asset.error().describe());
    return exit_code_for(asset.error());
  }
  auto engine = Engine::create();
  if (!engine) {
    log::error("{}", engine.error().describe());
    return exit_code_for(engine.error());
  }
  auto id = (*engine)->add_avatar(*asset);
  if (!id) {
    log::error("{}", id.error().describe());
    return exit_code_for(id.error());
  }
  if (!r.weights.empty()) set_weights_by_name(**asset, *(*engine)->pose(*id), r.weights);  // warns about unknown names
  auto image = (*engine)->render_offscreen(*id, r.view);
  if (!image) {
    log::error("{}", image.error().describe());
    return exit_code_for(image.error());
  }
  const std::filesystem::path out(r.out);
  if (out.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(out.parent_path(), ec);
  }
  if (auto w = write_png(r.out, *image); !w) {
    log::error("{}", w.error().describe());
    return kFailed;
  }
  if (!r.landmarks_out.empty()) {
    auto ann = read_landmark_annotation(r.avatar);
    auto pts = ann ? rendered_landmarks(*ann, **asset, *(*engine)->pose(*id), image->view, image->projection,
                                        int(image->width), int(image->height))
                   : Result<std::vector<glm::vec2>>(ann.error());
    if (!pts || !write_landmarks_json(r.landmarks_out, *pts)) {
      log::error("--landmarks-out: {}", pts ? "cannot write " + r.landmarks_out : pts.error().describe());
      return pts ? kFailed : exit_code_for(pts.error());
    }
  }
  log::info("render: {} ({}x{}, yaw {}, pitch {}) -> {}", r.avatar, r.view.width, r.view.height, r.view.yaw_deg,
            r.view.pitch_deg, r.out);
  return kOk;
}

namespace {

struct RenderOptions {
  std::string avatar;
  std::string weights;
  std::string weights_json;
  std::string size = "512x512";
  float yaw = 0.0f;
  float pitch = 0.0f;
  std::string out;
  std::string landmarks_out;
};

// "name=value,name=value"
bool parse_weights(const std::string& text, std::map<std::string, float>& out) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) return false;
    try {
      std::size_t used = 0;
      const std::string value = item.substr(eq + 1);
      const float v = std::stof(value, &used);
      if (used != value.size()) return false;
      out[item.substr(0, eq)] = v;
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

int run_render(const RenderOptions& o) {
  RenderRequest r;
  r.avatar = o.avatar.empty() ? default_avatar_path() : o.avatar;
  r.out = o.out;
  r.landmarks_out = o.landmarks_out;
  unsigned w = 0, h = 0;
  char x = 0;
  std::istringstream size(o.size);
  if (!(size >> w >> x >> h) || (x != 'x' && x != 'X') || !size.eof() || w == 0 || h == 0 || w > 8192 || h > 8192) {
    log::error("--size wants WxH (1..8192), got '{}'", o.size);
    return kUsage;
  }
  r.view.width = w;
  r.view.height = h;
  r.view.yaw_deg = o.yaw;
  r.view.pitch_deg = o.pitch;
  if (!o.weights_json.empty()) {
    std::ifstream in(o.weights_json);
    if (!in) {
      log::error("weights file not found: {}", o.weights_json);
      return kMissingFile;
    }
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      if (!j.is_object()) throw std::runtime_error("expected an object {\"name\": weight, ...}");
      for (const auto& [name, value] : j.items()) {
        if (!value.is_number()) throw std::runtime_error("weight '" + name + "' is not a number");
        r.weights[name] = value.get<float>();
      }
    } catch (const std::exception& e) {
      log::error("{}: {}", o.weights_json, e.what());
      return kFailed;
    }
  }
  if (!parse_weights(o.weights, r.weights)) {
    log::error("--weights wants name=value,name=value..., got '{}'", o.weights);
    return kUsage;
  }
  return render_to_png(r);
}

}  // namespace

PERSONA_COMMAND(
    "render", "Render an avatar at given morph weights to a PNG (offscreen, Vulkan)",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<RenderOptions>();
      sub.add_option("--avatar", o->avatar, "glTF 2.0 avatar (.gltf/.glb); default: the generated reference head");
      sub.add_option("--weights", o->weights, "morph weights by target name: name=value,name=value");
      sub.add_option("--weights-json", o->weights_json, "JSON object of target name -> weight (--weights wins)");
      sub.add_option("--yaw", o->yaw, "orbit yaw in degrees (positive: camera towards +X)")->capture_default_str();
      sub.add_option("--pitch", o->pitch, "orbit pitch in degrees (positive: from above)")->capture_default_str();
      sub.add_option("--size", o->size, "image size WxH")->capture_default_str();
      sub.add_option("--out", o->out, "output PNG")->required();
      sub.add_option("--landmarks-out", o->landmarks_out,
                     "also write the 68 projected landmarks, dlib order, in pixels: {\"landmarks\": [[x, y], ...]}");
      return [o] { return run_render(*o); };
    });

}  // namespace persona::cli

// glTF animations: loading (a broken animation is dropped with a warning) and sampling into a pose.
#include <algorithm>
#include <cmath>
#include <string>

#include "gltf_internal.h"
#include "persona/engine/gltf_loader.h"

namespace persona {
namespace gltf {
namespace {

Animation read_animation(Context& ctx, const tinygltf::Animation& ga, const std::string& w) {
  Animation anim;
  anim.name = ga.name;
  std::vector<int> remap(ga.samplers.size(), -1);  // glTF sampler -> anim.samplers (only used ones)
  for (std::size_t c = 0; c < ga.channels.size(); ++c) {
    const tinygltf::AnimationChannel& gc = ga.channels[c];
    const std::string wc = w + ".channels[" + std::to_string(c) + "]";
    AnimationChannel ch;
    if (gc.target_node < 0) continue;  // targets something else (an extension)
    if (static_cast<std::size_t>(gc.target_node) >= ctx.asset.nodes.size()) ctx.error(wc, "target node out of range");
    ch.node = gc.target_node;
    int comps = 0;
    if (gc.target_path == "translation") {
      ch.path = AnimationPath::translation;
      comps = 3;
    } else if (gc.target_path == "rotation") {
      ch.path = AnimationPath::rotation;
      comps = 4;
    } else if (gc.target_path == "scale") {
      ch.path = AnimationPath::scale;
      comps = 3;
    } else if (gc.target_path == "weights") {
      ch.path = AnimationPath::weights;
      const int mesh = ctx.asset.nodes[static_cast<std::size_t>(ch.node)].mesh;
      if (mesh < 0) ctx.error(wc, "weights channel on a node without a mesh");
      comps = static_cast<int>(ctx.asset.meshes[static_cast<std::size_t>(mesh)].target_names.size());
      if (comps == 0) ctx.error(wc, "weights channel on a mesh without morph targets");
    } else {
      ctx.error(wc, "target path '" + gc.target_path + "' not supported");
    }
    if (gc.sampler < 0 || static_cast<std::size_t>(gc.sampler) >= ga.samplers.size()) ctx.error(wc, "sampler out of range");
    int& s = remap[static_cast<std::size_t>(gc.sampler)];
    if (s < 0) {
      const tinygltf::AnimationSampler& gs = ga.samplers[static_cast<std::size_t>(gc.sampler)];
      const std::string ws = w + ".samplers[" + std::to_string(gc.sampler) + "]";
      AnimationSampler smp;
      smp.components = comps;
      if (gs.interpolation == "STEP") smp.interpolation = Interpolation::step;
      else if (gs.interpolation == "CUBICSPLINE") smp.interpolation = Interpolation::cubic_spline;
      else if (gs.interpolation.empty() || gs.interpolation == "LINEAR") smp.interpolation = Interpolation::linear;
      else ctx.error(ws, "interpolation '" + gs.interpolation + "' unknown");
      smp.input = read_floats(ctx, gs.input, TINYGLTF_TYPE_SCALAR, kFloat, ws + ".input");
      for (std::size_t k = 1; k < smp.input.size(); ++k) {
        if (smp.input[k] < smp.input[k - 1]) ctx.error(ws + ".input", "key times decrease at key " + std::to_string(k));
      }
      const int type = ch.path == AnimationPath::rotation ? TINYGLTF_TYPE_VEC4
                       : ch.path == AnimationPath::weights ? TINYGLTF_TYPE_SCALAR : TINYGLTF_TYPE_VEC3;
      const unsigned allowed = ch.path == AnimationPath::rotation || ch.path == AnimationPath::weights
                                   ? kFloat | kI8 | kU8 | kI16 | kU16 : kFloat;
      smp.output = read_floats(ctx, gs.output, type, allowed, ws + ".output");
      const std::size_t per_key = (smp.interpolation == Interpolation::cubic_spline ? 3u : 1u) * static_cast<std::size_t>(comps);
      if (smp.output.size() != smp.input.size() * per_key) {
        ctx.error(ws + ".output", std::to_string(smp.output.size()) + " values for " + std::to_string(smp.input.size()) +
                                      " keys of " + std::to_string(per_key) + " values");
      }
      anim.duration = std::max(anim.duration, smp.input.back());
      s = static_cast<int>(anim.samplers.size());
      anim.samplers.push_back(std::move(smp));
    } else if (anim.samplers[static_cast<std::size_t>(s)].components != comps) {
      ctx.error(wc, "sampler shared by channels of different sizes");
    }
    ch.sampler = s;
    anim.channels.push_back(ch);
  }
  return anim;
}

}  // namespace

void load_animations(Context& ctx) {
  for (std::size_t a = 0; a < ctx.model.animations.size(); ++a) {
    const std::string w = "animations[" + std::to_string(a) + "]";
    try {
      ctx.asset.animations.push_back(read_animation(ctx, ctx.model.animations[a], w));
    } catch (const Exception& e) {
      ctx.warn(w, "dropped: " + e.error().describe());
    }
  }
}

}  // namespace gltf

namespace {

// The value of a sampler at time t, `components` floats (componentwise; rotations use slerp_rotation).
std::vector<float> sample(const AnimationSampler& s, float t) {
  const std::size_t nc = static_cast<std::size_t>(s.components);
  const bool cubic = s.interpolation == Interpolation::cubic_spline;
  const std::size_t stride = (cubic ? 3 : 1) * nc;
  const std::size_t value_off = cubic ? nc : 0;  // cubic keys are (in-tangent, value, out-tangent)
  const auto value = [&](std::size_t k) { return s.output.begin() + static_cast<std::ptrdiff_t>(k * stride + value_off); };
  const std::size_t n = s.input.size();
  std::vector<float> out(nc);
  if (t <= s.input.front() || n == 1) {
    std::copy(value(0), value(0) + static_cast<std::ptrdiff_t>(nc), out.begin());
    return out;
  }
  if (t >= s.input.back()) {
    std::copy(value(n - 1), value(n - 1) + static_cast<std::ptrdiff_t>(nc), out.begin());
    return out;
  }
  const std::size_t k1 = static_cast<std::size_t>(std::upper_bound(s.input.begin(), s.input.end(), t) - s.input.begin());
  const std::size_t k0 = k1 - 1;
  const float dt = s.input[k1] - s.input[k0];
  const float u = dt > 0.0f ? (t - s.input[k0]) / dt : 1.0f;
  if (s.interpolation == Interpolation::step) {
    std::copy(value(k0), value(k0) + static_cast<std::ptrdiff_t>(nc), out.begin());
    return out;
  }
  if (!cubic) {
    const auto a = value(k0), b = value(k1);
    for (std::size_t c = 0; c < nc; ++c) out[c] = a[static_cast<std::ptrdiff_t>(c)] * (1.0f - u) + b[static_cast<std::ptrdiff_t>(c)] * u;
    return out;
  }
  const float u2 = u * u, u3 = u2 * u;
  const float h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  const auto base0 = s.output.begin() + static_cast<std::ptrdiff_t>(k0 * stride);
  const auto base1 = s.output.begin() + static_cast<std::ptrdiff_t>(k1 * stride);
  for (std::size_t c = 0; c < nc; ++c) {
    const auto ci = static_cast<std::ptrdiff_t>(c), ni = static_cast<std::ptrdiff_t>(nc);
    const float v0 = base0[ni + ci], b0 = base0[2 * ni + ci];  // value and out-tangent of k0
    const float a1 = base1[ci], v1 = base1[ni + ci];           // in-tangent and value of k1
    out[c] = h00 * v0 + h10 * dt * b0 + h01 * v1 + h11 * dt * a1;
  }
  return out;
}

glm::quat slerp_rotation(const AnimationSampler& s, float t) {
  // LINEAR rotations are spherical; the other modes sample componentwise and renormalize.
  if (s.interpolation == Interpolation::linear && s.input.size() > 1 && t > s.input.front() && t < s.input.back()) {
    const std::size_t k1 = static_cast<std::size_t>(std::upper_bound(s.input.begin(), s.input.end(), t) - s.input.begin());
    const std::size_t k0 = k1 - 1;
    const float dt = s.input[k1] - s.input[k0];
    const float u = dt > 0.0f ? (t - s.input[k0]) / dt : 1.0f;
    const auto q = [&](std::size_t k) {
      const float* v = s.output.data() + k * 4;
      return glm::normalize(glm::quat(v[3], v[0], v[1], v[2]));
    };
    return glm::normalize(glm::slerp(q(k0), q(k1), u));
  }
  const std::vector<float> v = sample(s, t);
  const glm::quat q(v[3], v[0], v[1], v[2]);
  const float len = glm::length(q);
  return len > 1e-12f ? q / len : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
}

}  // namespace

Result<void> sample_animation(const AvatarAsset& asset, int index, float time_s, AvatarPose& pose) {
  if (index < 0 || static_cast<std::size_t>(index) >= asset.animations.size()) {
    return Error{ErrorCode::invalid_argument, "animation " + std::to_string(index) + " out of range (" +
                                                  std::to_string(asset.animations.size()) + " animations)", asset.source};
  }
  if (!std::isfinite(time_s)) return Error{ErrorCode::invalid_argument, "time is not finite", asset.source};
  if (pose.local.size() != asset.nodes.size() || pose.weights.size() != asset.meshes.size()) {
    return Error{ErrorCode::invalid_argument, "pose does not belong to this asset", asset.source};
  }
  const Animation& anim = asset.animations[static_cast<std::size_t>(index)];
  for (const AnimationChannel& ch : anim.channels) {
    const AnimationSampler& s = anim.samplers[static_cast<std::size_t>(ch.sampler)];
    NodeTransform& t = pose.local[static_cast<std::size_t>(ch.node)];
    switch (ch.path) {
      case AnimationPath::translation: {
        const auto v = sample(s, time_s);
        t.translation = glm::vec3(v[0], v[1], v[2]);
        t.matrix.reset();
        break;
      }
      case AnimationPath::scale: {
        const auto v = sample(s, time_s);
        t.scale = glm::vec3(v[0], v[1], v[2]);
        t.matrix.reset();
        break;
      }
      case AnimationPath::rotation:
        t.rotation = slerp_rotation(s, time_s);
        t.matrix.reset();
        break;
      case AnimationPath::weights: {
        const int mesh = asset.nodes[static_cast<std::size_t>(ch.node)].mesh;
        auto& w = pose.weights[static_cast<std::size_t>(mesh)];
        const auto v = sample(s, time_s);
        w.assign(v.begin(), v.end());
        break;
      }
    }
  }
  return {};
}

}  // namespace persona

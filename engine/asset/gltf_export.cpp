// export_gltf_animation: the avatar's own glTF, re-read with tinygltf, packed into one buffer, plus one
// animation built from the face states (the binding and the head node come from the loaded AvatarAsset,
// whose node and mesh indices are the file's).
#include "persona/engine/gltf_export.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <tiny_gltf.h>

#include "persona/engine/deform.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"

namespace persona {
namespace {

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(ErrorCode::not_found, "cannot open the avatar", path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// "mixamorig:Head", "Armature.head", "HEAD" -> "head".
std::string node_key(std::string_view name) {
  if (auto cut = name.find_last_of(":.|"); cut != std::string_view::npos) name.remove_prefix(cut + 1);
  std::string key;
  for (char c : name)
    if (c != '_' && c != '-' && c != ' ') key += char(std::tolower(static_cast<unsigned char>(c)));
  return key;
}

// Targets bound per mesh (a target driven by several shapes counts once).
std::map<int, std::size_t> bound_targets_per_mesh(const ArkitBinding& binding) {
  std::map<int, std::vector<int>> seen;
  for (const auto& refs : binding.targets)
    for (const TargetRef& r : refs) {
      auto& list = seen[r.mesh];
      if (std::find(list.begin(), list.end(), r.target) == list.end()) list.push_back(r.target);
    }
  std::map<int, std::size_t> out;
  for (const auto& [mesh, list] : seen) out[mesh] = list.size();
  return out;
}

int head_node_of(const AvatarAsset& asset, const std::map<int, std::size_t>& bound_per_mesh) {
  int named = -1;
  for (std::size_t n = 0; n < asset.nodes.size(); ++n) {
    if (node_key(asset.nodes[n].name) != "head") continue;
    const bool joint = std::any_of(asset.skins.begin(), asset.skins.end(), [&](const Skin& s) {
      return std::find(s.joints.begin(), s.joints.end(), int(n)) != s.joints.end();
    });
    if (joint) return int(n);
    if (named < 0) named = int(n);
  }
  if (named >= 0) return named;
  int best = -1;
  std::size_t most = 0;
  for (std::size_t n = 0; n < asset.nodes.size(); ++n) {
    auto it = bound_per_mesh.find(asset.nodes[n].mesh);
    if (it != bound_per_mesh.end() && it->second > most) {
      most = it->second;
      best = int(n);
    }
  }
  return best >= 0 && asset.nodes[std::size_t(best)].skin < 0 ? best : -1;
}

// The encoded bytes of images that are not already in a bufferView (external files, data URIs), so
// that the .glb carries them instead of pointing at files beside the avatar.
struct ImageBytes {
  std::map<int, std::vector<unsigned char>> by_index;
};

bool keep_encoded_image(tinygltf::Image* image, int index, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void* user) {
  if (image->bufferView < 0 && size > 0) static_cast<ImageBytes*>(user)->by_index[index].assign(bytes, bytes + size);
  return true;
}

std::string image_mime_type(const std::vector<unsigned char>& b) {
  if (b.size() >= 4 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G') return "image/png";
  if (b.size() >= 2 && b[0] == 0xFF && b[1] == 0xD8) return "image/jpeg";
  return {};
}

// Appends `bytes` to the single buffer as a new bufferView (4-byte aligned, as accessors need).
int append_view(tinygltf::Model& model, const void* bytes, std::size_t size) {
  auto& data = model.buffers[0].data;
  data.resize((data.size() + 3) & ~std::size_t(3), 0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  const auto* p = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), p, p + size);
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size()) - 1;
}

int append_float_accessor(tinygltf::Model& model, const std::vector<float>& values, int type, std::size_t count) {
  tinygltf::Accessor a;
  a.bufferView = append_view(model, values.data(), values.size() * sizeof(float));
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  a.count = count;
  model.accessors.push_back(a);
  return int(model.accessors.size()) - 1;
}

// One buffer for the whole file: the GLB's binary chunk holds buffer 0 only.
void pack_into_one_buffer(tinygltf::Model& model, ImageBytes& images) {
  tinygltf::Buffer packed;
  std::vector<std::size_t> offset(model.buffers.size());
  for (std::size_t b = 0; b < model.buffers.size(); ++b) {
    packed.data.resize((packed.data.size() + 3) & ~std::size_t(3), 0);
    offset[b] = packed.data.size();
    packed.data.insert(packed.data.end(), model.buffers[b].data.begin(), model.buffers[b].data.end());
  }
  for (auto& view : model.bufferViews) {
    view.byteOffset += offset[std::size_t(view.buffer)];
    view.buffer = 0;
  }
  model.buffers.assign(1, std::move(packed));
  for (auto& [index, bytes] : images.by_index) {
    tinygltf::Image& image = model.images[std::size_t(index)];
    image.mimeType = image_mime_type(bytes);
    if (image.mimeType.empty()) fail(ErrorCode::unsupported, "an image is neither PNG nor JPEG", "images[" + std::to_string(index) + "]");
    image.bufferView = append_view(model, bytes.data(), bytes.size());
    image.uri.clear();
  }
}

tinygltf::Model read_model(const std::vector<std::uint8_t>& bytes, const std::filesystem::path& path, ImageBytes& images) {
  tinygltf::Model model;
  tinygltf::TinyGLTF parser;
  parser.SetImageLoader(&keep_encoded_image, &images);
  std::string err, warn;
  const std::string dir = path.parent_path().string();
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  const bool ok = glb ? parser.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), size, dir)
                      : parser.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()), size, dir);
  if (!ok) fail(ErrorCode::invalid_data, err.empty() ? "glTF parse failed" : err, path.string());
  return model;
}

void check_times(std::span<const FaceState> frames) {
  if (frames.empty()) fail(ErrorCode::invalid_argument, "no frames to animate", "glTF export");
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const double t = frames[f].time_s;
    if (!std::isfinite(t) || (f > 0 && !(static_cast<float>(t) > static_cast<float>(frames[f - 1].time_s))))
      fail(ErrorCode::invalid_argument,
           "frame " + std::to_string(f) + " (t = " + std::to_string(t) + " s): times must be finite and increase",
           "glTF export");
  }
}

// Rotation of a world matrix without its scale.
glm::quat world_rotation(const glm::mat4& m) {
  glm::mat3 r(m);
  for (int c = 0; c < 3; ++c) {
    const float len = glm::length(r[c]);
    if (len > 0.0f) r[c] /= len;
  }
  return glm::normalize(glm::quat_cast(r));
}

std::vector<std::uint8_t> build(const std::filesystem::path& avatar_path, std::span<const FaceState> frames) {
  check_times(frames);
  const std::vector<std::uint8_t> bytes = read_bytes(avatar_path);
  auto loaded = load_gltf_memory(bytes, avatar_path.parent_path(), avatar_path.string());
  if (!loaded) throw Exception(loaded.error());
  const AvatarAsset& asset = **loaded;
  const ArkitBinding binding = bind_arkit(asset);
  if (binding.bound() == 0) fail(ErrorCode::invalid_data, "the avatar has no ARKit-named morph targets", avatar_path.string());
  const auto bound = bound_targets_per_mesh(binding);
  const bool any_pose = std::any_of(frames.begin(), frames.end(), [](const FaceState& s) { return s.has_pose; });
  const int head = any_pose ? head_node_of(asset, bound) : -1;
  if (any_pose && head < 0)
    fail(ErrorCode::invalid_data,
         "the frames have a head pose but the avatar has no node named \"head\" and its face mesh is skinned",
         avatar_path.string());

  ImageBytes images;
  tinygltf::Model model = read_model(bytes, avatar_path, images);
  pack_into_one_buffer(model, images);
  model.asset.generator = "persona";

  tinygltf::Animation anim;
  anim.name = kExportedAnimationName;
  std::vector<float> times(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) times[f] = static_cast<float>(frames[f].time_s);
  const int time_accessor = append_float_accessor(model, times, TINYGLTF_TYPE_SCALAR, times.size());
  model.accessors[std::size_t(time_accessor)].minValues = {times.front()};
  model.accessors[std::size_t(time_accessor)].maxValues = {times.back()};
  auto add_channel = [&](int node, const char* path, int output) {
    tinygltf::AnimationSampler sampler;
    sampler.input = time_accessor;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    anim.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = int(anim.samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = path;
    anim.channels.push_back(channel);
  };

  // Weights: the mesh's full target vector per frame, as the renderer poses it.
  std::map<int, int> weights_accessor;  // mesh -> accessor
  AvatarPose pose = AvatarPose::rest(asset);
  std::map<int, std::vector<float>> keys;
  for (const FaceState& state : frames) {
    const auto weights = state.arkit();
    apply_arkit_weights(binding, weights, pose);
    for (const auto& [mesh, count] : bound) {
      const auto& w = pose.weights[std::size_t(mesh)];
      keys[mesh].insert(keys[mesh].end(), w.begin(), w.end());
    }
  }
  for (const auto& [mesh, values] : keys)
    weights_accessor[mesh] = append_float_accessor(model, values, TINYGLTF_TYPE_SCALAR, values.size());
  for (std::size_t n = 0; n < asset.nodes.size(); ++n) {
    auto it = weights_accessor.find(asset.nodes[n].mesh);
    if (it != weights_accessor.end()) add_channel(int(n), "weights", it->second);
  }

  if (head >= 0) {
    tinygltf::Node& node = model.nodes[std::size_t(head)];
    const NodeTransform& rest = asset.nodes[std::size_t(head)].transform;
    // Animated nodes must be TRS; the loader decomposed a TRS-like matrix already.
    if (!node.matrix.empty()) {
      if (rest.matrix) fail(ErrorCode::unsupported, "the head node's matrix is not a rotation, scale and translation",
                            avatar_path.string() + ": nodes[" + std::to_string(head) + "]");
      node.matrix.clear();
      node.translation = {rest.translation.x, rest.translation.y, rest.translation.z};
      node.scale = {rest.scale.x, rest.scale.y, rest.scale.z};
    }
    // The pose turns the head in the world; in the node's parent frame that is P^-1 R P.
    const int parent = asset.nodes[std::size_t(head)].parent;
    const glm::quat parent_world =
        parent < 0 ? glm::quat(1, 0, 0, 0) : world_rotation(world_matrices(asset, AvatarPose::rest(asset))[std::size_t(parent)]);
    std::vector<float> rotations;
    rotations.reserve(frames.size() * 4);
    glm::quat previous(1, 0, 0, 0);
    for (const FaceState& state : frames) {
      const auto& q = state.pose.rotation;  // x, y, z, w
      const glm::quat turn = state.has_pose ? glm::normalize(glm::quat(q[3], q[0], q[1], q[2])) : glm::quat(1, 0, 0, 0);
      glm::quat local = glm::normalize(glm::inverse(parent_world) * turn * parent_world * rest.rotation);
      if (glm::dot(local, previous) < 0.0f) local = -local;  // the short way between keys
      previous = local;
      rotations.insert(rotations.end(), {local.x, local.y, local.z, local.w});
    }
    add_channel(head, "rotation", append_float_accessor(model, rotations, TINYGLTF_TYPE_VEC4, frames.size()));
  }
  model.animations.push_back(std::move(anim));

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true))
    fail(ErrorCode::internal, "tinygltf could not write the model", avatar_path.string());
  const std::string s = out.str();
  return {s.begin(), s.end()};
}

}  // namespace

int head_node(const AvatarAsset& asset) { return head_node_of(asset, bound_targets_per_mesh(bind_arkit(asset))); }

Result<std::vector<std::uint8_t>> export_gltf_animation(const std::filesystem::path& avatar,
                                                        std::span<const FaceState> frames) {
  return capture([&] { return build(avatar, frames); });
}

Result<void> write_gltf_animation(const std::filesystem::path& out, const std::filesystem::path& avatar,
                                  std::span<const FaceState> frames) {
  auto glb = export_gltf_animation(avatar, frames);
  if (!glb) return glb.error();
  std::ofstream file(out, std::ios::binary | std::ios::trunc);
  if (!file) return Error{ErrorCode::io, "cannot open the output for writing", out.string()};
  file.write(reinterpret_cast<const char*>(glb->data()), std::streamsize(glb->size()));
  file.flush();
  if (!file) return Error{ErrorCode::io, "cannot write the output", out.string()};
  return {};
}

}  // namespace persona

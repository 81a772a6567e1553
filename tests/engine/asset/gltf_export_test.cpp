// The glTF animation export, read back as an importer would: tinygltf parses the .glb, the animation's
// structure is checked against the glTF rules (accessor kinds, counts, min/max of the key times, targets),
// and the keyed values are compared with the frames at their times; persona's own loader samples it
// between keys (LINEAR). Bad input is refused with the error it names.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <glm/gtc/quaternion.hpp>
#include <tiny_gltf.h>

#include "persona/engine/deform.h"
#include "persona/engine/gltf_export.h"
#include "persona/engine/gltf_loader.h"
#include "support/test_avatars.h"

namespace persona {
namespace {

const std::filesystem::path kReferenceHead = std::filesystem::path(PERSONA_ASSETS_BUILD_DIR) / "reference_head.glb";
constexpr double kFps = 30.0;

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("persona_gltf_export_" + std::to_string(::getpid()) + "_" + name);
}

// Frame f: jawOpen 0.1 f, mouthSmile_L 0.05 f; the head turned 0.02 f rad about y (pitch 0.01 f about x).
std::vector<FaceState> ramp(std::size_t n, bool with_pose) {
  std::vector<FaceState> frames(n);
  for (std::size_t f = 0; f < n; ++f) {
    FaceState& s = frames[f];
    s.frame = f;
    s.time_s = double(f) / kFps;
    s.unit(Unit::jawOpen) = 0.1f * float(f);
    s.unit(Unit::mouthSmile_L) = 0.05f * float(f);
    if (with_pose) {
      const glm::quat q = glm::angleAxis(0.02f * float(f), glm::vec3(0, 1, 0)) * glm::angleAxis(0.01f * float(f), glm::vec3(1, 0, 0));
      s.pose.rotation = {q.x, q.y, q.z, q.w};
      s.has_pose = true;
    }
  }
  return frames;
}

tinygltf::Model parse(const std::vector<std::uint8_t>& glb) {
  tinygltf::Model model;
  tinygltf::TinyGLTF parser;
  parser.SetImageLoader([](tinygltf::Image*, int, std::string*, std::string*, int, int, const unsigned char*, int,
                           void*) { return true; },
                        nullptr);
  std::string err, warn;
  EXPECT_TRUE(parser.LoadBinaryFromMemory(&model, &err, &warn, glb.data(), unsigned(glb.size()))) << err;
  return model;
}

// The floats of a tightly packed FLOAT accessor, after checking it lies inside its view and buffer.
std::vector<float> floats(const tinygltf::Model& m, int index, int type) {
  EXPECT_GE(index, 0);
  EXPECT_LT(std::size_t(index), m.accessors.size());
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(a.type, type);
  const std::size_t components = std::size_t(tinygltf::GetNumComponentsInType(std::uint32_t(type)));
  const tinygltf::BufferView& v = m.bufferViews.at(std::size_t(a.bufferView));
  const tinygltf::Buffer& b = m.buffers.at(std::size_t(v.buffer));
  const std::size_t bytes = a.count * components * sizeof(float);
  EXPECT_LE(a.byteOffset + bytes, v.byteLength);
  EXPECT_LE(v.byteOffset + v.byteLength, b.data.size());
  EXPECT_EQ((v.byteOffset + a.byteOffset) % 4, 0u);
  std::vector<float> out(a.count * components);
  if (a.byteOffset + bytes <= v.byteLength && v.byteOffset + v.byteLength <= b.data.size())
    std::memcpy(out.data(), b.data.data() + v.byteOffset + a.byteOffset, bytes);
  return out;
}

const tinygltf::Animation* exported(const tinygltf::Model& m) {
  for (const auto& a : m.animations)
    if (a.name == kExportedAnimationName) return &a;
  return nullptr;
}

int target_index(const tinygltf::Mesh& mesh, const std::string& name) {
  const tinygltf::Value& names = mesh.extras.Get("targetNames");
  for (int i = 0; i < int(names.ArrayLen()); ++i)
    if (names.Get(i).Get<std::string>() == name) return i;
  return -1;
}

const tinygltf::AnimationChannel* channel(const tinygltf::Animation& a, const std::string& path) {
  for (const auto& c : a.channels)
    if (c.target_path == path) return &c;
  return nullptr;
}

TEST(GltfExport, ReferenceHeadChannelsTimesAndValues) {
  ASSERT_TRUE(std::filesystem::exists(kReferenceHead)) << kReferenceHead;
  const std::vector<FaceState> frames = ramp(10, true);
  auto glb = export_gltf_animation(kReferenceHead, frames);
  ASSERT_TRUE(glb.ok()) << glb.error().describe();
  const tinygltf::Model m = parse(*glb);
  ASSERT_EQ(m.buffers.size(), 1u);  // everything in the GLB's binary chunk
  for (const auto& image : m.images) EXPECT_GE(image.bufferView, 0) << "an image left outside the file";
  const tinygltf::Animation* anim = exported(m);
  ASSERT_NE(anim, nullptr);

  // Structure: every channel's sampler and node exist; LINEAR; inputs are the frames' times with min/max.
  for (const auto& c : anim->channels) {
    ASSERT_GE(c.sampler, 0);
    ASSERT_LT(std::size_t(c.sampler), anim->samplers.size());
    ASSERT_GE(c.target_node, 0);
    ASSERT_LT(std::size_t(c.target_node), m.nodes.size());
    const tinygltf::AnimationSampler& s = anim->samplers[std::size_t(c.sampler)];
    EXPECT_EQ(s.interpolation, "LINEAR");
    const std::vector<float> times = floats(m, s.input, TINYGLTF_TYPE_SCALAR);
    ASSERT_EQ(times.size(), frames.size());
    for (std::size_t f = 0; f < frames.size(); ++f) EXPECT_FLOAT_EQ(times[f], float(frames[f].time_s));
    const tinygltf::Accessor& input = m.accessors[std::size_t(s.input)];
    ASSERT_EQ(input.minValues.size(), 1u);
    ASSERT_EQ(input.maxValues.size(), 1u);
    EXPECT_FLOAT_EQ(float(input.minValues[0]), times.front());
    EXPECT_FLOAT_EQ(float(input.maxValues[0]), times.back());
    EXPECT_TRUE(c.target_path == "weights" || c.target_path == "rotation") << c.target_path;
  }

  // Weights on the mesh node: frame f's jawOpen and mouthSmileLeft at key f, the rest at rest.
  const tinygltf::AnimationChannel* w = channel(*anim, "weights");
  ASSERT_NE(w, nullptr);
  const tinygltf::Node& mesh_node = m.nodes[std::size_t(w->target_node)];
  ASSERT_GE(mesh_node.mesh, 0);
  const tinygltf::Mesh& mesh = m.meshes[std::size_t(mesh_node.mesh)];
  const std::size_t targets = mesh.primitives.at(0).targets.size();
  ASSERT_EQ(targets, 52u);
  const std::vector<float> weights = floats(m, anim->samplers[std::size_t(w->sampler)].output, TINYGLTF_TYPE_SCALAR);
  ASSERT_EQ(weights.size(), frames.size() * targets);
  const int jaw = target_index(mesh, "jawOpen"), smile = target_index(mesh, "mouthSmileLeft"),
            blink = target_index(mesh, "eyeBlinkLeft");
  ASSERT_GE(jaw, 0);
  ASSERT_GE(smile, 0);
  ASSERT_GE(blink, 0);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    EXPECT_FLOAT_EQ(weights[f * targets + std::size_t(jaw)], 0.1f * float(f)) << "frame " << f;
    EXPECT_FLOAT_EQ(weights[f * targets + std::size_t(smile)], 0.05f * float(f)) << "frame " << f;
    EXPECT_FLOAT_EQ(weights[f * targets + std::size_t(blink)], 0.0f) << "frame " << f;
  }

  // Rotation on the head joint (its rest rotation and its parents' are the identity): the pose's own.
  const tinygltf::AnimationChannel* r = channel(*anim, "rotation");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(m.nodes[std::size_t(r->target_node)].name, "head");
  const std::vector<float> q = floats(m, anim->samplers[std::size_t(r->sampler)].output, TINYGLTF_TYPE_VEC4);
  ASSERT_EQ(q.size(), frames.size() * 4);
  for (std::size_t f = 0; f < frames.size(); ++f)
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(q[f * 4 + k], frames[f].pose.rotation[k], 1e-6f) << f << "," << k;
}

TEST(GltfExport, PersonasLoaderSamplesItBetweenKeys) {
  const std::vector<FaceState> frames = ramp(10, true);
  auto glb = export_gltf_animation(kReferenceHead, frames);
  ASSERT_TRUE(glb.ok()) << glb.error().describe();
  auto asset = load_gltf_memory(*glb, {}, "exported.glb");
  ASSERT_TRUE(asset.ok()) << asset.error().describe();
  int index = -1;
  for (std::size_t i = 0; i < (*asset)->animations.size(); ++i)
    if ((*asset)->animations[i].name == kExportedAnimationName) index = int(i);
  ASSERT_GE(index, 0);
  EXPECT_NEAR((*asset)->animations[std::size_t(index)].duration, 9.0 / kFps, 1e-6);
  AvatarPose pose = AvatarPose::rest(**asset);
  // Halfway between frames 3 and 4: jawOpen 0.35.
  ASSERT_TRUE(sample_animation(**asset, index, float(3.5 / kFps), pose).ok());
  const Mesh& mesh = (*asset)->meshes[0];
  const auto jaw = std::find(mesh.target_names.begin(), mesh.target_names.end(), "jawOpen") - mesh.target_names.begin();
  EXPECT_NEAR(pose.weights[0][std::size_t(jaw)], 0.35f, 1e-5f);
}

TEST(GltfExport, NoPoseNoRotationChannel) {
  auto glb = export_gltf_animation(kReferenceHead, ramp(4, false));
  ASSERT_TRUE(glb.ok()) << glb.error().describe();
  const tinygltf::Model m = parse(*glb);
  const tinygltf::Animation* anim = exported(m);
  ASSERT_NE(anim, nullptr);
  EXPECT_EQ(channel(*anim, "rotation"), nullptr);
  EXPECT_NE(channel(*anim, "weights"), nullptr);
}

TEST(GltfExport, GltfWithDataUriBufferAndImageBecomesOneGlb) {
  // The test avatar: an unskinned mesh node and no "head" node, so the head rotation goes on the mesh's node.
  const AvatarAsset avatar = test::make_test_avatar();
  EXPECT_EQ(head_node(avatar), 0);
  const auto path = temp_path("grid.gltf");
  ASSERT_TRUE(test::write_gltf(avatar, path).ok());
  auto glb = export_gltf_animation(path, ramp(3, true));
  std::filesystem::remove(path);
  ASSERT_TRUE(glb.ok()) << glb.error().describe();
  const tinygltf::Model m = parse(*glb);
  ASSERT_EQ(m.buffers.size(), 1u);
  ASSERT_EQ(m.images.size(), 1u);
  EXPECT_GE(m.images[0].bufferView, 0);
  EXPECT_EQ(m.images[0].mimeType, "image/png");
  const tinygltf::Animation* anim = exported(m);
  ASSERT_NE(anim, nullptr);
  const tinygltf::AnimationChannel* r = channel(*anim, "rotation");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->target_node, 0);
  // Three targets per key; jawOpen is target 0.
  const std::vector<float> weights = floats(m, anim->samplers[std::size_t(channel(*anim, "weights")->sampler)].output,
                                            TINYGLTF_TYPE_SCALAR);
  ASSERT_EQ(weights.size(), 9u);
  EXPECT_FLOAT_EQ(weights[2 * 3], 0.2f);
  EXPECT_TRUE(load_gltf_memory(*glb, {}, "exported.glb").ok()) << "persona's loader rejects the export";
}

TEST(GltfExport, RefusesWhatItCannotWrite) {
  auto empty = export_gltf_animation(kReferenceHead, {});
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, ErrorCode::invalid_argument);

  std::vector<FaceState> backwards = ramp(3, false);
  backwards[2].time_s = backwards[1].time_s;
  auto repeated = export_gltf_animation(kReferenceHead, backwards);
  ASSERT_FALSE(repeated.ok());
  EXPECT_EQ(repeated.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(repeated.error().message.find("increase"), std::string::npos) << repeated.error().message;

  auto missing = export_gltf_animation(temp_path("absent.glb"), ramp(3, false));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::not_found);

  AvatarAsset unnamed = test::make_test_avatar();
  unnamed.meshes[0].target_names = {"smirk", "frown", "squint"};
  const auto unnamed_path = temp_path("unnamed.glb");
  ASSERT_TRUE(test::write_gltf(unnamed, unnamed_path).ok());
  auto no_targets = export_gltf_animation(unnamed_path, ramp(3, false));
  std::filesystem::remove(unnamed_path);
  ASSERT_FALSE(no_targets.ok());
  EXPECT_EQ(no_targets.error().code, ErrorCode::invalid_data);
  EXPECT_NE(no_targets.error().message.find("ARKit"), std::string::npos) << no_targets.error().message;

  // A skinned mesh and no "head" node: weights export, a pose has nowhere to go.
  test::TestAvatarOptions skinned;
  skinned.skinned = true;
  const auto skinned_path = temp_path("skinned.glb");
  ASSERT_TRUE(test::write_gltf(test::make_test_avatar(skinned), skinned_path).ok());
  EXPECT_TRUE(export_gltf_animation(skinned_path, ramp(3, false)).ok());
  auto no_head = export_gltf_animation(skinned_path, ramp(3, true));
  std::filesystem::remove(skinned_path);
  ASSERT_FALSE(no_head.ok());
  EXPECT_EQ(no_head.error().code, ErrorCode::invalid_data);
  EXPECT_NE(no_head.error().message.find("head"), std::string::npos) << no_head.error().message;
}

TEST(GltfExport, WritesTheFile) {
  const auto out = temp_path("out.glb");
  ASSERT_TRUE(write_gltf_animation(out, kReferenceHead, ramp(2, false)).ok());
  EXPECT_GT(std::filesystem::file_size(out), 1000u);
  std::filesystem::remove(out);
  EXPECT_FALSE(write_gltf_animation(temp_path("no_such_dir") / "out.glb", kReferenceHead, ramp(2, false)).ok());
}

}  // namespace
}  // namespace persona

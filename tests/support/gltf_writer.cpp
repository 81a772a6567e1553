// AvatarAsset -> tinygltf::Model -> .glb / .gltf, so meshes built in code can go through the loader.
#include <cstring>
#include <fstream>
#include <sstream>

#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "test_avatars.h"

namespace persona::test {
namespace {

class Builder {
 public:
  explicit Builder(tinygltf::Model& m) : m_(m) { m_.buffers.emplace_back(); }

  // Appends raw data as a new buffer view (4-byte aligned) and an accessor over it.
  int accessor(const void* data, std::size_t bytes, std::size_t count, int component, int type, bool minmax = false,
               const float* floats = nullptr, int ncomp = 0) {
    auto& buf = m_.buffers[0].data;
    while (buf.size() % 4 != 0) buf.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = bytes;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    m_.bufferViews.push_back(view);
    tinygltf::Accessor acc;
    acc.bufferView = static_cast<int>(m_.bufferViews.size() - 1);
    acc.componentType = component;
    acc.type = type;
    acc.count = count;
    if (minmax && floats != nullptr && count > 0) {
      acc.minValues.assign(floats, floats + ncomp);
      acc.maxValues.assign(floats, floats + ncomp);
      for (std::size_t i = 0; i < count; ++i) {
        for (int c = 0; c < ncomp; ++c) {
          const double v = floats[i * static_cast<std::size_t>(ncomp) + static_cast<std::size_t>(c)];
          acc.minValues[static_cast<std::size_t>(c)] = std::min(acc.minValues[static_cast<std::size_t>(c)], v);
          acc.maxValues[static_cast<std::size_t>(c)] = std::max(acc.maxValues[static_cast<std::size_t>(c)], v);
        }
      }
    }
    m_.accessors.push_back(acc);
    return static_cast<int>(m_.accessors.size() - 1);
  }

  template <class V>
  int floats(const std::vector<V>& v, int type, bool minmax = false) {
    constexpr int n = static_cast<int>(sizeof(V) / sizeof(float));
    const float* f = v.empty() ? nullptr : glm::value_ptr(v[0]);
    return accessor(f, v.size() * sizeof(V), v.size(), TINYGLTF_COMPONENT_TYPE_FLOAT, type, minmax, f, n);
  }

 private:
  tinygltf::Model& m_;
};

tinygltf::Model to_model(const AvatarAsset& asset) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "persona test support";
  Builder b(m);

  for (const Mesh& mesh : asset.meshes) {
    tinygltf::Mesh gm;
    gm.name = mesh.name;
    for (float w : mesh.default_weights) gm.weights.push_back(w);
    tinygltf::Value::Array names;
    for (const auto& n : mesh.target_names) names.emplace_back(n);
    if (!names.empty()) {
      tinygltf::Value::Object extras;
      extras["targetNames"] = tinygltf::Value(names);
      gm.extras = tinygltf::Value(extras);
    }
    for (const Primitive& p : mesh.primitives) {
      tinygltf::Primitive gp;
      gp.mode = TINYGLTF_MODE_TRIANGLES;
      gp.material = p.material;
      gp.attributes["POSITION"] = b.floats(p.positions, TINYGLTF_TYPE_VEC3, true);
      if (!p.normals.empty()) gp.attributes["NORMAL"] = b.floats(p.normals, TINYGLTF_TYPE_VEC3);
      if (!p.uv0.empty()) gp.attributes["TEXCOORD_0"] = b.floats(p.uv0, TINYGLTF_TYPE_VEC2);
      if (!p.tangents.empty()) gp.attributes["TANGENT"] = b.floats(p.tangents, TINYGLTF_TYPE_VEC4);
      if (!p.joints.empty()) {
        std::vector<std::uint16_t> j;
        for (const auto& v : p.joints) {
          for (int k = 0; k < 4; ++k) j.push_back(static_cast<std::uint16_t>(v[k]));
        }
        gp.attributes["JOINTS_0"] = b.accessor(j.data(), j.size() * 2, p.joints.size(),
                                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4);
        gp.attributes["WEIGHTS_0"] = b.floats(p.weights, TINYGLTF_TYPE_VEC4);
      }
      gp.indices = b.accessor(p.indices.data(), p.indices.size() * 4, p.indices.size(),
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR);
      for (const MorphTargetDeltas& t : p.targets) {
        std::map<std::string, int> attrs;
        attrs["POSITION"] = b.floats(t.positions, TINYGLTF_TYPE_VEC3, true);
        if (!t.normals.empty()) attrs["NORMAL"] = b.floats(t.normals, TINYGLTF_TYPE_VEC3);
        gp.targets.push_back(attrs);
      }
      gm.primitives.push_back(gp);
    }
    m.meshes.push_back(gm);
  }

  for (const Skin& s : asset.skins) {
    tinygltf::Skin gs;
    gs.name = s.name;
    gs.joints = s.joints;
    gs.skeleton = s.skeleton;
    if (!s.inverse_bind.empty()) gs.inverseBindMatrices = b.floats(s.inverse_bind, TINYGLTF_TYPE_MAT4);
    m.skins.push_back(gs);
  }

  for (const Image& img : asset.images) {
    tinygltf::Image gi;
    gi.name = img.name;
    gi.width = img.width;
    gi.height = img.height;
    gi.component = 4;
    gi.bits = 8;
    gi.pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    gi.mimeType = "image/png";
    gi.image = img.rgba8;
    m.images.push_back(gi);
    tinygltf::Texture tex;
    tex.source = static_cast<int>(m.images.size() - 1);
    m.textures.push_back(tex);
  }
  const auto texinfo = [](const TextureRef& t, tinygltf::TextureInfo& out) {
    out.index = t.image;  // one texture per image, same index
    out.texCoord = t.texcoord;
  };
  for (const Material& mat : asset.materials) {
    tinygltf::Material gm;
    gm.name = mat.name;
    gm.pbrMetallicRoughness.baseColorFactor = {mat.base_color.r, mat.base_color.g, mat.base_color.b, mat.base_color.a};
    gm.pbrMetallicRoughness.metallicFactor = mat.metallic;
    gm.pbrMetallicRoughness.roughnessFactor = mat.roughness;
    gm.emissiveFactor = {mat.emissive.r, mat.emissive.g, mat.emissive.b};
    texinfo(mat.base_color_texture, gm.pbrMetallicRoughness.baseColorTexture);
    texinfo(mat.metallic_roughness_texture, gm.pbrMetallicRoughness.metallicRoughnessTexture);
    gm.normalTexture.index = mat.normal_texture.image;
    gm.normalTexture.texCoord = mat.normal_texture.texcoord;
    gm.normalTexture.scale = mat.normal_texture.scale;
    gm.alphaMode = mat.alpha_mode == AlphaMode::mask ? "MASK" : mat.alpha_mode == AlphaMode::blend ? "BLEND" : "OPAQUE";
    gm.alphaCutoff = mat.alpha_cutoff;
    gm.doubleSided = mat.double_sided;
    m.materials.push_back(gm);
  }

  for (const Node& n : asset.nodes) {
    tinygltf::Node gn;
    gn.name = n.name;
    gn.children = n.children;
    gn.mesh = n.mesh;
    gn.skin = n.skin;
    const NodeTransform& t = n.transform;
    if (t.matrix) {
      const float* f = glm::value_ptr(*t.matrix);
      gn.matrix.assign(f, f + 16);
    } else {
      gn.translation = {t.translation.x, t.translation.y, t.translation.z};
      gn.rotation = {t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w};
      gn.scale = {t.scale.x, t.scale.y, t.scale.z};
    }
    m.nodes.push_back(gn);
  }
  tinygltf::Scene scene;
  scene.nodes = asset.scene_roots;
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  if (m.buffers[0].data.empty()) m.buffers.clear();
  return m;
}

Result<std::string> write_stream(const AvatarAsset& asset, bool binary) {
  return capture([&]() -> std::string {
    tinygltf::Model model = to_model(asset);
    tinygltf::TinyGLTF gltf;
    std::ostringstream out;
    if (!gltf.WriteGltfSceneToStream(&model, out, !binary, binary)) {
      fail(ErrorCode::internal, "tinygltf could not write the model", asset.source);
    }
    return out.str();
  });
}

}  // namespace

Result<std::vector<std::uint8_t>> to_glb(const AvatarAsset& asset) {
  auto s = write_stream(asset, true);
  if (!s) return s.error();
  return std::vector<std::uint8_t>(s->begin(), s->end());
}

Result<std::string> to_gltf_json(const AvatarAsset& asset) { return write_stream(asset, false); }

Result<void> write_gltf(const AvatarAsset& asset, const std::filesystem::path& path) {
  const bool binary = path.extension() == ".glb";
  auto s = write_stream(asset, binary);
  if (!s) return s.error();
  std::ofstream f(path, std::ios::binary);
  f.write(s->data(), static_cast<std::streamsize>(s->size()));
  if (!f) return Error{ErrorCode::io, "could not write the file", path.string()};
  return {};
}

}  // namespace persona::test

// Writes the head as one skinned glTF 2.0 mesh (.glb): a primitive per part, 52 morph targets named
// in mesh.extras.targetNames, the landmark vertices in mesh.extras.landmarks68, an embedded PNG atlas.
#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include "head.h"

namespace persona::head {
namespace {

constexpr float kMetres = 0.001f;

struct Writer {
  tinygltf::Model& model;
  std::vector<unsigned char>& bin;

  int view(const void* data, std::size_t bytes, int target) {
    while (bin.size() % 4) bin.push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = bin.size();
    bv.byteLength = bytes;
    if (target) bv.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    bin.insert(bin.end(), p, p + bytes);
    model.bufferViews.push_back(bv);
    return int(model.bufferViews.size()) - 1;
  }
  int accessor(int bv, int comp, int type, std::size_t count, std::vector<double> mn = {}, std::vector<double> mx = {}) {
    tinygltf::Accessor a;
    a.bufferView = bv;
    a.componentType = comp;
    a.type = type;
    a.count = count;
    a.minValues = std::move(mn);
    a.maxValues = std::move(mx);
    model.accessors.push_back(a);
    return int(model.accessors.size()) - 1;
  }
  int vec3s(const std::vector<glm::vec3>& v, float scale, bool bounds) {
    std::vector<float> f;
    f.reserve(v.size() * 3);
    std::vector<double> mn(3, 1e30), mx(3, -1e30);
    for (const auto& p : v)
      for (int k = 0; k < 3; ++k) {
        float x = p[k] * scale;
        f.push_back(x);
        mn[k] = std::min(mn[k], double(x));
        mx[k] = std::max(mx[k], double(x));
      }
    int bv = view(f.data(), f.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!bounds) return accessor(bv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, v.size());
    return accessor(bv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, v.size(), mn, mx);
  }
};

void png_sink(void* ctx, void* data, int size) {
  auto* out = static_cast<std::vector<unsigned char>*>(ctx);
  const auto* p = static_cast<const unsigned char*>(data);
  out->insert(out->end(), p, p + size);
}

bool turns_surfaces(Arkit a) {
  switch (a) {
    case Arkit::eyeBlinkLeft: case Arkit::eyeBlinkRight: case Arkit::jawOpen:
    case Arkit::eyeLookDownLeft: case Arkit::eyeLookDownRight: case Arkit::eyeLookUpLeft: case Arkit::eyeLookUpRight:
    case Arkit::eyeLookInLeft: case Arkit::eyeLookInRight: case Arkit::eyeLookOutLeft: case Arkit::eyeLookOutRight:
    case Arkit::mouthPucker: case Arkit::mouthSmileLeft: case Arkit::mouthSmileRight: case Arkit::tongueOut:
      return true;
    default:
      return false;
  }
}

}  // namespace

bool write_glb(const Head& h, const std::string& path, std::string& err) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "persona reference head generator";
  std::vector<unsigned char> bin;
  Writer w{model, bin};

  // Texture atlas.
  std::vector<unsigned char> png;
  stbi_write_png_to_func(png_sink, &png, h.tex_size, h.tex_size, 4, h.texture.data(), h.tex_size * 4);
  tinygltf::Image img;
  img.name = "albedo";
  img.mimeType = "image/png";
  img.bufferView = w.view(png.data(), png.size(), 0);
  model.images.push_back(img);
  tinygltf::Sampler smp;
  smp.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  smp.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  smp.wrapS = smp.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  model.samplers.push_back(smp);
  tinygltf::Texture tex;
  tex.source = 0;
  tex.sampler = 0;
  model.textures.push_back(tex);
  const struct {
    const char* name;
    double rough;
  } mats[] = {{"skin", 0.6}, {"eye", 0.15}, {"eye", 0.15}, {"teeth", 0.3}, {"tongue", 0.4}, {"mouth", 0.8}};
  for (int k = 0; k < 5; ++k) {
    tinygltf::Material m;
    m.name = mats[k == 0 ? 0 : k + 1].name;
    m.pbrMetallicRoughness.baseColorTexture.index = 0;
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = mats[k == 0 ? 0 : k + 1].rough;
    model.materials.push_back(m);
  }
  const int part_material[kNumParts] = {0, 1, 1, 2, 3, 4};

  tinygltf::Mesh mesh;
  mesh.name = "reference_head";
  for (int pi = 0; pi < kNumParts; ++pi) {
    const Mesh& m = h.parts[pi];
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = part_material[pi];
    prim.attributes["POSITION"] = w.vec3s(m.pos, kMetres, true);
    prim.attributes["NORMAL"] = w.vec3s(compute_normals(m), 1.0f, false);
    {
      std::vector<float> f;
      for (const auto& t : m.uv) f.insert(f.end(), {t.x, t.y});
      int bv = w.view(f.data(), f.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
      prim.attributes["TEXCOORD_0"] = w.accessor(bv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, m.uv.size());
    }
    {
      // The four largest joint weights per vertex, renormalised.
      std::vector<std::uint16_t> jo;
      std::vector<float> we;
      for (const auto& s : m.skin) {
        std::array<int, kNumJoints> order{};
        for (int k = 0; k < kNumJoints; ++k) order[k] = k;
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return s[a] > s[b]; });
        float sum = 0;
        for (int k = 0; k < 4; ++k) sum += s[order[k]];
        for (int k = 0; k < 4; ++k) {
          jo.push_back(std::uint16_t(order[k]));
          we.push_back(sum > 0 ? s[order[k]] / sum : (k == 0 ? 1.0f : 0.0f));
        }
      }
      int bj = w.view(jo.data(), jo.size() * 2, TINYGLTF_TARGET_ARRAY_BUFFER);
      prim.attributes["JOINTS_0"] = w.accessor(bj, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, m.skin.size());
      int bw = w.view(we.data(), we.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
      prim.attributes["WEIGHTS_0"] = w.accessor(bw, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, m.skin.size());
    }
    int bi = w.view(m.tri.data(), m.tri.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.indices = w.accessor(bi, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, m.tri.size());
    const std::vector<glm::vec3> rest_n = compute_normals(m);
    for (std::size_t t = 0; t < kNumArkit; ++t) {
      std::map<std::string, int> target;
      target["POSITION"] = w.vec3s(m.targets[t], kMetres, true);
      // Normal deltas where a shape turns surfaces a lot (closing lids, the jaw, gazing eyeballs);
      // the others keep the rest normals, which is how most exported avatars ship.
      if (turns_surfaces(Arkit(t))) {
        Mesh moved = m;
        float biggest = 0;
        for (std::size_t v = 0; v < m.pos.size(); ++v) {
          moved.pos[v] += m.targets[t][v];
          biggest = std::max(biggest, glm::length(m.targets[t][v]));
        }
        if (biggest > 0) {
          std::vector<glm::vec3> dn = compute_normals(moved);
          for (std::size_t v = 0; v < dn.size(); ++v) dn[v] -= rest_n[v];
          target["NORMAL"] = w.vec3s(dn, 1.0f, false);
        }
      }
      prim.targets.push_back(target);
    }
    mesh.primitives.push_back(prim);
  }
  tinygltf::Value::Array names;
  for (auto n : arkit_names()) names.emplace_back(std::string(n));
  tinygltf::Value::Array lmk;
  for (int v : h.landmarks.vertex) lmk.emplace_back(v);
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(names);
  extras["landmarks68"] = tinygltf::Value(lmk);
  tinygltf::Value::Array contour;
  for (const auto& line : h.landmarks.contour) {
    tinygltf::Value::Array l;
    for (int v : line) l.emplace_back(v);
    contour.emplace_back(l);
  }
  extras["contour17"] = tinygltf::Value(contour);
  mesh.extras = tinygltf::Value(extras);
  mesh.weights.assign(kNumArkit, 0.0);
  model.meshes.push_back(mesh);

  // Joint nodes (rest rotations identity) and the skinned mesh node.
  const char* joint_names[kNumJoints] = {"neck", "head", "jaw", "eye_L", "eye_R"};
  for (int j = 0; j < kNumJoints; ++j) {
    tinygltf::Node n;
    n.name = joint_names[j];
    glm::vec3 local = h.joint_pos[j] - (h.joint_parent[j] >= 0 ? h.joint_pos[h.joint_parent[j]] : glm::vec3(0));
    n.translation = {local.x * kMetres, local.y * kMetres, local.z * kMetres};
    for (int c = 0; c < kNumJoints; ++c)
      if (h.joint_parent[c] == j) n.children.push_back(c);
    model.nodes.push_back(n);
  }
  std::vector<float> ibm;
  for (int j = 0; j < kNumJoints; ++j) {
    glm::vec3 p = h.joint_pos[j] * kMetres;
    float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -p.x, -p.y, -p.z, 1};
    ibm.insert(ibm.end(), m, m + 16);
  }
  tinygltf::Skin skin;
  skin.name = "head_rig";
  for (int j = 0; j < kNumJoints; ++j) skin.joints.push_back(j);
  skin.skeleton = kNeck;
  skin.inverseBindMatrices =
      w.accessor(w.view(ibm.data(), ibm.size() * 4, 0), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, kNumJoints);
  model.skins.push_back(skin);
  tinygltf::Node mn;
  mn.name = "reference_head";
  mn.mesh = 0;
  mn.skin = 0;
  model.nodes.push_back(mn);
  tinygltf::Scene scene;
  scene.name = "reference_head";
  scene.nodes = {kNeck, int(model.nodes.size()) - 1};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  tinygltf::Buffer buf;
  buf.data = std::move(bin);
  model.buffers.push_back(std::move(buf));
  tinygltf::TinyGLTF io;
  if (!io.WriteGltfSceneToFile(&model, path, false, true, false, true)) {
    err = "could not write " + path;
    return false;
  }
  return true;
}

}  // namespace persona::head

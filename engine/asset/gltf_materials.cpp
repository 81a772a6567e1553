// Images (decoded to RGBA8), textures and metallic-roughness materials. A texture whose image is
// missing or undecodable is dropped with a warning: the material falls back to its factors.
#include <cmath>
#include <string>

#include <stb_image.h>

#include "gltf_internal.h"

namespace persona::gltf {
namespace {

// Decoded images are bounded (a small PNG can claim a huge size).
constexpr int kMaxImageSide = 16384;
constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 26;

bool finite_all(const std::vector<double>& v) {
  for (double d : v) {
    if (!std::isfinite(d)) return false;
  }
  return true;
}

}  // namespace

bool decode_image(tinygltf::Image* image, const int index, std::string* err, std::string* warn, int, int,
                  const unsigned char* bytes, int size, void*) {
  (void)err;
  const std::string label = "images[" + std::to_string(index) + "]" + (image->uri.empty() || image->uri.rfind("data:", 0) == 0 ? "" : " '" + image->uri + "'");
  int w = 0, h = 0, comp = 0;
  if (bytes == nullptr || size <= 0 || stbi_info_from_memory(bytes, size, &w, &h, &comp) == 0) {
    // Not fatal: the textures using it are dropped (reported when the materials are read).
    if (warn) *warn += label + ": not a PNG/JPEG image persona can decode\n";
    return true;
  }
  if (w <= 0 || h <= 0 || w > kMaxImageSide || h > kMaxImageSide ||
      static_cast<std::int64_t>(w) * h > kMaxImagePixels) {
    if (warn) *warn += label + ": size " + std::to_string(w) + "x" + std::to_string(h) + " not supported\n";
    return true;
  }
  unsigned char* px = stbi_load_from_memory(bytes, size, &w, &h, &comp, 4);
  if (px == nullptr) {
    if (warn) *warn += label + ": decoding failed (" + stbi_failure_reason() + ")\n";
    return true;
  }
  image->width = w;
  image->height = h;
  image->component = 4;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image.assign(px, px + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  stbi_image_free(px);
  return true;
}

void load_materials(Context& ctx) {
  const auto& m = ctx.model;
  auto& asset = ctx.asset;
  std::vector<int> image_index(m.images.size(), -1);  // glTF image -> AvatarAsset image
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    const tinygltf::Image& gi = m.images[i];
    const std::string w = "images[" + std::to_string(i) + "]" + (gi.uri.empty() || gi.uri.rfind("data:", 0) == 0 ? "" : " '" + gi.uri + "'");
    const std::size_t want = static_cast<std::size_t>(std::max(gi.width, 0)) * static_cast<std::size_t>(std::max(gi.height, 0)) * 4;
    if (gi.width <= 0 || gi.height <= 0 || gi.component != 4 || gi.bits != 8 || gi.image.size() != want) {
      ctx.warn(w, "image missing or not decodable; textures using it are dropped");
      continue;
    }
    Image img;
    img.name = gi.name;
    img.width = gi.width;
    img.height = gi.height;
    img.rgba8 = gi.image;
    image_index[i] = static_cast<int>(asset.images.size());
    asset.images.push_back(std::move(img));
  }

  const auto texture = [&](int tex, int texcoord, const std::string& w) {
    TextureRef ref;
    if (tex < 0) return ref;
    if (static_cast<std::size_t>(tex) >= m.textures.size()) {
      ctx.warn(w, "texture " + std::to_string(tex) + " out of range; ignored");
      return ref;
    }
    const int src = m.textures[static_cast<std::size_t>(tex)].source;
    if (src < 0 || static_cast<std::size_t>(src) >= m.images.size()) {
      ctx.warn(w, "textures[" + std::to_string(tex) + "] has no usable image source; ignored");
      return ref;
    }
    ref.image = image_index[static_cast<std::size_t>(src)];
    if (ref.image < 0) return ref;  // already reported with the image
    if (texcoord != 0) ctx.warn(w, "texCoord " + std::to_string(texcoord) + " not supported; TEXCOORD_0 used");
    return ref;
  };

  for (std::size_t i = 0; i < m.materials.size(); ++i) {
    const tinygltf::Material& gm = m.materials[i];
    const auto& pbr = gm.pbrMetallicRoughness;
    const std::string w = "materials[" + std::to_string(i) + "]";
    Material mat;
    mat.name = gm.name;
    if (pbr.baseColorFactor.size() == 4 && finite_all(pbr.baseColorFactor)) {
      mat.base_color = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2], pbr.baseColorFactor[3]);
    } else {
      ctx.warn(w, "baseColorFactor invalid; using 1");
    }
    const auto factor = [&](double v, float fallback, const char* what) {
      if (std::isfinite(v)) return static_cast<float>(v);
      ctx.warn(w, std::string(what) + " not finite; using the default");
      return fallback;
    };
    mat.metallic = factor(pbr.metallicFactor, 1.0f, "metallicFactor");
    mat.roughness = factor(pbr.roughnessFactor, 1.0f, "roughnessFactor");
    if (gm.emissiveFactor.size() == 3 && finite_all(gm.emissiveFactor)) {
      mat.emissive = glm::vec3(gm.emissiveFactor[0], gm.emissiveFactor[1], gm.emissiveFactor[2]);
    } else {
      ctx.warn(w, "emissiveFactor invalid; using 0");
    }
    mat.base_color_texture = texture(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, w + ".baseColorTexture");
    mat.metallic_roughness_texture =
        texture(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, w + ".metallicRoughnessTexture");
    mat.normal_texture = texture(gm.normalTexture.index, gm.normalTexture.texCoord, w + ".normalTexture");
    mat.normal_texture.scale = factor(gm.normalTexture.scale, 1.0f, "normalTexture.scale");
    if (gm.alphaMode == "MASK") {
      mat.alpha_mode = AlphaMode::mask;
    } else if (gm.alphaMode == "BLEND") {
      mat.alpha_mode = AlphaMode::blend;
    } else if (!gm.alphaMode.empty() && gm.alphaMode != "OPAQUE") {
      ctx.warn(w, "alphaMode '" + gm.alphaMode + "' unknown; OPAQUE used");
    }
    mat.alpha_cutoff = factor(gm.alphaCutoff, 0.5f, "alphaCutoff");
    mat.double_sided = gm.doubleSided;
    asset.materials.push_back(std::move(mat));
  }
}

}  // namespace persona::gltf

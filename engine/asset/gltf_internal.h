#pragma once
// Internal to engine/asset: the state the glTF -> AvatarAsset conversion passes around, and the
// bounds-checked accessor readers every conversion step uses.
#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "persona/core/error.h"
#include "persona/engine/avatar_asset.h"

namespace persona::gltf {

struct Context {
  const tinygltf::Model& model;
  AvatarAsset& asset;

  // "<file>: <object>" for Error::where.
  std::string at(const std::string& object) const { return asset.source + ": " + object; }
  [[noreturn]] void error(const std::string& object, const std::string& what,
                          ErrorCode code = ErrorCode::invalid_data) const {
    fail(code, what, at(object));
  }
  // A non-fatal problem: recorded in asset.warnings and logged.
  void warn(const std::string& object, const std::string& what);
};

// Allowed component types of an accessor read (bit set).
enum Components : unsigned {
  kFloat = 1u << 0,
  kU8 = 1u << 1,
  kU16 = 1u << 2,
  kU32 = 1u << 3,
  kI8 = 1u << 4,
  kI16 = 1u << 5,
};

// The accessor's element count after checking the index is valid. `object` names the reader
// ("meshes[0].primitives[1].attributes.NORMAL") in messages.
std::size_t accessor_count(const Context& ctx, int accessor, const std::string& object);

// Reads `accessor` (of glTF type `type`, e.g. TINYGLTF_TYPE_VEC3) as floats, count * components,
// with bounds, stride, type and sparse checks. Integer component types must be `normalized` and
// are mapped to [0, 1] / [-1, 1]. Every value must be finite.
std::vector<float> read_floats(const Context& ctx, int accessor, int type, unsigned allowed, const std::string& object);
// Reads an integer accessor (indices, joints) without normalization.
std::vector<std::uint32_t> read_uints(const Context& ctx, int accessor, int type, unsigned allowed,
                                      const std::string& object);

// tinygltf's image callback: PNG/JPEG -> RGBA8 with stb_image. An undecodable image is not an
// error: it is left empty with a warning and its textures are dropped by load_materials().
bool decode_image(tinygltf::Image* image, int index, std::string* err, std::string* warn, int req_width,
                  int req_height, const unsigned char* bytes, int size, void* user);

// The conversion steps, in the order load_gltf runs them.
void load_nodes(Context& ctx);       // nodes, the node tree and the default scene
void load_meshes(Context& ctx);      // meshes, primitives, morph targets
void load_skins(Context& ctx);       // skins, then skin/mesh consistency of the nodes
void load_materials(Context& ctx);   // images, textures, materials
void load_animations(Context& ctx);  // animations (a broken one is dropped with a warning)

}  // namespace persona::gltf

// load_gltf: file -> bytes -> (GLB container check) -> tinygltf::Model -> AvatarAsset, with every
// step validated; nothing throws past the API.
#include "persona/engine/gltf_loader.h"

#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gltf_internal.h"
#include "persona/core/log.h"

namespace persona {
namespace {

constexpr std::uint64_t kMaxFileBytes = std::uint64_t{1} << 31;

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

bool is_glb(std::span<const std::uint8_t> b) { return b.size() >= 4 && std::memcmp(b.data(), "glTF", 4) == 0; }

// The GLB container (header, JSON chunk, optional BIN chunk) lies inside the data: a truncated or
// inconsistent file is an error here, before the parser sees it.
void check_glb(std::span<const std::uint8_t> b, const std::string& source) {
  const auto bad = [&](const std::string& what) { fail(ErrorCode::invalid_data, what, source); };
  if (b.size() < 20) bad("truncated .glb: " + std::to_string(b.size()) + " bytes, shorter than the 20-byte header");
  const std::uint32_t version = le32(b.data() + 4), length = le32(b.data() + 8);
  if (version != 2) fail(ErrorCode::unsupported, "glb version " + std::to_string(version) + " (only 2 is supported)", source);
  if (length > b.size()) {
    bad("truncated .glb: header says " + std::to_string(length) + " bytes, data has " + std::to_string(b.size()));
  }
  const std::uint64_t json_len = le32(b.data() + 12);
  if (le32(b.data() + 16) != 0x4E4F534Au) bad("glb: first chunk is not JSON");
  if (20 + json_len > length) {
    bad("truncated .glb: JSON chunk of " + std::to_string(json_len) + " bytes ends past the file length " + std::to_string(length));
  }
  std::uint64_t off = 20 + json_len;
  if (off < length) {
    if (off + 8 > length) bad("truncated .glb: incomplete chunk header at byte " + std::to_string(off));
    const std::uint64_t bin_len = le32(b.data() + off);
    if (off + 8 + bin_len > length) {
      bad("truncated .glb: BIN chunk of " + std::to_string(bin_len) + " bytes ends past the file length " + std::to_string(length));
    }
  }
}

// A required extension changes what the data means (e.g. Draco-compressed vertices): refuse it
// before tinygltf reports a confusing consequence of it.
void check_required_extensions(std::string_view json_text, const std::string& source) {
  const auto doc = nlohmann::json::parse(json_text.begin(), json_text.end(), nullptr, false);
  if (!doc.is_object() || !doc.contains("extensionsRequired") || !doc["extensionsRequired"].is_array()) return;
  std::string names;
  for (const auto& e : doc["extensionsRequired"]) {
    if (e.is_string()) names += (names.empty() ? "" : ", ") + e.get<std::string>();
  }
  if (!names.empty()) fail(ErrorCode::unsupported, "requires glTF extensions persona does not support: " + names, source);
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) {
    if (!trim(l).empty()) out.push_back(trim(l));
  }
  return out;
}

std::shared_ptr<AvatarAsset> load(std::span<const std::uint8_t> bytes, const std::filesystem::path& base_dir,
                                  const std::string& source) {
  if (bytes.empty()) fail(ErrorCode::invalid_data, "empty input", source);
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) fail(ErrorCode::unsupported, "input larger than 4 GiB", source);
  const bool glb = is_glb(bytes);
  if (glb) check_glb(bytes, source);
  const auto* text = reinterpret_cast<const char*>(bytes.data());
  check_required_extensions(glb ? std::string_view(text + 20, le32(bytes.data() + 12)) : std::string_view(text, bytes.size()),
                            source);

  tinygltf::Model model;
  tinygltf::TinyGLTF parser;
  parser.SetImageLoader(&gltf::decode_image, nullptr);
  std::string err, warn;
  const std::string dir = base_dir.string();
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool ok = glb ? parser.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), size, dir)
                      : parser.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()), size, dir);
  if (!ok) {
    err = trim(err);
    // A missing external file (.bin, image) is a missing file to the user (CLI exit code 3);
    // everything else is malformed input.
    const bool missing = err.find("File not found") != std::string::npos || err.find("Failed to load external") != std::string::npos;
    if (missing) fail(ErrorCode::not_found, "a file it refers to is missing (" + err + ")", source);
    fail(ErrorCode::invalid_data, err.empty() ? "glTF parse failed" : err, source);
  }

  auto asset = std::make_shared<AvatarAsset>();
  asset->source = source;
  gltf::Context ctx{model, *asset};
  for (const auto& l : lines(warn)) ctx.warn("parser", l);
  if (!model.extensionsUsed.empty()) {
    std::string names;
    for (const auto& ext : model.extensionsUsed) names += (names.empty() ? "" : ", ") + ext;
    ctx.warn("extensionsUsed", "ignored: " + names);
  }
  gltf::load_nodes(ctx);
  gltf::load_meshes(ctx);
  gltf::load_skins(ctx);
  gltf::load_materials(ctx);
  gltf::load_animations(ctx);
  if (auto inv = check_invariants(*asset); !inv) {
    fail(ErrorCode::internal, "loaded asset breaks an invariant: " + inv.error().describe(), source);
  }
  log::debug("{}: {} nodes, {} meshes, {} vertices, {} warnings", source, asset->nodes.size(), asset->meshes.size(),
             asset->vertex_count(), asset->warnings.size());
  return asset;
}

}  // namespace

Result<std::shared_ptr<AvatarAsset>> load_gltf_memory(std::span<const std::uint8_t> bytes,
                                                      const std::filesystem::path& base_dir,
                                                      const std::string& source_name) {
  return capture([&] { return load(bytes, base_dir, source_name); });
}

Result<std::shared_ptr<AvatarAsset>> load_gltf(const std::filesystem::path& path) {
  return capture([&] {
    const std::string source = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) fail(ErrorCode::not_found, "file not found", source);
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) fail(ErrorCode::io, "cannot read the file size: " + ec.message(), source);
    if (size > kMaxFileBytes) fail(ErrorCode::unsupported, "file larger than 2 GiB", source);
    std::ifstream in(path, std::ios::binary);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
    if (!in) fail(ErrorCode::io, "cannot read the file", source);
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    return load(bytes, dir, source);
  });
}

}  // namespace persona

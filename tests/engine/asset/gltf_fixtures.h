#pragma once
// Small glTF files written by the tests: a binary buffer plus JSON built with nlohmann::json.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_env.h"

namespace persona::fixtures {

namespace fs = std::filesystem;
using nlohmann::json;

// The test's own folder (removed when the test ends; support/test_env.h).
inline fs::path temp_dir() { return test::test_temp_dir(); }

inline void write_file(const fs::path& p, const void* data, std::size_t n) {
  std::ofstream f(p, std::ios::binary);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
}
inline void write_file(const fs::path& p, const std::string& s) { write_file(p, s.data(), s.size()); }

// Builds buffer 0 ("data.bin") and its views/accessors.
class Gltf {
 public:
  Gltf() {
    doc["asset"] = {{"version", "2.0"}};
    doc["accessors"] = json::array();
    doc["bufferViews"] = json::array();
  }

  // Appends bytes as a buffer view (4-byte aligned); returns the view index.
  template <class T>
  int view(const std::vector<T>& v, int stride = 0) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    json bv = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", v.size() * sizeof(T)}};
    if (stride != 0) bv["byteStride"] = stride;
    const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
    bin.insert(bin.end(), p, p + v.size() * sizeof(T));
    doc["bufferViews"].push_back(bv);
    return static_cast<int>(doc["bufferViews"].size() - 1);
  }

  int accessor(int view_index, int component, std::size_t count, const char* type, std::size_t offset = 0,
               bool normalized = false) {
    json a = {{"componentType", component}, {"count", count}, {"type", type}};
    if (view_index >= 0) a["bufferView"] = view_index;
    if (offset != 0) a["byteOffset"] = offset;
    if (normalized) a["normalized"] = true;
    doc["accessors"].push_back(a);
    return static_cast<int>(doc["accessors"].size() - 1);
  }

  int floats(const std::vector<float>& v, const char* type, std::size_t comps) {
    return accessor(view(v), 5126, v.size() / comps, type);
  }

  // A one-mesh, one-node scene around `primitive`.
  void single_mesh(const json& primitive, const json& mesh_extra = json::object()) {
    json mesh = {{"primitives", json::array({primitive})}};
    mesh.update(mesh_extra);
    doc["meshes"] = json::array({mesh});
    doc["nodes"] = json::array({json{{"mesh", 0}}});
    doc["scenes"] = json::array({json{{"nodes", {0}}}});
    doc["scene"] = 0;
  }

  // Writes name.gltf + data.bin into `dir`; returns the .gltf path.
  fs::path write(const fs::path& dir, const std::string& name = "model") {
    if (!bin.empty()) {
      doc["buffers"] = json::array({json{{"uri", "data.bin"}, {"byteLength", bin.size()}}});
      write_file(dir / "data.bin", bin.data(), bin.size());
    }
    const fs::path p = dir / (name + ".gltf");
    write_file(p, doc.dump(1));
    return p;
  }

  json doc;
  std::vector<std::uint8_t> bin;
};

// A counter-clockwise triangle in the xy plane.
inline std::vector<float> triangle_positions() { return {0, 0, 0, 1, 0, 0, 0, 1, 0}; }

}  // namespace persona::fixtures

#pragma once
// What persona must do with each glTF file of Debian's assimp-testmodels (glTF2/): one table, checked
// on the CPU (tests/engine/asset/gltf_corpus_test.cpp) and on a device with the CLI
// (tests/engine/gpu/corpus_render_test.cpp). A file the package gains or loses fails both until it
// is given its outcome here. Header-only: PERSONA_ASSIMP_MODELS_DIR is a test compile definition.
#include <algorithm>
#include <filesystem>
#include <ostream>
#include <string>
#include <system_error>
#include <vector>

namespace persona::test {

enum class CorpusOutcome {
  loads,           // loads, keeps every invariant of avatar_asset.h, and renders
  engine_refuses,  // loads, but its default scene holds no drawable vertex: add_avatar refuses it
  refused,         // load_gltf refuses it; the error names the file and contains `mentions`
};

struct CorpusCase {
  std::string file;  // relative to corpus_dir()
  CorpusOutcome outcome = CorpusOutcome::loads;
  std::string mentions;  // the object or defect the error must name (refused, engine_refuses)
};

inline std::filesystem::path corpus_dir() { return std::filesystem::path(PERSONA_ASSIMP_MODELS_DIR) / "glTF2"; }

inline const std::vector<CorpusCase>& corpus_cases() {
  using O = CorpusOutcome;
  static const std::vector<CorpusCase> cases = {
      {"2CylinderEngine-glTF-Binary/2CylinderEngine.glb", O::loads, ""},
      // Normals that are not unit length: normalised with a warning.
      {"BoxBadNormals-glTF-Binary/BoxBadNormals.glb", O::loads, ""},
      {"BoxTexcoords-glTF/boxTexcoords.gltf", O::loads, ""},
      {"BoxTextured-glTF-Binary/BoxTextured.glb", O::loads, ""},
      {"BoxTextured-glTF-Embedded/BoxTextured.gltf", O::loads, ""},
      {"BoxTextured-glTF-pbrSpecularGlossiness/BoxTextured.gltf", O::loads, ""},
      {"BoxTextured-glTF-techniqueWebGL/BoxTextured.gltf", O::refused, "KHR_technique_webgl"},
      {"BoxTextured-glTF/BoxTextured.gltf", O::loads, ""},
      {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", O::refused, "POSITION (accessor 2): element 0 is not finite"},
      {"ClearCoat-glTF/ClearCoatTest.gltf", O::loads, ""},
      {"IncorrectVertexArrays/Cube.gltf", O::loads, ""},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf", O::refused, "meshes[0].primitives[0].indices: accessor 0 index 65535"},
      {"IndexOutOfRange/IndexOutOfRange.gltf", O::refused, "meshes[0].primitives[0].indices: accessor 0 index 255"},
      {"MissingBin/BoxTextured.gltf", O::refused, "BoxTextured0.bin"},
      {"RecursiveNodes/RecursiveNodes.gltf", O::refused, "node cycle (parent -> child): nodes[0] -> nodes[1] -> nodes[0]"},
      // Its scene index has the wrong type, but what stops it is its buffer, which the package lacks.
      {"SchemaFailures/sceneWrongType.gltf", O::refused, "BoxTextured0.bin"},
      // No scene to show: the engine refuses the asset ("the avatar's default scene has no mesh").
      {"TestNoRootNode/NoScene.gltf", O::engine_refuses, "default scene has no mesh"},
      {"TestNoRootNode/SceneWithoutNodes.gltf", O::engine_refuses, "default scene has no mesh"},
      {"cameras/Cameras.gltf", O::loads, ""},
      {"draco/2CylinderEngine.gltf", O::refused, "KHR_draco_mesh_compression"},
      // Primitive modes 0-3 (points, lines, line loop, line strip) are not drawn: no vertex to show.
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf", O::engine_refuses, "no vertices"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_01.gltf", O::engine_refuses, "no vertices"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_02.gltf", O::engine_refuses, "no vertices"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_03.gltf", O::engine_refuses, "no vertices"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_04.gltf", O::loads, ""},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_05.gltf", O::loads, ""},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_06.gltf", O::loads, ""},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_07.gltf", O::engine_refuses, "no vertices"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_08.gltf", O::engine_refuses, "no vertices"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf", O::engine_refuses, "no vertices"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_10.gltf", O::engine_refuses, "no vertices"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_11.gltf", O::loads, ""},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_12.gltf", O::loads, ""},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_13.gltf", O::loads, ""},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_14.gltf", O::loads, ""},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_15.gltf", O::loads, ""},
      {"glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf", O::loads, ""},
      {"issue_3269/texcoord_crash.gltf", O::loads, ""},
      {"simple_skin/simple_skin.gltf", O::loads, ""},
      {"textureTransform/TextureTransformTest.gltf", O::loads, ""},
      // tinygltf replaces wrongly typed members by their defaults; the files then load sanely.
      // badArray's mesh loses its primitives (with a warning), so nothing is left to draw.
      {"wrongTypes/badArray.gltf", O::engine_refuses, "no vertices"},
      {"wrongTypes/badExtension.gltf", O::loads, ""},
      {"wrongTypes/badNumber.gltf", O::loads, ""},
      {"wrongTypes/badObject.gltf", O::loads, ""},
      {"wrongTypes/badString.gltf", O::loads, ""},
      {"wrongTypes/badUint.gltf", O::loads, ""},
  };
  return cases;
}

// gtest prints a parameter in test names and messages: the file, not the struct's bytes.
inline void PrintTo(const CorpusCase& c, std::ostream* os) { *os << c.file; }

// Every .gltf/.glb under corpus_dir(), relative to it, sorted (empty when the package is missing).
inline std::vector<std::string> corpus_files_on_disk() {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(corpus_dir(), ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    const auto ext = it->path().extension();
    if (ext == ".gltf" || ext == ".glb") out.push_back(std::filesystem::relative(it->path(), corpus_dir()).string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace persona::test

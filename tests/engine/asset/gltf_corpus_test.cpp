// The malformed-input corpus of assimp-testmodels: every file either loads into an asset that keeps
// every invariant of avatar_asset.h, or fails with an Error that names the file and the problem.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "persona/engine/gltf_loader.h"

namespace persona {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string file;        // relative to PERSONA_ASSIMP_MODELS_DIR/glTF2
  bool must_fail = false;  // the file is broken in a way persona must refuse
  std::string mentions;    // the error must contain this (when must_fail)
};

const Case kCases[] = {
    {"IncorrectVertexArrays/Cube.gltf", false, ""},
    {"IndexOutOfRange/IndexOutOfRange.gltf", true, "indices"},
    {"IndexOutOfRange/AllIndicesOutOfRange.gltf", true, "indices"},
    {"MissingBin/BoxTextured.gltf", true, ".bin"},
    {"RecursiveNodes/RecursiveNodes.gltf", true, "cycle"},
    {"SchemaFailures/sceneWrongType.gltf", false, ""},
    {"TestNoRootNode/NoScene.gltf", false, ""},
    {"TestNoRootNode/SceneWithoutNodes.gltf", false, ""},
    // tinygltf replaces wrongly typed members by their defaults; the files then load sanely
    // (badArray's mesh loses its primitives, with a warning).
    {"wrongTypes/badArray.gltf", false, ""},
    {"wrongTypes/badExtension.gltf", false, ""},
    {"wrongTypes/badNumber.gltf", false, ""},
    {"wrongTypes/badObject.gltf", false, ""},
    {"wrongTypes/badString.gltf", false, ""},
    {"wrongTypes/badUint.gltf", false, ""},
    {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", true, "not finite"},
    {"BoxBadNormals-glTF-Binary/BoxBadNormals.glb", false, ""},
};

fs::path glTF2() { return fs::path(PERSONA_ASSIMP_MODELS_DIR) / "glTF2"; }

class Corpus : public ::testing::TestWithParam<Case> {};

TEST_P(Corpus, LoadsSanelyOrFailsClearly) {
  const Case& c = GetParam();
  const fs::path path = glTF2() / c.file;
  if (!fs::exists(path)) GTEST_SKIP() << "assimp-testmodels not installed: " << path;
  auto r = load_gltf(path);
  if (r.ok()) {
    EXPECT_FALSE(c.must_fail) << c.file << " loaded but must fail";
    const AvatarAsset& a = **r;
    auto inv = check_invariants(a);
    EXPECT_TRUE(inv.ok()) << inv.error().describe();
    EXPECT_EQ(a.source, path.string());
    for (const auto& w : a.warnings) std::cout << "  warning: " << w << "\n";
  } else {
    const std::string msg = r.error().describe();
    std::cout << "  error: " << msg << "\n";
    EXPECT_NE(msg.find(path.filename().string()), std::string::npos) << "error does not name the file: " << msg;
    EXPECT_NE(r.error().code, ErrorCode::internal) << msg;
    if (!c.mentions.empty()) {
      EXPECT_NE(msg.find(c.mentions), std::string::npos) << msg;
    }
  }
}

// Every .gltf/.glb of the corpus folders has a case above (a new file in the package is not silently skipped).
TEST(Corpus, CoversEveryFile) {
  if (!fs::exists(glTF2())) GTEST_SKIP() << "assimp-testmodels not installed";
  for (const char* dir : {"IncorrectVertexArrays", "IndexOutOfRange", "MissingBin", "RecursiveNodes", "SchemaFailures",
                          "TestNoRootNode", "wrongTypes", "BoxWithInfinites-glTF-Binary", "BoxBadNormals-glTF-Binary"}) {
    for (const auto& e : fs::directory_iterator(glTF2() / dir)) {
      const auto ext = e.path().extension();
      if (ext != ".gltf" && ext != ".glb") continue;
      const std::string rel = std::string(dir) + "/" + e.path().filename().string();
      bool found = false;
      for (const auto& c : kCases) found = found || c.file == rel;
      EXPECT_TRUE(found) << rel;
    }
  }
}

// Every glTF file the package ships (samples, generator cases, oddities): no crash, no internal
// error, and a loaded asset keeps the invariants.
TEST(Corpus, EveryPackagedFileLoadsOrFailsCleanly) {
  if (!fs::exists(glTF2())) GTEST_SKIP() << "assimp-testmodels not installed";
  int loaded = 0, failed = 0;
  for (const auto& e : fs::recursive_directory_iterator(glTF2())) {
    const auto ext = e.path().extension();
    if (ext != ".gltf" && ext != ".glb") continue;
    auto r = load_gltf(e.path());
    if (r.ok()) {
      ++loaded;
      auto inv = check_invariants(**r);
      EXPECT_TRUE(inv.ok()) << e.path() << ": " << inv.error().describe();
    } else {
      ++failed;
      std::cout << "  error: " << r.error().describe() << "\n";
      EXPECT_NE(r.error().code, ErrorCode::internal) << r.error().describe();
      EXPECT_NE(r.error().describe().find(e.path().filename().string()), std::string::npos) << r.error().describe();
    }
  }
  std::cout << "  " << loaded << " loaded, " << failed << " refused\n";
  EXPECT_GT(loaded, 20);
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n;
  for (char ch : info.param.file) n += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Assimp, Corpus, ::testing::ValuesIn(kCases), case_name);

}  // namespace
}  // namespace persona

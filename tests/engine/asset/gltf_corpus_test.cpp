// Every glTF file of assimp-testmodels on the CPU, each against its expected outcome
// (support/gltf_corpus.h): it loads into an asset that keeps every invariant of avatar_asset.h, or is
// refused with an Error that names the file and the object at fault.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "persona/engine/gltf_loader.h"
#include "support/gltf_corpus.h"
#include "support/test_env.h"

namespace persona::test {
namespace {

namespace fs = std::filesystem;

// The table and the package agree: no file without an outcome, no outcome without its file.
TEST(Corpus, EveryPackagedFileHasAnOutcome) {
  ASSERT_TRUE(installed(corpus_dir(), "assimp-testmodels"));
  const auto on_disk = corpus_files_on_disk();
  std::vector<std::string> listed;
  for (const auto& c : corpus_cases()) listed.push_back(c.file);
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(on_disk, listed) << "the package's glTF files changed: give each new file its outcome in support/gltf_corpus.h";
}

// True when the default scene holds no vertex (what add_avatar refuses).
bool scene_has_no_vertices(const AvatarAsset& asset) {
  for (const MeshInstance& inst : mesh_instances(asset))
    for (const Primitive& prim : asset.meshes[static_cast<std::size_t>(inst.mesh)].primitives)
      if (!prim.positions.empty()) return false;
  return true;
}

class Corpus : public ::testing::TestWithParam<CorpusCase> {};

TEST_P(Corpus, HasItsExpectedOutcome) {
  const CorpusCase& c = GetParam();
  const fs::path path = corpus_dir() / c.file;
  ASSERT_TRUE(installed(path, "assimp-testmodels"));
  auto r = load_gltf(path);
  if (c.outcome == CorpusOutcome::refused) {
    ASSERT_FALSE(r.ok()) << c.file << " loaded but must be refused";
    const std::string msg = r.error().describe();
    std::cout << "  error: " << msg << "\n";
    EXPECT_NE(r.error().code, ErrorCode::internal) << msg;
    EXPECT_NE(msg.find(path.filename().string()), std::string::npos) << "the error does not name the file: " << msg;
    EXPECT_NE(msg.find(c.mentions), std::string::npos) << "the error does not name '" << c.mentions << "': " << msg;
    return;
  }
  ASSERT_TRUE(r.ok()) << c.file << " must load: " << r.error().describe();
  const AvatarAsset& a = **r;
  for (const auto& w : a.warnings) std::cout << "  warning: " << w << "\n";
  auto inv = check_invariants(a);
  EXPECT_TRUE(inv.ok()) << inv.error().describe();
  EXPECT_EQ(a.source, path.string());
  EXPECT_EQ(scene_has_no_vertices(a), c.outcome == CorpusOutcome::engine_refuses)
      << (c.outcome == CorpusOutcome::engine_refuses ? "expected an empty scene" : "expected vertices to draw");
}

std::string case_name(const ::testing::TestParamInfo<CorpusCase>& info) {
  std::string n;
  for (char ch : info.param.file) n += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Assimp, Corpus, ::testing::ValuesIn(corpus_cases()), case_name);

}  // namespace
}  // namespace persona::test

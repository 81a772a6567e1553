// Every glTF file of assimp-testmodels end to end on a device, each against its expected outcome
// (support/gltf_corpus.h, the table the CPU test checks too): it renders sanely (validation clean,
// the image shows what the asset holds) or is refused with an Error that names the file and the
// object; the CLI on the same file exits 0, 1 or 3 and prints the error.
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "device_test.h"
#include "persona/engine/gltf_loader.h"
#include "support/gltf_corpus.h"
#include "support/test_env.h"

namespace persona::test {
namespace {

namespace fs = std::filesystem;

// Magenta: exactly (255, 0, 255) in sRGB, and no shaded surface of the corpus comes out that colour.
constexpr glm::vec4 kClear{1.0f, 0.0f, 1.0f, 1.0f};

std::size_t non_clear_pixels(const RenderedImage& img) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 3 < img.rgba8.size(); i += 4)
    n += (img.rgba8[i] != 255 || img.rgba8[i + 1] != 0 || img.rgba8[i + 2] != 255) ? 1 : 0;
  return n;
}

// What a view of the asset must show, from the CPU reference deformation and the glTF rules
// (front faces counter-clockwise, mirrored by a negative determinant; double-sided materials
// never culled; alpha).
struct Expectation {
  int sure_triangles = 0;   // finite, facing the camera, inside the image, >= kMinArea px^2, opaque
  int maybe_triangles = 0;  // anything that could put a fragment on screen
  float largest_sure_area = 0.0f;  // px^2; whatever hides it is drawn too
};

constexpr float kMinArea = 32.0f;  // px^2: a triangle this large covers pixel centres

Expectation expect_view(const AvatarAsset& asset, const AvatarPose& pose, const RenderedImage& img) {
  Expectation e;
  const glm::vec3 eye = glm::vec3(glm::inverse(img.view)[3]);
  for (const DeformedInstance& d : deform_cpu(asset, pose)) {
    const Mesh& mesh = asset.meshes[static_cast<std::size_t>(d.instance.mesh)];
    const bool mirrored = glm::determinant(glm::mat3(d.model)) < 0.0f;
    for (std::size_t p = 0; p < d.primitives.size(); ++p) {
      const Primitive& prim = mesh.primitives[p];
      const Material m = prim.material >= 0 && static_cast<std::size_t>(prim.material) < asset.materials.size()
                             ? asset.materials[static_cast<std::size_t>(prim.material)]
                             : Material{};
      const bool textured = m.base_color_texture.image >= 0;
      const bool invisible = (m.alpha_mode == AlphaMode::mask && m.base_color.a < m.alpha_cutoff) ||
                             (m.alpha_mode == AlphaMode::blend && m.base_color.a <= 0.0f);
      const bool opaque = m.alpha_mode == AlphaMode::opaque ||
                          (!textured && m.alpha_mode == AlphaMode::mask && m.base_color.a >= m.alpha_cutoff) ||
                          (!textured && m.alpha_mode == AlphaMode::blend && m.base_color.a >= 0.5f);
      if (invisible) continue;
      const auto& pos = d.primitives[p].positions;
      for (std::size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
        glm::vec3 w[3];
        bool finite = true;
        for (int k = 0; k < 3; ++k) {
          w[k] = glm::vec3(d.model * glm::vec4(pos[prim.indices[t + static_cast<std::size_t>(k)]], 1.0f));
          finite = finite && std::isfinite(w[k].x) && std::isfinite(w[k].y) && std::isfinite(w[k].z);
        }
        if (!finite) continue;
        const glm::vec3 n = glm::cross(w[1] - w[0], w[2] - w[0]);
        if (glm::length(n) == 0.0f) continue;
        const float facing = glm::dot(n, eye - w[0]) * (mirrored ? -1.0f : 1.0f);
        if (!m.double_sided && facing <= 0.0f) continue;
        ++e.maybe_triangles;
        glm::vec3 s[3];
        bool inside = true;
        for (int k = 0; k < 3; ++k) {
          s[k] = img.project(w[k]);
          inside = inside && s[k].x >= 0 && s[k].y >= 0 && s[k].x <= float(img.width) && s[k].y <= float(img.height) &&
                   s[k].z > 0 && s[k].z < 1;
        }
        const float area = 0.5f * std::abs((s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[2].x - s[0].x) * (s[1].y - s[0].y));
        if (opaque && inside && area >= kMinArea) {
          ++e.sure_triangles;
          e.largest_sure_area = std::max(e.largest_sure_area, area);
        }
      }
    }
  }
  return e;
}

// True when the default scene holds no vertex at all: the engine refuses such an avatar (nothing to
// frame or draw) instead of rendering an empty image.
bool scene_has_no_vertices(const AvatarAsset& asset) {
  for (const MeshInstance& inst : mesh_instances(asset))
    for (const Primitive& prim : asset.meshes[static_cast<std::size_t>(inst.mesh)].primitives)
      if (!prim.positions.empty()) return false;
  return true;
}

std::string run_and_capture(const std::string& cmd, int& status) {
  std::string out;
  FILE* f = popen(cmd.c_str(), "r");
  if (!f) {
    status = -1;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  status = pclose(f);
  return out;
}

std::string safe_name(const std::string& rel) {
  std::string n;
  for (char ch : rel) n += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return n;
}

class CorpusRender : public DeviceTest, public ::testing::WithParamInterface<CorpusCase> {};

TEST_P(CorpusRender, RendersSanelyOrFailsClearly) {
  const CorpusCase& c = GetParam();
  const fs::path path = corpus_dir() / c.file;
  const std::string file = path.filename().string();
  ASSERT_TRUE(installed(path, "assimp-testmodels"));

  // In process: load, add, render a few views; or a clear refusal at a documented point.
  enum class Outcome { rendered, load_refused, add_refused } outcome = Outcome::rendered;
  Error refusal;
  auto loaded = load_gltf(path);
  if (!loaded.ok()) {
    outcome = Outcome::load_refused;
    refusal = loaded.error();
  } else {
    std::shared_ptr<const AvatarAsset> asset = *loaded;
    for (const auto& w : asset->warnings) std::cout << "  warning: " << w << "\n";
    auto id = engine->add_avatar(asset);
    if (!id.ok()) {
      outcome = Outcome::add_refused;
      refusal = id.error();
      EXPECT_TRUE(scene_has_no_vertices(*asset))
          << "add_avatar refused an asset whose scene has vertices: " << refusal.describe();
      EXPECT_EQ(refusal.code, ErrorCode::invalid_data) << refusal.describe();
    } else {
      bool has_targets = false;
      for (const auto& w : engine->pose(*id)->weights) has_targets = has_targets || !w.empty();
      struct View {
        float yaw, pitch, weight;
      };
      const View views[] = {{0.0f, 0.0f, 0.0f}, {40.0f, 20.0f, 0.5f}, {180.0f, -10.0f, 1.0f}};
      for (const View& v : views) {
        SCOPED_TRACE("yaw " + std::to_string(v.yaw) + " pitch " + std::to_string(v.pitch) + " weight " +
                     std::to_string(v.weight));
        AvatarPose pose = AvatarPose::rest(*asset);
        for (auto& w : pose.weights) std::fill(w.begin(), w.end(), v.weight);
        ASSERT_TRUE(engine->set_pose(*id, pose).ok());
        RenderView rv;
        rv.width = rv.height = 128;
        rv.yaw_deg = v.yaw;
        rv.pitch_deg = v.pitch;
        rv.clear_color = kClear;
        auto img = engine->render_offscreen(*id, rv);
        ASSERT_TRUE(img.ok()) << img.error().describe();
        EXPECT_EQ(img->width, 128u);
        EXPECT_EQ(img->height, 128u);
        ASSERT_EQ(img->rgba8.size(), std::size_t{128} * 128 * 4);
        const Expectation e = expect_view(*asset, pose, *img);
        const std::size_t drawn = non_clear_pixels(*img);
        std::cout << "  view yaw " << v.yaw << (has_targets ? " weighted" : "") << ": " << drawn << " pixels, "
                  << e.sure_triangles << " sure / " << e.maybe_triangles << " possible triangles (largest "
                  << e.largest_sure_area << " px^2)\n";
        if (e.sure_triangles > 0) {
          EXPECT_GE(drawn, 4u) << "the framed avatar is not on screen";
          EXPECT_GE(float(drawn), 0.5f * e.largest_sure_area) << "less drawn than its largest visible triangle";
        }
        if (e.maybe_triangles == 0) {
          EXPECT_EQ(drawn, 0u) << "pixels drawn where no triangle can show";
        }
        if (HasFailure()) {
          std::error_code ec;
          fs::create_directories(fs::path(PERSONA_TEST_OUTPUT_DIR) / "corpus", ec);
          (void)write_png(std::string(PERSONA_TEST_OUTPUT_DIR) + "/corpus/" + safe_name(c.file) + ".png", *img);
        }
      }
      EXPECT_EQ(engine->validation_counts().total(), 0u);
    }
  }
  // The outcome the table gives the file (support/gltf_corpus.h), as on the CPU.
  const Outcome expected = c.outcome == CorpusOutcome::loads            ? Outcome::rendered
                           : c.outcome == CorpusOutcome::engine_refuses ? Outcome::add_refused
                                                                        : Outcome::load_refused;
  EXPECT_EQ(static_cast<int>(outcome), static_cast<int>(expected))
      << "0 rendered, 1 refused by the loader, 2 refused by the engine: " << refusal.describe();
  if (outcome != Outcome::rendered) {
    const std::string msg = refusal.describe();
    std::cout << "  refused: " << msg << "\n";
    EXPECT_NE(msg.find(c.mentions), std::string::npos) << "the error does not name '" << c.mentions << "': " << msg;
    EXPECT_FALSE(refusal.message.empty());
    EXPECT_NE(refusal.code, ErrorCode::internal) << msg;
    EXPECT_NE(msg.find(file), std::string::npos) << "the error does not name the file: " << msg;
  }

  // The CLI on the same file: never a signal or a hang; its exit code (command.h) agrees with the
  // outcome above, and a failure prints the error.
#ifdef PERSONA_CLI_PATH
  ASSERT_TRUE(fs::exists(PERSONA_CLI_PATH)) << PERSONA_CLI_PATH << " is missing: build the persona target";
  const fs::path out = fs::path(PERSONA_TEST_OUTPUT_DIR) / "corpus-cli" / (safe_name(c.file) + ".png");
  std::error_code ec;
  fs::create_directories(out.parent_path(), ec);
  fs::remove(out, ec);
  int status = 0;
  const std::string log = run_and_capture("timeout -k 5 60 '" + std::string(PERSONA_CLI_PATH) + "' render --avatar '" +
                                              path.string() + "' --size 128x128 --yaw 30 --out '" + out.string() + "' 2>&1",
                                          status);
  ASSERT_TRUE(WIFEXITED(status)) << "the CLI died by a signal (status " << status << "):\n" << log;
  const int rc = WEXITSTATUS(status);
  std::cout << "  cli: exit " << rc << "\n";
  EXPECT_TRUE(rc == 0 || rc == 1 || rc == 3) << "exit code " << rc << " (124: timed out):\n" << log;
  EXPECT_EQ(log.find("vulkan validation:"), std::string::npos) << log;
  if (outcome == Outcome::rendered) {
    EXPECT_EQ(rc, 0) << log;
    int w = 0, h = 0, comp = 0;
    EXPECT_TRUE(stbi_info(out.string().c_str(), &w, &h, &comp)) << "no PNG at " << out;
    EXPECT_EQ(w, 128);
    EXPECT_EQ(h, 128);
  } else {
    EXPECT_EQ(rc, refusal.code == ErrorCode::not_found ? 3 : 1) << "exit code " << rc << ":\n" << log;
    EXPECT_NE(log.find("[error]"), std::string::npos) << "no error line:\n" << log;
    EXPECT_NE(log.find(refusal.describe()), std::string::npos) << "the CLI's error differs:\n" << log;
    EXPECT_FALSE(fs::exists(out)) << "a failed render wrote " << out;
  }
#else
  std::cout << "  the persona CLI is not built: its part of this test is skipped\n";
#endif
}

INSTANTIATE_TEST_SUITE_P(Assimp, CorpusRender, ::testing::ValuesIn(corpus_cases()),
                         [](const ::testing::TestParamInfo<CorpusCase>& p) { return safe_name(p.param.file); });

}  // namespace
}  // namespace persona::test

// The judge: dlib's HOG face detector and 68-point predictor (trained on photographs) on engine
// renders of the reference head. Exactly one face per render; the predicted landmarks lie within a
// measured mean plus a margin (4% neutral frontal, up to 8% for the others) of the outer-eye-corner distance
// from the head's annotated landmarks projected with the render's own matrices (jaw line through the
// contour update).
#include <gtest/gtest.h>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <random>

#include "persona/assets/face_model.h"
#include "persona/assets/rendered_landmarks.h"
#include "persona/engine/deform.h"
#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "reference_head_rig.h"
#include "support/test_env.h"

namespace persona {
namespace {

struct Case {
  const char* name;
  float yaw, pitch;
  std::map<std::string, float> weights;
  double max_error;
};
// Printed by name in the test log (else gtest dumps the struct's bytes).
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name << " (yaw " << c.yaw << ", pitch " << c.pitch << ", max error " << c.max_error << ")";
}

struct Judge : test::HeadRig {
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
};

Judge& judge() {
  static Judge j = [] {
    Judge x;
    if (auto model = test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"); !model) {
      x.broken = model.message();
      return x;
    }
    dlib::deserialize(PERSONA_DLIB_LANDMARK_MODEL) >> x.predictor;
    test::load_head_rig(x);
    return x;
  }();
  return j;
}

class ReferenceHeadDlib : public testing::TestWithParam<Case> {};

TEST_P(ReferenceHeadDlib, DetectsOneFaceAndLandmarksMatch) {
  Judge& j = judge();
  ASSERT_TRUE(j.broken.empty()) << j.broken;
  const Case& c = GetParam();
  AvatarPose pose = AvatarPose::rest(*j.asset);
  NamedWeights named(*j.asset);
  EXPECT_TRUE(named.set(pose, c.weights).empty());
  ASSERT_TRUE(j.engine->set_pose(j.id, pose).ok());
  RenderView view;
  view.width = 640;
  view.height = 480;
  view.yaw_deg = c.yaw;
  view.pitch_deg = c.pitch;
  view.clear_color = {0.45f, 0.5f, 0.55f, 1.0f};
  auto image = j.engine->render_offscreen(j.id, view);
  ASSERT_TRUE(image.ok()) << image.error().describe();
  EXPECT_EQ(j.engine->validation_counts().total(), 0u) << "Vulkan validation messages (see the log)";
  const std::string out = (test::test_temp_dir() / "reference_head_").string() + c.name + ".png";
  ASSERT_TRUE(write_png(out, *image).ok());

  dlib::array2d<dlib::rgb_pixel> img(long(image->height), long(image->width));
  for (std::uint32_t y = 0; y < image->height; ++y)
    for (std::uint32_t x = 0; x < image->width; ++x) {
      const std::uint8_t* p = &image->rgba8[(std::size_t(y) * image->width + x) * 4];
      img[long(y)][long(x)] = dlib::rgb_pixel(p[0], p[1], p[2]);
    }
  std::vector<dlib::rectangle> faces = j.detector(img);
  ASSERT_EQ(faces.size(), 1u) << c.name << " (image: " << out << ")";
  dlib::full_object_detection shape = j.predictor(img, faces[0]);
  ASSERT_EQ(shape.num_parts(), 68u);

  // Annotated landmarks, deformed on the CPU exactly as the GPU does, projected with the render's matrices.
  auto pts_r = rendered_landmarks(j.annotation, *j.asset, pose, image->view, image->projection, int(image->width),
                                  int(image->height));
  ASSERT_TRUE(pts_r.ok()) << pts_r.error().describe();
  const std::vector<glm::vec2>& pts = *pts_r;
  const double iod = glm::length(pts[45] - pts[36]);
  ASSERT_GT(iod, 40.0);
  double sum = 0, worst = 0;
  int worst_k = 0;
  for (std::size_t k = 0; k < 68; ++k) {
    // dlib's part (x, y) is a pixel index; its centre is at +0.5 in project_landmarks' convention.
    glm::vec2 d(float(shape.part(unsigned(k)).x()) + 0.5f, float(shape.part(unsigned(k)).y()) + 0.5f);
    double e = glm::length(d - pts[k]) / iod;
    sum += e;
    if (e > worst) {
      worst = e;
      worst_k = int(k);
    }
  }
  const double mean = sum / 68.0;
  RecordProperty("mean_error_iod", std::to_string(mean));
  std::printf("%s: mean landmark error %.4f of the inter-ocular distance (%.1f px); worst %d at %.3f\n", c.name, mean,
              iod, worst_k, worst);
  EXPECT_LE(mean, c.max_error) << c.name << " (image: " << out << ")";
}

// Random identities from the face model's variances (applied to the avatar's skin): still one face.
TEST(ReferenceHeadDlibIdentity, RandomIdentitiesAreStillFaces) {
  Judge& j = judge();
  ASSERT_TRUE(j.broken.empty()) << j.broken;
  auto model = load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin");
  ASSERT_TRUE(model.ok()) << model.error().describe();
  std::mt19937 rng(7);
  std::normal_distribution<float> n01;
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXf alpha(model->identity.cols());
    for (Eigen::Index k = 0; k < alpha.size(); ++k) alpha[k] = n01(rng) * std::sqrt(model->identity_variance[k]);
    Eigen::VectorXf shape = model->identity * alpha;
    auto asset = std::make_shared<AvatarAsset>(*j.asset);
    auto& skin = asset->meshes[0].primitives[0];
    ASSERT_EQ(std::size_t(shape.size()), 3 * skin.positions.size());
    for (std::size_t v = 0; v < skin.positions.size(); ++v)
      skin.positions[v] += glm::vec3(shape[Eigen::Index(3 * v)], shape[Eigen::Index(3 * v + 1)], shape[Eigen::Index(3 * v + 2)]);
    auto id = j.engine->add_avatar(asset);
    ASSERT_TRUE(id.ok()) << id.error().describe();
    RenderView view;
    view.width = 640;
    view.height = 480;
    view.clear_color = {0.45f, 0.5f, 0.55f, 1.0f};
    auto image = j.engine->render_offscreen(*id, view);
    ASSERT_TRUE(image.ok()) << image.error().describe();
    dlib::array2d<dlib::rgb_pixel> img(long(image->height), long(image->width));
    for (std::uint32_t y = 0; y < image->height; ++y)
      for (std::uint32_t x = 0; x < image->width; ++x) {
        const std::uint8_t* p = &image->rgba8[(std::size_t(y) * image->width + x) * 4];
        img[long(y)][long(x)] = dlib::rgb_pixel(p[0], p[1], p[2]);
      }
    EXPECT_EQ(j.detector(img).size(), 1u) << "identity trial " << trial;
    j.engine->remove_avatar(*id);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Views, ReferenceHeadDlib,
    // Bounds: the measured mean error (lavapipe renders, so the same on every run here) plus ~40%,
    // for another build of dlib or the driver. Measured: neutral 0.028, yaw -30 0.058, yaw +30
    // 0.051, pitch -15 0.045, pitch +15 0.042, jaw 0.047, smile 0.032, blink 0.039, pucker 0.031.
    testing::Values(Case{"neutral", 0, 0, {}, 0.04}, Case{"yaw_m30", -30, 0, {}, 0.08},
                    Case{"yaw_p30", 30, 0, {}, 0.072}, Case{"pitch_m15", 0, -15, {}, 0.064},
                    Case{"pitch_p15", 0, 15, {}, 0.06}, Case{"jaw_open_06", 0, 0, {{"jawOpen", 0.6f}}, 0.066},
                    Case{"smile", 0, 0, {{"mouthSmileLeft", 1.0f}, {"mouthSmileRight", 1.0f}}, 0.045},
                    Case{"blink", 0, 0, {{"eyeBlinkLeft", 1.0f}, {"eyeBlinkRight", 1.0f}}, 0.055},
                    Case{"pucker", 0, 0, {{"mouthPucker", 1.0f}}, 0.044}),
    [](const testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace persona

namespace persona {
namespace {

// `persona render --landmarks-out` writes the 68 points of the render it makes, in pixels.
TEST(ReferenceHeadCli, RenderWritesLandmarks) {
  ASSERT_TRUE(judge().broken.empty()) << judge().broken;
  ASSERT_FALSE(std::string(PERSONA_CLI).empty()) << "the persona tool is not built";
  const std::string json = (test::test_temp_dir() / "reference_head_cli_landmarks.json").string();
  const std::string png = (test::test_temp_dir() / "reference_head_cli.png").string();
  std::filesystem::remove(json);
  const std::string cmd = std::string("\"") + PERSONA_CLI + "\" --log-level warn render --avatar \"" + test::kReferenceHead +
                          "\" --size 640x480 --out \"" + png + "\" --landmarks-out \"" + json + "\"";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(json);
  ASSERT_TRUE(in.good());
  auto j = nlohmann::json::parse(in);
  const auto& pts = j.at("landmarks");
  ASSERT_EQ(pts.size(), 68u);
  for (const auto& p : pts) {
    EXPECT_GT(p[0].get<float>(), 0.0f);
    EXPECT_LT(p[0].get<float>(), 640.0f);
    EXPECT_GT(p[1].get<float>(), 0.0f);
    EXPECT_LT(p[1].get<float>(), 480.0f);
  }
  EXPECT_LT(pts[36][0].get<float>(), pts[45][0].get<float>());  // subject's right is image left
  EXPECT_NEAR(pts[30][0].get<float>(), 320.0f, 3.0f);           // frontal: the nose tip is centred
  EXPECT_LT(pts[27][1].get<float>(), pts[8][1].get<float>());
}

}  // namespace
}  // namespace persona

// The reference head's mouth as rendered: open-mouth poses seen close up from the front and from the
// sides. Through the opening only the mouth shows (never the background, cleared to pure green), and
// the lines that run from the mouth corners across the cheeks look like the skin just above and
// below them (a sheared or torn row of skin there shows as a light or dark line).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "persona/assets/rendered_landmarks.h"
#include "persona/engine/retarget.h"
#include "reference_head_rig.h"
#include "support/test_env.h"

namespace persona {
namespace {

// The largest luminance step (0-255, sRGB) allowed on a corner line against the skin beside it:
// measured 2.6-7.7 on these poses; the sheared corner rows this test was written for gave 4.7-25.6
// (and 54-1346 background pixels in the mouth).
constexpr double kCornerLineStep = 9.0;

struct Pose {
  const char* name;
  std::map<std::string, float> weights;
};
void PrintTo(const Pose& p, std::ostream* os) { *os << p.name; }

test::HeadRig& rig() {
  static test::HeadRig r = [] {
    test::HeadRig x;
    test::load_head_rig(x);
    return x;
  }();
  return r;
}

// A close-up of the lower face (metres, the head's frame), orbiting the mouth by `yaw_deg`.
Camera mouth_camera(float yaw_deg) {
  const glm::vec3 target(0.0f, -0.062f, 0.06f);
  const float a = glm::radians(yaw_deg);
  const glm::vec3 eye = target + 0.36f * glm::vec3(std::sin(a), 0.0f, std::cos(a));
  Camera c;
  c.view = glm::lookAtRH(eye, target, glm::vec3(0, 1, 0));
  c.projection = glm::perspectiveRH_ZO(glm::radians(22.0f), 1.0f, 0.05f, 2.0f);
  c.projection[1][1] *= -1.0f;
  return c;
}

struct Image {
  const RenderedImage& img;
  const std::uint8_t* at(int x, int y) const {
    x = std::clamp(x, 0, int(img.width) - 1);
    y = std::clamp(y, 0, int(img.height) - 1);
    return &img.rgba8[(std::size_t(y) * img.width + std::size_t(x)) * 4];
  }
  double luma(int x, int y) const {
    const std::uint8_t* p = at(x, y);
    return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
  }
  bool background(int x, int y) const {
    const std::uint8_t* p = at(x, y);
    return p[1] > 150 && p[0] < 90 && p[2] < 90;
  }
};

const Pose kPoses[] = {
    {"jawOpen_0.35", {{"jawOpen", 0.35f}}},
    {"jawOpen_0.7", {{"jawOpen", 0.7f}}},
    {"jawOpen_1", {{"jawOpen", 1.0f}}},
    {"jawOpen_0.7_smile", {{"jawOpen", 0.7f}, {"mouthSmileLeft", 0.6f}, {"mouthSmileRight", 0.6f}}},
    {"jawOpen_0.6_stretch", {{"jawOpen", 0.6f}, {"mouthStretchLeft", 0.6f}, {"mouthStretchRight", 0.6f}}},
    {"jawOpen_0.5_funnel", {{"jawOpen", 0.5f}, {"mouthFunnel", 0.6f}}},
    {"jawOpen_0.8_lowerDown",
     {{"jawOpen", 0.8f}, {"mouthLowerDownLeft", 0.6f}, {"mouthLowerDownRight", 0.6f}, {"mouthUpperUpLeft", 0.4f},
      {"mouthUpperUpRight", 0.4f}}},
    {"jawOpen_0.5_mouthClose_0.3", {{"jawOpen", 0.5f}, {"mouthClose", 0.3f}}},
    {"tongueOut", {{"tongueOut", 1.0f}}},
};

class ReferenceHeadMouth : public testing::TestWithParam<Pose> {};

// The largest luminance step (0-255, sRGB) found along the corner lines is printed per pose and view.
TEST_P(ReferenceHeadMouth, CornersShowSkinAndTheOpeningShowsNoBackground) {
  test::HeadRig& r = rig();
  ASSERT_TRUE(r.broken.empty()) << r.broken;
  const Pose& p = GetParam();
  AvatarPose pose = AvatarPose::rest(*r.asset);
  NamedWeights named(*r.asset);
  ASSERT_TRUE(named.set(pose, p.weights).empty());
  ASSERT_TRUE(r.engine->set_pose(r.id, pose).ok());
  for (float yaw : {0.0f, -25.0f, 25.0f}) {
    RenderView view;
    view.width = view.height = 384;
    view.camera = mouth_camera(yaw);
    view.clear_color = {0.0f, 1.0f, 0.0f, 1.0f};
    auto rendered = r.engine->render_offscreen(r.id, view);
    ASSERT_TRUE(rendered.ok()) << rendered.error().describe();
    EXPECT_EQ(r.engine->validation_counts().total(), 0u) << "Vulkan validation messages (see the log)";
    const std::string out = (test::test_temp_dir() / "mouth_").string() + p.name + "_yaw" +
                            std::to_string(int(yaw)) + ".png";
    ASSERT_TRUE(write_png(out, *rendered).ok());
    auto pts_r = rendered_landmarks(r.annotation, *r.asset, pose, rendered->view, rendered->projection,
                                    int(rendered->width), int(rendered->height));
    ASSERT_TRUE(pts_r.ok()) << pts_r.error().describe();
    const std::vector<glm::vec2>& pts = *pts_r;
    const Image img{*rendered};

    // iBUG 48 / 54: the outer mouth corners (subject's right / left); 51 / 57 the outer lip middles.
    const glm::vec2 right = pts[48], left = pts[54];
    const float width = glm::length(left - right);
    ASSERT_GT(width, 60.0f) << "the close-up frames the mouth";

    // Nothing of the background inside the lips' outer outline (iBUG 48-59). At yaw the far corner
    // lies on the cheek's silhouette, so a box would take in background beside the face.
    auto inside_lips = [&](float x, float y) {
      bool in = false;
      for (int i = 48, j = 59; i <= 59; j = i++) {
        const glm::vec2 a = pts[std::size_t(i)], b = pts[std::size_t(j)];
        if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) in = !in;
      }
      return in;
    };
    int background = 0;
    for (int y = 0; y < int(rendered->height); ++y)
      for (int x = 0; x < int(rendered->width); ++x)
        if (inside_lips(float(x) + 0.5f, float(y) + 0.5f) && img.background(x, y)) ++background;
    EXPECT_EQ(background, 0) << p.name << " yaw " << yaw << ": background pixels in the mouth (image: " << out << ")";

    // Each corner line: from just outside the corner outward over the cheek (a quarter of the mouth's
    // width) in the image, against the mean of the skin 4% of the mouth's width (2 mm) above and below
    // it, so that smooth shading cancels and a thin line stands out. A corner turned away from the
    // camera (at yaw) is foreshortened: only the near side is measured.
    double worst = 0;
    for (int side : {-1, 1}) {
      const glm::vec2 corner = side < 0 ? right : left;
      if (yaw * float(side) < 0.0f && std::abs(yaw) > 1.0f) continue;
      const float off = 0.04f * width;
      for (float t = 0.08f; t <= 0.33f; t += 0.01f) {
        const int x = int(corner.x + float(side) * t * width), y = int(corner.y);
        if (img.background(x, y - int(off)) || img.background(x, y + int(off))) continue;  // off the face
        const double skin = 0.5 * (img.luma(x, y - int(off)) + img.luma(x, y + int(off)));
        double line = 0;
        for (int dy = -1; dy <= 1; ++dy) line = std::max(line, std::abs(img.luma(x, y + dy) - skin));
        worst = std::max(worst, line);
      }
    }
    std::printf("%s yaw %+3.0f: largest step along the corner lines %.1f (0-255), background pixels %d\n", p.name, yaw,
                worst, background);
    EXPECT_LE(worst, kCornerLineStep) << p.name << " yaw " << yaw << " (image: " << out << ")";
  }
}

INSTANTIATE_TEST_SUITE_P(OpenPoses, ReferenceHeadMouth, testing::ValuesIn(kPoses),
                         [](const testing::TestParamInfo<Pose>& i) {
                           std::string n = i.param.name;
                           std::replace(n.begin(), n.end(), '.', '_');
                           return n;
                         });

}  // namespace
}  // namespace persona

// Engine basics on a device: creation, errors, images, projection, determinism.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "device_test.h"
#include "test_avatars.h"

namespace persona::test {
namespace {

using EngineTest = DeviceTest;

bool is_background(const RenderedImage& img, std::uint32_t x, std::uint32_t y) {
  const std::uint8_t* p = &img.rgba8[4 * (std::size_t(y) * img.width + x)];
  const std::uint8_t* bg = &img.rgba8[0];  // the corner is background in every view below
  return p[0] == bg[0] && p[1] == bg[1] && p[2] == bg[2] && p[3] == bg[3];
}

std::size_t covered_pixels(const RenderedImage& img) {
  std::size_t n = 0;
  for (std::uint32_t y = 0; y < img.height; ++y)
    for (std::uint32_t x = 0; x < img.width; ++x) n += is_background(img, x, y) ? 0 : 1;
  return n;
}

float srgb_to_linear(std::uint8_t c) {
  const float v = float(c) / 255.0f;
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb255(float v) {
  return 255.0f * (v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f);
}

// Blend mixes in linear space with the material's alpha; mask discards below the cutoff and is
// opaque above it.
TEST_F(EngineTest, AlphaBlendAndMask) {
  auto render = [&](AlphaMode mode, float alpha) {
    auto asset = std::make_shared<AvatarAsset>(make_test_avatar({9, false, false}));
    asset->materials[0].alpha_mode = mode;
    asset->materials[0].base_color.a = alpha;
    asset->materials[0].alpha_cutoff = 0.5f;
    auto id = engine->add_avatar(asset);
    EXPECT_TRUE(id.ok());
    auto img = engine->render_offscreen(*id, {});
    EXPECT_TRUE(img.ok());
    return img.ok() ? *img : RenderedImage{};
  };
  const RenderedImage opaque = render(AlphaMode::opaque, 1.0f);
  const RenderedImage blend = render(AlphaMode::blend, 0.4f);
  const std::size_t centre = 4 * (128 * 256 + 128);
  for (int c = 0; c < 3; ++c) {
    const float expect = linear_to_srgb255(0.4f * srgb_to_linear(opaque.rgba8[centre + std::size_t(c)]) +
                                           0.6f * srgb_to_linear(opaque.rgba8[std::size_t(c)]));
    EXPECT_NEAR(float(blend.rgba8[centre + std::size_t(c)]), expect, 2.0f) << "channel " << c;
  }
  EXPECT_EQ(covered_pixels(render(AlphaMode::mask, 0.4f)), 0u);
  EXPECT_EQ(render(AlphaMode::mask, 0.6f).rgba8, opaque.rgba8);
}

// A normal map that tilts every normal towards +u (+X on the grid) turns the surface towards the
// key light, which sits to the camera's right: the centre gets brighter.
TEST_F(EngineTest, NormalMapTiltsShading) {
  auto render = [&](bool mapped) {
    auto asset = std::make_shared<AvatarAsset>(make_test_avatar({9, false, false}));
    if (mapped) {
      Image n;
      n.width = n.height = 1;
      n.rgba8 = {218, 128, 218, 255};  // about (0.7, 0, 0.7)
      asset->images.push_back(n);
      asset->materials[0].normal_texture.image = int(asset->images.size()) - 1;
    }
    auto id = engine->add_avatar(asset);
    EXPECT_TRUE(id.ok());
    auto img = engine->render_offscreen(*id, {});
    EXPECT_TRUE(img.ok());
    return img.ok() ? *img : RenderedImage{};
  };
  const RenderedImage flat = render(false), tilted = render(true);
  const std::size_t centre = 4 * (128 * 256 + 128);
  int flat_sum = 0, tilted_sum = 0;
  for (int c = 0; c < 3; ++c) {
    flat_sum += flat.rgba8[centre + std::size_t(c)];
    tilted_sum += tilted.rgba8[centre + std::size_t(c)];
  }
  EXPECT_GT(tilted_sum, flat_sum + 15) << "flat " << flat_sum << ", tilted " << tilted_sum;
}

TEST_F(EngineTest, OwnsItsDevice) {
  EXPECT_TRUE(engine->owns_device());
  EXPECT_FALSE(engine->device_name().empty());
}

TEST_F(EngineTest, UnknownAvatarAndBadInputAreErrors) {
  auto r = engine->render_offscreen(42, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(engine->pose(42), nullptr);
  EXPECT_FALSE(engine->add_avatar(nullptr).ok());
  auto id = engine->add_avatar(std::make_shared<AvatarAsset>(make_test_avatar()));
  ASSERT_TRUE(id.ok()) << id.error().describe();
  RenderView zero;
  zero.width = 0;
  EXPECT_FALSE(engine->render_offscreen(*id, zero).ok());
  AvatarPose bad = *engine->pose(*id);
  bad.weights[0].push_back(1.0f);
  auto s = engine->set_pose(*id, bad);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::invalid_argument);
  EXPECT_TRUE(engine->render_offscreen(*id, {}).ok());  // the old pose is kept
}

TEST_F(EngineTest, NamedDeviceThatDoesNotExistIsNotFound) {
  EngineConfig c;
  c.device_name = "no-such-gpu";
  auto e = Engine::create(c);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ErrorCode::not_found);
  EXPECT_NE(e.error().message.find("no-such-gpu"), std::string::npos);
}

// The test grid faces +Z. Made single-sided, it covers the middle of the image from the front and
// is culled from behind; double-sided, it shows from both sides. This pins the winding convention.
TEST_F(EngineTest, FrontFacesAreDrawnBackFacesCulledUnlessDoubleSided) {
  for (bool double_sided : {false, true}) {
    auto asset = std::make_shared<AvatarAsset>(make_test_avatar({9, false, false}));
    asset->materials[0].double_sided = double_sided;
    auto id = engine->add_avatar(asset);
    ASSERT_TRUE(id.ok()) << id.error().describe();
    RenderView front;
    auto img = engine->render_offscreen(*id, front);
    ASSERT_TRUE(img.ok()) << img.error().describe();
    EXPECT_FALSE(is_background(*img, 128, 128));
    EXPECT_GT(covered_pixels(*img), 256u * 256u / 4);
    RenderView back;
    back.yaw_deg = 180.0f;
    auto img2 = engine->render_offscreen(*id, back);
    ASSERT_TRUE(img2.ok());
    if (double_sided)
      EXPECT_EQ(covered_pixels(*img2), covered_pixels(*img));
    else
      EXPECT_EQ(covered_pixels(*img2), 0u);
  }
}

TEST_F(EngineTest, ProjectionMatchesPixels) {
  auto id = engine->add_avatar(std::make_shared<AvatarAsset>(make_test_avatar({9, false, false})));
  ASSERT_TRUE(id.ok());
  RenderView v;
  v.width = 200;
  v.height = 160;
  v.yaw_deg = 20.0f;
  v.pitch_deg = 10.0f;
  auto img = engine->render_offscreen(*id, v);
  ASSERT_TRUE(img.ok());
  // The grid's corners (±1, ±1, 0): a pixel just inside each projected corner is covered, one
  // just outside is not.
  for (glm::vec3 corner : {glm::vec3(-1, -1, 0), glm::vec3(1, -1, 0), glm::vec3(1, 1, 0), glm::vec3(-1, 1, 0)}) {
    const glm::vec3 p = img->project(corner);
    const glm::vec3 c = img->project(glm::vec3(0.0f));
    const glm::vec2 inward = glm::normalize(glm::vec2(c) - glm::vec2(p));
    const glm::vec2 in = glm::vec2(p) + 3.0f * inward, out = glm::vec2(p) - 3.0f * inward;
    EXPECT_FALSE(is_background(*img, std::uint32_t(in.x), std::uint32_t(in.y))) << corner.x << "," << corner.y;
    EXPECT_TRUE(is_background(*img, std::uint32_t(out.x), std::uint32_t(out.y))) << corner.x << "," << corner.y;
    EXPECT_GT(p.z, 0.0f);
    EXPECT_LT(p.z, 1.0f);
  }
  // Top of the grid (y = +1) is at the top of the image (small pixel y).
  EXPECT_LT(img->project({0, 1, 0}).y, img->project({0, -1, 0}).y);
}

TEST_F(EngineTest, FrameBoxIsWhatTheOrbitCameraFrames) {
  auto id = engine->add_avatar(std::make_shared<AvatarAsset>(make_test_avatar({9, false, false})));
  ASSERT_TRUE(id.ok());
  RenderView v;
  v.width = 200;
  v.height = 200;
  v.frame = Bounds{glm::vec3(0.0f, 0.0f, 0.0f), glm::vec3(0.5f, 0.5f, 0.0f)};  // the upper right quarter's inner half
  auto cam = engine->camera_for(*id, v);
  ASSERT_TRUE(cam.ok());
  RenderedImage img;
  img.width = v.width;
  img.height = v.height;
  img.view = cam->view;
  img.projection = cam->projection;
  // The box's centre is the image centre, its corners inside the image, filling most of it.
  const glm::vec3 c = img.project({0.25f, 0.25f, 0.0f});
  EXPECT_NEAR(c.x, 100.0f, 0.01f);
  EXPECT_NEAR(c.y, 100.0f, 0.01f);
  const glm::vec3 lo = img.project({0.0f, 0.0f, 0.0f}), hi = img.project({0.5f, 0.5f, 0.0f});
  EXPECT_GT(hi.x - lo.x, 100.0f);
  EXPECT_LT(hi.x - lo.x, 200.0f);
  EXPECT_GT(lo.y - hi.y, 100.0f);  // +y is up, pixel y down
  v.frame = Bounds{};
  EXPECT_EQ(engine->camera_for(*id, v).error().code, ErrorCode::invalid_argument);
}

TEST_F(EngineTest, RendersAreBitIdentical) {
  auto id = engine->add_avatar(std::make_shared<AvatarAsset>(make_benchmark_avatar(2000, 8)));
  ASSERT_TRUE(id.ok());
  for (int t = 0; t < 8; ++t) engine->pose(*id)->weights[0][std::size_t(t)] = 0.1f * float(t + 1);
  RenderView v;
  v.yaw_deg = 35.0f;
  auto a = engine->render_offscreen(*id, v);
  auto b = engine->render_offscreen(*id, v);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->rgba8 == b->rgba8);
  EXPECT_GT(covered_pixels(*a), 1000u);
}

TEST_F(EngineTest, WritesPng) {
  auto id = engine->add_avatar(std::make_shared<AvatarAsset>(make_test_avatar()));
  ASSERT_TRUE(id.ok());
  auto img = engine->render_offscreen(*id, {});
  ASSERT_TRUE(img.ok());
  const auto path = std::filesystem::path(PERSONA_TEST_OUTPUT_DIR) / "write_png_test.png";
  std::filesystem::create_directories(path.parent_path());
  ASSERT_TRUE(write_png(path.string(), *img).ok());
  int w = 0, h = 0, n = 0;
  stbi_uc* data = stbi_load(path.string().c_str(), &w, &h, &n, 4);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(std::vector<std::uint8_t>(data, data + w * h * 4), img->rgba8);
  stbi_image_free(data);
  EXPECT_FALSE(write_png("/nonexistent-dir/x.png", *img).ok());
}

TEST_F(EngineTest, ReportsGpuTimings) {
  auto id = engine->add_avatar(std::make_shared<AvatarAsset>(make_benchmark_avatar(2000, 8)));
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(engine->render_offscreen(*id, {}).ok());
  const FrameTimings t = engine->last_timings();
  // Negative means timestamps are unsupported; lavapipe supports them (it writes both compute
  // timestamps when its rasteriser runs, so the figure itself means little there).
  EXPECT_GE(t.compute_ms, 0.0);
  EXPECT_GT(t.raster_ms, 0.0);
  // 50 dispatches: 5 of this small avatar are 0.25-0.75 ms of work here, within a loaded machine's
  // scheduling noise (a CI run read 0: one dispatch's fastest submission no quicker than six's).
  auto ms = engine->measure_deform_ms(*id, 50);
  ASSERT_TRUE(ms.ok()) << ms.error().describe();
  std::printf("deformation pass: %.4f ms per dispatch\n", *ms);
  EXPECT_GT(*ms, 0.0);  // a dispatch takes time; its speed is bounded in speed_test.cpp
  EXPECT_FALSE(engine->measure_deform_ms(*id, 0).ok());
}

}  // namespace
}  // namespace persona::test

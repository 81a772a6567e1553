// persona_reference_head_sheet <reference_head.glb> <out.png> [phone_to_units.json]: renders the
// neutral head, each of the 52 ARKit shapes and each of the 46 units (through units_to_arkit) at
// weight 1 with the engine, and tiles them, labelled, into one PNG (docs/reference_head.png). Given a
// phone-to-units table, it renders each phone's column of M instead, each face with a close-up of its
// mouth below it (docs/visemes.png).
#include <cstdio>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "persona/core/blendshapes.h"
#include "persona/core/log.h"
#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "persona/tracker/phoneme_map.h"

#define STB_EASY_FONT_IMPLEMENTATION
#include <stb/stb_easy_font.h>

namespace {

constexpr int kTile = 144, kLabel = 14, kCols = 11, kCloseUp = 96;

// Draws `text` (stb_easy_font quads, scaled 1x) in dark grey at (x, y) of an RGBA image.
void label(persona::RenderedImage& img, int x, int y, const std::string& text) {
  static char buf[60000];
  int quads = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, buf, sizeof(buf));
  const float* v = reinterpret_cast<const float*>(buf);
  for (int q = 0; q < quads; ++q) {
    const float* p = v + q * 16;  // 4 vertices of (x, y, z, colour)
    int x0 = int(p[0]), y0 = int(p[1]), x1 = int(p[8]), y1 = int(p[9]);
    for (int yy = y0; yy < y1; ++yy)
      for (int xx = x0; xx < x1; ++xx) {
        int px = x + xx, py = y + yy;
        if (px < 0 || py < 0 || px >= int(img.width) || py >= int(img.height)) continue;
        std::uint8_t* o = &img.rgba8[(std::size_t(py) * img.width + std::size_t(px)) * 4];
        o[0] = o[1] = o[2] = 30;
      }
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace persona;
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: %s <reference_head.glb> <out.png> [phone_to_units.json]\n", argv[0]);
    return 2;
  }
  auto asset = load_gltf(argv[1]);
  if (!asset) {
    log::error("{}", asset.error().describe());
    return 1;
  }
  auto engine = Engine::create();
  if (!engine) {
    log::error("{}", engine.error().describe());
    return 1;
  }
  auto id = (*engine)->add_avatar(*asset);
  if (!id) {
    log::error("{}", id.error().describe());
    return 1;
  }
  ArkitBinding binding = bind_arkit(**asset);

  struct Tile {
    std::string name;
    std::array<float, kNumArkit> w{};
  };
  std::vector<Tile> tiles{{"neutral", {}}};
  if (argc == 4) {
    auto map = animation::load_phoneme_map(argv[3]);
    if (!map) {
      log::error("{}", map.error().describe());
      return 1;
    }
    for (std::size_t c = 0; c < kNumPhones; ++c) {
      std::array<float, kNumUnits> b{};
      for (std::size_t u = 0; u < kNumUnits; ++u) b[u] = static_cast<float>(map->at(c, static_cast<Unit>(u)));
      tiles.push_back({std::string(kPhoneNames[c]), units_to_arkit(b, static_cast<float>(map->tongue(c)))});
    }
  } else {
    for (std::size_t a = 0; a < kNumArkit; ++a) {
      Tile t{std::string(arkit_names()[a]), {}};
      t.w[a] = 1.0f;
      tiles.push_back(t);
    }
    for (std::size_t u = 0; u < kNumUnits; ++u) {
      std::array<float, kNumUnits> b{};
      b[u] = 1.0f;
      tiles.push_back({"unit " + std::string(unit_names()[u]), units_to_arkit(b)});
    }
  }

  // A face-framing camera (the orbit camera frames the whole head and neck).
  Camera cam;
  cam.view = glm::lookAtRH(glm::vec3(0.0f, -0.02f, 0.48f), glm::vec3(0.0f, -0.025f, 0.0f), glm::vec3(0, 1, 0));
  cam.projection = glm::perspectiveRH_ZO(glm::radians(26.0f), 1.0f, 0.05f, 2.0f);
  cam.projection[1][1] *= -1.0f;

  // The mouth close-up (phones only): the lips, teeth and tongue from the front, slightly from below
  // as a listener's eyes see them.
  Camera mouth_cam;
  mouth_cam.view = glm::lookAtRH(glm::vec3(0.0f, -0.07f, 0.40f), glm::vec3(0.0f, -0.06f, 0.0f), glm::vec3(0, 1, 0));
  mouth_cam.projection = glm::perspectiveRH_ZO(glm::radians(8.5f), float(kTile) / float(kCloseUp), 0.05f, 2.0f);
  mouth_cam.projection[1][1] *= -1.0f;
  const bool close_ups = argc == 4;
  const int tile_h = kLabel + kTile + (close_ups ? kCloseUp : 0);

  const int rows = int((tiles.size() + kCols - 1) / kCols);
  RenderedImage sheet;
  sheet.width = std::uint32_t(kCols * kTile);
  sheet.height = std::uint32_t(rows * tile_h);
  sheet.rgba8.assign(std::size_t(sheet.width) * sheet.height * 4, 235);
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    AvatarPose pose = AvatarPose::rest(**asset);
    apply_arkit_weights(binding, tiles[t].w, pose);
    if (auto s = (*engine)->set_pose(*id, pose); !s) {
      log::error("{}", s.error().describe());
      return 1;
    }
    const int ox = int(t % kCols) * kTile, oy = int(t / kCols) * tile_h;
    auto paste = [&](const Camera& camera, int w, int h, int y0) -> bool {
      RenderView view;
      view.width = std::uint32_t(w);
      view.height = std::uint32_t(h);
      view.camera = camera;
      view.clear_color = {0.45f, 0.5f, 0.55f, 1.0f};
      auto img = (*engine)->render_offscreen(*id, view);
      if (!img) {
        log::error("{}", img.error().describe());
        return false;
      }
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int c = 0; c < 4; ++c)
            sheet.rgba8[(std::size_t(oy + y0 + y) * sheet.width + std::size_t(ox + x)) * 4 + std::size_t(c)] =
                img->rgba8[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 4 + std::size_t(c)];
      return true;
    };
    if (!paste(cam, kTile, kTile, kLabel)) return 1;
    if (close_ups && !paste(mouth_cam, kTile, kCloseUp, kLabel + kTile)) return 1;
    label(sheet, ox + 3, oy + 3, tiles[t].name);
  }
  if (auto w = write_png(argv[2], sheet); !w) {
    log::error("{}", w.error().describe());
    return 1;
  }
  log::info("contact sheet: {} tiles -> {}", tiles.size(), argv[2]);
  return 0;
}

// persona_reference_head_gen <out.glb> <out_face_model.bin>: generates the reference head and its
// face model, deterministically, from code.
#include <cstdio>
#include <string>

#include "head.h"
#include "persona/assets/face_model.h"
#include "persona/core/log.h"

int main(int argc, char** argv) {
  using namespace persona;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <reference_head.glb> <face_model.bin>\n", argv[0]);
    return 2;
  }
  head::Head h = head::build_geometry();
  head::annotate_landmarks(h);
  head::paint_texture(h);
  head::build_shapes(h);
  std::string err;
  if (!head::write_glb(h, argv[1], err)) {
    log::error("{}", err);
    return 1;
  }
  FaceModel fm = head::make_face_model(h);
  auto saved = save_face_model(fm, argv[2]);
  if (!saved) {
    log::error("{}", saved.error().describe());
    return 1;
  }
  std::size_t verts = 0;
  for (const auto& p : h.parts) verts += p.pos.size();
  log::info("reference head: {} vertices, {} targets; face model: {} identity modes, {} units", verts, kNumArkit,
            fm.identity.cols(), fm.units.cols());
  return 0;
}

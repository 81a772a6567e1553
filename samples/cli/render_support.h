#pragma once
// Shared by `persona render` and `persona demo`: load an avatar, pose it by target names, render
// it offscreen and write a PNG.
#include <map>
#include <string>

#include "persona/engine/engine.h"

namespace persona::cli {

// The avatar rendered when none is given: the reference head the build generates.
std::string default_avatar_path();

struct RenderRequest {
  std::string avatar;                    // .gltf / .glb
  std::map<std::string, float> weights;  // target name -> weight
  RenderView view;
  std::string out;                       // .png
  std::string landmarks_out;             // .json: the 68 projected landmarks (annotated avatars only)
};

// Returns a cli::ExitCode (command.h) and logs what went wrong.
int render_to_png(const RenderRequest& request);

}  // namespace persona::cli

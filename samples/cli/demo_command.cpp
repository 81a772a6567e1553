// persona demo: the main job on the bundled default. For now: one render of the default avatar.
#include <filesystem>

#include "command.h"
#include "persona/core/log.h"
#include "render_support.h"

namespace persona::cli {
namespace {

int run_demo(const std::string& out_dir) {
  RenderRequest r;
  r.avatar = default_avatar_path();
  r.out = (std::filesystem::path(out_dir) / "demo.png").string();
  r.view.width = r.view.height = 512;
  r.view.yaw_deg = 30.0f;
  r.view.pitch_deg = 20.0f;
  // AnimatedMorphCube has no extras.targetNames, so its targets are "target0" and "target1".
  r.weights = {{"target0", 0.3f}, {"target1", 0.6f}};
  const int rc = render_to_png(r);
  if (rc == kOk) std::printf("demo: wrote %s\n", std::filesystem::absolute(r.out).string().c_str());
  return rc;
}

}  // namespace

PERSONA_COMMAND("demo", "Run the demo on the bundled default and write its outputs to out/",
                [](CLI::App& sub) -> std::function<int()> {
                  auto out = std::make_shared<std::string>("out");
                  sub.add_option("--out-dir", *out, "where the outputs go")->capture_default_str();
                  return [out] { return run_demo(*out); };
                });

}  // namespace persona::cli

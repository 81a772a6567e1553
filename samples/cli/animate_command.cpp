// persona animate: timed phones -> per-frame FACS unit coefficients and ARKit weights (JSON or CSV).
// The phones come from a saved alignment (`persona align --out`), so no recogniser is needed here.
#include <cmath>
#include <string>

#include "command.h"
#include "persona/core/log.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/animation_io.h"
#include "persona/tracker/phoneme_map.h"

namespace persona::cli {
namespace {

struct AnimateOptions {
  std::string alignment;
  std::string out;
  std::string phoneme_map = std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json";
  double fps = 30.0;
  double duration = -1.0;
  double w_phoneme = 15.0;
  double w_smooth = 10.0;
};

int run_animate(const AnimateOptions& o) {
  auto map = animation::load_phoneme_map(o.phoneme_map);
  if (!map) {
    log::error("{}", map.error().describe());
    return exit_code_for(map.error());
  }
  auto alignment = animation::read_alignment_json(o.alignment);
  if (!alignment) {
    log::error("{}", alignment.error().describe());
    return exit_code_for(alignment.error());
  }
  animation::AnimationConfig cfg;
  cfg.fps = o.fps;
  cfg.w_phoneme = o.w_phoneme;
  cfg.w_smooth = o.w_smooth;
  auto frames = animation::animate(alignment.value(), map.value(), cfg, o.duration);
  if (!frames) {
    log::error("{}", frames.error().describe());
    return exit_code_for(frames.error());
  }
  if (auto w = animation::write_frames(o.out, frames.value(), o.fps); !w) {
    log::error("{}", w.error().describe());
    return exit_code_for(w.error());
  }
  log::info("animate: {} phones -> {} frames at {} fps -> {}", alignment->phones.size(), frames->size(), o.fps, o.out);
  return kOk;
}

}  // namespace

PERSONA_COMMAND(
    "animate", "Per-frame blendshape coefficients (46 FACS units + 52 ARKit) from timed phones",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<AnimateOptions>();
      sub.add_option("--alignment", o->alignment, "alignment JSON written by `persona align`")
          ->required();
      sub.add_option("--out", o->out, "output file, .json or .csv")->required();
      sub.add_option("--fps", o->fps, "output frame rate")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
      sub.add_option("--duration", o->duration, "seconds to cover (default: the alignment's end)");
      sub.add_option("--phoneme-map", o->phoneme_map, "phone-to-units table (JSON)")->capture_default_str();
      sub.add_option("--w-phoneme", o->w_phoneme, "weight of the phoneme term")->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--w-smooth", o->w_smooth, "weight of the smoothness term")->check(CLI::NonNegativeNumber)->capture_default_str();
      return [o] { return run_animate(*o); };
    });

}  // namespace persona::cli

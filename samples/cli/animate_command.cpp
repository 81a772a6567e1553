// persona animate: speech (or a saved alignment) -> per-frame FACS unit coefficients and ARKit weights,
// as JSON or CSV. With --audio the phones come from the speech stage (known script with --text or
// --text-file, else recognition); with --alignment from a file `persona align` wrote.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "command.h"
#include "speech_support.h"
#include "persona/core/log.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/animation_io.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/speech.h"

namespace persona::cli {
namespace {

struct AnimateOptions {
  std::string audio;
  std::string text;
  std::string text_file;
  std::string mode;
  std::string alignment;
  std::string speaker;
  std::string out;
  std::string phoneme_map = std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json";
  double fps = 30.0;
  double duration = -1.0;
  double w_phoneme = 15.0;
  double w_smooth = 10.0;
};

// Phones from the audio through the speech stage; the duration is the audio's.
Result<Alignment> align_audio(const AnimateOptions& o, double& duration) {
  return align_speech(SpeechRequest{o.audio, o.text, o.text_file, o.mode, o.speaker}, "animate", duration);
}

int run_animate(const AnimateOptions& o) {
  if (o.audio.empty() == o.alignment.empty()) {
    log::error("animate: give exactly one of --audio and --alignment");
    return kUsage;
  }
  auto map = animation::load_phoneme_map(o.phoneme_map);
  if (!map) return fail_with(map.error());
  double duration = o.duration;
  double audio_duration = -1.0;
  auto alignment = o.audio.empty() ? animation::read_alignment_json(o.alignment) : align_audio(o, audio_duration);
  if (!alignment) return fail_with(alignment.error());
  if (duration < 0) duration = audio_duration;
  animation::AnimationConfig cfg;
  cfg.fps = o.fps;
  cfg.w_phoneme = o.w_phoneme;
  cfg.w_smooth = o.w_smooth;
  auto frames = animation::animate(alignment.value(), map.value(), cfg, duration);
  if (!frames) return fail_with(frames.error());
  if (auto w = animation::write_frames(o.out, frames.value(), o.fps); !w) return fail_with(w.error());
  log::info("animate: {} phones -> {} frames at {} fps -> {}", alignment->phones.size(), frames->size(), o.fps, o.out);
  return kOk;
}

}  // namespace

PERSONA_COMMAND(
    "animate", "Per-frame blendshape coefficients (46 FACS units + 52 ARKit) from speech or timed phones",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<AnimateOptions>();
      auto* audio = sub.add_option("--audio", o->audio, "speech audio (WAV, FLAC, Ogg, ...)");
      auto* text = sub.add_option("--text", o->text, "the script spoken in the audio");
      auto* text_file = sub.add_option("--text-file", o->text_file, "... read from a file");
      text->excludes(text_file);
      text->needs(audio);
      text_file->needs(audio);
      sub.add_option("--mode", o->mode, "transcript (default with a script), recognize (default without), phones")
          ->check(CLI::IsMember({"transcript", "recognize", "phones"}))
          ->needs(audio);
      sub.add_option("--alignment", o->alignment, "alignment JSON written by `persona align`, instead of --audio")
          ->excludes(audio);
      sub.add_option("--speaker", o->speaker, "speaker profile from `persona speaker` (adapts recognition)")->needs(audio);
      sub.add_option("--out", o->out, "output file, .json or .csv")->required();
      sub.add_option("--fps", o->fps, "output frame rate")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
      sub.add_option("--duration", o->duration, "seconds to cover (default: the audio's length, or the alignment's end)");
      sub.add_option("--phoneme-map", o->phoneme_map, "phone-to-units table (JSON)")->capture_default_str();
      sub.add_option("--w-phoneme", o->w_phoneme, "weight of the phoneme term")->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--w-smooth", o->w_smooth, "weight of the smoothness term")->check(CLI::NonNegativeNumber)->capture_default_str();
      return [o] { return run_animate(*o); };
    });

}  // namespace persona::cli

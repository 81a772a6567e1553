// persona animate: speech (or a saved alignment) -> per-frame FACS unit coefficients and ARKit weights,
// as JSON, CSV, ARKit CSV (Live Link Face's columns) or a glTF animation of the avatar (--format, else
// --out's extension; frames_output.h). With --audio the phones come from the speech stage (known script with --text or
// --text-file, else recognition); with --alignment from a file `persona align` wrote.
#include <cmath>
#include <optional>
#include <fstream>
#include <sstream>
#include <string>

#include "command.h"
#include "frames_output.h"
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
  std::optional<std::string> text;  // given even empty
  std::string text_file;
  std::string mode;
  std::string alignment;
  std::string speaker;
  std::string out;
  std::string format;  // empty: by --out's extension
  std::string avatar;  // for --format gltf; empty: the reference head
  std::string phoneme_map = std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json";
  double fps = 30.0;
  double duration = -1.0;
  double w_phoneme = 15.0;
  double w_smooth = 10.0;
  double closure_weight = animation::AnimationConfig{}.closure_weight;
  bool no_voice_energy = false;
};

int run_animate(const AnimateOptions& o) {
  if (o.audio.empty() == o.alignment.empty()) {
    log::error("animate: give exactly one of --audio and --alignment");
    return kUsage;
  }
  auto output = choose_output(o.format, o.out, o.avatar);
  if (!output) return fail_with(output.error());
  auto map = animation::load_phoneme_map(o.phoneme_map);
  if (!map) return fail_with(map.error());
  // Phones from the audio through the speech stage, or from a saved alignment (no audio: no voice energy).
  std::optional<AudioClip> clip;
  if (!o.audio.empty()) {
    auto loaded = load_audio(o.audio);
    if (!loaded) return fail_with(loaded.error());
    clip = std::move(*loaded);
  }
  auto alignment = clip ? align_speech(SpeechRequest{o.audio, o.text, o.text_file, o.mode, o.speaker}, *clip, "animate")
                        : animation::read_alignment_json(o.alignment);
  if (!alignment) return fail_with(alignment.error());
  animation::AnimationConfig cfg;
  cfg.fps = o.fps;
  cfg.w_phoneme = o.w_phoneme;
  cfg.w_smooth = o.w_smooth;
  cfg.closure_weight = o.closure_weight;
  cfg.voice_energy = !o.no_voice_energy;
  auto frames = clip ? animation::animate_speech(*alignment, *map, cfg, clip->samples, clip->sample_rate, o.duration)
                     : animation::animate(*alignment, *map, cfg, o.duration);
  if (!frames) return fail_with(frames.error());
  if (auto w = write_face_frames(output->format, o.out, frames.value(), o.fps, output->avatar); !w) return fail_with(w.error());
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
      sub.add_option("--out", o->out, "output file: .json, .csv or .glb (the format by its extension unless --format)")
          ->required();
      sub.add_option("--format", o->format,
                     "json, csv, arkit-csv (Live Link Face's columns) or gltf (the avatar animated, .glb)")
          ->check(CLI::IsMember(kOutputFormatNames));
      sub.add_option("--avatar", o->avatar, "glTF avatar with ARKit-named targets for gltf; default: the reference head");
      sub.add_option("--fps", o->fps, "output frame rate")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
      sub.add_option("--duration", o->duration, "seconds to cover (default: the audio's length, or the alignment's end)");
      sub.add_option("--phoneme-map", o->phoneme_map, "phone-to-units table (JSON)")->capture_default_str();
      sub.add_option("--w-phoneme", o->w_phoneme, "weight of the phoneme term")->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--w-smooth", o->w_smooth, "weight of the smoothness term")->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--closure-weight", o->closure_weight,
                     "how many times the phoneme term weighs on lips and jaw while P B M F V hold them (1: no more)")
          ->check(CLI::Range(1.0, 1e6))
          ->capture_default_str();
      sub.add_flag("--no-voice-energy", o->no_voice_energy,
                   "every phone of a kind opens the same, however loud or high it is said (default: the voice's "
                   "loudness and pitch scale each syllable's jaw and lips)")
          ->needs(audio);
      return [o] { return run_animate(*o); };
    });

}  // namespace persona::cli

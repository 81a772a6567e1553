// persona demo: the main job on the bundled default, end to end through the audio path.
//   flite speaks the bundled line (assets/demo/line.txt) -> align it to its script -> animate the
//   46 units -> retarget to the reference head's ARKit targets -> render every frame on the GPU ->
//   ffmpeg muxes frames and speech into out/demo.mp4.
#include <sndfile.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "command.h"
#include "persona/core/log.h"
#include "persona/engine/engine.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/animation_io.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/synth.h"
#include "video_writer.h"

namespace persona::cli {
namespace {

namespace fs = std::filesystem;

struct DemoOptions {
  std::string out_dir = "out";
  std::string text_file = std::string(PERSONA_ASSETS_DIR) + "/demo/line.txt";
  std::string avatar = std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb";
  std::string phoneme_map = std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json";
  std::string voice = "slt";
  double fps = 30.0;
  std::string size = "640x480";
};

Result<std::string> read_text(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return Error{ErrorCode::not_found, "cannot read the demo line", p.string()};
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (text.empty()) return Error{ErrorCode::invalid_data, "the demo line is empty", p.string()};
  return text;
}

Result<void> write_wav(const fs::path& p, const std::vector<float>& samples, int rate) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(p.c_str(), SFM_WRITE, &info);
  if (!f) return Error{ErrorCode::io, sf_strerror(nullptr), p.string()};
  const auto n = static_cast<sf_count_t>(samples.size());
  const bool ok = sf_writef_float(f, samples.data(), n) == n;
  sf_close(f);
  if (!ok) return Error{ErrorCode::io, "short write", p.string()};
  return {};
}

Result<void> write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  if (!out) return Error{ErrorCode::io, "cannot write", p.string()};
  return {};
}

int run_demo(const DemoOptions& o) {
  unsigned width = 0, height = 0;
  if (std::sscanf(o.size.c_str(), "%ux%u", &width, &height) != 2 || width == 0 || height == 0) {
    log::error("--size must be WxH, got '{}'", o.size);
    return kUsage;
  }
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);

  // 1. Speech with its script.
  auto text = read_text(o.text_file);
  if (!text) return log::error("{}", text.error().describe()), exit_code_for(text.error());
  log::info("demo: speaking \"{}\" (flite voice {})", *text, o.voice);
  auto speech = synth::synthesize(*text, o.voice, kSpeechRate);
  if (!speech) return log::error("{}", speech.error().describe()), exit_code_for(speech.error());
  const fs::path wav = out / "demo.wav";
  if (auto w = write_wav(wav, speech->samples, speech->sample_rate); !w) return log::error("{}", w.error().describe()), kFailed;

  // 2. Align the script to the audio (known-transcript mode).
  auto clip = load_audio(wav);
  if (!clip) return log::error("{}", clip.error().describe()), exit_code_for(clip.error());
  auto engine_speech = SpeechEngine::create();
  if (!engine_speech) return log::error("{}", engine_speech.error().describe()), exit_code_for(engine_speech.error());
  AlignReport report;
  auto alignment = engine_speech->align_transcript(*clip, *text, &report);
  if (!alignment) return log::error("{}", alignment.error().describe()), exit_code_for(alignment.error());
  log::info("demo: aligned {} words, {} phones ({})", alignment->words.size(), alignment->phones.size(), report.route);
  if (auto w = write_file(out / "demo_alignment.json", animation::alignment_to_json(*alignment).dump(1) + "\n"); !w)
    return log::error("{}", w.error().describe()), kFailed;

  // 3. Phones -> unit coefficients per frame.
  auto map = animation::load_phoneme_map(o.phoneme_map);
  if (!map) return log::error("{}", map.error().describe()), exit_code_for(map.error());
  animation::AnimationConfig config;
  config.fps = o.fps;
  auto frames = animation::animate(*alignment, *map, config, clip->duration());
  if (!frames) return log::error("{}", frames.error().describe()), exit_code_for(frames.error());
  if (auto w = animation::write_frames((out / "demo_frames.json").string(), *frames, o.fps); !w)
    return log::error("{}", w.error().describe()), kFailed;

  // 4. Render every frame of the avatar and mux with the speech.
  auto asset = load_gltf(o.avatar);
  if (!asset) {
    log::error("{}", asset.error().describe());
    if (!fs::exists(o.avatar)) log::error("the reference head is generated by the build: run scripts/setup.sh");
    return exit_code_for(asset.error());
  }
  auto engine = Engine::create();
  if (!engine) return log::error("{}", engine.error().describe()), exit_code_for(engine.error());
  auto id = (*engine)->add_avatar(*asset);
  if (!id) return log::error("{}", id.error().describe()), exit_code_for(id.error());
  const ArkitBinding binding = bind_arkit(**asset);
  const fs::path mp4 = out / "demo.mp4";
  auto video = VideoWriter::open(mp4, width, height, o.fps, wav);
  if (!video) return log::error("{}", video.error().describe()), exit_code_for(video.error());

  RenderView view;
  view.width = width;
  view.height = height;
  // The still: the frame where the mouth is widest open.
  const auto widest = std::max_element(frames->begin(), frames->end(), [](const FaceState& a, const FaceState& b) {
    return a.unit(Unit::jawOpen) < b.unit(Unit::jawOpen);
  });
  Progress progress("demo: rendering frames", frames->size(), 2.0);
  for (std::size_t i = 0; i < frames->size(); ++i) {
    const FaceState& state = (*frames)[i];
    const auto arkit = state.arkit();
    apply_arkit_weights(binding, arkit, *(*engine)->pose(*id));
    auto image = (*engine)->render_offscreen(*id, view);
    if (!image) return log::error("frame {}: {}", i, image.error().describe()), kFailed;
    if (auto w = video->write(image->rgba8); !w) return log::error("{}", w.error().describe()), kFailed;
    if (&state == &*widest) {
      if (auto w = write_png((out / "demo.png").string(), *image); !w) return log::error("{}", w.error().describe()), kFailed;
    }
    progress.step(i + 1);
  }
  if (auto c = video->close(); !c) return log::error("{}", c.error().describe()), kFailed;
  std::printf("demo: wrote %s (video with speech), %s (widest-open frame), %s, %s, %s\n",
              fs::absolute(mp4).c_str(), fs::absolute(out / "demo.png").c_str(), fs::absolute(wav).c_str(),
              fs::absolute(out / "demo_alignment.json").c_str(), fs::absolute(out / "demo_frames.json").c_str());
  return kOk;
}

}  // namespace

PERSONA_COMMAND("demo",
                "The main job on the bundled default: flite speaks the bundled line, persona aligns it to its "
                "script, animates the reference head and renders it with the speech to out/demo.mp4",
                [](CLI::App& sub) -> std::function<int()> {
                  auto o = std::make_shared<DemoOptions>();
                  sub.add_option("--out-dir", o->out_dir, "where the outputs go")->capture_default_str();
                  sub.add_option("--text-file", o->text_file, "the line to speak")->capture_default_str();
                  sub.add_option("--avatar", o->avatar, "glTF avatar with ARKit-named targets")->capture_default_str();
                  sub.add_option("--voice", o->voice, "flite voice: kal, slt or rms")->capture_default_str();
                  sub.add_option("--fps", o->fps, "video frame rate")->capture_default_str();
                  sub.add_option("--size", o->size, "video size WxH (even)")->capture_default_str();
                  sub.add_option("--phoneme-map", o->phoneme_map, "phone-to-units table")->capture_default_str();
                  return [o] { return run_demo(*o); };
                });

}  // namespace persona::cli

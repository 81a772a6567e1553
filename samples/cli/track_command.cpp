// persona track: a face video (and its speech) -> head pose, 46 unit coefficients, ARKit weights, landmarks
// and confidence per frame (face::Tracker), written as JSON or CSV (track_output.h), or as ARKit CSV or a
// glTF animation of the avatar (--format, else --out's extension; frames_output.h), and optionally as a
// video of the input beside the avatar (track_render.h). The speech is --audio, else the video's own
// audio track. Joint mode (the default with speech) adds the phoneme term M p^t at each frame's time;
// frames past the end of the audio are solved from the video alone, and audio past the last frame is
// not used. Audio mode uses the speech alone (no landmarks, the pose held). Pose and coefficients start
// at the first frame with a face and are held through frames without one.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <optional>
#include <vector>

#include "command.h"
#include "render_support.h"
#include "speech_support.h"
#include "track_output.h"
#include "track_render.h"
#include "persona/assets/face_model.h"
#include "persona/core/log.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/tracker.h"
#include "persona/tracker/video.h"

namespace persona::cli {
namespace {

struct TrackOptions {
  std::string video;
  int camera = -1;             // a camera index instead of a video
  std::size_t max_frames = 0;  // 0: to the end of the source
  std::string out;
  std::string format;  // empty: by --out's extension
  std::string render_out;
  std::string avatar;
  double fps = 25.0;  // for a folder of images
  std::string mode;   // joint (default with speech), video (default without), audio
  SpeechRequest speech;
  std::string phoneme_map = std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json";
  double w_phoneme = 15.0;
  double w_smooth = 10.0;
  double w_sparsity = face::FrameSolverConfig{}.sparsity_weight;
  bool no_voice_energy = false;
  double landmark_error = face::kDlibLandmarkError;
  std::string face_model = std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin";
  double fov_deg = face::PinholeCamera::kDefaultHorizontalFovDeg;
  std::vector<double> neutral_at;  // seconds of the frames to fit the face on (empty: the first face)
};

// A WAV file of the speech for ffmpeg to mux, removed when done.
class TemporaryWav {
 public:
  static Result<TemporaryWav> write(const AudioClip& clip) {
    static std::atomic<int> count{0};
    TemporaryWav wav;
    wav.path_ = std::filesystem::temp_directory_path() /
                ("persona_track_" + std::to_string(::getpid()) + "_" + std::to_string(count++) + ".wav");
    if (auto saved = save_wav(wav.path_, clip.samples, clip.sample_rate); !saved) return saved.error();
    return wav;
  }
  TemporaryWav(TemporaryWav&& o) noexcept : path_(std::move(o.path_)) { o.path_.clear(); }
  TemporaryWav(const TemporaryWav&) = delete;
  TemporaryWav& operator=(const TemporaryWav&) = delete;
  TemporaryWav& operator=(TemporaryWav&&) = delete;
  ~TemporaryWav() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  TemporaryWav() = default;
  std::filesystem::path path_;
};

// The speech: --audio, else the video's own track (a folder of images has none). Nothing when there is
// no speech and none is needed; an error when the mode asked for needs it.
Result<std::optional<AudioClip>> load_speech(const TrackOptions& o, bool from_folder) {
  // A folder of images or a camera: no sound of its own.
  if (!o.speech.audio.empty()) {
    auto clip = load_audio(o.speech.audio);
    if (!clip) return clip.error();
    return std::optional<AudioClip>(std::move(*clip));
  }
  const bool needed = o.mode == "joint" || o.mode == "audio";
  if (from_folder) {
    if (needed) return Error{ErrorCode::invalid_argument, "--mode " + o.mode + " needs --audio (images and cameras have no sound here)", "track"};
    return std::optional<AudioClip>();
  }
  if (o.mode == "video" && o.render_out.empty()) return std::optional<AudioClip>();  // not used
  auto own = load_video_audio(o.video);
  if (own) return std::optional<AudioClip>(std::move(*own));
  if (own.error().code == ErrorCode::not_found) {
    if (needed) return Error{ErrorCode::invalid_argument, "--mode " + o.mode + " needs speech: the video has no audio track; give --audio", o.video};
    log::info("track: {} has no audio track: video mode{}", o.video,
              o.speech.text || !o.speech.text_file.empty() ? " (the script is not used)" : "");
    return std::optional<AudioClip>();
  }
  if (o.mode == "video") {
    log::warn("track: the video's audio track is not used ({}); --render-out is silent", own.error().describe());
    return std::optional<AudioClip>();
  }
  return own.error();
}

// The frames of the video (or folder) nearest to `times`, read from a source of their own.
Result<std::vector<VideoFrame>> frames_at(const TrackOptions& o, bool from_folder, std::vector<double> times) {
  auto source = from_folder ? open_image_sequence(o.video, o.fps) : open_video_file(o.video);
  if (!source) return source.error();
  std::sort(times.begin(), times.end());
  std::vector<VideoFrame> out;
  std::optional<VideoFrame> previous;
  std::size_t next_time = 0;
  while (next_time < times.size()) {
    auto next = (*source)->next();
    if (!next) return next.error();
    if (!next->has_value()) break;
    VideoFrame& frame = **next;
    // The first frame at or past the time, or the one before it if that is nearer.
    while (next_time < times.size() && frame.time_s >= times[next_time]) {
      const bool before_is_nearer = previous && times[next_time] - previous->time_s < frame.time_s - times[next_time];
      out.push_back(before_is_nearer ? *previous : frame);
      ++next_time;
    }
    previous = std::move(frame);
  }
  if (next_time < times.size())
    return Error{ErrorCode::invalid_argument,
                 "--neutral-at " + std::to_string(times[next_time]) + " s is past the video's end", o.video};
  return out;
}

int run_track(const TrackOptions& o) {
  auto output = choose_output(o.format, o.out, o.avatar);
  if (!output) return fail_with(output.error());
  std::error_code ec;
  const bool from_camera = o.camera >= 0;
  const bool from_folder = !from_camera && std::filesystem::is_directory(o.video, ec);
  auto source = from_camera   ? open_camera(o.camera)
                : from_folder ? open_image_sequence(o.video, o.fps)
                              : open_video_file(o.video);
  if (!source) return fail_with(source.error());
  const double fps = (*source)->fps() > 0.0 ? (*source)->fps() : o.fps;

  auto speech = load_speech(o, from_folder || from_camera);
  if (!speech) return fail_with(speech.error());
  const std::optional<AudioClip>& audio = *speech;
  const std::string mode = o.mode.empty() ? (audio ? "joint" : "video") : o.mode;

  // The phoneme term's target at any time, from the speech's timed phones.
  std::optional<face::PhonemeTargets> targets;
  if (mode != "video") {
    auto alignment = align_speech(o.speech, *audio, "track");
    if (!alignment) return fail_with(alignment.error());
    auto map = animation::load_phoneme_map(o.phoneme_map);
    if (!map) return fail_with(map.error());
    std::vector<animation::ArticulationScale> scales;  // the voice's energy per phone (voice_energy.h)
    if (!o.no_voice_energy) {
      auto energy = animation::measure_voice_energy(audio->samples, audio->sample_rate, *alignment);
      if (!energy) return fail_with(energy.error());
      scales = std::move(energy->phones);
    }
    auto t = face::PhonemeTargets::create(*alignment, *map, audio->duration(), scales);
    if (!t) return fail_with(t.error());
    targets.emplace(std::move(*t));
  }
  auto model = load_face_model(o.face_model);
  if (!model) return fail_with(model.error());
  std::unique_ptr<LandmarkDetector> detector;
  if (mode != "audio") {
    auto d = make_dlib_landmark_detector();
    if (!d) return fail_with(d.error());
    detector = std::move(*d);
  }
  face::TrackerConfig config;
  config.solver.phoneme_weight = o.w_phoneme;
  config.solver.smooth_weight = o.w_smooth;
  config.solver.sparsity_weight = o.w_sparsity;
  config.set_landmark_error(o.landmark_error);
  config.horizontal_fov_deg = o.fov_deg;
  auto tracker = face::Tracker::create(*model, std::move(detector), (*source)->width(), (*source)->height(), config);
  if (!tracker) return fail_with(tracker.error());
  if (!o.neutral_at.empty()) {
    if (mode == "audio") return fail_with(Error{ErrorCode::invalid_argument, "--neutral-at needs landmarks (not --mode audio)", "track"});
    auto neutral = frames_at(o, from_folder, o.neutral_at);
    if (!neutral) return fail_with(neutral.error());
    if (auto fitted = tracker->fit_neutral(*neutral); !fitted) return fail_with(fitted.error());
  }

  std::optional<TemporaryWav> wav;
  std::optional<TrackRenderer> renderer;
  if (!o.render_out.empty()) {
    if (audio) {
      auto w = TemporaryWav::write(*audio);
      if (!w) return fail_with(w.error());
      wav.emplace(std::move(*w));
    }
    auto r = TrackRenderer::open(o.render_out, output->avatar,
                                 (*source)->width(), (*source)->height(), fps, wav ? wav->path() : std::filesystem::path());
    if (!r) return fail_with(r.error());
    renderer.emplace(std::move(*r));
  }

  std::vector<TrackRecord> records;
  std::vector<FaceState> faces;  // for the face-state exports: the rest face (no pose) before the first face
  int with_face = 0;
  double last_time = 0.0;
  bool told_audio_ended = false;
  Progress progress(renderer ? "track: frames tracked and rendered" : "track: frames tracked", (*source)->frame_count(), 2.0);
  while (o.max_frames == 0 || records.size() < o.max_frames) {
    auto next = (*source)->next();
    if (!next) return fail_with(next.error());
    if (!next->has_value()) break;
    const VideoFrame& frame = **next;
    const std::optional<face::PhonemeTarget> target = targets ? targets->at(frame.time_s) : std::nullopt;
    if (targets && !target && !told_audio_ended) {
      told_audio_ended = true;
      log::info("track: the audio ends at {:.3f} s: the frames from {:.3f} s on are tracked {}", audio->duration(),
                frame.time_s, mode == "audio" ? "as held (no speech, no video)" : "from the video alone");
    }
    auto tracked = tracker->track(frame, target ? &*target : nullptr);
    if (!tracked) return fail_with(tracked.error());
    if (tracked->landmarks.has_face()) ++with_face;
    records.push_back(track_record(*tracked));
    FaceState face = tracked->face.value_or(FaceState{});
    face.time_s = frame.time_s;
    face.frame = faces.size();
    faces.push_back(face);
    if (renderer)
      if (auto added = renderer->add(frame, *tracked); !added) return fail_with(added.error());
    last_time = frame.time_s;
    progress.step(records.size());
  }
  if (audio && mode != "video" && audio->duration() > last_time + 1.0 / fps)
    log::info("track: the audio runs {:.3f} s past the last frame ({:.3f} s); that part is not used",
              audio->duration() - last_time - 1.0 / fps, last_time);
  if (mode != "audio" && with_face == 0)
    return fail_with(Error{ErrorCode::invalid_data,
                           "no face in any of the " + std::to_string(records.size()) +
                               " frames (video and joint modes need one); nothing written",
                           from_camera ? "camera " + std::to_string(o.camera) : o.video});
  if (renderer)
    if (auto closed = renderer->close(); !closed) return fail_with(closed.error());
  const OutputFormat format = output->format;
  const bool table = format == OutputFormat::json || format == OutputFormat::csv;
  if (auto written = table ? write_track(o.out, records, fps, mode, format)
                           : write_face_frames(format, o.out, faces, fps, output->avatar);
      !written)
    return fail_with(written.error());
  log::info("track: {} frames, {} with a face, {} mode -> {}{}", records.size(), with_face, mode, o.out,
            o.render_out.empty() ? "" : " and " + o.render_out);
  return kOk;
}

PERSONA_COMMAND(
    "track", "Head pose, 46 unit coefficients and ARKit weights per frame from a face video and its speech",
    [](CLI::App& sub) {
      auto o = std::make_shared<TrackOptions>();
      auto* video = sub.add_option("--video", o->video, "face video (mp4, avi, webm, mpg ...) or a folder of images");
      auto* camera = sub.add_option("--camera", o->camera, "a camera (/dev/video<N>) instead of --video; needs --frames")
                         ->check(CLI::NonNegativeNumber);
      auto* frames = sub.add_option("--frames", o->max_frames, "stop after this many frames (0: all)");
      video->excludes(camera);
      camera->needs(frames);
      sub.callback([video, camera] {
        if (video->count() + camera->count() == 0) throw CLI::RequiredError("--video or --camera");
      });
      sub.add_option("--fps", o->fps, "frame rate of a folder of images")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
      sub.add_option("--audio", o->speech.audio, "the speech of the video (WAV, FLAC, Ogg, ...); default: the video's own audio track");
      auto* text = sub.add_option("--text", o->speech.text, "the script spoken in the audio");
      auto* text_file = sub.add_option("--text-file", o->speech.text_file, "... read from a file");
      text->excludes(text_file);
      sub.add_option("--mode", o->mode, "joint (default with speech), video (default without), audio")
          ->check(CLI::IsMember({"joint", "video", "audio"}));
      sub.add_option("--phoneme-map", o->phoneme_map, "phone-to-units table (JSON)")->capture_default_str();
      sub.add_option("--w-phoneme", o->w_phoneme, "weight of the phoneme term")->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--w-smooth", o->w_smooth, "weight of the smoothness term")->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--w-sparsity", o->w_sparsity, "weight of the sparsity prior in frames without a phoneme term (docs/closed_loop.md)")
          ->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_flag("--no-voice-energy", o->no_voice_energy,
                   "the phoneme term opens every phone of a kind the same (default: the voice's loudness and pitch "
                   "scale each syllable's jaw and lips)");
      sub.add_option("--landmark-error", o->landmark_error,
                     "the detector's expected landmark error, a share of the eye-corner distance (the unit of the "
                     "landmark term)")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
      sub.add_option("--out", o->out, "output file: .json, .csv or .glb (the format by its extension unless --format)")
          ->required();
      sub.add_option("--format", o->format,
                     "json, csv (the track tables), arkit-csv (Live Link Face's columns) or gltf (the avatar animated, .glb)")
          ->check(CLI::IsMember(kOutputFormatNames));
      sub.add_option("--render-out", o->render_out,
                     "also write a video (.mp4): each frame with its landmarks beside the avatar driven by the track, with the audio");
      sub.add_option("--avatar", o->avatar, "glTF avatar with ARKit-named targets for --render-out and --format gltf; default: the reference head");
      sub.add_option("--fov", o->fov_deg, "the camera's horizontal field of view, degrees")
          ->check(CLI::Range(10.0, 150.0))
          ->capture_default_str();
      sub.add_option("--neutral-at", o->neutral_at,
                     "times (s) of neutral frames to fit the face on, e.g. 0.5,2.0 (default: the first face)")
          ->delimiter(',')
          ->check(CLI::NonNegativeNumber)
          ->excludes(camera);
      sub.add_option("--face-model", o->face_model, "face model (face_model.bin)")->capture_default_str();
      return [o] { return run_track(*o); };
    });

}  // namespace
}  // namespace persona::cli

#pragma once
// The embeddable runtime: what a game engine links. The host pushes audio (and video frames) as they
// arrive, from any thread; a worker thread tracks; the render thread reads the newest face state and
// draws the avatar without ever waiting on the tracker.
//
//   audio   the speech alone moves the face (streaming phones, tracker/include/persona/tracker/streaming.h)
//   video   each frame's 68 landmarks and the face model's solve (tracker.h); the newest frame wins
//   joint   video frames solved with the audio's phoneme term at their time (the paper's joint energy)
//
// Time: every push carries a timestamp in seconds on one host clock. The audio's first sample is its
// stream's time 0; a face state's time is on the host clock. Timestamps going back, or audio overlapping
// audio already pushed, are refused; a gap in the audio is filled with silence.
//
// Threads: every method may be called from any thread at any time; record and render take turns (the
// engine draws one thing at a time), and neither waits for the worker. Destroying the runtime stops the worker
// (it finishes the chunk in hand, drops the rest) and joins it.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "persona/core/blendshapes.h"
#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/engine/engine.h"
#include "persona/tracker/phones.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/video.h"

namespace persona::runtime {

enum class Mode { audio, video, joint };
enum class Rendering {
  none,         // tracking only: no Vulkan at all
  offscreen,    // the runtime's own device: render() gives images
  host_device,  // the host's device (RuntimeConfig::host): record() into the host's command buffers
};

// The data files a runtime reads; each empty one is found by find_data_files().
struct DataFiles {
  std::filesystem::path avatar;       // glTF 2.0 with ARKit-named morph targets (the reference head)
  std::filesystem::path phoneme_map;  // the phone-to-units matrix M (phone_to_units.json)
  std::filesystem::path face_model;   // the morphable face model video and joint modes fit (face_model.bin)
};

// Fills the empty fields: from `dir` when given, else $PERSONA_DATA_DIR, else the installed share
// folder beside the library, else the build tree. not_found names the file that is missing.
Result<DataFiles> find_data_files(DataFiles files, const std::filesystem::path& dir = {});

struct RuntimeConfig {
  Mode mode = Mode::audio;
  double fps = 30.0;                 // output face states per second (audio mode)
  // From a sample's arrival to its effect on the weights. The streaming look-ahead is this less
  // kProcessingMargin_s; in joint mode a frame waits at most this long for its audio.
  double latency_budget_s = 0.2;
  std::string script;                // the line being spoken; empty: phones decoded freely
  Rendering rendering = Rendering::offscreen;
  std::optional<HostDevice> host;    // Rendering::host_device
  bool validation = validation_requested_by_env();  // own device: Vulkan validation layers
  DataFiles data;                    // empty fields: find_data_files(data, data_dir)
  std::filesystem::path data_dir;
  SpeechConfig speech;               // the PocketSphinx models (threads: the runtime decodes on its worker)
};

// What the worker needs beyond the look-ahead to turn a chunk into weights (measured: docs/runtime.md).
inline constexpr double kProcessingMargin_s = 0.05;

struct FaceSnapshot {
  FaceState face;                          // time_s on the host clock
  std::array<float, kNumArkit> arkit{};    // face.arkit()
  std::uint64_t sequence = 0;              // 1 for the first state, then one more for each
  // Seconds from the arrival of the input at the state's time (the audio sample, or the video frame) to
  // the state's publication.
  double latency_s = 0.0;
};

struct RuntimeStats {
  std::uint64_t audio_chunks = 0;       // pushes accepted
  double audio_seconds = 0.0;           // audio pushed, seconds at its own rate (gaps included)
  std::uint64_t frames_pushed = 0;      // video frames accepted
  std::uint64_t frames_dropped = 0;     // frames a newer one replaced before the worker took them
  std::uint64_t states_published = 0;
  std::uint64_t tracker_errors = 0;     // failures inside the worker (tracker_error: the last)
  bool idle = true;                     // the worker has consumed every input pushed so far
};

class Runtime {
 public:
  // Loads the data and the models, makes the engine when rendering and starts the worker. Errors:
  // invalid_argument (a setting out of range, host_device without a host), not_found (a data file),
  // and those of the avatar, the speech models, the detector and the engine.
  static Result<std::unique_ptr<Runtime>> create(const RuntimeConfig& config);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Interleaved samples, any rate in [8000, 192000] and 1-8 channels (fixed for the runtime's life);
  // `timestamp_s` is the host time of the first. Copies and returns at once. invalid_argument for a
  // rate or channel change, a non-finite or backward timestamp, overlap with audio already pushed, a
  // gap over 10 s, or a chunk over 10 s; unsupported in video mode.
  Result<void> push_audio(std::span<const float> interleaved, int rate, int channels, double timestamp_s);
  Result<void> push_audio_s16(std::span<const std::int16_t> interleaved, int rate, int channels, double timestamp_s);
  // One video frame (video and joint modes); the newest waiting frame replaces an older one.
  Result<void> push_frame(const HostImage& image, double timestamp_s);
  // A new line without a new runtime: the audio pushed after this call follows `script` (empty: phones
  // decoded freely). It belongs in the pause between two lines: what was heard before it is kept as
  // it stands. unsupported in video mode; invalid_argument after finish(). A script with no word to
  // pronounce is reported through tracker_error() and the line before goes on.
  Result<void> begin_line(std::string script);
  // End of the stream: the audio's last frames are produced as offline (the line's end comes to rest).
  Result<void> finish();
  // Blocks until the worker has consumed every input pushed so far (tests, file-driven hosts), at most
  // `timeout_s`; false on timeout.
  bool wait_idle(double timeout_s) const;

  // The newest face state, never blocking on the worker; nothing before the first.
  std::optional<FaceSnapshot> latest() const;
  RuntimeStats stats() const;
  // The timed phones of the last `seconds` of audio as the stream has them now (the newest may still
  // change), times on the host clock: what a viewer shows as they play.
  std::vector<TimedPhone> recent_phones(double seconds = 5.0) const;
  // The last failure inside the worker (a bad sample, a frame of another size, a failed solve); the
  // runtime keeps serving the last good state and goes on with the next input.
  std::optional<Error> tracker_error() const;

  // Puts the newest state on the avatar and records its deformation and draw into `cmd`
  // (Engine::record). Rendering::host_device or offscreen.
  Result<void> record(VkCommandBuffer cmd, const RecordTarget& target, const Camera& camera);
  // The orbit camera of `view` framing the avatar's face (view.frame, when set, instead): what record()
  // wants for a host that draws the face alone.
  Result<Camera> face_camera(const RenderView& view);
  // Own device: the avatar in the newest state, framed on its face, as an RGBA image.
  Result<RenderedImage> render(const RenderView& view);
  // The engine (null without rendering), for a host that wants more of it.
  Engine* engine();

  struct Impl;

 private:
  explicit Runtime(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace persona::runtime

// The runtime: input queues filled from any thread, one worker thread that tracks, the newest face state
// handed to the render thread through a latest-value buffer.
#include "persona/runtime/runtime.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "persona/assets/face_model.h"
#include "persona/core/log.h"
#include "persona/engine/gltf_loader.h"
#include "persona/engine/retarget.h"
#include "persona/runtime/latest_value.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/streaming.h"
#include "persona/tracker/tracker.h"

namespace persona::runtime {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Audio timestamps within this of where the previous chunk ended continue it (hosts stamp chunks with
// a jittery clock); earlier is audio pushed twice, later is a gap filled with silence.
constexpr double kContiguous_s = 0.005;
constexpr double kMaxChunk_s = 10.0;
constexpr double kMaxGap_s = 10.0;
// Frames waiting for the worker: in video mode the newest wins when tracking falls behind; in joint mode
// a frame waits for its audio (up to the latency budget), so a few more are held.
constexpr std::size_t kVideoQueue = 2;
constexpr std::size_t kJointQueue = 16;
// recent_phones() looks back at most this far.
constexpr double kShownPhones_s = 30.0;
constexpr double kShownPhonesEvery_s = 0.1;  // ... updated this often (of audio)

// Audio, or a new line in its place in the audio's order.
struct AudioChunk {
  std::vector<float> samples;  // interleaved, the stream's rate and channels
  std::optional<std::string> new_script;  // begin_line: the script of the audio after it
  double stream_start_s = 0.0;
  double stream_end_s = 0.0;
  Clock::time_point arrival;
};

struct PendingFrame {
  VideoFrame frame;  // time_s on the host clock
  Clock::time_point arrival;
};

// When each stretch of the stream's audio arrived, for the latency of the states made from it.
struct Arrival {
  double stream_end_s = 0.0;
  Clock::time_point at;
};

}  // namespace

struct Runtime::Impl {
  RuntimeConfig config;
  DataFiles data;

  // Tracking (the worker's own once started).
  std::optional<SpeechEngine> speech;
  std::optional<animation::PhonemeMap> map;
  std::optional<AudioStream> stream;
  std::unique_ptr<FaceModel> face_model;  // the tracker keeps a pointer to it
  std::unique_ptr<LandmarkDetector> detector;
  std::optional<face::Tracker> tracker;
  std::deque<Arrival> arrivals;
  std::optional<double> origin;  // the worker's copy of audio_origin
  // The stream's phones of the last seconds, host clock, for display (under phones_mutex).
  mutable std::mutex phones_mutex;
  std::vector<TimedPhone> phones;
  double phones_updated_s = -1.0;  // the worker's: stream time of the last update

  // Rendering: one caller at a time (render_mutex).
  std::mutex render_mutex;
  std::shared_ptr<const AvatarAsset> asset;
  std::optional<ArkitBinding> binding;
  std::unique_ptr<Engine> engine;
  AvatarId avatar = 0;
  glm::vec3 face_centre{0.0f};
  std::optional<Bounds> face_bounds;

  // Input, under `input_mutex`.
  mutable std::mutex input_mutex;
  std::condition_variable input_ready;
  mutable std::condition_variable consumed;
  std::deque<AudioChunk> audio;
  std::deque<PendingFrame> frames;
  bool finish_requested = false;  // for the worker: flush the stream's end
  bool ended = false;              // finish() was called: no more input
  bool stopping = false;
  int audio_rate = 0, audio_channels = 0;
  std::optional<double> audio_origin;  // host time of the stream's first sample
  double audio_pushed_s = 0.0;         // stream time where the next chunk starts
  std::optional<double> last_frame_time;
  RuntimeStats stats;
  std::optional<Error> tracker_error;

  // Output.
  mutable LatestValue<FaceSnapshot> latest;
  mutable std::mutex reader_mutex;  // readers among themselves; the worker never takes it
  mutable std::optional<FaceSnapshot> last_read;
  std::uint64_t sequence = 0;  // the worker's

  std::thread worker;

  Result<void> accept_audio(std::vector<float> samples, int rate, int channels, double timestamp_s);
  void run();
  void report(const Error& error);
  void publish(FaceState face, Clock::time_point arrival);
  void consume_audio(AudioChunk& chunk);
  void publish_stream_frames();
  bool frame_ready(const PendingFrame& frame, Clock::time_point now, bool finishing) const;
  void track_frame(PendingFrame& frame);
  std::optional<FaceSnapshot> read() const;
  glm::mat4 pose_avatar(const FaceSnapshot* snapshot);
};

namespace {

Result<void> check_config(const RuntimeConfig& c) {
  if (!std::isfinite(c.fps) || c.fps < 1.0 || c.fps > 240.0)
    return Error{ErrorCode::invalid_argument, "fps must be in [1, 240]", "runtime config"};
  if (!std::isfinite(c.latency_budget_s) || c.latency_budget_s < kProcessingMargin_s || c.latency_budget_s > 2.0)
    return Error{ErrorCode::invalid_argument,
                 fmt::format("the latency budget must be in [{}, 2] s", kProcessingMargin_s), "runtime config"};
  if (c.rendering == Rendering::host_device && !c.host)
    return Error{ErrorCode::invalid_argument, "rendering on the host's device needs the host's device", "runtime config"};
  if (c.rendering != Rendering::host_device && c.host)
    return Error{ErrorCode::invalid_argument, "a host device was given but rendering is not host_device",
                 "runtime config"};
  return {};
}

}  // namespace

Result<std::unique_ptr<Runtime>> Runtime::create(const RuntimeConfig& config) {
  if (auto ok = check_config(config); !ok) return ok.error();
  return capture([&]() -> std::unique_ptr<Runtime> {
    auto impl = std::make_unique<Impl>();
    impl->config = config;
    auto data = find_data_files(config.data, config.data_dir);
    if (!data) throw Exception(data.error());
    impl->data = *data;

    if (config.mode != Mode::video) {
      auto speech = SpeechEngine::create(config.speech);
      if (!speech) throw Exception(speech.error());
      impl->speech.emplace(std::move(*speech));
      auto map = animation::load_phoneme_map(impl->data.phoneme_map.string());
      if (!map) throw Exception(map.error());
      impl->map.emplace(std::move(*map));
      StreamingConfig sc;
      sc.script = config.script;
      sc.lookahead_s = config.latency_budget_s - kProcessingMargin_s;
      sc.animation.fps = config.fps;
      sc.solve_frames = config.mode == Mode::audio;  // joint mode reads the phoneme term alone
      auto stream = AudioStream::create(*impl->speech, *impl->map, sc);
      if (!stream) throw Exception(stream.error());
      impl->stream.emplace(std::move(*stream));
    }
    if (config.mode != Mode::audio) {
      auto model = load_face_model(impl->data.face_model.string());
      if (!model) throw Exception(model.error());
      impl->face_model = std::make_unique<FaceModel>(std::move(*model));
      auto detector = make_dlib_landmark_detector();
      if (!detector) throw Exception(detector.error());
      impl->detector = std::move(*detector);
    }
    if (config.rendering != Rendering::none) {
      auto asset = load_gltf(impl->data.avatar.string());
      if (!asset) throw Exception(asset.error());
      impl->asset = *asset;
      impl->binding = bind_arkit(*impl->asset);
      if (impl->binding->bound() == 0)
        fail(ErrorCode::invalid_data, "the avatar has no ARKit-named morph targets", impl->data.avatar.string());
      EngineConfig ec;
      ec.validation = config.validation;
      ec.host = config.host;
      auto engine = Engine::create(ec);
      if (!engine) throw Exception(engine.error());
      impl->engine = std::move(*engine);
      auto id = impl->engine->add_avatar(impl->asset);
      if (!id) throw Exception(id.error());
      impl->avatar = *id;
      const Bounds face = world_bounds(*impl->asset, AvatarPose::rest(*impl->asset), true);
      if (!face.empty()) {
        impl->face_bounds = face;
        impl->face_centre = 0.5f * (face.min + face.max);
      }
    }
    Impl* raw = impl.get();
    raw->worker = std::thread([raw] { raw->run(); });
    log::info("runtime: {} mode, {:.0f} fps, latency budget {:.0f} ms{}", config.mode == Mode::audio   ? "audio"
                                                                          : config.mode == Mode::video ? "video"
                                                                                                       : "joint",
              config.fps, config.latency_budget_s * 1000.0, config.script.empty() ? "" : ", with a script");
    return std::unique_ptr<Runtime>(new Runtime(std::move(impl)));
  });
}

Runtime::Runtime(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Runtime::~Runtime() {
  {
    std::lock_guard lock(impl_->input_mutex);
    impl_->stopping = true;
  }
  impl_->input_ready.notify_all();
  if (impl_->worker.joinable()) impl_->worker.join();
}

Result<void> Runtime::Impl::accept_audio(std::vector<float> samples, int rate, int channels, double timestamp_s) {
  if (config.mode == Mode::video) return Error{ErrorCode::unsupported, "video mode takes no audio", "push_audio"};
  if (rate < 8000 || rate > 192000)
    return Error{ErrorCode::invalid_argument, fmt::format("sample rate {} is outside [8000, 192000]", rate), "push_audio"};
  if (channels < 1 || channels > 8)
    return Error{ErrorCode::invalid_argument, fmt::format("{} channels is outside [1, 8]", channels), "push_audio"};
  if (samples.size() % std::size_t(channels) != 0)
    return Error{ErrorCode::invalid_argument,
                 fmt::format("{} samples are not whole frames of {} channels", samples.size(), channels), "push_audio"};
  if (!std::isfinite(timestamp_s))
    return Error{ErrorCode::invalid_argument, "the timestamp is not finite", "push_audio"};
  const double seconds = double(samples.size() / std::size_t(channels)) / rate;
  if (seconds > kMaxChunk_s)
    return Error{ErrorCode::invalid_argument, fmt::format("a chunk of {:.1f} s is over {} s", seconds, kMaxChunk_s),
                 "push_audio"};
  std::lock_guard lock(input_mutex);
  if (stopping || ended) return Error{ErrorCode::invalid_argument, "the stream has finished", "push_audio"};
  if (audio_rate != 0 && (rate != audio_rate || channels != audio_channels))
    return Error{ErrorCode::invalid_argument,
                 fmt::format("the stream is {} Hz x {} channels; a chunk of {} Hz x {} cannot join it", audio_rate,
                             audio_channels, rate, channels),
                 "push_audio"};
  double start = 0.0;
  if (audio_origin) {
    start = timestamp_s - *audio_origin;
    const double offset = start - audio_pushed_s;
    if (offset < -kContiguous_s)
      return Error{ErrorCode::invalid_argument,
                   fmt::format("the chunk at {:.3f} s starts {:.1f} ms before the audio already pushed ends "
                               "(out of order, or pushed twice)",
                               timestamp_s, -offset * 1000.0),
                   "push_audio"};
    if (offset > kMaxGap_s)
      return Error{ErrorCode::invalid_argument,
                   fmt::format("a gap of {:.1f} s before the chunk at {:.3f} s is over {} s", offset, timestamp_s,
                               kMaxGap_s),
                   "push_audio"};
    if (offset <= kContiguous_s) {
      start = audio_pushed_s;
    } else {
      // A dropout: silence keeps the stream's clock on the host's.
      const auto silent = std::size_t(std::llround(offset * audio_rate));
      AudioChunk gap{std::vector<float>(silent * std::size_t(audio_channels), 0.0f), std::nullopt, audio_pushed_s,
                     audio_pushed_s + double(silent) / audio_rate, Clock::now()};
      audio_pushed_s = gap.stream_end_s;
      stats.audio_seconds += double(silent) / audio_rate;
      audio.push_back(std::move(gap));
      start = audio_pushed_s;
    }
  } else {
    audio_origin = timestamp_s;
    audio_rate = rate;
    audio_channels = channels;
  }
  if (samples.empty()) return {};
  audio_pushed_s = start + seconds;
  stats.audio_chunks++;
  stats.audio_seconds += seconds;
  stats.idle = false;
  audio.push_back(AudioChunk{std::move(samples), std::nullopt, start, audio_pushed_s, Clock::now()});
  input_ready.notify_one();
  return {};
}

Result<void> Runtime::push_audio(std::span<const float> interleaved, int rate, int channels, double timestamp_s) {
  if (!interleaved.empty() && !interleaved.data())
    return Error{ErrorCode::invalid_argument, "null samples", "push_audio"};
  return capture([&] {
    auto ok = impl_->accept_audio(std::vector<float>(interleaved.begin(), interleaved.end()), rate, channels,
                                  timestamp_s);
    if (!ok) throw Exception(ok.error());
  });
}

Result<void> Runtime::push_audio_s16(std::span<const std::int16_t> interleaved, int rate, int channels,
                                     double timestamp_s) {
  if (!interleaved.empty() && !interleaved.data())
    return Error{ErrorCode::invalid_argument, "null samples", "push_audio"};
  return capture([&] {
    std::vector<float> samples(interleaved.size());
    std::transform(interleaved.begin(), interleaved.end(), samples.begin(),
                   [](std::int16_t s) { return float(s) / 32768.0f; });
    auto ok = impl_->accept_audio(std::move(samples), rate, channels, timestamp_s);
    if (!ok) throw Exception(ok.error());
  });
}

Result<void> Runtime::push_frame(const HostImage& image, double timestamp_s) {
  if (impl_->config.mode == Mode::audio)
    return Error{ErrorCode::unsupported, "audio mode takes no video frames", "push_frame"};
  if (!std::isfinite(timestamp_s)) return Error{ErrorCode::invalid_argument, "the timestamp is not finite", "push_frame"};
  auto frame = frame_from_host(image, timestamp_s);  // validates and copies, outside the lock
  if (!frame) return frame.error();
  std::lock_guard lock(impl_->input_mutex);
  if (impl_->stopping || impl_->ended)
    return Error{ErrorCode::invalid_argument, "the stream has finished", "push_frame"};
  if (impl_->last_frame_time && timestamp_s <= *impl_->last_frame_time)
    return Error{ErrorCode::invalid_argument,
                 fmt::format("the frame at {:.3f} s is not after the last one ({:.3f} s)", timestamp_s,
                             *impl_->last_frame_time),
                 "push_frame"};
  impl_->last_frame_time = timestamp_s;
  const std::size_t capacity = impl_->config.mode == Mode::joint ? kJointQueue : kVideoQueue;
  while (impl_->frames.size() >= capacity) {
    impl_->frames.pop_front();
    impl_->stats.frames_dropped++;
  }
  impl_->frames.push_back(PendingFrame{std::move(*frame), Clock::now()});
  impl_->stats.frames_pushed++;
  impl_->stats.idle = false;
  impl_->input_ready.notify_one();
  return {};
}

Result<void> Runtime::begin_line(std::string script) {
  if (impl_->config.mode == Mode::video)
    return Error{ErrorCode::unsupported, "video mode has no lines to speak", "begin_line"};
  std::lock_guard lock(impl_->input_mutex);
  if (impl_->stopping || impl_->ended) return Error{ErrorCode::invalid_argument, "the stream has finished", "begin_line"};
  AudioChunk line;
  line.new_script = std::move(script);
  line.stream_start_s = line.stream_end_s = impl_->audio_pushed_s;
  line.arrival = Clock::now();
  impl_->audio.push_back(std::move(line));
  impl_->stats.idle = false;
  impl_->input_ready.notify_one();
  return {};
}

Result<void> Runtime::finish() {
  std::lock_guard lock(impl_->input_mutex);
  if (impl_->stopping) return Error{ErrorCode::invalid_argument, "the runtime is stopping", "finish"};
  impl_->ended = impl_->finish_requested = true;
  impl_->stats.idle = false;
  impl_->input_ready.notify_one();
  return {};
}

bool Runtime::wait_idle(double timeout_s) const {
  std::unique_lock lock(impl_->input_mutex);
  return impl_->consumed.wait_for(lock, std::chrono::duration<double>(std::max(0.0, timeout_s)), [&] {
    return impl_->stats.idle;
  });
}

void Runtime::Impl::report(const Error& error) {
  log::warn("runtime: {}", error.describe());
  std::lock_guard lock(input_mutex);
  tracker_error = error;
  stats.tracker_errors++;
}

void Runtime::Impl::publish(FaceState face, Clock::time_point arrival) {
  FaceSnapshot s;
  s.arkit = face.arkit();
  s.face = std::move(face);
  s.sequence = ++sequence;
  s.latency_s = seconds_between(arrival, Clock::now());
  latest.publish(s);
  std::lock_guard lock(input_mutex);
  stats.states_published++;
}

void Runtime::Impl::consume_audio(AudioChunk& chunk) {
  if (chunk.new_script) {
    if (auto ok = stream->set_script(*speech, *chunk.new_script); !ok) report(ok.error());
    else log::info("runtime: a new line at {:.2f} s{}", chunk.stream_start_s, chunk.new_script->empty() ? "" : ", with a script");
    return;
  }
  if (config.mode == Mode::audio) arrivals.push_back({chunk.stream_end_s, chunk.arrival});  // for the states' latency
  auto pushed = stream->push(chunk.samples, audio_rate, audio_channels);
  if (!pushed) report(pushed.error());
}

void Runtime::Impl::publish_stream_frames() {
  const double end = stream->audio_seconds();
  if (end >= phones_updated_s + kShownPhonesEvery_s) {
    // Only what a display shows: the phones that end within kShownPhones_s of the audio's end.
    phones_updated_s = end;
    std::vector<TimedPhone> recent = stream->recent_phones(kShownPhones_s);
    for (TimedPhone& p : recent) {
      p.start += origin.value_or(0.0);
      p.end += origin.value_or(0.0);
    }
    std::lock_guard lock(phones_mutex);
    phones = std::move(recent);
  }
  // Audio mode only: in joint mode the stream solves no frames (the video's do).
  for (FaceState& face : stream->take_frames()) {
    // The state's input is the sample at its time: the first chunk ending after it.
    while (arrivals.size() > 1 && arrivals.front().stream_end_s <= face.time_s) arrivals.pop_front();
    const Clock::time_point arrival = arrivals.empty() ? Clock::now() : arrivals.front().at;
    face.time_s += origin.value_or(0.0);
    publish(std::move(face), arrival);
  }
}

bool Runtime::Impl::frame_ready(const PendingFrame& frame, Clock::time_point now, bool finishing) const {
  if (config.mode != Mode::joint || finishing) return true;
  if (seconds_between(frame.arrival, now) >= config.latency_budget_s) return true;  // the audio is late: video alone
  if (!origin) return false;
  return stream->phoneme_target(frame.frame.time_s - *origin).has_value();
}

void Runtime::Impl::track_frame(PendingFrame& pending) {
  const VideoFrame& frame = pending.frame;
  if (!tracker) {
    // create() takes the detector whether or not it succeeds: without it a second try would track in audio mode.
    if (!detector) return report(Error{ErrorCode::internal, "the video tracker could not be made", "runtime"});
    auto t = face::Tracker::create(*face_model, std::move(detector), frame.width, frame.height);
    if (!t) return report(t.error());
    tracker.emplace(std::move(*t));
  }
  std::optional<face::PhonemeTarget> target;
  if (config.mode == Mode::joint && origin) target = stream->phoneme_target(frame.time_s - *origin);
  auto tracked = tracker->track(frame, target ? &*target : nullptr);
  if (!tracked) return report(tracked.error());
  if (!tracked->face) return;  // no face yet: nothing to show but the rest pose
  FaceState face = *tracked->face;
  face.time_s = frame.time_s;
  publish(std::move(face), pending.arrival);
}

void Runtime::Impl::run() {
  std::deque<PendingFrame> waiting;  // taken from the queue, waiting for their audio (joint mode)
  for (;;) {
    std::deque<AudioChunk> chunks;
    bool finishing = false;
    {
      std::unique_lock lock(input_mutex);
      const auto has_work = [&] { return stopping || !audio.empty() || !frames.empty() || finish_requested; };
      if (waiting.empty()) {
        input_ready.wait(lock, has_work);
      } else {
        // Wake when new input arrives or the oldest waiting frame has waited out the budget.
        const auto deadline = waiting.front().arrival + std::chrono::duration_cast<Clock::duration>(
                                                            std::chrono::duration<double>(config.latency_budget_s));
        input_ready.wait_until(lock, deadline, has_work);
      }
      if (stopping) return;
      chunks.swap(audio);
      for (auto& f : frames) waiting.push_back(std::move(f));
      frames.clear();
      finishing = finish_requested;
      origin = audio_origin;
    }
    try {
      for (AudioChunk& chunk : chunks) consume_audio(chunk);
      if (finishing && stream) {
        if (auto done = stream->finish(); !done) report(done.error());
      }
      if (stream) publish_stream_frames();
      while (!waiting.empty() && frame_ready(waiting.front(), Clock::now(), finishing)) {
        track_frame(waiting.front());
        waiting.pop_front();
      }
    } catch (const std::exception& e) {
      // Nothing below should throw; a bug must not take the host with it.
      report(Error{ErrorCode::internal, e.what(), "runtime worker"});
    }
    {
      std::lock_guard lock(input_mutex);
      if (finishing) finish_requested = false;
      stats.idle = audio.empty() && frames.empty() && waiting.empty() && !finish_requested;
    }
    consumed.notify_all();
  }
}

std::optional<FaceSnapshot> Runtime::Impl::read() const {
  std::lock_guard lock(reader_mutex);
  if (auto fresh = latest.take()) last_read = std::move(fresh);
  return last_read;
}

std::optional<FaceSnapshot> Runtime::latest() const { return impl_->read(); }

RuntimeStats Runtime::stats() const {
  std::lock_guard lock(impl_->input_mutex);
  return impl_->stats;
}

std::vector<TimedPhone> Runtime::recent_phones(double seconds) const {
  std::lock_guard lock(impl_->phones_mutex);
  std::vector<TimedPhone> out;
  if (impl_->phones.empty()) return out;
  const double end = impl_->phones.back().end;
  for (const TimedPhone& p : impl_->phones)
    if (p.end >= end - seconds) out.push_back(p);
  return out;
}

std::optional<Error> Runtime::tracker_error() const {
  std::lock_guard lock(impl_->input_mutex);
  return impl_->tracker_error;
}

glm::mat4 Runtime::Impl::pose_avatar(const FaceSnapshot* snapshot) {
  AvatarPose& pose = *engine->pose(avatar);
  std::array<float, kNumArkit> weights{};
  glm::mat4 turn{1.0f};
  if (snapshot) {
    weights = snapshot->arkit;
    if (snapshot->face.has_pose) {
      // Turning the head by R about the face's centre is turning the world under the same camera.
      const auto& q = snapshot->face.pose.rotation;  // x, y, z, w
      turn = glm::translate(glm::mat4(1.0f), face_centre) * glm::mat4_cast(glm::quat(q[3], q[0], q[1], q[2])) *
             glm::translate(glm::mat4(1.0f), -face_centre);
    }
  }
  apply_arkit_weights(*binding, weights, pose);
  return turn;
}

Result<void> Runtime::record(VkCommandBuffer cmd, const RecordTarget& target, const Camera& camera) {
  if (!impl_->engine) return Error{ErrorCode::unsupported, "the runtime was made without rendering", "record"};
  if (cmd == VK_NULL_HANDLE) return Error{ErrorCode::invalid_argument, "null command buffer", "record"};
  return capture([&] {
    std::lock_guard lock(impl_->render_mutex);
    const auto snapshot = impl_->read();
    Camera turned = camera;
    turned.view = camera.view * impl_->pose_avatar(snapshot ? &*snapshot : nullptr);
    auto ok = impl_->engine->record(cmd, impl_->avatar, target, turned);
    if (!ok) throw Exception(ok.error());
  });
}

Result<Camera> Runtime::face_camera(const RenderView& view) {
  if (!impl_->engine) return Error{ErrorCode::unsupported, "the runtime was made without rendering", "face_camera"};
  std::lock_guard lock(impl_->render_mutex);
  RenderView v = view;
  if (!v.frame && !v.camera) v.frame = impl_->face_bounds;
  return impl_->engine->camera_for(impl_->avatar, v);
}

Result<RenderedImage> Runtime::render(const RenderView& view) {
  if (!impl_->engine) return Error{ErrorCode::unsupported, "the runtime was made without rendering", "render"};
  if (!impl_->engine->owns_device())
    return Error{ErrorCode::unsupported, "on the host's device, record() into the host's command buffer", "render"};
  return capture([&]() -> RenderedImage {
    std::lock_guard lock(impl_->render_mutex);
    const auto snapshot = impl_->read();
    RenderView v = view;
    if (!v.frame && !v.camera) v.frame = impl_->face_bounds;
    auto camera = impl_->engine->camera_for(impl_->avatar, v);
    if (!camera) throw Exception(camera.error());
    v.camera = *camera;
    v.camera->view = camera->view * impl_->pose_avatar(snapshot ? &*snapshot : nullptr);
    auto image = impl_->engine->render_offscreen(impl_->avatar, v);
    if (!image) throw Exception(image.error());
    return std::move(*image);
  });
}

Engine* Runtime::engine() { return impl_->engine.get(); }

}  // namespace persona::runtime

// persona's sample viewer: the runtime inside a window, as a game has it. The viewer owns the window and
// the Vulkan device; persona tracks on its worker thread and records the avatar into the viewer's command
// buffer; Dear ImGui draws the controls, the 52 weights and the phones as they play over it.
//
//   persona_viewer [--audio F.wav] [--text "..."] [--video F.mp4] [--mode audio|video|joint] [--avatar F.glb]
//   persona_viewer --mic [--camera N] [--text "..."]      live: the microphone and/or camera N
//
// Playback feeds the runtime at real-time pace from a thread of its own, as a game's audio thread would,
// and plays the sound (PortAudio) as late as the face trails it; scrubbing starts a new stream at the
// chosen time. --frames N runs N frames at a fixed step of one frame's audio each (deterministic, no
// sound) and exits: the tests take --screenshot-at pictures that way. --seconds S ends a run after S s.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <glm/gtc/matrix_transform.hpp>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "persona/core/log.h"
#include "persona/runtime/runtime.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/synth.h"
#include "persona/tracker/video.h"
#include "sound.h"
#include "vulkan_window.h"

namespace persona::viewer {
namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string audio;     // empty: flite speaks `text`
  std::string text;      // the script (and what flite says when there is no audio)
  std::string video;
  std::string mode;      // empty: joint with a video, else audio
  std::string avatar;
  bool mic = false;      // live: the default audio input
  int camera = -1;       // live: /dev/video<camera>
  bool mute = false;
  double seconds = 0.0;  // > 0: exit after this long
  int width = 1100, height = 720;
  int frames = 0;        // > 0: fixed-step run of this many frames, then exit
  std::vector<int> screenshot_at;
  std::string screenshot_prefix = "viewer";
};

constexpr double kFps = 30.0;
constexpr float kPanelWidth = 360.0f;  // the controls, on the right of the window
constexpr const char* kDefaultLine = "The quick brown fox jumps over the lazy dog, and then it rests.";

Result<AudioClip> input_audio(const Options& o) {
  if (!o.audio.empty()) return load_audio(o.audio);
  auto u = synth::synthesize(o.text.empty() ? kDefaultLine : o.text, "slt", kSpeechRate);
  if (!u) return u.error();
  AudioClip clip;
  clip.samples = std::move(u->samples);
  return clip;
}

// Where the runtime's input comes from: a file (seekable, with an end) or live devices. Every start
// makes a new runtime (a new stream) from the chosen position.
class Input {
 public:
  virtual ~Input() = default;
  virtual Result<void> start(double position_s, bool playing) = 0;
  virtual void stop() = 0;
  virtual void step() = 0;                 // fixed-step runs: one frame's input, then wait (files)
  virtual double duration() const = 0;     // 0: live, no end
  virtual double position() const = 0;     // seconds of input fed
  virtual bool playing() const = 0;
  virtual std::string status() const { return {}; }
  runtime::Runtime& runtime() { return *runtime_; }

 protected:
  Result<void> remake(const runtime::RuntimeConfig& config) {
    runtime_.reset();
    auto rt = runtime::Runtime::create(config);
    if (!rt) return rt.error();
    runtime_ = std::move(*rt);
    return {};
  }
  std::unique_ptr<runtime::Runtime> runtime_;
};

// PortAudio, opened on first use (the fixed-step runs never touch it); null when it will not start.
std::shared_ptr<SoundSystem> sound_system() {
  static std::shared_ptr<SoundSystem> system = [] {
    auto s = SoundSystem::open();
    if (!s) log::warn("viewer: {}; no sound", s.error().describe());
    return s ? *s : nullptr;
  }();
  return system;
}

// A file's audio (and video) fed at real-time pace from a thread of its own, as a game's audio thread
// would, and played on the default output device `latency_budget_s` late, when its face shows.
class FileInput final : public Input {
 public:
  FileInput(const runtime::RuntimeConfig& config, const AudioClip& audio, std::vector<VideoFrame>* video, bool sound)
      : config_(config), audio_(audio), video_(video), sound_wanted_(sound) {}
  ~FileInput() override { stop(); }

  Result<void> start(double position_s, bool playing) override {
    stop();
    if (auto ok = remake(config_); !ok) return ok;
    position_ = std::clamp(position_s, 0.0, duration());
    next_sample_ = std::size_t(position_ * kSpeechRate);
    next_frame_ = 0;
    while (video_ && next_frame_ < video_->size() && (*video_)[next_frame_].time_s < position_) ++next_frame_;
    playing_ = playing;
    if (!playing) return {};
    if (sound_wanted_ && config_.mode != runtime::Mode::video) {
      if (auto system = sound_system()) {
        auto out = SoundOutput::play(system, audio_.samples, kSpeechRate, next_sample_, config_.latency_budget_s);
        if (out) {
          sound_ = std::move(*out);
        } else {
          log::warn("viewer: {}; playing without sound", out.error().describe());
          sound_wanted_ = false;  // once is enough
        }
      }
    }
    feeder_ = std::thread([this] { feed_live(); });
    return {};
  }

  void stop() override {
    stopping_ = true;
    if (feeder_.joinable()) feeder_.join();
    stopping_ = false;
    playing_ = false;
    sound_.reset();
  }

  void step() override {
    position_ = std::min(duration(), position_ + 1.0 / kFps);
    push_until(position_);
    if (position_ >= duration()) (void)runtime_->finish();
    (void)runtime_->wait_idle(30.0);
  }

  double duration() const override { return audio_.duration(); }
  double position() const override { return position_.load(); }
  bool playing() const override { return playing_; }
  std::string status() const override { return sound_ ? "sound on" : "no sound"; }

 private:
  void push_until(double t) {
    const std::size_t chunk = kSpeechRate / 100;  // 10 ms, as a game's audio callback
    const std::size_t end = std::min(audio_.samples.size(), std::size_t(t * kSpeechRate));
    const bool audio_mode = config_.mode != runtime::Mode::video;
    while (next_sample_ < end) {
      const std::size_t n = std::min(chunk, end - next_sample_);
      if (audio_mode)
        (void)runtime_->push_audio({audio_.samples.data() + next_sample_, n}, kSpeechRate, 1,
                                   double(next_sample_) / kSpeechRate);
      next_sample_ += n;
    }
    if (!video_ || config_.mode == runtime::Mode::audio) return;
    for (; next_frame_ < video_->size() && (*video_)[next_frame_].time_s <= t; ++next_frame_) {
      const VideoFrame& f = (*video_)[next_frame_];
      (void)runtime_->push_frame({f.rgb.data(), f.rgb.size(), f.width, f.height, 0, PixelFormat::rgb8}, f.time_s);
    }
  }

  void feed_live() {
    const auto t0 = Clock::now();
    const double p0 = position_;
    while (!stopping_ && position_ < duration()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      position_ = std::min(duration(), p0 + std::chrono::duration<double>(Clock::now() - t0).count());
      push_until(position_);
    }
    if (!stopping_) (void)runtime_->finish();
  }

  runtime::RuntimeConfig config_;
  const AudioClip& audio_;
  std::vector<VideoFrame>* video_;
  bool sound_wanted_;
  std::unique_ptr<SoundOutput> sound_;
  std::atomic<double> position_{0.0};
  std::size_t next_sample_ = 0, next_frame_ = 0;
  std::thread feeder_;
  std::atomic<bool> stopping_{false};
  bool playing_ = false;
};

// The microphone and/or a camera, timestamped on one clock from the start: audio by its sample count,
// frames by their arrival. Pause closes the devices; play opens them again on a new stream.
class LiveInput final : public Input {
 public:
  LiveInput(const runtime::RuntimeConfig& config, bool mic, int camera) : config_(config), mic_(mic), camera_(camera) {}
  ~LiveInput() override { stop(); }

  Result<void> start(double, bool playing) override {
    stop();
    if (auto ok = remake(config_); !ok) return ok;
    position_ = 0.0;
    if (!playing) return {};
    if (mic_) {
      auto system = sound_system();
      if (!system) return Error{ErrorCode::device, "PortAudio would not start", "--mic"};
      auto m = Microphone::open(system, kSpeechRate);
      if (!m) return m.error();
      microphone_ = std::move(*m);
    }
    if (camera_ >= 0) {
      auto c = open_camera(camera_);
      if (!c) return c.error();
      camera_source_ = std::move(*c);
    }
    t0_ = Clock::now();
    playing_ = true;
    if (microphone_) audio_thread_ = std::thread([this] { feed_audio(); });
    if (camera_source_) video_thread_ = std::thread([this] { feed_video(); });
    return {};
  }

  void stop() override {
    stopping_ = true;
    if (audio_thread_.joinable()) audio_thread_.join();
    if (video_thread_.joinable()) video_thread_.join();
    stopping_ = false;
    playing_ = false;
    microphone_.reset();
    camera_source_.reset();
  }

  void step() override {}
  double duration() const override { return 0.0; }
  double position() const override { return position_.load(); }
  bool playing() const override { return playing_; }
  std::string status() const override {
    return microphone_ ? fmt::format("mic: {} samples dropped", microphone_->dropped()) : std::string();
  }

 private:
  double now() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

  void feed_audio() {
    std::size_t taken = 0;
    while (!stopping_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      // No more than the wall clock allows (and a tenth of a second of slack for the device's clock).
      const auto allowed = std::size_t((now() + 0.1) * kSpeechRate);
      const std::vector<float> samples = microphone_->take(allowed > taken ? allowed - taken : 0);
      if (samples.empty()) continue;
      if (auto ok = runtime_->push_audio(samples, kSpeechRate, 1, double(taken) / kSpeechRate); !ok)
        log::warn("viewer: {}", ok.error().describe());
      taken += samples.size();
      position_ = double(taken) / kSpeechRate;
    }
  }

  void feed_video() {
    while (!stopping_) {
      auto frame = camera_source_->next();
      if (!frame || !*frame) {
        if (!frame) log::error("viewer: {}", frame.error().describe());
        return;
      }
      const VideoFrame& f = **frame;
      const double t = now();
      (void)runtime_->push_frame({f.rgb.data(), f.rgb.size(), f.width, f.height, 0, PixelFormat::rgb8}, t);
      if (!microphone_) position_ = t;
    }
  }

  runtime::RuntimeConfig config_;
  bool mic_;
  int camera_;
  std::unique_ptr<Microphone> microphone_;
  std::unique_ptr<FrameSource> camera_source_;
  Clock::time_point t0_;
  std::atomic<double> position_{0.0};
  std::thread audio_thread_, video_thread_;
  std::atomic<bool> stopping_{false};
  bool playing_ = false;
};

void check_vk(VkResult r) {
  if (r != VK_SUCCESS) log::error("viewer: ImGui's Vulkan backend: VkResult {}", int(r));
}

// The weights as bars, two columns of 26.
void weights_panel(const std::optional<runtime::FaceSnapshot>& s) {
  const auto names = arkit_names();
  if (ImGui::BeginTable("weights", 2)) {
    for (std::size_t i = 0; i < kNumArkit; ++i) {
      ImGui::TableNextColumn();
      const float w = s ? s->arkit[i] : 0.0f;
      ImGui::ProgressBar(w, ImVec2(70, 0), "");
      ImGui::SameLine();
      ImGui::TextUnformatted(names[i].data());
    }
    ImGui::EndTable();
  }
}

// The phones of the last seconds on a time strip, the face's time as a line.
void phones_panel(runtime::Runtime& rt, double face_time) {
  const auto phones = rt.recent_phones(3.0);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float width = ImGui::GetContentRegionAvail().x, height = 34.0f;
  const double span = 3.0, end = phones.empty() ? face_time : std::max(face_time, phones.back().end);
  const auto x_of = [&](double t) { return origin.x + float((t - (end - span)) / span) * width; };
  draw->AddRectFilled(origin, ImVec2(origin.x + width, origin.y + height), IM_COL32(30, 30, 36, 255));
  for (const TimedPhone& p : phones) {
    const float x0 = std::max(origin.x, x_of(p.start)), x1 = x_of(p.end);
    if (x1 <= origin.x) continue;
    const bool sil = p.phone == "SIL";
    draw->AddRectFilled(ImVec2(x0 + 1, origin.y + 2), ImVec2(x1 - 1, origin.y + height - 2),
                        sil ? IM_COL32(60, 60, 66, 255) : IM_COL32(70, 110, 170, 255));
    if (!sil && x1 - x0 > 14) draw->AddText(ImVec2(x0 + 3, origin.y + 9), IM_COL32_WHITE, p.phone.c_str());
  }
  const float xf = x_of(face_time);
  draw->AddLine(ImVec2(xf, origin.y), ImVec2(xf, origin.y + height), IM_COL32(255, 200, 60, 255), 2.0f);
  ImGui::Dummy(ImVec2(width, height));
}

Result<void> write_screenshot(const std::string& path, const std::vector<std::uint8_t>& rgba, VkExtent2D extent) {
  RenderedImage image;
  image.width = extent.width;
  image.height = extent.height;
  image.rgba8 = rgba;
  return write_png(path, image);
}

int run(const Options& o) {
  const bool live = o.mic || o.camera >= 0;
  AudioClip file_audio;
  if (!live) {
    auto audio = input_audio(o);
    if (!audio) {
      log::error("{}", audio.error().describe());
      return 3;
    }
    file_audio = std::move(*audio);
  }
  const AudioClip* audio = &file_audio;
  std::vector<VideoFrame> video;
  if (!o.video.empty()) {
    auto source = open_video_file(o.video);
    if (!source) {
      log::error("{}", source.error().describe());
      return 3;
    }
    for (;;) {
      auto f = (*source)->next();
      if (!f) {
        log::error("{}", f.error().describe());
        return 1;
      }
      if (!*f) break;
      video.push_back(std::move(**f));
    }
  }
  const bool validation = validation_requested_by_env();
  auto window = VulkanWindow::open(o.width, o.height, "persona viewer", validation);
  if (!window) {
    log::error("{}", window.error().describe());
    return 1;
  }
  VulkanWindow& w = **window;

  runtime::RuntimeConfig config;
  const bool has_video = !video.empty() || o.camera >= 0, has_audio = !live || o.mic;
  config.mode = o.mode == "video"                                  ? runtime::Mode::video
                : o.mode == "audio"                                ? runtime::Mode::audio
                : o.mode == "joint" || (has_video && has_audio)    ? runtime::Mode::joint
                : has_video                                        ? runtime::Mode::video
                                                                   : runtime::Mode::audio;
  config.script = o.text.empty() && o.audio.empty() && !live ? kDefaultLine : o.text;
  config.rendering = runtime::Rendering::host_device;
  config.host = w.host_device();
  config.data.avatar = o.avatar;
  if (config.mode != runtime::Mode::audio && !has_video) {
    log::error("video and joint modes need --video or --camera");
    return 2;
  }
  if (config.mode != runtime::Mode::video && !has_audio) {
    log::error("audio and joint modes need speech: --mic, or a file");
    return 2;
  }

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // the panel is placed on every start; no imgui.ini in the working folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForVulkan(w.window(), true);
  VkInstance instance = w.instance();
  ImGui_ImplVulkan_LoadFunctions(
      [](const char* name, void* user) { return vkGetInstanceProcAddr(static_cast<VkInstance>(user), name); },
      instance);
  const HostDevice host = w.host_device();
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = host.instance;
  info.PhysicalDevice = host.physical_device;
  info.Device = host.device;
  info.QueueFamily = host.queue_family;
  info.Queue = host.queue;
  info.DescriptorPool = w.descriptor_pool();
  info.MinImageCount = 2;
  info.ImageCount = std::max(2u, w.image_count());
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = check_vk;
  ImGui_ImplVulkan_Init(&info, w.overlay_pass());
  if (auto ok = w.submit_once([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); }); !ok) {
    log::error("{}", ok.error().describe());
    return 1;
  }
  ImGui_ImplVulkan_DestroyFontUploadObjects();

  int status = 0;
  {
    const auto make_input = [&]() -> std::unique_ptr<Input> {
      if (live) return std::make_unique<LiveInput>(config, o.mic, o.camera);
      return std::make_unique<FileInput>(config, *audio, video.empty() ? nullptr : &video, !o.mute);
    };
    auto session = make_input();
    const bool fixed_step = o.frames > 0;
    if (auto ok = session->start(0.0, !fixed_step); !ok) {
      log::error("{}", ok.error().describe());
      // A device that is not there is the input's fault (as a missing file), not the viewer's.
      status = ok.error().code == ErrorCode::not_found || ok.error().code == ErrorCode::device ? 3 : 1;
    }
    const auto began_at = Clock::now();
    const std::set<int> shots(o.screenshot_at.begin(), o.screenshot_at.end());
    float yaw = 0.0f, pitch = 0.0f;
    int mode_index = int(config.mode);
    for (int frame = 0; status == 0 && !glfwWindowShouldClose(w.window()); ++frame) {
      if (fixed_step && frame >= o.frames) break;
      if (o.seconds > 0 && std::chrono::duration<double>(Clock::now() - began_at).count() >= o.seconds) break;
      glfwPollEvents();
      if (fixed_step) session->step();
      ImGui_ImplVulkan_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      ImGuiIO& io = ImGui::GetIO();
      if (!io.WantCaptureMouse && ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {  // orbit
        yaw -= io.MouseDelta.x * 0.3f;
        pitch = std::clamp(pitch + io.MouseDelta.y * 0.3f, -60.0f, 60.0f);
      }
      const auto state = session->runtime().latest();
      ImGui::SetNextWindowPos(ImVec2(float(w.extent().width) - kPanelWidth - 10.0f, 10.0f), ImGuiCond_FirstUseEver);
      ImGui::SetNextWindowSize(ImVec2(kPanelWidth, float(w.extent().height) - 20.0f), ImGuiCond_FirstUseEver);
      ImGui::Begin("persona");
      float position = float(session->position());
      bool restart = false;
      if (ImGui::Button(session->playing() ? "pause" : "play")) {
        if (session->playing()) session->stop();
        else restart = true;
      }
      ImGui::SameLine();
      const char* modes[] = {"audio", "video", "joint"};
      if (session->duration() > 0.0) {
        if (ImGui::SliderFloat("s", &position, 0.0f, float(session->duration()), "%.2f")) restart = true;
        if (ImGui::Combo("mode", &mode_index, modes, video.empty() ? 1 : 3)) {
          config.mode = runtime::Mode(mode_index);
          session = make_input();
          restart = true;
        }
      } else {
        ImGui::Text("live, %s mode: %.1f s", modes[mode_index], position);
      }
      if (restart) {
        if (auto ok = session->start(position, !fixed_step); !ok) {
          log::error("{}", ok.error().describe());
          ImGui::End();
          ImGui::EndFrame();
          status = 1;
          break;
        }
      }
      ImGui::SliderFloat("yaw", &yaw, -90.0f, 90.0f);
      ImGui::SliderFloat("pitch", &pitch, -60.0f, 60.0f);
      const auto stats = session->runtime().stats();
      ImGui::Text("states %llu   latency %.0f ms   errors %llu", static_cast<unsigned long long>(stats.states_published),
                  state ? state->latency_s * 1000.0 : 0.0, static_cast<unsigned long long>(stats.tracker_errors));
      if (const std::string st = session->status(); !st.empty()) ImGui::TextUnformatted(st.c_str());
      if (auto e = session->runtime().tracker_error()) ImGui::TextWrapped("last error: %s", e->describe().c_str());
      phones_panel(session->runtime(), state ? state->face.time_s : 0.0);
      weights_panel(state);
      ImGui::End();
      ImGui::Render();

      auto began = w.begin_frame();
      if (!began) {
        log::error("{}", began.error().describe());
        status = 1;
        break;
      }
      if (!*began) continue;
      RenderView view;
      view.width = w.extent().width;
      view.height = w.extent().height;
      view.yaw_deg = yaw;
      view.pitch_deg = pitch;
      auto camera = session->runtime().face_camera(view);
      if (camera) {
        // The face in the middle of what the panel leaves free: the picture moved left in clip space.
        const float free = float(view.width) - kPanelWidth - 20.0f;
        const float shift = free / float(view.width) - 1.0f;
        camera->projection = glm::translate(glm::mat4(1.0f), glm::vec3(shift, 0.0f, 0.0f)) * camera->projection;
      }
      Result<void> recorded = camera ? session->runtime().record(w.command_buffer(), w.record_target(), *camera)
                                     : Result<void>(camera.error());
      if (!recorded) {
        log::error("{}", recorded.error().describe());
        status = 1;
      }
      w.begin_overlay();
      ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), w.command_buffer());
      std::vector<std::uint8_t> pixels;
      const bool shot = shots.count(frame) > 0;
      if (auto ok = w.end_frame(shot ? &pixels : nullptr); !ok) {
        log::error("{}", ok.error().describe());
        status = 1;
      }
      if (shot && status == 0) {
        const std::string path = o.screenshot_prefix + "_" + std::to_string(frame) + ".png";
        if (auto ok = write_screenshot(path, pixels, w.extent()); !ok) {
          log::error("{}", ok.error().describe());
          status = 1;
        } else {
          log::info("viewer: frame {} (face at {:.3f} s) written to {}", frame, state ? state->face.time_s : 0.0, path);
        }
      }
    }
    log::info("viewer: {} face states, {} tracker errors", session->runtime().stats().states_published,
              session->runtime().stats().tracker_errors);
    session.reset();  // the feeders stop before the window goes
    w.wait_idle();
  }
  ImGui_ImplVulkan_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  if (w.validation_messages() > 0) {
    log::error("viewer: {} validation messages", w.validation_messages());
    status = 1;
  }
  return status;
}

}  // namespace
}  // namespace persona::viewer

int main(int argc, char** argv) {
  persona::viewer::Options o;
  CLI::App app{"persona's sample viewer: the runtime animating an avatar from speech (and face video) in a window"};
  app.add_option("--audio", o.audio, "speech (any file libsndfile reads); default: flite speaks --text");
  app.add_option("--text", o.text, "the line's script");
  app.add_option("--video", o.video, "a face video for the video and joint modes");
  app.add_option("--mode", o.mode, "audio, video or joint (default: joint with --video, else audio)")
      ->check(CLI::IsMember({"audio", "video", "joint"}));
  app.add_flag("--mic", o.mic, "live: speech from the default audio input (PortAudio)");
  app.add_option("--camera", o.camera, "live: face video from camera N (/dev/videoN)")->check(CLI::NonNegativeNumber);
  app.add_flag("--mute", o.mute, "do not play the file's sound");
  app.add_option("--seconds", o.seconds, "exit after this many seconds")->check(CLI::NonNegativeNumber);
  app.add_option("--avatar", o.avatar, "glTF avatar with ARKit-named morph targets (default: the reference head)");
  app.add_option("--width", o.width, "window width")->capture_default_str();
  app.add_option("--height", o.height, "window height")->capture_default_str();
  app.add_option("--frames", o.frames, "run this many frames at a fixed step of one frame's audio each, then exit");
  app.add_option("--screenshot-at", o.screenshot_at, "frames to write as PNG (with --frames)")->delimiter(',');
  app.add_option("--screenshot-prefix", o.screenshot_prefix, "screenshots go to PREFIX_<frame>.png")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (o.frames > 0 && (o.mic || o.camera >= 0)) {
    std::fprintf(stderr, "--frames steps through a file; live input (--mic, --camera) runs in real time\n");
    return 2;
  }
  if ((o.mic || o.camera >= 0) && (!o.video.empty() || !o.audio.empty())) {
    std::fprintf(stderr, "--audio and --video are files; live input takes --mic and --camera\n");
    return 2;
  }
  return persona::viewer::run(o);
}

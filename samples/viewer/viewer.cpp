// persona's sample viewer: the runtime inside a window, as a game has it. The viewer owns the window and
// the Vulkan device; persona tracks on its worker thread and records the avatar into the viewer's command
// buffer; Dear ImGui draws the controls, the 52 weights and the phones as they play over it.
//
//   persona_viewer [--audio F.wav] [--text "..."] [--video F.mp4] [--mode audio|video|joint] [--avatar F.glb]
//
// Playback feeds the runtime at real-time pace from a thread of its own, as a game's audio thread would;
// scrubbing starts a new stream at the chosen time. --frames N runs N frames at a fixed step of one
// frame's audio each (deterministic) and exits: the tests take --screenshot-at pictures that way.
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

// One stream of the input into a runtime, from a start time: made again on every scrub and mode change.
class Session {
 public:
  Session(const runtime::RuntimeConfig& config, const AudioClip& audio, std::vector<VideoFrame>* video)
      : config_(config), audio_(audio), video_(video) {}
  ~Session() { stop(); }

  Result<void> start(double position_s, bool playing) {
    stop();
    runtime_.reset();
    auto rt = runtime::Runtime::create(config_);
    if (!rt) return rt.error();
    runtime_ = std::move(*rt);
    position_ = std::clamp(position_s, 0.0, duration());
    next_sample_ = std::size_t(position_ * kSpeechRate);
    next_frame_ = 0;
    while (video_ && next_frame_ < video_->size() && (*video_)[next_frame_].time_s < position_) ++next_frame_;
    playing_ = playing;
    if (playing) feeder_ = std::thread([this] { feed_live(); });
    return {};
  }

  void stop() {
    stopping_ = true;
    if (feeder_.joinable()) feeder_.join();
    stopping_ = false;
    playing_ = false;
  }

  // Fixed step: one frame's input, then wait for the worker (deterministic pictures).
  void step() {
    position_ = std::min(duration(), position_ + 1.0 / kFps);
    push_until(position_);
    if (position_ >= duration()) (void)runtime_->finish();
    (void)runtime_->wait_idle(30.0);
  }

  double duration() const { return audio_.duration(); }
  double position() const { return position_.load(); }
  bool playing() const { return playing_; }
  runtime::Runtime& runtime() { return *runtime_; }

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
  std::unique_ptr<runtime::Runtime> runtime_;
  std::atomic<double> position_{0.0};
  std::size_t next_sample_ = 0, next_frame_ = 0;
  std::thread feeder_;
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
  auto audio = input_audio(o);
  if (!audio) {
    log::error("{}", audio.error().describe());
    return 3;
  }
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
  config.mode = o.mode == "video" ? runtime::Mode::video
                : o.mode == "joint" || (o.mode.empty() && !video.empty()) ? runtime::Mode::joint
                                                                          : runtime::Mode::audio;
  config.script = o.text.empty() && o.audio.empty() ? kDefaultLine : o.text;
  config.rendering = runtime::Rendering::host_device;
  config.host = w.host_device();
  config.data.avatar = o.avatar;
  if (config.mode != runtime::Mode::audio && video.empty()) {
    log::error("video and joint modes need --video");
    return 2;
  }

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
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
    auto session = std::make_unique<Session>(config, *audio, video.empty() ? nullptr : &video);
    const bool fixed_step = o.frames > 0;
    if (auto ok = session->start(0.0, !fixed_step); !ok) {
      log::error("{}", ok.error().describe());
      status = 1;
    }
    const std::set<int> shots(o.screenshot_at.begin(), o.screenshot_at.end());
    float yaw = 0.0f, pitch = 0.0f;
    int mode_index = int(config.mode);
    for (int frame = 0; status == 0 && !glfwWindowShouldClose(w.window()); ++frame) {
      if (fixed_step && frame >= o.frames) break;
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
      if (ImGui::SliderFloat("s", &position, 0.0f, float(session->duration()), "%.2f")) restart = true;
      const char* modes[] = {"audio", "video", "joint"};
      if (ImGui::Combo("mode", &mode_index, modes, video.empty() ? 1 : 3)) {
        config.mode = runtime::Mode(mode_index);
        session = std::make_unique<Session>(config, *audio, video.empty() ? nullptr : &video);
        restart = true;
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
  app.add_option("--avatar", o.avatar, "glTF avatar with ARKit-named morph targets (default: the reference head)");
  app.add_option("--width", o.width, "window width")->capture_default_str();
  app.add_option("--height", o.height, "window height")->capture_default_str();
  app.add_option("--frames", o.frames, "run this many frames at a fixed step of one frame's audio each, then exit");
  app.add_option("--screenshot-at", o.screenshot_at, "frames to write as PNG (with --frames)")->delimiter(',');
  app.add_option("--screenshot-prefix", o.screenshot_prefix, "screenshots go to PREFIX_<frame>.png")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return persona::viewer::run(o);
}

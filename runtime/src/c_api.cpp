// The C API over persona::runtime::Runtime. Handles are numbers, never addresses: a destroyed or made-up
// handle is looked up, not dereferenced, so it is refused instead of crashing the host. Each call holds
// its runtime alive while it runs, so destroying it on another thread waits for no one and frees it
// when the last call returns.
#include "persona/persona.h"

#include <cstring>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <type_traits>
#include <unordered_map>

#include <glm/gtc/type_ptr.hpp>

#include "persona/runtime/runtime.h"

namespace {

using persona::Error;
using persona::ErrorCode;
using persona::runtime::Runtime;

thread_local std::string t_last_error;

struct Registry {
  std::mutex mutex;
  std::unordered_map<std::uintptr_t, std::shared_ptr<Runtime>> live;
  std::uintptr_t next = 1;
};

Registry& registry() {
  static Registry* r = new Registry;  // never destroyed: a host's static destructors may still call in
  return *r;
}

persona_status status_of(ErrorCode code) {
  switch (code) {
    case ErrorCode::invalid_argument: return PERSONA_ERROR_INVALID_ARGUMENT;
    case ErrorCode::io: return PERSONA_ERROR_IO;
    case ErrorCode::invalid_data: return PERSONA_ERROR_INVALID_DATA;
    case ErrorCode::unsupported: return PERSONA_ERROR_UNSUPPORTED;
    case ErrorCode::device: return PERSONA_ERROR_DEVICE;
    case ErrorCode::not_found: return PERSONA_ERROR_NOT_FOUND;
    case ErrorCode::internal: return PERSONA_ERROR_INTERNAL;
  }
  return PERSONA_ERROR_INTERNAL;
}

persona_status failed(persona_status status, std::string message) {
  t_last_error = std::move(message);
  return status;
}

persona_status failed(const Error& error) { return failed(status_of(error.code), error.describe()); }

persona_status succeeded() {
  t_last_error.clear();
  return PERSONA_OK;
}

persona_status from(const persona::Result<void>& r) { return r ? succeeded() : failed(r.error()); }

std::shared_ptr<Runtime> find(persona_runtime* handle) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  auto it = r.live.find(reinterpret_cast<std::uintptr_t>(handle));
  return it == r.live.end() ? nullptr : it->second;
}

persona_status invalid_handle(const char* function) {
  return failed(PERSONA_ERROR_INVALID_HANDLE,
                std::string(function) + ": the handle is null, destroyed or was never created");
}

// Runs `body` on the handle's runtime, turning anything thrown into an error status.
template <class F>
persona_status with_runtime(persona_runtime* handle, const char* function, F&& body) {
  try {
    auto runtime = find(handle);
    if (!runtime) return invalid_handle(function);
    return body(*runtime);
  } catch (const std::exception& e) {
    return failed(PERSONA_ERROR_INTERNAL, std::string(function) + ": " + e.what());
  } catch (...) {
    return failed(PERSONA_ERROR_INTERNAL, std::string(function) + ": unknown failure");
  }
}

persona::runtime::Mode mode_of(persona_mode m) {
  switch (m) {
    case PERSONA_MODE_VIDEO: return persona::runtime::Mode::video;
    case PERSONA_MODE_JOINT: return persona::runtime::Mode::joint;
    default: return persona::runtime::Mode::audio;
  }
}

glm::mat4 matrix(const float* m) { return glm::make_mat4(m); }

// Both sample types: the pointer and counts checked here, the rest by Runtime::push_audio.
template <class Sample>
persona_status push_audio(persona_runtime* handle, const char* function, const Sample* samples, size_t frames,
                          int rate, int channels, double timestamp_s) {
  return with_runtime(handle, function, [&](Runtime& rt) {
    if (!samples && frames) return failed(PERSONA_ERROR_INVALID_ARGUMENT, std::string(function) + ": null samples");
    if (channels < 1 || channels > 8 || frames > (std::size_t(1) << 28))
      return failed(PERSONA_ERROR_INVALID_ARGUMENT, std::string(function) + ": absurd channel or frame count");
    const std::span<const Sample> interleaved{samples, frames * std::size_t(channels)};
    if constexpr (std::is_same_v<Sample, float>)
      return from(rt.push_audio(interleaved, rate, channels, timestamp_s));
    else
      return from(rt.push_audio_s16(interleaved, rate, channels, timestamp_s));
  });
}

}  // namespace

extern "C" {

uint32_t persona_version(void) { return PERSONA_VERSION; }

const char* persona_status_name(persona_status status) {
  switch (status) {
    case PERSONA_OK: return "ok";
    case PERSONA_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case PERSONA_ERROR_IO: return "i/o error";
    case PERSONA_ERROR_INVALID_DATA: return "invalid data";
    case PERSONA_ERROR_UNSUPPORTED: return "unsupported";
    case PERSONA_ERROR_DEVICE: return "device error";
    case PERSONA_ERROR_NOT_FOUND: return "not found";
    case PERSONA_ERROR_INTERNAL: return "internal error";
    case PERSONA_ERROR_INVALID_HANDLE: return "invalid handle";
    case PERSONA_NOT_READY: return "not ready";
  }
  return "unknown status";
}

const char* persona_last_error(void) { return t_last_error.c_str(); }

const char* persona_unit_name(int index) {
  if (index < 0 || index >= PERSONA_NUM_UNITS) return nullptr;
  return persona::unit_names()[std::size_t(index)].data();
}

const char* persona_arkit_name(int index) {
  if (index < 0 || index >= PERSONA_NUM_ARKIT) return nullptr;
  return persona::arkit_names()[std::size_t(index)].data();
}

void persona_config_init(persona_config* config) {
  if (!config) return;
  std::memset(config, 0, sizeof(*config));
  config->struct_size = sizeof(persona_config);
  config->mode = PERSONA_MODE_AUDIO;
  config->fps = 30.0;
  config->latency_budget_s = 0.2;
  config->rendering = PERSONA_RENDER_OFFSCREEN;
  config->validation = persona::validation_requested_by_env() ? 1 : 0;
}

persona_status persona_create(const persona_config* config, persona_runtime** out) {
  try {
    if (!config || !out) return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_create: null config or output");
    *out = nullptr;
    if (config->struct_size != sizeof(persona_config))
      return failed(PERSONA_ERROR_INVALID_ARGUMENT,
                    "persona_create: config.struct_size is not sizeof(persona_config) (call persona_config_init)");
    if (config->mode < PERSONA_MODE_AUDIO || config->mode > PERSONA_MODE_JOINT)
      return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_create: unknown mode");
    if (config->rendering < PERSONA_RENDER_NONE || config->rendering > PERSONA_RENDER_HOST_DEVICE)
      return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_create: unknown rendering");
    persona::runtime::RuntimeConfig c;
    c.mode = mode_of(config->mode);
    c.fps = config->fps;
    c.latency_budget_s = config->latency_budget_s;
    if (config->script) c.script = config->script;
    c.rendering = config->rendering == PERSONA_RENDER_NONE        ? persona::runtime::Rendering::none
                  : config->rendering == PERSONA_RENDER_OFFSCREEN ? persona::runtime::Rendering::offscreen
                                                                  : persona::runtime::Rendering::host_device;
    if (config->host) {
      const persona_host_device& h = *config->host;
      c.host = persona::HostDevice{h.instance, h.physical_device, h.device, h.queue_family, h.queue,
                                   h.get_instance_proc_addr, h.get_device_proc_addr};
    }
    c.validation = config->validation != 0;
    if (config->avatar_path) c.data.avatar = config->avatar_path;
    if (config->data_dir) c.data_dir = config->data_dir;
    if (config->speech_model_dir) c.speech.model_dir = config->speech_model_dir;
    auto runtime = Runtime::create(c);
    if (!runtime) return failed(runtime.error());
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    const std::uintptr_t id = r.next++;
    r.live.emplace(id, std::shared_ptr<Runtime>(std::move(*runtime)));
    *out = reinterpret_cast<persona_runtime*>(id);
    return succeeded();
  } catch (const std::exception& e) {
    return failed(PERSONA_ERROR_INTERNAL, std::string("persona_create: ") + e.what());
  }
}

persona_status persona_destroy(persona_runtime* handle) {
  std::shared_ptr<Runtime> runtime;
  {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    auto it = r.live.find(reinterpret_cast<std::uintptr_t>(handle));
    if (it == r.live.end()) return invalid_handle("persona_destroy");
    runtime = std::move(it->second);
    r.live.erase(it);
  }
  runtime.reset();  // joins the worker here, unless a call on another thread still holds it
  return succeeded();
}

persona_status persona_push_audio_f32(persona_runtime* handle, const float* samples, size_t frames, int rate,
                                      int channels, double timestamp_s) {
  return push_audio(handle, "persona_push_audio_f32", samples, frames, rate, channels, timestamp_s);
}

persona_status persona_push_audio_s16(persona_runtime* handle, const int16_t* samples, size_t frames, int rate,
                                      int channels, double timestamp_s) {
  return push_audio(handle, "persona_push_audio_s16", samples, frames, rate, channels, timestamp_s);
}

persona_status persona_push_video_frame(persona_runtime* handle, const uint8_t* pixels, size_t size, int width,
                                        int height, size_t stride, persona_pixel_format format, double timestamp_s) {
  return with_runtime(handle, "persona_push_video_frame", [&](Runtime& rt) {
    if (format < PERSONA_PIXELS_RGB8 || format > PERSONA_PIXELS_GREY8)
      return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_push_video_frame: unknown pixel format");
    persona::HostImage image;
    image.data = pixels;
    image.size = size;
    image.width = width;
    image.height = height;
    image.stride = stride;
    image.format = static_cast<persona::PixelFormat>(format);
    return from(rt.push_frame(image, timestamp_s));
  });
}

persona_status persona_begin_line(persona_runtime* handle, const char* script) {
  return with_runtime(handle, "persona_begin_line",
                      [&](Runtime& rt) { return from(rt.begin_line(script ? std::string(script) : std::string())); });
}

persona_status persona_finish(persona_runtime* handle) {
  return with_runtime(handle, "persona_finish", [&](Runtime& rt) { return from(rt.finish()); });
}

persona_status persona_wait_idle(persona_runtime* handle, double timeout_s) {
  return with_runtime(handle, "persona_wait_idle", [&](Runtime& rt) {
    if (!(timeout_s >= 0.0)) return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_wait_idle: negative timeout");
    return rt.wait_idle(timeout_s) ? succeeded()
                                   : failed(PERSONA_NOT_READY, "persona_wait_idle: the worker is still busy");
  });
}

persona_status persona_get_face(persona_runtime* handle, persona_face_state* out) {
  return with_runtime(handle, "persona_get_face", [&](Runtime& rt) {
    if (!out) return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_get_face: null output");
    const auto s = rt.latest();
    if (!s) return failed(PERSONA_NOT_READY, "persona_get_face: no face state yet");
    out->time_s = s->face.time_s;
    out->sequence = s->sequence;
    out->latency_s = s->latency_s;
    std::copy(s->face.units.begin(), s->face.units.end(), out->units);
    std::copy(s->arkit.begin(), s->arkit.end(), out->arkit);
    std::copy(s->face.pose.rotation.begin(), s->face.pose.rotation.end(), out->head_rotation);
    std::copy(s->face.pose.translation.begin(), s->face.pose.translation.end(), out->head_translation);
    out->has_pose = s->face.has_pose ? 1 : 0;
    return succeeded();
  });
}

persona_status persona_get_stats(persona_runtime* handle, persona_stats* out) {
  return with_runtime(handle, "persona_get_stats", [&](Runtime& rt) {
    if (!out) return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_get_stats: null output");
    const auto s = rt.stats();
    *out = persona_stats{s.audio_chunks,     s.audio_seconds,  s.frames_pushed, s.frames_dropped,
                         s.states_published, s.tracker_errors, s.idle ? 1 : 0};
    return succeeded();
  });
}

persona_status persona_get_tracker_error(persona_runtime* handle, persona_status* status, char* message,
                                         size_t capacity) {
  return with_runtime(handle, "persona_get_tracker_error", [&](Runtime& rt) {
    if (!status) return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_get_tracker_error: null status");
    if (!message && capacity)
      return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_get_tracker_error: null message with a capacity");
    const auto e = rt.tracker_error();
    *status = e ? status_of(e->code) : PERSONA_OK;
    if (capacity) {
      const std::string text = e ? e->describe() : std::string();
      const std::size_t n = std::min(text.size(), capacity - 1);
      std::memcpy(message, text.data(), n);
      message[n] = '\0';
    }
    return succeeded();
  });
}

persona_status persona_record(persona_runtime* handle, VkCommandBuffer cmd, const persona_record_target* target,
                              const float view[16], const float projection[16]) {
  return with_runtime(handle, "persona_record", [&](Runtime& rt) {
    if (!target || !view || !projection)
      return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_record: null target or matrix");
    persona::RecordTarget t;
    t.color_view = target->color_view;
    t.color_format = target->color_format;
    t.depth_view = target->depth_view;
    t.depth_format = target->depth_format;
    t.width = target->width;
    t.height = target->height;
    t.clear = target->clear != 0;
    t.clear_color = glm::vec4(target->clear_color[0], target->clear_color[1], target->clear_color[2],
                              target->clear_color[3]);
    persona::Camera camera;
    camera.view = matrix(view);
    camera.projection = matrix(projection);
    return from(rt.record(cmd, t, camera));
  });
}

persona_status persona_render_offscreen(persona_runtime* handle, uint32_t width, uint32_t height, float yaw_deg,
                                        float pitch_deg, uint8_t* rgba, size_t size) {
  return with_runtime(handle, "persona_render_offscreen", [&](Runtime& rt) {
    if (!rgba) return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_render_offscreen: null output");
    if (width == 0 || height == 0 || width > 8192 || height > 8192)
      return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_render_offscreen: the size must be 1 to 8192 a side");
    if (size < std::size_t(width) * height * 4)
      return failed(PERSONA_ERROR_INVALID_ARGUMENT, "persona_render_offscreen: the output is smaller than width * height * 4");
    persona::RenderView view;
    view.width = width;
    view.height = height;
    view.yaw_deg = yaw_deg;
    view.pitch_deg = pitch_deg;
    auto image = rt.render(view);
    if (!image) return failed(image.error());
    std::memcpy(rgba, image->rgba8.data(), image->rgba8.size());
    return succeeded();
  });
}

}  // extern "C"

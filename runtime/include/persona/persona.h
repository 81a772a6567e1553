/* persona's C API: a game engine's face animation from speech audio and face video, rendered with Vulkan.
 *
 *   persona_config config;
 *   persona_config_init(&config);            config.mode = PERSONA_MODE_AUDIO; ...
 *   persona_runtime* rt;
 *   if (persona_create(&config, &rt) != PERSONA_OK) puts(persona_last_error());
 *   persona_push_audio_s16(rt, samples, frames, 48000, 2, timestamp);   any thread, as audio arrives
 *   persona_face_state face;
 *   if (persona_get_face(rt, &face) == PERSONA_OK) ...                  any thread, never blocks
 *   persona_record(rt, cmd, &target, view, projection);                 the render thread
 *   persona_destroy(rt);
 *
 * Rules: every function returns a persona_status; on failure persona_last_error() gives the calling
 * thread's message. Outputs belong to the caller. Nothing here throws, aborts or keeps a pointer the
 * caller passed. A destroyed (or never created) handle is refused with PERSONA_ERROR_INVALID_HANDLE. */
#ifndef PERSONA_PERSONA_H
#define PERSONA_PERSONA_H

#include <stddef.h>
#include <stdint.h>
#include <vulkan/vulkan.h>

#if defined(__GNUC__)
#define PERSONA_API __attribute__((visibility("default")))
#else
#define PERSONA_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define PERSONA_VERSION_MAJOR 0
#define PERSONA_VERSION_MINOR 1
#define PERSONA_VERSION_PATCH 0
/* major << 16 | minor << 8 | patch */
#define PERSONA_VERSION ((PERSONA_VERSION_MAJOR << 16) | (PERSONA_VERSION_MINOR << 8) | PERSONA_VERSION_PATCH)

#define PERSONA_NUM_UNITS 46 /* the FACS unit coefficients */
#define PERSONA_NUM_ARKIT 52 /* the ARKit blendshape weights */

typedef enum persona_status {
  PERSONA_OK = 0,
  PERSONA_ERROR_INVALID_ARGUMENT = 1, /* a caller's mistake: null pointer, size, order of timestamps */
  PERSONA_ERROR_IO = 2,               /* a file could not be read */
  PERSONA_ERROR_INVALID_DATA = 3,     /* malformed input: an avatar, samples that are not numbers */
  PERSONA_ERROR_UNSUPPORTED = 4,      /* valid, but not in this mode or build */
  PERSONA_ERROR_DEVICE = 5,           /* Vulkan: no device, a call failed */
  PERSONA_ERROR_NOT_FOUND = 6,        /* a data or model file is missing */
  PERSONA_ERROR_INTERNAL = 7,         /* a bug in persona */
  PERSONA_ERROR_INVALID_HANDLE = 8,   /* null, destroyed or never created */
  PERSONA_NOT_READY = 9               /* nothing yet: no face state has been made */
} persona_status;

typedef enum persona_mode {
  PERSONA_MODE_AUDIO = 0, /* the speech alone moves the face */
  PERSONA_MODE_VIDEO = 1, /* the face video's landmarks */
  PERSONA_MODE_JOINT = 2  /* both: video frames solved with the speech's phones */
} persona_mode;

typedef enum persona_rendering {
  PERSONA_RENDER_NONE = 0,        /* tracking only, no Vulkan */
  PERSONA_RENDER_OFFSCREEN = 1,   /* persona's own device: persona_render_offscreen */
  PERSONA_RENDER_HOST_DEVICE = 2  /* the host's device: persona_record into the host's command buffers */
} persona_rendering;

typedef enum persona_pixel_format {
  PERSONA_PIXELS_RGB8 = 0,
  PERSONA_PIXELS_BGR8 = 1,
  PERSONA_PIXELS_RGBA8 = 2,
  PERSONA_PIXELS_GREY8 = 3
} persona_pixel_format;

/* A device the host owns: its queue supports graphics and compute, and the device was made with
 * Vulkan 1.3's dynamicRendering enabled. */
typedef struct persona_host_device {
  VkInstance instance;
  VkPhysicalDevice physical_device;
  VkDevice device;
  uint32_t queue_family;
  VkQueue queue;
  PFN_vkGetInstanceProcAddr get_instance_proc_addr;
  PFN_vkGetDeviceProcAddr get_device_proc_addr;
} persona_host_device;

typedef struct persona_config {
  uint32_t struct_size;            /* sizeof(persona_config): set by persona_config_init */
  persona_mode mode;
  double fps;                      /* face states per second in audio mode (30) */
  double latency_budget_s;         /* from a sample's arrival to its effect on the weights (0.2) */
  const char* script;              /* the line being spoken, UTF-8; NULL: none */
  persona_rendering rendering;     /* PERSONA_RENDER_OFFSCREEN */
  const persona_host_device* host; /* PERSONA_RENDER_HOST_DEVICE: copied at creation */
  int validation;                  /* own device: Vulkan validation layers (default: $PERSONA_VALIDATION=1) */
  const char* avatar_path;         /* glTF 2.0 with ARKit-named morph targets; NULL: the reference head */
  const char* data_dir;            /* persona's data (phoneme map, face model); NULL: the installed one */
  const char* speech_model_dir;    /* PocketSphinx en-us folder; NULL: the packaged one */
} persona_config;

typedef struct persona_face_state {
  double time_s;                        /* on the host clock of the pushed timestamps */
  uint64_t sequence;                    /* 1 for the first state, one more for each after */
  double latency_s;                     /* from its input's arrival to its publication */
  float units[PERSONA_NUM_UNITS];       /* FACS unit coefficients in [0, 1] (persona_unit_name) */
  float arkit[PERSONA_NUM_ARKIT];       /* ARKit weights in [0, 1] (persona_arkit_name) */
  float head_rotation[4];               /* unit quaternion x, y, z, w, camera frame */
  float head_translation[3];            /* metres, camera frame: x right, y up, z toward the viewer */
  int has_pose;                         /* 0: no video, the head is not moved */
} persona_face_state;

typedef struct persona_stats {
  uint64_t audio_chunks;
  double audio_seconds;
  uint64_t frames_pushed;
  uint64_t frames_dropped;   /* replaced by a newer frame before tracking took them */
  uint64_t states_published;
  uint64_t tracker_errors;   /* failures inside the worker; persona_get_tracker_error gives the last */
  int idle;                  /* everything pushed so far has been consumed */
} persona_stats;

/* Where persona_record draws: colour in COLOR_ATTACHMENT_OPTIMAL and depth in DEPTH_ATTACHMENT_OPTIMAL
 * on entry, left so; the caller orders other uses of the two images. */
typedef struct persona_record_target {
  VkImageView color_view;
  VkFormat color_format;
  VkImageView depth_view;
  VkFormat depth_format;
  uint32_t width;
  uint32_t height;
  int clear;               /* clear colour and depth first */
  float clear_color[4];    /* linear RGBA */
} persona_record_target;

typedef struct persona_runtime persona_runtime;

PERSONA_API uint32_t persona_version(void);
PERSONA_API const char* persona_status_name(persona_status status);
/* The calling thread's last failure message ("" when its last call succeeded); valid until its next call. */
PERSONA_API const char* persona_last_error(void);
PERSONA_API const char* persona_unit_name(int index);  /* NULL outside [0, PERSONA_NUM_UNITS) */
PERSONA_API const char* persona_arkit_name(int index); /* NULL outside [0, PERSONA_NUM_ARKIT) */

PERSONA_API void persona_config_init(persona_config* config);
/* Loads the models and the avatar and starts the worker thread (a second or two). */
PERSONA_API persona_status persona_create(const persona_config* config, persona_runtime** out);
/* Stops the worker (waits for the chunk in hand) and frees everything; calls on other threads that are
 * inside persona with this handle finish first. */
PERSONA_API persona_status persona_destroy(persona_runtime* runtime);

/* Audio as it arrives: `frames` frames of `channels` interleaved samples at `rate` Hz; `timestamp_s` is
 * the first frame's host time. Rate and channels are fixed by the first push. Any thread. */
PERSONA_API persona_status persona_push_audio_f32(persona_runtime* runtime, const float* samples, size_t frames,
                                                  int rate, int channels, double timestamp_s);
PERSONA_API persona_status persona_push_audio_s16(persona_runtime* runtime, const int16_t* samples, size_t frames,
                                                  int rate, int channels, double timestamp_s);
/* A video frame: `height` rows `stride` bytes apart (0: packed), `size` bytes in all. Any thread. */
PERSONA_API persona_status persona_push_video_frame(persona_runtime* runtime, const uint8_t* pixels, size_t size,
                                                    int width, int height, size_t stride,
                                                    persona_pixel_format format, double timestamp_s);
/* A new line on the live stream: the audio pushed after this call follows `script` (UTF-8; NULL or "":
 * phones decoded freely). Call it in the pause between lines. A script with no word to pronounce is
 * reported by persona_get_tracker_error and the line before goes on. Any thread. */
PERSONA_API persona_status persona_begin_line(persona_runtime* runtime, const char* script);
/* The end of the stream: the last frames are made (the mouth comes to rest). Later pushes are refused. */
PERSONA_API persona_status persona_finish(persona_runtime* runtime);
/* Waits until everything pushed so far is consumed, at most `timeout_s`: PERSONA_NOT_READY on timeout. */
PERSONA_API persona_status persona_wait_idle(persona_runtime* runtime, double timeout_s);

/* The newest face state, never blocking on tracking: PERSONA_NOT_READY before the first. Any thread. */
PERSONA_API persona_status persona_get_face(persona_runtime* runtime, persona_face_state* out);
PERSONA_API persona_status persona_get_stats(persona_runtime* runtime, persona_stats* out);
/* The last failure inside the worker (PERSONA_OK when none): its status, and its message copied into
 * `message` (`capacity` bytes, NUL-terminated, cut when longer; NULL with 0 to skip it). */
PERSONA_API persona_status persona_get_tracker_error(persona_runtime* runtime, persona_status* status, char* message,
                                                     size_t capacity);

/* Rendering, from one thread at a time. `view` and `projection`: column-major 4x4, Vulkan clip space
 * (y down, depth 0..1). Records the avatar in the newest state into `cmd` (recording, outside a
 * render pass); never submits. */
PERSONA_API persona_status persona_record(persona_runtime* runtime, VkCommandBuffer cmd,
                                          const persona_record_target* target, const float view[16],
                                          const float projection[16]);
/* Own device: the avatar's face in the newest state, `width` x `height` RGBA8 (sRGB), top row first, into
 * `rgba` (`size` >= width * height * 4 bytes); yaw and pitch in degrees orbit the camera. */
PERSONA_API persona_status persona_render_offscreen(persona_runtime* runtime, uint32_t width, uint32_t height,
                                                    float yaw_deg, float pitch_deg, uint8_t* rgba, size_t size);

#ifdef __cplusplus
}
#endif

#endif /* PERSONA_PERSONA_H */

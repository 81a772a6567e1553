// The C API (persona.h) through libpersona.so: what a host in C sees. Every misuse is refused with a
// status and a message, never a crash.
#include "persona/persona.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "persona/tracker/synth.h"

namespace {

persona_config audio_config() {
  persona_config c;
  persona_config_init(&c);
  c.mode = PERSONA_MODE_AUDIO;
  c.rendering = PERSONA_RENDER_NONE;
  return c;
}

TEST(CApi, SaysItsVersionAndNames) {
  EXPECT_EQ(persona_version(), uint32_t(PERSONA_VERSION));
  EXPECT_STREQ(persona_arkit_name(0), "browDownLeft");
  EXPECT_EQ(persona_arkit_name(PERSONA_NUM_ARKIT), nullptr);
  EXPECT_EQ(persona_arkit_name(-1), nullptr);
  EXPECT_NE(persona_unit_name(PERSONA_NUM_UNITS - 1), nullptr);
  EXPECT_EQ(persona_unit_name(PERSONA_NUM_UNITS), nullptr);
  EXPECT_STREQ(persona_status_name(PERSONA_ERROR_INVALID_HANDLE), "invalid handle");
}

TEST(CApi, RefusesNullsBadHandlesAndAbsurdSizes) {
  persona_runtime* rt = nullptr;
  EXPECT_EQ(persona_create(nullptr, &rt), PERSONA_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(persona_last_error()), "");
  persona_config c = audio_config();
  EXPECT_EQ(persona_create(&c, nullptr), PERSONA_ERROR_INVALID_ARGUMENT);
  c.struct_size = 12;
  EXPECT_EQ(persona_create(&c, &rt), PERSONA_ERROR_INVALID_ARGUMENT) << "a config from another version";
  EXPECT_NE(std::string(persona_last_error()).find("struct_size"), std::string::npos);
  c = audio_config();
  c.mode = static_cast<persona_mode>(7);
  EXPECT_EQ(persona_create(&c, &rt), PERSONA_ERROR_INVALID_ARGUMENT);
  c = audio_config();
  c.fps = -1;
  EXPECT_EQ(persona_create(&c, &rt), PERSONA_ERROR_INVALID_ARGUMENT);
  c = audio_config();
  c.avatar_path = "/nonexistent/avatar.glb";
  c.rendering = PERSONA_RENDER_OFFSCREEN;
  EXPECT_EQ(persona_create(&c, &rt), PERSONA_ERROR_NOT_FOUND);
  EXPECT_NE(std::string(persona_last_error()).find("/nonexistent/avatar.glb"), std::string::npos);

  // Handles that were never made.
  persona_face_state face;
  EXPECT_EQ(persona_get_face(nullptr, &face), PERSONA_ERROR_INVALID_HANDLE);
  EXPECT_EQ(persona_get_face(reinterpret_cast<persona_runtime*>(0xdeadbeef), &face), PERSONA_ERROR_INVALID_HANDLE);
  EXPECT_EQ(persona_destroy(nullptr), PERSONA_ERROR_INVALID_HANDLE);

  c = audio_config();
  ASSERT_EQ(persona_create(&c, &rt), PERSONA_OK) << persona_last_error();
  EXPECT_STREQ(persona_last_error(), "");
  EXPECT_EQ(persona_get_face(rt, &face), PERSONA_NOT_READY) << "nothing pushed yet";
  EXPECT_EQ(persona_get_face(rt, nullptr), PERSONA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(persona_push_audio_f32(rt, nullptr, 160, 16000, 1, 0.0), PERSONA_ERROR_INVALID_ARGUMENT);
  std::vector<float> samples(160, 0.0f);
  EXPECT_EQ(persona_push_audio_f32(rt, samples.data(), size_t(1) << 40, 16000, 1, 0.0), PERSONA_ERROR_INVALID_ARGUMENT)
      << "a frame count no buffer has";
  EXPECT_EQ(persona_push_audio_f32(rt, samples.data(), 160, 16000, 1000, 0.0), PERSONA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(persona_push_audio_f32(rt, samples.data(), 160, -5, 1, 0.0), PERSONA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(persona_push_audio_f32(rt, samples.data(), 160, 16000, 1, 1.0), PERSONA_OK);
  EXPECT_EQ(persona_push_audio_f32(rt, samples.data(), 160, 16000, 1, 1.0), PERSONA_ERROR_INVALID_ARGUMENT)
      << "a duplicate timestamp";
  EXPECT_EQ(persona_push_audio_f32(rt, samples.data(), 160, 16000, 1, 0.5), PERSONA_ERROR_INVALID_ARGUMENT)
      << "out of order";
  EXPECT_EQ(persona_push_video_frame(rt, nullptr, 0, 0, 0, 0, PERSONA_PIXELS_RGB8, 0.0), PERSONA_ERROR_UNSUPPORTED)
      << "audio mode";
  EXPECT_EQ(persona_wait_idle(rt, -1.0), PERSONA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(persona_begin_line(rt, nullptr), PERSONA_OK) << "a new line without a script: phones decoded freely";
  persona_status status = PERSONA_ERROR_INTERNAL;
  char message[8];
  EXPECT_EQ(persona_get_tracker_error(rt, &status, nullptr, 8), PERSONA_ERROR_INVALID_ARGUMENT);
  ASSERT_EQ(persona_get_tracker_error(rt, &status, message, sizeof message), PERSONA_OK);
  EXPECT_EQ(status, PERSONA_OK);
  EXPECT_STREQ(message, "");
  uint8_t rgba[16];
  EXPECT_EQ(persona_render_offscreen(rt, 2, 2, 0, 0, rgba, sizeof rgba), PERSONA_ERROR_UNSUPPORTED)
      << "made without rendering";
  persona_stats stats;
  ASSERT_EQ(persona_get_stats(rt, &stats), PERSONA_OK);
  EXPECT_EQ(stats.audio_chunks, 1u);

  ASSERT_EQ(persona_destroy(rt), PERSONA_OK);
  EXPECT_EQ(persona_push_audio_f32(rt, samples.data(), 160, 16000, 1, 1.01), PERSONA_ERROR_INVALID_HANDLE)
      << "pushing after destroy";
  EXPECT_EQ(persona_get_face(rt, &face), PERSONA_ERROR_INVALID_HANDLE);
  EXPECT_EQ(persona_begin_line(rt, "A new line."), PERSONA_ERROR_INVALID_HANDLE);
  EXPECT_EQ(persona_destroy(rt), PERSONA_ERROR_INVALID_HANDLE) << "destroyed twice";
}

// A line through the C API as a host feeds it: 16-bit stereo at 44.1 kHz in 10 ms chunks; the face state
// comes back with its weights, the tracker's errors are readable, and the handle's messages long ones cut.
TEST(CApi, ALineInTenMillisecondChunksGivesFaceStates) {
  auto u = persona::synth::synthesize("Open the door slowly.", "kal16", 44100);
  ASSERT_TRUE(u) << u.error().describe();
  std::vector<int16_t> pcm(u->samples.size() * 2);
  for (std::size_t i = 0; i < u->samples.size(); ++i)
    pcm[2 * i] = pcm[2 * i + 1] = int16_t(std::lround(std::fmax(-1.0, std::fmin(1.0, u->samples[i])) * 32767.0));
  persona_config c = audio_config();
  c.script = "Open the door slowly.";
  persona_runtime* rt = nullptr;
  ASSERT_EQ(persona_create(&c, &rt), PERSONA_OK) << persona_last_error();
  const size_t chunk = 441;
  float max_jaw = 0.0f;
  persona_face_state face;
  for (size_t f = 0; f < u->samples.size(); f += chunk) {
    const size_t n = std::min(chunk, u->samples.size() - f);
    ASSERT_EQ(persona_push_audio_s16(rt, pcm.data() + 2 * f, n, 44100, 2, 3.0 + double(f) / 44100.0), PERSONA_OK)
        << persona_last_error();
    if ((f / chunk) % 10 != 9) continue;
    ASSERT_EQ(persona_wait_idle(rt, 30.0), PERSONA_OK);
    if (persona_get_face(rt, &face) == PERSONA_OK) max_jaw = std::fmax(max_jaw, face.arkit[24]);
  }
  ASSERT_STREQ(persona_arkit_name(24), "jawOpen");
  ASSERT_EQ(persona_finish(rt), PERSONA_OK);
  ASSERT_EQ(persona_wait_idle(rt, 30.0), PERSONA_OK);
  ASSERT_EQ(persona_get_face(rt, &face), PERSONA_OK);
  persona_stats stats;
  ASSERT_EQ(persona_get_stats(rt, &stats), PERSONA_OK);
  EXPECT_EQ(face.sequence, stats.states_published);
  EXPECT_EQ(stats.states_published, uint64_t(std::ceil(u->duration() * 30.0 - 1e-9)));
  EXPECT_NEAR(face.time_s, 3.0 + double(stats.states_published - 1) / 30.0, 1e-9);
  EXPECT_EQ(face.has_pose, 0);
  EXPECT_GT(max_jaw, 0.1f) << "the jaw moved while the line was pushed";
  EXPECT_EQ(stats.tracker_errors, 0u);
  EXPECT_EQ(persona_push_audio_s16(rt, pcm.data(), 1, 44100, 2, 100.0), PERSONA_ERROR_INVALID_ARGUMENT)
      << "after the end of the stream";
  EXPECT_EQ(persona_begin_line(rt, "Close it again."), PERSONA_ERROR_INVALID_ARGUMENT) << "a new line after the end";
  ASSERT_EQ(persona_destroy(rt), PERSONA_OK);
}

}  // namespace

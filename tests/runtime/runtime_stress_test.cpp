// Threads racing on one runtime through the C API, built under ThreadSanitizer by scripts/test.sh: three
// threads push audio chunks taken from one counter (so some arrive out of order and are refused), one
// pushes video frames, one polls the face and the stats, one renders; then the runtime is destroyed while
// the worker is busy and the pushers are still pushing.
#include "persona/persona.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "persona/tracker/synth.h"

namespace {

constexpr int kRate = 16000;
constexpr std::size_t kChunk = 160;  // 10 ms

std::vector<float> speech(double seconds) {
  auto u = persona::synth::synthesize("We will meet again at the harbour when the tide turns.", "slt", kRate);
  if (!u) throw persona::Exception(u.error());
  std::vector<float> out;
  while (double(out.size()) < seconds * kRate) out.insert(out.end(), u->samples.begin(), u->samples.end());
  out.resize(std::size_t(seconds * kRate) / kChunk * kChunk);
  return out;
}

struct Counts {
  std::atomic<long> accepted{0}, refused{0}, other{0}, polls{0}, renders{0}, frames{0}, backwards{0};
};

void push_audio(persona_runtime* rt, const std::vector<float>& audio, std::atomic<std::size_t>& next, Counts& c,
                const std::atomic<bool>& stop) {
  while (!stop) {
    const std::size_t k = next.fetch_add(1);
    if ((k + 1) * kChunk > audio.size()) return;
    const persona_status s =
        persona_push_audio_f32(rt, audio.data() + k * kChunk, kChunk, kRate, 1, double(k * kChunk) / kRate);
    if (s == PERSONA_OK) c.accepted++;
    else if (s == PERSONA_ERROR_INVALID_ARGUMENT || s == PERSONA_ERROR_INVALID_HANDLE) c.refused++;
    else c.other++;
  }
}

TEST(RuntimeStress, ThreadsPushPollAndRenderWhileTheWorkerTracks) {
  const std::vector<float> audio = speech(20.0);
  persona_config config;
  persona_config_init(&config);
  config.mode = PERSONA_MODE_JOINT;
  config.rendering = PERSONA_RENDER_OFFSCREEN;
  persona_runtime* rt = nullptr;
  ASSERT_EQ(persona_create(&config, &rt), PERSONA_OK) << persona_last_error();

  Counts c;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int i = 0; i < 3; ++i) threads.emplace_back([&] { push_audio(rt, audio, next, c, stop); });
  threads.emplace_back([&] {  // video frames at 30 fps on the audio's clock
    std::vector<uint8_t> grey(96 * 72, 90);
    for (int f = 0; !stop && f < 600; ++f) {
      grey[std::size_t(f) % grey.size()] = uint8_t(f);
      const persona_status s =
          persona_push_video_frame(rt, grey.data(), grey.size(), 96, 72, 0, PERSONA_PIXELS_GREY8, f / 30.0);
      if (s == PERSONA_OK) c.frames++;
      else if (s != PERSONA_ERROR_INVALID_HANDLE) c.other++;
      std::this_thread::yield();
    }
  });
  threads.emplace_back([&] {  // a game thread polling every frame
    uint64_t last = 0;
    persona_face_state face;
    persona_stats stats;
    while (!stop) {
      if (persona_get_face(rt, &face) == PERSONA_OK) {
        if (face.sequence < last) c.backwards++;
        last = face.sequence;
      }
      (void)persona_get_stats(rt, &stats);
      c.polls++;
    }
  });
  threads.emplace_back([&] {  // the render thread
    std::vector<uint8_t> rgba(48 * 48 * 4);
    while (!stop) {
      const persona_status s = persona_render_offscreen(rt, 48, 48, 10.0f, 0.0f, rgba.data(), rgba.size());
      if (s == PERSONA_OK) c.renders++;
      else if (s != PERSONA_ERROR_INVALID_HANDLE) c.other++;
    }
  });

  // Destroy while the worker is busy and every thread is still calling in: once half the audio is pushed
  // and the render thread has drawn a few frames.
  while (next.load() * kChunk < audio.size() / 2 || c.renders.load() < 20)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(persona_destroy(rt), PERSONA_OK);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop = true;
  for (auto& t : threads) t.join();

  EXPECT_GT(c.accepted.load(), 100);
  EXPECT_GT(c.polls.load(), 1000);
  EXPECT_GT(c.renders.load(), 0);
  EXPECT_GT(c.frames.load(), 0);
  EXPECT_EQ(c.backwards.load(), 0) << "the face's sequence never goes back";
  EXPECT_EQ(c.other.load(), 0) << "every failure was a refusal: out of order, or after destroy";
  persona_face_state face;
  EXPECT_EQ(persona_get_face(rt, &face), PERSONA_ERROR_INVALID_HANDLE);
}

// One runtime's whole life, the pushes in order from one thread while others poll: every chunk accepted,
// every state published once, the sequence never going back.
TEST(RuntimeStress, AStreamInOrderWhileOthersPoll) {
  const std::vector<float> audio = speech(6.0);
  persona_config config;
  persona_config_init(&config);
  config.rendering = PERSONA_RENDER_NONE;
  persona_runtime* rt = nullptr;
  ASSERT_EQ(persona_create(&config, &rt), PERSONA_OK) << persona_last_error();
  std::atomic<bool> stop{false};
  std::atomic<long> backwards{0};
  std::vector<std::thread> pollers;
  for (int i = 0; i < 2; ++i)
    pollers.emplace_back([&] {
      uint64_t last = 0;
      persona_face_state face;
      while (!stop)
        if (persona_get_face(rt, &face) == PERSONA_OK) {
          if (face.sequence < last) backwards++;
          last = face.sequence;
        }
    });
  for (std::size_t k = 0; (k + 1) * kChunk <= audio.size(); ++k)
    ASSERT_EQ(persona_push_audio_f32(rt, audio.data() + k * kChunk, kChunk, kRate, 1, double(k * kChunk) / kRate),
              PERSONA_OK)
        << persona_last_error();
  ASSERT_EQ(persona_finish(rt), PERSONA_OK);
  ASSERT_EQ(persona_wait_idle(rt, 120.0), PERSONA_OK);
  stop = true;
  for (auto& t : pollers) t.join();
  persona_stats stats;
  ASSERT_EQ(persona_get_stats(rt, &stats), PERSONA_OK);
  EXPECT_EQ(stats.states_published, uint64_t(std::ceil(double(audio.size()) / kRate * 30.0 - 1e-9)));
  EXPECT_EQ(stats.tracker_errors, 0u);
  EXPECT_EQ(backwards.load(), 0);
  ASSERT_EQ(persona_destroy(rt), PERSONA_OK);
}

}  // namespace

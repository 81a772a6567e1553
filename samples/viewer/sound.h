#pragma once
// The viewer's sound through PortAudio: a clip played on the default output device, and the default
// input device captured (the microphone). Both are mono float at the clip's or the caller's rate;
// PortAudio's callbacks run on its own thread and touch only what is handed over here lock-free.
#include <atomic>
#include <cstddef>
#include <memory>
#include <vector>

#include "persona/core/error.h"

namespace persona::viewer {

// PortAudio for the viewer's life (Pa_Initialize / Pa_Terminate), and its device names for the log.
class SoundSystem {
 public:
  // device: PortAudio would not start (no sound server, no library).
  static Result<std::shared_ptr<SoundSystem>> open();
  ~SoundSystem();
  SoundSystem(const SoundSystem&) = delete;
  SoundSystem& operator=(const SoundSystem&) = delete;

 private:
  SoundSystem() = default;
};

// A clip from a position on the default output device, `delay_s` of silence first (the face trails
// the voice by the runtime's latency; the sound waits for it). Stops when destroyed.
class SoundOutput {
 public:
  // not_found: no output device; device: it would not open.
  static Result<std::unique_ptr<SoundOutput>> play(std::shared_ptr<SoundSystem> system, const std::vector<float>& mono,
                                                   int rate, std::size_t from_sample, double delay_s);
  ~SoundOutput();
  SoundOutput(const SoundOutput&) = delete;
  SoundOutput& operator=(const SoundOutput&) = delete;

  struct Impl;

 private:
  explicit SoundOutput(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The default input device, mono at `rate`. The callback fills a ring of a second; take() empties it.
// A device that delivers faster than real time (ALSA's null device) is held to the wall clock by the
// caller: take(max) takes at most `max` samples and the rest overflows, counted in dropped().
class Microphone {
 public:
  // not_found: no input device; device: it would not open.
  static Result<std::unique_ptr<Microphone>> open(std::shared_ptr<SoundSystem> system, int rate);
  ~Microphone();
  Microphone(const Microphone&) = delete;
  Microphone& operator=(const Microphone&) = delete;

  std::vector<float> take(std::size_t max);
  std::size_t dropped() const;

  struct Impl;

 private:
  explicit Microphone(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace persona::viewer

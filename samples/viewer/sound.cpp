// PortAudio for the viewer (sound.h): callbacks that copy samples and nothing else (no locks, no
// allocation), so that a busy viewer cannot make the sound stutter.
#include "sound.h"

#include <portaudio.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "persona/core/log.h"

namespace persona::viewer {
namespace {

constexpr unsigned long kFramesPerBuffer = 256;

Error pa_error(PaError e, const char* what) { return Error{ErrorCode::device, Pa_GetErrorText(e), what}; }

std::string device_name(PaDeviceIndex device) {
  const PaDeviceInfo* info = Pa_GetDeviceInfo(device);
  return info && info->name ? info->name : "?";
}

// A mono float stream on the default device, input or output, with `callback` and `user`.
Result<PaStream*> open_default(bool input, int rate, PaStreamCallback* callback, void* user) {
  const PaDeviceIndex device = input ? Pa_GetDefaultInputDevice() : Pa_GetDefaultOutputDevice();
  if (device == paNoDevice)
    return Error{ErrorCode::not_found, input ? "no audio input device" : "no audio output device", "PortAudio"};
  PaStreamParameters p{};
  p.device = device;
  p.channelCount = 1;
  p.sampleFormat = paFloat32;
  const PaDeviceInfo* info = Pa_GetDeviceInfo(device);
  p.suggestedLatency = info ? (input ? info->defaultLowInputLatency : info->defaultLowOutputLatency) : 0.05;
  PaStream* stream = nullptr;
  PaError e = Pa_OpenStream(&stream, input ? &p : nullptr, input ? nullptr : &p, rate, kFramesPerBuffer, paClipOff,
                            callback, user);
  if (e != paNoError) return pa_error(e, input ? "opening the audio input" : "opening the audio output");
  if ((e = Pa_StartStream(stream)) != paNoError) {
    Pa_CloseStream(stream);
    return pa_error(e, input ? "starting the audio input" : "starting the audio output");
  }
  log::info("viewer: sound {} on '{}' at {} Hz", input ? "in" : "out", device_name(device), rate);
  return stream;
}

void close(PaStream* stream) {
  if (!stream) return;
  Pa_StopStream(stream);
  Pa_CloseStream(stream);
}

}  // namespace

Result<std::shared_ptr<SoundSystem>> SoundSystem::open() {
  if (const PaError e = Pa_Initialize(); e != paNoError) return pa_error(e, "PortAudio");
  return std::shared_ptr<SoundSystem>(new SoundSystem);
}

SoundSystem::~SoundSystem() { Pa_Terminate(); }

struct SoundOutput::Impl {
  std::shared_ptr<SoundSystem> system;  // outlives the stream
  std::vector<float> samples;           // delay's silence, then the clip from the position
  std::size_t next = 0;                 // the callback's own
  PaStream* stream = nullptr;

  static int fill(const void*, void* out, unsigned long frames, const PaStreamCallbackTimeInfo*,
                  PaStreamCallbackFlags, void* user) {
    auto& self = *static_cast<Impl*>(user);
    auto* o = static_cast<float*>(out);
    const std::size_t n = std::min<std::size_t>(frames, self.samples.size() - self.next);
    std::copy_n(self.samples.begin() + static_cast<std::ptrdiff_t>(self.next), n, o);
    std::fill(o + n, o + frames, 0.0f);
    self.next += n;
    return paContinue;
  }
};

Result<std::unique_ptr<SoundOutput>> SoundOutput::play(std::shared_ptr<SoundSystem> system,
                                                       const std::vector<float>& mono, int rate,
                                                       std::size_t from_sample, double delay_s) {
  auto impl = std::make_unique<Impl>();
  impl->system = std::move(system);
  impl->samples.assign(static_cast<std::size_t>(std::lround(std::max(0.0, delay_s) * rate)), 0.0f);
  if (from_sample < mono.size())
    impl->samples.insert(impl->samples.end(), mono.begin() + static_cast<std::ptrdiff_t>(from_sample), mono.end());
  auto stream = open_default(false, rate, &Impl::fill, impl.get());
  if (!stream) return stream.error();
  impl->stream = *stream;
  return std::unique_ptr<SoundOutput>(new SoundOutput(std::move(impl)));
}

SoundOutput::SoundOutput(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SoundOutput::~SoundOutput() { close(impl_->stream); }

struct Microphone::Impl {
  std::shared_ptr<SoundSystem> system;
  std::vector<float> ring = std::vector<float>(1 << 16);  // a second and more at 16-48 kHz
  std::atomic<std::size_t> written{0}, read{0}, dropped{0};
  PaStream* stream = nullptr;

  static int capture(const void* in, void*, unsigned long frames, const PaStreamCallbackTimeInfo*,
                     PaStreamCallbackFlags, void* user) {
    auto& self = *static_cast<Impl*>(user);
    const auto* samples = static_cast<const float*>(in);
    const std::size_t w = self.written.load(std::memory_order_relaxed);
    const std::size_t room = self.ring.size() - (w - self.read.load(std::memory_order_acquire));
    const std::size_t n = std::min<std::size_t>(frames, room);
    for (std::size_t i = 0; i < n; ++i) self.ring[(w + i) % self.ring.size()] = samples ? samples[i] : 0.0f;
    self.written.store(w + n, std::memory_order_release);
    if (n < frames) self.dropped.fetch_add(frames - n, std::memory_order_relaxed);
    return paContinue;
  }
};

Result<std::unique_ptr<Microphone>> Microphone::open(std::shared_ptr<SoundSystem> system, int rate) {
  auto impl = std::make_unique<Impl>();
  impl->system = std::move(system);
  auto stream = open_default(true, rate, &Impl::capture, impl.get());
  if (!stream) return stream.error();
  impl->stream = *stream;
  return std::unique_ptr<Microphone>(new Microphone(std::move(impl)));
}

Microphone::Microphone(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Microphone::~Microphone() { close(impl_->stream); }

std::vector<float> Microphone::take(std::size_t max) {
  Impl& s = *impl_;
  const std::size_t r = s.read.load(std::memory_order_relaxed);
  const std::size_t w = s.written.load(std::memory_order_acquire);
  const std::size_t n = std::min(max, w - r);
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = s.ring[(r + i) % s.ring.size()];
  // What the caller would not take (a device faster than real time) is dropped, not kept for later.
  s.read.store(w, std::memory_order_release);
  if (w - r > n) s.dropped.fetch_add(w - r - n, std::memory_order_relaxed);
  return out;
}

std::size_t Microphone::dropped() const { return impl_->dropped.load(std::memory_order_relaxed); }

}  // namespace persona::viewer

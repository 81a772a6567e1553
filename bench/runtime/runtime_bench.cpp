// The runtime as a game runs it (docs/perf.md, "Runtime"):
//   latency   a line pushed in 10 ms chunks at real-time pace: from the arrival of the audio at a state's
//             time to the state's publication (median, p99), and the process's CPU per second of audio
//   render    the render thread's frame time (render() at 256x256) with the tracker idle, then with it
//             tracking speech at real-time pace, then flat out: median and p99 of each, and the ratios
//   memory    a long stream pushed as fast as the worker takes it: resident memory every minute of audio
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "persona/core/log.h"
#include "persona/runtime/runtime.h"
#include "persona/tracker/synth.h"

using namespace persona;
using namespace persona::runtime;
using Clock = std::chrono::steady_clock;

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

std::vector<float> speech(double seconds) {
  const char* lines[] = {"Bring the map to the old harbour before dark.",
                         "We will meet again when the tide turns and the boats come home.",
                         "Nobody told me the bridge was closed for the winter."};
  std::vector<float> out;
  for (int i = 0; double(out.size()) < seconds * kSpeechRate; ++i) {
    auto u = synth::synthesize(lines[i % 3], i % 2 ? "kal16" : "slt", kSpeechRate);
    if (!u) throw Exception(u.error());
    out.insert(out.end(), u->samples.begin(), u->samples.end());
    out.insert(out.end(), std::size_t(0.3 * kSpeechRate), 0.0f);  // a pause between lines
  }
  out.resize(std::size_t(seconds * kSpeechRate));
  return out;
}

std::unique_ptr<Runtime> make(Rendering rendering) {
  RuntimeConfig c;
  c.rendering = rendering;
  c.validation = false;
  auto rt = Runtime::create(c);
  if (!rt) throw Exception(rt.error());
  return std::move(*rt);
}

void latency(double seconds) {
  const auto audio = speech(seconds);
  auto rt = make(Rendering::none);
  const std::size_t chunk = kSpeechRate / 100;
  std::vector<double> latencies;
  std::uint64_t seen = 0;
  const double cpu0 = cpu_seconds();
  const auto start = Clock::now();
  for (std::size_t k = 0; (k + 1) * chunk <= audio.size(); ++k) {
    // Real-time pace: chunk k arrives when its last sample would have been captured.
    std::this_thread::sleep_until(start + std::chrono::microseconds((k + 1) * 10000));
    if (auto ok = rt->push_audio({audio.data() + k * chunk, chunk}, kSpeechRate, 1, double(k) * 0.01); !ok)
      throw Exception(ok.error());
    // A game polls once per frame; here every 10 ms so that (nearly) every state is seen.
    if (auto s = rt->latest(); s && s->sequence != seen) {
      seen = s->sequence;
      latencies.push_back(s->latency_s * 1000.0);
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpu = cpu_seconds() - cpu0;
  std::printf("latency: %.0f s of speech in 10 ms chunks at real-time pace, look-ahead %.0f ms\n", seconds,
              (RuntimeConfig{}.latency_budget_s - kProcessingMargin_s) * 1000.0);
  std::printf("  states seen %zu of %llu; latency median %.1f ms, p99 %.1f ms, max %.1f ms\n", latencies.size(),
              static_cast<unsigned long long>(rt->stats().states_published), percentile(latencies, 0.5),
              percentile(latencies, 0.99), percentile(latencies, 1.0));
  std::printf("  process CPU %.3f s per second of audio (%.1f%% of one core)\n", cpu / wall, 100.0 * cpu / wall);
}

std::vector<double> frame_times(Runtime& rt, int frames) {
  RenderView view;
  view.width = view.height = 256;
  std::vector<double> ms;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = Clock::now();
    auto image = rt.render(view);
    if (!image) throw Exception(image.error());
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return ms;
}

// The render thread's frame times while a feeder pushes speech in 10 ms chunks, at real-time pace (what a
// game does) or as fast as the worker takes it (the tracker never idle).
std::vector<double> frame_times_while_fed(Runtime& rt, int frames, bool paced, bool& tracker_kept_busy) {
  const auto audio = speech(120.0);
  std::atomic<bool> stop{false};
  std::thread feeder([&] {
    const std::size_t chunk = kSpeechRate / 100;
    const auto start = Clock::now();
    for (std::size_t k = 0; !stop && (k + 1) * chunk <= audio.size(); ++k) {
      if (paced) std::this_thread::sleep_until(start + std::chrono::microseconds((k + 1) * 10000));
      if (!rt.push_audio({audio.data() + k * chunk, chunk}, kSpeechRate, 1, double(k) * 0.01)) return;
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the worker under way
  auto ms = frame_times(rt, frames);
  tracker_kept_busy = paced || !rt.stats().idle;
  stop = true;
  feeder.join();
  return ms;
}

// Each row has its own idle baseline, measured just before on the same runtime (the machines here are
// noisy: the idle frame time drifts by a fifth between runs).
void render(int frames) {
  std::printf("render: %d frames of 256x256 each per measurement, own device\n", frames);
  for (const int repeat : {1, 2})
    for (const bool paced : {true, false}) {
      auto rt = make(Rendering::offscreen);  // a fresh stream for each row
      frame_times(*rt, 5);                         // warm-up
      const auto idle = frame_times(*rt, frames);
      if (repeat == 1 && paced) std::printf("  device %s\n", rt->engine()->device_name().c_str());
      bool kept_busy = false;
      const auto busy = frame_times_while_fed(*rt, frames, paced, kept_busy);
      std::printf("  run %d, tracker %s idle median %.2f p99 %.2f ms, busy median %.2f p99 %.2f ms; "
                  "busy / idle: median %.2f, p99 %.2f%s\n",
                  repeat, paced ? "at real-time pace:" : "flat out:         ", percentile(idle, 0.5),
                  percentile(idle, 0.99), percentile(busy, 0.5), percentile(busy, 0.99),
                  percentile(busy, 0.5) / percentile(idle, 0.5), percentile(busy, 0.99) / percentile(idle, 0.99),
                  kept_busy ? "" : " (the tracker caught up before the last frame)");
    }
}

void memory(double minutes) {
  const auto minute = speech(60.0);
  auto rt = make(Rendering::none);
  const std::size_t chunk = kSpeechRate / 100;
  std::printf("memory: %.0f minutes of speech pushed as fast as the worker takes it\n", minutes);
  std::printf("  resident at start: %.1f MB\n", resident_mb());
  double t = 0.0;
  const auto start = Clock::now();
  for (int m = 1; m <= int(minutes); ++m) {
    for (std::size_t k = 0; (k + 1) * chunk <= minute.size(); ++k, t += 0.01)
      if (auto ok = rt->push_audio({minute.data() + k * chunk, chunk}, kSpeechRate, 1, t); !ok)
        throw Exception(ok.error());
    if (!rt->wait_idle(600.0)) fail(ErrorCode::internal, "the worker did not catch up");
    std::printf("  after %2d min: %.1f MB resident, %llu states, %.1f s wall\n", m, resident_mb(),
                static_cast<unsigned long long>(rt->stats().states_published),
                std::chrono::duration<double>(Clock::now() - start).count());
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"persona's runtime: latency, CPU, render-thread frame time and memory (docs/perf.md)"};
  double seconds = 30.0, minutes = 10.0;
  int frames = 200;
  bool only_latency = false, only_render = false, only_memory = false;
  app.add_option("--seconds", seconds, "speech for the latency run")->capture_default_str();
  app.add_option("--frames", frames, "frames per render measurement")->capture_default_str();
  app.add_option("--minutes", minutes, "speech for the memory run")->capture_default_str();
  app.add_flag("--latency", only_latency, "only the latency run");
  app.add_flag("--render", only_render, "only the render run");
  app.add_flag("--memory", only_memory, "only the memory run");
  CLI11_PARSE(app, argc, argv);
  set_log_level(LogLevel::warn);
  const bool all = !only_latency && !only_render && !only_memory;
  try {
    if (all || only_latency) latency(seconds);
    if (all || only_render) render(frames);
    if (all || only_memory) memory(minutes);
  } catch (const Exception& e) {
    std::fprintf(stderr, "persona_runtime_bench: %s\n", e.error().describe().c_str());
    return 1;
  }
  return 0;
}

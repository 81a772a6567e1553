#include "persona/tracker/synth.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>

#include "persona/tracker/phone_scoring.h"

extern "C" {
#include <flite.h>
cst_voice* register_cmu_us_kal(const char* voxdir);
cst_voice* register_cmu_us_slt(const char* voxdir);
cst_voice* register_cmu_us_rms(const char* voxdir);
cst_voice* register_cmu_us_kal16(const char* voxdir);
cst_voice* register_cmu_us_awb(const char* voxdir);
}

namespace persona::synth {
namespace {

cst_voice* voice_for(std::string_view name) {
  static std::once_flag once;
  static cst_voice* kal = nullptr;
  static cst_voice* slt = nullptr;
  static cst_voice* rms = nullptr;
  static cst_voice* kal16 = nullptr;
  static cst_voice* awb = nullptr;
  std::call_once(once, [] {
    flite_init();
    kal = register_cmu_us_kal(nullptr);
    slt = register_cmu_us_slt(nullptr);
    rms = register_cmu_us_rms(nullptr);
    kal16 = register_cmu_us_kal16(nullptr);
    awb = register_cmu_us_awb(nullptr);
  });
  if (name == "kal") return kal;
  if (name == "slt") return slt;
  if (name == "rms") return rms;
  if (name == "kal16") return kal16;
  if (name == "awb") return awb;
  return nullptr;
}

}  // namespace

std::vector<std::string> voice_names() { return {"kal", "slt", "rms", "kal16", "awb"}; }

Result<SynthUtterance> synthesize(std::string_view text, std::string_view voice, int sample_rate) {
  if (sample_rate < 8000 || sample_rate > 96000)
    return Error{ErrorCode::invalid_argument, "sample rate out of range", "flite"};
  cst_voice* v = voice_for(voice);
  if (!v) return Error{ErrorCode::not_found, "unknown flite voice '" + std::string(voice) + "' (kal, slt, rms, kal16, awb)", "flite"};
  const std::string t(text);
  // flite keeps global state: one synthesis at a time.
  static std::mutex synth_mutex;
  std::lock_guard lock(synth_mutex);
  // The cluster-unit voices (slt, rms, awb) draw their unvoiced excitation from rand(): seeded here,
  // the same text and voice give the same speech whatever was synthesised before.
  std::srand(1);
  cst_utterance* utt = flite_synth_text(t.c_str(), v);
  if (!utt) return Error{ErrorCode::internal, "flite could not synthesise the text", t};
  SynthUtterance out;
  out.text = t;
  out.voice = std::string(voice);
  cst_wave* w = utt_wave(utt);
  if (!w || cst_wave_num_samples(w) <= 0) {
    delete_utterance(utt);
    return Error{ErrorCode::internal, "flite produced no audio", t};
  }
  const int src_rate = cst_wave_sample_rate(w);
  if (src_rate != sample_rate) cst_wave_resample(w, sample_rate);
  const int n = cst_wave_num_samples(w);
  out.sample_rate = cst_wave_sample_rate(w);
  out.samples.resize(static_cast<std::size_t>(n));
  const short* s = cst_wave_samples(w);
  for (int i = 0; i < n; ++i) out.samples[static_cast<std::size_t>(i)] = static_cast<float>(s[i]) / 32768.0f;

  double prev_end = 0.0;
  for (cst_item* seg = relation_head(utt_relation(utt, "Segment")); seg; seg = item_next(seg)) {
    const std::string name = item_feat_string(seg, "name");
    const double end = item_feat_float(seg, "end");
    if (end <= prev_end) continue;
    std::string p = scoring::canonical_phone(name);
    if (p.empty()) p = "SIL";
    if (!out.phones.empty() && p == "SIL" && out.phones.back().phone == "SIL") {
      out.phones.back().end = end;
    } else {
      out.phones.push_back({p, prev_end, end});
    }
    prev_end = end;
  }
  delete_utterance(utt);
  // The wave may run a little past the last segment: that tail is silence.
  if (out.duration() > prev_end + 1e-3) {
    if (!out.phones.empty() && out.phones.back().phone == "SIL") {
      out.phones.back().end = out.duration();
    } else {
      out.phones.push_back({"SIL", prev_end, out.duration()});
    }
  }
  return out;
}

void add_noise(SynthUtterance& u, double snr_db, std::uint32_t seed) {
  double power = 0.0;
  std::size_t count = 0;
  for (const auto& p : u.phones) {
    if (p.phone == "SIL") continue;
    const auto b = static_cast<std::size_t>(std::max(0.0, p.start) * u.sample_rate);
    const auto e = std::min(u.samples.size(), static_cast<std::size_t>(p.end * u.sample_rate));
    for (std::size_t i = b; i < e; ++i) power += static_cast<double>(u.samples[i]) * u.samples[i];
    count += e > b ? e - b : 0;
  }
  if (count == 0) return;
  power /= static_cast<double>(count);
  const double sigma = std::sqrt(power / std::pow(10.0, snr_db / 10.0));
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, sigma);
  for (float& x : u.samples) x = static_cast<float>(std::clamp(static_cast<double>(x) + nd(rng), -1.0, 1.0));
}

Result<std::vector<std::string>> read_sentences(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{ErrorCode::not_found, "cannot open the sentence list", path};
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    out.push_back(line.substr(first));
  }
  if (out.empty()) return Error{ErrorCode::invalid_data, "no sentences", path};
  return out;
}

}  // namespace persona::synth

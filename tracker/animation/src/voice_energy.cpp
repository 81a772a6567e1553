#include "persona/tracker/voice_energy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "persona/core/log.h"

namespace persona::animation {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

// Samples [begin, end) of a time span, clipped to the audio.
std::pair<std::size_t, std::size_t> span_samples(double start, double end, int rate, std::size_t n) {
  auto at = [&](double t) { return std::min(n, static_cast<std::size_t>(std::max(0.0, std::round(t * rate)))); };
  return {at(start), at(end)};
}

double level_db(std::span<const float> x) {
  if (x.empty()) return -100.0;
  double e = 0.0;
  for (float s : x) e += double(s) * double(s);
  return 10.0 * std::log10(e / double(x.size()) + 1e-10);
}

// F0 of the 40 ms window starting at `begin` by normalised autocorrelation on the signal halved in
// rate (pairs averaged: speech's F0 and its first harmonics lie far below the new Nyquist); 0 when
// the window is not voiced.
double window_f0(std::span<const float> x, std::size_t begin, int rate, const VoiceEnergyConfig& c) {
  const int half_rate = rate / 2;
  const auto window = static_cast<std::size_t>(0.040 * half_rate);
  const auto min_lag = static_cast<std::size_t>(std::floor(half_rate / c.max_f0_hz));
  const auto max_lag = static_cast<std::size_t>(std::ceil(half_rate / c.min_f0_hz));
  const std::size_t need = 2 * (window + max_lag);
  if (need > x.size() || min_lag < 1) return 0.0;
  begin = std::min(begin, x.size() - need);  // the audio's last windows end at its end
  std::vector<double> y(window + max_lag);
  double mean = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    y[i] = 0.5 * (double(x[begin + 2 * i]) + double(x[begin + 2 * i + 1]));
    mean += y[i];
  }
  mean /= double(y.size());
  for (double& v : y) v -= mean;
  double e0 = 0.0;
  for (std::size_t i = 0; i < window; ++i) e0 += y[i] * y[i];
  if (e0 < 1e-9) return 0.0;
  std::vector<double> r(max_lag + 1, 0.0);
  double best = 0.0;
  for (std::size_t lag = min_lag; lag <= max_lag; ++lag) {
    double xy = 0.0, e1 = 0.0;
    for (std::size_t i = 0; i < window; ++i) {
      xy += y[i] * y[i + lag];
      e1 += y[i + lag] * y[i + lag];
    }
    r[lag] = e1 > 0.0 ? xy / std::sqrt(e0 * e1) : 0.0;
    best = std::max(best, r[lag]);
  }
  if (best < c.voicing_threshold) return 0.0;
  // The shortest lag at a local peak near the best: a period's multiples correlate as well, its
  // fractions do not.
  for (std::size_t lag = min_lag + 1; lag < max_lag; ++lag)
    if (r[lag] >= 0.9 * best && r[lag] >= r[lag - 1] && r[lag] >= r[lag + 1]) {
      // Parabolic interpolation of the peak.
      const double a = r[lag - 1], b = r[lag], d = r[lag + 1];
      const double den = a - 2.0 * b + d;
      const double shift = std::abs(den) > 1e-12 ? std::clamp(0.5 * (a - d) / den, -0.5, 0.5) : 0.0;
      return half_rate / (double(lag) + shift);
    }
  return 0.0;
}

// The median F0 over the voiced windows of a span, 0 when fewer than half of them are voiced.
double span_f0(std::span<const float> x, std::size_t begin, std::size_t end, int rate, const VoiceEnergyConfig& c) {
  const auto hop = static_cast<std::size_t>(0.010 * rate);
  const auto window = static_cast<std::size_t>(0.040 * rate);
  std::vector<double> f0;
  int windows = 0;
  auto at = [&](std::size_t centre) {
    ++windows;
    const std::size_t start = centre >= window / 2 ? centre - window / 2 : 0;
    if (double f = window_f0(x, start, rate, c); f > 0.0) f0.push_back(f);
  };
  for (std::size_t centre = begin + hop / 2; centre < end; centre += hop) at(centre);
  if (windows == 0) at((begin + end) / 2);  // a vowel shorter than a hop
  return 2 * f0.size() >= std::size_t(windows) && !f0.empty() ? median(f0) : 0.0;
}

}  // namespace

Result<VoiceEnergy> measure_voice_energy(std::span<const float> mono, int rate, const Alignment& alignment,
                                         const VoiceEnergyConfig& c) {
  if (rate < 8000 || rate > 192000)
    return Error{ErrorCode::invalid_argument, "the sample rate must be in [8000, 192000] Hz", "voice energy"};
  for (std::size_t i = 0; i < mono.size(); ++i)
    if (!std::isfinite(mono[i]))
      return Error{ErrorCode::invalid_argument, "a sample is not finite", "voice energy, sample " + std::to_string(i)};
  if (!(c.min_scale > 0.0 && c.min_scale <= 1.0 && c.max_scale >= 1.0 && c.max_scale <= 10.0 && c.min_f0_hz > 0.0 &&
        c.max_f0_hz > c.min_f0_hz && c.max_f0_hz <= 0.25 * rate && c.line_range_db >= 0.0 && c.unvoiced_scale > 0.0 &&
        c.voicing_threshold > 0.0 && c.voicing_threshold < 1.0))
    return Error{ErrorCode::invalid_argument, "a voice energy setting is out of range", "voice energy"};

  const auto& phones = alignment.phones;
  VoiceEnergy out;
  out.phones.assign(phones.size(), ArticulationScale{});
  std::vector<double> levels, pitches;
  for (std::size_t i = 0; i < phones.size(); ++i) {
    const TimedPhone& p = phones[i];
    if (!is_vowel(p.phone) || !(p.end > p.start)) continue;
    const auto [b, e] = span_samples(p.start, p.end, rate, mono.size());
    if (e <= b) continue;
    SyllableEnergy s;
    s.phone = i;
    s.level_db = level_db(mono.subspan(b, e - b));
    s.f0_hz = span_f0(mono, b, e, rate, c);
    levels.push_back(s.level_db);
    if (s.f0_hz > 0.0) pitches.push_back(s.f0_hz);
    out.syllables.push_back(s);
  }
  out.line_db = median(levels);
  out.line_f0_hz = median(pitches);
  if (out.syllables.empty()) {  // no vowel heard: the line's level over its speech
    std::vector<double> speech;
    for (const TimedPhone& p : phones)
      if (p.phone != "SIL" && p.end > p.start) {
        const auto [b, e] = span_samples(p.start, p.end, rate, mono.size());
        if (e > b) speech.push_back(level_db(mono.subspan(b, e - b)));
      }
    out.line_db = median(speech);
  }

  const double line_offset = std::clamp(out.line_db - c.nominal_db, -c.line_range_db, c.line_range_db);
  const ArticulationScale line{1.0 + c.line_jaw_per_db * line_offset, 1.0 + c.line_lips_per_db * line_offset};
  auto clamp_scale = [&](double v) { return std::clamp(v, c.min_scale, c.max_scale); };
  for (SyllableEnergy& s : out.syllables) {
    const double d = s.level_db - out.line_db;
    const double st =
        s.f0_hz > 0.0 && out.line_f0_hz > 0.0 ? std::clamp(12.0 * std::log2(s.f0_hz / out.line_f0_hz), -12.0, 12.0) : 0.0;
    const double voicing = s.f0_hz > 0.0 ? 1.0 : c.unvoiced_scale;
    s.scale.jaw = clamp_scale((1.0 + c.jaw_per_db * d + c.jaw_per_semitone * st) * line.jaw * voicing);
    s.scale.lips = clamp_scale((1.0 + c.lips_per_db * d + c.lips_per_semitone * st) * line.lips * voicing);
  }

  // Each phone's syllable: the nearest vowel of its word, else the nearest within reach. Words and
  // vowels are searched by time (sorted copies: a saved alignment need not be in order), so long audio
  // costs n log n.
  constexpr double kReachS = 0.3;
  std::vector<std::size_t> words(alignment.words.size());
  for (std::size_t w = 0; w < words.size(); ++w) words[w] = w;
  std::sort(words.begin(), words.end(),
            [&](std::size_t a, std::size_t b) { return alignment.words[a].start < alignment.words[b].start; });
  auto word_of = [&](double mid) -> int {
    auto it = std::upper_bound(words.begin(), words.end(), mid,
                               [&](double t, std::size_t w) { return t < alignment.words[w].start; });
    if (it == words.begin()) return -1;
    const std::size_t w = *std::prev(it);
    return mid < alignment.words[w].end ? int(w) : -1;
  };
  auto mid_of = [](const TimedPhone& p) { return 0.5 * (p.start + p.end); };
  struct Nucleus {
    double mid;
    int word;
    std::size_t syllable;
  };
  std::vector<Nucleus> nuclei;
  for (std::size_t k = 0; k < out.syllables.size(); ++k) {
    const double mid = mid_of(phones[out.syllables[k].phone]);
    nuclei.push_back({mid, word_of(mid), k});
  }
  std::sort(nuclei.begin(), nuclei.end(), [](const Nucleus& a, const Nucleus& b) { return a.mid < b.mid; });
  for (std::size_t i = 0; i < phones.size(); ++i) {
    const TimedPhone& p = phones[i];
    if (p.phone == "SIL") continue;
    const double mid = mid_of(p);
    const int word = word_of(mid);
    // Candidates: within reach, or anywhere in the phone's word.
    const double from = word >= 0 ? std::min(mid - kReachS, alignment.words[std::size_t(word)].start) : mid - kReachS;
    const double to = word >= 0 ? std::max(mid + kReachS, alignment.words[std::size_t(word)].end) : mid + kReachS;
    const Nucleus* best = nullptr;
    bool best_same_word = false;
    auto it = std::lower_bound(nuclei.begin(), nuclei.end(), from, [](const Nucleus& n, double t) { return n.mid < t; });
    for (; it != nuclei.end() && it->mid <= to; ++it) {
      const double d = std::abs(it->mid - mid);
      const bool same = word >= 0 && it->word == word;
      if (!same && d > kReachS) continue;
      if (!best || (same && !best_same_word) || (same == best_same_word && d < std::abs(best->mid - mid))) {
        best = &*it;
        best_same_word = same;
      }
    }
    out.phones[i] = best ? out.syllables[best->syllable].scale
                         : ArticulationScale{clamp_scale(line.jaw), clamp_scale(line.lips)};
  }
  log::debug("voice energy: {} syllables, line {:.1f} dBFS (nominal {:.1f}), F0 {:.0f} Hz", out.syllables.size(),
             out.line_db, c.nominal_db, out.line_f0_hz);
  return out;
}

}  // namespace persona::animation

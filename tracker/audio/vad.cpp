// Energy-based voice activity: frames above an adaptive noise floor are speech, with a hangover so
// that short dips (stops, weak fricatives) do not end an utterance.
#include <algorithm>
#include <cmath>

#include "persona/tracker/audio.h"

namespace persona {
namespace {

struct Frames {
  std::size_t hop = 160;
  std::vector<float> db;  // per frame energy, dBFS
};

Frames frame_energy(const AudioClip& clip, double frame_s) {
  Frames f;
  f.hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(frame_s * clip.sample_rate)));
  const std::size_t n = (clip.samples.size() + f.hop - 1) / f.hop;
  f.db.assign(n, 0.0f);  // not resize(): GCC 12 at -O3 sees a null dereference in its default-append path
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t b = i * f.hop, e = std::min(clip.samples.size(), b + f.hop);
    double acc = 0.0;
    for (std::size_t k = b; k < e; ++k) acc += double(clip.samples[k]) * clip.samples[k];
    acc /= double(std::max<std::size_t>(1, e - b));
    f.db[i] = static_cast<float>(10.0 * std::log10(acc + 1e-12));
  }
  return f;
}

std::vector<char> speech_mask(const Frames& f, const VadConfig& cfg) {
  std::vector<char> mask(f.db.size(), 0);
  if (f.db.empty()) return mask;
  // Noise floor: a low percentile of the frame energies (robust to long speech with few pauses).
  std::vector<float> sorted = f.db;
  auto k = sorted.size() / 10;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  const double floor_db = sorted[k];
  const double thr = std::max(floor_db + cfg.threshold_db, cfg.min_speech_db);
  const auto hang = static_cast<std::size_t>(std::lround(cfg.hangover_s / cfg.frame_s));
  std::size_t since = hang + 1;
  for (std::size_t i = 0; i < f.db.size(); ++i) {
    if (f.db[i] > thr) {
      since = 0;
    } else {
      ++since;
    }
    mask[i] = since <= hang ? 1 : 0;
  }
  return mask;
}

// Cuts [b, e) (frames) into pieces no longer than max_frames, each at its quietest frame near the end.
void cut_long(const Frames& f, std::size_t b, std::size_t e, std::size_t max_frames, std::vector<std::pair<std::size_t, std::size_t>>& out) {
  while (e - b > max_frames) {
    // Look for the quietest frame in the last third of the allowed length.
    std::size_t lo = b + max_frames * 2 / 3, hi = b + max_frames;
    std::size_t best = hi;
    float best_db = 1e9f;
    for (std::size_t i = lo; i < hi; ++i) {
      if (f.db[i] < best_db) {
        best_db = f.db[i];
        best = i;
      }
    }
    out.emplace_back(b, best);
    b = best;
  }
  out.emplace_back(b, e);
}

}  // namespace

std::vector<Utterance> split_at_pauses(const AudioClip& clip, const VadConfig& cfg) {
  std::vector<Utterance> result;
  Frames f = frame_energy(clip, cfg.frame_s);
  std::vector<char> mask = speech_mask(f, cfg);
  const auto min_pause = static_cast<std::size_t>(std::lround(cfg.min_pause_s / cfg.frame_s));
  const auto pad = static_cast<std::size_t>(std::lround(cfg.padding_s / cfg.frame_s));
  const auto max_frames = static_cast<std::size_t>(std::lround(cfg.max_utterance_s / cfg.frame_s));
  // Runs of speech, joined across pauses shorter than min_pause.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < mask.size();) {
    if (!mask[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < mask.size() && mask[j]) ++j;
    if (!runs.empty() && i - runs.back().second < min_pause) {
      runs.back().second = j;
    } else {
      runs.emplace_back(i, j);
    }
    i = j;
  }
  std::vector<std::pair<std::size_t, std::size_t>> pieces;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    // Pad into the pauses, but never past the middle of a pause.
    std::size_t b = runs[r].first, e = runs[r].second;
    std::size_t lo = r == 0 ? 0 : (runs[r - 1].second + b) / 2;
    std::size_t hi = r + 1 == runs.size() ? mask.size() : (e + runs[r + 1].first) / 2;
    b = (b > lo + pad) ? b - pad : lo;
    e = std::min(hi, e + pad);
    cut_long(f, b, e, std::max<std::size_t>(max_frames, 10), pieces);
  }
  for (auto [b, e] : pieces) {
    Utterance u;
    u.begin = std::min(clip.samples.size(), b * f.hop);
    u.end = std::min(clip.samples.size(), e * f.hop);
    if (u.end > u.begin) result.push_back(u);
  }
  return result;
}

std::vector<Utterance> split_for_decoding(const AudioClip& clip, double max_s, const VadConfig& config) {
  std::vector<Utterance> out;
  if (clip.samples.empty()) return out;
  VadConfig cfg = config;
  cfg.max_utterance_s = max_s;
  std::vector<Utterance> speech = split_at_pauses(clip, cfg);
  // Extend each utterance to the middle of the pause before it so that the pieces tile the clip.
  std::size_t pos = 0;
  for (std::size_t i = 0; i < speech.size(); ++i) {
    std::size_t next = i + 1 < speech.size() ? (speech[i].end + speech[i + 1].begin) / 2 : clip.samples.size();
    Utterance u{pos, next};
    // Padding into pauses can push a piece past the limit: cut the excess off in fixed steps.
    const auto max_n = std::max<std::size_t>(1, static_cast<std::size_t>(max_s * kSpeechRate));
    while (u.end - u.begin > max_n) {
      out.push_back({u.begin, u.begin + max_n});
      u.begin += max_n;
    }
    out.push_back(u);
    pos = next;
  }
  if (out.empty()) {
    // No speech: equal pieces.
    const auto max_n = std::max<std::size_t>(1, static_cast<std::size_t>(max_s * kSpeechRate));
    for (std::size_t b = 0; b < clip.samples.size(); b += max_n) out.push_back({b, std::min(clip.samples.size(), b + max_n)});
  }
  return out;
}

}  // namespace persona

// Whether a script fits its audio: which frames are loud, the share of them an alignment leaves
// as silence, where the speech lies, and the test that combines these with the score gap.
#include <cmath>

#include "engine_impl.h"

namespace persona {
using namespace speech::detail;

// Which 10 ms frames are loud (VAD's rule: above the quietest tenth by its threshold).
std::vector<char> SpeechEngine::Impl::loud_frames(const std::vector<int16_t>& pcm) {
  const std::size_t n = pcm.size() / 160;
  std::vector<char> loud(n, 0);
  if (n == 0) return loud;
  std::vector<float> db(n);
  for (std::size_t i = 0; i < n; ++i) {
    double acc = 0;
    for (std::size_t k = i * 160; k < (i + 1) * 160; ++k) acc += double(pcm[k]) * pcm[k];
    db[i] = static_cast<float>(10.0 * std::log10(acc / 160.0 / (32768.0 * 32768.0) + 1e-12));
  }
  std::vector<float> sorted = db;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 10), sorted.end());
  const VadConfig vad;
  const double thr = std::max<double>(sorted[n / 10] + vad.threshold_db, vad.min_speech_db);
  for (std::size_t i = 0; i < n; ++i) loud[i] = db[i] > thr;
  return loud;
}

// Share of the loud frames that no span (timed phones or words) covers.
template <class Spans>
double SpeechEngine::Impl::unaligned_share(const std::vector<int16_t>& pcm, const Spans& spans) {
  const std::vector<char> loud = loud_frames(pcm);
  const std::size_t n = loud.size();
  std::vector<char> covered(n, 0);
  for (const auto& p : spans)
    for (auto f = static_cast<std::size_t>(std::max(0.0, p.start / kFrame)); f < std::min<double>(n, p.end / kFrame); ++f)
      covered[f] = 1;
  std::size_t n_loud = 0, left = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!loud[i]) continue;
    ++n_loud;
    if (!covered[i]) ++left;
  }
  return n_loud ? double(left) / double(n_loud) : 0.0;
}

template double SpeechEngine::Impl::unaligned_share(const std::vector<int16_t>&, const std::vector<TimedWord>&);
template double SpeechEngine::Impl::unaligned_share(const std::vector<int16_t>&, const std::vector<TimedPhone>&);

// Seconds from the start to the first and past the last loud frame; (0, 0) when none is loud.
std::pair<double, double> SpeechEngine::Impl::speech_extent(const std::vector<int16_t>& pcm) {
  const std::vector<char> loud = loud_frames(pcm);
  const auto b = std::find(loud.begin(), loud.end(), 1);
  if (b == loud.end()) return {0.0, 0.0};
  const auto e = std::find(loud.rbegin(), loud.rend(), 1).base();
  return {kFrame * static_cast<double>(b - loud.begin()), kFrame * static_cast<double>(e - loud.begin())};
}

// Whether a transcript alignment fits its audio (else the script does not match it).
bool SpeechEngine::Impl::fits(const TranscriptResult& tr) const {
  return tr.aligned && tr.gap <= cfg.mismatch_per_frame && tr.unaligned <= cfg.max_unaligned_speech;
}
}  // namespace persona

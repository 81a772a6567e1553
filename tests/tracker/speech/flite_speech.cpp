#include "flite_speech.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "persona/tracker/synth.h"

namespace persona::test {

FliteSpeech speak(const std::string& text, const std::string& voice) {
  // At the voice's own rate (kal speaks at 8 kHz, slt at 16 kHz), so the loader's resampling is tested.
  auto u = synth::synthesize(text, voice == "kal" ? "kal" : "slt", voice == "kal" ? 8000 : 16000);
  if (!u) throw std::runtime_error(u.error().describe());
  return FliteSpeech{std::move(u->samples), u->sample_rate, std::move(u->phones)};
}

AudioClip to_clip(const FliteSpeech& s) {
  auto c = convert_audio(s.samples, s.rate, 1);
  if (!c) throw std::runtime_error(c.error().describe());
  return std::move(c.value());
}

BoundaryScore score_boundaries(const std::vector<TimedPhone>& ref_all, const std::vector<TimedPhone>& hyp_all, double tol) {
  auto strip = [](const std::vector<TimedPhone>& v) {
    std::vector<TimedPhone> o;
    for (const auto& p : v)
      if (p.phone != "SIL") o.push_back(p);
    return o;
  };
  auto ref = strip(ref_all), hyp = strip(hyp_all);
  const std::size_t n = ref.size(), m = hyp.size();
  std::vector<std::vector<int>> dp(n + 1, std::vector<int>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) dp[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) dp[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j)
      dp[i][j] = std::min({dp[i - 1][j] + 1, dp[i][j - 1] + 1, dp[i - 1][j - 1] + (ref[i - 1].phone == hyp[j - 1].phone ? 0 : 1)});
  // Backtrack: matched pairs.
  std::vector<std::pair<std::size_t, std::size_t>> match;
  std::size_t i = n, j = m;
  while (i > 0 && j > 0) {
    if (dp[i][j] == dp[i - 1][j - 1] + (ref[i - 1].phone == hyp[j - 1].phone ? 0 : 1)) {
      if (ref[i - 1].phone == hyp[j - 1].phone) match.emplace_back(i - 1, j - 1);
      --i;
      --j;
    } else if (dp[i][j] == dp[i - 1][j] + 1) {
      --i;
    } else {
      --j;
    }
  }
  BoundaryScore s;
  s.ref_phones = n;
  s.errors = static_cast<std::size_t>(dp[n][m]);
  // Each matched phone contributes its start and end boundary.
  double err_sum = 0, signed_sum = 0;
  for (auto [ri, hi] : match) {
    for (double e : {hyp[hi].start - ref[ri].start, hyp[hi].end - ref[ri].end}) {
      ++s.boundaries;
      if (std::fabs(e) <= tol + 1e-9) ++s.within;
      err_sum += std::fabs(e);
      signed_sum += e;
    }
  }
  s.mean_error = s.boundaries ? err_sum / double(s.boundaries) : 0;
  s.mean_signed = s.boundaries ? signed_sum / double(s.boundaries) : 0;
  return s;
}

}  // namespace persona::test

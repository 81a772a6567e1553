#include "real_faces.h"

#include <cmath>
#include <fstream>
#include <limits>

#include "persona/tracker/audio.h"
#include "persona/tracker/video.h"

namespace persona::bench {

Result<RealClip> measure_real_clip(const std::filesystem::path& video, const std::string& script,
                                   const RealClipSetup& setup) {
  auto source = open_video_file(video);
  if (!source) return source.error();
  RealClip clip;
  clip.fps = (*source)->fps() > 0 ? (*source)->fps() : 25.0;
  setup.detector->reset();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (;;) {
    auto next = (*source)->next();
    if (!next) return next.error();
    if (!next->has_value()) break;
    auto lm = setup.detector->process(**next);
    if (!lm) return lm.error();
    clip.times.push_back((*next)->time_s);
    if (!lm->has_face()) {
      clip.real.push_back(kNaN);
      continue;
    }
    const auto& p = lm->points;
    clip.real.push_back(double(p[66].y - p[62].y) / double(glm::length(p[45] - p[36])));  // y down
  }
  if (clip.times.empty()) return Error{ErrorCode::invalid_data, "the video has no frames", video.string()};

  auto audio = load_video_audio(video);
  if (!audio) return audio.error();
  auto alignment = setup.speech->align_transcript(*audio, script);
  if (!alignment) return alignment.error();
  clip.alignment = *alignment;
  for (double t : clip.times) {
    const double half = 0.5 / clip.fps;
    const auto b = static_cast<std::size_t>(std::clamp((t - half) * kSpeechRate, 0.0, double(audio->samples.size())));
    const auto e = static_cast<std::size_t>(std::clamp((t + half) * kSpeechRate, 0.0, double(audio->samples.size())));
    double sum = 0.0;
    for (std::size_t i = b; i < e; ++i) sum += double(audio->samples[i]) * double(audio->samples[i]);
    clip.loudness.push_back(e > b ? std::sqrt(sum / double(e - b)) : 0.0);
  }

  animation::AnimationConfig config = setup.animation;
  config.fps = clip.fps;
  const double duration = double(clip.times.size()) / clip.fps;
  auto energy = animation::measure_voice_energy(audio->samples, kSpeechRate, *alignment, setup.energy);
  if (!energy) return energy.error();
  for (bool with_energy : {false, true}) {
    auto frames = animation::animate(*alignment, *setup.map, config, duration,
                                     with_energy ? std::span<const animation::ArticulationScale>(energy->phones)
                                                 : std::span<const animation::ArticulationScale>());
    if (!frames) return frames.error();
    auto& out = with_energy ? clip.energy : clip.phones_only;
    // Frame k of the animation is at k / fps; the video's frames are on the same clock.
    for (double t : clip.times) {
      const auto k = std::min(frames->size() - 1, static_cast<std::size_t>(std::max(0.0, std::round(t * clip.fps))));
      out.push_back(setup.gauge->measure((*frames)[k]).inner_opening);
    }
  }
  return clip;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  double sa = 0, sb = 0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) {
      sa += a[i];
      sb += b[i];
      ++m;
    }
  if (m < 3) return 0.0;
  const double ma = sa / double(m), mb = sb / double(m);
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) {
      ab += (a[i] - ma) * (b[i] - mb);
      aa += (a[i] - ma) * (a[i] - ma);
      bb += (b[i] - mb) * (b[i] - mb);
    }
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

Result<std::vector<std::pair<std::string, std::string>>> read_clip_list(const std::filesystem::path& tsv) {
  std::ifstream in(tsv);
  if (!in) return Error{ErrorCode::not_found, "cannot open the clip list", tsv.string()};
  std::vector<std::pair<std::string, std::string>> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    if (tab == std::string::npos || tab == 0 || tab + 1 == line.size())
      return Error{ErrorCode::invalid_data, "expected id<TAB>script", tsv.string() + ":" + std::to_string(n)};
    out.emplace_back(line.substr(0, tab), line.substr(tab + 1));
  }
  return out;
}

}  // namespace persona::bench

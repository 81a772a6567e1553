#include "persona/tracker/animation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "persona/core/log.h"
#include "persona/tracker/box_solver.h"

namespace persona::animation {
namespace {

enum class PhoneClass { normal, closure, protrusion, tongue_only, glottal, silence };

PhoneClass classify(std::size_t phone) {
  if (phone == kSilence) return PhoneClass::silence;
  const std::string_view p = kPhoneNames[phone];
  for (auto q : {"P", "B", "M", "F", "V"})
    if (p == q) return PhoneClass::closure;
  for (auto q : {"UW", "OW", "OY", "W", "SH", "ZH", "JH", "CH"})
    if (p == q) return PhoneClass::protrusion;
  for (auto q : {"L", "N", "T", "D", "G", "K", "NG"})
    if (p == q) return PhoneClass::tongue_only;
  if (p == "HH") return PhoneClass::glottal;
  return PhoneClass::normal;
}

double smoothstep(double a, double b, double t) {
  if (b <= a) return t >= b ? 1.0 : 0.0;
  const double x = std::clamp((t - a) / (b - a), 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

Articulator articulator_of(std::size_t channel) {
  if (channel == kTongueChannel) return Articulator::tongue;
  switch (static_cast<Unit>(channel)) {
    case Unit::jawForward:
    case Unit::jawLeft:
    case Unit::jawOpen:
    case Unit::jawRight:
      return Articulator::jaw;
    default:
      return Articulator::lips;
  }
}

Result<Coarticulator> Coarticulator::create(const Alignment& alignment, const CoarticulationConfig& config,
                                            std::span<const ArticulationScale> scales, double end_s) {
  if (!(end_s > 0.0)) return Error{ErrorCode::invalid_argument, "the output's end must be positive", "coarticulation"};
  if (!scales.empty() && scales.size() != alignment.phones.size())
    return Error{ErrorCode::invalid_argument, "one articulation scale per phone is needed", "coarticulation"};
  for (std::size_t i = 0; i < scales.size(); ++i)
    if (!(scales[i].jaw >= 0.0 && scales[i].lips >= 0.0 && std::isfinite(scales[i].jaw) && std::isfinite(scales[i].lips)))
      return Error{ErrorCode::invalid_argument, "an articulation scale is negative or not finite",
                   "coarticulation, phone " + std::to_string(i)};
  struct Raw {
    std::size_t phone;
    double start, end;
    ArticulationScale scale;
  };
  std::vector<Raw> raw;
  raw.reserve(alignment.phones.size());
  for (std::size_t i = 0; i < alignment.phones.size(); ++i) {
    const auto& p = alignment.phones[i];
    const std::string where = "phone " + std::to_string(i) + " ('" + p.phone + "')";
    auto col = phone_column(p.phone);
    if (!col) return Error{ErrorCode::invalid_data, "unknown phone (expected a CMU phone or SIL)", where};
    if (!std::isfinite(p.start) || !std::isfinite(p.end) || p.end < p.start)
      return Error{ErrorCode::invalid_data, "phone times are not finite or end before they start", where};
    const double end = std::min(p.end, end_s);
    if (end > p.start) raw.push_back({*col, p.start, end, scales.empty() ? ArticulationScale{} : scales[i]});
  }
  std::stable_sort(raw.begin(), raw.end(), [](const Raw& a, const Raw& b) { return a.start < b.start; });
  // Gaps between phones are silence; overlaps are cut at the later start.
  std::vector<Raw> segs;
  double cursor = 0.0;
  for (const Raw& r : raw) {
    Raw cur = r;
    if (cur.start > cursor + 1e-6) segs.push_back({kSilence, cursor, cur.start, {}});
    cur.start = std::max(cur.start, cursor);
    if (cur.end <= cur.start) continue;
    if (!segs.empty() && segs.back().phone == kSilence && cur.phone == kSilence) {
      segs.back().end = cur.end;
    } else {
      segs.push_back(cur);
    }
    cursor = cur.end;
  }
  // An alignment that stops before the output's end is followed by silence to it.
  if (std::isfinite(end_s) && end_s > cursor + 1e-6) {
    if (!segs.empty() && segs.back().phone == kSilence) {
      segs.back().end = end_s;
    } else {
      segs.push_back({kSilence, cursor, end_s, {}});
    }
  }

  Coarticulator c;
  c.config_ = config;
  const std::size_t n = segs.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Raw& r = segs[i];
    Segment s;
    s.phone = r.phone;
    s.start = r.start;
    s.end = r.end;
    const double d = r.end - r.start;
    const PhoneClass cls = classify(r.phone);
    if (cls == PhoneClass::silence) {
      if (i > 0 && i + 1 < n && d < config.hold_s) {
        s.dominance = {0, 0, 0};  // a hold: the previous phone stays (below)
      } else if (i > 0 && i + 1 < n && d < config.relax_s) {
        s.dominance.fill(config.relax_dominance);
      }
      const double rise = (i == 0) ? 0.0 : std::min(config.decay_s, d / 2);
      const double fall = (i + 1 == n) ? 0.0 : std::min(config.onset_s, d / 2);
      s.rise_start = r.start;
      s.full_start = r.start + rise;
      s.full_end = r.end - fall;
      s.fall_end = r.end;
      if (i == 0) s.rise_start = s.full_start = -1e30;  // rest from the very beginning
      if (i + 1 == n) s.full_end = s.fall_end = 1e30;   // ... and to the very end
      s.line_end = i > 0 && i + 1 == n;
    } else {
      const bool lip_heavy = cls == PhoneClass::protrusion;
      const double onset = lip_heavy ? config.onset_protrusion_s : config.onset_s;
      const double decay = lip_heavy ? config.decay_protrusion_s : config.decay_s;
      s.rise_start = r.start - onset;
      s.full_start = r.start;
      s.full_end = r.start + config.sustain_fraction * d;
      s.fall_end = s.full_end + decay;
      if (cls == PhoneClass::tongue_only) {
        s.dominance = {config.tongue_only_lip_dominance, config.tongue_only_jaw_dominance, 1.0};
      } else if (cls == PhoneClass::glottal) {
        s.dominance = {config.glottal_lip_dominance, config.glottal_jaw_dominance, 1.0};
      }
      s.closure = cls == PhoneClass::closure;
      if (!s.closure) s.scale = r.scale;  // the lips meet however softly a closure is said
      // What follows a phone shapes its tail: a short pause holds it, a medium one relaxes it slowly.
      if (i + 1 < n && segs[i + 1].phone == kSilence && i + 2 < n) {
        const double pause = segs[i + 1].end - segs[i + 1].start;
        if (pause < config.hold_s) {
          s.full_end = std::max(s.full_end, segs[i + 1].end);
          s.fall_end = s.full_end + decay;
        } else if (pause < config.relax_s) {
          s.fall_end = std::max(s.fall_end, segs[i + 1].end);
        }
      }
    }
    c.segments_.push_back(s);
  }
  return c;
}

PhoneWeights Coarticulator::weights(double t) const {
  PhoneWeights p;
  for (auto& row : p.w) row.fill(0.0);
  // Sums of weight x scale per phone column on the lips and the jaw, divided by the weights below.
  std::array<std::array<double, kNumPhoneColumns>, 2> scaled{};
  // Envelopes extend at most max(onset, decay) beyond a segment, so a window of segments suffices.
  const double reach = std::max({config_.onset_s, config_.onset_protrusion_s, config_.decay_s,
                                 config_.decay_protrusion_s, config_.relax_s}) + 1e-9;
  auto first = std::lower_bound(segments_.begin(), segments_.end(), t - reach,
                                [](const Segment& s, double v) { return s.end < v; });
  for (auto it = first; it != segments_.end() && it->start <= t + reach; ++it) {
    const Segment& s = *it;
    double env = 0.0;
    if (t < s.rise_start || t > s.fall_end) continue;
    if (t < s.full_start) {
      env = smoothstep(s.rise_start, s.full_start, t);
    } else if (t <= s.full_end) {
      env = 1.0;
    } else {
      env = 1.0 - smoothstep(s.full_end, s.fall_end, t);
    }
    for (std::size_t a = 0; a < kNumArticulators; ++a) p.w[a][s.phone] += env * s.dominance[a];
    scaled[0][s.phone] += env * s.dominance[0] * s.scale.lips;
    scaled[1][s.phone] += env * s.dominance[1] * s.scale.jaw;
  }
  for (std::size_t a = 0; a < 2; ++a)
    for (std::size_t j = 0; j < kNumPhoneColumns; ++j)
      p.scale[a][j] = p.w[a][j] > 1e-12 ? scaled[a][j] / p.w[a][j] : 1.0;
  for (auto& row : p.w) {
    double sum = 0.0;
    for (double v : row) sum += v;
    if (sum < 1e-9) {
      row.fill(0.0);
      row[kSilence] = 1.0;
    } else {
      for (double& v : row) v /= sum;
    }
  }
  // Closure phones win lips and jaw outright from closure_ramp_s before their start to their end.
  auto next = std::upper_bound(segments_.begin(), segments_.end(), t,
                               [](double v, const Segment& s) { return v < s.start; });
  const Segment* owner = nullptr;
  if (next != segments_.begin() && std::prev(next)->closure && t <= std::prev(next)->end) {
    owner = &*std::prev(next);
    p.closure = 1.0;
  } else if (next != segments_.end() && next->closure) {
    owner = &*next;
    p.closure = smoothstep(next->start - config_.closure_ramp_s, next->start, t);
  }
  // ... and the line's final silence takes them to rest by line_end_rest_s after its start.
  double ownership = p.closure;
  if (!owner && next != segments_.begin() && std::prev(next)->line_end) {
    owner = &*std::prev(next);
    const double d = owner->end - owner->start;
    p.rest = smoothstep(owner->start, owner->start + std::min(config_.line_end_rest_s, d / 2), t);
    ownership = p.rest;
  }
  if (owner && ownership > 0.0) {
    for (Articulator a : {Articulator::lips, Articulator::jaw}) {
      auto& row = p.w[static_cast<std::size_t>(a)];
      for (double& v : row) v *= (1.0 - ownership);
      // The owner at full strength (its own scale is 1): its column's scale is the blend.
      double& scale = p.scale[static_cast<std::size_t>(a)][owner->phone];
      const double total = row[owner->phone] + ownership;
      scale = (row[owner->phone] * scale + ownership) / total;
      row[owner->phone] = total;
    }
  }
  return p;
}

ChannelVector phoneme_target(const PhonemeMap& map, const PhoneWeights& p) {
  ChannelVector out = ChannelVector::Zero();
  for (std::size_t c = 0; c < kNumChannels; ++c) {
    const Articulator a = articulator_of(c);
    const auto& w = p[a];
    const auto* scale = a == Articulator::tongue ? nullptr : &p.scale[static_cast<std::size_t>(a)];
    double v = 0.0;
    for (std::size_t j = 0; j < kNumPhoneColumns; ++j)
      v += map.M(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(j)) * w[j] * (scale ? (*scale)[j] : 1.0);
    out[static_cast<Eigen::Index>(c)] = std::min(v, 1.0);
  }
  return out;
}

double closure_phoneme_weight(double w_phoneme, double closure_weight, double closure) {
  return w_phoneme * (1.0 + (closure_weight - 1.0) * closure);
}

Result<void> add_audio_terms(const ChannelVector& target, const ChannelVector& prev, const AnimationConfig& config,
                             Eigen::MatrixXd& H, Eigen::VectorXd& g, double closure) {
  const Eigen::Index n = H.rows();
  if (H.cols() != n || g.size() != n || n > static_cast<Eigen::Index>(kNumChannels))
    return Error{ErrorCode::invalid_argument, "H must be square, g its size, at most 47 channels", "animation"};
  if (!(closure >= 0.0 && closure <= 1.0))
    return Error{ErrorCode::invalid_argument, "closure must be in [0, 1]", "animation"};
  const double w_closure = closure_phoneme_weight(config.w_phoneme, config.closure_weight, closure);
  for (Eigen::Index c = 0; c < n; ++c) {
    const double w = articulator_of(static_cast<std::size_t>(c)) == Articulator::tongue ? config.w_phoneme : w_closure;
    H(c, c) += 2.0 * (w + config.w_smooth);
    g[c] += 2.0 * (w * target[c] + config.w_smooth * prev[c]);
  }
  return {};
}

FrameSequence::FrameSequence(const PhonemeMap& map, const AnimationConfig& config)
    : map_(&map),
      config_(config),
      H_(static_cast<Eigen::Index>(kNumChannels), static_cast<Eigen::Index>(kNumChannels)),
      g_(static_cast<Eigen::Index>(kNumChannels)),
      lo_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(kNumChannels))),
      hi_(Eigen::VectorXd::Ones(static_cast<Eigen::Index>(kNumChannels))) {}

Result<FrameSequence> FrameSequence::create(const PhonemeMap& map, const AnimationConfig& config) {
  if (!(config.fps > 0.0 && config.fps <= 1000.0))
    return Error{ErrorCode::invalid_argument, "fps must be in (0, 1000]", "animation"};
  if (!(config.w_phoneme >= 0.0 && config.w_smooth >= 0.0 && config.w_phoneme + config.w_smooth > 0.0))
    return Error{ErrorCode::invalid_argument, "energy weights must be non-negative and not both 0", "animation"};
  if (!(config.closure_weight >= 1.0 && config.closure_weight <= 1e6))
    return Error{ErrorCode::invalid_argument, "closure_weight must be in [1, 1e6]", "animation"};
  return FrameSequence(map, config);
}

Result<FaceState> FrameSequence::next(const Coarticulator& coarticulator) {
  const double t = next_time();
  const PhoneWeights p = coarticulator.weights(t);
  const ChannelVector target = phoneme_target(*map_, p);
  // Audio only, the Hessian is diagonal; the same solver takes the joint tracker's full one.
  H_.setZero();
  g_.setZero();
  // The line's final rest is reached like a closure; the joint tracker leaves it to the video.
  if (auto a = add_audio_terms(target, prev_, config_, H_, g_, std::max(p.closure, p.rest)); !a) return a.error();
  Eigen::VectorXd b = prev_;
  if (auto r = solve_box_qp(H_, g_, b, lo_, hi_); !r) return r.error();
  FaceState s;
  s.time_s = t;
  s.frame = next_;
  for (std::size_t u = 0; u < kNumUnits; ++u) s.units[u] = static_cast<float>(b[static_cast<Eigen::Index>(u)]);
  s.tongue_out = static_cast<float>(b[static_cast<Eigen::Index>(kTongueChannel)]);
  prev_ = b;
  ++next_;
  return s;
}

Result<std::vector<FaceState>> animate(const Alignment& alignment, const PhonemeMap& map,
                                       const AnimationConfig& config, double duration_s,
                                       std::span<const ArticulationScale> scales) {
  auto sequence = FrameSequence::create(map, config);
  if (!sequence) return sequence.error();
  if (!(duration_s >= 0.0)) {
    duration_s = 0.0;
    for (const auto& p : alignment.phones) duration_s = std::max(duration_s, p.end);
  }
  if (!std::isfinite(duration_s) || duration_s > 24 * 3600.0)
    return Error{ErrorCode::invalid_argument, "duration is not finite or longer than a day", "animation"};
  auto co = Coarticulator::create(alignment, config.coarticulation, scales,
                                  duration_s > 0.0 ? duration_s : std::numeric_limits<double>::infinity());
  if (!co) return co.error();
  const auto frames = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(duration_s * config.fps - 1e-9)));
  std::vector<FaceState> out;
  out.reserve(frames);
  for (std::size_t k = 0; k < frames; ++k) {
    auto s = sequence->next(*co);
    if (!s) return s.error();
    out.push_back(*s);
  }
  log::debug("animation: {} frames at {} fps from {} phones", frames, config.fps, alignment.phones.size());
  return out;
}

Result<std::vector<FaceState>> animate_speech(const Alignment& alignment, const PhonemeMap& map,
                                              const AnimationConfig& config, std::span<const float> mono, int rate,
                                              double duration_s) {
  if (rate <= 0) return Error{ErrorCode::invalid_argument, "the sample rate must be positive", "animation"};
  const double duration = duration_s >= 0.0 ? duration_s : static_cast<double>(mono.size()) / rate;
  if (!config.voice_energy) return animate(alignment, map, config, duration);
  auto energy = measure_voice_energy(mono, rate, alignment, config.energy);
  if (!energy) return energy.error();
  return animate(alignment, map, config, duration, energy->phones);
}

}  // namespace persona::animation

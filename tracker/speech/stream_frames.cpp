// StreamFrames: the phones of a stream as they stand, and animate()'s per-frame solve stepped as the
// audio's look-ahead comes in.
#include "stream_frames.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <vector>

namespace persona::speech {
namespace {

// A phone's envelope reaches at most ~0.35 s beyond it, and its shape depends on the two segments
// after it: phones that ended this long before a frame cannot change it.
constexpr double kContextS = 2.0;

}  // namespace

Result<StreamFrames> StreamFrames::create(const animation::PhonemeMap& map, const animation::AnimationConfig& config,
                                          double lookahead_s) {
  if (!(lookahead_s >= 0.0) || !std::isfinite(lookahead_s))
    return Error{ErrorCode::invalid_argument, "the look-ahead must be finite and non-negative", "streaming"};
  auto owned = std::make_unique<animation::PhonemeMap>(map);
  auto sequence = animation::FrameSequence::create(*owned, config);
  if (!sequence) return sequence.error();
  return StreamFrames(std::move(owned), std::move(*sequence), config, lookahead_s);
}

void StreamFrames::add_firm(std::span<const TimedPhone> phones) {
  for (TimedPhone p : phones) {
    p.start = std::max(p.start, firm_end_);
    if (p.end <= p.start) continue;
    firm_.push_back(std::move(p));
    firm_end_ = firm_.back().end;
  }
}

void StreamFrames::set_tentative(std::vector<TimedPhone> phones) { tentative_ = std::move(phones); }

Result<animation::Coarticulator> StreamFrames::coarticulator(double from_s, double end_s) const {
  Alignment window;
  auto first = std::lower_bound(firm_.begin(), firm_.end(), from_s - kContextS,
                                [](const TimedPhone& p, double t) { return p.end < t; });
  // One at a time: GCC 12 at -O2 reports a false null dereference inside vector::assign's string copies.
  for (auto p = first; p != firm_.end(); ++p) window.phones.push_back(*p);
  for (TimedPhone p : tentative_) {
    p.start = std::max(p.start, firm_end_);
    if (p.end > p.start) window.phones.push_back(std::move(p));
  }
  return animation::Coarticulator::create(window, config_.coarticulation, {}, end_s);
}

Result<std::vector<FaceState>> StreamFrames::advance(double audio_end_s, bool finished) {
  std::vector<FaceState> out;
  std::size_t due = 0;
  if (finished) {
    due = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(audio_end_s * sequence_.fps() - 1e-9)));
  } else {
    const double last = audio_end_s - lookahead_s_;
    if (last < 0.0) return out;
    due = static_cast<std::size_t>(std::floor(last * sequence_.fps() + 1e-9)) + 1;
  }
  if (due <= sequence_.frames()) return out;
  // Live, the phones heard so far end where they end (the future is unknown); at the end, the
  // audio's end cuts them as offline.
  const double end_s = finished && audio_end_s > 0.0 ? audio_end_s : std::numeric_limits<double>::infinity();
  auto co = coarticulator(sequence_.next_time(), end_s);
  if (!co) return co.error();
  out.reserve(due - sequence_.frames());
  while (sequence_.frames() < due) {
    auto s = sequence_.next(*co);
    if (!s) return s.error();
    out.push_back(*s);
  }
  return out;
}

Result<face::PhonemeTarget> StreamFrames::phoneme_target(double time_s, double audio_end_s, bool finished) const {
  const double end_s = finished && audio_end_s > 0.0 ? audio_end_s : std::numeric_limits<double>::infinity();
  auto co = coarticulator(time_s, end_s);
  if (!co) return co.error();
  const animation::PhoneWeights p = co->weights(time_s);
  return face::PhonemeTarget{animation::phoneme_target(*map_, p).head(static_cast<Eigen::Index>(kNumUnits)),
                             p.closure, p.rest};
}

std::vector<TimedPhone> StreamFrames::phones(double from_s) const {
  std::vector<TimedPhone> out;
  // The firm phones before from_s are skipped unread (a display polls this over a long stream).
  auto first = std::lower_bound(firm_.begin(), firm_.end(), from_s,
                                [](const TimedPhone& p, double t) { return p.end < t; });
  double t = first == firm_.begin() ? 0.0 : std::prev(first)->end;
  auto add = [&](const TimedPhone& p) {
    const double start = std::max(p.start, t);
    if (p.end <= start) return;
    if (start > t + 1e-9) out.push_back({"SIL", t, start});
    if (p.phone == "SIL" && !out.empty() && out.back().phone == "SIL") out.back().end = p.end;
    else out.push_back({p.phone, start, p.end});
    t = p.end;
  };
  for (auto p = first; p != firm_.end(); ++p) add(*p);
  for (const TimedPhone& p : tentative_) add(p);
  std::erase_if(out, [&](const TimedPhone& p) { return p.end < from_s; });
  return out;
}

}  // namespace persona::speech

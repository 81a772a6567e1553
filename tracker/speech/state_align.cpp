#include "state_align.h"

#include <algorithm>
#include <stdexcept>

namespace persona::speech {

ChainAligner::ChainAligner(std::vector<ChainPhone> phones) : phones_(std::move(phones)) {
  std::size_t n = 0;
  for (const auto& p : phones_) {
    if (p.senones.empty() || p.tp.size() != p.senones.size() * (p.senones.size() + 1))
      throw std::invalid_argument("ChainAligner: a phone needs states and a transition matrix of their size");
    base_.push_back(n);
    n += p.senones.size();
  }
  base_.push_back(n);
  wait_.assign(n, kWorst);
  emitted_.assign(n, kWorst);
  if (!phones_.empty() && in_band(0, 0)) {
    wait_[0] = 0;
    live_hi_ = 1;
    frame_back_.push_back({0, 1, 0});
    back_.push_back(kStart);
  } else {
    frame_back_.push_back({});
  }
}

const std::vector<int>& ChainAligner::needed_senones() {
  if (needed_ready_) return needed_;
  needed_.clear();
  for (std::size_t p = live_lo_; p < live_hi_; ++p) {
    if (!in_band(p, frame_)) {
      std::fill(wait_.begin() + static_cast<std::ptrdiff_t>(base_[p]), wait_.begin() + static_cast<std::ptrdiff_t>(base_[p + 1]), kWorst);
      continue;
    }
    for (int j = 0; j < n_emit(p); ++j)
      if (wait_[base_[p] + static_cast<std::size_t>(j)] > kWorst) needed_.push_back(phones_[p].senones[static_cast<std::size_t>(j)]);
  }
  needed_ready_ = true;
  return needed_;
}

void ChainAligner::step(const std::int16_t* senone_scores) {
  needed_senones();  // applies the bands
  needed_ready_ = false;
  // Emit this frame from every waiting state.
  std::size_t lo = phones_.size(), hi = 0;
  for (std::size_t p = live_lo_; p < live_hi_; ++p) {
    bool any = false;
    for (int j = 0; j < n_emit(p); ++j) {
      const std::size_t s = base_[p] + static_cast<std::size_t>(j);
      emitted_[s] = wait_[s] > kWorst ? wait_[s] - senone_scores[phones_[p].senones[static_cast<std::size_t>(j)]] : kWorst;
      any = any || emitted_[s] > kWorst;
    }
    if (any) {
      lo = std::min(lo, p);
      hi = p + 1;
    }
  }
  ++frame_;
  end_score_ = kWorst;
  end_from_ = -1;
  if (hi == 0) {  // no path is left
    live_lo_ = live_hi_ = 0;
    frame_back_.push_back({});
    return;
  }
  // Transitions into the states that wait for the next frame: within a phone, and from a phone's
  // exit into the next phone's first state.
  const std::size_t next_hi = std::min(phones_.size(), hi + 1);
  FrameBack fb{base_[lo], base_[next_hi], back_.size()};
  back_.resize(back_.size() + (fb.hi - fb.lo), 0);
  for (std::size_t p = lo; p < next_hi; ++p) {
    const int n = n_emit(p);
    for (int k = 0; k < n; ++k) {
      std::int32_t best = kWorst;
      std::uint8_t from = 0;
      if (p < hi) {
        for (int i = 0; i <= k; ++i) {
          const std::int32_t e = emitted_[base_[p] + static_cast<std::size_t>(i)];
          const std::int32_t c = tp(p, i, k);
          if (e > kWorst && c >= 0 && e - c > best) {
            best = e - c;
            from = static_cast<std::uint8_t>(k - i);
          }
        }
      }
      if (k == 0 && p > lo) {
        const std::size_t q = p - 1;
        for (int i = 0; i < n_emit(q); ++i) {
          const std::int32_t e = emitted_[base_[q] + static_cast<std::size_t>(i)];
          const std::int32_t c = tp(q, i, n_emit(q));
          if (e > kWorst && c >= 0 && e - c > best) {
            best = e - c;
            from = static_cast<std::uint8_t>(kEntered | i);
          }
        }
      }
      const std::size_t s = base_[p] + static_cast<std::size_t>(k);
      wait_[s] = best;
      back_[fb.offset + s - fb.lo] = from;
    }
  }
  // States of phones no longer live hold nothing.
  for (std::size_t s = base_[live_lo_]; s < base_[lo]; ++s) wait_[s] = kWorst;
  for (std::size_t s = base_[next_hi]; s < base_[std::max(live_hi_, next_hi)]; ++s) wait_[s] = kWorst;
  frame_back_.push_back(fb);
  live_lo_ = lo;
  live_hi_ = next_hi;
  // The chain's end: the last phone's exit after this frame.
  const std::size_t last = phones_.size() - 1;
  if (hi == phones_.size()) {
    for (int i = 0; i < n_emit(last); ++i) {
      const std::int32_t e = emitted_[base_[last] + static_cast<std::size_t>(i)];
      const std::int32_t c = tp(last, i, n_emit(last));
      if (e > kWorst && c >= 0 && e - c > end_score_) {
        end_score_ = e - c;
        end_from_ = i;
      }
    }
  }
}

std::uint8_t ChainAligner::back_at(int t, std::size_t state) const {
  const FrameBack& fb = frame_back_[static_cast<std::size_t>(t)];
  if (state < fb.lo || state >= fb.hi) throw std::logic_error("ChainAligner: back pointer outside its frame's states");
  return back_[fb.offset + state - fb.lo];
}

bool ChainAligner::finish(std::vector<int>& phone_start, std::int64_t& score) const {
  phone_start.assign(phones_.size(), -1);
  if (phones_.empty() || frame_ == 0 || end_from_ < 0) return false;
  score = end_score_;
  // Walk back over the states that emitted each frame.
  std::size_t p = phones_.size() - 1;
  std::size_t s = base_[p] + static_cast<std::size_t>(end_from_);
  for (int t = frame_ - 1; t >= 0; --t) {
    while (s < base_[p]) --p;
    phone_start[p] = t;
    const std::uint8_t b = back_at(t, s);  // how state s came to wait for frame t
    if (b == kStart) return t == 0 && p == 0;
    if (b & kEntered) {
      if (p == 0) return false;
      s = base_[p - 1] + (b & 0x3f);
    } else {
      if (s < base_[p] + b) return false;
      s -= b;
    }
  }
  return false;  // the start was not reached in frame 0
}

}  // namespace persona::speech

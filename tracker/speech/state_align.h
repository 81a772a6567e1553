#pragma once
// Viterbi alignment of a script's chain of phone HMMs to an utterance, frame by frame, on
// PocketSphinx's senone scores. It asks for the scores of the senones that can matter in a frame
// only: the phones the path can have reached, within each phone's band of frames (the word
// grammar pass knows roughly where each word is). PocketSphinx's own state alignment scores every
// phone of the utterance in every frame, which made it the costliest pass of transcript mode.
//
// The recursion is PocketSphinx's (hmm.c), so that a path scores as it would there: a state's score
// is that of waiting in it for the next frame; the frame is emitted by that state, then a
// transition (or the exit, into the next phone's first state) leads to the state that waits for
// the frame after.
#include <cstdint>
#include <limits>
#include <vector>

namespace persona::speech {

struct ChainPhone {
  std::vector<int> senones;          // one per emitting state
  // Transition costs tp[from * (n + 1) + to], n = senones.size(), to == n the exit; PocketSphinx's
  // units (log base 1.0001, shifted like senone scores), >= 0, lower is likelier; 255: impossible.
  std::vector<std::uint8_t> tp;
  int first_frame = 0;  // band: the frames the phone may occupy
  int last_frame = std::numeric_limits<int>::max();
};

class ChainAligner {
 public:
  explicit ChainAligner(std::vector<ChainPhone> phones);

  // The senones frame `frames()` needs scored, before step().
  const std::vector<int>& needed_senones();
  // Advances one frame; `senone_scores[s]` for every senone needed_senones() named (lower is likelier).
  void step(const std::int16_t* senone_scores);
  int frames() const { return frame_; }

  // After the last frame: each phone's first frame and the best path's score (higher is better);
  // false when no path through every phone ends in the last frame (a band too narrow, too few frames).
  bool finish(std::vector<int>& phone_start, std::int64_t& score) const;

 private:
  static constexpr std::int32_t kWorst = std::numeric_limits<std::int32_t>::min() / 2;
  static constexpr std::uint8_t kImpossible = 255;
  // Back pointer of a waiting state: the state that emitted the frame before, as how many states
  // back within the phone, or kEntered | i for state i of the previous phone; kStart: the path's start.
  static constexpr std::uint8_t kStart = 0x40;
  static constexpr std::uint8_t kEntered = 0x80;

  int n_emit(std::size_t p) const { return static_cast<int>(phones_[p].senones.size()); }
  std::int32_t tp(std::size_t p, int from, int to) const {
    const std::uint8_t v = phones_[p].tp[static_cast<std::size_t>(from * (n_emit(p) + 1) + to)];
    return v == kImpossible ? -1 : v;
  }
  bool in_band(std::size_t p, int t) const { return t >= phones_[p].first_frame && t <= phones_[p].last_frame; }
  std::uint8_t back_at(int t, std::size_t state) const;

  std::vector<ChainPhone> phones_;
  std::vector<std::size_t> base_;    // first state of each phone
  std::vector<std::int32_t> wait_;     // per state: waiting in it for frame `frame_`
  std::vector<std::int32_t> emitted_;  // per state: after emitting frame `frame_`
  std::int32_t end_score_ = kWorst;    // the last phone's exit after the last frame stepped
  int end_from_ = -1;                  // ... from this state of it
  // Back pointers of each frame's waiting states [lo, hi): back_[offset + state - lo].
  struct FrameBack {
    std::size_t lo = 0, hi = 0, offset = 0;
  };
  std::vector<FrameBack> frame_back_;
  std::vector<std::uint8_t> back_;
  std::size_t live_lo_ = 0, live_hi_ = 0;  // phones [lo, hi) that may wait for frame `frame_`
  std::vector<int> needed_;
  bool needed_ready_ = false;
  int frame_ = 0;
};

}  // namespace persona::speech

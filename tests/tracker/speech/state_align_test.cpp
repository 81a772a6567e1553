// The banded Viterbi chain aligner against exhaustive search on small random chains, and its bands.
// No decoding: also run under the sanitizers.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <random>

#include "state_align.h"

namespace persona::speech {
namespace {

constexpr std::uint8_t kNo = 255;

// A random left-to-right phone of `n` states (self loops, steps, some skips, exits from the last
// two states) on senones [first, first + n).
ChainPhone random_phone(std::mt19937& rng, int n, int first) {
  std::uniform_int_distribution<int> cost(0, 40);
  ChainPhone p;
  for (int i = 0; i < n; ++i) p.senones.push_back(first + i);
  p.tp.assign(static_cast<std::size_t>(n * (n + 1)), kNo);
  auto at = [&](int from, int to) -> std::uint8_t& { return p.tp[static_cast<std::size_t>(from * (n + 1) + to)]; };
  for (int i = 0; i < n; ++i) {
    at(i, i) = static_cast<std::uint8_t>(cost(rng));
    at(i, i + 1) = static_cast<std::uint8_t>(cost(rng));
    if (i + 2 <= n && rng() % 2) at(i, i + 2) = static_cast<std::uint8_t>(cost(rng));
  }
  return p;
}

// Exhaustive search over every state sequence (the states that emit frames 0..T-1): the best score
// (higher is better) and its phone starts. Scores as ChainAligner's: emissions and transitions cost,
// a phone is left through its exit column into the next phone's first state, the last one at the end.
struct Best {
  std::int64_t score = std::numeric_limits<std::int64_t>::min();
  std::vector<int> start;
};
Best exhaustive(const std::vector<ChainPhone>& chain, const std::vector<std::vector<std::int16_t>>& scores) {
  const int frames = static_cast<int>(scores.size());
  Best best;
  std::vector<int> start(chain.size(), -1);
  auto tp = [&](std::size_t p, int from, int to) {
    const int n = static_cast<int>(chain[p].senones.size());
    const std::uint8_t v = chain[p].tp[static_cast<std::size_t>(from * (n + 1) + to)];
    return v == kNo ? -1 : int(v);
  };
  auto in_band = [&](std::size_t p, int t) { return t >= chain[p].first_frame && t <= chain[p].last_frame; };
  std::function<void(int, std::size_t, int, std::int64_t)> walk = [&](int t, std::size_t p, int i, std::int64_t acc) {
    if (!in_band(p, t)) return;
    acc -= scores[static_cast<std::size_t>(t)][static_cast<std::size_t>(chain[p].senones[static_cast<std::size_t>(i)])];
    const int n = static_cast<int>(chain[p].senones.size());
    if (t + 1 == frames) {
      const int c = tp(p, i, n);
      if (p + 1 == chain.size() && c >= 0 && acc - c > best.score) {
        best.score = acc - c;
        best.start = start;
      }
      return;
    }
    for (int j = i; j < n; ++j)
      if (const int c = tp(p, i, j); c >= 0) walk(t + 1, p, j, acc - c);
    if (p + 1 < chain.size())
      if (const int c = tp(p, i, n); c >= 0) {
        const int saved = start[p + 1];
        start[p + 1] = t + 1;
        walk(t + 1, p + 1, 0, acc - c);
        start[p + 1] = saved;
      }
  };
  start[0] = 0;
  walk(0, 0, 0, 0);
  return best;
}

struct Aligned {
  bool ok = false;
  std::int64_t score = 0;
  std::vector<int> start;
  std::size_t max_needed = 0;
};
Aligned align(const std::vector<ChainPhone>& chain, const std::vector<std::vector<std::int16_t>>& scores) {
  ChainAligner a(chain);
  Aligned r;
  for (const auto& frame : scores) {
    const auto& need = a.needed_senones();
    r.max_needed = std::max(r.max_needed, need.size());
    // Senones not asked for hold garbage: the aligner must not read them.
    std::vector<std::int16_t> masked(frame.size(), std::numeric_limits<std::int16_t>::min());
    for (int s : need) masked[static_cast<std::size_t>(s)] = frame[static_cast<std::size_t>(s)];
    a.step(masked.data());
  }
  r.ok = a.finish(r.start, r.score);
  return r;
}

std::vector<std::vector<std::int16_t>> random_scores(std::mt19937& rng, int frames, int senones) {
  std::uniform_int_distribution<int> s(0, 120);
  std::vector<std::vector<std::int16_t>> out(static_cast<std::size_t>(frames), std::vector<std::int16_t>(static_cast<std::size_t>(senones)));
  for (auto& f : out)
    for (auto& v : f) v = static_cast<std::int16_t>(s(rng));
  return out;
}

TEST(ChainAligner, FindsTheExhaustiveBestPath) {
  std::mt19937 rng(7);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n_phones = 1 + trial % 3;
    const int n_states = 1 + trial % 3;
    std::vector<ChainPhone> chain;
    for (int p = 0; p < n_phones; ++p) chain.push_back(random_phone(rng, n_states, p * n_states));
    const int frames = n_phones * n_states + static_cast<int>(rng() % 5);
    const auto scores = random_scores(rng, frames, n_phones * n_states);
    const Best truth = exhaustive(chain, scores);
    const Aligned got = align(chain, scores);
    ASSERT_EQ(got.ok, truth.score != std::numeric_limits<std::int64_t>::min()) << "trial " << trial;
    if (!got.ok) continue;
    EXPECT_EQ(got.score, truth.score) << "trial " << trial;
    ASSERT_EQ(got.start.size(), chain.size());
    EXPECT_EQ(got.start[0], 0);
    for (std::size_t p = 1; p < chain.size(); ++p) EXPECT_GT(got.start[p], got.start[p - 1]) << "trial " << trial;
    ++compared;
  }
  EXPECT_GE(compared, 40);  // most random chains fit their frames
}

TEST(ChainAligner, BandsBoundThePathAndTheScoring) {
  std::mt19937 rng(11);
  std::vector<ChainPhone> chain;
  for (int p = 0; p < 4; ++p) chain.push_back(random_phone(rng, 2, p * 2));
  const int frames = 14;
  auto scores = random_scores(rng, frames, 8);
  const Aligned free = align(chain, scores);
  ASSERT_TRUE(free.ok);
  // Bands six frames wide, three apart: the path keeps to them, and no frame scores more than the
  // states of the two phones its band holds.
  for (std::size_t p = 0; p < chain.size(); ++p) {
    chain[p].first_frame = std::max(0, static_cast<int>(p) * 3 - 1);
    chain[p].last_frame = static_cast<int>(p) * 3 + 4;
  }
  const Aligned banded = align(chain, scores);
  ASSERT_TRUE(banded.ok);
  const Best truth = exhaustive(chain, scores);
  EXPECT_EQ(banded.score, truth.score);
  EXPECT_LE(banded.score, free.score);
  for (std::size_t p = 0; p < chain.size(); ++p) {
    EXPECT_GE(banded.start[p], chain[p].first_frame);
    EXPECT_LE(banded.start[p], chain[p].last_frame);
  }
  EXPECT_LE(banded.max_needed, 4u);
  // A band that leaves frame 0 to no phone: no path.
  chain[0].first_frame = 1;
  EXPECT_FALSE(align(chain, scores).ok);
}

TEST(ChainAligner, TooFewFramesHaveNoPath) {
  std::mt19937 rng(3);
  std::vector<ChainPhone> chain;
  for (int p = 0; p < 3; ++p) chain.push_back(random_phone(rng, 3, p * 3));
  // Every phone emits at least one frame: two frames cannot hold three phones.
  EXPECT_FALSE(align(chain, random_scores(rng, 2, 9)).ok);
  EXPECT_FALSE(align(chain, {}).ok);
}

TEST(ChainAligner, RejectsAPhoneWithoutItsMatrix) {
  ChainPhone p;
  p.senones = {0, 1, 2};
  p.tp = {0, 0, 0};
  EXPECT_THROW(ChainAligner({p}), std::invalid_argument);
  EXPECT_THROW(ChainAligner({ChainPhone{}}), std::invalid_argument);
}

}  // namespace
}  // namespace persona::speech

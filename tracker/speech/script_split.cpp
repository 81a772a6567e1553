// Anchoring a long script to the pieces of its audio. Script words that recognition heard exactly
// (matches along the minimum edit path) are anchors and fix their piece. The words between two
// anchors lie in the speech between them: the tail of one piece after its last anchor, any pieces
// with no anchor, the head of the next before its first; they are dealt out in order in proportion
// to the length of each stretch of speech.
#include <algorithm>

#include "persona/core/edit_path.h"
#include "persona/tracker/speech.h"

namespace persona {

std::vector<std::size_t> split_script(const std::vector<std::string>& script, const std::vector<HeardPiece>& heard) {
  const std::size_t pieces = heard.size();
  std::vector<std::size_t> first(pieces + 1, script.size());
  if (pieces == 0) return first;
  std::vector<std::string> hyp;
  struct Where {
    std::size_t piece;
    double start, end;
  };
  std::vector<Where> where;
  for (std::size_t k = 0; k < pieces; ++k)
    for (const auto& w : heard[k].words) {
      hyp.push_back(w.word);
      where.push_back({k, w.start, w.end});
    }
  // Anchors: script index -> where its exact match was heard.
  std::vector<std::pair<std::size_t, Where>> anchors;
  if (!hyp.empty()) {
    const EditPath path = edit_path(script, hyp);
    for (std::size_t i = 0; i < script.size(); ++i) {
      const long j = path.ref_to_hyp[i];
      if (j >= 0 && script[i] == hyp[static_cast<std::size_t>(j)]) anchors.emplace_back(i, where[static_cast<std::size_t>(j)]);
    }
  }
  std::vector<std::size_t> piece(script.size(), 0);
  // Deals script words [b, e) over the speech from (piece pa, time ta) to (piece pb, time tb).
  auto deal = [&](std::size_t b, std::size_t e, std::size_t pa, double ta, std::size_t pb, double tb) {
    if (b >= e) return;
    std::vector<double> len(pieces, 0.0);
    for (std::size_t k = pa; k <= pb; ++k) {
      const double from = k == pa ? std::max(ta, heard[k].speech_start) : heard[k].speech_start;
      const double to = k == pb ? std::min(tb, heard[k].speech_end) : heard[k].speech_end;
      len[k] = std::max(0.0, to - from);
    }
    double total = 0;
    for (std::size_t k = pa; k <= pb; ++k) total += len[k];
    for (std::size_t i = b; i < e; ++i) {
      if (total <= 0) {
        piece[i] = pa;
        continue;
      }
      // The word's middle, as a share of the stretch, falls in piece k.
      const double at = total * (static_cast<double>(i - b) + 0.5) / static_cast<double>(e - b);
      double acc = 0;
      std::size_t k = pa;
      while (k < pb && acc + len[k] < at) acc += len[k++];
      piece[i] = k;
    }
  };
  const double kBig = 1e30;
  std::size_t prev_i = 0, prev_p = 0;
  double prev_t = -kBig;
  for (const auto& [i, w] : anchors) {
    deal(prev_i, i, prev_p, prev_t, w.piece, w.start);
    piece[i] = w.piece;
    prev_i = i + 1, prev_p = w.piece, prev_t = w.end;
  }
  deal(prev_i, script.size(), prev_p, prev_t, pieces - 1, kBig);
  // The path is monotone, so the pieces are too: piece k starts at the first word with piece >= k.
  for (std::size_t k = 0; k < pieces; ++k)
    first[k] = static_cast<std::size_t>(std::lower_bound(piece.begin(), piece.end(), k) - piece.begin());
  return first;
}

}  // namespace persona

// Anchoring a long script to the pieces of its audio: the words recognised in each piece are paired
// with the script along the minimum edit path; each script word goes to the piece of its partner.
#include <algorithm>

#include "persona/core/edit_path.h"
#include "persona/tracker/speech.h"

namespace persona {

std::vector<std::size_t> split_script(const std::vector<std::string>& script,
                                      const std::vector<std::vector<std::string>>& recognised) {
  const std::size_t pieces = recognised.size();
  std::vector<std::size_t> first(pieces + 1, script.size());
  if (pieces == 0) return first;
  std::vector<std::string> hyp;
  std::vector<std::size_t> piece_of;
  for (std::size_t k = 0; k < pieces; ++k)
    for (const auto& w : recognised[k]) {
      hyp.push_back(w);
      piece_of.push_back(k);
    }
  // Piece of every script word: that of its partner on the path (a match or a substitution); a word
  // without one (a deletion) stays with the word before it; leading ones go with the first partner.
  std::vector<std::size_t> piece(script.size(), 0);
  if (!hyp.empty()) {
    const EditPath path = edit_path(script, hyp);
    long last = -1;
    for (std::size_t i = 0; i < script.size(); ++i) {
      if (path.ref_to_hyp[i] >= 0) last = static_cast<long>(piece_of[static_cast<std::size_t>(path.ref_to_hyp[i])]);
      piece[i] = last >= 0 ? static_cast<std::size_t>(last) : pieces;  // pieces: not yet known
    }
    const auto known = std::find_if(piece.begin(), piece.end(), [&](std::size_t p) { return p < pieces; });
    const std::size_t lead = known == piece.end() ? 0 : *known;
    for (auto it = piece.begin(); it != known; ++it) *it = lead;
  }
  // The path is monotone, so the pieces are too: piece k starts at the first word with piece >= k.
  for (std::size_t k = 0; k < pieces; ++k)
    first[k] = static_cast<std::size_t>(std::lower_bound(piece.begin(), piece.end(), k) - piece.begin());
  return first;
}

}  // namespace persona

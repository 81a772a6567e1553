#pragma once
// Minimum edit path between two token sequences (Levenshtein, unit costs): word error rates, phone
// error rates, and anchoring a script to recognised words.
#include <cstddef>
#include <string>
#include <vector>

namespace persona {

struct EditPath {
  std::size_t substitutions = 0, deletions = 0, insertions = 0, matches = 0;
  // Reference index -> hypothesis index on the diagonal of the path (match or substitution), -1 if deleted.
  std::vector<long> ref_to_hyp;
};

// Minimum edit path from ref to hyp (ties prefer the diagonal).
EditPath edit_path(const std::vector<std::string>& ref, const std::vector<std::string>& hyp);

// Substitutions + deletions + insertions from ref to hyp (word error counts for WER).
inline std::size_t edit_distance(const std::vector<std::string>& ref, const std::vector<std::string>& hyp) {
  const EditPath p = edit_path(ref, hyp);
  return p.substitutions + p.deletions + p.insertions;
}

}  // namespace persona

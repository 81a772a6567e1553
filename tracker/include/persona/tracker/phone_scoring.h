#pragma once
// Scoring a phone alignment against the truth: phone error rate (Levenshtein over the phone
// sequences, silence excluded) and the share of reference phone boundaries that the hypothesis
// places within a tolerance (20 ms), matched along the edit path.
#include <cstddef>
#include <string>
#include <vector>

#include "persona/core/edit_path.h"
#include "persona/tracker/phones.h"

namespace persona::scoring {

// Phones without silence, upper case, stress removed; "ax" -> AH (flite), "pau"/"sil"/"sp" dropped.
std::vector<TimedPhone> speech_phones(const std::vector<TimedPhone>& phones);
// The same mapping for one name; "" for silence.
std::string canonical_phone(std::string_view name);

// The edit path is persona's one sequence alignment (persona/core/edit_path.h).
using persona::EditPath;
using persona::edit_distance;
using persona::edit_path;

struct PhoneScore {
  std::size_t ref_phones = 0;
  std::size_t errors = 0;  // S + D + I
  std::size_t substitutions = 0, deletions = 0, insertions = 0;
  std::size_t boundaries = 0;         // reference boundaries (starts and ends of speech phones, shared ones once)
  std::size_t boundaries_within = 0;  // ... placed within the tolerance by a phone on the diagonal of the path
  double abs_error_sum = 0.0;         // seconds, over boundaries that have a matched counterpart
  double signed_error_sum = 0.0;      // hypothesis minus reference, same boundaries: a systematic offset
  std::size_t matched_boundaries = 0;

  double per() const { return ref_phones ? static_cast<double>(errors) / static_cast<double>(ref_phones) : 0.0; }
  double boundary_share() const {
    return boundaries ? static_cast<double>(boundaries_within) / static_cast<double>(boundaries) : 0.0;
  }
  double mean_abs_error() const {
    return matched_boundaries ? abs_error_sum / static_cast<double>(matched_boundaries) : 0.0;
  }
  double mean_signed_error() const {
    return matched_boundaries ? signed_error_sum / static_cast<double>(matched_boundaries) : 0.0;
  }
  PhoneScore& operator+=(const PhoneScore& o);
};

// Scores hyp against ref (both may contain silence; it is removed first).
PhoneScore score_phones(const std::vector<TimedPhone>& ref, const std::vector<TimedPhone>& hyp,
                        double tolerance_s = 0.020);

}  // namespace persona::scoring

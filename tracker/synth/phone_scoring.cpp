#include "persona/tracker/phone_scoring.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

namespace persona::scoring {

std::string canonical_phone(std::string_view name) {
  std::string p;
  for (char c : name) {
    if (std::isdigit(static_cast<unsigned char>(c))) continue;
    p.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  if (p.empty() || p == "SIL" || p == "PAU" || p == "SP" || p == "H#") return "";
  if (p == "AX") return "AH";
  if (p == "AXR") return "ER";
  return p;
}

std::vector<TimedPhone> speech_phones(const std::vector<TimedPhone>& phones) {
  std::vector<TimedPhone> out;
  for (const auto& p : phones) {
    std::string c = canonical_phone(p.phone);
    if (c.empty()) continue;
    out.push_back({c, p.start, p.end});
  }
  return out;
}

PhoneScore& PhoneScore::operator+=(const PhoneScore& o) {
  ref_phones += o.ref_phones;
  errors += o.errors;
  substitutions += o.substitutions;
  deletions += o.deletions;
  insertions += o.insertions;
  boundaries += o.boundaries;
  boundaries_within += o.boundaries_within;
  abs_error_sum += o.abs_error_sum;
  signed_error_sum += o.signed_error_sum;
  matched_boundaries += o.matched_boundaries;
  return *this;
}

PhoneScore score_phones(const std::vector<TimedPhone>& ref_in, const std::vector<TimedPhone>& hyp_in,
                        double tolerance_s) {
  const auto ref = speech_phones(ref_in);
  const auto hyp = speech_phones(hyp_in);
  std::vector<std::string> r, h;
  for (const auto& p : ref) r.push_back(p.phone);
  for (const auto& p : hyp) h.push_back(p.phone);
  const EditPath path = edit_path(r, h);

  PhoneScore s;
  s.ref_phones = ref.size();
  s.substitutions = path.substitutions;
  s.deletions = path.deletions;
  s.insertions = path.insertions;
  s.errors = path.substitutions + path.deletions + path.insertions;

  // Each reference boundary with its candidate hypothesis times: a phone's start is matched by its
  // counterpart's start, its end by its counterpart's end; a boundary shared by two adjacent phones
  // (end of one == start of the next) is one boundary and takes the closer candidate.
  constexpr double kShared = 1e-6;
  std::size_t i = 0;
  while (i < ref.size()) {
    const long hi = path.ref_to_hyp[i];
    // Start of phone i (unless it is the previous phone's end, handled there).
    const bool shared_with_prev = i > 0 && std::abs(ref[i - 1].end - ref[i].start) < kShared;
    if (!shared_with_prev) {
      ++s.boundaries;
      if (hi >= 0) {
        const double d = hyp[static_cast<std::size_t>(hi)].start - ref[i].start;
        s.abs_error_sum += std::abs(d);
        s.signed_error_sum += d;
        ++s.matched_boundaries;
        if (std::abs(d) <= tolerance_s) ++s.boundaries_within;
      }
    }
    // End of phone i, possibly shared with the start of i + 1.
    ++s.boundaries;
    double best = std::numeric_limits<double>::infinity();  // signed; the closer candidate wins
    if (hi >= 0) best = hyp[static_cast<std::size_t>(hi)].end - ref[i].end;
    if (i + 1 < ref.size() && std::abs(ref[i].end - ref[i + 1].start) < kShared) {
      const long hn = path.ref_to_hyp[i + 1];
      if (hn >= 0) {
        const double d = hyp[static_cast<std::size_t>(hn)].start - ref[i + 1].start;
        if (std::abs(d) < std::abs(best)) best = d;
      }
    }
    if (std::isfinite(best)) {
      s.abs_error_sum += std::abs(best);
      s.signed_error_sum += best;
      ++s.matched_boundaries;
      if (std::abs(best) <= tolerance_s) ++s.boundaries_within;
    }
    ++i;
  }
  return s;
}

}  // namespace persona::scoring

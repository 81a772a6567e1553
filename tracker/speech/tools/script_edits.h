#pragma once
// What a script edited from the audio's own line should report, and what it does: the edits an
// actor makes (a word dropped, added or changed), made on the script instead, scored against the
// alignment of the line's own script. Shared by persona_align_eval --edits and the speech tests;
// header-only and free of the reference readers' JSON.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "persona/tracker/speech.h"

namespace persona::reference {

inline std::string joined(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) s += (s.empty() ? "" : " ") + x;
  return s;
}

// One edit of a line's own script (the edits an actor makes, made on the script instead): the
// edited words, and for each of them the unedited script's index of the same word (-1 for a word
// the edit put in).
struct ScriptEdit {
  const char* kind;
  std::vector<std::string> words;
  std::vector<long> from;
  long dropped = -1;  // the unedited index of the word the script no longer has (dropped, changed)
  long added = -1;    // the edited index of the word the audio lacks (added, changed)
};

// A word of `other` that `words` lacks, of four letters or more (a content word, not "a" or "the").
inline std::string foreign_word(const std::vector<std::string>& words, const std::vector<std::string>& other) {
  for (const auto& w : other)
    if (w.size() >= 4 && std::find(words.begin(), words.end(), w) == words.end()) return w;
  return {};
}

// A word dropped (the audio has it and the script not), `foreign` added (the script has it and
// the audio not), and a word changed for `foreign` (both), each alone; none for scripts under
// three words.
inline std::vector<ScriptEdit> edits_of(const std::vector<std::string>& w, const std::string& foreign) {
  std::vector<ScriptEdit> out;
  const long n = static_cast<long>(w.size());
  if (n < 3 || foreign.empty()) return out;
  const auto identity = [&] {
    std::vector<long> f(w.size());
    for (long i = 0; i < n; ++i) f[static_cast<std::size_t>(i)] = i;
    return f;
  };
  {
    ScriptEdit e{"dropped", w, identity()};
    e.dropped = n / 2;
    e.words.erase(e.words.begin() + e.dropped);
    e.from.erase(e.from.begin() + e.dropped);
    out.push_back(std::move(e));
  }
  {
    ScriptEdit e{"added", w, identity()};
    e.added = (n + 1) / 3;
    e.words.insert(e.words.begin() + e.added, foreign);
    e.from.insert(e.from.begin() + e.added, -1);
    out.push_back(std::move(e));
  }
  {
    ScriptEdit e{"changed", w, identity()};
    e.dropped = e.added = (2 * n) / 3;
    e.words[static_cast<std::size_t>(e.added)] = foreign;
    e.from[static_cast<std::size_t>(e.added)] = -1;
    out.push_back(std::move(e));
  }
  return out;
}

// What an edited script's alignment reports, against the alignment of the line's own script.
struct EditOutcome {
  bool added_reported = true;  // the word put in is not in the audio (true where none was)
  bool dropped_listed = true;  // speech outside the script is listed over the word taken out
  std::vector<std::string> wrongly_missing;  // other words reported not in the audio (the own script found them)
  std::size_t within_20ms = 0, boundaries = 0;  // the other words' starts and ends against the own alignment
};

// Speech outside the script listed over `w` (within 0.1 s of it).
inline bool listed_over(const Alignment& a, const TimedWord& w) {
  return std::any_of(a.unscripted.begin(), a.unscripted.end(),
                     [&](const UnscriptedSpeech& x) { return x.start <= w.end + 0.1 && w.start - 0.1 <= x.end; });
}

inline EditOutcome score_edit(const ScriptEdit& e, const Alignment& own, const Alignment& edited) {
  EditOutcome o;
  for (std::size_t k = 0; k < e.words.size() && k < edited.words.size(); ++k) {
    if (static_cast<long>(k) == e.added) continue;
    const TimedWord& u = own.words[static_cast<std::size_t>(e.from[k])];
    if (!u.in_audio) continue;
    const TimedWord& w = edited.words[k];
    if (!w.in_audio) {
      o.wrongly_missing.push_back(e.words[k]);
      continue;
    }
    o.within_20ms += (std::abs(w.start - u.start) <= 0.020) + (std::abs(w.end - u.end) <= 0.020);
    o.boundaries += 2;
  }
  if (e.added >= 0) o.added_reported = !edited.words[static_cast<std::size_t>(e.added)].in_audio;
  if (e.dropped >= 0) o.dropped_listed = listed_over(edited, own.words[static_cast<std::size_t>(e.dropped)]);
  return o;
}

// Edits counted together; an edit whose script fell back to recognition reports none of it.
struct EditTally {
  std::size_t trials = 0, fell_back = 0, added = 0, added_reported = 0, dropped = 0, dropped_listed = 0;
  std::size_t wrongly_missing = 0, within_20ms = 0, boundaries = 0;

  // `edited`: the edited script's alignment, null where it fell back. Returns what it reports.
  std::optional<EditOutcome> add(const ScriptEdit& e, const Alignment& own, const Alignment* edited) {
    ++trials;
    added += e.added >= 0;
    dropped += e.dropped >= 0;
    if (!edited) {
      ++fell_back;
      return std::nullopt;
    }
    const EditOutcome o = score_edit(e, own, *edited);
    added_reported += e.added >= 0 && o.added_reported;
    dropped_listed += e.dropped >= 0 && o.dropped_listed;
    wrongly_missing += o.wrongly_missing.size();
    within_20ms += o.within_20ms;
    boundaries += o.boundaries;
    return o;
  }
  double boundary_share() const { return boundaries ? double(within_20ms) / double(boundaries) : 0.0; }
};

}  // namespace persona::reference

#pragma once
// Reference word alignments of the real-speech folders (Praat TextGrids of the Montreal Forced
// Aligner, PocketSphinx 5 JSON) and the agreement of an alignment's word boundaries with them.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "persona/core/edit_path.h"
#include "persona/tracker/speech.h"

namespace persona::reference {

struct RefWord {
  std::string word;
  double start, end;
};

// Praat TextGrid (long or short text format): the intervals of the tier called `tier`.
inline std::vector<RefWord> read_textgrid(const std::filesystem::path& p, const std::string& tier) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  struct Tok { bool str; std::string v; };
  std::vector<Tok> toks;
  for (std::size_t i = 0; i < s.size();) {
    char c = s[i];
    if (c == '"') {
      std::size_t j = s.find('"', i + 1);
      if (j == std::string::npos) break;
      toks.push_back({true, s.substr(i + 1, j - i - 1)});
      i = j + 1;
    } else if (c == '[') {
      i = s.find(']', i);
      if (i == std::string::npos) break;
      ++i;
    } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.') {
      std::size_t j = i;
      while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' || s[j] == '-' || s[j] == 'e'))
        ++j;
      toks.push_back({false, s.substr(i, j - i)});
      i = j;
    } else {
      ++i;
    }
  }
  std::vector<RefWord> out;
  for (std::size_t i = 0; i + 1 < toks.size(); ++i) {
    if (!(toks[i].str && toks[i].v == "IntervalTier" && toks[i + 1].str && toks[i + 1].v == tier)) continue;
    std::size_t k = i + 2;
    if (k + 2 >= toks.size()) break;
    k += 2;  // xmin, xmax
    const auto n = static_cast<std::size_t>(std::stod(toks[k++].v));
    for (std::size_t m = 0; m < n && k + 2 < toks.size() + 1; ++m, k += 3)
      out.push_back({toks[k + 2].v, std::stod(toks[k].v), std::stod(toks[k + 1].v)});
    break;
  }
  return out;
}

// PocketSphinx 5 JSON alignment: {"w": [{"b", "d", "t"}]}.
inline std::vector<RefWord> read_ps_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  auto j = nlohmann::json::parse(in);
  std::vector<RefWord> out;
  for (const auto& w : j["w"]) {
    std::string t = w["t"];
    double b = w["b"], d = w["d"];
    out.push_back({t, b, b + d});
  }
  return out;
}

// The files of speech-dev that have reference alignments, by id, read from `dir`.
inline std::vector<std::pair<std::string, std::vector<RefWord>>> speech_dev_references(const std::filesystem::path& dir) {
  return {
      {"mfa_acoustic_corpus", read_textgrid(dir / "alignments/mfa/acoustic_corpus.TextGrid", "words")},
      {"mfa_michael", read_textgrid(dir / "alignments/mfa/mfa_michael.TextGrid", "words")},
      {"librivox_ss01_0870", read_ps_json(dir / "alignments/pocketsphinx_librivox/sense_and_sensibility_01_austen_64kb-0870.json")},
      {"librivox_ss01_0880", read_ps_json(dir / "alignments/pocketsphinx_librivox/sense_and_sensibility_01_austen_64kb-0880.json")},
  };
}

// Word boundaries (start and end of every word that both sides have, in order) within `tol`:
// (within, total).
inline std::pair<std::size_t, std::size_t> word_agreement(const std::vector<RefWord>& ref_all, const Alignment& a, double tol) {
  std::vector<RefWord> ref;
  for (const auto& r : ref_all) {
    if (r.word.empty() || r.word[0] == '<') continue;
    std::string w = r.word.substr(0, r.word.find('('));
    auto norm = normalize_text(w);
    if (norm.size() == 1) ref.push_back({norm[0], r.start, r.end});
  }
  std::size_t within = 0, total = 0, j = 0;
  for (const auto& r : ref) {
    // Next hypothesis word with the same spelling (the lists are in the same order).
    std::size_t k = j;
    while (k < a.words.size() && a.words[k].word != r.word && k < j + 3) ++k;
    if (k >= a.words.size() || a.words[k].word != r.word) continue;
    j = k + 1;
    for (double e : {a.words[k].start - r.start, a.words[k].end - r.end}) {
      ++total;
      if (std::fabs(e) <= tol) ++within;
    }
  }
  return {within, total};
}

// Whether the alignment of a script that is not the audio's own line says where the two part:
// every script word the line lacks (by the edit path between them) is not in the audio, and where
// the line has words the script lacks, speech outside the script is listed. A near-copy of the
// line (words the actor left out) is aligned, not thrown away, so this is how it is caught.
inline bool deviations_reported(const Alignment& a, const std::string& own_line) {
  std::vector<std::string> script;
  const std::vector<std::string> own = normalize_text(own_line);
  for (const auto& w : a.words) script.push_back(w.word);
  const EditPath path = edit_path(script, own);
  for (std::size_t k = 0; k < script.size(); ++k) {
    const long j = path.ref_to_hyp[k];
    if ((j < 0 || own[static_cast<std::size_t>(j)] != script[k]) && a.words[k].in_audio) return false;
  }
  return path.insertions + path.substitutions == 0 || !a.unscripted.empty();
}

}  // namespace persona::reference

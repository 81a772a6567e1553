// Pronunciations: cmudict first, flite's lexicon + letter-to-sound rules for the rest.
#include <flite.h>

#include <cctype>
#include <fstream>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include "persona/core/log.h"
#include "persona/tracker/phones.h"
#include "persona/tracker/speech.h"

extern "C" cst_lexicon* cmu_lex_init(void);

namespace persona {

struct Lexicon::Words : std::unordered_map<std::string, std::vector<std::string>> {};

std::size_t Lexicon::size() const { return words_ ? words_->size() : 0; }

Result<Lexicon> Lexicon::load(const std::filesystem::path& cmudict) {
  return capture([&]() -> Lexicon {
    // Read whole and split in place: a stream per line and phone_index per phone made this a third of
    // a process's start-up (about 0.5 s for cmudict's 135,000 lines).
    std::ifstream in(cmudict, std::ios::binary);
    if (!in) fail(ErrorCode::not_found, "cannot open the pronunciation dictionary", cmudict.string());
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    // cmudict's phones carry stress digits (AH0): the name without them, upper case, to its index.
    std::unordered_map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < kNumPhones; ++i) index.emplace(std::string(kPhoneNames[i]), i);
    auto words = std::make_shared<Words>();
    words->reserve(140000);
    auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
    std::size_t pos = 0;
    while (pos < text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      const std::string_view line(text.data() + pos, end - pos);
      pos = end + 1;
      if (line.empty() || line[0] == '#' || line[0] == ';') continue;
      std::size_t i = 0;
      while (i < line.size() && !is_space(line[i])) ++i;
      const std::string_view word = line.substr(0, i);
      if (word.empty() || word.find('(') != std::string_view::npos) continue;  // alternates: the first is used
      std::vector<std::string> phones;
      std::string p;
      while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        if (i < line.size() && line[i] == '#') break;  // a comment after the pronunciation
        p.clear();
        while (i < line.size() && !is_space(line[i])) {
          const char c = line[i++];
          if (!std::isdigit(static_cast<unsigned char>(c))) p += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        }
        if (p.empty()) continue;
        auto found = index.find(p);
        if (found != index.end()) phones.emplace_back(kPhoneNames[found->second]);
      }
      if (!phones.empty()) words->emplace(std::string(word), std::move(phones));
    }
    if (words->empty()) fail(ErrorCode::invalid_data, "the pronunciation dictionary is empty", cmudict.string());
    Lexicon lex;
    lex.words_ = std::move(words);
    return lex;
  });
}

bool Lexicon::contains(std::string_view word) const {
  return words_ && words_->count(std::string(word)) > 0;
}

Pronunciation Lexicon::pronounce(std::string_view word) const {
  Pronunciation p;
  if (words_) {
    auto it = words_->find(std::string(word));
    if (it != words_->end()) {
      p.phones = it->second;
      return p;
    }
  }
  p.phones = flite_pronounce(word);
  p.from_lts = true;
  return p;
}

namespace {

// flite's lexicon is global state and not documented as thread-safe: every use holds this lock.
std::mutex flite_mutex;

cst_lexicon* flite_lexicon() {
  static cst_lexicon* lex = nullptr;
  if (!lex) {
    flite_init();
    lex = cmu_lex_init();
  }
  return lex;
}

std::string flite_word(std::string_view word) {
  std::string w;
  for (char c : word)
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '\'') w += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return w;
}

// flite's phone list (stress digits, "pau") as CMU phones; frees `v`.
std::vector<std::string> cmu_phones(cst_val* v) {
  std::vector<std::string> phones;
  for (const cst_val* p = v; p; p = val_cdr(p)) {
    std::string ph = val_string(val_car(p));
    if (ph.rfind("ax", 0) == 0) ph = "ah";  // flite's schwa
    if (ph == "pau") continue;
    auto idx = phone_index(ph);
    if (idx && *idx != kSilence) phones.emplace_back(kPhoneNames[*idx]);
  }
  delete_val(v);
  return phones;
}

}  // namespace

std::vector<std::string> flite_pronounce(std::string_view word) {
  std::lock_guard lock(flite_mutex);
  cst_lexicon* lex = flite_lexicon();
  const std::string w = flite_word(word);
  if (w.empty() || !lex) return {};
  return cmu_phones(lex_lookup(lex, w.c_str(), nullptr, nullptr));
}

std::vector<std::string> letter_to_sound(std::string_view word) {
  std::lock_guard lock(flite_mutex);
  cst_lexicon* lex = flite_lexicon();
  const std::string w = flite_word(word);
  if (w.empty() || !lex || !lex->lts_rule_set) return {};
  return cmu_phones(lts_apply(w.c_str(), "", lex->lts_rule_set));
}

}  // namespace persona

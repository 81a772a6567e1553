// Pronunciations: cmudict first, flite's lexicon + letter-to-sound rules for the rest.
#include <flite.h>

#include <cctype>
#include <mutex>
#include <sstream>

#include "cmudict.h"
#include "persona/core/log.h"
#include "persona/tracker/phones.h"
#include "persona/tracker/speech.h"

extern "C" cst_lexicon* cmu_lex_init(void);

namespace persona {

struct Lexicon::Words {
  speech::CmuDict dict;
};

std::size_t Lexicon::size() const { return words_ ? words_->dict.words() : 0; }

Result<Lexicon> Lexicon::load(const std::filesystem::path& cmudict) {
  auto dict = speech::CmuDict::load(cmudict);
  if (!dict) return dict.error();
  Lexicon lex;
  lex.words_ = std::make_shared<const Words>(Words{std::move(dict.value())});
  return lex;
}

bool Lexicon::contains(std::string_view word) const { return words_ && words_->dict.find(word).has_value(); }

Pronunciation Lexicon::pronounce(std::string_view word) const {
  Pronunciation p;
  if (auto entry = words_ ? words_->dict.find(word) : std::nullopt) {
    std::istringstream in{std::string(*entry)};
    for (std::string ph; in >> ph;)
      if (auto idx = phone_index(ph); idx && *idx != kSilence) p.phones.emplace_back(kPhoneNames[*idx]);
    if (!p.phones.empty()) return p;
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

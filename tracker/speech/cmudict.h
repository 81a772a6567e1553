#pragma once
// cmudict read once into memory and indexed by entry ("word", "word(2)", ...): a lookup is a binary
// search. Reading it costs ~20 ms, where a PocketSphinx decoder given it as its dictionary spends
// ~0.27 s building its own tables for all 134k entries; the aligning decoders start with none and
// get the words of each script as they are met.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "persona/core/error.h"

namespace persona::speech {

class CmuDict {
 public:
  // Errors: a missing file (not_found), a file with no entry (invalid_data).
  static Result<CmuDict> load(const std::filesystem::path& file);
  // The entry's phones as written ("HH AH L OW"), or nullopt.
  std::optional<std::string_view> find(std::string_view entry) const;
  // The entry and its variants "entry(2)", "entry(3)", ... that follow it, as (name, phones).
  std::vector<std::pair<std::string, std::string_view>> variants(std::string_view word) const;
  // Entries that are no variant of another.
  std::size_t words() const { return words_; }

 private:
  std::shared_ptr<const std::string> text_;  // the file; the views below point into it
  std::vector<std::pair<std::string_view, std::string_view>> entries_;  // (entry, phones), by entry
  std::size_t words_ = 0;
};

}  // namespace persona::speech

#include "cmudict.h"

#include <algorithm>
#include <fstream>

#include <fmt/format.h>

namespace persona::speech {

Result<CmuDict> CmuDict::load(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) return Error{ErrorCode::not_found, "cannot open the pronunciation dictionary", file.string()};
  std::string all(static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  if (!in.read(all.data(), static_cast<std::streamsize>(all.size())))
    return Error{ErrorCode::io, "cannot read the pronunciation dictionary", file.string()};
  CmuDict d;
  d.text_ = std::make_shared<const std::string>(std::move(all));
  const std::string_view text(*d.text_);
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  d.entries_.reserve(text.size() / 20);  // ~24 bytes a line
  for (std::size_t i = 0; i < text.size();) {
    std::size_t end = text.find('\n', i);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(i, end - i);
    i = end + 1;
    while (!line.empty() && is_space(line.back())) line.remove_suffix(1);
    if (line.empty() || line.front() == ';' || line.front() == '#') continue;
    std::size_t k = 0;
    while (k < line.size() && !is_space(line[k])) ++k;
    std::string_view phones = line.substr(k);
    while (!phones.empty() && is_space(phones.front())) phones.remove_prefix(1);
    if (phones.empty()) continue;
    d.entries_.emplace_back(line.substr(0, k), phones);
    if (line.substr(0, k).find('(') == std::string_view::npos) ++d.words_;
  }
  if (d.entries_.empty()) return Error{ErrorCode::invalid_data, "the pronunciation dictionary has no entries", file.string()};
  // Stable: of two lines for one entry the first is kept, as PocketSphinx keeps it. The file is
  // nearly sorted already.
  if (!std::is_sorted(d.entries_.begin(), d.entries_.end(), [](const auto& a, const auto& b) { return a.first < b.first; }))
    std::stable_sort(d.entries_.begin(), d.entries_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return d;
}

std::optional<std::string_view> CmuDict::find(std::string_view entry) const {
  auto it = std::lower_bound(entries_.begin(), entries_.end(), entry, [](const auto& e, std::string_view w) { return e.first < w; });
  if (it == entries_.end() || it->first != entry) return std::nullopt;
  return it->second;
}

std::vector<std::pair<std::string, std::string_view>> CmuDict::variants(std::string_view word) const {
  std::vector<std::pair<std::string, std::string_view>> out;
  auto first = find(word);
  if (!first) return out;
  out.emplace_back(std::string(word), *first);
  for (int k = 2;; ++k) {
    std::string name = fmt::format("{}({})", word, k);
    auto p = find(name);
    if (!p) break;
    out.emplace_back(std::move(name), *p);
  }
  return out;
}

}  // namespace persona::speech

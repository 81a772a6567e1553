#include "persona/tracker/phoneme_map.h"

#include <cctype>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace persona::animation {
namespace {

std::string upper(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) out.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  return out;
}

}  // namespace

std::optional<std::size_t> phone_column(std::string_view phone) {
  std::string p = upper(phone);
  while (!p.empty() && std::isdigit(static_cast<unsigned char>(p.back()))) p.pop_back();
  if (p.empty() || p == "SIL" || p == "PAU" || p == "SP" || p == "H#") return kSilence;
  for (std::size_t i = 0; i < kNumPhones; ++i) {
    if (kPhoneNames[i] == p) return i;
  }
  return std::nullopt;
}

Result<PhonemeMap> parse_phoneme_map(std::string_view json_text, std::string_view source) {
  const std::string where(source);
  auto bad = [&](std::string msg) { return Error{ErrorCode::invalid_data, std::move(msg), where}; };
  nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return bad("not valid JSON");
  if (!doc.is_object() || !doc.contains("rows") || !doc["rows"].is_array())
    return bad("expected an object with a \"rows\" array");

  PhonemeMap map;
  std::array<bool, kNumPhoneColumns> seen{};
  for (const auto& row : doc["rows"]) {
    if (!row.is_object() || !row.contains("phone") || !row["phone"].is_string())
      return bad("every row needs a \"phone\" string");
    const std::string phone = row["phone"].get<std::string>();
    std::optional<std::size_t> col;
    if (upper(phone) == "SIL") {
      col = kSilence;
    } else if (auto c = phone_column(phone); c && *c != kSilence && upper(phone) == kPhoneNames[*c]) {
      col = c;
    }
    if (!col) return bad("unknown phone '" + phone + "' (CMU phones without stress, or SIL)");
    if (seen[*col]) return bad("phone '" + phone + "' appears twice");
    seen[*col] = true;
    if (!row.contains("articulation") || !row["articulation"].is_string() ||
        row["articulation"].get<std::string>().empty())
      return bad("phone '" + phone + "' has no \"articulation\" text");
    map.articulation[*col] = row["articulation"].get<std::string>();

    auto set = [&](std::size_t channel, const nlohmann::json& v, const std::string& what) -> std::optional<Error> {
      if (!v.is_number()) return bad(phone + ": " + what + " is not a number");
      const double x = v.get<double>();
      if (!(x >= 0.0 && x <= 1.0)) return bad(phone + ": " + what + " = " + std::to_string(x) + " is outside [0, 1]");
      map.M(static_cast<Eigen::Index>(channel), static_cast<Eigen::Index>(*col)) = x;
      return std::nullopt;
    };
    if (row.contains("units")) {
      if (!row["units"].is_object()) return bad(phone + ": \"units\" must be an object");
      for (const auto& [name, value] : row["units"].items()) {
        if (auto u = find_unit(name)) {
          if (auto e = set(static_cast<std::size_t>(*u), value, name)) return *e;
          continue;
        }
        // A name without a side sets both (mouthSmile -> mouthSmile_L and mouthSmile_R).
        auto l = find_unit(name + "_L");
        auto r = find_unit(name + "_R");
        if (!l || !r) return bad(phone + ": unknown unit '" + name + "'");
        if (auto e = set(static_cast<std::size_t>(*l), value, name)) return *e;
        if (auto e = set(static_cast<std::size_t>(*r), value, name)) return *e;
      }
    }
    if (row.contains("tongue_out")) {
      if (auto e = set(kTongueChannel, row["tongue_out"], "tongue_out")) return *e;
    }
  }
  for (std::size_t j = 0; j < kNumPhones; ++j) {
    if (!seen[j]) return bad("phone '" + std::string(kPhoneNames[j]) + "' has no row");
  }
  if (!seen[kSilence]) map.articulation[kSilence] = "silence: rest pose (implicit)";
  return map;
}

Result<PhonemeMap> load_phoneme_map(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::not_found, "cannot open the phoneme map", path};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!in.good() && !in.eof()) return Error{ErrorCode::io, "cannot read the phoneme map", path};
  return parse_phoneme_map(ss.str(), path);
}

}  // namespace persona::animation

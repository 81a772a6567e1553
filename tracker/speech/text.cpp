// Script normalisation (numbers, punctuation, non-ASCII) and the phone inventory.
#include <algorithm>
#include <cctype>
#include <string>

#include "persona/core/log.h"
#include "persona/tracker/phones.h"
#include "persona/tracker/speech.h"

namespace persona {

std::optional<std::size_t> phone_index(std::string_view phone) {
  std::string p;
  for (char c : phone) {
    if (std::isdigit(static_cast<unsigned char>(c))) continue;
    p += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  if (p == "SIL") return kSilence;
  for (std::size_t i = 0; i < kNumPhones; ++i)
    if (kPhoneNames[i] == p) return i;
  return std::nullopt;
}

namespace {

const char* const kOnes[] = {"zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
                             "ten", "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen",
                             "seventeen", "eighteen", "nineteen"};
const char* const kTens[] = {"", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"};

void below_thousand(unsigned n, std::vector<std::string>& out) {
  if (n >= 100) {
    out.emplace_back(kOnes[n / 100]);
    out.emplace_back("hundred");
    n %= 100;
    if (n == 0) return;
  }
  if (n < 20) {
    out.emplace_back(kOnes[n]);
  } else {
    out.emplace_back(kTens[n / 10]);
    if (n % 10) out.emplace_back(kOnes[n % 10]);
  }
}

void cardinal(unsigned long long n, std::vector<std::string>& out) {
  if (n == 0) {
    out.emplace_back("zero");
    return;
  }
  static const std::pair<unsigned long long, const char*> scales[] = {
      {1000000000000ULL, "trillion"}, {1000000000ULL, "billion"}, {1000000ULL, "million"}, {1000ULL, "thousand"}};
  for (auto [v, name] : scales) {
    if (n >= v) {
      cardinal(n / v, out);
      out.emplace_back(name);
      n %= v;
    }
  }
  if (n) below_thousand(static_cast<unsigned>(n), out);
}

// "one" -> "first", "twenty" -> "twentieth" (the last word only).
std::string ordinal_of(const std::string& w) {
  static const std::pair<const char*, const char*> irregular[] = {
      {"one", "first"}, {"two", "second"}, {"three", "third"}, {"five", "fifth"},
      {"eight", "eighth"}, {"nine", "ninth"}, {"twelve", "twelfth"}};
  for (auto [a, b] : irregular)
    if (w == a) return b;
  if (!w.empty() && w.back() == 'y') return w.substr(0, w.size() - 1) + "ieth";
  return w + "th";
}

void number_words(const std::string& digits, bool year_like, std::vector<std::string>& out) {
  if (digits.size() > 15) {  // read long digit strings digit by digit
    for (char c : digits) out.emplace_back(kOnes[c - '0']);
    return;
  }
  unsigned long long n = std::stoull(digits);
  if (year_like && digits.size() == 4 && n >= 1100 && n <= 2099 && !(n >= 2000 && n <= 2009) && n % 100 != 0) {
    below_thousand(static_cast<unsigned>(n / 100), out);
    unsigned r = static_cast<unsigned>(n % 100);
    if (r < 10) out.emplace_back("oh");
    below_thousand(r, out);
    return;
  }
  if (digits.size() > 1 && digits[0] == '0') {  // "007"
    for (char c : digits) out.emplace_back(kOnes[c - '0']);
    return;
  }
  cardinal(n, out);
}

// Latin-1 supplement and a few common others -> ASCII; empty when unknown.
std::string transliterate(char32_t c) {
  struct Map { char32_t from, to; const char* ascii; };
  static const Map maps[] = {
      {0xC0, 0xC5, "a"}, {0xC6, 0xC6, "ae"}, {0xC7, 0xC7, "c"}, {0xC8, 0xCB, "e"}, {0xCC, 0xCF, "i"},
      {0xD0, 0xD0, "d"}, {0xD1, 0xD1, "n"}, {0xD2, 0xD6, "o"}, {0xD8, 0xD8, "o"}, {0xD9, 0xDC, "u"},
      {0xDD, 0xDD, "y"}, {0xDF, 0xDF, "ss"}, {0xE0, 0xE5, "a"}, {0xE6, 0xE6, "ae"}, {0xE7, 0xE7, "c"},
      {0xE8, 0xEB, "e"}, {0xEC, 0xEF, "i"}, {0xF0, 0xF0, "d"}, {0xF1, 0xF1, "n"}, {0xF2, 0xF6, "o"},
      {0xF8, 0xF8, "o"}, {0xF9, 0xFC, "u"}, {0xFD, 0xFD, "y"}, {0xFF, 0xFF, "y"}, {0x152, 0x153, "oe"},
      {0x160, 0x161, "s"}, {0x17D, 0x17E, "z"}, {0x178, 0x178, "y"},
      {0x2018, 0x2019, "'"}, {0x201C, 0x201D, " "}, {0x2013, 0x2014, " "}, {0x2026, 0x2026, " "},
      {0xA0, 0xA0, " "}};
  for (const auto& m : maps)
    if (c >= m.from && c <= m.to) return m.ascii;
  return {};
}

// Decodes UTF-8; invalid bytes come back as U+FFFD.
std::u32string decode_utf8(std::string_view s) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    auto b = static_cast<unsigned char>(s[i]);
    int len = b < 0x80 ? 1 : (b >> 5) == 6 ? 2 : (b >> 4) == 14 ? 3 : (b >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + static_cast<std::size_t>(len) > s.size()) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    char32_t c = len == 1 ? b : len == 2 ? (b & 0x1F) : len == 3 ? (b & 0x0F) : (b & 0x07);
    bool ok = true;
    for (int k = 1; k < len; ++k) {
      auto cb = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((cb >> 6) != 2) ok = false;
      c = (c << 6) | (cb & 0x3F);
    }
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    out.push_back(c);
    i += static_cast<std::size_t>(len);
  }
  return out;
}

}  // namespace

std::vector<std::string> normalize_text(std::string_view text, std::vector<std::string>* warnings) {
  // 1. To ASCII.
  std::string ascii;
  std::string dropped;
  for (char32_t c : decode_utf8(text)) {
    if (c < 0x80) {
      ascii += static_cast<char>(c);
      continue;
    }
    std::string t = transliterate(c);
    if (t.empty()) {
      ascii += ' ';
      if (dropped.size() < 40) dropped += "U+" + fmt::format("{:04X}", static_cast<unsigned>(c)) + " ";
    } else {
      ascii += t;
    }
  }
  if (!dropped.empty()) {
    std::string msg = "dropped characters that have no English pronunciation: " + dropped;
    log::warn("{}", msg);
    if (warnings) warnings->push_back(msg);
  }
  // 2. Tokens: runs of letters/digits/apostrophes/periods-in-numbers; hyphens and other punctuation split.
  std::vector<std::string> words;
  std::size_t i = 0;
  const std::size_t n = ascii.size();
  auto is_alpha = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; };
  auto is_digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  while (i < n) {
    char c = ascii[i];
    if (is_digit(c)) {
      std::string digits;
      // Digits, with thousands separators ("12,500").
      while (i < n && (is_digit(ascii[i]) || (ascii[i] == ',' && i + 1 < n && is_digit(ascii[i + 1])))) {
        if (ascii[i] != ',') digits += ascii[i];
        ++i;
      }
      std::string frac;
      if (i + 1 < n && ascii[i] == '.' && is_digit(ascii[i + 1])) {
        ++i;
        while (i < n && is_digit(ascii[i])) frac += ascii[i++];
      }
      std::string suffix;
      while (i < n && is_alpha(ascii[i])) suffix += static_cast<char>(std::tolower(static_cast<unsigned char>(ascii[i++])));
      std::vector<std::string> w;
      bool ordinal = suffix == "st" || suffix == "nd" || suffix == "rd" || suffix == "th";
      number_words(digits, frac.empty() && !ordinal, w);
      if (ordinal && !w.empty()) w.back() = ordinal_of(w.back());
      if (!frac.empty()) {
        w.emplace_back("point");
        for (char d : frac) w.emplace_back(kOnes[d - '0']);
      }
      if (i < n && ascii[i] == '%') {
        w.emplace_back("percent");
        ++i;
      }
      if (!ordinal && suffix == "s") {  // "1990s" -> "nineteen nineties"
        std::string& last = w.back();
        last = last.back() == 'y' ? last.substr(0, last.size() - 1) + "ies" : last + "s";
      } else if (!ordinal && !suffix.empty()) {
        w.push_back(suffix);
      }
      words.insert(words.end(), w.begin(), w.end());
      continue;
    }
    if (is_alpha(c)) {
      std::string w;
      while (i < n && (is_alpha(ascii[i]) || (ascii[i] == '\'' && i + 1 < n && is_alpha(ascii[i + 1]) && !w.empty()))) {
        w += static_cast<char>(std::tolower(static_cast<unsigned char>(ascii[i])));
        ++i;
      }
      words.push_back(w);
      continue;
    }
    if (c == '&') words.emplace_back("and");
    else if (c == '%') words.emplace_back("percent");
    else if (c == '@') words.emplace_back("at");
    ++i;
  }
  return words;
}

}  // namespace persona

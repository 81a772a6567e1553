// Script normalisation and pronunciation lookup (no decoder).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "persona/core/edit_path.h"
#include "persona/tracker/speech.h"

namespace persona {
namespace {

std::string joined(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) s += (s.empty() ? "" : " ") + x;
  return s;
}

TEST(Text, CasePunctuationContractionsHyphens) {
  EXPECT_EQ(joined(normalize_text("Hello, World! Don't stop -- well-known.")), "hello world don't stop well known");
  EXPECT_EQ(joined(normalize_text("It\u2019s \u201cfine\u201d\u2026")), "it's fine");
  EXPECT_EQ(joined(normalize_text("Tom & Jerry")), "tom and jerry");
}

TEST(Text, Numbers) {
  EXPECT_EQ(joined(normalize_text("42")), "forty two");
  EXPECT_EQ(joined(normalize_text("in 1984")), "in nineteen eighty four");
  EXPECT_EQ(joined(normalize_text("2005")), "two thousand five");
  EXPECT_EQ(joined(normalize_text("12,500 people")), "twelve thousand five hundred people");
  EXPECT_EQ(joined(normalize_text("the 3rd and 21st")), "the third and twenty first");
  EXPECT_EQ(joined(normalize_text("3.14")), "three point one four");
  EXPECT_EQ(joined(normalize_text("50%")), "fifty percent");
  EXPECT_EQ(joined(normalize_text("the 1990s")), "the nineteen nineties");
  EXPECT_EQ(joined(normalize_text("1000000")), "one million");
}

TEST(Text, NonAsciiTransliteratedOrDroppedWithWarning) {
  std::vector<std::string> warnings;
  EXPECT_EQ(joined(normalize_text("Caf\u00e9 na\u00efve \u00fcber", &warnings)), "cafe naive uber");
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(joined(normalize_text("snow \u2603 man \xff", &warnings)), "snow man");
  ASSERT_EQ(warnings.size(), 1u);
}

TEST(Text, PhoneIndex) {
  EXPECT_EQ(phone_index("AA"), 0u);
  EXPECT_EQ(phone_index("ah0"), 2u);
  EXPECT_EQ(phone_index("ZH"), 38u);
  EXPECT_EQ(phone_index("SIL"), kSilence);
  EXPECT_FALSE(phone_index("QQ").has_value());
}

TEST(Lexicon, CmudictThenLetterToSound) {
  auto lex = Lexicon::load(default_model_dir() / "cmudict-en-us.dict");
  ASSERT_TRUE(lex) << lex.error().describe();
  EXPECT_GT(lex->size(), 100000u);
  auto hello = lex->pronounce("hello");
  EXPECT_FALSE(hello.from_lts);
  EXPECT_EQ(joined(hello.phones), "HH AH L OW");
  auto oov = lex->pronounce("zorblax");
  EXPECT_TRUE(oov.from_lts);
  ASSERT_FALSE(oov.phones.empty());
  EXPECT_EQ(oov.phones.front(), "Z");
  for (const auto& p : oov.phones) EXPECT_TRUE(phone_index(p).has_value()) << p;
  EXPECT_FALSE(lex->contains("zorblax"));
}

// Letter-to-sound is what a word outside cmudict gets, so it is judged against cmudict itself: a
// fixed sample of its words (every 250th plain entry), each pronounced by the rules alone, scored
// against the nearest of the word's cmudict variants. (Speaking the words with flite would judge the
// rules by themselves: flite pronounces with the same rules.)
TEST(Lexicon, LetterToSoundAgreesWithHeldOutCmudictWords) {
  std::ifstream in(default_model_dir() / "cmudict-en-us.dict");
  ASSERT_TRUE(in.good()) << "no cmudict in " << default_model_dir() << " (package pocketsphinx-en-us)";
  std::map<std::string, std::vector<std::vector<std::string>>> variants;
  std::vector<std::string> sample;
  std::size_t plain = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    const std::string base = word.substr(0, word.find('('));
    const bool alphabetic = base.size() >= 3 && std::all_of(base.begin(), base.end(), [](char c) { return c >= 'a' && c <= 'z'; });
    if (!alphabetic) continue;
    std::vector<std::string> phones;
    for (std::string p; ls >> p;) phones.push_back(p);
    variants[base].push_back(phones);
    if (word == base && plain++ % 250 == 0) sample.push_back(base);
  }
  ASSERT_GT(sample.size(), 400u);
  std::size_t phones = 0, errors = 0, exact = 0;
  for (const std::string& w : sample) {
    const auto lts = letter_to_sound(w);
    std::size_t best = std::numeric_limits<std::size_t>::max(), length = 0;
    for (const auto& v : variants[w]) {
      const std::size_t e = edit_distance(v, lts);
      if (e < best) best = e, length = v.size();
    }
    phones += length;
    errors += best;
    exact += best == 0 ? 1 : 0;
  }
  const double per = double(errors) / double(phones), word_acc = double(exact) / double(sample.size());
  std::printf("letter-to-sound on %zu held-out cmudict words: PER %.1f%%, %.1f%% of words exact\n", sample.size(),
              100 * per, 100 * word_acc);
  // Measured: PER 6.9%, 68.2% of the 469 words exact (flite 2.2's rules; deterministic). The bounds
  // leave two points for another flite release; a rule set that lost its way fails.
  EXPECT_LE(per, 0.09);
  EXPECT_GE(word_acc, 0.66);
}

TEST(Lexicon, FliteSchwaIsAH) {
  auto p = flite_pronounce("sofa");
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.back(), "AH");
}

TEST(Lexicon, MissingDictionaryIsNotFound) {
  auto lex = Lexicon::load("/nonexistent/cmudict.dict");
  ASSERT_FALSE(lex);
  EXPECT_EQ(lex.error().code, ErrorCode::not_found);
}

}  // namespace
}  // namespace persona

namespace persona {
namespace {

std::vector<std::string> words(const char* s) { return normalize_text(s); }

// Recognised words spread evenly over [start, end] of a piece whose speech spans [speech_start, speech_end].
HeardPiece heard(const char* text, double start, double end, double speech_start, double speech_end) {
  HeardPiece h;
  const auto w = words(text);
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double step = (end - start) / static_cast<double>(w.size());
    h.words.push_back({w[i], start + step * static_cast<double>(i), start + step * static_cast<double>(i + 1), 1.0});
  }
  h.speech_start = speech_start;
  h.speech_end = speech_end;
  return h;
}
HeardPiece heard(const char* text) { return heard(text, 0.1, 2.0, 0.1, 2.0); }

using Cuts = std::vector<std::size_t>;

TEST(SplitScript, RecognisedWordsAnchorThePieces) {
  const auto script = words("the cat sat on the mat and then the dog ran far away from home");
  // Exact recognition: the cuts fall where the pieces' words change.
  EXPECT_EQ(split_script(script, {heard("the cat sat on the mat"), heard("and then the dog"), heard("ran far away from home")}),
            (Cuts{0, 6, 10, 15}));
  // Errors inside pieces: substitutions, a dropped word, an inserted word move no cut.
  EXPECT_EQ(split_script(script, {heard("a cat sat on mat"), heard("and then uh the dog"), heard("ran away from home")}),
            (Cuts{0, 6, 10, 15}));
  EXPECT_EQ(split_script(script, {}), (Cuts{15}));
}

TEST(SplitScript, WordsMissedAtACutGoWhereSpeechIsUnexplained) {
  const auto script = words("the cat sat on the mat and then the dog ran far away from home");
  // "and" was not heard; the first piece's words reach its speech end, the second's start late.
  EXPECT_EQ(split_script(script, {heard("the cat sat on the mat"), heard("then the dog", 0.6, 1.8, 0.2, 1.8),
                                  heard("ran far away from home")}),
            (Cuts{0, 6, 10, 15}));
  // "mat" was not heard; the first piece's speech goes on after its last word.
  EXPECT_EQ(split_script(script, {heard("the cat sat on the", 0.1, 1.7, 0.1, 2.0), heard("and then the dog"),
                                  heard("ran far away from home")}),
            (Cuts{0, 6, 10, 15}));
}

TEST(SplitScript, PiecesWithNothingRecognised) {
  const auto script = words("the cat sat on the mat and then the dog ran far away from home");
  // Speech in which nothing was recognised holds the words missing around it.
  EXPECT_EQ(split_script(script, {heard("the cat sat on the mat"), heard("", 0, 0, 0.1, 1.5),
                                  heard("the dog ran far away from home")}),
            (Cuts{0, 6, 8, 15}));
  // Silence holds none.
  EXPECT_EQ(split_script(script, {heard("the cat sat on the mat"), heard("", 0, 0, 0, 0), heard("and then the dog"),
                                  heard("ran far away from home")}),
            (Cuts{0, 6, 6, 10, 15}));
  // Nothing recognised anywhere: the words are dealt out by the length of each piece's speech (1 s, 3 s).
  EXPECT_EQ(split_script(script, {heard("", 0, 0, 0.5, 1.5), heard("", 0, 0, 0.0, 3.0)}), (Cuts{0, 4, 15}));
}

}  // namespace
}  // namespace persona

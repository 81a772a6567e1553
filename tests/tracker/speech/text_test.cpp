// Script normalisation and pronunciation lookup (no decoder).
#include <gtest/gtest.h>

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

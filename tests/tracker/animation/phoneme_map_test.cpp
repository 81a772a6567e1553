#include <gtest/gtest.h>

#include "persona/tracker/phoneme_map.h"

using namespace persona;
using namespace persona::animation;

namespace {
const std::string kMapPath = std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json";

std::size_t col(const char* p) { return *phone_column(p); }
}  // namespace

TEST(PhonemeMap, BundledTableLoadsWithEveryPhoneDocumentedAndInRange) {
  auto m = load_phoneme_map(kMapPath);
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_EQ(m->M.rows(), 47);
  EXPECT_EQ(m->M.cols(), 40);
  EXPECT_GE(m->M.minCoeff(), 0.0);
  EXPECT_LE(m->M.maxCoeff(), 1.0);
  for (std::size_t j = 0; j < kNumPhones; ++j) {
    EXPECT_FALSE(m->articulation[j].empty()) << kPhoneNames[j];
    EXPECT_GT(m->M.col(static_cast<Eigen::Index>(j)).sum(), 0.0) << kPhoneNames[j] << " has an empty row";
  }
  EXPECT_EQ(m->M.col(static_cast<Eigen::Index>(kSilence)).norm(), 0.0) << "silence must be the rest pose";
}

TEST(PhonemeMap, EncodesTheArticulationRules) {
  auto m = load_phoneme_map(kMapPath).value();
  // Jaw height follows vowel openness.
  EXPECT_GT(m.at(col("AA"), Unit::jawOpen), m.at(col("AE"), Unit::jawOpen));
  EXPECT_GT(m.at(col("AE"), Unit::jawOpen), m.at(col("AH"), Unit::jawOpen));
  EXPECT_GT(m.at(col("AH"), Unit::jawOpen), m.at(col("EH"), Unit::jawOpen));
  EXPECT_GT(m.at(col("EH"), Unit::jawOpen), m.at(col("IH"), Unit::jawOpen));
  EXPECT_GE(m.at(col("IH"), Unit::jawOpen), m.at(col("IY"), Unit::jawOpen));
  // Bilabials press the lips with the jaw nearly closed.
  for (auto p : {"P", "B", "M"}) {
    EXPECT_GE(m.at(col(p), Unit::chinLowerRaise), 0.4) << p;
    EXPECT_LE(m.at(col(p), Unit::jawOpen), 0.1) << p;
  }
  for (auto p : {"F", "V"}) EXPECT_GE(m.at(col(p), Unit::lipsLowerClose), 0.5) << p;
  for (auto p : {"UW", "OW", "W", "OY", "AO"}) EXPECT_GT(m.at(col(p), Unit::lipsFunnel) + m.at(col(p), Unit::lipsPucker), 0.4) << p;
  for (auto p : {"IY", "IH", "EY"}) EXPECT_GT(m.at(col(p), Unit::lipsStretch_L), 0.2) << p;
  EXPECT_EQ(m.at(col("IY"), Unit::mouthSmile_L), m.at(col("IY"), Unit::mouthSmile_R)) << "side-less names set both";
  for (auto p : {"TH", "DH"}) EXPECT_GE(m.tongue(col(p)), 0.4) << p;
  EXPECT_GT(m.tongue(col("L")), 0.0);
  EXPECT_EQ(m.tongue(col("AA")), 0.0);
}

TEST(PhonemeMap, PhoneColumnLookup) {
  EXPECT_EQ(phone_column("AA"), 0u);
  EXPECT_EQ(phone_column("ah0"), phone_column("AH"));
  EXPECT_EQ(phone_column("ZH"), kNumPhones - 1);
  EXPECT_EQ(phone_column("SIL"), kSilence);
  EXPECT_EQ(phone_column("pau"), kSilence);
  EXPECT_FALSE(phone_column("XX").has_value());
}

TEST(PhonemeMap, RejectsBadTables) {
  auto full = [](const std::string& extra_row, const std::string& skip) {
    std::string s = R"({"rows": [)";
    bool first = true;
    for (auto p : kPhoneNames) {
      if (p == skip) continue;
      s += (first ? "" : ",") + std::string(R"({"phone": ")") + std::string(p) + R"(", "articulation": "x", "units": {"jawOpen": 0.2}})";
      first = false;
    }
    if (!extra_row.empty()) s += "," + extra_row;
    return s + "]}";
  };
  EXPECT_TRUE(parse_phoneme_map(full("", "")).ok());
  EXPECT_FALSE(parse_phoneme_map(full("", "ZH")).ok()) << "a missing phone";
  EXPECT_FALSE(parse_phoneme_map(full(R"({"phone": "AA", "articulation": "x"})", "")).ok()) << "a duplicate";
  EXPECT_FALSE(parse_phoneme_map(full(R"({"phone": "QQ", "articulation": "x"})", "")).ok()) << "unknown phone";
  EXPECT_FALSE(parse_phoneme_map(full(R"({"phone": "SIL", "articulation": "x", "units": {"nope": 0.1}})", "")).ok());
  EXPECT_FALSE(parse_phoneme_map(full(R"({"phone": "SIL", "articulation": "x", "units": {"jawOpen": 1.5}})", "")).ok());
  EXPECT_FALSE(parse_phoneme_map(full(R"({"phone": "SIL", "units": {}})", "")).ok()) << "undocumented row";
  EXPECT_FALSE(parse_phoneme_map("{not json").ok());
  auto missing = load_phoneme_map("/nonexistent/phone_to_units.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::not_found);
}

// Real speech (../shared/data/speech-dev; skipped when absent): transcript-mode word boundaries
// against reference alignments, and recognition WER against stock pocketsphinx_continuous.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/speech.h"
#include "stock_pocketsphinx.h"

namespace persona {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(PERSONA_SHARED_DATA_DIR) / "speech-dev";

struct RefWord {
  std::string word;
  double start, end;
};

// Praat TextGrid (long or short text format): the intervals of the tier called `tier`.
std::vector<RefWord> read_textgrid(const fs::path& p, const std::string& tier) {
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
std::vector<RefWord> read_ps_json(const fs::path& p) {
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

std::map<std::string, std::string> transcripts() {
  std::map<std::string, std::string> m;
  std::ifstream in(kDir / "transcripts.tsv");
  std::string line;
  while (std::getline(in, line)) {
    auto tab = line.find('\t');
    if (tab != std::string::npos) m[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return m;
}

SpeechEngine& engine() {
  static SpeechEngine e = std::move(SpeechEngine::create().value());
  return e;
}

// Word boundaries (start and end of every word that both sides have, in order) within `tol`.
std::pair<std::size_t, std::size_t> word_agreement(const std::vector<RefWord>& ref_all, const Alignment& a, double tol) {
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

TEST(SpeechDev, TranscriptWordBoundariesAgreeWithReferences) {
  if (!fs::exists(kDir / "transcripts.tsv")) GTEST_SKIP() << "no " << kDir << " (shared evaluation data)";
  auto text = transcripts();
  struct Case { std::string id; std::vector<RefWord> ref; };
  std::vector<Case> cases = {
      {"mfa_acoustic_corpus", read_textgrid(kDir / "alignments/mfa/acoustic_corpus.TextGrid", "words")},
      {"mfa_michael", read_textgrid(kDir / "alignments/mfa/mfa_michael.TextGrid", "words")},
      {"librivox_ss01_0870", read_ps_json(kDir / "alignments/pocketsphinx_librivox/sense_and_sensibility_01_austen_64kb-0870.json")},
      {"librivox_ss01_0880", read_ps_json(kDir / "alignments/pocketsphinx_librivox/sense_and_sensibility_01_austen_64kb-0880.json")},
  };
  std::size_t within = 0, total = 0, within20 = 0;
  for (const auto& c : cases) {
    ASSERT_FALSE(c.ref.empty()) << c.id;
    auto clip = load_audio(kDir / "wav16k" / (c.id + ".wav"));
    ASSERT_TRUE(clip) << clip.error().describe();
    AlignReport rep;
    auto a = engine().align_transcript(*clip, text[c.id], &rep);
    ASSERT_TRUE(a) << a.error().describe();
    EXPECT_FALSE(rep.script_mismatch) << c.id << " gap " << rep.score_gap_per_frame;
    auto [w, t] = word_agreement(c.ref, *a, 0.050);
    auto [w20, t20] = word_agreement(c.ref, *a, 0.020);
    std::printf("%s: %s, gap %.1f, %zu/%zu word boundaries within 50 ms, %zu within 20 ms\n", c.id.c_str(),
                rep.route.c_str(), rep.score_gap_per_frame, w, t, w20);
    within += w;
    total += t;
    within20 += w20;
    (void)t20;
  }
  std::printf("real speech, transcript mode: %.1f%% of %zu word boundaries within 50 ms (%.1f%% within 20 ms)\n",
              100.0 * within / total, total, 100.0 * within20 / total);
  // Measured 91.1% of 180 within 50 ms (77.2% within 20 ms). Bound 6 points below.
  EXPECT_GT(total, 150u);
  EXPECT_GE(double(within) / total, 0.85);
}

TEST(SpeechDev, RecognitionBeatsStockPocketsphinx) {
  if (!fs::exists(kDir / "transcripts.tsv")) GTEST_SKIP() << "no " << kDir << " (shared evaluation data)";
  const fs::path model = default_model_dir();
  std::size_t n_ref = 0, err_ours = 0, err_stock = 0, stock_words = 0;
  for (const auto& [id, txt] : transcripts()) {
    const fs::path wav = kDir / "wav16k" / (id + ".wav");
    auto ref = normalize_text(txt);
    n_ref += ref.size();
    auto clip = load_audio(wav);
    ASSERT_TRUE(clip) << clip.error().describe();
    auto a = engine().recognize(*clip);
    ASSERT_TRUE(a) << a.error().describe();
    std::vector<std::string> hyp;
    for (const auto& w : a->words) hyp.push_back(w.word);
    err_ours += scoring::edit_distance(ref, hyp);
    // The baseline must have run: pocketsphinx is in scripts/packages.txt, so a failure is a broken set-up.
    auto stock = stock_pocketsphinx_hypothesis(wav, model);
    ASSERT_TRUE(stock) << stock.error().describe();
    const auto stock_hyp = normalize_text(*stock);
    stock_words += stock_hyp.size();
    err_stock += scoring::edit_distance(ref, stock_hyp);
  }
  std::printf("real speech WER: persona %.1f%% (%zu/%zu), stock pocketsphinx_continuous %.1f%% (%zu/%zu)\n",
              100.0 * err_ours / n_ref, err_ours, n_ref, 100.0 * err_stock / n_ref, err_stock, n_ref);
  // A baseline that heard (almost) nothing would make every comparison below pass.
  std::printf("stock pocketsphinx_continuous: %zu words out for %zu reference words\n", stock_words, n_ref);
  EXPECT_GE(stock_words, n_ref / 2) << "the stock baseline produced too few words to be a baseline";
  EXPECT_LT(err_ours, err_stock);
  // Measured 20% fewer errors (docs/speech.md); the goal, 25%, is not reached yet.
  EXPECT_LE(double(err_ours), 0.85 * double(err_stock));
}

}  // namespace
}  // namespace persona

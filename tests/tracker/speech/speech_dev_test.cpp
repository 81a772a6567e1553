// Real speech (../shared/data/speech-dev and speech-robust; skipped when absent): transcript-mode word
// boundaries against reference alignments, every file's own script held and another line's caught,
// edited scripts held and their edits reported, recognition WER against stock
// pocketsphinx_continuous, and scripts held through laughter, hesitations and cut-off words.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>
#include <vector>

#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/speech.h"
#include "reference_alignments.h"
#include "script_edits.h"
#include "stock_pocketsphinx.h"

namespace persona {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(PERSONA_SHARED_DATA_DIR) / "speech-dev";

// transcripts.tsv's (id, script) pairs, in the file's order.
std::vector<std::pair<std::string, std::string>> transcript_lines() {
  std::vector<std::pair<std::string, std::string>> lines;
  std::ifstream in(kDir / "transcripts.tsv");
  for (std::string l; std::getline(in, l);)
    if (const auto tab = l.find('\t'); tab != std::string::npos) lines.emplace_back(l.substr(0, tab), l.substr(tab + 1));
  return lines;
}

std::map<std::string, std::string> transcripts() {
  const auto lines = transcript_lines();
  return {lines.begin(), lines.end()};
}

SpeechEngine& engine() {
  static SpeechEngine e = std::move(SpeechEngine::create().value());
  return e;
}

TEST(SpeechDev, TranscriptWordBoundariesAgreeWithReferences) {
  if (!fs::exists(kDir / "transcripts.tsv")) GTEST_SKIP() << "no " << kDir << " (shared evaluation data)";
  auto text = transcripts();
  std::size_t within = 0, total = 0, within20 = 0;
  for (const auto& [id, ref] : reference::speech_dev_references(kDir)) {
    ASSERT_FALSE(ref.empty()) << id;
    auto clip = load_audio(kDir / "wav16k" / (id + ".wav"));
    ASSERT_TRUE(clip) << clip.error().describe();
    AlignReport rep;
    auto a = engine().align_transcript(*clip, text[id], &rep);
    ASSERT_TRUE(a) << a.error().describe();
    EXPECT_FALSE(rep.script_mismatch) << id << " gap " << rep.score_gap_per_frame;
    auto [w, t] = reference::word_agreement(ref, *a, 0.050);
    auto [w20, t20] = reference::word_agreement(ref, *a, 0.020);
    std::printf("%s: %s, gap %.1f, %zu/%zu word boundaries within 50 ms, %zu within 20 ms\n", id.c_str(),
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

// Every file against its own script (the goal: none falls back) and against another line's, the
// file 19 further on in transcripts.tsv (reported as not matching). persona_align_eval prints the
// same, per file (docs/speech.md).
TEST(SpeechDev, OwnScriptsHoldAndOtherLinesScriptsAreCaught) {
  if (!fs::exists(kDir / "transcripts.tsv")) GTEST_SKIP() << "no " << kDir << " (shared evaluation data)";
  const auto lines = transcript_lines();
  ASSERT_GE(lines.size(), 20u);
  std::vector<AudioClip> clips;
  std::size_t fallbacks = 0, caught = 0;
  for (const auto& [id, script] : lines) {
    auto clip = load_audio(kDir / "wav16k" / (id + ".wav"));
    ASSERT_TRUE(clip) << clip.error().describe();
    AlignReport rep;
    auto a = engine().align_transcript(*clip, script, &rep);
    ASSERT_TRUE(a) << a.error().describe();
    if (rep.used_recognition) {
      ++fallbacks;
      std::printf("%s fell back: %s\n", id.c_str(), rep.warnings.empty() ? "" : rep.warnings.back().c_str());
    }
    clips.push_back(std::move(*clip));
  }
  constexpr std::size_t kStep = 19;
  std::size_t trials = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::size_t j = (i + kStep) % lines.size();
    if (lines[j].second == lines[i].second) continue;  // the same line: not another's (as persona_align_eval)
    ++trials;
    AlignReport rep;
    auto a = engine().align_transcript(clips[i], lines[j].second, &rep);
    ASSERT_TRUE(a) << a.error().describe();
    // Thrown away, or (a near-copy of the audio's line) aligned with the words the line lacks
    // reported as not in the audio.
    if (rep.script_mismatch || reference::deviations_reported(*a, lines[i].second)) ++caught;
    else std::printf("audio %s took the script of %s\n", lines[i].first.c_str(), lines[j].first.c_str());
  }
  std::printf("speech-dev: %zu of %zu fell back; other lines' scripts caught on %zu of %zu\n", fallbacks, lines.size(),
              caught, trials);
  // The goal, none (measured 0 of 38): mfa_creaky (16.6/frame below free phone decoding) holds with
  // the model adapted to its line; 2 fell back before the plain grammar's retry with wider beams
  // (mfa_extra_falsetto2: no path).
  EXPECT_EQ(fallbacks, 0u);
  // The goal, 95% (measured 38 of 38). Two are near-copies of their audio's phrase with words added
  // ("you know montreal forced aligner" over "montreal forced aligner"): before squeezed words were
  // checked at full resolution they were aligned whole, 36 of 38.
  ASSERT_GE(trials, 20u);
  EXPECT_GE(20 * caught, 19 * trials);
}

// Every script of three words or more edited three ways, each alone (reference::edits_of: a word
// dropped, a word of the next line's added, a word changed for it), against the alignment of the
// line's own script. persona_align_eval --edits prints the same, per edit (docs/speech.md).
TEST(SpeechDev, EditedScriptsHoldAndReportTheirEdits) {
  if (!fs::exists(kDir / "transcripts.tsv")) GTEST_SKIP() << "no " << kDir << " (shared evaluation data)";
  const auto lines = transcript_lines();
  ASSERT_GE(lines.size(), 20u);
  reference::EditTally t;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    auto clip = load_audio(kDir / "wav16k" / (lines[i].first + ".wav"));
    ASSERT_TRUE(clip) << clip.error().describe();
    AlignReport own_rep;
    auto own = engine().align_transcript(*clip, lines[i].second, &own_rep);
    ASSERT_TRUE(own) << own.error().describe();
    const std::vector<std::string> w = normalize_text(lines[i].second);
    if (own_rep.used_recognition || own->words.size() != w.size()) continue;  // nothing to measure an edit against
    const std::string foreign = reference::foreign_word(w, normalize_text(lines[(i + 1) % lines.size()].second));
    for (const reference::ScriptEdit& e : reference::edits_of(w, foreign)) {
      AlignReport rep;
      auto a = engine().align_transcript(*clip, reference::joined(e.words), &rep);
      ASSERT_TRUE(a) << a.error().describe();
      t.add(e, *own, !rep.used_recognition && a->words.size() == e.words.size() ? &*a : nullptr);
    }
  }
  std::printf("speech-dev edits: %zu of %zu fell back; %zu of %zu words put in reported not in the audio, %zu of %zu "
              "spoken words taken out listed; %zu other words reported not in the audio; %.1f%% of %zu boundaries "
              "within 20 ms of the unedited alignment\n",
              t.fell_back, t.trials, t.added_reported, t.added, t.dropped_listed, t.dropped, t.wrongly_missing,
              100 * t.boundary_share(), t.boundaries);
  ASSERT_GE(t.trials, 60u);
  // The goals are no fallback, every edit reported and 85% of the boundaries within 20 ms.
  // Measured: 6 of 84 fall back, 35 of the 56 words put in are reported (24 of 28 added, 11 of 28
  // changed) and 24 of the 56 spoken words taken out are listed (13 of 28 dropped, 11 of 28
  // changed; 21 before quiet silences were checked: most of the rest are put on a silence over
  // quiet speech that recognition cannot name, or on their neighbours), 13 other words are
  // reported not in the audio, 90.8% of 1554 boundaries. The bounds hold those figures. (28
  // scripts since mfa_creaky's own holds, adapted to its line; 27 before.)
  EXPECT_LE(t.fell_back, 6u);
  EXPECT_GE(t.added_reported, 35u);
  EXPECT_GE(t.dropped_listed, 24u);
  EXPECT_LE(t.wrongly_missing, 13u);
  EXPECT_GE(t.boundary_share(), 0.85);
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

// The speech-robust phrases: "montreal forced aligner" said with laughter between the words, hesitated,
// with cut-off starts and repeats, with long internal silences and with an unknown word. Each is aligned
// to its script; the script of another sentence is refused on every one.
TEST(SpeechRobust, ScriptsHoldThroughLaughterHesitationsAndCutOffs) {
  const fs::path dir = fs::path(PERSONA_SHARED_DATA_DIR) / "speech-robust";
  if (!fs::exists(dir / "transcripts.tsv")) GTEST_SKIP() << "no " << dir << " (shared evaluation data)";
  // How many tokens of the annotation the script lacks (cut-off starts, repeats, hesitations, laughter).
  std::map<std::string, std::size_t> annotated_tokens;
  {
    std::ifstream ann(dir / "annotated.tsv");
    for (std::string l; std::getline(ann, l);)
      if (const auto t = l.find('\t'); t != std::string::npos) {
        std::istringstream tokens(l.substr(t + 1));
        annotated_tokens[l.substr(0, t)] = static_cast<std::size_t>(std::distance(
            std::istream_iterator<std::string>(tokens), std::istream_iterator<std::string>()));
      }
  }
  std::ifstream in(dir / "transcripts.tsv");
  std::string line;
  std::size_t files = 0, fallbacks = 0, wrong_caught = 0;
  while (std::getline(in, line)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    const std::string id = line.substr(0, tab), script = line.substr(tab + 1);
    auto clip = load_audio(dir / "wav16k" / (id + ".wav"));
    ASSERT_TRUE(clip) << clip.error().describe();
    ++files;
    AlignReport rep;
    auto a = engine().align_transcript(*clip, script, &rep);
    ASSERT_TRUE(a) << a.error().describe();
    if (rep.used_recognition) ++fallbacks;
    std::size_t found = 0;
    for (const auto& w : a->words) found += w.in_audio ? 1 : 0;
    std::printf("%s (%.1f s): %s, gap %.1f, %zu unscripted\n", id.c_str(), clip->duration(),
                rep.used_recognition ? "fell back to recognition" : "aligned", rep.score_gap_per_frame,
                a->unscripted.size());
    if (!rep.used_recognition) {
      EXPECT_EQ(found, normalize_text(script).size()) << id << ": every word is spoken";
    }
    // Repeated words and cut-off starts (mfa_cutoff*): each is speech outside the script; at least
    // half of them listed (measured 10 of 9 and 10 of 11: a long cut-off can be listed as two).
    if (id.find("cutoff") != std::string::npos) {
      const std::size_t extra = annotated_tokens[id] - normalize_text(script).size();
      EXPECT_GE(2 * a->unscripted.size(), extra) << id << ": " << a->unscripted.size() << " listed of " << extra;
    }
    AlignReport wrong;
    auto w = engine().align_transcript(*clip, "the birch canoe slid on the smooth planks", &wrong);
    ASSERT_TRUE(w) << w.error().describe();
    wrong_caught += wrong.script_mismatch ? 1 : 0;
  }
  std::printf("speech-robust: %zu of %zu fell back; another sentence's script caught on %zu\n", fallbacks, files,
              wrong_caught);
  EXPECT_EQ(files, 6u);
  // Measured none. Before retakes in the grammar, 2 of 6 (mfa_cutoff, mfa_cutoffprogressive: 41% and
  // 32% of the speech left unaligned by repeated words and cut-off starts; docs/speech.md).
  EXPECT_EQ(fallbacks, 0u);
  EXPECT_EQ(wrong_caught, files);
}

}  // namespace
}  // namespace persona

// The known-script passes (README "align_transcript"): the script's pronunciations (prepare), the
// word grammar (align_words) or the public route's phone grammar (align_grammar), free phone
// decoding as the mismatch reference (phones), and the state alignment (align_states, viterbi);
// transcript() runs them in turn on one utterance.
#include <sphinxbase/bitvec.h>
#include <sphinxbase/fsg_model.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "engine_impl.h"
#include "ps_internal.h"

namespace persona {
namespace in = speech::internal;
using namespace speech::detail;

namespace {

const char* const kAlignSearch = "persona-align";
// State alignment: a word's phones are searched within this much of the word grammar's span.
constexpr double kBandS = 0.3;

// The robust word grammar's priors (log-probabilities per use; the grammar shifts 1e-8 to ~ -180,
// ~11 frames of a clear acoustic preference). Silence is as free as in the plain grammar. The
// noises' priors moved nothing measurable between 1e-3 and 1e-1 (a noise's acoustic score decides
// it). A hesitation the script lacks, or a skipped script word, costs 1e-20 (~ -450): at 1e-3
// hesitations took coughs and parts of words, at 1e-6 skips took words behind a cough (the
// spliced-noise test: 70.9% of boundaries within 20 ms of the truth at 1e-6, 81.5% at 1e-20).
// Retakes (a script word said again, or cut off after 2 or 3 phones) cost as much as a
// hesitation.
constexpr double kSilenceP = 0.5;
constexpr double kNoiseP = 1e-3;   // [NOISE] (+NSN+): breaths, clicks, coughs
constexpr double kSpeechP = 1e-4;  // [SPEECH] (+SPN+): speech the script does not hold
constexpr double kHesitationP = 1e-20;
constexpr double kSkipP = 1e-20;
constexpr double kSkipMoreP = 1e-1;  // each further word of a run skipped at once
constexpr std::size_t kMaxSkipRun = 3;  // words
constexpr double kRetakeP = 1e-30;
// Past this gap below free phone decoding (per frame) a script is another line's (flite:
// 17.7-36.6), not an edit of this one (one word changed: up to 16.3; "steady" dropped: 19) nor a
// voice the model scores badly (speech-dev's creaky line: 16.6): no second round, no adaptation.
constexpr double kOtherLineGap = 25.0;
// The plain word grammar's beams where the default ones (1e-48) lose every path.
constexpr double kWideBeam = 1e-80;

// Widens a decoder's beams for the searches made while it lives (a search reads them when it is
// made), and puts its own back after, whatever happens.
class WideBeams {
 public:
  explicit WideBeams(cmd_ln_t* config) : config_(config) {
    for (std::size_t i = 0; i < std::size(kNames); ++i) {
      kept_[i] = cmd_ln_float_r(config_, kNames[i]);
      cmd_ln_set_float_r(config_, kNames[i], kWideBeam);
    }
  }
  ~WideBeams() {
    for (std::size_t i = 0; i < std::size(kNames); ++i) cmd_ln_set_float_r(config_, kNames[i], kept_[i]);
  }
  WideBeams(const WideBeams&) = delete;
  WideBeams& operator=(const WideBeams&) = delete;

 private:
  static constexpr const char* kNames[] = {"-beam", "-pbeam", "-wbeam"};
  cmd_ln_t* config_;
  double kept_[std::size(kNames)] = {};
};
constexpr std::size_t kPartPhones[] = {2, 3};  // a cut-off start keeps this many phones (of a longer word)
// Words recognition heard where the audio parts from the script (with_heard_words) are only
// proposals: recognition hears words in coughs ("if", 0.8 s of cough, in the spliced-noise test)
// and mishears words that are there ("on" for "all"). A heard word the script lacks costs what a
// variant does, passing over it nothing; one heard in a script word's place costs what a skip
// does. The acoustic score has to want them.
constexpr double kHeardP = 1e-8;
constexpr double kInsteadP = 1e-20;

// The robust word grammar: one state per gap (before word k, k = 0..n; n final), each with loops
// of silence, the model's noise fillers, the hesitations the script lacks and retakes (word k - 1
// again, words k - 1 and k cut off); word k leads from state k to k + 1, or is skipped. Retakes
// follow the take of the script (a path paying for them before it would fall out of the beam
// before the take that counts). Returns the final state.
int robust_grammar(fsg_model_t* fsg, logmath_t* lmath, const std::vector<ScriptWord>& words, bool end_runs) {
  std::vector<std::pair<int, int32>> loops = {{fsg_model_word_add(fsg, "<sil>"), logmath_log(lmath, kSilenceP)},
                                              {fsg_model_word_add(fsg, "[NOISE]"), logmath_log(lmath, kNoiseP)},
                                              {fsg_model_word_add(fsg, "[SPEECH]"), logmath_log(lmath, kSpeechP)}};
  for (std::string_view h : kHesitations) {
    const bool scripted = std::any_of(words.begin(), words.end(), [&](const ScriptWord& w) { return w.text == h; });
    if (!scripted) loops.push_back({fsg_model_word_add(fsg, std::string(h).c_str()), logmath_log(lmath, kHesitationP)});
  }
  const int32 alt_lp = logmath_log(lmath, 1e-8);  // as in the plain grammar
  const int32 skip_lp = logmath_log(lmath, kSkipP);
  const int32 heard_lp = logmath_log(lmath, kHeardP);
  const int32 instead_lp = logmath_log(lmath, kInsteadP);
  const int32 retake_lp = logmath_log(lmath, kRetakeP);
  const int n = static_cast<int>(words.size());
  const auto add_parts = [&](int state, const ScriptWord& w) {
    for (std::size_t m : kPartPhones)
      if (m < w.phones.size())
        fsg_model_trans_add(fsg, state, state, retake_lp, fsg_model_word_add(fsg, part_entry(w.text, m).c_str()));
  };
  for (int k = 0; k <= n; ++k) {
    for (auto [wid, lp] : loops) fsg_model_trans_add(fsg, k, k, lp, wid);
    if (k > 0 && words[static_cast<std::size_t>(k - 1)].retakes) {  // word k - 1 again, or cut off
      const auto& before = words[static_cast<std::size_t>(k - 1)];
      fsg_model_trans_add(fsg, k, k, retake_lp, fsg_model_word_add(fsg, again_entry(before.text).c_str()));
      add_parts(k, before);
    }
    if (k == n) break;
    const auto& w = words[static_cast<std::size_t>(k)];
    if (w.retakes) add_parts(k, w);
    for (const auto& a : w.alts) fsg_model_trans_add(fsg, k, k + 1, alt_lp, fsg_model_word_add(fsg, a.c_str()));
    if (!w.heard_instead.empty())
      fsg_model_trans_add(fsg, k, k + 1, instead_lp, fsg_model_word_add(fsg, w.heard_instead.c_str()));
    if (w.unscripted) {
      fsg_model_trans_add(fsg, k, k + 1, heard_lp, fsg_model_word_add(fsg, w.dict.c_str()));
      continue;
    }
    fsg_model_trans_add(fsg, k, k + 1, 0, fsg_model_word_add(fsg, w.dict.c_str()));
  }
  // Skips, each word on its own. The word grammar pass's search (its Viterbi path, -bestpath no)
  // follows one null transition a frame and drops one that falls past its word beam (-wbeam
  // 7e-29, ~ -630), so it does not take two in a row (~ -900): words left out in a row are
  // squeezed in (squeezed_out finds them) or, where there is no room, leave no path at all ("you
  // know" left out at the end of a line that ends the audio). The aligner's decoder, whose path
  // comes from its lattice, does take two (squeezed_out's "skipped").
  // With `end_runs` (the last resort, transcript), the script's first or last words left out are
  // one event: a skip's prior and a little more per further word, one null transition each run.
  // Not within the line: runs there took another line's script ("this is the montreal forced
  // aligner" over "no": "montreal forced" skipped, half the words found), and runs that cheap
  // everywhere took words in noisy lines (the hesitation test fell back on 2 of 4 lines).
  const int32 skip_more_lp = logmath_log(lmath, kSkipMoreP);
  const auto run_lp = [&](int from, int to) {  // words [from, to) skipped at once
    int32 lp = 0;
    std::size_t scripted = 0;
    for (int j = from; j < to; ++j) {
      if (words[static_cast<std::size_t>(j)].unscripted) continue;
      if (++scripted > kMaxSkipRun) return std::optional<int32>();
      lp += scripted == 1 ? skip_lp : skip_more_lp;
    }
    return std::optional<int32>(lp);
  };
  for (int k = 0; k < n; ++k) {
    fsg_model_null_trans_add(fsg, k, k + 1, *run_lp(k, k + 1));
    if (!end_runs) continue;
    if (auto lp = run_lp(k, n); lp && k + 1 < n) fsg_model_null_trans_add(fsg, k, n, *lp);
    if (auto lp = run_lp(0, k + 1); lp && k > 0) fsg_model_null_trans_add(fsg, 0, k + 1, *lp);
  }
  return n;
}

// A script word said again (its retake follows it in the grammar): the last take is the script's
// word, and the ones before it, with what lies between, retakes in the gap before it. The grammar
// can also put a word on the start of a hesitation and its real take after it, as a retake
// ("faced" on a "hmm" in the hesitation test): the word's time is then right all the same.
void last_take_counts(const std::vector<ScriptWord>& words, std::vector<TimedWord>& spans, Gaps& gaps) {
  for (std::size_t k = 0; k < words.size() && k + 1 < gaps.size(); ++k) {
    if (!spans[k].in_audio) continue;
    auto& after = gaps[k + 1];
    const std::string again = again_entry(words[k].text);
    std::size_t last = after.size();
    for (std::size_t j = 0; j < after.size(); ++j)
      if (after[j].dict == again) last = j;
    if (last == after.size()) continue;
    gaps[k].push_back({again, spans[k].start, spans[k].end});
    gaps[k].insert(gaps[k].end(), after.begin(), after.begin() + static_cast<std::ptrdiff_t>(last));
    spans[k].start = after[last].start;
    spans[k].end = after[last].end;
    after.erase(after.begin(), after.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  }
}

}  // namespace

// Pronunciation of each script word (cmudict's entries, else flite's), added to the aligning
// decoders' dictionaries with its variants.
std::vector<ScriptWord> SpeechEngine::Impl::prepare(Decoders& d, const std::vector<std::string>& words,
                                                    AlignReport* report) {
  std::vector<ScriptWord> out;
  for (const auto& w : words) {
    ScriptWord sw;
    sw.text = w;
    const auto entries = cmudict->variants(w);
    if (!entries.empty()) {
      sw.dict = w;
      std::vector<std::vector<std::string>> seen;
      for (const auto& [name, phones] : entries) {
        ensure_word(d, name, std::string(phones));
        seen.push_back(split_ws(std::string(phones)));
        if (name != w) sw.alts.push_back(name);  // cmudict's variants: word(2), word(3), ...
      }
      sw.phones = seen.front();
      if (cfg.flite_variants) {
        // flite's lexicon as one more variant where it differs from all of cmudict's.
        auto fp = flite_pronounce(w);
        if (!fp.empty() && std::find(seen.begin(), seen.end(), fp) == seen.end()) {
          std::string name = w + "(persona-flite)";
          ensure_word(d, name, join_ws(fp));
          sw.alts.push_back(name);
        }
      }
    } else {
      // Not in cmudict: flite's lexicon and letter-to-sound rules.
      std::vector<std::string> phones = flite_pronounce(w);
      if (phones.empty()) continue;
      sw.phones = std::move(phones);
      // Our own entry name, so that it cannot collide with cmudict (the same word always gets the
      // same letter-to-sound pronunciation, so the name is enough).
      sw.dict = "persona-lts-" + w;
      ensure_word(d, sw.dict, join_ws(sw.phones));
      if (report && std::find(report->lts_words.begin(), report->lts_words.end(), w) == report->lts_words.end()) {
        report->lts_words.push_back(w);
        log::info("'{}' is not in cmudict; letter-to-sound: {}", w, join_ws(sw.phones));
      }
    }
    out.push_back(std::move(sw));
  }
  return out;
}

// Public route: a grammar of one-phone words, optional silence between words. Also gives the
// silence positions and a path score. Returns false when the grammar cannot be matched.
bool SpeechEngine::Impl::align_grammar(Decoders& d, const std::vector<ScriptWord>& words,
                                       const std::vector<int16_t>& pcm, Piece& out, std::vector<bool>& sil_before,
                                       int32& score, int& frames) {
  ps_decoder_t* ps = d.aligner.get();
  logmath_t* lmath = ps_get_logmath(ps);
  std::size_t n_phones = 0;
  for (auto& w : words) n_phones += w.phones.size();
  // States: 0 start; per word a chain; a silence choice between words; final.
  const int n_state = static_cast<int>(n_phones + 2 * words.size() + 2);
  fsg_model_t* fsg = fsg_model_init(kAlignSearch, lmath, 1.0f, n_state);
  const int32 half = logmath_log(lmath, 0.5);
  const int sil = fsg_model_word_add(fsg, "<sil>");
  int state = 0;
  std::vector<int> word_of_phone;
  auto optional_sil = [&](int from) {
    fsg_model_trans_add(fsg, from, from + 1, half, sil);
    fsg_model_null_trans_add(fsg, from, from + 1, half);
    return from + 1;
  };
  state = optional_sil(state);
  for (std::size_t k = 0; k < words.size(); ++k) {
    for (const auto& p : words[k].phones) {
      int wid = fsg_model_word_add(fsg, ("ph-" + lower(p)).c_str());
      fsg_model_trans_add(fsg, state, state + 1, 0, wid);
      ++state;
      word_of_phone.push_back(static_cast<int>(k));
    }
    state = optional_sil(state);
  }
  fsg->start_state = 0;
  fsg->final_state = state;
  ps_unset_search(ps, kAlignSearch);
  if (ps_set_fsg(ps, kAlignSearch, fsg) < 0 || ps_set_search(ps, kAlignSearch) < 0) {
    fail(ErrorCode::internal, "PocketSphinx rejected the alignment grammar");
  }
  bool ok = start_utterance(ps, pcm) && ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE) >= 0 &&
            ps_end_utt(ps) >= 0;
  frames = ps_get_n_frames(ps);
  const char* hyp = ok ? ps_get_hyp(ps, &score) : nullptr;
  if (!hyp) return false;
  std::vector<TimedPhone> phones;
  sil_before.assign(words.size() + 1, false);
  for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
    std::string w = ps_seg_word(seg);
    int sf = 0, ef = 0;
    ps_seg_frames(seg, &sf, &ef);
    if (w.rfind("ph-", 0) == 0) {
      std::string ph = w.substr(3);
      for (auto& c : ph) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      phones.push_back({ph, sf * kFrame, (ef + 1) * kFrame});
    } else if (w == "<sil>" && ef >= sf) {
      // Which gap this silence is in: after as many words as have been completed.
      std::size_t done = phones.size();
      int widx = done == 0 ? 0 : word_of_phone[std::min(done, word_of_phone.size()) - 1] + 1;
      sil_before[static_cast<std::size_t>(widx)] = true;
    }
  }
  if (phones.size() != n_phones) return false;  // stopped short: the grammar did not fit
  out.phones = std::move(phones);
  out.words.clear();
  std::size_t pi = 0;
  for (const auto& w : words) {
    TimedWord tw{w.text, out.phones[pi].start, out.phones[pi + w.phones.size() - 1].end, 1.0};
    out.words.push_back(tw);
    pi += w.phones.size();
  }
  return true;
}

// Grammar of the script's words, optional silence between words; PocketSphinx adds each word's
// cmudict variants ("word(2)") as alternatives (-fsgusealtpron), so the path picks the variant
// spoken and `words` is updated to it. Gives the silence positions, word spans and a path score.
// `pauses`, when given: per gap (before word k, k = 0..n) the silence found there, in seconds
// ({-1, -1} for none).
bool SpeechEngine::Impl::align_words(Decoders& d, std::vector<ScriptWord>& words, const std::vector<int16_t>& pcm,
                                     std::vector<bool>& sil_before, std::vector<TimedWord>& spans, int32& score,
                                     int& frames, std::vector<std::pair<double, double>>* pauses, std::size_t* prefix,
                                     Gaps* gaps, WordSearch how) {
  ps_decoder_t* ps = how.full_resolution ? d.aligner.get() : word_grammar_decoder(d);
  logmath_t* lmath = ps_get_logmath(ps);
  fsg_model_t* fsg = fsg_model_init(kAlignSearch, lmath, 1.0f, static_cast<int>(2 * words.size() + 2));
  const int32 half = logmath_log(lmath, 0.5);
  const int sil = fsg_model_word_add(fsg, "<sil>");
  // A variant other than the first costs 1e-8 (the grammar shifts it to ~ -180, some 11 frames'
  // worth): chosen only on clear evidence. Equal priors let the model swap reduced vowels and
  // DH/TH in function words (PER 1.64% vs 1.46% at 1e-8 on 50 tuning sentences x 4 voices).
  const int32 alt_lp = logmath_log(lmath, 1e-8);
  int state = 0;
  if (gaps) {
    state = robust_grammar(fsg, lmath, words, how.end_runs);
  } else {
    auto optional_sil = [&](int from) {
      fsg_model_trans_add(fsg, from, from + 1, half, sil);
      fsg_model_null_trans_add(fsg, from, from + 1, half);
      return from + 1;
    };
    state = optional_sil(state);
    for (const auto& w : words) {
      fsg_model_trans_add(fsg, state, state + 1, 0, fsg_model_word_add(fsg, w.dict.c_str()));
      for (const auto& a : w.alts) fsg_model_trans_add(fsg, state, state + 1, alt_lp, fsg_model_word_add(fsg, a.c_str()));
      state = optional_sil(state + 1);
    }
    if (prefix) {
      // The audio may end after any word (a window of a longer file): every word end may finish.
      for (std::size_t k = 0; k + 1 < words.size(); ++k) {
        const int end = 2 * static_cast<int>(k) + 2;
        fsg_model_null_trans_add(fsg, end, state, half);
        fsg_model_trans_add(fsg, end, state, half, sil);
      }
    }
  }
  fsg->start_state = 0;
  fsg->final_state = state;
  ps_unset_search(ps, kAlignSearch);
  if (ps_set_fsg(ps, kAlignSearch, fsg) < 0 || ps_set_search(ps, kAlignSearch) < 0)
    fail(ErrorCode::internal, "PocketSphinx rejected the alignment grammar");
  bool ok = start_utterance(ps, pcm) && ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE) >= 0 &&
            ps_end_utt(ps) >= 0;
  frames = ps_get_n_frames(ps);
  if (!ok || !ps_get_hyp(ps, &score)) {
    log::debug("word grammar: no path through {} words ({} frames)", words.size(), frames);
    return false;
  }
  sil_before.assign(words.size() + 1, false);
  if (pauses) pauses->assign(words.size() + 1, {-1.0, -1.0});
  if (gaps) gaps->assign(words.size() + 1, {});
  spans.clear();
  std::size_t done = 0;
  // A script word the path skipped: not in the audio, placed where it would have been.
  auto skip_to = [&](std::size_t k, double t) {
    for (; done < k; ++done) {
      TimedWord w{words[done].text, t, t, 1.0};
      w.in_audio = false;
      spans.push_back(w);
    }
  };
  for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
    std::string w = ps_seg_word(seg);
    int sf = 0, ef = 0;
    ps_seg_frames(seg, &sf, &ef);
    if (w == "(NULL)" || w == "<s>" || w == "</s>" || ef < sf) continue;
    const auto is_word = [&](std::size_t k) {
      return w == words[k].dict || w == words[k].heard_instead ||
             std::find(words[k].alts.begin(), words[k].alts.end(), w) != words[k].alts.end();
    };
    // The next script word the path took (past the words it skipped), if this is one.
    std::size_t next = done;
    if (gaps)
      while (next < words.size() && !is_word(next)) ++next;
    if (is_filler(w) || (gaps && next == words.size() && (is_hesitation(strip_variant(w)) || is_retake(w)))) {
      // <sil>, [NOISE], ... between words (hesitations the script lacks and retakes, with the robust grammar)
      sil_before[done] = true;
      if (pauses) {
        auto& p = (*pauses)[done];
        if (p.first < 0) p.first = sf * kFrame;
        p.second = (ef + 1) * kFrame;
      }
      if (gaps) (*gaps)[done].push_back({w, sf * kFrame, (ef + 1) * kFrame});
      continue;
    }
    if (done >= words.size() || next >= words.size()) {
      log::debug("word grammar: '{}' where the script has '{}'", w, done < words.size() ? words[done].dict : "");
      ps_seg_free(seg);
      return false;
    }
    skip_to(next, sf * kFrame);
    if (w != words[done].dict) {
      char* pron = ps_lookup_word(ps, w.c_str());
      if (!pron) {
        ps_seg_free(seg);
        return false;
      }
      words[done].dict = w;
      words[done].phones = split_ws(pron);
      std::free(pron);
    }
    spans.push_back({words[done].text, sf * kFrame, (ef + 1) * kFrame, 1.0});
    ++done;
  }
  if (prefix) {
    *prefix = done;
    return done > 0;
  }
  if (gaps) {
    skip_to(words.size(), frames * kFrame);
    last_take_counts(words, spans, *gaps);
  }
  return done == words.size();  // fewer: the grammar did not fit
}

// Script words the audio lacks, squeezed in anyway: the word grammar's cheap scoring (-ds 2
// -topn 4) lets a word pass through a breath, or between two others, near its shortest path (3
// frames a phone) rather than pay for its skip. Each run of words that short in `spans` (the word
// grammar's, or the state alignment's) and not yet `checked` is aligned again at full resolution
// (the aligner's scoring) over its stretch and its neighbours', with the run and without it. Where
// the path without it scores better by more than the grammar's skip prior for each of its words
// (the choice the grammar makes, made on exact scores), where the path with it skips it, or where
// there is a path only without it, the run is not in the audio. Returns those words, and marks
// every word looked at in `checked`.
std::vector<std::size_t> SpeechEngine::Impl::squeezed_out(Decoders& d, const std::vector<ScriptWord>& words,
                                                          const std::vector<int16_t>& pcm,
                                                          const std::vector<TimedWord>& spans, std::vector<char>& checked) {
  constexpr double kMinFramesPerPhone = 3;  // the HMMs' three states
  constexpr double kSlackS = 0.02;          // within this of the shortest path: squeezed
  constexpr double kEdgeS = 0.3;            // a run at the line's start or end: this much audio beside it
  const std::size_t n = words.size();
  std::vector<std::size_t> out;
  if (!d.internal_ok || spans.size() != n) return out;
  checked.resize(n, 0);
  // A path's score is in the acoustic scores' units: log base 1.0001 shifted right by
  // PocketSphinx's SENSCR_SHIFT (10, not in its public headers).
  constexpr int kScoreShift = 10;
  const double skip_cost = -double(logmath_log(ps_get_logmath(d.aligner.get()), kSkipP)) / double(1 << kScoreShift);
  const double length = double(pcm.size()) / kSpeechRate;
  const auto squeezed = [&](std::size_t k) {
    if (checked[k] || !spans[k].in_audio || words[k].unscripted) return false;
    return spans[k].end - spans[k].start <= kMinFramesPerPhone * double(words[k].phones.size()) * kFrame + kSlackS;
  };
  // The robust grammar over the stretch: its path's score, and the words it kept.
  const auto realign = [&](std::vector<ScriptWord> local, const std::vector<int16_t>& window, std::vector<TimedWord>& kept) {
    for (auto& w : local) w.retakes = false;
    std::vector<bool> sb;
    Gaps local_gaps;
    int32 score = 0;
    int frames = 0;
    const bool ok = !local.empty() && align_words(d, local, window, sb, kept, score, frames, nullptr, nullptr, &local_gaps,
                                                  {.full_resolution = true});
    return ok && kept.size() == local.size() ? std::optional<double>(score) : std::nullopt;
  };
  const auto all_in = [](auto b, auto e) { return std::all_of(b, e, [](const TimedWord& w) { return w.in_audio; }); };
  for (std::size_t a = 0; a < n;) {
    if (!squeezed(a)) {
      ++a;
      continue;
    }
    std::size_t b = a + 1;
    while (b < n && squeezed(b)) ++b;  // words [a, b) are squeezed
    // The neighbours: the nearest words on either side that are in the audio.
    std::size_t p = a, q = b;
    while (p > 0 && !spans[p - 1].in_audio) --p;
    while (q < n && !spans[q].in_audio) ++q;
    const bool prev = p > 0, next = q < n;
    const double t0 = prev ? spans[p - 1].start : std::max(0.0, spans[a].start - kEdgeS);
    const double t1 = next ? spans[q].end : std::min(length, spans[b - 1].end + kEdgeS);
    const auto s0 = std::min(pcm.size(), static_cast<std::size_t>(t0 * kSpeechRate));
    const auto s1 = std::min(pcm.size(), static_cast<std::size_t>(t1 * kSpeechRate));
    const std::vector<int16_t> window(pcm.begin() + static_cast<std::ptrdiff_t>(s0), pcm.begin() + static_cast<std::ptrdiff_t>(std::max(s0, s1)));
    std::vector<ScriptWord> local, neighbours;
    if (prev) neighbours.push_back(words[p - 1]);
    if (next) neighbours.push_back(words[q]);
    if (prev) local.push_back(words[p - 1]);
    local.insert(local.end(), words.begin() + static_cast<std::ptrdiff_t>(a), words.begin() + static_cast<std::ptrdiff_t>(b));
    if (next) local.push_back(words[q]);
    std::vector<TimedWord> with_kept, without_kept;
    const auto with = realign(local, window, with_kept);
    const bool anchored = with && (!prev || with_kept.front().in_audio) && (!next || with_kept.back().in_audio);
    const auto run = with_kept.begin() + (prev ? 1 : 0);
    const bool skipped = anchored && !all_in(run, run + static_cast<std::ptrdiff_t>(b - a));
    const auto without = skipped ? std::nullopt : realign(neighbours, window, without_kept);
    const bool without_fits = without && all_in(without_kept.begin(), without_kept.end());
    // Without the run the neighbours fit at full resolution and with it nothing does: no room for it.
    const bool no_room = !with && without_fits;
    const double gain = with && without_fits ? *without - *with : 0.0;
    const bool drop = skipped || no_room || gain > skip_cost * double(b - a);
    for (std::size_t k = a; k < b; ++k) {
      checked[k] = 1;
      log::debug("'{}' squeezed into {:.2f}-{:.2f} s ({} phones); at full resolution {:.0f} better without {} word(s) (a skip costs {:.0f}){}: {}",
                 words[k].text, spans[k].start, spans[k].end, words[k].phones.size(), gain, b - a, skip_cost,
                 skipped ? ", skipped" : no_room ? ", no room" : "", drop ? "not in the audio" : "kept");
      if (drop) out.push_back(k);
    }
    a = b;
  }
  return out;
}

namespace {

// The word grammar's result without words it took that are not in the audio: each is skipped
// where it was, and its frames join the gap before it (a silence, for the state alignment).
void leave_out(const std::vector<std::size_t>& dropped, std::vector<TimedWord>& spans, std::vector<bool>& sil_before,
               Gaps* gaps) {
  for (std::size_t k : dropped) {
    if (gaps) (*gaps)[k].push_back({"<sil>", spans[k].start, spans[k].end});
    sil_before[k] = true;
    spans[k].in_audio = false;
    spans[k].end = spans[k].start;
  }
}

}  // namespace

// Internal route: Viterbi state alignment of the script's cross-word triphones (ChainAligner) on
// PocketSphinx's senone scores. `spans` (the word grammar's word times, when given) bound the
// frames each word's phones may take, so that a frame scores only the phones near it; a path
// the bounds do not let through is searched again without them.
// `frame_codebook`: also each frame's base phone (the PTM codebook its state scores from), -1 in silence.
bool SpeechEngine::Impl::align_states(Decoders& d, const std::vector<ScriptWord>& words,
                                      const std::vector<bool>& sil_before, const std::vector<int16_t>& pcm, Piece& out,
                                      std::vector<int>* frame_codebook, const std::vector<TimedWord>* spans,
                                      const Gaps* gaps) {
  auto* dl = reinterpret_cast<in::ps_decoder_t_layout*>(d.aligner.get());
  struct Item {
    int word;         // word index, or -1 for a silence or what the grammar put in a gap
    std::size_t n;    // phones
    std::size_t gap;  // a silence's place: before word `gap`
    const GapToken* token = nullptr;  // with `gaps`: the gap's silence, noise, hesitation or retake
    std::vector<std::string> phones = {};  // a retake's: the face says them
    bool hesitation() const { return token && !is_filler(token->dict); }  // or a retake: speech outside the script
  };
  std::vector<Item> seq;
  in::ps_alignment_s* al = in::ps_alignment_init(dl->d2p);
  if (!al) return false;
  auto add = [&](const std::string& dict, Item item) {
    int32_t wid = in::dict_wordid(dl->dict, dict.c_str());
    if (wid < 0) return false;
    in::ps_alignment_add_word(al, wid, 0);
    seq.push_back(item);
    return true;
  };
  const bool with_gaps = gaps && spans && gaps->size() == words.size() + 1 && spans->size() == words.size();
  bool ok = true;
  for (std::size_t k = 0; k <= words.size() && ok; ++k) {
    if (with_gaps) {
      // The gap's silences, noises and hesitations as the word grammar found them; a skipped word
      // has no phones.
      for (const GapToken& t : (*gaps)[k]) {
        if (!ok) break;
        Item it{-1, 1, k, &t};
        if (it.hesitation()) {  // its chain has its phones (none come out)
          char* pron = ps_lookup_word(d.aligner.get(), t.dict.c_str());
          if (!pron) {
            ok = false;
            break;
          }
          it.phones = split_ws(pron);
          it.n = it.phones.size();
          std::free(pron);
          if (!is_retake(t.dict)) it.phones.clear();
        }
        ok = add(t.dict, it);
      }
      if (k < words.size() && ok && (*spans)[k].in_audio)
        ok = add(words[k].dict, {static_cast<int>(k), words[k].phones.size(), k});
      continue;
    }
    if (sil_before[k]) ok = add("<sil>", {-1, 1, k});
    if (k < words.size() && ok && (!spans || k >= spans->size() || (*spans)[k].in_audio))
      ok = add(words[k].dict, {static_cast<int>(k), words[k].phones.size(), k});
  }
  std::size_t want = 0;
  for (auto& s : seq) want += s.n;
  ok = ok && in::ps_alignment_populate(al) == 0 && static_cast<std::size_t>(in::ps_alignment_n_phones(al)) == want;
  const auto* alv = reinterpret_cast<const in::ps_alignment_t*>(al);
  // The chain: each phone's senones and transition matrix, and the item (word or silence) it is of.
  std::vector<speech::ChainPhone> chain;
  std::vector<std::size_t> item_of;
  std::vector<int> cipid;
  const auto* tm = static_cast<const in::tmat_t*>(reinterpret_cast<in::acmod_t*>(dl->acmod)->tmat);
  if (ok) {
    chain.resize(alv->sseq.n_ent);
    for (std::size_t k = 0; k < alv->state.n_ent; ++k) {
      const auto& st = alv->state.seq[k];
      ok = ok && st.parent < chain.size();
      if (ok) chain[st.parent].senones.push_back(st.id.senid);
    }
    for (std::size_t i = 0; ok && i < chain.size(); ++i) {
      const auto& ph = alv->sseq.seq[i];
      const auto n = static_cast<int>(chain[i].senones.size());
      ok = ph.parent < seq.size() && ph.id.pid.tmatid < tm->n_tmat && n == tm->n_state;
      for (int from = 0; ok && from < n; ++from)
        for (int to = 0; to <= n; ++to) chain[i].tp.push_back(tm->tp[ph.id.pid.tmatid][from][to]);
      item_of.push_back(ph.parent);
      cipid.push_back(ph.id.pid.cipid);
    }
  }
  in::ps_alignment_free(al);
  if (!ok) return false;
  // Bounds from the word grammar's spans: a word's phones within kBandS of its span, a silence
  // within kBandS of the gap it fills.
  if (spans && spans->size() == words.size()) {
    const auto frame = [](double t) { return static_cast<int>(std::lround(t / kFrame)); };
    const int margin = frame(kBandS);
    for (std::size_t i = 0; i < chain.size(); ++i) {
      const Item& it = seq[item_of[i]];
      int b = 0, e = std::numeric_limits<int>::max();
      if (it.word >= 0) {
        b = frame((*spans)[static_cast<std::size_t>(it.word)].start);
        e = frame((*spans)[static_cast<std::size_t>(it.word)].end);
      } else if (it.token) {
        b = frame(it.token->start);
        e = frame(it.token->end);
      } else {
        // The silence before word k: from the end of word k - 1 to the start of word k.
        const std::size_t k = it.gap;
        if (k > 0) b = frame((*spans)[k - 1].end);
        if (k < words.size()) e = frame((*spans)[k].start);
      }
      chain[i].first_frame = std::max(0, b - margin);
      chain[i].last_frame = e == std::numeric_limits<int>::max() ? e : e + margin;
    }
  }
  std::vector<int> start;
  int n_frames = 0;
  if (!viterbi(d, chain, pcm, start, n_frames)) {
    if (!spans) return false;
    log::debug("state alignment: the word grammar's bounds let no path through; searching without them");
    for (auto& c : chain) {
      c.first_frame = 0;
      c.last_frame = std::numeric_limits<int>::max();
    }
    if (!viterbi(d, chain, pcm, start, n_frames)) return false;
  }
  // Phones and words back from the chain's phone starts (they tile the utterance).
  out.phones.clear();
  out.words.clear();
  out.unscripted.clear();
  if (frame_codebook) frame_codebook->assign(static_cast<std::size_t>(n_frames), -1);
  std::vector<std::optional<TimedWord>> timed(words.size());
  std::size_t i = 0;
  for (std::size_t item = 0; item < seq.size(); ++item) {
    const std::size_t first = i;
    const Item& it = seq[item];
    for (std::size_t j = 0; j < it.n; ++j, ++i) {
      const int b = start[i], e = i + 1 < start.size() ? start[i + 1] : n_frames;
      // Silences, noises and hesitations are left out: they become SIL, where the face rests.
      if (it.word < 0) {
        if (!it.phones.empty()) out.phones.push_back({it.phones[j], b * kFrame, e * kFrame});
        continue;
      }
      out.phones.push_back({words[static_cast<std::size_t>(it.word)].phones[j], b * kFrame, e * kFrame});
      if (frame_codebook)
        for (int f = b; f < e; ++f) (*frame_codebook)[static_cast<std::size_t>(f)] = cipid[i];
    }
    const int e = i < start.size() ? start[i] : n_frames;
    if (it.word >= 0)
      timed[static_cast<std::size_t>(it.word)] =
          TimedWord{words[static_cast<std::size_t>(it.word)].text, start[first] * kFrame, e * kFrame, 1.0};
    else if (it.hesitation())  // a hesitation the script lacks, or a retake: outside the script
      out.unscripted.push_back({start[first] * kFrame, e * kFrame,
                                is_retake(it.token->dict) ? retake_text(it.token->dict) : strip_variant(it.token->dict)});
  }
  for (std::size_t k = 0; k < words.size(); ++k) {
    if (timed[k]) out.words.push_back(*timed[k]);
    else if (spans && k < spans->size()) out.words.push_back((*spans)[k]);  // skipped: as the grammar placed it
  }
  return true;
}

// Runs `chain` over the utterance on the aligner's acoustic model; each phone's first frame.
bool SpeechEngine::Impl::viterbi(Decoders& d, const std::vector<speech::ChainPhone>& chain,
                                 const std::vector<int16_t>& pcm, std::vector<int>& start, int& n_frames) {
  auto* dl = reinterpret_cast<in::ps_decoder_t_layout*>(d.aligner.get());
  auto* acmod = reinterpret_cast<in::acmod_t*>(dl->acmod);
  speech::ChainAligner aligner(chain);
  bool ok = start_stream(d.aligner.get(), pcm) && in::acmod_start_utt(dl->acmod) >= 0;
  std::size_t scored = 0;
  const int16_t* ptr = pcm.data();
  std::size_t n = pcm.size();
  while (ok && in::acmod_process_raw(dl->acmod, &ptr, &n, TRUE) > 0) {
    while (acmod->n_feat_frame > 0) {
      // Only the senones the chain can use in this frame are scored.
      in::acmod_clear_active(dl->acmod);
      auto* active = static_cast<bitvec_t*>(acmod->senone_active_vec);
      for (int sen : aligner.needed_senones()) bitvec_set(active, sen);
      scored += aligner.needed_senones().size();
      const int16_t* scores = in::acmod_score(dl->acmod, nullptr);
      if (!scores) {
        ok = false;
        break;
      }
      aligner.step(scores);
      in::acmod_advance(dl->acmod);
    }
  }
  in::acmod_end_utt(dl->acmod);
  int64_t score = 0;
  n_frames = aligner.frames();
  log::debug("state alignment: {} phones, {:.1f} senones scored per frame", chain.size(),
             n_frames > 0 ? double(scored) / n_frames : 0.0);
  return ok && aligner.finish(start, score);
}

// Free phone decoding; also the reference score for the mismatch test.
Piece SpeechEngine::Impl::phones(Decoders& d, const std::vector<int16_t>& pcm, int32* score) {
  ps_decoder_t* ps = d.aligner.get();
  Piece out;
  if (ps_set_search(ps, kPhoneSearch) < 0) fail(ErrorCode::internal, "phone search missing");
  if (!start_utterance(ps, pcm) || ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE) < 0 || ps_end_utt(ps) < 0)
    fail(ErrorCode::internal, "phone decoding failed");
  int32 s = 0;
  ps_get_hyp(ps, &s);
  if (score) *score = s;
  for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
    std::string w = ps_seg_word(seg);
    int sf = 0, ef = 0;
    ps_seg_frames(seg, &sf, &ef);
    auto idx = phone_index(w);
    if (!idx || *idx == kSilence || ef < sf) continue;
    out.phones.push_back({std::string(kPhoneNames[*idx]), sf * kFrame, (ef + 1) * kFrame});
  }
  return out;
}

// `check`: also score the script against free phone decoding (the mismatch test); recognize(),
// which aligns words it has just recognised, needs none.
SpeechEngine::Impl::TranscriptResult SpeechEngine::Impl::transcript(Decoders& d, std::vector<ScriptWord> words,
                                                                    const std::vector<int16_t>& pcm, bool check,
                                                                    std::vector<int>* frame_codebook, const TranscriptResult* first,
                                                                    bool recognise) {
  TranscriptResult r;
  int32 gscore = 0;
  int frames = 0;
  std::vector<bool> sil_before;
  bool ok = false;
  Stopwatch clock;
  double words_ms = 0, reference_ms = 0;
  // `check`: the robust grammar (noises, hesitations, skippable words), whose gaps are then
  // searched for speech outside the script.
  Gaps gaps;
  bool robust = check && d.internal_ok;
  std::vector<char> checked;  // words squeezed_out has looked at
  bool unvouched = false;  // a last resort's path: its score alone does not vouch for it (below)
  const std::vector<ScriptWord> script = robust && !first ? words : std::vector<ScriptWord>{};  // as given
  // The frames' codebooks, which adapted_to_line learns from, where the caller keeps none.
  std::vector<int> own_codebook;
  if (!frame_codebook && robust && !first) frame_codebook = &own_codebook;
  if (robust) {
    for (std::string_view h : kHesitations)
      if (auto p = cmudict->find(std::string(h))) ensure_word(d, std::string(h), std::string(*p));
    for (const auto& w : words) {
      if (!w.retakes) continue;
      ensure_word(d, again_entry(w.text), join_ws(w.phones));
      for (std::size_t m : kPartPhones)
        if (m < w.phones.size())
          ensure_word(d, part_entry(w.text, m), join_ws({w.phones.begin(), w.phones.begin() + static_cast<std::ptrdiff_t>(m)}));
    }
  }
  if (d.internal_ok) {
    std::vector<TimedWord> spans;
    ok = align_words(d, words, pcm, sil_before, spans, gscore, frames, nullptr, nullptr, robust ? &gaps : nullptr);
    if (!ok && robust) {
      // The larger grammar's beam lost every path (mfa_reallylong in speech-dev): the plain one.
      log::debug("robust word grammar: no path; the plain grammar instead");
      robust = false;
      ok = align_words(d, words, pcm, sil_before, spans, gscore, frames);
    }
    if (!ok) {
      // Its beam lost every path too: a voice the model scores badly throughout (falsetto in
      // speech-dev). Wider beams, only here: the robust grammar with them finds paths of noise and
      // hesitations through another line's script, and the score alone no longer vouches for the
      // path (below).
      log::debug("word grammar: no path; again with wider beams");
      WideBeams wide(ps_get_config(word_grammar_decoder(d)));
      ok = align_words(d, words, pcm, sil_before, spans, gscore, frames);
      unvouched = ok;
    }
    if (!ok && check) {
      // No room for words the actor left out in a row (the script's last words, where the audio
      // ends with the line before them): the robust grammar with its first or last words skipped
      // at once.
      log::debug("word grammar: no path; the robust grammar with the script's ends skippable at once");
      robust = true;
      ok = align_words(d, words, pcm, sil_before, spans, gscore, frames, nullptr, nullptr, &gaps, {.end_runs = true});
      unvouched = ok;
    }
    if (ok) {
      if (check) leave_out(squeezed_out(d, words, pcm, spans, checked), spans, sil_before, robust ? &gaps : nullptr);
      r.piece.words = spans;
      for (const auto& gap : gaps)
        r.retakes += static_cast<std::size_t>(
            std::count_if(gap.begin(), gap.end(), [](const GapToken& t) { return is_retake(t.dict); }));
      if (robust) {
        find_unscripted(d, pcm, words, spans, gaps, r);
      } else {
        r.unaligned = unaligned_share(pcm, spans);
        r.found = found_share(words, spans);
      }
    }
  } else {
    ok = align_grammar(d, words, pcm, r.piece, sil_before, gscore, frames);
    if (ok) r.unaligned = unaligned_share(pcm, r.piece.phones);
  }
  if (!ok) {
    r.gap = 1e9;
    return r;
  }
  r.score_per_frame = frames > 0 ? double(gscore) / frames : 0.0;
  words_ms = clock.lap_ms();
  if (first && first->referenced) {  // the same audio: the first round's reference
    r.reference_per_frame = first->reference_per_frame;
    r.gap = r.reference_per_frame - r.score_per_frame;
    r.referenced = true;
  } else if (check && (r.score_per_frame < cfg.reference_below_per_frame || unvouched)) {
    int32 pscore = 0;
    phones(d, pcm, &pscore);
    r.reference_per_frame = frames > 0 ? double(pscore) / frames : 0.0;
    r.gap = r.reference_per_frame - r.score_per_frame;
    r.referenced = true;
    reference_ms = clock.lap_ms();
  }
  r.route = "phone-grammar";
  r.aligned = true;
  if (d.internal_ok) {
    Piece sp;
    bool states_ok = align_states(d, words, sil_before, pcm, sp, frame_codebook, &r.piece.words, robust ? &gaps : nullptr);
    if (check && states_ok) {
      // The state alignment's exact scores can squeeze a word the grammar pass gave more room ("you"
      // in the silence before a line that starts later in its script): those words once more.
      if (const auto dropped = squeezed_out(d, words, pcm, sp.words, checked); !dropped.empty()) {
        leave_out(dropped, r.piece.words, sil_before, robust ? &gaps : nullptr);
        r.found = found_share(words, r.piece.words);
        states_ok = align_states(d, words, sil_before, pcm, sp, frame_codebook, &r.piece.words, robust ? &gaps : nullptr);
      }
    }
    if (states_ok) {
      // Hesitations from the state alignment, speech heard in the gaps from find_unscripted (both
      // only with the robust grammar), in order and their runs joined.
      sp.unscripted.insert(sp.unscripted.end(), r.piece.unscripted.begin(), r.piece.unscripted.end());
      if (robust) sp.unscripted = join_runs(d, pcm, std::move(sp.unscripted));
      r.piece = std::move(sp);
      r.route = "state-alignment";
    } else {
      log::debug("state alignment failed on an utterance; using the phone grammar");
      if (frame_codebook) frame_codebook->clear();  // no state alignment to learn from
      std::vector<bool> sb;
      int32 s2 = 0;
      int f2 = 0;
      if (!align_grammar(d, words, pcm, r.piece, sb, s2, f2)) {
        r.aligned = false;
        r.gap = 1e9;
      }
    }
  }
  log::debug("transcript passes over {} frames: word grammar {:.1f} ms, reference {:.1f} ms, state alignment {:.1f} ms",
             frames, words_ms, reference_ms, clock.lap_ms());
  r.words = std::move(words);
  // A second round where the script fails the mismatch test or passes it only just (with what
  // recognition hears: a word the actor added or changed), or where the audio holds speech outside
  // it (without: a hesitation can be a retake).
  if (robust && !first) {
    const bool doubtful = !fits(r) || (r.referenced && r.gap > 0.5 * cfg.mismatch_per_frame);
    const bool hopeless = r.referenced && r.gap > kOtherLineGap;
    if (!hopeless && (doubtful || !r.piece.unscripted.empty())) {
      std::optional<TranscriptResult::Heard> heard;
      if (auto again = second_round(d, script, pcm, r, doubtful && recognise, frame_codebook, heard)) r = std::move(*again);
      r.heard = std::move(heard);
    }
  }
  // The script does not fit, but not by another line's margin (also where only the plain grammar
  // found a path): a voice the model scores badly throughout (speech-dev's creaky one) or a script
  // that is not this line's. The passes once more with the model adapted to the line's own alignment.
  if (!script.empty() && !fits(r) && r.referenced && r.gap <= kOtherLineGap && !d.line_adapted && frame_codebook &&
      !frame_codebook->empty()) {
    if (auto adapted = adapted_to_line(d, script, pcm, *frame_codebook)) {
      adapted->heard = std::move(r.heard);
      r = std::move(*adapted);
    }
  }
  return r;
}
}  // namespace persona

// The three modes on top of PocketSphinx; one set of decoders per thread, reused.
#include <sphinxbase/bitvec.h>
#include <sphinxbase/ckd_alloc.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fe.h>
#include <sphinxbase/feat.h>
#include <sphinxbase/fsg_model.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <tuple>

#include <unistd.h>

#include "persona/core/log.h"
#include "adaptation.h"
#include "persona/tracker/speech.h"
#include "cmudict.h"
#include "ps_internal.h"
#include "state_align.h"

namespace persona {
namespace in = speech::internal;
namespace fs = std::filesystem;

namespace {

constexpr double kFrame = 0.01;  // PocketSphinx frames: 10 ms
const char* const kAlignSearch = "persona-align";
const char* const kPhoneSearch = "persona-phones";
// Long audio in transcript mode (align_long), on the 10-minute test (one CPU thread, x real time):
// word grammar windows of at most kWindowS (30 s: 0.012 of it, 20 s: 0.010, 10 s: 0.011), then
// state alignment in pieces of ~kPieceS cut at pauses (3 s: 0.019, 5 s: 0.020, 10 s: 0.024, 30 s:
// 0.032; its cost per frame grows with the piece's phones). Boundaries: 87.3% within 20 ms at
// 20 s / 3 s, 86.8% at 30 s / 5 s.
constexpr double kWindowS = 20.0;
constexpr double kPieceS = 3.0;
// State alignment: a word's phones are searched within this much of the word grammar's span.
constexpr double kBandS = 0.3;
// Speaker learning: frames of pseudo-data at "no change" that shrink a transform learned from
// little speech (a line is ~300 frames).
constexpr double kSpeakerPriorFrames = 200.0;

void ps_log(void*, err_lvl_t, const char* fmt, ...) {
  // PocketSphinx's chatter goes to debug; persona reports failures itself.
  if (!logger().should_log(spdlog::level::trace)) return;
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, ap);
  va_end(ap);
  std::string_view s(buf);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  if (!s.empty()) log::trace("pocketsphinx: {}", s);
}

struct PsFree {
  void operator()(ps_decoder_t* p) const { ps_free(p); }
};
using PsPtr = std::unique_ptr<ps_decoder_t, PsFree>;

// Every utterance is a stream of its own: PocketSphinx keeps the noise estimate (and the stream's
// frame count) from one utterance to the next within a stream, so a clip's result depended on the
// clips decoded before it on the same decoder. A fresh stream's estimate starts from its first
// frame; one pass of the front end over the utterance primes it (~0.003 x real time).
bool start_stream(ps_decoder_t* ps, const std::vector<int16_t>& pcm) {
  if (ps_start_stream(ps) < 0) return false;
  fe_t* fe = ps_get_fe(ps);
  if (!fe || pcm.empty()) return true;
  constexpr int32 kBlock = 64;
  auto** cep = static_cast<mfcc_t**>(ckd_calloc_2d(kBlock + 1, static_cast<std::size_t>(fe_get_output_size(fe)), sizeof(mfcc_t)));
  const int16* ptr = pcm.data();
  std::size_t left = pcm.size();
  bool ok = fe_start_utt(fe) >= 0;
  while (ok && left > 0) {
    int32 nfr = kBlock;
    const std::size_t before = left;
    ok = fe_process_frames(fe, &ptr, &left, cep, &nfr, nullptr) >= 0 && (left < before || nfr > 0);
  }
  int32 ntail = 0;
  ok = fe_end_utt(fe, cep[0], &ntail) >= 0 && ok;
  ckd_free_2d(cep);
  return ok;
}
bool start_utterance(ps_decoder_t* ps, const std::vector<int16_t>& pcm) { return start_stream(ps, pcm) && ps_start_utt(ps) >= 0; }

PsPtr make_decoder(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>("persona"));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  cmd_ln_t* cfg = cmd_ln_parse_r(nullptr, ps_args(), static_cast<int32>(argv.size()), argv.data(), FALSE);
  if (!cfg) fail(ErrorCode::internal, "PocketSphinx rejected its configuration");
  PsPtr ps(ps_init(cfg));
  cmd_ln_free_r(cfg);  // the decoder holds its own reference
  if (!ps) fail(ErrorCode::not_found, "PocketSphinx could not load its models (see --log-level trace)");
  return ps;
}

bool has_word(ps_decoder_t* ps, const std::string& word) {
  char* phones = ps_lookup_word(ps, word.c_str());
  std::free(phones);
  return phones != nullptr;
}

std::string strip_variant(std::string w) {
  auto p = w.find('(');
  if (p != std::string::npos) w.resize(p);
  return w;
}

bool is_filler(std::string_view w) {
  return w.empty() || w.front() == '<' || w.front() == '[' || w.front() == '+' || w == "(NULL)";
}

// Milliseconds since the last lap (or since made).
class Stopwatch {
 public:
  double lap_ms() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// One decoded utterance in its own frames.
struct Piece {
  std::vector<TimedWord> words;   // seconds from the utterance start
  std::vector<TimedPhone> phones; // non-silence phones, seconds from the utterance start
};

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// Phones as a dictionary entry's pronunciation: "HH AH L OW".
std::string join_ws(const std::vector<std::string>& phones) {
  std::string out;
  for (const auto& p : phones) out += (out.empty() ? "" : " ") + p;
  return out;
}

}  // namespace

fs::path default_model_dir() {
  if (const char* env = std::getenv("PERSONA_POCKETSPHINX_MODEL_DIR"); env && *env) return env;
  return PERSONA_POCKETSPHINX_MODEL_DIR;
}

// A word of a script with the pronunciation the decoders know it by.
struct ScriptWord {
  std::string text;    // as written (normalised)
  std::string dict;    // the decoder's dictionary entry
  std::vector<std::string> phones;
  std::vector<std::string> alts;  // further entries the word grammar may choose instead (variants)
};

// Decoders of one thread.
struct Decoders {
  PsPtr aligner;     // no LM: phone grammar, allphone, state alignment
  PsPtr grammar;     // the word grammar pass, with cheaper acoustic scoring
  PsPtr recognizer;  // trigram LM (made on first use)
  bool internal_ok = false;
  std::string speaker;  // the speaker transform these decoders hold ("": none)
};

struct SpeechEngine::Impl {
  SpeechConfig cfg;
  fs::path dir;
  std::mutex mutex;
  std::vector<std::unique_ptr<Decoders>> idle;
  bool internal_ok = false;
  std::once_flag codebooks_once;
  std::optional<speech::GaussianCodebooks> gaussians;  // for speaker adaptation (loaded on first use)
  std::atomic<unsigned> transform_files{0};
  std::optional<speech::CmuDict> cmudict;  // the aligning decoders' words come from it
  std::string speaker;  // set_speaker's transform ("": speaker-independent); under `mutex`

  // `full_dictionary`: all of cmudict as the decoder's dictionary (the recogniser needs its LM's
  // words); else none, and each script's words are added as they are met (ensure_word).
  std::vector<std::string> base_args(bool full_dictionary) const {
    return {"-hmm", (dir / "en-us").string(), "-dict", full_dictionary ? (dir / "cmudict-en-us.dict").string() : "/dev/null",
            "-samprate", "16000", "-remove_silence", "no", "-backtrace", "no"};
  }

  std::unique_ptr<Decoders> make_decoders() {
    Stopwatch clock;
    auto d = std::make_unique<Decoders>();
    auto args = base_args(false);
    // Context-independent phone loop: ~100x faster than the triphone one (0.04 vs 5 x real time here).
    // -topn 8: more Gaussians per frame than the default 4 sharpen the boundaries (measured).
    // -lw 1: a light phone LM gives the fewest phone errors in free phone decoding (measured).
    args.insert(args.end(), {"-allphone_ci", "yes", "-topn", "8", "-lw", "1", "-fsgusealtpron", "no"});
    args.insert(args.end(), cfg.aligner_args.begin(), cfg.aligner_args.end());
    d->aligner = make_decoder(args);
    ps_decoder_t* ps = d->aligner.get();
    if (ps_set_allphone_file(ps, kPhoneSearch, (dir / "en-us-phone.lm.bin").string().c_str()) < 0 ||
        ps_set_search(ps, kPhoneSearch) < 0)
      fail(ErrorCode::not_found, "cannot load the phone LM", (dir / "en-us-phone.lm.bin").string());
    // One-phone words for the public grammar route.
    for (std::size_t i = 0; i < kNumPhones; ++i) {
      std::string w = "ph-" + lower(std::string(kPhoneNames[i]));
      if (!has_word(ps, w)) ps_add_word(ps, w.c_str(), std::string(kPhoneNames[i]).c_str(), FALSE);
    }
    const double aligner_ms = clock.lap_ms();
    if (cfg.internal_alignment) {
      // The word grammar only places silences and picks variants before the exact state alignment:
      // scores on every other frame (-ds 2) and from 4 Gaussians halve its cost at no measured loss.
      auto gargs = base_args(false);
      gargs.insert(gargs.end(), {"-fsgusealtpron", "no", "-ds", "2", "-topn", "4", "-bestpath", "no"});
      gargs.insert(gargs.end(), cfg.aligner_args.begin(), cfg.aligner_args.end());
      d->grammar = make_decoder(gargs);
      std::string why;
      d->internal_ok = in::check_layout(ps, why);
      if (!d->internal_ok) log::warn("PocketSphinx internal alignment unavailable ({}); using the grammar route", why);
    }
    const double grammar_ms = clock.lap_ms();
    log::debug("speech: decoders made in {:.0f} ms (aligner {:.0f}, grammar {:.0f})", aligner_ms + grammar_ms, aligner_ms,
               grammar_ms);
    return d;
  }

  std::unique_ptr<Decoders> take() {
    std::unique_ptr<Decoders> d;
    {
      std::lock_guard lock(mutex);
      if (!idle.empty()) {
        d = std::move(idle.back());
        idle.pop_back();
      }
    }
    if (!d) d = make_decoders();
    sync_speaker(*d);
    return d;
  }

  // Brings a thread's decoders to the speaker transform set_speaker chose. Only the recogniser is
  // adapted (on the aligners a profile moved boundaries the wrong way, docs/speech.md); one made
  // later gets d.speaker when it is made.
  void sync_speaker(Decoders& d) {
    std::string want;
    {
      std::lock_guard lock(mutex);
      if (d.speaker == speaker) return;
      want = speaker;
    }
    if (d.recognizer) {
      const speech::GaussianCodebooks* g = codebooks();  // loaded: a profile was checked against it
      if (!g || !set_transform(d.recognizer.get(), want.empty() ? speech::MllrEstimator::identity(*g) : want))
        fail(ErrorCode::internal, "cannot apply the speaker transform");
    }
    d.speaker = std::move(want);
  }
  void give(std::unique_ptr<Decoders> d) {
    std::lock_guard lock(mutex);
    idle.push_back(std::move(d));
  }
  // A thread's decoders for one scope, given back at its end.
  struct Lease {
    Impl& impl;
    std::unique_ptr<Decoders> d;
    explicit Lease(Impl& i) : impl(i), d(i.take()) {}
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() { impl.give(std::move(d)); }
    Decoders& operator*() const { return *d; }
    Decoders* operator->() const { return d.get(); }
  };

  ps_decoder_t* recognizer(Decoders& d) {
    if (!d.recognizer) {
      Stopwatch clock;
      auto args = base_args(true);
      auto num = [](double v) { return fmt::format("{:g}", v); };
      args.insert(args.end(), {"-lm", (dir / "en-us.lm.bin").string(), "-lw", num(cfg.lm_weight), "-beam",
                               num(cfg.beam), "-wbeam", num(cfg.wbeam), "-wip", num(cfg.word_insertion_penalty),
                               "-bestpath", cfg.bestpath ? "yes" : "no", "-bestpathlw", num(cfg.bestpath_lm_weight),
                               "-fwdflat", cfg.fwdflat ? "yes" : "no", "-maxhmmpf", std::to_string(cfg.max_hmm_per_frame),
                               "-topn", std::to_string(cfg.gaussians_per_frame), "-maxwpf",
                               std::to_string(cfg.max_words_per_frame), "-pl_beam", num(cfg.phone_loop_beam),
                               "-pl_pbeam", num(cfg.phone_loop_beam)});
      args.insert(args.end(), cfg.recognizer_args.begin(), cfg.recognizer_args.end());
      d.recognizer = make_decoder(args);
      if (!d.speaker.empty() && !set_transform(d.recognizer.get(), d.speaker))
        fail(ErrorCode::internal, "cannot apply the speaker transform");
      log::debug("speech: recogniser made in {:.0f} ms", clock.lap_ms());
    }
    return d.recognizer.get();
  }

  // Adds `name` with pronunciation `phones` to the aligning decoders' dictionaries unless there; a
  // variant ("word(2)") after its base word, which PocketSphinx wants first (cmudict's).
  void ensure_word(Decoders& d, const std::string& name, const std::string& phones) {
    const std::string base = strip_variant(name);
    for (ps_decoder_t* ps : {d.aligner.get(), d.grammar.get()}) {
      if (!ps || has_word(ps, name)) continue;
      if (base != name && !has_word(ps, base)) {
        const auto base_phones = cmudict->find(base);
        if (!base_phones || ps_add_word(ps, base.c_str(), std::string(*base_phones).c_str(), FALSE) < 0)
          fail(ErrorCode::internal, "cannot add a pronunciation for '" + base + "'");
      }
      if (ps_add_word(ps, name.c_str(), phones.c_str(), FALSE) < 0)
        fail(ErrorCode::internal, "cannot add a pronunciation for '" + name + "'");
    }
  }

  // Pronunciation of each script word (cmudict's entries, else flite's), added to the aligning
  // decoders' dictionaries with its variants.
  std::vector<ScriptWord> prepare(Decoders& d, const std::vector<std::string>& words, AlignReport* report) {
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
  bool align_grammar(Decoders& d, const std::vector<ScriptWord>& words, const std::vector<int16_t>& pcm,
                     Piece& out, std::vector<bool>& sil_before, int32& score, int& frames) {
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
  bool align_words(Decoders& d, std::vector<ScriptWord>& words, const std::vector<int16_t>& pcm,
                   std::vector<bool>& sil_before, std::vector<TimedWord>& spans, int32& score, int& frames,
                   std::vector<std::pair<double, double>>* pauses = nullptr, std::size_t* prefix = nullptr) {
    ps_decoder_t* ps = d.grammar ? d.grammar.get() : d.aligner.get();
    logmath_t* lmath = ps_get_logmath(ps);
    fsg_model_t* fsg = fsg_model_init(kAlignSearch, lmath, 1.0f, static_cast<int>(2 * words.size() + 2));
    const int32 half = logmath_log(lmath, 0.5);
    const int sil = fsg_model_word_add(fsg, "<sil>");
    int state = 0;
    auto optional_sil = [&](int from) {
      fsg_model_trans_add(fsg, from, from + 1, half, sil);
      fsg_model_null_trans_add(fsg, from, from + 1, half);
      return from + 1;
    };
    state = optional_sil(state);
    // A variant other than the first costs 1e-8 (the grammar shifts it to ~ -180, some 11 frames'
    // worth): chosen only on clear evidence. Equal priors let the model swap reduced vowels and
    // DH/TH in function words (PER 1.64% vs 1.46% at 1e-8 on 50 tuning sentences x 4 voices).
    const int32 alt_lp = logmath_log(lmath, 1e-8);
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
    spans.clear();
    std::size_t done = 0;
    for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
      std::string w = ps_seg_word(seg);
      int sf = 0, ef = 0;
      ps_seg_frames(seg, &sf, &ef);
      if (w == "(NULL)" || w == "<s>" || w == "</s>" || ef < sf) continue;
      if (is_filler(w)) {  // <sil>, [NOISE], ... between words
        sil_before[done] = true;
        if (pauses) {
          auto& p = (*pauses)[done];
          if (p.first < 0) p.first = sf * kFrame;
          p.second = (ef + 1) * kFrame;
        }
        continue;
      }
      if (done >= words.size() ||
          (w != words[done].dict && std::find(words[done].alts.begin(), words[done].alts.end(), w) == words[done].alts.end())) {
        log::debug("word grammar: '{}' where the script has '{}'", w, done < words.size() ? words[done].dict : "");
        ps_seg_free(seg);
        return false;
      }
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
    return done == words.size();  // fewer: the grammar did not fit
  }

  // Internal route: Viterbi state alignment of the script's cross-word triphones (ChainAligner) on
  // PocketSphinx's senone scores. `spans` (the word grammar's word times, when given) bound the
  // frames each word's phones may take, so that a frame scores only the phones near it; a path
  // the bounds do not let through is searched again without them.
  // `frame_codebook`: also each frame's base phone (the PTM codebook its state scores from), -1 in silence.
  bool align_states(Decoders& d, const std::vector<ScriptWord>& words, const std::vector<bool>& sil_before,
                    const std::vector<int16_t>& pcm, Piece& out, std::vector<int>* frame_codebook = nullptr,
                    const std::vector<TimedWord>* spans = nullptr) {
    auto* dl = reinterpret_cast<in::ps_decoder_t_layout*>(d.aligner.get());
    struct Item {
      int word;         // word index, or -1 for a silence
      std::size_t n;    // phones
      std::size_t gap;  // a silence's place: before word `gap`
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
    bool ok = true;
    for (std::size_t k = 0; k <= words.size() && ok; ++k) {
      if (sil_before[k]) ok = add("<sil>", {-1, 1, k});
      if (k < words.size() && ok) ok = add(words[k].dict, {static_cast<int>(k), words[k].phones.size(), k});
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
    if (frame_codebook) frame_codebook->assign(static_cast<std::size_t>(n_frames), -1);
    std::size_t i = 0;
    for (std::size_t item = 0; item < seq.size(); ++item) {
      const std::size_t first = i;
      for (std::size_t j = 0; j < seq[item].n; ++j, ++i) {
        const int b = start[i], e = i + 1 < start.size() ? start[i + 1] : n_frames;
        if (seq[item].word < 0) continue;
        out.phones.push_back({words[static_cast<std::size_t>(seq[item].word)].phones[j], b * kFrame, e * kFrame});
        if (frame_codebook)
          for (int f = b; f < e; ++f) (*frame_codebook)[static_cast<std::size_t>(f)] = cipid[i];
      }
      if (seq[item].word >= 0) {
        const int e = i < start.size() ? start[i] : n_frames;
        out.words.push_back({words[static_cast<std::size_t>(seq[item].word)].text, start[first] * kFrame, e * kFrame, 1.0});
      }
    }
    return true;
  }

  // Runs `chain` over the utterance on the aligner's acoustic model; each phone's first frame.
  bool viterbi(Decoders& d, const std::vector<speech::ChainPhone>& chain, const std::vector<int16_t>& pcm,
               std::vector<int>& start, int& n_frames) {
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
  Piece phones(Decoders& d, const std::vector<int16_t>& pcm, int32* score) {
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

  // Which 10 ms frames are loud (VAD's rule: above the quietest tenth by its threshold).
  static std::vector<char> loud_frames(const std::vector<int16_t>& pcm) {
    const std::size_t n = pcm.size() / 160;
    std::vector<char> loud(n, 0);
    if (n == 0) return loud;
    std::vector<float> db(n);
    for (std::size_t i = 0; i < n; ++i) {
      double acc = 0;
      for (std::size_t k = i * 160; k < (i + 1) * 160; ++k) acc += double(pcm[k]) * pcm[k];
      db[i] = static_cast<float>(10.0 * std::log10(acc / 160.0 / (32768.0 * 32768.0) + 1e-12));
    }
    std::vector<float> sorted = db;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 10), sorted.end());
    const VadConfig vad;
    const double thr = std::max<double>(sorted[n / 10] + vad.threshold_db, vad.min_speech_db);
    for (std::size_t i = 0; i < n; ++i) loud[i] = db[i] > thr;
    return loud;
  }

  // Share of the loud frames that no span (timed phones or words) covers.
  template <class Spans>
  static double unaligned_share(const std::vector<int16_t>& pcm, const Spans& spans) {
    const std::vector<char> loud = loud_frames(pcm);
    const std::size_t n = loud.size();
    std::vector<char> covered(n, 0);
    for (const auto& p : spans)
      for (auto f = static_cast<std::size_t>(std::max(0.0, p.start / kFrame)); f < std::min<double>(n, p.end / kFrame); ++f)
        covered[f] = 1;
    std::size_t n_loud = 0, left = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!loud[i]) continue;
      ++n_loud;
      if (!covered[i]) ++left;
    }
    return n_loud ? double(left) / double(n_loud) : 0.0;
  }

  // Seconds from the start to the first and past the last loud frame; (0, 0) when none is loud.
  static std::pair<double, double> speech_extent(const std::vector<int16_t>& pcm) {
    const std::vector<char> loud = loud_frames(pcm);
    const auto b = std::find(loud.begin(), loud.end(), 1);
    if (b == loud.end()) return {0.0, 0.0};
    const auto e = std::find(loud.rbegin(), loud.rend(), 1).base();
    return {kFrame * static_cast<double>(b - loud.begin()), kFrame * static_cast<double>(e - loud.begin())};
  }

  struct TranscriptResult {
    Piece piece;
    bool aligned = false;
    double gap = 0;            // per frame below free phone decoding (when referenced)
    bool referenced = false;   // the free phone reference pass ran
    double score_per_frame = 0;
    double unaligned = 0;
    std::string route;
  };

  // `check`: also score the script against free phone decoding (the mismatch test); recognize(),
  // which aligns words it has just recognised, needs none.
  TranscriptResult transcript(Decoders& d, std::vector<ScriptWord> words, const std::vector<int16_t>& pcm, bool check,
                              std::vector<int>* frame_codebook = nullptr) {
    TranscriptResult r;
    int32 gscore = 0;
    int frames = 0;
    std::vector<bool> sil_before;
    bool ok = false;
    Stopwatch clock;
    double words_ms = 0, reference_ms = 0;
    if (d.internal_ok) {
      std::vector<TimedWord> spans;
      ok = align_words(d, words, pcm, sil_before, spans, gscore, frames);
      if (ok) {
        r.piece.words = spans;
        r.unaligned = unaligned_share(pcm, spans);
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
    if (check && r.score_per_frame < cfg.reference_below_per_frame) {
      int32 pscore = 0;
      phones(d, pcm, &pscore);
      r.gap = frames > 0 ? double(pscore - gscore) / frames : 0.0;
      r.referenced = true;
      reference_ms = clock.lap_ms();
    }
    r.route = "phone-grammar";
    r.aligned = true;
    if (d.internal_ok) {
      Piece sp;
      if (align_states(d, words, sil_before, pcm, sp, frame_codebook, &r.piece.words)) {
        r.piece = std::move(sp);
        r.route = "state-alignment";
      } else {
        log::debug("state alignment failed on an utterance; using the phone grammar");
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
    return r;
  }

  // Whether a transcript alignment fits its audio (else the script does not match it).
  bool fits(const TranscriptResult& tr) const {
    return tr.aligned && tr.gap <= cfg.mismatch_per_frame && tr.unaligned <= cfg.max_unaligned_speech;
  }

  // Long audio whose script the word grammar could not follow (align_long): the audio is cut at
  // pauses, the words recognised in each piece anchor the script's words to it (split_script), and
  // each piece is aligned to its slice. A piece whose slice does not fit keeps its recognition, and
  // says so: a local mismatch costs only its own pieces.
  Alignment align_anchored(const AudioClip& clip, const std::vector<std::string>& words, AlignReport& rep) {
    const auto utts = pieces_of(clip);
    log::info("transcript: {:.0f} s of audio in {} pieces; anchoring the script by recognition", clip.duration(),
              utts.size());
    std::vector<HeardPiece> anchors(utts.size());
    std::vector<std::vector<std::string>> entries(utts.size());
    // Words only: the phones of a piece's recognition are aligned below, where the piece keeps it.
    std::vector<Piece> heard = run_pieces(clip, utts, [&](Decoders& d, const std::vector<int16_t>& pcm, std::size_t i) {
      Piece p = decode_words(recognizer(d), pcm, entries[i]);
      anchors[i].words = p.words;
      std::tie(anchors[i].speech_start, anchors[i].speech_end) = speech_extent(pcm);
      return p;
    });
    const std::vector<std::size_t> first = split_script(words, anchors);
    std::mutex rep_mutex;
    std::vector<std::string> routes(utts.size());
    auto pieces = run_pieces(clip, utts, [&](Decoders& d, const std::vector<int16_t>& pcm, std::size_t i) -> Piece {
      const std::vector<std::string> slice(words.begin() + static_cast<std::ptrdiff_t>(first[i]),
                                           words.begin() + static_cast<std::ptrdiff_t>(first[i + 1]));
      AlignReport local;
      TranscriptResult tr;
      auto sw = prepare(d, slice, &local);
      if (!sw.empty()) tr = transcript(d, sw, pcm, true);
      if (sw.empty() && heard[i].words.empty()) return Piece{};  // neither script nor speech here
      log::debug("piece {} ({:.1f}-{:.1f} s): words {}-{} of the script, gap {:.1f}/frame, {:.0f}% unaligned", i,
                 utts[i].start(), utts[i].stop(), first[i], first[i + 1], tr.gap, 100 * tr.unaligned);
      const bool keep_script = !sw.empty() && fits(tr);
      Piece recognised = keep_script ? Piece{} : with_phones(d, std::move(heard[i]), entries[i], pcm);
      std::lock_guard lock(rep_mutex);
      for (auto& w : local.lts_words)
        if (std::find(rep.lts_words.begin(), rep.lts_words.end(), w) == rep.lts_words.end()) rep.lts_words.push_back(w);
      if (keep_script) {
        routes[i] = tr.route;
        return std::move(tr.piece);
      }
      rep.script_mismatch = true;
      rep.used_recognition = true;
      routes[i] = "recognition";
      std::string msg = fmt::format("the script does not match the audio at {:.1f}-{:.1f} s{}; using recognition there",
                                    utts[i].start(), utts[i].stop(), sw.empty() ? " (no script words left for it)" : "");
      log::warn("{}", msg);
      rep.warnings.push_back(msg);
      return recognised;
    });
    rep.route.clear();
    for (const auto& r : routes)
      if (!r.empty() && rep.route.find(r) == std::string::npos) rep.route += (rep.route.empty() ? "" : "+") + r;
    if (rep.route.empty()) rep.route = "recognition";
    return merge(clip, utts, pieces);
  }

  // The recogniser's words in `pcm`; `entries`: their dictionary entries (pronunciation variants).
  Piece decode_words(ps_decoder_t* ps, const std::vector<int16_t>& pcm, std::vector<std::string>& entries) {
    Piece out;
    entries.clear();
    if (!start_utterance(ps, pcm) || ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE) < 0 || ps_end_utt(ps) < 0)
      fail(ErrorCode::internal, "recognition failed");
    int32 score = 0;
    if (!ps_get_hyp(ps, &score)) return out;
    logmath_t* lmath = ps_get_logmath(ps);
    for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
      std::string w = ps_seg_word(seg);
      if (is_filler(w)) continue;
      int sf = 0, ef = 0;
      ps_seg_frames(seg, &sf, &ef);
      int32 a = 0, l = 0, b = 0;
      double conf = std::clamp(logmath_exp(lmath, ps_seg_prob(seg, &a, &l, &b)), 0.0, 1.0);
      out.words.push_back({strip_variant(w), sf * kFrame, (ef + 1) * kFrame, conf});
      entries.push_back(w);
    }
    return out;
  }

  // Recognised words as a script for the aligner (their exact pronunciation variants).
  std::vector<ScriptWord> script_of(Decoders& d, ps_decoder_t* ps, const Piece& heard, const std::vector<std::string>& entries) {
    std::vector<ScriptWord> sw;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      ScriptWord s;
      s.text = heard.words[i].word;
      s.dict = entries[i];
      // The recogniser's entry, also in the aligning decoders'.
      if (char* pron = ps_lookup_word(ps, s.dict.c_str())) {
        s.phones = split_ws(pron);
        ensure_word(d, s.dict, pron);
        std::free(pron);
      }
      sw.push_back(std::move(s));
    }
    return sw;
  }

  // The features PocketSphinx scores (cepstra, CMN, deltas; the model's streams concatenated), per frame.
  static std::vector<float> features(ps_decoder_t* ps, const std::vector<int16_t>& pcm, std::size_t dims, int& n_frames) {
    n_frames = 0;
    fe_t* fe = ps_get_fe(ps);
    feat_t* fcb = ps_get_feat(ps);
    std::vector<float> out;
    if (!fe || !fcb || pcm.empty() || !start_stream(ps, pcm)) return out;  // the noise estimate decoding had
    const int32 ncep = fe_get_output_size(fe);
    std::size_t n_samples = pcm.size();
    int32 nfr = 0;
    if (fe_process_frames(fe, nullptr, &n_samples, nullptr, &nfr, nullptr) < 0 || nfr <= 0) return out;
    auto** cep = static_cast<mfcc_t**>(ckd_calloc_2d(static_cast<std::size_t>(nfr) + 1, static_cast<std::size_t>(ncep), sizeof(mfcc_t)));
    const int16* ptr = pcm.data();
    n_samples = pcm.size();
    int32 ntail = 0;
    fe_start_utt(fe);
    const bool ok = fe_process_frames(fe, &ptr, &n_samples, cep, &nfr, nullptr) >= 0 && fe_end_utt(fe, cep[nfr], &ntail) >= 0;
    if (ok) {
      nfr += ntail;
      mfcc_t*** feat = feat_array_alloc(fcb, nfr);
      int32 n = nfr;
      const int32 got = feat_s2mfc2feat_live(fcb, cep, &n, TRUE, TRUE, feat);
      std::size_t have = 0;
      for (uint32 st = 0; st < static_cast<uint32>(feat_dimension1(fcb)); ++st) have += static_cast<std::size_t>(feat_dimension2(fcb, st));
      if (got > 0 && have == dims) {
        out.reserve(static_cast<std::size_t>(got) * dims);
        for (int32 f = 0; f < got; ++f)
          for (uint32 st = 0; st < static_cast<uint32>(feat_dimension1(fcb)); ++st)
            out.insert(out.end(), feat[f][st], feat[f][st] + feat_dimension2(fcb, st));
        n_frames = got;
      }
      feat_array_free(feat);
    }
    ckd_free_2d(cep);
    return out;
  }

  // Gives the recogniser the MLLR transform in `text` (ps_mllr_read reads only files).
  bool set_transform(ps_decoder_t* ps, const std::string& text) {
    const fs::path file = fs::temp_directory_path() / fmt::format("persona-mllr-{}-{}.txt", ::getpid(), ++transform_files);
    {
      std::FILE* f = std::fopen(file.string().c_str(), "w");
      if (!f) return false;
      const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
      if (std::fclose(f) != 0 || !written) {
        std::error_code ec;
        fs::remove(file, ec);
        return false;
      }
    }
    ps_mllr_t* m = ps_mllr_read(file.string().c_str());
    std::error_code ec;
    fs::remove(file, ec);
    return m && ps_update_mllr(ps, m) != nullptr;  // the decoder owns m now
  }

  const speech::GaussianCodebooks* codebooks() {
    std::call_once(codebooks_once, [&] {
      auto g = speech::GaussianCodebooks::load(dir / "en-us" / "means", dir / "en-us" / "variances", 1e-4f);
      if (g) gaussians = std::move(g.value());
      else log::warn("speaker adaptation off: {}", g.error().describe());
    });
    return gaussians ? &*gaussians : nullptr;
  }

  SpeakerProfile learn_speaker(const std::vector<AudioClip>& clips, const std::vector<std::string>& scripts) {
    const speech::GaussianCodebooks* g = codebooks();
    // A PTM model has one codebook per base phone (42 here); a semi-continuous one has one, a
    // continuous one one per senone (thousands): base phones do not name their Gaussians there.
    if (!g || g->n_codebooks < 2 || g->n_codebooks > 255)
      fail(ErrorCode::unsupported, "speaker learning needs a phonetically tied (PTM) acoustic model", (dir / "en-us").string());
    // One estimator per thread, summed at the end.
    std::vector<speech::MllrEstimator> est;
    std::vector<std::size_t> used;
    for (unsigned t = 0; t < threads_for(clips.size()); ++t) est.emplace_back(*g);
    used.assign(est.size(), 0);
    parallel_for(clips.size(), "learning the speaker", [&](Decoders& d, std::size_t i, unsigned slot) {
      const AudioClip& clip = clips[i];
      auto skip = [&](const std::string& why) { log::warn("speaker line {}: {}; not used", i + 1, why); };
      if (clip.duration() > cfg.max_utterance_s)
        return skip(fmt::format("{:.0f} s is longer than a line ({:.0f} s)", clip.duration(), cfg.max_utterance_s));
      if (clip.samples.empty() || !audible(clip, 0, clip.samples.size())) return skip("no speech");
      const auto sw = prepare(d, normalize_text(scripts[i]), nullptr);
      if (sw.empty()) return skip("the script has no words");
      const std::vector<int16_t> pcm = clip.to_int16();
      std::vector<int> frame_cb;
      const TranscriptResult tr = transcript(d, sw, pcm, true, &frame_cb);
      if (!fits(tr) || frame_cb.empty()) return skip("the script does not fit its audio");
      int n_frames = 0;
      const auto dims = static_cast<std::size_t>(g->dims);
      const std::vector<float> feat = features(d.aligner.get(), pcm, dims, n_frames);
      const std::size_t n = std::min(frame_cb.size(), static_cast<std::size_t>(std::max(0, n_frames)));
      for (std::size_t f = 0; f < n; ++f)
        if (frame_cb[f] >= 0) est[slot].add_frame(&feat[f * dims], frame_cb[f]);
      ++used[slot];
    });
    SpeakerProfile profile;
    for (std::size_t t = 0; t < est.size(); ++t) {
      if (t > 0) est[0] += est[t];
      profile.lines += used[t];
    }
    if (profile.lines == 0) fail(ErrorCode::invalid_data, "no line's script fits its audio: no speaker profile");
    profile.frames = est[0].frames();
    profile.transform = est[0].solve(kSpeakerPriorFrames, true);
    log::info("speaker profile from {} lines ({:.1f} s of aligned speech)", profile.lines, profile.frames * kFrame);
    return profile;
  }

  Piece recognize(Decoders& d, const std::vector<int16_t>& pcm) {
    std::vector<std::string> entries;
    ps_decoder_t* ps = recognizer(d);
    Stopwatch clock;
    Piece out = decode_words(ps, pcm, entries);
    log::debug("recognition pass: {:.1f} ms", clock.lap_ms());
    return with_phones(d, std::move(out), entries, pcm);
  }

  // Recognised words (decode_words) with their phones, aligned to `pcm`; word times from the alignment.
  Piece with_phones(Decoders& d, Piece out, const std::vector<std::string>& entries, const std::vector<int16_t>& pcm) {
    if (out.words.empty()) return out;
    const std::vector<ScriptWord> sw = script_of(d, recognizer(d), out, entries);
    // The recogniser's path has placed the words and the pauses between them already: the state
    // alignment runs within its spans, without a word grammar pass (that pass is the route when it fails).
    Piece aligned;
    bool ok = false;
    if (d.internal_ok) {
      std::vector<bool> sil_before(sw.size() + 1);
      const double end_s = double(pcm.size()) / kSpeechRate;
      for (std::size_t k = 0; k <= sw.size(); ++k) {
        const double from = k == 0 ? 0.0 : out.words[k - 1].end;
        const double to = k == sw.size() ? end_s : out.words[k].start;
        sil_before[k] = to - from > 0.5 * kFrame;
      }
      ok = align_states(d, sw, sil_before, pcm, aligned, nullptr, &out.words);
    }
    if (!ok) {
      TranscriptResult tr = transcript(d, sw, pcm, false);
      ok = tr.aligned;
      aligned = std::move(tr.piece);
    }
    if (ok) {
      for (std::size_t i = 0; i < out.words.size() && i < aligned.words.size(); ++i) {
        out.words[i].start = aligned.words[i].start;
        out.words[i].end = aligned.words[i].end;
      }
      out.phones = std::move(aligned.phones);
    } else {
      // Last resort: each word's phones share its recognised span evenly.
      for (std::size_t i = 0; i < sw.size(); ++i) {
        const auto& w = out.words[i];
        const double n = double(std::max<std::size_t>(1, sw[i].phones.size()));
        for (std::size_t j = 0; j < sw[i].phones.size(); ++j)
          out.phones.push_back({sw[i].phones[j], w.start + (w.end - w.start) * j / n, w.start + (w.end - w.start) * (j + 1) / n});
      }
    }
    return out;
  }

  // Audio longer than max_utterance_s: the word grammar runs in windows of at most kWindowS, the
  // script is cut at pauses between its words into pieces of ~kPieceS, and the pieces are
  // state-aligned in parallel. False when a window has no pause to cut at.
  bool align_long(const AudioClip& clip, const std::vector<std::string>& text, AlignReport& rep,
                  TranscriptResult& tr, std::vector<Utterance>& utts, std::vector<Piece>& pieces) {
    const double max_s = std::min(cfg.max_utterance_s, kWindowS);
    const double total = clip.duration();
    std::vector<ScriptWord> words;
    std::vector<bool> sil_before;
    std::vector<TimedWord> spans;
    std::vector<std::size_t> cut_word{0};
    std::vector<double> cut_time{0.0};
    double gscore = 0;
    double frames = 0;
    {
      Lease d{*this};
      if (!d->internal_ok) return false;
      words = prepare(*d, text, &rep);
      if (words.empty()) fail(ErrorCode::invalid_argument, "no word of the script can be pronounced");
      const std::size_t n = words.size();
      sil_before.assign(n + 1, false);
      // Windows of at most max_s: the word grammar's cost per frame grows with its length, so a
      // whole-file grammar would be quadratic. Each window's grammar may end after any word; the
      // window is kept up to its last pause (1 s or more before its end) and the next starts there.
      while (cut_word.back() < n) {
        const std::size_t k0 = cut_word.back();
        const double t0 = cut_time.back();
        const bool last = total - t0 <= max_s;
        const double t1 = last ? total : t0 + max_s;
        // The grammar holds ~3 words a second of window (speech is rarely faster); when its path
        // uses them all before the window ends, it is retried with twice as many.
        std::size_t m = last ? n - k0 : std::min(n - k0, static_cast<std::size_t>(max_s * 3) + 8);
        const auto b = static_cast<std::size_t>(std::llround(t0 * kSpeechRate));
        const auto e = std::min(clip.samples.size(), static_cast<std::size_t>(std::llround(t1 * kSpeechRate)));
        const std::vector<int16_t> pcm = clip.to_int16(b, e);
        std::vector<ScriptWord> sub;
        std::vector<bool> sb;
        std::vector<TimedWord> sp;
        std::vector<std::pair<double, double>> pauses;
        int32 score = 0;
        int nf = 0;
        std::size_t done = 0;
        const bool prefix = !last;
        for (;;) {
          sub.assign(words.begin() + static_cast<std::ptrdiff_t>(k0), words.begin() + static_cast<std::ptrdiff_t>(k0 + m));
          if (!align_words(*d, sub, pcm, sb, sp, score, nf, &pauses, prefix ? &done : nullptr)) {
            log::info("transcript: the word grammar does not fit {:.1f}-{:.1f} s (script words {}-{})", t0, t1, k0, k0 + m);
            tr.aligned = false;
            tr.gap = 1e9;
            return true;  // the script does not fit: a mismatch, not a cutting problem
          }
          if (!prefix || done < m || m == n - k0) break;
          m = std::min(n - k0, 2 * m);
        }
        if (!prefix) done = sub.size();
        // Where this window's kept part ends: at the end of the file, after the script's last word
        // when it ends well inside the window (the rest is silence, or unaligned speech), else in
        // the middle of the last pause 1 s or more before the window's end.
        std::size_t keep = done;
        double cut = t1;
        const bool finished = done == n - k0 && (last || sp.back().end + t0 < t1 - 1.0);
        if (!finished) {
          keep = 0;
          for (std::size_t k = done - 1; k >= 1; --k) {
            if (pauses[k].first < 0) continue;
            const double mid = t0 + 0.5 * (pauses[k].first + pauses[k].second);
            if (mid <= t1 - 1.0) {
              keep = k;
              cut = mid;
              break;
            }
          }
          if (keep == 0) return false;  // no pause to cut at
        }
        for (std::size_t k = 0; k < keep; ++k) {
          words[k0 + k] = sub[k];
          spans.push_back({sp[k].word, sp[k].start + t0, sp[k].end + t0, 1.0});
          sil_before[k0 + k] = sil_before[k0 + k] || sb[k];
        }
        if (finished) sil_before[n] = last ? sb[keep] : true;
        gscore += score * (double(keep) / double(done));
        frames += nf * (double(keep) / double(done));
        // The kept part is cut again at pauses into pieces of ~kPieceS: the state alignment scores
        // every senone of its script on every frame, so its cost per frame grows with the piece.
        double start = t0;
        std::size_t best = 0;
        double best_t = 0;
        for (std::size_t k = 1; k < keep; ++k) {
          if (sp[k - 1].end + t0 - start > kPieceS && best > 0) {
            cut_word.push_back(k0 + best);
            cut_time.push_back(best_t);
            start = best_t;
            best = 0;
          }
          if (pauses[k].first >= 0) {
            best = k;
            best_t = t0 + 0.5 * (pauses[k].first + pauses[k].second);
          }
        }
        if (cut - start > kPieceS && best > 0) {
          cut_word.push_back(k0 + best);
          cut_time.push_back(best_t);
        }
        cut_word.push_back(k0 + keep);
        cut_time.push_back(cut);
      }
      tr.unaligned = unaligned_share(clip.to_int16(), spans);
    }
    tr.aligned = true;
    tr.route = "state-alignment";
    tr.score_per_frame = frames > 0 ? gscore / frames : 0.0;
    utts.clear();
    for (std::size_t i = 0; i + 1 < cut_time.size(); ++i) {
      auto b = static_cast<std::size_t>(std::llround(cut_time[i] * kSpeechRate));
      auto e = std::min(clip.samples.size(), static_cast<std::size_t>(std::llround(cut_time[i + 1] * kSpeechRate)));
      utts.push_back({b, e});
    }
    // Free phone decoding as the mismatch reference, summed over the pieces, only when needed.
    std::vector<int32> pscores(utts.size(), 0);
    std::vector<int> pframes(utts.size(), 0);
    const bool check = tr.score_per_frame < cfg.reference_below_per_frame;
    pieces = run_pieces(clip, utts, [&](Decoders& d, const std::vector<int16_t>& pcm, std::size_t i) {
      const std::size_t w0 = cut_word[i], w1 = cut_word[i + 1];
      std::vector<ScriptWord> pw(words.begin() + static_cast<std::ptrdiff_t>(w0), words.begin() + static_cast<std::ptrdiff_t>(w1));
      // A piece starts and ends inside a pause (the file's first and last gaps as found).
      std::vector<bool> sb(sil_before.begin() + static_cast<std::ptrdiff_t>(w0), sil_before.begin() + static_cast<std::ptrdiff_t>(w1) + 1);
      sb.front() = i == 0 ? sil_before.front() : true;
      sb.back() = i + 1 == utts.size() ? sil_before.back() : true;
      for (auto& w : pw) {  // letter-to-sound and flite entries exist only in the first decoder's dictionary
        w.alts.clear();
        ensure_word(d, w.dict, join_ws(w.phones));
      }
      Piece out;
      if (!align_states(d, pw, sb, pcm, out)) {
        log::debug("state alignment failed on piece {}; aligning it on its own", i);
        auto r = transcript(d, pw, pcm, false);
        if (!r.aligned) fail(ErrorCode::internal, "a piece of the script could not be aligned");
        out = std::move(r.piece);
      }
      if (check) {
        phones(d, pcm, &pscores[i]);
        pframes[i] = ps_get_n_frames(d.aligner.get());
      }
      return out;
    });
    if (check) {
      double p = 0;
      for (auto v : pscores) p += v;
      int all = 0;
      for (auto f : pframes) all += f;
      tr.gap = all > 0 ? p / all - tr.score_per_frame : 0.0;
      tr.referenced = true;
    }
    log::info("aligned {:.0f} s of audio to its script in {} pieces cut at pauses", total, utts.size());
    return true;
  }

  // Whether any 10 ms frame of [b, e) is louder than VAD's absolute floor: digital silence makes
  // the decoders hallucinate words (CMN on zeros), so such pieces are not decoded at all.
  static bool audible(const AudioClip& clip, std::size_t b, std::size_t e) {
    const double floor_db = VadConfig{}.min_speech_db;
    for (std::size_t f = b; f < e; f += 160) {
      double acc = 0;
      const std::size_t fe = std::min(e, f + 160);
      for (std::size_t k = f; k < fe; ++k) acc += double(clip.samples[k]) * clip.samples[k];
      if (10.0 * std::log10(acc / double(fe - f) + 1e-12) > floor_db) return true;
    }
    return false;
  }

  // Runs work(decoders, i, slot) for i in [0, n) on threads_for(n) threads, each with its own
  // decoders; `slot` (< threads_for(n)) names the thread. The first error is rethrown.
  // Threads for n items: SpeechConfig::threads (0: one per core), at most n, at least 1.
  unsigned threads_for(std::size_t n) const {
    const unsigned t = cfg.threads ? cfg.threads : std::max(1u, std::thread::hardware_concurrency());
    return static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(t, n)));
  }

  template <class F>
  void parallel_for(std::size_t n, const char* what, F&& work) {
    const unsigned n_threads = threads_for(n);
    std::atomic<std::size_t> next{0}, done{0};
    std::mutex err_mutex;
    std::optional<Error> first_error;
    Progress progress(what, n, 2.0);
    std::mutex progress_mutex;
    auto worker = [&](unsigned slot) {
      auto r = capture([&]() {
        Lease d{*this};
        for (std::size_t i; (i = next++) < n;) {
          work(*d, i, slot);
          std::lock_guard lock(progress_mutex);
          progress.step(++done);
        }
      });
      if (!r) {
        std::lock_guard lock(err_mutex);
        if (!first_error) first_error = r.error();
        next = n;
      }
    };
    if (n_threads <= 1) {
      worker(0);
    } else {
      std::vector<std::thread> threads;
      for (unsigned t = 0; t < n_threads; ++t) threads.emplace_back(worker, t);
      for (auto& t : threads) t.join();
    }
    if (first_error) throw Exception(*first_error);
  }

  // Runs `work` on every audible piece, in parallel, one decoder set per thread.
  template <class F>
  std::vector<Piece> run_pieces(const AudioClip& clip, const std::vector<Utterance>& utts, F&& work) {
    std::vector<Piece> out(utts.size());
    parallel_for(utts.size(), "decoding utterances", [&](Decoders& d, std::size_t i, unsigned) {
      if (audible(clip, utts[i].begin, utts[i].end)) out[i] = work(d, clip.to_int16(utts[i].begin, utts[i].end), i);
    });
    return out;
  }

  // Pieces -> one Alignment on the clip's clock: offsets, silence in the gaps, contiguous phones.
  Alignment merge(const AudioClip& clip, const std::vector<Utterance>& utts, std::vector<Piece>& pieces) const {
    Alignment a;
    const double total = clip.duration();
    double t = 0.0;
    auto push_phone = [&](TimedPhone p) {
      p.start = std::clamp(p.start, t, total);
      p.end = std::clamp(p.end, p.start, total);
      if (p.end <= p.start) return;
      if (p.start > t + 1e-9) {
        if (!a.phones.empty() && a.phones.back().phone == "SIL") a.phones.back().end = p.start;
        else a.phones.push_back({"SIL", t, p.start});
      }
      if (p.phone == "SIL" && !a.phones.empty() && a.phones.back().phone == "SIL") a.phones.back().end = p.end;
      else a.phones.push_back(p);
      t = p.end;
    };
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const double off = utts[i].start() + cfg.boundary_offset_s;
      for (auto p : pieces[i].phones) {
        p.start += off;
        p.end += off;
        push_phone(p);
      }
      for (auto w : pieces[i].words) {
        w.start += off;
        w.end = std::min(w.end + off, total);
        a.words.push_back(w);
      }
    }
    if (total > t + 1e-9) push_phone({"SIL", t, total});
    return a;
  }

  Alignment silence(const AudioClip& clip) const {
    Alignment a;
    a.phones.push_back({"SIL", 0.0, clip.duration()});
    return a;
  }

  std::vector<Utterance> pieces_of(const AudioClip& clip) const {
    // Alignment frames are int16 and memory grows with length: keep every piece short.
    return split_for_decoding(clip, std::min(cfg.max_utterance_s, 120.0));
  }
};

SpeechEngine::SpeechEngine(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SpeechEngine::SpeechEngine(SpeechEngine&&) noexcept = default;
SpeechEngine& SpeechEngine::operator=(SpeechEngine&&) noexcept = default;
SpeechEngine::~SpeechEngine() = default;

bool SpeechEngine::internal_alignment_available() const { return impl_->internal_ok; }
const SpeechConfig& SpeechEngine::config() const { return impl_->cfg; }

Result<SpeechEngine> SpeechEngine::create(SpeechConfig config) {
  return capture([&]() -> SpeechEngine {
    static std::once_flag once;
    std::call_once(once, [] {
      err_set_logfp(nullptr);  // also silences the configuration dump, which bypasses the callback
      err_set_callback(ps_log, nullptr);
    });
    auto impl = std::make_unique<Impl>();
    impl->cfg = config;
    impl->dir = config.model_dir.empty() ? default_model_dir() : config.model_dir;
    for (const char* f : {"en-us", "en-us.lm.bin", "en-us-phone.lm.bin", "cmudict-en-us.dict"}) {
      if (!fs::exists(impl->dir / f))
        fail(ErrorCode::not_found, std::string("PocketSphinx model file missing: ") + f, (impl->dir / f).string());
    }
    if (config.max_utterance_s < 2.0 || config.max_utterance_s > 300.0)
      fail(ErrorCode::invalid_argument, "max_utterance_s must be in [2, 300]");
    Stopwatch clock;
    auto dict = speech::CmuDict::load(impl->dir / "cmudict-en-us.dict");
    if (!dict) throw Exception(dict.error());
    impl->cmudict = std::move(dict.value());
    log::debug("speech: cmudict read in {:.0f} ms", clock.lap_ms());
    auto d = impl->make_decoders();
    impl->internal_ok = d->internal_ok;
    impl->give(std::move(d));
    return SpeechEngine(std::move(impl));
  });
}

Result<Alignment> SpeechEngine::decode_phones(const AudioClip& clip) {
  return capture([&]() -> Alignment {
    if (clip.samples.empty()) fail(ErrorCode::invalid_data, "the audio holds no samples");
    auto utts = impl_->pieces_of(clip);
    auto pieces = impl_->run_pieces(clip, utts, [&](Decoders& d, const std::vector<int16_t>& pcm, std::size_t) {
      return impl_->phones(d, pcm, nullptr);
    });
    return impl_->merge(clip, utts, pieces);
  });
}

Result<Alignment> SpeechEngine::recognize(const AudioClip& clip) {
  return capture([&]() -> Alignment {
    if (clip.samples.empty()) fail(ErrorCode::invalid_data, "the audio holds no samples");
    auto utts = impl_->pieces_of(clip);
    auto pieces = impl_->run_pieces(clip, utts, [&](Decoders& d, const std::vector<int16_t>& pcm, std::size_t) {
      return impl_->recognize(d, pcm);
    });
    return impl_->merge(clip, utts, pieces);
  });
}

Result<void> SpeechEngine::prepare_recognition() {
  return capture([&] {
    Impl::Lease d{*impl_};
    impl_->recognizer(*d);
  });
}

Result<SpeakerProfile> SpeechEngine::learn_speaker(const std::vector<AudioClip>& clips, const std::vector<std::string>& scripts) {
  return capture([&]() -> SpeakerProfile {
    if (clips.size() != scripts.size())
      fail(ErrorCode::invalid_argument, fmt::format("learn_speaker: {} clips but {} scripts", clips.size(), scripts.size()));
    if (!impl_->internal_ok) fail(ErrorCode::unsupported, "speaker learning needs PocketSphinx's state alignment");
    return impl_->learn_speaker(clips, scripts);
  });
}

Result<void> SpeechEngine::set_speaker(const std::optional<SpeakerProfile>& profile) {
  return capture([&] {
    if (profile) {
      const speech::GaussianCodebooks* g = impl_->codebooks();
      if (!g) fail(ErrorCode::unsupported, "speaker profiles need the acoustic model's Gaussians");
      std::string why;
      if (!speech::MllrEstimator::check(profile->transform, *g, why))
        fail(ErrorCode::invalid_argument, "the speaker profile is not a transform for this model: " + why);
    }
    std::lock_guard lock(impl_->mutex);
    impl_->speaker = profile ? profile->transform : std::string();
  });
}

Result<Alignment> SpeechEngine::align_transcript(const AudioClip& clip, std::string_view text, AlignReport* report) {
  return capture([&]() -> Alignment {
    AlignReport local;
    AlignReport& rep = report ? *report : local;
    rep = AlignReport{};
    if (clip.samples.empty()) fail(ErrorCode::invalid_data, "the audio holds no samples");
    std::vector<std::string> words = normalize_text(text, &rep.warnings);
    if (words.empty()) fail(ErrorCode::invalid_argument, "the script has no words to align");
    if (!Impl::audible(clip, 0, clip.samples.size())) {
      rep.script_mismatch = true;
      rep.used_recognition = true;
      rep.route = "recognition";
      std::string msg = "the audio is silent: nothing to align the script to";
      log::warn("{}", msg);
      rep.warnings.push_back(msg);
      return impl_->silence(clip);
    }
    Impl::TranscriptResult tr;
    std::vector<Utterance> utts;
    std::vector<Piece> pieces;
    if (clip.duration() > impl_->cfg.max_utterance_s) {
      const bool cut = impl_->align_long(clip, words, rep, tr, utts, pieces);
      if (!cut || !impl_->fits(tr)) {
        // The script does not fit the whole audio, or the audio has no pause to cut it at: find
        // where it does fit, piece by piece.
        log::info("transcript: the word grammar {} the whole {:.0f} s ({}aligned, {:.1f}/frame, gap {:.1f}, {:.0f}% "
                  "unaligned); anchoring the script piece by piece", cut ? "does not fit" : "cannot cut",
                  clip.duration(), tr.aligned ? "" : "not ", tr.score_per_frame, tr.gap, 100 * tr.unaligned);
        return impl_->align_anchored(clip, words, rep);
      }
    } else {
      utts.push_back(Utterance{0, clip.samples.size()});
      pieces = impl_->run_pieces(clip, utts, [&](Decoders& d, const std::vector<int16_t>& pcm, std::size_t) {
        auto sw = impl_->prepare(d, words, &rep);
        if (sw.empty()) fail(ErrorCode::invalid_argument, "no word of the script can be pronounced");
        tr = impl_->transcript(d, std::move(sw), pcm, true);
        return tr.piece;
      });
    }
    rep.score_gap_per_frame = tr.gap;
    rep.score_per_frame = tr.score_per_frame;
    rep.reference_scored = tr.referenced;
    rep.unaligned_speech = tr.unaligned;
    rep.route = tr.route;
    if (!impl_->fits(tr)) {
      rep.script_mismatch = true;
      rep.used_recognition = true;
      std::string msg = tr.aligned
                            ? fmt::format("the script does not match the audio (alignment scores {:.0f}/frame below free "
                                          "phone decoding, {:.0f}% of the speech left unaligned); using recognition "
                                          "instead", tr.gap, 100 * tr.unaligned)
                            : std::string("the script cannot be aligned to the audio; using recognition instead");
      log::warn("{}", msg);
      rep.warnings.push_back(msg);
      rep.route = "recognition";
      auto r = recognize(clip);
      if (!r) throw Exception(r.error());
      return std::move(r.value());
    }
    return impl_->merge(clip, utts, pieces);
  });
}

}  // namespace persona

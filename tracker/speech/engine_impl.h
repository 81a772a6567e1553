#pragma once
// SpeechEngine::Impl, shared by the files that hold its parts (tracker/speech/README.md):
// decoder_pool.cpp, transcript_align.cpp, mismatch.cpp, recognition.cpp, long_audio.cpp,
// speaker_adaptation.cpp; engine.cpp holds the public methods.
#include <pocketsphinx.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "persona/core/log.h"
#include "adaptation.h"
#include "persona/tracker/speech.h"
#include "cmudict.h"
#include "state_align.h"

namespace persona::speech::detail {

constexpr double kFrame = 0.01;  // PocketSphinx frames: 10 ms
const char* const kPhoneSearch = "persona-phones";

struct PsFree {
  void operator()(ps_decoder_t* p) const { ps_free(p); }
};
using PsPtr = std::unique_ptr<ps_decoder_t, PsFree>;

// Every utterance is a stream of its own: PocketSphinx keeps the noise estimate (and the stream's
// frame count) from one utterance to the next within a stream, so a clip's result depended on the
// clips decoded before it on the same decoder. A fresh stream's estimate starts from its first
// frame; one pass of the front end over the utterance primes it (~0.003 x real time).
bool start_stream(ps_decoder_t* ps, const std::vector<int16_t>& pcm);
bool start_utterance(ps_decoder_t* ps, const std::vector<int16_t>& pcm);

inline std::string strip_variant(std::string w) {
  auto p = w.find('(');
  if (p != std::string::npos) w.resize(p);
  return w;
}

inline bool is_filler(std::string_view w) {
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
  std::vector<UnscriptedSpeech> unscripted;  // known-script mode: speech outside the script
};

// What the word grammar put in a gap between script words: a silence, a noise ([NOISE], [SPEECH])
// or a hesitation ("uh", "um", "hmm") the script lacks; seconds from the utterance start.
struct GapToken {
  std::string dict;  // the decoder's entry
  double start = 0.0;
  double end = 0.0;
};
using Gaps = std::vector<std::vector<GapToken>>;  // per gap: before word k, k = 0..n

// Hesitations the word grammar allows between words when the script lacks them (cmudict's words).
// They are listed as speech outside the script but rest the face (SIL) like non-speech: a cough
// can score as "uh" (the spliced-noise test), and a face mouthing it would be wrong.
inline constexpr std::string_view kHesitations[] = {"uh", "um", "hmm"};
inline bool is_hesitation(std::string_view w) {
  return std::find(std::begin(kHesitations), std::end(kHesitations), w) != std::end(kHesitations);
}

// Retakes the robust word grammar allows between script words: the word before said again, or
// the word before or after cut off after its first phones ("mon- montreal"). Their dictionary
// entries are the project's own; they are the script's words, said outside its order.
inline constexpr std::string_view kAgainEntry = "persona-again-";  // + the word
inline constexpr std::string_view kPartEntry = "persona-part-";    // + phones kept + "-" + the word
inline bool is_retake(std::string_view entry) {
  return entry.substr(0, kAgainEntry.size()) == kAgainEntry || entry.substr(0, kPartEntry.size()) == kPartEntry;
}
// How a retake is listed among the speech outside the script: "montreal", or "montreal-" cut off.
inline std::string retake_text(std::string_view entry) {
  if (entry.substr(0, kAgainEntry.size()) == kAgainEntry) return std::string(entry.substr(kAgainEntry.size()));
  entry.remove_prefix(kPartEntry.size());
  return std::string(entry.substr(entry.find('-') + 1)) + "-";
}
inline std::string again_entry(std::string_view word) { return std::string(kAgainEntry) + std::string(word); }
inline std::string part_entry(std::string_view word, std::size_t phones) {
  return std::string(kPartEntry) + std::to_string(phones) + "-" + std::string(word);
}

// How the word grammar pass (align_words) searches: at the aligner's full resolution instead of
// its cheaper scoring; with the robust grammar, the script's first or last words skippable as one
// (the last resort).
struct WordSearch {
  bool full_resolution = false;
  bool end_runs = false;
};

inline std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline std::vector<std::string> split_ws(const std::string& s) {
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
inline std::string join_ws(const std::vector<std::string>& phones) {
  std::string out;
  for (const auto& p : phones) out += (out.empty() ? "" : " ") + p;
  return out;
}

}  // namespace persona::speech::detail

namespace persona {

// A word of a script with the pronunciation the decoders know it by.
struct ScriptWord {
  std::string text;    // as written (normalised)
  std::string dict;    // the decoder's dictionary entry
  std::vector<std::string> phones;
  std::vector<std::string> alts;  // further entries the word grammar may choose instead (variants)
  // Set in a second round of the passes (second_round, mismatch.cpp) where recognition heard the
  // audio part from the script (with_heard_words):
  // a word heard where the script has none, placed in the grammar between its neighbours...
  bool unscripted = false;
  // ... or the entry of a word heard in this one's place, which the grammar may take instead.
  std::string heard_instead;
  // Set in that second round on every script word: the grammar may take it again, or cut off,
  // after it (retakes; not in the first round, where they would cost clean speech its fit).
  bool retakes = false;
  // Whether the audio has a word the script lacks here (as the grammar chose).
  bool outside_script() const { return unscripted || (!heard_instead.empty() && dict == heard_instead); }
};

// Decoders of one thread.
struct Decoders {
  speech::detail::PsPtr aligner;     // no LM: phone grammar, allphone, state alignment
  speech::detail::PsPtr grammar;     // the word grammar pass, with cheaper acoustic scoring
  speech::detail::PsPtr recognizer;  // trigram LM (made on first use)
  bool internal_ok = false;
  std::string speaker;  // the speaker transform these decoders hold ("": none)
  // The aligner and the word grammar hold a transform adapted to the line being aligned
  // (adapted_to_line); decoders given back so are dropped, not lent again.
  bool line_adapted = false;
};

struct SpeechEngine::Impl {
  using Piece = speech::detail::Piece;
  using Gaps = speech::detail::Gaps;

  SpeechConfig cfg;
  std::filesystem::path dir;
  std::mutex mutex;
  std::vector<std::unique_ptr<Decoders>> idle;
  bool internal_ok = false;
  std::once_flag codebooks_once;
  std::optional<speech::GaussianCodebooks> gaussians;  // for speaker adaptation (loaded on first use)
  std::atomic<unsigned> transform_files{0};
  std::optional<speech::CmuDict> cmudict;  // the aligning decoders' words come from it
  std::string speaker;  // set_speaker's transform ("": speaker-independent); under `mutex`

  // decoder_pool.cpp: each thread's decoders, made once and lent out; their dictionaries.
  std::vector<std::string> base_args(bool full_dictionary) const;
  std::unique_ptr<Decoders> make_decoders();
  std::unique_ptr<Decoders> take();
  void give(std::unique_ptr<Decoders> d);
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
  ps_decoder_t* recognizer(Decoders& d);
  void ensure_word(Decoders& d, const std::string& name, const std::string& phones);

  // transcript_align.cpp: the known-script passes.
  static ps_decoder_t* word_grammar_decoder(Decoders& d) { return d.grammar ? d.grammar.get() : d.aligner.get(); }
  std::vector<ScriptWord> prepare(Decoders& d, const std::vector<std::string>& words, AlignReport* report);
  bool align_grammar(Decoders& d, const std::vector<ScriptWord>& words, const std::vector<int16_t>& pcm,
                     Piece& out, std::vector<bool>& sil_before, int32& score, int& frames);
  bool align_words(Decoders& d, std::vector<ScriptWord>& words, const std::vector<int16_t>& pcm,
                   std::vector<bool>& sil_before, std::vector<TimedWord>& spans, int32& score, int& frames,
                   std::vector<std::pair<double, double>>* pauses = nullptr, std::size_t* prefix = nullptr,
                   Gaps* gaps = nullptr, speech::detail::WordSearch how = {});
  std::vector<std::size_t> squeezed_out(Decoders& d, const std::vector<ScriptWord>& words, const std::vector<int16_t>& pcm,
                                        const std::vector<TimedWord>& spans, std::vector<char>& checked);
  bool align_states(Decoders& d, const std::vector<ScriptWord>& words, const std::vector<bool>& sil_before,
                    const std::vector<int16_t>& pcm, Piece& out, std::vector<int>* frame_codebook = nullptr,
                    const std::vector<TimedWord>* spans = nullptr, const Gaps* gaps = nullptr);
  bool viterbi(Decoders& d, const std::vector<speech::ChainPhone>& chain, const std::vector<int16_t>& pcm,
               std::vector<int>& start, int& n_frames);
  Piece phones(Decoders& d, const std::vector<int16_t>& pcm, int32* score);
  struct TranscriptResult {
    Piece piece;
    bool aligned = false;
    double gap = 0;            // per frame below free phone decoding (when referenced)
    bool referenced = false;   // the free phone reference pass ran
    double reference_per_frame = 0;  // its score
    double score_per_frame = 0;
    double unaligned = 0;
    double found = 1;  // share of the script's words found in the audio
    std::string route;
    std::vector<ScriptWord> words;  // the words as aligned: each with the entry the grammar chose
    std::vector<std::pair<double, double>> non_speech;  // stretches between words taken for non-speech (seconds)
    std::size_t retakes = 0;  // retakes the path took (second round)
    bool adapted = false;     // aligned with the model adapted to the line's own voice (adapted_to_line)
    // Recognition over the whole line, where the second round ran it (with_heard_words): the
    // words of the fallback when the script does not fit, so that recognition runs once.
    struct Heard {
      Piece words;
      std::vector<std::string> entries;
    };
    std::optional<Heard> heard;
  };
  // `check`: the mismatch test, and where the result is in doubt, a second round (second_round)
  // with retakes and (with `recognise`) the words recognition heard; `first`: this is that round,
  // whose mismatch reference is the first round's.
  TranscriptResult transcript(Decoders& d, std::vector<ScriptWord> words, const std::vector<int16_t>& pcm, bool check,
                              std::vector<int>* frame_codebook = nullptr, const TranscriptResult* first = nullptr,
                              bool recognise = true);

  // mismatch.cpp: whether a script fits its audio.
  static std::vector<char> loud_frames(const std::vector<int16_t>& pcm);
  template <class Spans>
  static double unaligned_share(const std::vector<int16_t>& pcm, const Spans& spans);
  static double found_share(const std::vector<ScriptWord>& script, const std::vector<TimedWord>& words);
  void find_unscripted(Decoders& d, const std::vector<int16_t>& pcm, const std::vector<ScriptWord>& script,
                       const std::vector<TimedWord>& words, const Gaps& gaps, TranscriptResult& r);
  std::optional<std::vector<ScriptWord>> with_heard_words(Decoders& d, const std::vector<ScriptWord>& words,
                                                          const std::vector<int16_t>& pcm, const TranscriptResult& first,
                                                          std::optional<TranscriptResult::Heard>& heard);
  std::optional<TranscriptResult> second_round(Decoders& d, const std::vector<ScriptWord>& words,
                                               const std::vector<int16_t>& pcm, const TranscriptResult& first,
                                               bool recognise, std::vector<int>* frame_codebook,
                                               std::optional<TranscriptResult::Heard>& heard);
  std::vector<UnscriptedSpeech> join_runs(Decoders& d, const std::vector<int16_t>& pcm, std::vector<UnscriptedSpeech> speech,
                                          std::vector<UnscriptedSpeech> heard = {});
  std::string heard_words_over(Decoders& d, const std::vector<int16_t>& pcm, double start, double end);
  static std::pair<double, double> speech_extent(const std::vector<int16_t>& pcm);
  bool fits(const TranscriptResult& tr) const;

  // recognition.cpp: unknown speech, words then their phones.
  Piece decode_words(ps_decoder_t* ps, const std::vector<int16_t>& pcm, std::vector<std::string>& entries);
  std::vector<ScriptWord> script_of(Decoders& d, ps_decoder_t* ps, const Piece& heard, const std::vector<std::string>& entries);
  Piece recognize(Decoders& d, const std::vector<int16_t>& pcm);
  Piece with_phones(Decoders& d, Piece out, const std::vector<std::string>& entries, const std::vector<int16_t>& pcm);

  // long_audio.cpp: audio cut into pieces, decoded in parallel and merged.
  bool align_long(const AudioClip& clip, const std::vector<std::string>& text, AlignReport& rep,
                  TranscriptResult& tr, std::vector<Utterance>& utts, std::vector<Piece>& pieces);
  Alignment align_anchored(const AudioClip& clip, const std::vector<std::string>& words, AlignReport& rep);
  static bool audible(const AudioClip& clip, std::size_t b, std::size_t e);
  unsigned threads_for(std::size_t n) const;
  template <class F>
  void parallel_for(std::size_t n, const char* what, F&& work);
  template <class F>
  std::vector<Piece> run_pieces(const AudioClip& clip, const std::vector<Utterance>& utts, F&& work);
  Alignment merge(const AudioClip& clip, const std::vector<Utterance>& utts, std::vector<Piece>& pieces) const;
  Alignment silence(const AudioClip& clip) const;
  std::vector<Utterance> pieces_of(const AudioClip& clip) const;

  // speaker_adaptation.cpp: speaker profiles, learned and applied to the recogniser; a line the
  // model scores badly throughout aligned again with the model adapted to it.
  void sync_speaker(Decoders& d);
  std::optional<TranscriptResult> adapted_to_line(Decoders& d, const std::vector<ScriptWord>& script,
                                                  const std::vector<int16_t>& pcm, std::vector<int>& frame_codebook);
  const speech::GaussianCodebooks* ptm_codebooks();
  void add_aligned_frames(Decoders& d, const std::vector<int16_t>& pcm, const std::vector<int>& frame_codebook,
                          speech::MllrEstimator& est);
  static std::vector<float> features(ps_decoder_t* ps, const std::vector<int16_t>& pcm, std::size_t dims, int& n_frames);
  bool set_transform(ps_decoder_t* ps, const std::string& text);
  const speech::GaussianCodebooks* codebooks();
  SpeakerProfile learn_speaker(const std::vector<AudioClip>& clips, const std::vector<std::string>& scripts);
};

// Runs work(decoders, i, slot) for i in [0, n) on threads_for(n) threads, each with its own
// decoders; `slot` (< threads_for(n)) names the thread. The first error is rethrown.
template <class F>
void SpeechEngine::Impl::parallel_for(std::size_t n, const char* what, F&& work) {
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
std::vector<SpeechEngine::Impl::Piece> SpeechEngine::Impl::run_pieces(const AudioClip& clip,
                                                                   const std::vector<Utterance>& utts, F&& work) {
  std::vector<Piece> out(utts.size());
  parallel_for(utts.size(), "decoding utterances", [&](Decoders& d, std::size_t i, unsigned) {
    if (audible(clip, utts[i].begin, utts[i].end)) out[i] = work(d, clip.to_int16(utts[i].begin, utts[i].end), i);
  });
  return out;
}

}  // namespace persona

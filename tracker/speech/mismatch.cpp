// Whether a script fits its audio: which frames are loud, the share of them an alignment leaves
// as silence, what the robust grammar left outside the script, where the speech lies, and the
// test that combines these with the score gap.
#include <cmath>

#include "engine_impl.h"

namespace persona {
using namespace speech::detail;

// Which 10 ms frames are loud (VAD's rule: above the quietest tenth by its threshold).
std::vector<char> SpeechEngine::Impl::loud_frames(const std::vector<int16_t>& pcm) {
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
double SpeechEngine::Impl::unaligned_share(const std::vector<int16_t>& pcm, const Spans& spans) {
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

template double SpeechEngine::Impl::unaligned_share(const std::vector<int16_t>&, const std::vector<TimedWord>&);
template double SpeechEngine::Impl::unaligned_share(const std::vector<int16_t>&, const std::vector<TimedPhone>&);

// Seconds from the start to the first and past the last loud frame; (0, 0) when none is loud.
std::pair<double, double> SpeechEngine::Impl::speech_extent(const std::vector<int16_t>& pcm) {
  const std::vector<char> loud = loud_frames(pcm);
  const auto b = std::find(loud.begin(), loud.end(), 1);
  if (b == loud.end()) return {0.0, 0.0};
  const auto e = std::find(loud.rbegin(), loud.rend(), 1).base();
  return {kFrame * static_cast<double>(b - loud.begin()), kFrame * static_cast<double>(e - loud.begin())};
}

namespace {

// A stretch of a gap this loud for this long is searched for words by recognition: shorter ones
// are clicks and breaths, not a word.
constexpr double kMinHeardS = 0.25;
// Words heard there with a lower posterior are taken for noise (a breath heard as "then" at 0.45,
// a cough as "if" at 0.56 in the spliced-noise test).
constexpr double kMinHeardConfidence = 0.6;

}  // namespace

// What the robust word grammar left outside the script's words: each gap's run of silences and
// noises (a hesitation splits it) that holds [SPEECH] and kMinHeardS of loud frames or more is
// recognised; words heard there are speech outside the script (r.piece.unscripted) and stay
// unaligned speech, the rest is non-speech and explained. Hesitations are speech outside the
// script too (a script of one word over a sentence must not pass as "hi, um um um").
// Sets r.unaligned and r.found.
void SpeechEngine::Impl::find_unscripted(Decoders& d, const std::vector<int16_t>& pcm,
                                         const std::vector<TimedWord>& words, const Gaps& gaps, TranscriptResult& r) {
  const std::vector<char> loud = loud_frames(pcm);
  const std::size_t n = loud.size();
  std::vector<char> covered(n, 0);
  auto frames_of = [&](double b, double e) {
    return std::pair{static_cast<std::size_t>(std::max(0.0, b / kFrame)),
                     static_cast<std::size_t>(std::clamp(e / kFrame, 0.0, double(n)))};
  };
  std::size_t found = 0;
  for (const auto& w : words) {
    if (!w.in_audio) continue;
    ++found;
    auto [b, e] = frames_of(w.start, w.end);
    for (auto f = b; f < e; ++f) covered[f] = 1;
  }
  r.found = words.empty() ? 0.0 : double(found) / double(words.size());
  // `speech`: the run holds [SPEECH] (+SPN+ scored above silence and +NSN+ there).
  auto check_stretch = [&](double b_s, double e_s, bool speech_token) {
    auto [b, e] = frames_of(b_s, e_s);
    const auto n_loud = static_cast<std::size_t>(std::count(loud.begin() + static_cast<std::ptrdiff_t>(b),
                                                            loud.begin() + static_cast<std::ptrdiff_t>(std::max(b, e)), 1));
    bool speech = false;
    if (speech_token && double(n_loud) * kFrame >= kMinHeardS) {
      const auto s0 = b * 160, s1 = std::min(pcm.size(), e * 160);
      const std::vector<int16_t> part(pcm.begin() + static_cast<std::ptrdiff_t>(s0), pcm.begin() + static_cast<std::ptrdiff_t>(s1));
      std::vector<std::string> entries;
      const Piece heard = decode_words(recognizer(d), part, entries);
      std::string text;
      for (const auto& w : heard.words) {
        log::debug("gap {:.2f}-{:.2f} s: heard '{}' ({:.2f})", b_s, e_s, w.word, w.confidence);
        if (w.confidence >= kMinHeardConfidence) text += (text.empty() ? "" : " ") + w.word;
      }
      speech = !text.empty();
      if (speech) r.piece.unscripted.push_back({b_s, e_s, text});
      log::debug("gap {:.2f}-{:.2f} s ({} loud frames): {}", b_s, e_s, n_loud, speech ? "heard '" + text + "'" : "non-speech");
    }
    if (!speech)
      for (auto f = b; f < e; ++f) covered[f] = 1;
  };
  for (const auto& gap : gaps) {
    double b = -1, e = -1;
    bool speech_token = false;
    for (const auto& t : gap) {
      if (!is_filler(t.dict)) {  // a hesitation: speech outside the script, and the end of a run
        if (b >= 0) check_stretch(b, e, speech_token);
        b = -1;
        speech_token = false;
        continue;
      }
      if (b < 0) b = t.start;
      e = t.end;
      speech_token = speech_token || t.dict == "[SPEECH]";
    }
    if (b >= 0) check_stretch(b, e, speech_token);
  }
  std::size_t n_loud = 0, left = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!loud[i]) continue;
    ++n_loud;
    if (!covered[i]) ++left;
  }
  r.unaligned = n_loud ? double(left) / double(n_loud) : 0.0;
}

// Hesitations outside the script that follow each other: where an actor added a phrase, the robust
// grammar's hesitation paths take its words ("my old friend" comes out as "hmm um um"). A run of
// kMinRun or more is recognised, and the words heard there with kMinHeardConfidence or more
// (hesitations aside) name it instead; otherwise it stays as it was. Two in a row are as often a
// real "hmm" (heard as "and" in the hesitation test) as two added words ("punch for" heard as
// "that"): recognition of half a second out of context cannot tell them apart, so they stay.
void SpeechEngine::Impl::name_hesitation_runs(Decoders& d, const std::vector<int16_t>& pcm,
                                              std::vector<UnscriptedSpeech>& unscripted) {
  constexpr double kTouching = 0.15;  // seconds between two hesitations of one run
  constexpr std::size_t kMinRun = 3;
  std::vector<UnscriptedSpeech> out;
  for (std::size_t i = 0; i < unscripted.size();) {
    std::size_t j = i + 1;
    if (is_hesitation(unscripted[i].heard))
      while (j < unscripted.size() && is_hesitation(unscripted[j].heard) &&
             unscripted[j].start - unscripted[j - 1].end <= kTouching)
        ++j;
    UnscriptedSpeech run = unscripted[i];  // the run as one stretch: "um hmm"
    for (std::size_t k = i + 1; k < j; ++k) {
      run.end = unscripted[k].end;
      run.heard += " " + unscripted[k].heard;
    }
    if (j - i >= kMinRun) {
      const auto s0 = std::min(pcm.size(), static_cast<std::size_t>(std::max(0.0, run.start) * kSpeechRate));
      const auto s1 = std::min(pcm.size(), static_cast<std::size_t>(std::max(0.0, run.end) * kSpeechRate));
      const std::vector<int16_t> part(pcm.begin() + static_cast<std::ptrdiff_t>(s0), pcm.begin() + static_cast<std::ptrdiff_t>(s1));
      std::vector<std::string> entries;
      std::string text;
      for (const auto& w : decode_words(recognizer(d), part, entries).words) {
        log::debug("hesitations {:.2f}-{:.2f} s: heard '{}' ({:.2f})", run.start, run.end, w.word, w.confidence);
        if (w.confidence >= kMinHeardConfidence && !is_hesitation(w.word)) text += (text.empty() ? "" : " ") + w.word;
      }
      if (!text.empty()) run.heard = text;
    }
    out.push_back(std::move(run));
    i = j;
  }
  unscripted = std::move(out);
}

// Whether a transcript alignment fits its audio (else the script does not match it).
bool SpeechEngine::Impl::fits(const TranscriptResult& tr) const {
  return tr.aligned && tr.gap <= cfg.mismatch_per_frame && tr.unaligned <= cfg.max_unaligned_speech &&
         tr.found >= cfg.min_words_found;
}
}  // namespace persona

// Whether a script fits its audio: which frames are loud, the share of them an alignment leaves
// as silence, what the robust grammar left outside the script, where the speech lies, and the
// test that combines these with the score gap.
#include <cmath>
#include <cstdlib>

#include "engine_impl.h"
#include "persona/core/edit_path.h"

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
// A stretch the grammar called silence, with this much of it loud, is quiet speech where free
// phone decoding puts speech phones on this share of it: a short word the script lacks between
// two it has ("ten" in "go forward ten meters" with the script "go forward meters": T AE N over
// 79%, 0.19 s loud; speech-dev's own scripts' silences: none over 60% with 0.1 s loud but
// mfa_creaky's creaky "aligner").
constexpr double kMinQuietSpeechS = 0.1;
constexpr double kMinPhonesShare = 0.6;

}  // namespace

// The share of the script's words found in the audio (`words`: as aligned, in the script's order).
// A word where the audio has one the script lacks (ScriptWord::outside_script) is not found, and
// one heard where the script has none is not the script's. A hesitation the script has ("uh")
// fits any short sound, so it is no evidence that the script is there: only the other words
// count, where there are any (another line's "montreal uh uh uh uh uh uh forced aligner" over "m f
// a is like putty" found its six "uh"s and none of the rest).
double SpeechEngine::Impl::found_share(const std::vector<ScriptWord>& script, const std::vector<TimedWord>& words) {
  const bool words_besides = std::any_of(script.begin(), script.end(), [](const ScriptWord& w) {
    return !w.unscripted && !is_hesitation(w.text);
  });
  std::size_t found = 0, counted = 0;
  for (std::size_t k = 0; k < words.size(); ++k) {
    if (k < script.size() && (script[k].unscripted || (words_besides && is_hesitation(script[k].text)))) continue;
    ++counted;
    if (words[k].in_audio && !(k < script.size() && script[k].outside_script())) ++found;
  }
  return counted == 0 ? 0.0 : double(found) / double(counted);
}

// What the robust word grammar left outside the script's words: each gap's run of silences and
// noises (a hesitation splits it) that holds [SPEECH] and kMinHeardS of loud frames or more, or
// that is quiet speech (kMinQuietSpeechS, kMinPhonesShare), is recognised; words heard there with
// kMinHeardConfidence are speech outside the script (r.piece.unscripted) and stay
// unaligned speech, the rest is non-speech and explained. Hesitations are speech outside the
// script too (a script of one word over a sentence must not pass as "hi, um um um").
// Sets r.unaligned and r.found.
// Words where the audio has one the script lacks (ScriptWord::outside_script) are speech outside
// the script too, and are not counted among the script's words.
void SpeechEngine::Impl::find_unscripted(Decoders& d, const std::vector<int16_t>& pcm,
                                         const std::vector<ScriptWord>& script, const std::vector<TimedWord>& words,
                                         const Gaps& gaps, TranscriptResult& r) {
  const std::vector<char> loud = loud_frames(pcm);
  const std::size_t n = loud.size();
  std::vector<char> covered(n, 0);
  auto frames_of = [&](double b, double e) {
    return std::pair{static_cast<std::size_t>(std::max(0.0, b / kFrame)),
                     static_cast<std::size_t>(std::clamp(e / kFrame, 0.0, double(n)))};
  };
  for (std::size_t k = 0; k < words.size(); ++k) {
    if (!words[k].in_audio || (k < script.size() && script[k].outside_script())) continue;
    auto [b, e] = frames_of(words[k].start, words[k].end);
    for (auto f = b; f < e; ++f) covered[f] = 1;
  }
  r.found = found_share(script, words);
  // `speech_token`: the run holds [SPEECH] (+SPN+ scored above silence and +NSN+ there).
  auto check_stretch = [&](double b_s, double e_s, bool speech_token) {
    auto [b, e] = frames_of(b_s, e_s);
    const auto n_loud = static_cast<std::size_t>(std::count(loud.begin() + static_cast<std::ptrdiff_t>(b),
                                                            loud.begin() + static_cast<std::ptrdiff_t>(std::max(b, e)), 1));
    const double loud_s = double(n_loud) * kFrame;
    // A run holding [SPEECH] is searched with kMinHeardS of loud frames; one without it is quiet
    // speech where free phone decoding puts speech phones on most of it.
    const bool candidate = loud_s >= (speech_token ? kMinHeardS : kMinQuietSpeechS);
    std::vector<int16_t> part;
    if (candidate) {
      const auto s0 = b * 160, s1 = std::max(s0, std::min(pcm.size(), e * 160));
      part.assign(pcm.begin() + static_cast<std::ptrdiff_t>(s0), pcm.begin() + static_cast<std::ptrdiff_t>(s1));
    }
    const auto quiet_speech = [&] {
      double on = 0;
      for (const auto& p : phones(d, part, nullptr).phones) on += p.end - p.start;
      const double share = on / std::max(e_s - b_s, kFrame);
      log::debug("gap {:.2f}-{:.2f} s ({} loud frames): speech phones on {:.0f}% of it", b_s, e_s, n_loud, 100 * share);
      return share >= kMinPhonesShare;
    };
    bool speech = false;
    if (candidate && (speech_token || quiet_speech())) {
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
    if (!speech) {
      r.non_speech.emplace_back(b_s, e_s);
      for (auto f = b; f < e; ++f) covered[f] = 1;
    }
  };
  for (const auto& gap : gaps) {
    double b = -1, e = -1;
    bool speech_token = false;
    for (const auto& t : gap) {
      if (!is_filler(t.dict)) {  // a hesitation or a retake: speech outside the script, and the end of a run
        if (b >= 0) check_stretch(b, e, speech_token);
        b = -1;
        speech_token = false;
        if (is_retake(t.dict)) {  // the script's own words, said again: explained
          auto [rb, re] = frames_of(t.start, t.end);
          for (auto f = rb; f < re; ++f) covered[f] = 1;
        }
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

// The words recognition hears in `start`-`end` s of `pcm` with kMinHeardConfidence or more,
// hesitations aside ("" for none).
std::string SpeechEngine::Impl::heard_words_over(Decoders& d, const std::vector<int16_t>& pcm, double start, double end) {
  const auto s0 = std::min(pcm.size(), static_cast<std::size_t>(std::max(0.0, start) * kSpeechRate));
  const auto s1 = std::min(pcm.size(), static_cast<std::size_t>(std::max(0.0, end) * kSpeechRate));
  const std::vector<int16_t> part(pcm.begin() + static_cast<std::ptrdiff_t>(s0), pcm.begin() + static_cast<std::ptrdiff_t>(std::max(s0, s1)));
  std::vector<std::string> entries;
  std::string text;
  for (const auto& w : decode_words(recognizer(d), part, entries).words) {
    log::debug("{:.2f}-{:.2f} s: heard '{}' ({:.2f})", start, end, w.word, w.confidence);
    if (w.confidence >= kMinHeardConfidence && !is_hesitation(w.word)) text += (text.empty() ? "" : " ") + w.word;
  }
  return text;
}

// Speech outside the script that follows itself within kTouching, as one stretch: runs of
// hesitations (`speech`: what the state alignment lists, hesitations among it) and of the words a
// second round's path took from recognition (`heard`). Where an actor added a phrase, the robust
// grammar's hesitation paths take its words: a run holding heard words and hesitations ("my old" +
// "um" for "my old friend"), or kMinRun hesitations alone ("hmm um um"), is named by the words
// recognition hears over it with kMinHeardConfidence or more (hesitations aside), where it hears
// any. Two hesitations in a row are as often a real "hmm" (heard as "and" in the hesitation test)
// as two added words ("punch for" heard as "that"): recognition of half a second out of context
// cannot tell them apart, so they stay.
std::vector<UnscriptedSpeech> SpeechEngine::Impl::join_runs(Decoders& d, const std::vector<int16_t>& pcm,
                                                            std::vector<UnscriptedSpeech> speech,
                                                            std::vector<UnscriptedSpeech> heard) {
  constexpr double kTouching = 0.15;  // seconds between two stretches of one run
  constexpr std::size_t kMinRun = 3;
  std::vector<std::pair<UnscriptedSpeech, bool>> all;  // bool: words heard by recognition
  for (auto& u : speech) all.emplace_back(std::move(u), false);
  for (auto& u : heard) all.emplace_back(std::move(u), true);
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first.start < b.first.start; });
  const auto joinable = [&](std::size_t k) { return all[k].second || is_hesitation(all[k].first.heard); };
  std::vector<UnscriptedSpeech> out;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i + 1;
    if (joinable(i))
      while (j < all.size() && joinable(j) && all[j].first.start - all[j - 1].first.end <= kTouching) ++j;
    UnscriptedSpeech run = all[i].first;
    std::size_t n_heard = all[i].second ? 1 : 0;
    for (std::size_t k = i + 1; k < j; ++k) {
      run.end = all[k].first.end;
      run.heard += " " + all[k].first.heard;
      n_heard += all[k].second ? 1 : 0;
    }
    const std::size_t n_hesitations = j - i - n_heard;
    if ((n_heard > 0 && n_hesitations > 0) || (n_heard == 0 && n_hesitations >= kMinRun)) {
      if (std::string text = heard_words_over(d, pcm, run.start, run.end); !text.empty()) run.heard = text;
    }
    out.push_back(std::move(run));
    i = j;
  }
  return out;
}

// The script's words with what recognition heard where the audio parts from them: where an actor
// added or changed a word, the grammar stretches its neighbours over it and the line scores as
// badly as another line's script would ("steady" dropped from a script: 19/frame below free phone
// decoding). Recognition over the line is set against the script word by word, by pronunciation
// (so "two" matches "to"). When most of the script is heard (min_words_found), the confident words
// heard between script words join it there (ScriptWord::unscripted) and one heard in a script
// word's place may replace it (heard_instead). nullopt: recognition did not hear the script.
std::optional<std::vector<ScriptWord>> SpeechEngine::Impl::with_heard_words(Decoders& d,
                                                                           const std::vector<ScriptWord>& words,
                                                                           const std::vector<int16_t>& pcm,
                                                                           const TranscriptResult& first,
                                                                           std::optional<TranscriptResult::Heard>& kept) {
  ps_decoder_t* rec = recognizer(d);
  kept.emplace();
  kept->words = decode_words(rec, pcm, kept->entries);
  const Piece& heard = kept->words;
  const std::vector<std::string>& entries = kept->entries;
  auto pronunciation = [&](const std::string& entry) {
    std::string p;
    if (char* s = ps_lookup_word(rec, entry.c_str())) {
      p = s;
      std::free(s);
    }
    return p;
  };
  const bool script_hesitates = std::any_of(words.begin(), words.end(), [](const ScriptWord& w) { return is_hesitation(w.text); });
  std::vector<std::string> ref, hyp;
  std::vector<std::size_t> heard_index;  // hyp -> heard.words (hesitations the grammar has loops for left out)
  for (const auto& w : words) ref.push_back(join_ws(w.phones));
  for (std::size_t i = 0; i < heard.words.size(); ++i) {
    if (!script_hesitates && is_hesitation(heard.words[i].word)) continue;
    hyp.push_back(pronunciation(strip_variant(entries[i])));
    heard_index.push_back(i);
  }
  const EditPath path = edit_path(ref, hyp);
  if (double(path.matches) < cfg.min_words_found * double(words.size())) {
    log::debug("recognition heard {} of the script's {} words: not the script", path.matches, words.size());
    return std::nullopt;
  }
  // A heard word is proposed when recognition is confident of it and it does not lie in a stretch
  // the first round took for non-speech (recognition over the stretch alone heard no word there):
  // a cough heard as "if" within the line.
  const auto confident = [&](std::size_t j) {
    const TimedWord& w = heard.words[heard_index[j]];
    double in_noise = 0;
    for (auto [b, e] : first.non_speech) in_noise += std::max(0.0, std::min(e, w.end) - std::max(b, w.start));
    return w.confidence >= kMinHeardConfidence && in_noise < 0.5 * (w.end - w.start);
  };
  const auto heard_word = [&](std::size_t j) {
    ScriptWord s;
    s.text = heard.words[heard_index[j]].word;
    s.dict = entries[heard_index[j]];
    s.phones = split_ws(pronunciation(s.dict));
    ensure_word(d, s.dict, join_ws(s.phones));
    return s;
  };
  std::vector<ScriptWord> out;
  std::size_t next = 0;
  const auto insert_heard = [&](std::size_t upto) {
    for (; next < upto; ++next) {
      if (!confident(next)) continue;
      out.push_back(heard_word(next));
      out.back().unscripted = true;
    }
  };
  for (std::size_t i = 0; i < words.size(); ++i) {
    ScriptWord w = words[i];
    if (const long j = path.ref_to_hyp[i]; j >= 0) {
      const auto ju = static_cast<std::size_t>(j);
      insert_heard(ju);
      if (ref[i] != hyp[ju] && confident(ju)) w.heard_instead = heard_word(ju).dict;
      next = ju + 1;
    }
    out.push_back(std::move(w));
  }
  insert_heard(hyp.size());
  std::string said;
  for (const auto& w : out)
    said += (said.empty() ? "" : " ") + (w.unscripted ? "+" + w.text : w.text) +
            (w.heard_instead.empty() ? "" : "/" + strip_variant(w.heard_instead));
  log::debug("script against recognition ({} of {} words heard): {}", path.matches, words.size(), said);
  return out;
}

// A second round of the passes before a doubtful first round is kept or the script thrown away
// (transcript): every script word may be taken again or cut off after it (retakes), and, with
// `recognise`, the words recognition heard outside the script join the grammar (with_heard_words).
// It stands where it fits and the first round does not, or where its path scores better. Heard
// words the path took are speech outside the script, with their phones (the face says what is
// said); a script word replaced by one is not in the audio.
std::optional<SpeechEngine::Impl::TranscriptResult> SpeechEngine::Impl::second_round(
    Decoders& d, const std::vector<ScriptWord>& words, const std::vector<int16_t>& pcm, const TranscriptResult& first,
    bool recognise, std::vector<int>* frame_codebook, std::optional<TranscriptResult::Heard>& recognised) {
  if (words.empty()) return std::nullopt;
  std::vector<ScriptWord> script = words;
  if (recognise) {
    auto heard = with_heard_words(d, words, pcm, first, recognised);
    if (!heard) return std::nullopt;
    script = std::move(*heard);
  }
  for (auto& w : script) w.retakes = !w.unscripted;
  std::vector<int> codebook;  // the caller's only if this round stands
  TranscriptResult r = transcript(d, script, pcm, true, frame_codebook ? &codebook : nullptr, &first);
  // Its grammar holds the first round's, so a worse score means the beam lost the better path in
  // the larger grammar (seen on clean 8 kHz speech with retakes in the first round); and it must
  // not leave more of the speech unexplained (mfa_internalsil: 0.1/frame better, 26% -> 34%).
  const bool better =
      !fits(first) || (r.score_per_frame > first.score_per_frame && r.unaligned <= first.unaligned);
  log::debug("second round{}: {}fits, {:.1f}/frame (first {:.1f}), {:.0f}% unaligned (first {:.0f}%)",
             recognise ? " with recognition" : "", fits(r) ? "" : "not ", r.score_per_frame, first.score_per_frame,
             100 * r.unaligned, 100 * first.unaligned);
  if (!fits(r) || !better || r.piece.words.size() != r.words.size()) return std::nullopt;
  // Back to the script's words; what the path took of the heard ones is speech outside the script.
  std::vector<TimedWord> script_words;
  std::vector<UnscriptedSpeech> outside;
  for (std::size_t k = 0; k < r.words.size(); ++k) {
    const ScriptWord& w = r.words[k];
    TimedWord t = r.piece.words[k];
    if (w.outside_script() && t.in_audio)
      outside.push_back({t.start, t.end, w.unscripted ? w.text : strip_variant(w.heard_instead)});
    if (w.unscripted) continue;
    if (w.outside_script()) {
      t.in_audio = false;
      t.end = t.start;
    }
    script_words.push_back(t);
  }
  if (outside.empty() && r.retakes == 0) return std::nullopt;  // the path took nothing new: the first round stands
  r.piece.words = std::move(script_words);
  r.piece.unscripted = join_runs(d, pcm, std::move(r.piece.unscripted), std::move(outside));
  r.words = words;
  if (frame_codebook) *frame_codebook = std::move(codebook);
  return r;
}

// Whether a transcript alignment fits its audio (else the script does not match it).
bool SpeechEngine::Impl::fits(const TranscriptResult& tr) const {
  return tr.aligned && tr.gap <= cfg.mismatch_per_frame && tr.unaligned <= cfg.max_unaligned_speech &&
         tr.found >= cfg.min_words_found;
}
}  // namespace persona

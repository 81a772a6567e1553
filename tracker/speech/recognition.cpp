// Recognition (README "recognize"): the trigram LM's words with their posteriors, then their phones
// by state alignment within the recogniser's word spans.
#include <cstdlib>

#include "engine_impl.h"

namespace persona {
using namespace speech::detail;

// The recogniser's words in `pcm`; `entries`: their dictionary entries (pronunciation variants).
Piece SpeechEngine::Impl::decode_words(ps_decoder_t* ps, const std::vector<int16_t>& pcm,
                                       std::vector<std::string>& entries) {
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
std::vector<ScriptWord> SpeechEngine::Impl::script_of(Decoders& d, ps_decoder_t* ps, const Piece& heard,
                                                      const std::vector<std::string>& entries) {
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

Piece SpeechEngine::Impl::recognize(Decoders& d, const std::vector<int16_t>& pcm) {
  std::vector<std::string> entries;
  ps_decoder_t* ps = recognizer(d);
  Stopwatch clock;
  Piece out = decode_words(ps, pcm, entries);
  log::debug("recognition pass: {:.1f} ms", clock.lap_ms());
  return with_phones(d, std::move(out), entries, pcm);
}

// Recognised words (decode_words) with their phones, aligned to `pcm`; word times from the alignment.
Piece SpeechEngine::Impl::with_phones(Decoders& d, Piece out, const std::vector<std::string>& entries,
                                      const std::vector<int16_t>& pcm) {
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
}  // namespace persona

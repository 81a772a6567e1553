// Long audio (README "Long audio"): the script's word grammar in windows and its state alignment in
// pieces (align_long), the script anchored piece by piece by recognition (align_anchored), the
// threads, and the pieces merged back onto the clip's clock.
#include <cmath>
#include <tuple>

#include "engine_impl.h"

namespace persona {
using namespace speech::detail;

namespace {

// Long audio in transcript mode (align_long), on the 10-minute test (one CPU thread, x real time):
// word grammar windows of at most kWindowS (30 s: 0.012 of it, 20 s: 0.010, 10 s: 0.011), then
// state alignment in pieces of ~kPieceS cut at pauses (3 s: 0.019, 5 s: 0.020, 10 s: 0.024, 30 s:
// 0.032; its cost per frame grows with the piece's phones). Boundaries: 87.3% within 20 ms at
// 20 s / 3 s, 86.8% at 30 s / 5 s.
constexpr double kWindowS = 20.0;
constexpr double kPieceS = 3.0;

}  // namespace

// Audio longer than max_utterance_s: the word grammar runs in windows of at most kWindowS, the
// script is cut at pauses between its words into pieces of ~kPieceS, and the pieces are
// state-aligned in parallel. False when a window has no pause to cut at.
bool SpeechEngine::Impl::align_long(const AudioClip& clip, const std::vector<std::string>& text, AlignReport& rep,
                                    TranscriptResult& tr, std::vector<Utterance>& utts, std::vector<Piece>& pieces) {
  const double max_s = std::min(cfg.max_utterance_s, kWindowS);
  const double total = clip.duration();
  std::vector<ScriptWord> words;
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
      std::copy(sub.begin(), sub.begin() + static_cast<std::ptrdiff_t>(keep), words.begin() + static_cast<std::ptrdiff_t>(k0));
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
  // Each piece goes through the short clips' passes (transcript: the robust word grammar, speech
  // outside the script, the mismatch test, retakes), without recognition's second opinion: a piece
  // in doubt is judged with the file, and a script that does not fit it is anchored piece by piece
  // by recognition anyway (align_anchored). Their figures add up to the file's.
  std::vector<TranscriptResult> results(utts.size());
  pieces = run_pieces(clip, utts, [&](Decoders& d, const std::vector<int16_t>& pcm, std::size_t i) {
    const std::size_t w0 = cut_word[i], w1 = cut_word[i + 1];
    std::vector<ScriptWord> pw(words.begin() + static_cast<std::ptrdiff_t>(w0), words.begin() + static_cast<std::ptrdiff_t>(w1));
    for (auto& w : pw) {  // letter-to-sound and flite entries exist only in the first decoder's dictionary
      w.alts.clear();
      ensure_word(d, w.dict, join_ws(w.phones));
    }
    results[i] = transcript(d, pw, pcm, true, nullptr, nullptr, false);
    if (!results[i].aligned) fail(ErrorCode::internal, "a piece of the script could not be aligned");
    return std::move(results[i].piece);
  });
  // The file's figures: the gap over the pieces' frames (0 where a piece scored too well to need
  // the reference), the unaligned share over their time, the words found over the script.
  double gap = 0, unaligned = 0, all_frames = 0, found = 0;
  for (std::size_t i = 0; i < utts.size(); ++i) {
    const double frames_i = double(utts[i].end - utts[i].begin) / kSpeechRate / kFrame;
    gap += results[i].gap * frames_i;
    unaligned += results[i].unaligned * frames_i;
    all_frames += frames_i;
    found += results[i].found * double(cut_word[i + 1] - cut_word[i]);
    tr.referenced = tr.referenced || results[i].referenced;
    tr.adapted = tr.adapted || results[i].adapted;
  }
  tr.gap = all_frames > 0 ? gap / all_frames : 0.0;
  tr.unaligned = all_frames > 0 ? unaligned / all_frames : 0.0;
  tr.found = words.empty() ? 0.0 : found / double(words.size());
  log::info("aligned {:.0f} s of audio to its script in {} pieces cut at pauses", total, utts.size());
  return true;
}

// Long audio whose script the word grammar could not follow (align_long): the audio is cut at
// pauses, the words recognised in each piece anchor the script's words to it (split_script), and
// each piece is aligned to its slice. A piece whose slice does not fit keeps its recognition, and
// says so: a local mismatch costs only its own pieces.
Alignment SpeechEngine::Impl::align_anchored(const AudioClip& clip, const std::vector<std::string>& words,
                                             AlignReport& rep) {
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

// Whether any 10 ms frame of [b, e) is louder than VAD's absolute floor: digital silence makes
// the decoders hallucinate words (CMN on zeros), so such pieces are not decoded at all.
bool SpeechEngine::Impl::audible(const AudioClip& clip, std::size_t b, std::size_t e) {
  const double floor_db = VadConfig{}.min_speech_db;
  for (std::size_t f = b; f < e; f += 160) {
    double acc = 0;
    const std::size_t fe = std::min(e, f + 160);
    for (std::size_t k = f; k < fe; ++k) acc += double(clip.samples[k]) * clip.samples[k];
    if (10.0 * std::log10(acc / double(fe - f) + 1e-12) > floor_db) return true;
  }
  return false;
}

// Threads for n items: SpeechConfig::threads (0: one per core), at most n, at least 1.
unsigned SpeechEngine::Impl::threads_for(std::size_t n) const {
  const unsigned t = cfg.threads ? cfg.threads : std::max(1u, std::thread::hardware_concurrency());
  return static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(t, n)));
}

// Pieces -> one Alignment on the clip's clock: offsets, silence in the gaps, contiguous phones.
Alignment SpeechEngine::Impl::merge(const AudioClip& clip, const std::vector<Utterance>& utts,
                                    std::vector<Piece>& pieces) const {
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
      w.start = std::min(w.start + off, total);  // a word left out at the very end: start == end
      w.end = std::min(w.end + off, total);
      a.words.push_back(w);
    }
    for (auto u : pieces[i].unscripted) {
      u.start = std::min(u.start + off, total);
      u.end = std::min(u.end + off, total);
      a.unscripted.push_back(u);
    }
  }
  if (total > t + 1e-9) push_phone({"SIL", t, total});
  return a;
}

Alignment SpeechEngine::Impl::silence(const AudioClip& clip) const {
  Alignment a;
  a.phones.push_back({"SIL", 0.0, clip.duration()});
  return a;
}

std::vector<Utterance> SpeechEngine::Impl::pieces_of(const AudioClip& clip) const {
  // Alignment frames are int16 and memory grows with length: keep every piece short.
  return split_for_decoding(clip, std::min(cfg.max_utterance_s, 120.0));
}
}  // namespace persona

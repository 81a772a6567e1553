// The public SpeechEngine: the three modes, speaker profiles and start-up, on SpeechEngine::Impl
// (engine_impl.h), whose parts live in files named for them.
#include <sphinxbase/err.h>

#include <cstdarg>
#include <cstdlib>

#include "engine_impl.h"

namespace persona {
namespace fs = std::filesystem;
using namespace speech::detail;

namespace {

void ps_log(void*, err_lvl_t, const char* fmt, ...) {
  // PocketSphinx's chatter goes to debug; persona reports failures itself.
  if (!log_enabled(LogLevel::trace)) return;
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, ap);
  va_end(ap);
  std::string_view s(buf);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  if (!s.empty()) log::trace("pocketsphinx: {}", s);
}

}  // namespace

fs::path default_model_dir() {
  if (const char* env = std::getenv("PERSONA_POCKETSPHINX_MODEL_DIR"); env && *env) return env;
  return PERSONA_POCKETSPHINX_MODEL_DIR;
}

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
      Alignment a = impl_->silence(clip);
      a.script_matched = false;
      return a;
    }
    Impl::TranscriptResult tr;
    std::vector<Utterance> utts;
    std::vector<Piece> pieces;
    std::optional<Piece> recognised;  // the fallback's words and phones, where the passes recognised the line
    if (clip.duration() > impl_->cfg.max_utterance_s) {
      const bool cut = impl_->align_long(clip, words, rep, tr, utts, pieces);
      if (!cut || !impl_->fits(tr)) {
        // The script does not fit the whole audio, or the audio has no pause to cut it at: find
        // where it does fit, piece by piece.
        log::info("transcript: the word grammar {} the whole {:.0f} s ({}aligned, {:.1f}/frame, gap {:.1f}, {:.0f}% "
                  "unaligned); anchoring the script piece by piece", cut ? "does not fit" : "cannot cut",
                  clip.duration(), tr.aligned ? "" : "not ", tr.score_per_frame, tr.gap, 100 * tr.unaligned);
        Alignment a = impl_->align_anchored(clip, words, rep);
        a.script_matched = rep.route != "recognition";
        return a;
      }
    } else {
      utts.push_back(Utterance{0, clip.samples.size()});
      pieces = impl_->run_pieces(clip, utts, [&](Decoders& d, const std::vector<int16_t>& pcm, std::size_t) {
        auto sw = impl_->prepare(d, words, &rep);
        if (sw.empty()) fail(ErrorCode::invalid_argument, "no word of the script can be pronounced");
        tr = impl_->transcript(d, std::move(sw), pcm, true);
        if (!impl_->fits(tr) && tr.heard) recognised = impl_->with_phones(d, std::move(tr.heard->words), tr.heard->entries, pcm);
        return tr.piece;
      });
    }
    rep.score_gap_per_frame = tr.gap;
    rep.score_per_frame = tr.score_per_frame;
    rep.reference_scored = tr.referenced;
    rep.unaligned_speech = tr.unaligned;
    rep.words_found = tr.found;
    rep.adapted_to_line = tr.adapted;
    rep.route = tr.route;
    if (!impl_->fits(tr)) {
      rep.script_mismatch = true;
      rep.used_recognition = true;
      std::string msg = tr.aligned
                            ? fmt::format("the script does not match the audio (alignment scores {:.0f}/frame below free "
                                          "phone decoding, {:.0f}% of the speech left unaligned, {:.0f}% of the "
                                          "script's words found); using recognition instead",
                                          tr.gap, 100 * tr.unaligned, 100 * tr.found)
                            : std::string("the script cannot be aligned to the audio; using recognition instead");
      log::warn("{}", msg);
      rep.warnings.push_back(msg);
      rep.route = "recognition";
      if (recognised) {  // the second round recognised the whole line already
        pieces = {std::move(*recognised)};
        Alignment a = impl_->merge(clip, utts, pieces);
        a.script_matched = false;
        return a;
      }
      auto r = recognize(clip);
      if (!r) throw Exception(r.error());
      r->script_matched = false;
      return std::move(r.value());
    }
    Alignment a = impl_->merge(clip, utts, pieces);
    a.script_matched = true;
    if (tr.adapted)
      log::info("the script fits only with the acoustic model adapted to this line's voice ({:.1f}/frame below free "
                "phone decoding adapted so)", tr.gap);
    for (const auto& w : a.words)
      if (!w.in_audio) log::info("script word '{}' not found in the audio (near {:.2f} s)", w.word, w.start);
    for (const auto& u : a.unscripted)
      log::info("speech outside the script at {:.2f}-{:.2f} s: '{}'", u.start, u.end, u.heard);
    return a;
  });
}

}  // namespace persona

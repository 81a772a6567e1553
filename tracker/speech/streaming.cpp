// AudioStream (streaming.h): soxr in streaming mode, PocketSphinx fed chunk by chunk (the script's
// phone grammar, or free phone decoding), utterances cut at pauses and at a length limit, and the
// frames stepped by StreamFrames as the look-ahead comes in.
#include "persona/tracker/streaming.h"

#include <soxr.h>
#include <sphinxbase/fsg_model.h>
#include <sphinxbase/glist.h>

#include <algorithm>
#include <cmath>

#include "engine_impl.h"
#include "stream_frames.h"

namespace persona {
using namespace speech::detail;

namespace {

const char* const kStreamSearch = "persona-stream";
constexpr std::size_t kSamplesPerFrame = 160;  // one PocketSphinx frame at 16 kHz
// The script's phone grammar holds this many words after the last firm one: an utterance (at most
// max_utterance_s) holds far fewer, and the grammar stays small however long the script.
constexpr std::size_t kGrammarWords = 60;
// An utterance cut in a pause keeps this much of the pause before the next one's speech.
constexpr double kPauseKeptS = 0.15;
constexpr int kWarmFrames = 100;
// A script word the actor does not say is skipped at this cost: only when the audio leaves no
// doubt (the offline robust grammar's, transcript_align.cpp). Without it one unspoken word's phones
// were forced in somewhere and 29% of the line's boundaries stayed within 20 ms.
constexpr double kSkipP = 1e-20;

struct SoxrDelete {
  void operator()(soxr_t s) const { soxr_delete(s); }
};

// One segment of the decoder's best path, in the utterance's frames.
struct PathSegment {
  std::string phone;  // CMU phone or SIL
  bool script_phone = false;  // a phone of the script's grammar (counted in order)
  int first = 0, last = 0;    // frames, inclusive
};

}  // namespace

struct AudioStream::Impl {
  StreamingConfig config;
  double boundary_offset_s = 0.0;
  std::unique_ptr<Decoders> decoders;  // this stream's own
  std::vector<ScriptWord> script;
  std::size_t next_word = 0;  // the first script word not yet firm
  // The current utterance's grammar: the script word of each of its phones (empty: phone decoding).
  std::vector<std::size_t> grammar_word;
  std::size_t grammar_end = 0;  // the word after its last

  int rate = 0, channels = 0;  // fixed by the first samples
  std::uint64_t input_frames = 0;
  std::unique_ptr<std::remove_pointer_t<soxr_t>, SoxrDelete> soxr;
  std::vector<float> resampled;

  std::uint64_t samples = 0;     // 16 kHz samples so far
  std::uint64_t utt_begin = 0;   // where the current utterance starts, in those
  std::vector<int16_t> utt_pcm;  // its audio so far
  bool finished = false;
  bool warmed = false;  // the first second was decoded again with the cepstral mean it gave

  std::optional<speech::StreamFrames> frames;
  std::vector<FaceState> pending;

  ps_decoder_t* ps() const { return decoders->aligner.get(); }
  double seconds(std::uint64_t sample) const { return static_cast<double>(sample) / kSpeechRate; }

  void start_utterance();
  std::vector<PathSegment> path() const;
  struct PathWord {
    std::size_t word = 0;    // the script word of a script phone on the path
    bool ends_word = false;  // its last phone
  };
  std::vector<PathWord> parse(const std::vector<PathSegment>& segs) const;
  void decode(const std::vector<float>& mono16);
  bool cut_if_due(bool at_end);
  void cut_here();
  void firm_up_to(const std::vector<PathSegment>& segs, int cut);
  void restart_utterance();
  void advance_frames(bool finishing);
  std::vector<TimedPhone> timed(const std::vector<PathSegment>& segs, int end_frame) const;
  void resample(const float* mono, std::size_t n, bool flush);
};

// A fresh utterance at utt_begin: the script's grammar from next_word on, or free phone decoding
// once the script is spoken.
void AudioStream::Impl::start_utterance() {
  ps_decoder_t* d = ps();
  grammar_word.clear();
  if (next_word < script.size()) {
    logmath_t* lmath = ps_get_logmath(d);
    const std::size_t last = std::min(script.size(), next_word + kGrammarWords);
    grammar_end = last;
    std::size_t n_phones = 0;
    for (std::size_t k = next_word; k < last; ++k) n_phones += script[k].phones.size();
    fsg_model_t* fsg = fsg_model_init(kStreamSearch, lmath, 1.0f, static_cast<int>(n_phones + 2 * (last - next_word) + 2));
    const int32 half = logmath_log(lmath, 0.5);
    const int sil = fsg_model_word_add(fsg, "<sil>");
    int state = 0;
    auto optional_silence = [&] {
      fsg_model_trans_add(fsg, state, state + 1, half, sil);
      fsg_model_null_trans_add(fsg, state, state + 1, half);
      ++state;
    };
    const int32 skip = logmath_log(lmath, kSkipP);
    optional_silence();
    for (std::size_t k = next_word; k < last; ++k) {
      const int word_start = state;
      for (const auto& p : script[k].phones) {
        fsg_model_trans_add(fsg, state, state + 1, 0, fsg_model_word_add(fsg, ("ph-" + lower(p)).c_str()));
        ++state;
        grammar_word.push_back(k);
      }
      fsg_model_null_trans_add(fsg, word_start, state, skip);
      optional_silence();
    }
    fsg->start_state = 0;
    fsg->final_state = state;
    // Skips and optional silences chain: PocketSphinx follows one null transition at a time.
    glist_free(fsg_model_null_trans_closure(fsg, nullptr));
    ps_unset_search(d, kStreamSearch);
    if (ps_set_fsg(d, kStreamSearch, fsg) < 0 || ps_set_search(d, kStreamSearch) < 0)
      fail(ErrorCode::internal, "PocketSphinx rejected the script's phone grammar", "streaming");
  } else if (ps_set_search(d, kPhoneSearch) < 0) {
    fail(ErrorCode::internal, "phone search missing", "streaming");
  }
  // A stream per utterance: PocketSphinx numbers a path's frames from its stream's start. The
  // cepstral mean carries over (it is the feature module's, not the stream's).
  if (ps_start_stream(d) < 0 || ps_start_utt(d) < 0)
    fail(ErrorCode::internal, "PocketSphinx could not start an utterance", "streaming");
}

// The best path so far (the partial hypothesis).
std::vector<PathSegment> AudioStream::Impl::path() const {
  std::vector<PathSegment> out;
  int32 score = 0;
  if (!ps_get_hyp(ps(), &score)) return out;
  for (ps_seg_t* seg = ps_seg_iter(ps()); seg; seg = ps_seg_next(seg)) {
    const std::string w = ps_seg_word(seg);
    int sf = 0, ef = 0;
    ps_seg_frames(seg, &sf, &ef);
    if (ef < sf) continue;
    PathSegment s{"SIL", false, sf, ef};
    if (w.rfind("ph-", 0) == 0) {
      s.phone = w.substr(3);
      for (auto& c : s.phone) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      s.script_phone = true;
    } else if (auto idx = phone_index(w)) {
      s.phone = std::string(*idx == kSilence ? "SIL" : kPhoneNames[*idx]);
    } else if (w != "<sil>" && !is_filler(w)) {
      continue;
    }
    out.push_back(std::move(s));
  }
  return out;
}

// The phone words are shared by every script word ("ph-ah" in each), so which word a phone on the
// path belongs to is found again: the path runs through the grammar's words in order, each whole or
// skipped and the last perhaps cut short; of the parses, the one with the fewest skips.
std::vector<AudioStream::Impl::PathWord> AudioStream::Impl::parse(const std::vector<PathSegment>& segs) const {
  std::vector<std::size_t> at;  // the script phones' segments
  for (std::size_t i = 0; i < segs.size(); ++i)
    if (segs[i].script_phone) at.push_back(i);
  const std::size_t n = at.size(), first = next_word, words = grammar_end - next_word;
  constexpr int kNone = 1 << 28;
  // fewest(i, k): the fewest skips that parse the script phones from i on, starting at word first + k.
  std::vector<int> table((n + 1) * (words + 1), kNone);
  const auto fewest = [&](std::size_t i, std::size_t k) -> int& { return table[i * (words + 1) + k]; };
  const auto whole = [&](std::size_t i, std::size_t k) {  // the phones from i hold word first + k
    const auto& ph = script[first + k].phones;
    if (i + ph.size() > n) return false;
    for (std::size_t j = 0; j < ph.size(); ++j)
      if (segs[at[i + j]].phone != ph[j]) return false;
    return true;
  };
  const auto cut_short = [&](std::size_t i, std::size_t k) {  // the phones from i begin word first + k
    const auto& ph = script[first + k].phones;
    if (n - i >= ph.size()) return false;
    for (std::size_t j = 0; i + j < n; ++j)
      if (segs[at[i + j]].phone != ph[j]) return false;
    return true;
  };
  for (std::size_t k = 0; k <= words; ++k) fewest(n, k) = 0;
  for (std::size_t i = n; i-- > 0;) {
    for (std::size_t k = words; k-- > 0;) {
      int best = std::min(kNone, fewest(i, k + 1) + 1);
      if (whole(i, k)) best = std::min(best, fewest(i + script[first + k].phones.size(), k + 1));
      if (cut_short(i, k)) best = 0;
      fewest(i, k) = best;
    }
  }
  std::vector<PathWord> out(segs.size());
  std::size_t i = 0, k = 0;
  while (i < n && k < words) {
    const std::size_t len = script[first + k].phones.size();
    const bool take = cut_short(i, k) || (whole(i, k) && fewest(i + len, k + 1) <= fewest(i, k + 1) + 1);
    if (!take) {
      ++k;  // skipped
      continue;
    }
    for (std::size_t j = 0; j < len && i < n; ++j, ++i) out[at[i]] = {first + k, j + 1 == len};
    ++k;
  }
  if (i < n) {
    // No parse (the path is not the grammar's, which it always is): phones in grammar order.
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t g = std::min(j, grammar_word.size() - 1);
      out[at[j]] = {grammar_word[g], j + 1 >= grammar_word.size() || grammar_word[j + 1] != grammar_word[g]};
    }
  }
  return out;
}

// Segments ending by `end_frame` (exclusive) on the stream's clock.
std::vector<TimedPhone> AudioStream::Impl::timed(const std::vector<PathSegment>& segs, int end_frame) const {
  std::vector<TimedPhone> out;
  const double origin = seconds(utt_begin) + boundary_offset_s;
  for (const PathSegment& s : segs) {
    if (s.first >= end_frame) break;
    out.push_back({s.phone, origin + s.first * kFrame, origin + (std::min(s.last + 1, end_frame)) * kFrame});
  }
  return out;
}

// Ends the utterance at a pause, at the length limit, once the script is spoken, or (at_end) at the
// stream's end; the phones before the cut become firm and the next utterance decodes the audio after it.
bool AudioStream::Impl::cut_if_due(bool at_end) {
  std::vector<PathSegment> segs = path();
  const int n_frames = static_cast<int>(utt_pcm.size() / kSamplesPerFrame);
  if (at_end) {
    // The final path holds the frames the front end still held back; the partial one is the fallback.
    ps_end_utt(ps());
    if (auto final_path = path(); !final_path.empty()) segs = std::move(final_path);
    frames->add_firm(timed(segs, std::numeric_limits<int>::max()));
    frames->set_tentative({});
    return false;
  }
  if (!warmed && n_frames >= kWarmFrames) {
    // The cepstral mean starts from the model's default and is updated at an utterance's end: the
    // first second is decoded again once, with the mean it gave (free phones: 61% PER without).
    warmed = true;
    ps_end_utt(ps());
    restart_utterance();
    return true;
  }
  const double tail_s = segs.empty() ? 0.0 : (segs.back().last + 1 - segs.back().first) * kFrame;
  const bool speech_before_tail =
      std::any_of(segs.begin(), segs.end() - (segs.empty() ? 0 : 1), [](const PathSegment& x) { return x.phone != "SIL"; });
  const bool pause = !segs.empty() && segs.back().phone == "SIL" && speech_before_tail && tail_s >= config.pause_s;
  const bool too_long = n_frames * kFrame >= config.max_utterance_s;
  // The script can only be done once its last word's last phone is on the path: until then the
  // path is not parsed (that happens on every push).
  const bool may_be_done =
      !grammar_word.empty() && grammar_end == script.size() &&
      std::any_of(segs.begin(), segs.end() - (segs.empty() ? 0 : 1), [&](const PathSegment& x) {
        return x.script_phone && x.phone == script.back().phones.back();
      });
  if (!pause && !too_long && !may_be_done) {
    frames->set_tentative(timed(segs, std::numeric_limits<int>::max()));
    return false;
  }
  // The last whole unit on the path: a script word whose phones are all there with something after
  // them, or (phone decoding) any phone but the last segment.
  int whole_end = 0;  // frame after it
  std::size_t whole_words = 0;
  const std::vector<PathWord> words = grammar_word.empty() ? std::vector<PathWord>{} : parse(segs);
  for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
    const PathSegment& x = segs[i];
    if (grammar_word.empty()) {
      whole_end = x.last + 1;
    } else if (x.script_phone && words[i].ends_word) {
      whole_end = x.last + 1;
      whole_words = words[i].word + 1 - next_word;  // the words it skipped before it are done too
    }
  }
  const bool script_done = !grammar_word.empty() && next_word + whole_words == script.size();
  // The script is spoken and something follows it: the rest is decoded phone by phone.
  const bool past_script = script_done && n_frames > whole_end + 10;
  if (!pause && !too_long && !past_script) {
    frames->set_tentative(timed(segs, std::numeric_limits<int>::max()));
    return false;
  }
  int cut = whole_end;
  if (pause) {
    cut = std::max(whole_end, segs.back().last + 1 - static_cast<int>(std::lround(kPauseKeptS / kFrame)));
  } else if (too_long && cut == 0) {
    // No whole unit in the whole utterance (a long noise or silence): all of it is firm.
    cut = segs.empty() ? n_frames : std::max(segs.back().first, 1);
  }
  cut = std::clamp(cut, 1, std::max(n_frames, 1));
  next_word += whole_words;
  ps_end_utt(ps());
  firm_up_to(segs, cut);
  restart_utterance();
  return true;
}

// The path's phones before frame `cut` of the utterance become firm (silence to the cut), and the
// utterance's audio before it is dropped.
void AudioStream::Impl::firm_up_to(const std::vector<PathSegment>& segs, int cut) {
  std::vector<TimedPhone> firm = timed(segs, cut);
  const double cut_s = seconds(utt_begin) + boundary_offset_s + cut * kFrame;
  firm.push_back({"SIL", firm.empty() ? cut_s : firm.back().end, cut_s});  // to the cut (nothing if it ends there)
  frames->add_firm(firm);
  frames->set_tentative({});
  const std::size_t cut_samples = std::min(utt_pcm.size(), static_cast<std::size_t>(cut) * kSamplesPerFrame);
  utt_pcm.erase(utt_pcm.begin(), utt_pcm.begin() + static_cast<std::ptrdiff_t>(cut_samples));
  utt_begin += cut_samples;
}

// A new utterance (start_utterance) over the audio the last one left.
void AudioStream::Impl::restart_utterance() {
  start_utterance();
  if (!utt_pcm.empty() && ps_process_raw(ps(), utt_pcm.data(), utt_pcm.size(), FALSE, FALSE) < 0)
    fail(ErrorCode::internal, "PocketSphinx failed on the audio", "streaming");
}

// Ends the utterance where the audio has reached (a new line): all of its path becomes firm.
void AudioStream::Impl::cut_here() {
  std::vector<PathSegment> segs = path();
  ps_end_utt(ps());
  if (auto final_path = path(); !final_path.empty()) segs = std::move(final_path);
  firm_up_to(segs, static_cast<int>(utt_pcm.size() / kSamplesPerFrame));
}

// The frames due now (none when the caller does not take them).
void AudioStream::Impl::advance_frames(bool finishing) {
  if (!config.solve_frames) return;
  auto due = frames->advance(seconds(samples), finishing);
  if (!due) throw Exception(due.error());
  pending.insert(pending.end(), due->begin(), due->end());
}

void AudioStream::Impl::decode(const std::vector<float>& mono16) {
  if (mono16.empty()) return;
  std::vector<int16_t> pcm(mono16.size());
  for (std::size_t i = 0; i < pcm.size(); ++i)
    pcm[i] = static_cast<int16_t>(std::lrint(std::clamp(mono16[i], -1.0f, 1.0f) * 32767.0f));
  samples += pcm.size();
  utt_pcm.insert(utt_pcm.end(), pcm.begin(), pcm.end());
  if (ps_process_raw(ps(), pcm.data(), pcm.size(), FALSE, FALSE) < 0)
    fail(ErrorCode::internal, "PocketSphinx failed on the audio", "streaming");
  // A cut decodes the audio after it again, which may hold a further cut; each one moves on.
  for (int guard = 0; guard < 100 && cut_if_due(false); ++guard) {
  }
}

// Mono samples at `rate` through soxr into `resampled` (16 kHz); `flush` drains its filter.
void AudioStream::Impl::resample(const float* mono, std::size_t n, bool flush) {
  resampled.clear();
  if (!soxr) {
    resampled.assign(mono, mono + n);
    return;
  }
  std::vector<float> block(static_cast<std::size_t>(std::ceil(double(n) * kSpeechRate / rate)) + 256);
  for (;;) {
    std::size_t used = 0, made = 0;
    if (soxr_error_t err = soxr_process(soxr.get(), flush ? nullptr : mono, flush ? 0 : n, &used, block.data(),
                                        block.size(), &made))
      fail(ErrorCode::internal, std::string("soxr: ") + err, "streaming");
    resampled.insert(resampled.end(), block.begin(), block.begin() + static_cast<std::ptrdiff_t>(made));
    if (!flush) {
      mono += used;
      n -= used;
      if (n == 0 && made < block.size()) return;
    } else if (made == 0) {
      return;
    }
  }
}

AudioStream::AudioStream(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
AudioStream::AudioStream(AudioStream&&) noexcept = default;
AudioStream& AudioStream::operator=(AudioStream&&) noexcept = default;
AudioStream::~AudioStream() = default;

Result<AudioStream> AudioStream::create(SpeechEngine& speech, const animation::PhonemeMap& map,
                                        const StreamingConfig& config) {
  return capture([&]() -> AudioStream {
    if (!(config.lookahead_s >= 0.0 && config.lookahead_s <= 5.0))
      fail(ErrorCode::invalid_argument, "lookahead_s must be in [0, 5] s", "streaming");
    if (!(config.pause_s >= 0.05 && config.pause_s <= 5.0))
      fail(ErrorCode::invalid_argument, "pause_s must be in [0.05, 5] s", "streaming");
    if (!(config.max_utterance_s >= 2.0 && config.max_utterance_s <= 60.0))
      fail(ErrorCode::invalid_argument, "max_utterance_s must be in [2, 60] s", "streaming");
    auto impl = std::make_unique<Impl>();
    impl->config = config;
    auto frames = speech::StreamFrames::create(map, config.animation, config.lookahead_s);
    if (!frames) throw Exception(frames.error());
    impl->frames.emplace(std::move(*frames));
    SpeechEngine::Impl& engine = *speech.impl_;
    impl->boundary_offset_s = engine.cfg.boundary_offset_s;
    impl->decoders = engine.make_decoders();
    impl->decoders->grammar.reset();  // the stream needs the aligner (phone grammar, allphone) alone
    if (!config.script.empty()) {
      const std::vector<std::string> words = normalize_text(config.script);
      impl->script = engine.prepare(*impl->decoders, words, nullptr);
      if (impl->script.empty()) fail(ErrorCode::invalid_argument, "no word of the script can be pronounced", "streaming");
    }
    impl->start_utterance();
    return AudioStream(std::move(impl));
  });
}

Result<void> AudioStream::push(std::span<const float> interleaved, int rate, int channels) {
  Impl& s = *impl_;
  if (s.finished) return Error{ErrorCode::invalid_argument, "the stream is finished", "streaming"};
  if (rate < 8000 || rate > 192000)
    return Error{ErrorCode::invalid_argument, "the sample rate must be 8-192 kHz, not " + std::to_string(rate), "streaming"};
  if (channels < 1 || channels > 8)
    return Error{ErrorCode::invalid_argument, "the channel count must be 1-8, not " + std::to_string(channels), "streaming"};
  if (s.rate != 0 && (rate != s.rate || channels != s.channels))
    return Error{ErrorCode::invalid_argument,
                 fmt::format("the stream is {} Hz, {} channels; {} Hz, {} channels cannot follow", s.rate, s.channels,
                             rate, channels),
                 "streaming"};
  if (interleaved.size() % static_cast<std::size_t>(channels) != 0)
    return Error{ErrorCode::invalid_data, "the samples are not whole frames of the channel count", "streaming"};
  for (std::size_t i = 0; i < interleaved.size(); ++i)
    if (!std::isfinite(interleaved[i]))
      return Error{ErrorCode::invalid_data, "sample " + std::to_string(i) + " of the push is not finite", "streaming"};
  if (interleaved.empty()) return {};
  return capture([&] {
    if (s.rate == 0) {
      if (rate != kSpeechRate) {
        soxr_error_t err = nullptr;
        const soxr_quality_spec_t q = soxr_quality_spec(SOXR_HQ, 0);
        const soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
        // The offline conversion's filter (HQ, linear phase) in smaller DFT blocks: what soxr holds
        // back of a 10 ms push drops from 115 to 52 ms at 8 kHz, 37 to 15 ms at 48 kHz.
        soxr_runtime_spec_t runtime = soxr_runtime_spec(1);
        runtime.log2_large_dft_size = 10;
        s.soxr.reset(soxr_create(rate, kSpeechRate, 1, &err, &io, &q, &runtime));
        if (err || !s.soxr) fail(ErrorCode::internal, std::string("soxr: ") + (err ? err : "create failed"), "streaming");
      }
      s.rate = rate;
      s.channels = channels;
    }
    const std::size_t n = interleaved.size() / static_cast<std::size_t>(channels);
    std::vector<float> mono(n);
    for (std::size_t i = 0; i < n; ++i) {
      float acc = 0.0f;
      for (int c = 0; c < channels; ++c) acc += interleaved[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)];
      mono[i] = acc / static_cast<float>(channels);
    }
    s.input_frames += n;
    s.resample(mono.data(), n, false);
    s.decode(s.resampled);
    s.advance_frames(false);
  });
}

std::vector<FaceState> AudioStream::take_frames() { return std::exchange(impl_->pending, {}); }

Result<void> AudioStream::finish() {
  Impl& s = *impl_;
  if (s.finished) return {};
  return capture([&] {
    s.finished = true;
    s.resample(nullptr, 0, true);
    // The resampler's output can differ from the exact ratio by a sample or two: pin it, as load_audio does.
    if (s.rate != 0) {
      const auto want = static_cast<std::uint64_t>(std::llround(double(s.input_frames) * kSpeechRate / s.rate));
      const std::uint64_t have = s.samples + s.resampled.size();
      if (want > have) s.resampled.resize(s.resampled.size() + (want - have), 0.0f);
      else s.resampled.resize(s.resampled.size() - std::min<std::uint64_t>(have - want, s.resampled.size()));
    }
    s.decode(s.resampled);
    s.cut_if_due(true);
    s.advance_frames(true);
  });
}

std::optional<face::PhonemeTarget> AudioStream::phoneme_target(double time_s) const {
  const Impl& s = *impl_;
  const double end = s.seconds(s.samples);
  if (!(time_s >= 0.0) || (s.finished ? time_s > end : time_s + s.config.lookahead_s > end)) return std::nullopt;
  auto target = s.frames->phoneme_target(time_s, end, s.finished);
  if (!target) {
    log::warn("streaming: no phoneme target at {:.3f} s: {}", time_s, target.error().describe());
    return std::nullopt;
  }
  return std::move(*target);
}

double AudioStream::audio_seconds() const { return impl_->seconds(impl_->samples); }

Alignment AudioStream::alignment() const {
  Alignment a;
  a.phones = impl_->frames->phones();
  return a;
}

std::vector<TimedPhone> AudioStream::recent_phones(double seconds) const {
  return impl_->frames->phones(audio_seconds() - std::max(0.0, seconds));
}

Result<void> AudioStream::set_script(SpeechEngine& speech, const std::string& script) {
  Impl& s = *impl_;
  if (s.finished) return Error{ErrorCode::invalid_argument, "the stream is finished", "streaming"};
  return capture([&] {
    // The utterance ends first: PocketSphinx takes new words into its dictionary between utterances.
    s.cut_here();
    std::vector<ScriptWord> words;
    std::optional<Error> refused;
    if (!script.empty()) {
      words = speech.impl_->prepare(*s.decoders, normalize_text(script), nullptr);
      if (words.empty()) refused = Error{ErrorCode::invalid_argument, "no word of the script can be pronounced", "streaming"};
    }
    if (!refused) {
      s.script = std::move(words);
      s.next_word = 0;
      s.config.script = script;
    }
    s.restart_utterance();  // what is left of a PocketSphinx frame
    if (refused) throw Exception(*refused);
  });
}

}  // namespace persona

// The engine's speaker profiles: learned from a speaker's scripted lines (the features of their
// aligned frames, into adaptation.cpp's MLLR estimator) and applied to each thread's recogniser.
#include <sphinxbase/ckd_alloc.h>
#include <sphinxbase/fe.h>
#include <sphinxbase/feat.h>

#include <cstdio>

#include <unistd.h>

#include "engine_impl.h"

namespace persona {
namespace fs = std::filesystem;
using namespace speech::detail;

namespace {

// Speaker learning: frames of pseudo-data at "no change" that shrink a transform learned from
// little speech (a line is ~300 frames).
constexpr double kSpeakerPriorFrames = 200.0;
// Adapting to one line (adapted_to_line): less shrinking, since the line is all there is. On
// speech-dev's creaky line (664 frames), 200 moved the gap to free phone decoding from 16.6 to
// 15.2/frame in one pass and 14.3 in two (15.2 again in three); 50 to 13.7 in one (13.3 in two),
// 20 to 13.0.
constexpr double kLinePriorFrames = 50.0;

}  // namespace

// Brings a thread's decoders to the speaker transform set_speaker chose. Only the recogniser is
// adapted (on the aligners a profile moved boundaries the wrong way, docs/speech.md); one made
// later gets d.speaker when it is made.
void SpeechEngine::Impl::sync_speaker(Decoders& d) {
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

// The features PocketSphinx scores (cepstra, CMN, deltas; the model's streams concatenated), per frame.
std::vector<float> SpeechEngine::Impl::features(ps_decoder_t* ps, const std::vector<int16_t>& pcm, std::size_t dims,
                                                int& n_frames) {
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
bool SpeechEngine::Impl::set_transform(ps_decoder_t* ps, const std::string& text) {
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

// A line of a voice the model scores badly throughout (speech-dev's creaky "montreal forced
// aligner": 16.6/frame below free phone decoding, over the 15 the mismatch test allows; the model's
// Gaussians are far from this voice, not the script from the audio) is aligned again with the
// aligner and the word grammar adapted to it: one MLLR pass from its own state alignment
// (`frame_codebook`, replaced by the adapted alignment's where it stands), as a speaker profile
// learns from a speaker's lines. Adaptation fits whatever script it is given, another line's too,
// so the adapted alignment stands only where it fits with every word of the script found: a script
// whose words the adapted model still skips is not made to fit by it (without that rule, 2 of
// speech-dev's 112 wrong-script trials fitted adapted, with 67% and 83% of their words found). The
// transform is taken off before returning.
std::optional<SpeechEngine::Impl::TranscriptResult> SpeechEngine::Impl::adapted_to_line(
    Decoders& d, const std::vector<ScriptWord>& script, const std::vector<int16_t>& pcm,
    std::vector<int>& frame_codebook) {
  const speech::GaussianCodebooks* g = ptm_codebooks();
  if (!g || script.empty()) return std::nullopt;
  speech::MllrEstimator est(*g);
  add_aligned_frames(d, pcm, frame_codebook, est);
  if (est.frames() == 0) return std::nullopt;
  const std::string transform = est.solve(kLinePriorFrames, true);
  ps_decoder_t* const adapted[] = {d.aligner.get(), d.grammar.get()};
  // Marked before the transform goes on: decoders left with it (a throw below, or a transform that
  // cannot be taken off) are dropped when given back (give).
  d.line_adapted = true;
  for (ps_decoder_t* ps : adapted)
    if (ps && !set_transform(ps, transform)) fail(ErrorCode::internal, "cannot adapt the aligner to the line");
  std::vector<int> codebook;
  TranscriptResult r = transcript(d, script, pcm, true, &codebook, nullptr, false);
  const std::string identity = speech::MllrEstimator::identity(*g);
  for (ps_decoder_t* ps : adapted)
    if (ps && !set_transform(ps, identity)) fail(ErrorCode::internal, "cannot take the line's adaptation off the aligner");
  d.line_adapted = false;
  const bool stands = fits(r) && r.found >= 1.0;
  log::debug("adapted to the line ({:.0f} frames): {}fits, {:.1f}/frame below free phone decoding, {:.0f}% unaligned, "
             "{:.0f}% of the words found{}", est.frames(), fits(r) ? "" : "not ", r.gap, 100 * r.unaligned,
             100 * r.found, stands ? "" : "; not taken");
  if (!stands) return std::nullopt;
  r.adapted = true;
  frame_codebook = std::move(codebook);
  return r;
}

// The features of a line's aligned frames, each to the codebook of its base phone (`frame_codebook`
// from align_states; -1 in silence).
void SpeechEngine::Impl::add_aligned_frames(Decoders& d, const std::vector<int16_t>& pcm,
                                            const std::vector<int>& frame_codebook, speech::MllrEstimator& est) {
  const auto dims = static_cast<std::size_t>(est.dims());
  int n_frames = 0;
  const std::vector<float> feat = features(d.aligner.get(), pcm, dims, n_frames);
  const std::size_t n = std::min(frame_codebook.size(), static_cast<std::size_t>(std::max(0, n_frames)));
  for (std::size_t f = 0; f < n; ++f)
    if (frame_codebook[f] >= 0) est.add_frame(&feat[f * dims], frame_codebook[f]);
}

const speech::GaussianCodebooks* SpeechEngine::Impl::ptm_codebooks() {
  const speech::GaussianCodebooks* g = codebooks();
  // A PTM model has one codebook per base phone (42 here); a semi-continuous one has one, a
  // continuous one one per senone (thousands): base phones do not name their Gaussians there.
  return g && g->n_codebooks >= 2 && g->n_codebooks <= 255 ? g : nullptr;
}

const speech::GaussianCodebooks* SpeechEngine::Impl::codebooks() {
  std::call_once(codebooks_once, [&] {
    auto g = speech::GaussianCodebooks::load(dir / "en-us" / "means", dir / "en-us" / "variances", 1e-4f);
    if (g) gaussians = std::move(g.value());
    else log::warn("speaker adaptation off: {}", g.error().describe());
  });
  return gaussians ? &*gaussians : nullptr;
}

SpeakerProfile SpeechEngine::Impl::learn_speaker(const std::vector<AudioClip>& clips,
                                                 const std::vector<std::string>& scripts) {
  const speech::GaussianCodebooks* g = ptm_codebooks();
  if (!g)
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
    add_aligned_frames(d, pcm, frame_cb, est[slot]);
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
}  // namespace persona

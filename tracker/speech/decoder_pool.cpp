// The decoders: each thread's set (aligner, word grammar, recogniser) made once and lent out, the
// dictionaries of the aligning ones filled word by word, and every utterance started as its own stream.
#include <sphinxbase/ckd_alloc.h>
#include <sphinxbase/fe.h>

#include <cstdlib>

#include "engine_impl.h"
#include "ps_internal.h"

namespace persona {
namespace in = speech::internal;
using namespace speech::detail;

namespace speech::detail {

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

}  // namespace speech::detail

namespace {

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

}  // namespace

// `full_dictionary`: all of cmudict as the decoder's dictionary (the recogniser needs its LM's
// words); else none, and each script's words are added as they are met (ensure_word).
std::vector<std::string> SpeechEngine::Impl::base_args(bool full_dictionary) const {
  return {"-hmm", (dir / "en-us").string(), "-dict", full_dictionary ? (dir / "cmudict-en-us.dict").string() : "/dev/null",
          "-samprate", "16000", "-remove_silence", "no", "-backtrace", "no"};
}

std::unique_ptr<Decoders> SpeechEngine::Impl::make_decoders() {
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

std::unique_ptr<Decoders> SpeechEngine::Impl::take() {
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

void SpeechEngine::Impl::give(std::unique_ptr<Decoders> d) {
  if (d->line_adapted) return;  // a line's transform could not be taken off (adapted_to_line): not lent again
  std::lock_guard lock(mutex);
  idle.push_back(std::move(d));
}

ps_decoder_t* SpeechEngine::Impl::recognizer(Decoders& d) {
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
void SpeechEngine::Impl::ensure_word(Decoders& d, const std::string& name, const std::string& phones) {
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
}  // namespace persona

// Smoke checks against gross slowdowns of the speech paths. Speed itself is measured by the
// benchmarks (docs/perf.md, docs/speech.md); here each path is timed against a fixed reference pass
// over the same clip in the same process: stock PocketSphinx recognition through its C API with its
// default settings, which no change to persona can make faster or slower. The ratio, not the time,
// is bounded, so a loaded machine does not fail it and a 10x regression does.
#include <gtest/gtest.h>

#include <pocketsphinx.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "flite_speech.h"
#include "persona/tracker/speech.h"
#include "support/cpu_time.h"

namespace persona {
namespace {

const char* const kText = "The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background.";


struct StockDecoder {
  ps_decoder_t* ps = nullptr;
  StockDecoder() {
    const auto dir = default_model_dir();
    const std::string hmm = (dir / "en-us").string(), lm = (dir / "en-us.lm.bin").string(),
                      dict = (dir / "cmudict-en-us.dict").string();
    cmd_ln_t* cfg = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-lm", lm.c_str(), "-dict", dict.c_str(),
                                "-logfn", "/dev/null", nullptr);
    if (cfg) {
      ps = ps_init(cfg);
      cmd_ln_free_r(cfg);
    }
  }
  ~StockDecoder() {
    if (ps) ps_free(ps);
  }
  // The hypothesis of one utterance (the words show that it decoded, not just ran).
  std::string decode(const std::vector<int16>& pcm) {
    if (ps_start_utt(ps) < 0 || ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE) < 0 || ps_end_utt(ps) < 0)
      return {};
    const char* hyp = ps_get_hyp(ps, nullptr);
    return hyp ? hyp : "";
  }
};

TEST(SpeechSpeed, EachPathStaysWithinItsRatioToStockDecoding) {
  const AudioClip clip = test::to_clip(test::speak(kText));
  std::vector<int16> pcm(clip.samples.size());
  for (std::size_t i = 0; i < pcm.size(); ++i)
    pcm[i] = static_cast<int16>(std::lround(std::clamp(clip.samples[i], -1.0f, 1.0f) * 32767.0f));

  StockDecoder stock;
  ASSERT_NE(stock.ps, nullptr) << "stock PocketSphinx could not load the en-us model (package pocketsphinx-en-us)";
  std::string stock_hyp;
  const double reference = test::median_cpu_s([&] { stock_hyp = stock.decode(pcm); }, 3);
  ASSERT_NE(stock_hyp.find("background"), std::string::npos) << "the reference pass heard: " << stock_hyp;

  auto engine = SpeechEngine::create();
  ASSERT_TRUE(engine) << engine.error().describe();
  bool ok = true;
  const double align = test::median_cpu_s([&] { ok = engine->align_transcript(clip, kText).ok() && ok; }, 3);
  const double recognize = test::median_cpu_s([&] { ok = engine->recognize(clip).ok() && ok; }, 3);
  const double phones = test::median_cpu_s([&] { ok = engine->decode_phones(clip).ok() && ok; }, 3);
  ASSERT_TRUE(ok);

  std::printf("%.1f s of speech; stock decoding %.3f s CPU; persona / stock: transcript %.2f, recognition %.2f, "
              "phones %.2f\n",
              clip.duration(), reference, align / reference, recognize / reference, phones / reference);
  // Ratios measured when the bounds were set (2-core x86-64, RelWithDebInfo, a build running beside
  // it; four runs): transcript 0.12-0.21, recognition 0.79-1.44, phones 0.19-0.35. The bounds are
  // about 3x the highest: load moved a ratio by under 2x, a 10x regression of one path fails.
  EXPECT_LE(align / reference, 0.5);
  EXPECT_LE(recognize / reference, 4.5);
  EXPECT_LE(phones / reference, 1.0);
}

}  // namespace
}  // namespace persona

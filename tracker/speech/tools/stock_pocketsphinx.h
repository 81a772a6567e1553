#pragma once
// The baseline recognition figures are measured against: Debian's stock `pocketsphinx_continuous`
// with default settings on one file (used by the WER tool and the real-speech test).
#include <cstdio>
#include <filesystem>
#include <string>

namespace persona {

// The stock decoder's hypothesis text for a 16 kHz WAV; empty when it could not run.
inline std::string stock_pocketsphinx_hypothesis(const std::filesystem::path& wav, const std::filesystem::path& model) {
  const std::string cmd = "pocketsphinx_continuous -infile '" + wav.string() + "' -hmm '" + (model / "en-us").string() +
                          "' -lm '" + (model / "en-us.lm.bin").string() + "' -dict '" +
                          (model / "cmudict-en-us.dict").string() + "' -logfn /dev/null 2>/dev/null";
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (std::fgets(buf, sizeof(buf), p)) out += std::string(buf) + " ";
    pclose(p);
  }
  return out;
}

}  // namespace persona

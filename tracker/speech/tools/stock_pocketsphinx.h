#pragma once
// The baseline recognition figures are measured against: Debian's stock `pocketsphinx_continuous`
// with default settings on one file (used by the WER tool and the real-speech test).
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "persona/core/error.h"

namespace persona {

// The stock decoder's hypothesis text for a 16 kHz WAV. An error when the program could not be
// started or did not exit 0, so that a baseline that never ran cannot pass for one that heard nothing.
inline Result<std::string> stock_pocketsphinx_hypothesis(const std::filesystem::path& wav,
                                                         const std::filesystem::path& model) {
  const std::string cmd = "pocketsphinx_continuous -infile '" + wav.string() + "' -hmm '" + (model / "en-us").string() +
                          "' -lm '" + (model / "en-us.lm.bin").string() + "' -dict '" +
                          (model / "cmudict-en-us.dict").string() + "' -logfn /dev/null 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return Error{ErrorCode::io, "could not start pocketsphinx_continuous", wav.string()};
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof(buf), p)) out += std::string(buf) + " ";
  const int status = pclose(p);
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
    return Error{ErrorCode::io,
                 "pocketsphinx_continuous failed (exit status " + std::to_string(code) +
                     (code == 127 ? ": not installed, package pocketsphinx" : "") + ")",
                 wav.string()};
  }
  return out;
}

}  // namespace persona

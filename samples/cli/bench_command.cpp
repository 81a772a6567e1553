// persona bench closed-loop: the paper's Table 2 measured with exact ground truth (the reference head
// rendered with a known identity and known coefficients, tracked back in the audio, video and joint
// modes; bench/closed_loop/closed_loop.h).
#include <cstdio>
#include <memory>

#include "closed_loop.h"
#include "command.h"
#include "persona/core/log.h"

namespace persona::cli {
namespace {

int run_closed_loop_command(const bench::ClosedLoopConfig& config, bool json) {
  auto r = bench::run_closed_loop(config);
  if (!r) {
    log::error("{}", r.error().describe());
    return exit_code_for(r.error());
  }
  if (json) {
    std::printf("%s\n", bench::to_json(*r, config).c_str());
    return kOk;
  }
  std::printf("closed loop: %d frames (%d with a face) at %ux%u, %s landmarks, identity error %.2f mm, %.0f s\n",
              r->frames, r->frames_with_face, unsigned(config.width), unsigned(config.height),
              config.exact_landmarks ? "exact" : "dlib", r->identity_mm, r->seconds);
  std::printf("| mode | face mm | mouth mm | eyes mm | brows mm |\n|---|---|---|---|---|\n");
  for (auto [name, e] : {std::pair{"audio", r->audio}, std::pair{"video", r->video}, std::pair{"joint", r->joint}})
    std::printf("| %s | %.2f | %.2f | %.2f | %.2f |\n", name, e.face, e.mouth, e.eyes, e.brows);
  std::printf("video-only jitter %.3f mm per frame (the true motion's: %.3f mm)\n", r->jitter_mm, r->truth_jitter_mm);
  return kOk;
}

}  // namespace

PERSONA_COMMAND("bench", "Measurements that need the whole pipeline: closed-loop (the paper's Table 2 with exact truth)",
                [](CLI::App& sub) -> std::function<int()> {
                  sub.require_subcommand(1);
                  auto config = std::make_shared<bench::ClosedLoopConfig>();
                  auto json = std::make_shared<bool>(false);
                  CLI::App* loop = sub.add_subcommand(
                      "closed-loop", "render the reference head with known identity, coefficients and head motion, "
                                     "track it back from its frames and speech, and report per-vertex errors");
                  loop->add_flag("--json", *json, "print the result as JSON");
                  loop->add_option("--text", config->text, "what flite says")->capture_default_str();
                  loop->add_option("--voice", config->voice, "flite voice")->capture_default_str();
                  loop->add_option("--fps", config->fps, "frame rate")->capture_default_str();
                  loop->add_option("--frames", config->max_frames, "at most this many frames (0: all)")
                      ->capture_default_str();
                  loop->add_option("--seed", config->seed, "the identity's random seed")->capture_default_str();
                  loop->add_flag("--outside-span", config->outside_span,
                                 "add a smooth displacement the identity basis cannot express");
                  loop->add_flag("--exact-landmarks", config->exact_landmarks,
                                 "a perfect detector (the true landmark vertices projected) instead of dlib");
                  loop->add_option("--phoneme-weight", config->phoneme_weight, "the tracker's w_p")
                      ->capture_default_str();
                  loop->add_option("--smooth-weight", config->smooth_weight, "the tracker's w_s")
                      ->capture_default_str();
                  loop->add_option("--sparsity-weight", config->sparsity_weight, "the tracker's w_1 (sum of the coefficients)")
                      ->capture_default_str();
                  loop->add_option("--landmark-error", config->landmark_error,
                                   "the landmark error E_landmark counts in, a share of the eye-corner distance "
                                   "(0: the detector's, dlib 0.05, exact 0.01)")
                      ->check(CLI::NonNegativeNumber)
                      ->capture_default_str();
                  return [config, json] { return run_closed_loop_command(*config, *json); };
                });

}  // namespace persona::cli

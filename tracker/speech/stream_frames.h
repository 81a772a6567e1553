#pragma once
// The frame side of AudioStream (streaming.h): phones in as they firm up or change, each frame solved
// once when its look-ahead is in. Also the seam the tests feed a fixed alignment through.
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/phoneme_target.h"
#include "persona/tracker/phones.h"

namespace persona::speech {

class StreamFrames {
 public:
  // Errors: those of animation::FrameSequence::create; invalid_argument for a negative or non-finite
  // lookahead.
  static Result<StreamFrames> create(const animation::PhonemeMap& map, const animation::AnimationConfig& config,
                                     double lookahead_s);
  // Phones that will not change, after the firm ones so far (earlier ones are cut at the last firm end).
  void add_firm(std::span<const TimedPhone> phones);
  // The tentative phones after the firm ones, replacing the previous tentative ones.
  void set_tentative(std::vector<TimedPhone> phones);
  // The frames due once audio to audio_end_s is in: t <= audio_end_s - lookahead. `finished`: every
  // frame of the audio (animate()'s count for that duration), its end at rest as offline.
  Result<std::vector<FaceState>> advance(double audio_end_s, bool finished);
  // The phoneme term at time_s from the phones as they stand (the caller checks the look-ahead).
  Result<face::PhonemeTarget> phoneme_target(double time_s, double audio_end_s, bool finished) const;
  // Firm and tentative phones, silence filled in from 0; those that end at or after `from_s` alone.
  std::vector<TimedPhone> phones(double from_s = 0.0) const;
  double firm_end() const { return firm_end_; }

 private:
  StreamFrames(std::unique_ptr<animation::PhonemeMap> map, animation::FrameSequence sequence,
               const animation::AnimationConfig& config, double lookahead_s)
      : map_(std::move(map)), sequence_(std::move(sequence)), config_(config), lookahead_s_(lookahead_s) {}
  // The coarticulation of the phones that can reach times from `from_s` on.
  Result<animation::Coarticulator> coarticulator(double from_s, double end_s) const;

  std::unique_ptr<animation::PhonemeMap> map_;  // where sequence_ points
  animation::FrameSequence sequence_;
  animation::AnimationConfig config_;
  double lookahead_s_ = 0.0;
  std::vector<TimedPhone> firm_;  // in time order, all of the stream (alignment())
  std::vector<TimedPhone> tentative_;
  double firm_end_ = 0.0;
};

}  // namespace persona::speech

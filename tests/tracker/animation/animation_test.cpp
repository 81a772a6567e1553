#include <gtest/gtest.h>

#include <initializer_list>
#include <utility>

#include "persona/tracker/animation.h"
#include "persona/tracker/box_solver.h"

using namespace persona;
using namespace persona::animation;

namespace {

const PhonemeMap& bundled() {
  static const PhonemeMap m =
      load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  return m;
}

// Contiguous phones from (name, duration) pairs, starting at 0.
Alignment seq(std::initializer_list<std::pair<const char*, double>> phones) {
  Alignment a;
  double t = 0;
  for (auto [p, d] : phones) {
    a.phones.push_back({p, t, t + d});
    t += d;
  }
  return a;
}

const FaceState& at(const std::vector<FaceState>& frames, double t, double fps) {
  auto k = static_cast<std::size_t>(std::llround(t * fps));
  return frames.at(std::min(k, frames.size() - 1));
}

double lip_weight_of(const PhoneWeights& w, const char* phone) { return w[Articulator::lips][*phone_column(phone)]; }

}  // namespace

TEST(Animation, BilabialsCloseTheLipsInTheMiddleOfThePhone) {
  for (const char* p : {"P", "B", "M"}) {
    for (double fps : {30.0, 60.0}) {
      const auto a = seq({{"SIL", 0.3}, {"AA", 0.15}, {p, 0.09}, {"AA", 0.15}, {"SIL", 0.3}});
      AnimationConfig cfg;
      cfg.fps = fps;
      auto frames = animate(a, bundled(), cfg).value();
      const double mid = 0.3 + 0.15 + 0.045;
      const FaceState& s = at(frames, mid, fps);
      const std::size_t j = *phone_column(p);
      EXPECT_GE(s.unit(Unit::chinLowerRaise), 0.8 * bundled().at(j, Unit::chinLowerRaise)) << p << " @" << fps;
      EXPECT_GE(s.unit(Unit::lipsLowerClose), 0.7 * bundled().at(j, Unit::lipsLowerClose)) << p << " @" << fps;
      EXPECT_LE(s.unit(Unit::jawOpen), 0.2) << p << " @" << fps;
      // ... and the vowel before it was open.
      EXPECT_GE(at(frames, 0.3 + 0.1, fps).unit(Unit::jawOpen), 0.4) << p;
    }
  }
}

TEST(Animation, ABilabialShorterThanTwoFramesIsReachedNotOnlyApproached) {
  // 60 ms between open vowels: two frames at 30 fps. The closure weight gets lips and jaw there within
  // a frame; the plain weights (closure_weight 1) leave the jaw open by a third of AA's opening.
  const auto a = seq({{"SIL", 0.3}, {"AA", 0.2}, {"B", 0.06}, {"AA", 0.2}, {"SIL", 0.3}});
  const std::size_t b = *phone_column("B");
  for (double weight : {10.0, 1.0}) {
    AnimationConfig cfg;
    cfg.closure_weight = weight;
    auto frames = animate(a, bundled(), cfg).value();
    const FaceState& first = frames.at(15);  // 0.5 s, the phone's first frame
    ASSERT_NEAR(first.time_s, 0.5, 1e-9);
    if (weight > 1.0) {
      EXPECT_LE(first.unit(Unit::jawOpen), bundled().at(b, Unit::jawOpen) + 0.05);
      EXPECT_GE(first.unit(Unit::chinLowerRaise), 0.9 * bundled().at(b, Unit::chinLowerRaise));
    } else {
      EXPECT_GE(first.unit(Unit::jawOpen), 0.2);
    }
  }
}

TEST(Animation, ClosureRisesJustBeforeThePhoneAndHoldsToItsEnd) {
  const auto a = seq({{"SIL", 0.3}, {"AA", 0.2}, {"M", 0.07}, {"AA", 0.2}, {"SIL", 0.3}});
  auto co = Coarticulator::create(a).value();
  const double start = 0.5, end = 0.57, ramp = CoarticulationConfig{}.closure_ramp_s;
  EXPECT_EQ(co.weights(start - ramp - 1e-3).closure, 0.0);
  const double rising = co.weights(start - ramp / 2).closure;
  EXPECT_GT(rising, 0.2);
  EXPECT_LT(rising, 0.8);
  for (double t : {start, 0.535, end}) {
    EXPECT_EQ(co.weights(t).closure, 1.0) << t;
    EXPECT_NEAR(lip_weight_of(co.weights(t), "M"), 1.0, 1e-12) << t;
  }
  EXPECT_EQ(co.weights(end + 1e-3).closure, 0.0);
  EXPECT_EQ(co.weights(0.4).closure, 0.0);  // inside AA
}

TEST(Animation, ClosurePhonesOwnTheirIntervalInThePhoneVector) {
  const auto a = seq({{"SIL", 0.3}, {"UW", 0.2}, {"F", 0.08}, {"IY", 0.2}, {"SIL", 0.3}});
  auto co = Coarticulator::create(a).value();
  const auto w = co.weights(0.3 + 0.2 + 0.04);
  EXPECT_NEAR(lip_weight_of(w, "F"), 1.0, 1e-12);
  EXPECT_NEAR(w[Articulator::jaw][*phone_column("F")], 1.0, 1e-12);
}

TEST(Animation, OpenVowelOpensTheJawMoreThanAClosedOne) {
  auto jaw_mid = [](const char* v) {
    const auto a = seq({{"SIL", 0.3}, {v, 0.25}, {"SIL", 0.3}});
    auto frames = animate(a, bundled()).value();
    return at(frames, 0.3 + 0.2, 30).unit(Unit::jawOpen);
  };
  EXPECT_GT(jaw_mid("AA"), jaw_mid("IY") + 0.3);
  EXPECT_GT(jaw_mid("AA"), jaw_mid("AE"));
}

TEST(Animation, RoundingStartsBeforeTheRoundedVowel) {
  // S then UW: the pucker must already be rising before UW starts (anticipatory coarticulation).
  const auto a = seq({{"SIL", 0.4}, {"S", 0.12}, {"UW", 0.25}, {"SIL", 0.4}});
  const double uw_start = 0.52;
  AnimationConfig cfg;
  cfg.fps = 60;
  auto frames = animate(a, bundled(), cfg).value();
  const float before = at(frames, uw_start - 0.10, 60).unit(Unit::lipsPucker);
  const float just_before = at(frames, uw_start - 0.02, 60).unit(Unit::lipsPucker);
  const float during = at(frames, uw_start + 0.15, 60).unit(Unit::lipsPucker);
  EXPECT_GT(just_before, 0.15) << "pucker already visible 20 ms before UW";
  EXPECT_GT(just_before, before);
  EXPECT_GT(during, just_before);
  EXPECT_LT(at(frames, 0.2, 60).unit(Unit::lipsPucker), 1e-6) << "nothing in the leading silence";
  // The phone vector itself: UW has weight before its start, and the onset is longer than a plain vowel's.
  auto co = Coarticulator::create(a).value();
  EXPECT_GT(lip_weight_of(co.weights(uw_start - 0.1), "UW"), 0.0);
  const auto b = seq({{"SIL", 0.4}, {"S", 0.12}, {"IY", 0.25}, {"SIL", 0.4}});
  auto co_b = Coarticulator::create(b).value();
  EXPECT_EQ(lip_weight_of(co_b.weights(uw_start - 0.13), "IY"), 0.0) << "plain onset is 120 ms";
  EXPECT_GT(lip_weight_of(co.weights(uw_start - 0.13), "UW"), 0.0) << "protrusion onset is 150 ms";
}

TEST(Animation, TongueOnlyPhonesLeaveTheLipsToTheirNeighbours) {
  // UW T UW: the lips stay rounded through T; IY T IY: they stay spread.
  const auto rounded = seq({{"SIL", 0.3}, {"UW", 0.2}, {"T", 0.08}, {"UW", 0.2}, {"SIL", 0.3}});
  const auto spread = seq({{"SIL", 0.3}, {"IY", 0.2}, {"T", 0.08}, {"IY", 0.2}, {"SIL", 0.3}});
  const double mid_t = 0.3 + 0.2 + 0.04;
  auto fr = animate(rounded, bundled()).value();
  auto fs = animate(spread, bundled()).value();
  const double uw_pucker = bundled().at(*phone_column("UW"), Unit::lipsPucker);
  EXPECT_GT(at(fr, mid_t, 30).unit(Unit::lipsPucker), 0.75 * uw_pucker);
  EXPECT_LT(at(fs, mid_t, 30).unit(Unit::lipsPucker), 1e-6);
  const double iy_stretch = bundled().at(*phone_column("IY"), Unit::lipsStretch_L);
  EXPECT_GT(at(fs, mid_t, 30).unit(Unit::lipsStretch_L), 0.75 * iy_stretch);
  // The lip vector is mostly the neighbours', the tongue vector is T's.
  auto co = Coarticulator::create(rounded).value();
  const auto w = co.weights(mid_t);
  EXPECT_LT(lip_weight_of(w, "T"), 0.3);
  EXPECT_GT(w[Articulator::tongue][*phone_column("T")], 0.4);
}

TEST(Animation, TongueChannelShowsForTh) {
  const auto a = seq({{"SIL", 0.3}, {"AH", 0.15}, {"TH", 0.12}, {"AH", 0.15}, {"SIL", 0.3}});
  auto frames = animate(a, bundled()).value();
  EXPECT_GT(at(frames, 0.3 + 0.15 + 0.08, 30).tongue_out, 0.3f);
  EXPECT_LT(at(frames, 0.1, 30).tongue_out, 1e-6f);
}

TEST(Animation, SilenceIsRestAndOutputsStayInRange) {
  const auto a = seq({{"SIL", 0.5}, {"HH", 0.06}, {"AH", 0.1}, {"L", 0.07}, {"OW", 0.2}, {"SIL", 0.1},
                      {"W", 0.08}, {"ER", 0.15}, {"L", 0.06}, {"D", 0.05}, {"SIL", 0.8}});
  AnimationConfig cfg;
  cfg.fps = 60;
  auto frames = animate(a, bundled(), cfg, 2.5).value();
  EXPECT_EQ(frames.size(), 150u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].frame, k);
    EXPECT_DOUBLE_EQ(frames[k].time_s, static_cast<double>(k) / 60.0);
    for (float v : frames[k].units) {
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, 1.0f);
    }
    EXPECT_FALSE(frames[k].has_pose);
  }
  for (float v : frames.front().units) EXPECT_EQ(v, 0.0f);  // leading silence
  for (float v : frames.back().units) EXPECT_LT(v, 1e-3f);  // back to rest after the last word
  // An empty alignment is all rest.
  auto empty = animate(Alignment{}, bundled(), {}, 1.0).value();
  EXPECT_EQ(empty.size(), 30u);
  for (const auto& f : empty)
    for (float v : f.units) EXPECT_EQ(v, 0.0f);
}

TEST(Animation, PausesHoldRelaxOrRest) {
  auto jaw_in_pause = [](double pause) {
    const auto a = seq({{"SIL", 0.3}, {"AA", 0.2}, {"SIL", pause}, {"AA", 0.2}, {"SIL", 0.3}});
    AnimationConfig cfg;
    cfg.fps = 100;
    auto frames = animate(a, bundled(), cfg).value();
    return at(frames, 0.5 + pause / 2, 100).unit(Unit::jawOpen);
  };
  const double aa = bundled().at(0, Unit::jawOpen);
  const double hold = jaw_in_pause(0.1), relax = jaw_in_pause(0.3), rest = jaw_in_pause(0.8);
  EXPECT_GT(hold, 0.9 * aa) << "a short pause holds the shape";
  EXPECT_LT(relax, 0.8 * aa);
  EXPECT_GT(relax, 0.2 * aa) << "a medium pause relaxes part-way";
  EXPECT_LT(rest, 0.02) << "a long pause goes to rest";
}

// A line's clip ends at rest, where the next one starts, even when the recording stops 90 ms after the
// last vowel (flite's kal16 voice does) or the alignment runs past the audio; the mouth closes over the
// final silence, not in a jump at its start.
TEST(Animation, ALineEndsAtRestWhenTheAudioStopsSoonAfterTheLastPhone) {
  const double aa = bundled().at(0, Unit::jawOpen);
  for (double fps : {30.0, 60.0}) {
    for (double alignment_silence : {0.09, 0.3}) {  // the alignment's final silence; the audio has 0.09 s
      const auto a = seq({{"SIL", 0.3}, {"M", 0.08}, {"AA", 0.2}, {"SIL", alignment_silence}});
      AnimationConfig cfg;
      cfg.fps = fps;
      const double duration = 0.3 + 0.08 + 0.2 + 0.09;
      auto frames = animate(a, bundled(), cfg, duration).value();
      ASSERT_EQ(frames.size(), static_cast<std::size_t>(std::ceil(duration * fps - 1e-9)));
      EXPECT_GT(at(frames, 0.3 + 0.08 + 0.1, fps).unit(Unit::jawOpen), 0.5 * aa);
      const FaceState& last = frames.back();
      for (std::size_t u = 0; u < kNumUnits; ++u)
        EXPECT_LT(last.units[u], 0.05f) << unit_names()[u] << " @" << fps << " fps";
      // The first frame of the silence is still on its way: the close takes time.
      const auto k = static_cast<std::size_t>(std::ceil(0.58 * fps));
      EXPECT_GT(frames[k].unit(Unit::jawOpen), 0.2 * aa) << fps;
    }
  }
  // An alignment that stops before the audio ends is followed by rest too.
  const auto short_alignment = seq({{"SIL", 0.3}, {"AA", 0.2}});
  auto frames = animate(short_alignment, bundled(), {}, 0.6).value();
  EXPECT_LT(frames.back().unit(Unit::jawOpen), 0.05f);
  auto co = Coarticulator::create(short_alignment, {}, {}, 0.6).value();
  EXPECT_EQ(co.weights(0.3 + 0.2 + 0.08).rest, 1.0);
  EXPECT_EQ(co.weights(0.4).rest, 0.0);
}

TEST(Animation, PhoneVectorsAreConvex) {
  const auto a = seq({{"SIL", 0.2}, {"DH", 0.05}, {"AH", 0.08}, {"K", 0.07}, {"AE", 0.12}, {"T", 0.08}, {"SIL", 0.2}});
  auto co = Coarticulator::create(a).value();
  for (double t = -0.1; t < 1.0; t += 0.005) {
    const auto w = co.weights(t);
    for (const auto& row : w.w) {
      double sum = 0;
      for (double v : row) {
        EXPECT_GE(v, 0.0);
        sum += v;
      }
      EXPECT_NEAR(sum, 1.0, 1e-9) << t;
    }
  }
}

TEST(Animation, MatchesTheClosedFormRecursion) {
  // Diagonal energy: b_t = clamp((w M p^t + 10 b_{t-1}) / (w + 10)), w = 15 on the tongue and
  // 15 (1 + 9 max(closure, rest)) on the lips and jaw (closure_weight 10; the line's final rest).
  const auto a = seq({{"SIL", 0.2}, {"M", 0.08}, {"AY", 0.2}, {"SH", 0.1}, {"UW", 0.2}, {"SIL", 0.3}});
  AnimationConfig cfg;
  auto frames = animate(a, bundled(), cfg).value();
  auto co = Coarticulator::create(a, {}, {}, 1.08).value();
  ASSERT_GT(frames.size(), 30u);  // 1.08 s at 30 fps
  ChannelVector prev = ChannelVector::Zero();
  int closure_frames = 0, rest_frames = 0;
  for (const auto& f : frames) {
    const PhoneWeights p = co.weights(f.time_s);
    closure_frames += p.closure > 0.5;
    rest_frames += p.rest > 0.5;
    ChannelVector w = ChannelVector::Constant(15.0 * (1.0 + 9.0 * std::max(p.closure, p.rest)));
    w[kTongueChannel] = 15.0;
    const ChannelVector b = ((w.cwiseProduct(phoneme_target(bundled(), p)) + 10.0 * prev).cwiseQuotient(
                                 w + ChannelVector::Constant(10.0)))
                                .cwiseMax(0.0).cwiseMin(1.0);
    for (std::size_t u = 0; u < kNumUnits; ++u) EXPECT_NEAR(f.units[u], b[static_cast<Eigen::Index>(u)], 1e-6);
    EXPECT_NEAR(f.tongue_out, b[kTongueChannel], 1e-6);
    prev = b;
  }
  EXPECT_GE(closure_frames, 2);  // the 80 ms M
  EXPECT_GE(rest_frames, 5);     // the final 300 ms of silence
}

TEST(Animation, AudioTermsComposeWithAnExtraQuadraticTerm) {
  // A landmark-like term pulling jawOpen to 0.9 with weight w: the minimiser of
  // 15 (b - m)^2 + 10 (b - p)^2 + w (b - 0.9)^2 is (15 m + 10 p + 0.9 w) / (25 + w) per channel.
  ChannelVector target = ChannelVector::Constant(0.2), prev = ChannelVector::Constant(0.1);
  const Eigen::Index n = 46, jaw = static_cast<Eigen::Index>(Unit::jawOpen);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  const double w = 20.0;
  H(jaw, jaw) += 2 * w;
  g[jaw] += 2 * w * 0.9;
  ASSERT_TRUE(add_audio_terms(target, prev, AnimationConfig{}, H, g).ok());
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  ASSERT_TRUE(solve_box_qp(H, g, b, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n)).ok());
  EXPECT_NEAR(b[jaw], (15 * 0.2 + 10 * 0.1 + 0.9 * w) / (25 + w), 1e-9);
  EXPECT_NEAR(b[0], (15 * 0.2 + 10 * 0.1) / 25, 1e-9);
  Eigen::MatrixXd wrong(3, 4);
  EXPECT_FALSE(add_audio_terms(target, prev, AnimationConfig{}, wrong, g).ok());
  EXPECT_FALSE(add_audio_terms(target, prev, AnimationConfig{}, H, g, 1.5).ok());
}

TEST(Animation, ClosureWeighsTheLipsAndJawNotTheTongue) {
  // closure 0.5, closure_weight 10: w = 15 (1 + 9 / 2) = 82.5 on units, 15 on the tongue.
  ChannelVector target = ChannelVector::Constant(0.2), prev = ChannelVector::Constant(0.1);
  const Eigen::Index n = 47;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  ASSERT_TRUE(add_audio_terms(target, prev, AnimationConfig{}, H, g, 0.5).ok());
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  ASSERT_TRUE(solve_box_qp(H, g, b, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n)).ok());
  EXPECT_NEAR(b[static_cast<Eigen::Index>(Unit::jawOpen)], (82.5 * 0.2 + 10 * 0.1) / 92.5, 1e-9);
  EXPECT_NEAR(b[static_cast<Eigen::Index>(Unit::chinLowerRaise)], (82.5 * 0.2 + 10 * 0.1) / 92.5, 1e-9);
  EXPECT_NEAR(b[static_cast<Eigen::Index>(kTongueChannel)], (15 * 0.2 + 10 * 0.1) / 25, 1e-9);
}

TEST(Animation, RejectsBadInput) {
  Alignment bad_phone = seq({{"SIL", 0.2}, {"QX", 0.1}});
  EXPECT_FALSE(animate(bad_phone, bundled()).ok());
  Alignment backwards;
  backwards.phones.push_back({"AA", 0.5, 0.2});
  EXPECT_FALSE(animate(backwards, bundled()).ok());
  AnimationConfig zero_fps;
  zero_fps.fps = 0;
  EXPECT_FALSE(animate(seq({{"AA", 0.1}}), bundled(), zero_fps).ok());
  AnimationConfig weak_closure;
  weak_closure.closure_weight = 0.5;
  EXPECT_FALSE(animate(seq({{"AA", 0.1}}), bundled(), weak_closure).ok());
  Alignment nan_time;
  nan_time.phones.push_back({"AA", std::nan(""), 0.2});
  EXPECT_FALSE(animate(nan_time, bundled()).ok());
}

#pragma once
// What the 68 landmarks cannot say about the eyes: where each pupil is. The iBUG points outline the
// lids and corners only, so the iris is found in the image inside the outline the landmarks give, and
// each eye gets a confidence (low when the lids are nearly closed or no dark iris shows). Works with
// any LandmarkDetector's output. tracker/video/README.md describes the method and its figures.
#include <array>

#include <glm/glm.hpp>

#include "persona/core/error.h"
#include "persona/tracker/landmarks.h"
#include "persona/tracker/video.h"

namespace persona {

// The two eyes by the subject's side, as the blendshape units name them: the subject's right eye is
// landmarks 36-41 (the image's left in a frontal view), the left eye 42-47.
enum class EyeSide { right = 0, left = 1 };

// The six contour points of one eye in iBUG order: outer corner, two upper-lid points, inner corner,
// two lower-lid points (for the right eye 36, 37, 38, 39, 40, 41; for the left 45, 44, 43, 42, 47, 46,
// mirrored so that both start at the outer corner and run over the upper lid).
std::array<glm::vec2, 6> eye_contour(const Landmarks68& points, EyeSide side);

// The eye aspect ratio (Soukupova and Cech 2016): the mean of the two lid gaps over the corner
// distance. About 0.3 for an open eye, near 0 for a closed one; 0 when the corners coincide.
float eye_aspect_ratio(const Landmarks68& points, EyeSide side);

enum class PupilStatus {
  found,          // centre measured (confidence says how much to trust it)
  closed,         // the lids are too close for an iris to show (aspect ratio below PupilConfig's)
  too_small,      // the eye is narrower than PupilConfig::min_eye_width_px
  outside_frame,  // part of the eye's contour is outside the frame
  no_iris,        // nothing in the opening is darker than the rest (uniform skin, a flat image)
};
const char* to_string(PupilStatus status);

struct Pupil {
  PupilStatus status = PupilStatus::closed;
  glm::vec2 centre{0.0f};   // the iris's centre in pixels (landmark convention), when found
  float confidence = 0.0f;  // [0, 1]; 0 unless found
  float aspect_ratio = 0.0f;  // eye_aspect_ratio of this eye
  // (sclera beside the iris - iris) / 255 in grey, when found: an open eye's white against its iris.
  float contrast = 0.0f;
};

struct FramePupils {
  std::array<Pupil, 2> eyes;  // indexed by EyeSide
  const Pupil& operator[](EyeSide side) const { return eyes[std::size_t(side)]; }
};

struct PupilConfig {
  // Eyes narrower than this (corner to corner) are not searched: the iris would be a few pixels.
  float min_eye_width_px = 8.0f;
  // Below this aspect ratio an eye counts as closed; full confidence from `open_aspect_ratio` up.
  // Open eyes measure 0.25-0.35 and blinks under 0.15 (Soukupova and Cech; the reference head's
  // renders: tracker/video/README.md).
  float closed_aspect_ratio = 0.12f;
  float open_aspect_ratio = 0.20f;
  // The iris's radius as a fraction of the corner distance: an adult iris is 11.8 mm across in an
  // eye opening about 28-30 mm wide (the reference head: 5.9 mm in 28.5 mm).
  float iris_radius_per_eye_width = 0.207f;
  // The iris-sclera contrast (Pupil::contrast) from which confidence starts, and where it is full.
  float closed_contrast = 0.15f;
  float open_contrast = 0.35f;
  // eye_blink trusts the iris-sclera contrast as a cue only when the open eye's pupil was found at
  // least this confidently; else the lids alone say how closed an eye is.
  float trusted_open_confidence = 0.5f;
};

// The pupil (iris centre) of each eye of a frame's face. Errors (invalid_argument): a frame whose
// pixels do not match its size, landmarks without a face or with non-finite points. An eye that
// cannot be measured is not an error: its status says why and its confidence is 0.
Result<FramePupils> locate_pupils(const VideoFrame& frame, const FrameLandmarks& landmarks,
                                  const PupilConfig& config = {});

// eyeBlink of one eye in [0, 1] from its pupil against the same eye open (`open`: its pupil on a
// neutral frame, e.g. the identity fit's), the larger of two cues: how far the aspect ratio has
// fallen from open towards closed_aspect_ratio, and how much of the open eye's iris-sclera contrast
// is gone (none left below 30% of it: 1; 70% or more: 0). The second is there because a landmark
// detector may not close its lid points on a closed eye (dlib on the reference head's renders:
// tracker/video/README.md); being relative, it holds for faces whose sclera shows little contrast
// at all. The contrast cue (and an eye without an iris: 1) counts only when the open eye's iris was
// found with PupilConfig::trusted_open_confidence; else the aspect ratio alone. 1 for an eye found
// closed; 0 when either could not be searched (too small, outside the frame).
float eye_blink(const Pupil& pupil, const Pupil& open, const PupilConfig& config = {});

}  // namespace persona

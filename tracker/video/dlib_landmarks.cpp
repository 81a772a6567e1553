// The dlib landmark detector: HOG frontal face detector on a downscaled frame to acquire, then the
// 68-point shape predictor (Kazemi and Sullivan's regression trees, packed: packed_shape_predictor.h)
// from a box derived from the previous frame's landmarks. A tracked frame is checked by running the
// detector once more on a small crop around the tracked face: its score is the confidence; a fit whose
// box disagrees with the detector's starts again from the detector's box, and a face the detector no
// longer sees re-acquires on the whole frame. That check is most of a tracked frame's cost, so it runs
// every few frames, and in between whenever a cheap test doubts the fit: the face's appearance no longer
// matches the last checked frame's (normalised cross-correlation of a small patch), or the fit moved
// far from where it started.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "packed_shape_predictor.h"
#include "persona/core/log.h"
#include "persona/tracker/landmarks.h"

namespace persona {
namespace {

// The HOG detector's score through a logistic: 0.5 at its own threshold (score 0); a score of 1 (a
// clear frontal face on the renders) gives 0.98.
float confidence_from_score(double score) { return float(1.0 / (1.0 + std::exp(-4.0 * score))); }

// Crop scale for the check: the expected box becomes this many pixels wide (the detector's window is
// 80), in a crop this much wider than the box.
constexpr double kCheckBoxPixels = 96.0;
constexpr double kCheckCropFactor = 1.6;
// The check looks for the face only at the scales it can have: the detector's 80-pixel window finds
// faces of about 80, 96 and 115 pixels at the crop's first three pyramid levels (each 5/6 of the one
// before), and the expected face is 96; the levels beyond, for faces of 138 pixels and more, are
// skipped (0.4 ms of a tracked frame). Two levels would save 0.3 ms more but lower the scores of
// faces a little larger than expected (lowest confidence on the test sequence 0.82 instead of 0.93).
constexpr unsigned long kCheckPyramidLevels = 3;
// Tracked frames convert to grey only a region around the previous face, this many of its tracking
// boxes wide: it holds the predictor's samples and the check's crop (1.6 boxes around the new face).
constexpr float kTrackedRegionBoxes = 2.2f;
// Below this overlap between the detector's box and the tracked ones, the fit has drifted. On the
// renders' tracked frames the overlaps are 0.74-0.89; a 45-pixel jump of a 170-pixel face gives 0.58.
constexpr float kAgreeingOverlap = 0.65f;

// Between checks. The check runs at least every check_every-th tracked frame, and on any frame whose
// face patch (the tracking box, kPatchSide pixels square) correlates with the last checked frame's by
// less than kSameFaceCorrelation, or whose fit ended further from its start box than kSteadyOverlap.
// On the renders (25 fps, the head turning 4 degrees a frame, jaw and smile moving) a face keeps 0.95-0.99
// after one frame and falls to 0.53-0.95 by the fourth; a frame gone to the back of the head gives 0.03,
// a face jumped a third of its width 0.09, a flat frame 0 (tracker/video/README.md).
constexpr int kPatchSide = 24;
constexpr float kSameFaceCorrelation = 0.6f;
constexpr float kSteadyOverlap = 0.8f;

float iou(const FaceBox& a, const FaceBox& b) {
  const float x0 = std::max(a.left, b.left), y0 = std::max(a.top, b.top);
  const float x1 = std::min(a.left + a.width, b.left + b.width), y1 = std::min(a.top + a.height, b.top + b.height);
  const float inter = std::max(0.0f, x1 - x0) * std::max(0.0f, y1 - y0);
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

FaceBox from_dlib(const dlib::rectangle& r, double scale) {
  // dlib rectangles are inclusive pixel ranges.
  return {float(double(r.left()) * scale), float(double(r.top()) * scale), float(double(r.width()) * scale),
          float(double(r.height()) * scale)};
}

dlib::rectangle to_dlib(const FaceBox& b) {
  return dlib::rectangle(long(std::lround(b.left)), long(std::lround(b.top)),
                         long(std::lround(b.left + b.width)) - 1, long(std::lround(b.top + b.height)) - 1);
}

// The frontal detector limited to the first `levels` levels of its image pyramid.
dlib::frontal_face_detector with_pyramid_levels(const dlib::frontal_face_detector& full, unsigned long levels) {
  dlib::frontal_face_detector::image_scanner_type scanner;  // not copyable: its settings are
  scanner.copy_configuration(full.get_scanner());
  scanner.set_max_pyramid_levels(levels);
  std::vector<dlib::frontal_face_detector::feature_vector_type> weights;
  for (unsigned long i = 0; i < full.num_detectors(); ++i) weights.push_back(full.get_w(i));
  return dlib::frontal_face_detector(scanner, full.get_overlap_tester(), weights);
}

class DlibLandmarkDetector final : public LandmarkDetector {
 public:
  DlibLandmarkDetector(const DlibLandmarkConfig& config, PackedShapePredictor predictor)
      : config_(config),
        predictor_(std::move(predictor)),
        detector_(dlib::get_frontal_face_detector()),
        check_detector_(with_pyramid_levels(detector_, kCheckPyramidLevels)) {}

  Result<FrameLandmarks> process(const VideoFrame& frame) override {
    if (frame.empty() || frame.rgb.size() != std::size_t(frame.width) * std::size_t(frame.height) * 3)
      return Error{ErrorCode::invalid_argument, "the frame's pixels do not match its size", "landmarks"};
    return capture([&] {
      const cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
      if (tracking_) {
        to_grey(rgb, tracked_region(rgb.size()));
        FrameLandmarks tracked = track(frame.time_s);
        if (tracked.has_face()) return tracked;
        log::debug("landmarks at {:.3f} s: the tracked face is lost, re-acquiring", frame.time_s);
      }
      to_grey(rgb, cv::Rect(0, 0, rgb.cols, rgb.rows));
      return acquire(frame.time_s);
    });
  }

  void reset() override { tracking_ = false; }

 private:
  // The part of the frame around the previous face that a tracked frame needs.
  cv::Rect tracked_region(cv::Size frame) const {
    const FaceBox b = tracking_box(previous_);
    const glm::vec2 c = b.centre();
    const float half = 0.5f * kTrackedRegionBoxes * b.width;
    const int x0 = std::max(0, int(std::floor(c.x - half))), y0 = std::max(0, int(std::floor(c.y - half)));
    const int x1 = std::min(frame.width, int(std::ceil(c.x + half))), y1 = std::min(frame.height, int(std::ceil(c.y + half)));
    return x1 > x0 && y1 > y0 ? cv::Rect(x0, y0, x1 - x0, y1 - y0) : cv::Rect(0, 0, frame.width, frame.height);
  }

  // grey_ holds `region` of the frame (its origin at grey_origin_), converted into the same buffer
  // each frame.
  void to_grey(const cv::Mat& rgb, const cv::Rect& region) {
    cv::cvtColor(rgb(region), grey_, cv::COLOR_RGB2GRAY);
    grey_origin_ = {float(region.x), float(region.y)};
  }

  Landmarks68 predict(const FaceBox& box) {
    dlib::cv_image<unsigned char> image(grey_);
    const FaceBox local{box.left - grey_origin_.x, box.top - grey_origin_.y, box.width, box.height};
    const dlib::full_object_detection shape = predictor_(image, to_dlib(local));
    Landmarks68 points{};
    for (unsigned k = 0; k < unsigned(kLandmarkCount); ++k)
      // A dlib part is a pixel index; its centre is at +0.5 in persona's convention.
      points[k] = glm::vec2(float(shape.part(k).x()) + 0.5f, float(shape.part(k).y()) + 0.5f) + grey_origin_;
    return points;
  }

  FrameLandmarks acquire(double time_s) {
    FrameLandmarks out;
    out.time_s = time_s;
    tracking_ = false;
    double scale = grey_.cols > config_.acquire_width ? double(config_.acquire_width) / grey_.cols : 1.0;
    std::vector<dlib::rect_detection> found;
    if (scale < 1.0) {
      cv::Mat small;
      cv::resize(grey_, small, cv::Size(), scale, scale, cv::INTER_AREA);
      detector_(dlib::cv_image<unsigned char>(small), found, 0.0);
    }
    // Faces too small for the downscaled frame: the full frame, at several times the cost.
    if (found.empty() && (scale == 1.0 || config_.acquire_full_frame_fallback)) {
      scale = 1.0;
      detector_(dlib::cv_image<unsigned char>(grey_), found, 0.0);
    }
    if (found.empty()) return out;
    // One face: the largest.
    const auto largest = std::max_element(found.begin(), found.end(), [](const auto& a, const auto& b) {
      return a.rect.area() < b.rect.area();
    });
    out.box = from_dlib(largest->rect, 1.0 / scale);
    out.points = predict(out.box);
    out.mode = LandmarkMode::acquired;
    out.confidence = confidence_from_score(largest->detection_confidence);
    checked(out);
    tracking_ = true;
    return out;
  }

  // Predicts from the box of the previous landmarks, then, when it is a check's turn or the cheap test
  // doubts the fit, checks it with the detector on a crop around it. Three outcomes of a check: the
  // detector agrees (tracked); it sees the face elsewhere in the crop (the fit drifted: predict again from
  // its box, an acquisition); it sees no face (lost: the caller re-acquires on the whole frame). A frame
  // between checks keeps the last check's confidence.
  FrameLandmarks track(double time_s) {
    FrameLandmarks out;
    out.time_s = time_s;
    out.box = tracking_box(previous_);
    out.points = predict(out.box);
    const FaceBox fitted = tracking_box(out.points);
    const bool due = ++since_check_ >= config_.check_every;
    const float steady = iou(out.box, fitted);
    const float same = due ? 0.0f : correlation(patch(fitted), reference_patch_);  // not needed when due
    if (!due && steady >= kSteadyOverlap && same >= kSameFaceCorrelation) {
      out.confidence = checked_confidence_;
      out.mode = LandmarkMode::tracked;
      previous_ = out.points;
      return out;
    }
    log::debug("landmarks at {:.3f} s: checked ({} frame(s) since the last check, correlation {:.2f}, start overlap {:.2f})",
               time_s, since_check_, same, steady);
    const Check c = check(fitted);
    const float confidence = c.found ? confidence_from_score(c.score) : 0.0f;
    if (confidence < config_.min_confidence) {
      FrameLandmarks lost;
      lost.time_s = time_s;
      return lost;
    }
    out.confidence = confidence;
    out.mode = LandmarkMode::tracked;
    // The start box must agree with the detector too: after a fast move the predictor, started off the
    // face, lands part of the way there with a distorted shape.
    const float start_overlap = iou(out.box, c.box);
    if (std::min(c.overlap, start_overlap) < kAgreeingOverlap) {
      out.box = c.box;
      out.points = predict(out.box);
      out.mode = LandmarkMode::acquired;
    }
    checked(out);
    return out;
  }

  // A frame the detector vouched for (an acquisition or a check): the reference for the frames after it.
  void checked(const FrameLandmarks& f) {
    previous_ = f.points;
    reference_patch_ = patch(tracking_box(f.points));
    checked_confidence_ = f.confidence;
    since_check_ = 0;
  }

  // The grey pixels of `box` averaged down to kPatchSide x kPatchSide (empty when the box leaves the
  // converted region).
  cv::Mat patch(const FaceBox& box) const {
    const cv::Rect r(int(std::lround(box.left - grey_origin_.x)), int(std::lround(box.top - grey_origin_.y)),
                     int(std::lround(box.width)), int(std::lround(box.height)));
    const cv::Rect inside = r & cv::Rect(0, 0, grey_.cols, grey_.rows);
    if (inside.width < kPatchSide || inside.height < kPatchSide || inside.area() < r.area() * 3 / 4) return {};
    cv::Mat out;
    cv::resize(grey_(inside), out, cv::Size(kPatchSide, kPatchSide), 0, 0, cv::INTER_AREA);
    out.convertTo(out, CV_32F);
    return out;
  }

  // Normalised cross-correlation of two patches; 0 when either is missing or flat.
  static float correlation(const cv::Mat& a, const cv::Mat& b) {
    if (a.empty() || b.empty()) return 0.0f;
    cv::Scalar ma, sa, mb, sb;
    cv::meanStdDev(a, ma, sa);
    cv::meanStdDev(b, mb, sb);
    if (sa[0] < 1.0 || sb[0] < 1.0) return 0.0f;
    const double cross = (a - ma[0]).dot(b - mb[0]) / double(a.total());
    return float(cross / (sa[0] * sb[0]));
  }

  struct Check {
    bool found = false;
    double score = 0;
    FaceBox box;         // the detection, in frame pixels
    float overlap = 0;   // its intersection over union with the expected box
  };

  // The detector's best detection near `expected` (overlapping it by a third), on a crop scaled so that
  // the box is kCheckBoxPixels wide.
  Check check(const FaceBox& expected) {
    Check out;
    if (!(expected.width > 4.0f)) return out;
    const double s = kCheckBoxPixels / expected.width;
    const double half = 0.5 * kCheckCropFactor * expected.width;
    const glm::vec2 c = expected.centre() - grey_origin_;
    const int x0 = std::max(0, int(std::floor(c.x - half))), y0 = std::max(0, int(std::floor(c.y - half)));
    const int x1 = std::min(grey_.cols, int(std::ceil(c.x + half))), y1 = std::min(grey_.rows, int(std::ceil(c.y + half)));
    if (x1 - x0 < 8 || y1 - y0 < 8) return out;
    cv::Mat crop;
    cv::resize(grey_(cv::Rect(x0, y0, x1 - x0, y1 - y0)), crop, cv::Size(), s, s,
               s < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    std::vector<dlib::rect_detection> found;
    // A lowered threshold so that weak faces still give a score (the confidence says how weak).
    check_detector_(dlib::cv_image<unsigned char>(crop), found, -1.0);
    out.score = -std::numeric_limits<double>::infinity();
    for (const auto& d : found) {
      const FaceBox b = from_dlib(d.rect, 1.0 / s);
      const FaceBox in_frame{b.left + float(x0) + grey_origin_.x, b.top + float(y0) + grey_origin_.y, b.width, b.height};
      const float overlap = iou(in_frame, expected);
      if (overlap > 1.0f / 3.0f && d.detection_confidence > out.score) {
        out.found = true;
        out.score = d.detection_confidence;
        out.box = in_frame;
        out.overlap = overlap;
      }
    }
    return out;
  }

  DlibLandmarkConfig config_;
  PackedShapePredictor predictor_;
  dlib::frontal_face_detector detector_;
  dlib::frontal_face_detector check_detector_;
  cv::Mat grey_;
  glm::vec2 grey_origin_{0.0f};
  Landmarks68 previous_{};
  bool tracking_ = false;
  // The last checked frame's face patch and confidence, and the tracked frames since it.
  cv::Mat reference_patch_;
  float checked_confidence_ = 0.0f;
  int since_check_ = 0;
};

}  // namespace

const char* to_string(LandmarkMode mode) {
  switch (mode) {
    case LandmarkMode::none: return "none";
    case LandmarkMode::acquired: return "acquired";
    case LandmarkMode::tracked: return "tracked";
  }
  return "?";
}

BoxMapping detector_box_mapping() {
  // Measured on renders of the reference head (README): the HOG box against the landmarks the predictor
  // finds from it.
  return BoxMapping{0.013f, 0.103f, 1.10f};
}

FaceBox landmark_bounds(const Landmarks68& points) {
  glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const glm::vec2& p : points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  return {lo.x, lo.y, hi.x - lo.x, hi.y - lo.y};
}

glm::vec2 landmark_centre(const Landmarks68& points) {
  glm::vec2 c(0.0f);
  for (std::size_t k = 27; k < 48; ++k) c += points[k];
  return c / 21.0f;
}

FaceBox tracking_box(const Landmarks68& points, const BoxMapping& mapping) {
  const float w = landmark_bounds(points).width;
  const glm::vec2 c = landmark_centre(points) + glm::vec2(mapping.dx, mapping.dy) * w;
  const float side = mapping.scale * w;
  return {c.x - 0.5f * side, c.y - 0.5f * side, side, side};
}

Result<std::unique_ptr<LandmarkDetector>> make_dlib_landmark_detector(const DlibLandmarkConfig& config) {
  const std::string path = config.model_path.empty() ? std::string(PERSONA_DLIB_LANDMARK_MODEL) : config.model_path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Error{ErrorCode::not_found, "the dlib 68-point landmark model is missing (Debian: libdlib-data)", path};
  if (config.acquire_width < 80) return Error{ErrorCode::invalid_argument, "acquire_width below the detector's 80-pixel window", "landmarks"};
  if (config.check_every < 1) return Error{ErrorCode::invalid_argument, "check_every must be at least 1", "landmarks"};
  return capture([&]() -> std::unique_ptr<LandmarkDetector> {
    const auto start = std::chrono::steady_clock::now();
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(ErrorCode::not_found, "cannot open the landmark model", path);
    PackedShapePredictor predictor;
    try {
      predictor = PackedShapePredictor::deserialize(in);
    } catch (const dlib::error& e) {
      fail(ErrorCode::invalid_data, std::string("not a dlib shape predictor: ") + e.what(), path);
    } catch (const std::bad_alloc&) {
      fail(ErrorCode::invalid_data, "not a dlib shape predictor (sizes beyond memory)", path);
    }
    if (predictor.num_parts() != unsigned(kLandmarkCount))
      fail(ErrorCode::invalid_data, "the model predicts " + std::to_string(predictor.num_parts()) + " points, not 68",
           path);
    log::debug("dlib landmark model loaded in {:.0f} ms",
               std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    return std::make_unique<DlibLandmarkDetector>(config, std::move(predictor));
  });
}

}  // namespace persona

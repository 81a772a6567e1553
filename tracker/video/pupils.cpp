// Pupils inside the landmarks' eye contours. Each eye's region is converted to grey and resampled so
// that the eye is a fixed number of pixels wide; the iris is the darkest part of the opening, so a disc
// of the iris's expected size, flanked by sclera, is matched against the darkness inside the opening
// (dark pixels count for, bright ones against, pixels under the lids not at all). A disc that hangs
// over a lid loses nothing, and one that covers sclera loses, so the best disc is centred on the iris
// even when the lids hide part of it.
#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "persona/tracker/eyes.h"

namespace persona {
namespace {

// The eye is resampled to this width in pixels (corner to corner): enough for a sub-pixel centre,
// small enough that the disc filter is cheap.
constexpr float kCanonicalEyeWidth = 48.0f;
// The search region is the contour grown by this many canonical pixels (an eighth of the eye's width):
// the landmarks' lids often lie inside the real opening, above the iris when the eye looks down (on
// the reference head's renders the iris's mean error is 3.5 px grown by 6, 4.9 px shrunk by 2). The
// lash lines this takes in are dark but long, which the kernel's flanks count against.
constexpr int kContourGrowth = 6;
// eye_blink's contrast cue: the share of the open eye's iris-sclera contrast left at which the eye
// counts as closed, and from which as open (renders: 0.22 of it left closed, 0.69 at eyeBlink 0.75).
constexpr float kClosedContrastShare = 0.3f;
constexpr float kOpenContrastShare = 0.7f;
// The sclera flanks of the iris kernel: out to this many iris radii on either side, over this many
// iris radii above and below the centre line.
constexpr float kFlankReach = 1.7f;
constexpr float kFlankHeight = 0.5f;

float length(glm::vec2 v) { return std::sqrt(v.x * v.x + v.y * v.y); }

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// The kernel's best centre (canonical pixels), and the iris-sclera contrast there.
struct DiscMatch {
  glm::vec2 centre{0.0f};
  float contrast = 0.0f;  // (flanks' mean grey - disc's mean grey) / 255, inside the opening
  bool ok = false;
};

DiscMatch match_disc(const cv::Mat& grey, const cv::Mat& opening, float radius) {
  DiscMatch out;
  // The threshold between iris and the rest: 40% of the way from the opening's darkest pixels (5th
  // percentile: the iris) to its brightest (95th: the sclera). Skin inside the contour, where the
  // landmarks miss the lids, falls near or above it and weighs little either way.
  std::vector<std::uint8_t> values;
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x)
      if (opening.at<std::uint8_t>(y, x)) values.push_back(grey.at<std::uint8_t>(y, x));
  if (values.size() < 16) return out;
  auto percentile = [&](double q) {
    auto it = values.begin() + std::ptrdiff_t(q * double(values.size() - 1));
    std::nth_element(values.begin(), it, values.end());
    return double(*it);
  };
  const double darkest = percentile(0.05), brightest = percentile(0.95);
  const double threshold = darkest + 0.4 * (brightest - darkest);
  // Signed darkness: + for iris, - for sclera, 0 outside the opening.
  cv::Mat signed_dark(grey.size(), CV_32F, cv::Scalar(0));
  int bright_n = 0, dark_n = 0;
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      if (!opening.at<std::uint8_t>(y, x)) continue;
      const double g = grey.at<std::uint8_t>(y, x);
      signed_dark.at<float>(y, x) = float(threshold - g);
      ++(g > threshold ? bright_n : dark_n);
    }
  if (bright_n == 0 || dark_n == 0) return out;
  // The kernel: the iris's disc, flanked left and right by the sclera the iris sits between. The
  // flanks count darkness against a centre, so a lash line along a lid, as dark as an iris but long,
  // scores less than the iris.
  const int r = int(std::ceil(radius));
  const int reach = int(std::ceil(kFlankReach * radius));
  cv::Mat kernel(2 * r + 1, 2 * reach + 1, CV_32F, cv::Scalar(0));
  double disc_area = 0, flank_area = 0;
  for (int y = -r; y <= r; ++y)
    for (int x = -reach; x <= reach; ++x) {
      // Anti-aliased edge: the disc's coverage of each pixel, approximately.
      const float inside = std::clamp(radius + 0.5f - std::sqrt(float(x * x + y * y)), 0.0f, 1.0f);
      const bool flank = std::abs(x) > r && float(std::abs(y)) <= kFlankHeight * radius;
      kernel.at<float>(y + r, x + reach) = flank ? -1.0f : inside;
      disc_area += inside;
      flank_area += flank ? 1.0 : 0.0;
    }
  // The flanks weigh half the disc in all.
  for (int y = 0; y < kernel.rows; ++y)
    for (int x = 0; x < kernel.cols; ++x)
      if (kernel.at<float>(y, x) < 0.0f) kernel.at<float>(y, x) = float(-0.5 * disc_area / std::max(1.0, flank_area));
  cv::Mat score;
  cv::filter2D(signed_dark, score, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  // Only centres inside the opening.
  cv::Mat masked(score.size(), CV_32F, cv::Scalar(-1e30));
  score.copyTo(masked, opening);
  cv::Point best;
  double best_value = 0;
  cv::minMaxLoc(masked, nullptr, &best_value, nullptr, &best);
  if (!(best_value > 0)) return out;
  // Sub-pixel: a parabola through the best score and its neighbours, in x and in y.
  auto refine = [&](int dx, int dy) {
    const int x0 = best.x - dx, y0 = best.y - dy, x1 = best.x + dx, y1 = best.y + dy;
    if (x0 < 0 || y0 < 0 || x1 >= score.cols || y1 >= score.rows) return 0.0f;
    const float a = score.at<float>(y0, x0), b = score.at<float>(best.y, best.x), c = score.at<float>(y1, x1);
    const float den = a - 2.0f * b + c;
    return den < 0.0f ? std::clamp(0.5f * (a - c) / den, -0.5f, 0.5f) : 0.0f;
  };
  out.centre = {float(best.x) + refine(1, 0), float(best.y) + refine(0, 1)};
  // The contrast between the iris and the sclera beside it: the kernel's disc against its flanks,
  // both inside the opening. An open eye shows white on either side of a dark iris; a closed one
  // shows skin and lashes, which differ little.
  double disc_sum = 0, flank_sum = 0;
  int disc_n = 0, flank_n = 0;
  for (int ky = 0; ky < kernel.rows; ++ky)
    for (int kx = 0; kx < kernel.cols; ++kx) {
      const int x = best.x + kx - reach, y = best.y + ky - r;
      if (x < 0 || y < 0 || x >= grey.cols || y >= grey.rows || !opening.at<std::uint8_t>(y, x)) continue;
      const float k = kernel.at<float>(ky, kx);
      if (k >= 0.5f) disc_sum += grey.at<std::uint8_t>(y, x), ++disc_n;
      else if (k < 0.0f) flank_sum += grey.at<std::uint8_t>(y, x), ++flank_n;
    }
  if (disc_n == 0 || flank_n == 0) return out;
  out.contrast = float((flank_sum / flank_n - disc_sum / disc_n) / 255.0);
  out.ok = true;
  return out;
}

Pupil locate_one(const cv::Mat& rgb, const Landmarks68& points, EyeSide side, const PupilConfig& config) {
  Pupil out;
  const std::array<glm::vec2, 6> contour = eye_contour(points, side);
  out.aspect_ratio = eye_aspect_ratio(points, side);
  const float width = length(contour[3] - contour[0]);
  for (const glm::vec2& p : contour)
    if (p.x < 0.0f || p.y < 0.0f || p.x > float(rgb.cols) || p.y > float(rgb.rows)) {
      out.status = PupilStatus::outside_frame;
      return out;
    }
  if (!(width >= config.min_eye_width_px)) {
    out.status = PupilStatus::too_small;
    return out;
  }
  if (out.aspect_ratio < config.closed_aspect_ratio) {
    out.status = PupilStatus::closed;
    return out;
  }
  // The region: the contour's bounds plus the growth below, clipped to the frame.
  glm::vec2 lo = contour[0], hi = contour[0];
  for (const glm::vec2& p : contour) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const float margin = float(kContourGrowth + 1) / kCanonicalEyeWidth * width;
  const int x0 = std::max(0, int(std::floor(lo.x - margin))), y0 = std::max(0, int(std::floor(lo.y - margin)));
  const int x1 = std::min(rgb.cols, int(std::ceil(hi.x + margin))), y1 = std::min(rgb.rows, int(std::ceil(hi.y + margin)));
  if (x1 - x0 < 2 || y1 - y0 < 2) {
    out.status = PupilStatus::too_small;
    return out;
  }
  const float scale = kCanonicalEyeWidth / width;
  cv::Mat grey_roi, grey;
  cv::cvtColor(rgb(cv::Rect(x0, y0, x1 - x0, y1 - y0)), grey_roi, cv::COLOR_RGB2GRAY);
  cv::resize(grey_roi, grey, cv::Size(), scale, scale, scale < 1.0f ? cv::INTER_AREA : cv::INTER_LINEAR);
  // To canonical pixels and back: landmarks have pixel centres at +0.5, as OpenCV's resize does.
  auto to_canonical = [&](glm::vec2 p) { return (p - glm::vec2(float(x0), float(y0))) * scale; };
  std::array<cv::Point, 6> polygon;
  for (std::size_t k = 0; k < 6; ++k) {
    const glm::vec2 c = to_canonical(contour[k]) - 0.5f;
    polygon[k] = cv::Point(int(std::lround(c.x)), int(std::lround(c.y)));
  }
  cv::Mat opening(grey.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(opening, polygon.data(), 6, cv::Scalar(255));
  cv::dilate(opening, opening,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * kContourGrowth + 1, 2 * kContourGrowth + 1)));
  const DiscMatch m = match_disc(grey, opening, config.iris_radius_per_eye_width * kCanonicalEyeWidth);
  if (!m.ok) {
    out.status = PupilStatus::no_iris;
    return out;
  }
  out.status = PupilStatus::found;
  out.centre = (m.centre + 0.5f) / scale + glm::vec2(float(x0), float(y0));
  // Trust: how open the eye is, and how clearly a dark iris stands between white sclera.
  out.confidence = smoothstep(config.closed_aspect_ratio, config.open_aspect_ratio, out.aspect_ratio) *
                   smoothstep(config.closed_contrast, config.open_contrast, m.contrast);
  out.contrast = m.contrast;
  return out;
}

}  // namespace

std::array<glm::vec2, 6> eye_contour(const Landmarks68& points, EyeSide side) {
  if (side == EyeSide::right) return {points[36], points[37], points[38], points[39], points[40], points[41]};
  return {points[45], points[44], points[43], points[42], points[47], points[46]};
}

float eye_aspect_ratio(const Landmarks68& points, EyeSide side) {
  const std::array<glm::vec2, 6> c = eye_contour(points, side);
  const float width = length(c[3] - c[0]);
  if (!(width > 0.0f)) return 0.0f;
  return (length(c[1] - c[5]) + length(c[2] - c[4])) / (2.0f * width);
}

float eye_blink(const Pupil& pupil, const Pupil& open, const PupilConfig& config) {
  if (pupil.status == PupilStatus::closed) return 1.0f;
  const auto measurable = [](const Pupil& p) {
    return p.status != PupilStatus::too_small && p.status != PupilStatus::outside_frame;
  };
  if (!measurable(pupil) || !measurable(open)) return 0.0f;
  const float span = open.aspect_ratio - config.closed_aspect_ratio;
  const float lids = span > 0.0f ? std::clamp((open.aspect_ratio - pupil.aspect_ratio) / span, 0.0f, 1.0f) : 0.0f;
  // The iris and its white say "closed" only where the open eye showed them clearly: on small or
  // low-contrast eyes (GRID's 20-pixel eyes, contrast 0.06-0.19) a glance down loses them too.
  const bool iris_known = open.status == PupilStatus::found && open.confidence >= config.trusted_open_confidence &&
                          open.contrast > 0.0f;
  if (!iris_known) return lids;
  if (pupil.status == PupilStatus::no_iris) return 1.0f;
  const float no_white = 1.0f - smoothstep(kClosedContrastShare, kOpenContrastShare, pupil.contrast / open.contrast);
  return std::max(lids, no_white);
}

const char* to_string(PupilStatus status) {
  switch (status) {
    case PupilStatus::found: return "found";
    case PupilStatus::closed: return "closed";
    case PupilStatus::too_small: return "too_small";
    case PupilStatus::outside_frame: return "outside_frame";
    case PupilStatus::no_iris: return "no_iris";
  }
  return "?";
}

Result<FramePupils> locate_pupils(const VideoFrame& frame, const FrameLandmarks& landmarks, const PupilConfig& config) {
  if (frame.empty() || frame.rgb.size() != std::size_t(frame.width) * std::size_t(frame.height) * 3)
    return Error{ErrorCode::invalid_argument, "the frame's pixels do not match its size", "pupils"};
  if (!landmarks.has_face()) return Error{ErrorCode::invalid_argument, "the landmarks have no face", "pupils"};
  for (const glm::vec2& p : landmarks.points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      return Error{ErrorCode::invalid_argument, "a landmark is not finite", "pupils"};
  if (!(config.min_eye_width_px > 0.0f && config.closed_aspect_ratio < config.open_aspect_ratio &&
        config.iris_radius_per_eye_width > 0.0f && config.iris_radius_per_eye_width < 0.5f))
    return Error{ErrorCode::invalid_argument, "pupil settings out of range", "pupils"};
  return capture([&] {
    const cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
    FramePupils out;
    for (EyeSide side : {EyeSide::right, EyeSide::left})
      out.eyes[std::size_t(side)] = locate_one(rgb, landmarks.points, side, config);
    return out;
  });
}

}  // namespace persona

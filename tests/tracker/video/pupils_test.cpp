// locate_pupils and eye_blink on drawn eyes (CPU, also under ASan + UBSan): skin with a white almond
// opening and a dark iris at a known place, and the landmarks on the opening's outline; eyes at the
// frame's edge and degenerate contours must give a stated result, never a read out of bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "persona/tracker/eyes.h"

namespace persona {
namespace {

constexpr float kEyeWidth = 60.0f;

// One eye's six contour points (iBUG order for that side) between corners at outer and inner.
void place_eye(Landmarks68& points, EyeSide side, glm::vec2 outer, glm::vec2 inner, float half_height) {
  const glm::vec2 a = outer + (inner - outer) / 3.0f, b = outer + 2.0f * (inner - outer) / 3.0f;
  const glm::vec2 up(0.0f, -half_height), down(0.0f, half_height);
  if (side == EyeSide::right) {
    points[36] = outer, points[37] = a + up, points[38] = b + up, points[39] = inner, points[40] = b + down,
    points[41] = a + down;
  } else {
    points[45] = outer, points[44] = a + up, points[43] = b + up, points[42] = inner, points[47] = b + down,
    points[46] = a + down;
  }
}

struct Drawn {
  VideoFrame frame;
  FrameLandmarks landmarks;
};

// A 320x160 frame of skin with two eyes, each iris `iris_dx` pixels from its eye's centre (towards
// the image's right); `open` 0 draws closed lids (skin only).
Drawn draw(float iris_dx, bool open = true, glm::vec2 shift = {0.0f, 0.0f}) {
  cv::Mat img(160, 320, CV_8UC3, cv::Scalar(190, 150, 125));
  Drawn out;
  out.landmarks.mode = LandmarkMode::tracked;
  out.landmarks.confidence = 1.0f;
  for (auto& p : out.landmarks.points) p = glm::vec2(160.0f, 120.0f) + shift;
  const float half = 0.2f * kEyeWidth;  // aspect ratio about 0.27
  for (EyeSide side : {EyeSide::right, EyeSide::left}) {
    const float cx = (side == EyeSide::right ? 90.0f : 230.0f) + shift.x, cy = 70.0f + shift.y;
    const glm::vec2 left(cx - 0.5f * kEyeWidth, cy), right(cx + 0.5f * kEyeWidth, cy);
    place_eye(out.landmarks.points, side, side == EyeSide::right ? left : right, side == EyeSide::right ? right : left,
              open ? half : 0.02f * kEyeWidth);
    if (!open) continue;
    cv::Mat eye(img.size(), CV_8U, cv::Scalar(0));
    cv::ellipse(eye, cv::Point(int(cx), int(cy)), cv::Size(int(0.5f * kEyeWidth), int(1.3f * half)), 0, 0, 360,
                cv::Scalar(255), -1, cv::LINE_AA);
    cv::Mat iris(img.size(), CV_8U, cv::Scalar(0));
    cv::circle(iris, cv::Point2f(cx + iris_dx, cy), 0.207f * kEyeWidth, cv::Scalar(255), -1, cv::LINE_AA);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x)
        if (eye.at<std::uint8_t>(y, x)) {
          const float w = float(eye.at<std::uint8_t>(y, x)) / 255.0f, i = float(iris.at<std::uint8_t>(y, x)) / 255.0f;
          const cv::Vec3f sclera(235, 232, 228), brown(55, 38, 28), skin(190, 150, 125);
          const cv::Vec3f c = (1 - w) * skin + w * ((1 - i) * sclera + i * brown);
          img.at<cv::Vec3b>(y, x) = cv::Vec3b(std::uint8_t(c[0]), std::uint8_t(c[1]), std::uint8_t(c[2]));
        }
  }
  out.frame.width = img.cols;
  out.frame.height = img.rows;
  out.frame.rgb.assign(img.data, img.data + img.total() * 3);
  return out;
}

// Measured: the iris centre within 0.12 px of where it was drawn (0 and +-8 px off centre), confidence
// 1 (aspect ratio 0.40, contrast 0.72). Bounds: 1 px, confidence over 0.9.
TEST(Pupils, FindsADrawnIris) {
  for (float dx : {-8.0f, 0.0f, 8.0f}) {
    const Drawn d = draw(dx);
    auto pupils = locate_pupils(d.frame, d.landmarks);
    ASSERT_TRUE(pupils.ok()) << pupils.error().describe();
    for (EyeSide side : {EyeSide::right, EyeSide::left}) {
      const Pupil& p = (*pupils)[side];
      const glm::vec2 truth((side == EyeSide::right ? 90.0f : 230.0f) + dx + 0.5f, 70.5f);
      std::printf("iris at %+.0f px: %s, error %.2f px, confidence %.2f, aspect ratio %.3f, contrast %.2f\n",
                  double(dx), to_string(p.status), double(glm::length(p.centre - truth)), double(p.confidence),
                  double(p.aspect_ratio), double(p.contrast));
      EXPECT_EQ(p.status, PupilStatus::found);
      EXPECT_LT(glm::length(p.centre - truth), 1.0f);
      EXPECT_GT(p.confidence, 0.9f);
    }
  }
}

// Closed lids: the status says so, eye_blink is 1 against the open eye and 0 for the open eye itself.
TEST(Pupils, ClosedEyesAndBlinks) {
  const Drawn open = draw(0.0f), closed = draw(0.0f, false);
  auto o = locate_pupils(open.frame, open.landmarks);
  auto c = locate_pupils(closed.frame, closed.landmarks);
  ASSERT_TRUE(o.ok() && c.ok());
  for (EyeSide side : {EyeSide::right, EyeSide::left}) {
    EXPECT_EQ((*c)[side].status, PupilStatus::closed);
    EXPECT_EQ((*c)[side].confidence, 0.0f);
    EXPECT_EQ(eye_blink((*c)[side], (*o)[side]), 1.0f);
    EXPECT_LT(eye_blink((*o)[side], (*o)[side]), 0.05f);
  }
}

// Eyes at and beyond the frame's edges, and degenerate contours: stated results, no errors, no reads
// outside the frame (ASan).
TEST(Pupils, EdgesAndDegenerateEyes) {
  for (glm::vec2 shift : {glm::vec2(-55.0f, 0.0f), glm::vec2(-61.0f, 0.0f), glm::vec2(0.0f, -58.0f),
                          glm::vec2(0.0f, 75.0f), glm::vec2(59.0f, 0.0f)}) {
    Drawn d = draw(0.0f);
    for (auto& p : d.landmarks.points) p += shift;
    auto pupils = locate_pupils(d.frame, d.landmarks);
    ASSERT_TRUE(pupils.ok()) << pupils.error().describe();
    for (const Pupil& p : pupils->eyes) {
      if (p.status != PupilStatus::found) {
        EXPECT_EQ(p.confidence, 0.0f);
      }
      EXPECT_TRUE(std::isfinite(p.centre.x) && std::isfinite(p.centre.y));
    }
  }
  Drawn d = draw(0.0f);
  for (int k = 36; k < 48; ++k) d.landmarks.points[std::size_t(k)] = {100.0f, 70.0f};  // a point, not an eye
  auto points = locate_pupils(d.frame, d.landmarks);
  ASSERT_TRUE(points.ok());
  for (const Pupil& p : points->eyes) EXPECT_EQ(p.status, PupilStatus::too_small);
  VideoFrame tiny;
  tiny.width = 3;
  tiny.height = 2;
  tiny.rgb.assign(18, 100);
  auto small = locate_pupils(tiny, draw(0.0f).landmarks);
  ASSERT_TRUE(small.ok());
  for (const Pupil& p : small->eyes) EXPECT_EQ(p.status, PupilStatus::outside_frame);
  PupilConfig bad;
  bad.iris_radius_per_eye_width = 0.0f;
  EXPECT_EQ(locate_pupils(d.frame, d.landmarks, bad).error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace persona

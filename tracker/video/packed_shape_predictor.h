#pragma once
// dlib's shape predictor (Kazemi and Sullivan's cascade of regression forests) with its trees packed
// for speed. dlib keeps each of the model's 240000 leaf vectors (68 points, 544 bytes) in an allocation
// of its own and adds them one tree at a time, so a prediction waits on a cache miss per leaf: 6 ms
// per face here. Packed, each cascade level's splits and leaves are contiguous, all its trees are
// walked first (they depend only on that level's pixel samples) and the leaves are summed with the
// next ones prefetched. The arithmetic is dlib's, in dlib's order: the shapes are identical
// (tests/tracker/video: PackedShapePredictor.MatchesDlib).
#include <istream>
#include <vector>

#include <dlib/image_processing.h>
#include <dlib/opencv/cv_image.h>

namespace persona {

class PackedShapePredictor {
 public:
  // Reads what dlib::serialize(shape_predictor) writes; throws dlib::serialization_error.
  static PackedShapePredictor deserialize(std::istream& in);

  unsigned long num_parts() const { return static_cast<unsigned long>(initial_shape_.size() / 2); }

  // As dlib::shape_predictor::operator() on the same image and box.
  dlib::full_object_detection operator()(const dlib::cv_image<unsigned char>& image, const dlib::rectangle& box) const;

 private:
  struct Level {
    std::vector<unsigned long> anchor_idx;            // the pixel samples: an anchor point ...
    std::vector<dlib::vector<float, 2>> deltas;       // ... and an offset from it
    std::vector<dlib::impl::split_feature> splits;    // trees x splits_per_tree
    std::vector<float> leaves;                        // trees x leaves_per_tree x shape size
    unsigned long trees = 0, splits_per_tree = 0;
  };
  dlib::matrix<float, 0, 1> initial_shape_;
  std::vector<Level> levels_;
};

}  // namespace persona

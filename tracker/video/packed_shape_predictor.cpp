#include "packed_shape_predictor.h"

#include <algorithm>
#include <string>

namespace persona {
namespace {

// How many trees ahead the leaf sum prefetches: enough to cover a memory latency with the adds of
// the trees in between (each leaf is 9 cache lines).
constexpr unsigned long kPrefetchTrees = 8;

// shape += leaf, in blocks of 8 that the compiler turns into vector adds (element by element, so the
// sums are the same as dlib's).
void add(float* __restrict shape, const float* __restrict leaf, unsigned long dims) {
  unsigned long d = 0;
  for (; d + 8 <= dims; d += 8)
    for (unsigned long k = 0; k < 8; ++k) shape[d + k] += leaf[d + k];
  for (; d < dims; ++d) shape[d] += leaf[d];
}

}  // namespace

PackedShapePredictor PackedShapePredictor::deserialize(std::istream& in) {
  // dlib's format (dlib/image_processing/shape_predictor.h, version 1), read into dlib's own types.
  int version = 0;
  dlib::deserialize(version, in);
  if (version != 1) throw dlib::serialization_error("unexpected shape predictor version " + std::to_string(version));
  PackedShapePredictor out;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;
  dlib::deserialize(out.initial_shape_, in);
  dlib::deserialize(forests, in);
  dlib::deserialize(anchor_idx, in);
  dlib::deserialize(deltas, in);
  if (anchor_idx.size() != forests.size() || deltas.size() != forests.size())
    throw dlib::serialization_error("shape predictor: cascade levels disagree");
  const long dims = out.initial_shape_.size();
  for (std::size_t l = 0; l < forests.size(); ++l) {
    Level level;
    level.anchor_idx = std::move(anchor_idx[l]);
    level.deltas = std::move(deltas[l]);
    if (level.anchor_idx.size() != level.deltas.size())
      throw dlib::serialization_error("shape predictor: pixel anchors and offsets disagree");
    for (unsigned long a : level.anchor_idx)
      if (long(2 * a + 1) >= dims) throw dlib::serialization_error("shape predictor: an anchor beyond the shape");
    level.trees = forests[l].size();
    level.splits_per_tree = forests[l].empty() ? 0 : forests[l][0].splits.size();
    for (auto& tree : forests[l]) {
      // dlib's trees are complete: leaves = splits + 1, the same depth throughout.
      if (tree.splits.size() != level.splits_per_tree || tree.leaf_values.size() != level.splits_per_tree + 1)
        throw dlib::serialization_error("shape predictor: trees of different shapes");
      for (const auto& s : tree.splits)
        if (s.idx1 >= level.deltas.size() || s.idx2 >= level.deltas.size())
          throw dlib::serialization_error("shape predictor: a split on a missing pixel");
      level.splits.insert(level.splits.end(), tree.splits.begin(), tree.splits.end());
      for (const auto& leaf : tree.leaf_values) {
        if (leaf.size() != dims) throw dlib::serialization_error("shape predictor: a leaf of the wrong size");
        level.leaves.insert(level.leaves.end(), leaf.begin(), leaf.end());
      }
      tree = {};  // free as we go: the unpacked model is as large as the packed one
    }
    out.levels_.push_back(std::move(level));
  }
  return out;
}

dlib::full_object_detection PackedShapePredictor::operator()(const dlib::cv_image<unsigned char>& image,
                                                             const dlib::rectangle& box) const {
  dlib::matrix<float, 0, 1> current = initial_shape_;
  const unsigned long dims = static_cast<unsigned long>(current.size());
  std::vector<float> samples;
  std::vector<unsigned long> leaf_of;
  for (const Level& level : levels_) {
    dlib::impl::extract_feature_pixel_values(image, box, current, initial_shape_, level.anchor_idx, level.deltas,
                                             samples);
    // Walk every tree of the level (dlib's regression_tree::operator()).
    leaf_of.resize(level.trees);
    const unsigned long n = level.splits_per_tree;
    for (unsigned long t = 0; t < level.trees; ++t) {
      const dlib::impl::split_feature* splits = level.splits.data() + t * n;
      unsigned long i = 0;
      while (i < n) {
        const dlib::impl::split_feature& s = splits[i];
        i = samples[s.idx1] - samples[s.idx2] > s.thresh ? 2 * i + 1 : 2 * i + 2;
      }
      leaf_of[t] = (t * (n + 1) + (i - n)) * dims;
    }
    // Sum the leaves in tree order, as dlib does, fetching a few trees ahead.
    float* shape = &current(0);
    const float* leaves = level.leaves.data();
    for (unsigned long t = 0; t < level.trees; ++t) {
      if (t + kPrefetchTrees < level.trees) {
        const char* next = reinterpret_cast<const char*>(leaves + leaf_of[t + kPrefetchTrees]);
        for (unsigned long b = 0; b < dims * sizeof(float); b += 64) __builtin_prefetch(next + b);
      }
      add(shape, leaves + leaf_of[t], dims);
    }
  }
  const dlib::point_transform_affine to_image = dlib::impl::unnormalizing_tform(box);
  std::vector<dlib::point> parts(dims / 2);
  for (unsigned long k = 0; k < parts.size(); ++k) parts[k] = to_image(dlib::impl::location(current, k));
  return dlib::full_object_detection(box, parts);
}

}  // namespace persona

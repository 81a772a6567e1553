#pragma once
// Speaker adaptation for recognition (speaker profiles): one MLLR mean transform and variance scale
// per feature stream (the model's three 13-dimensional streams), estimated from the Viterbi state
// alignment of a speaker's lines to their scripts and handed to PocketSphinx through its public
// ps_update_mllr. The en-us model is phonetically tied (PTM): every state of a base phone scores
// from that phone's codebook, so the alignment's base phone names the Gaussians a frame belongs to.
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/error.h"

namespace persona::speech {

// The acoustic model's Gaussians (PocketSphinx "means" and "variances" files).
struct GaussianCodebooks {
  int n_codebooks = 0;
  int n_streams = 0;
  int n_densities = 0;
  std::vector<int> stream_dims;
  std::vector<int> stream_offset;  // where each stream starts in a frame's feature vector
  int dims = 0;                    // sum of stream_dims
  std::vector<float> mean, var;    // [codebook][stream][density][dim] as in the files; variances floored

  static Result<GaussianCodebooks> load(const std::filesystem::path& means, const std::filesystem::path& variances,
                                        float variance_floor);
  // Start of codebook `c`, stream `s`, density 0; densities follow each other stream_dims[s] apart.
  std::size_t at(int c, int s) const {
    return (static_cast<std::size_t>(c) * static_cast<std::size_t>(dims) + static_cast<std::size_t>(stream_offset[static_cast<std::size_t>(s)])) *
           static_cast<std::size_t>(n_densities);
  }
};

// Accumulates the statistics of aligned frames and solves the transform.
class MllrEstimator {
 public:
  explicit MllrEstimator(const GaussianCodebooks& model);
  // One frame: its feature vector (all streams, concatenated) and the codebook of its aligned state.
  void add_frame(const float* feature, int codebook);
  double frames() const { return frames_; }
  int dims() const { return g_.dims; }  // of a frame's feature vector
  // Adds another estimator's statistics (of the same model): one estimator per thread, summed.
  MllrEstimator& operator+=(const MllrEstimator& other);
  // The transform in PocketSphinx's MLLR text format (ps_mllr_read). `prior_frames` frames of
  // pseudo-data at the identity shrink the estimate towards no change when little speech was seen.
  // `variances`: also one variance scale per dimension (else 1).
  std::string solve(double prior_frames, bool variances = false) const;
  // The identity transform in the same format.
  static std::string identity(const GaussianCodebooks& model);
  // Whether `text` is a transform of that format for `model`'s streams, with finite numbers; else `why`.
  static bool check(const std::string& text, const GaussianCodebooks& model, std::string& why);

 private:
  std::size_t occ_at(int codebook, int stream) const {
    return (static_cast<std::size_t>(codebook) * static_cast<std::size_t>(g_.n_streams) + static_cast<std::size_t>(stream)) *
           static_cast<std::size_t>(g_.n_densities);
  }
  // f(occupancy, where the density's mean starts) for every density of `stream` that saw data.
  template <class F>
  void each_seen(int stream, F&& f) const {
    const auto dim = static_cast<std::size_t>(g_.stream_dims[static_cast<std::size_t>(stream)]);
    for (int c = 0; c < g_.n_codebooks; ++c)
      for (std::size_t d = 0; d < static_cast<std::size_t>(g_.n_densities); ++d)
        if (const double occ = occ_[occ_at(c, stream) + d]; occ > 0) f(occ, g_.at(c, stream) + d * dim);
  }

  const GaussianCodebooks& g_;
  std::vector<double> occ_;    // [codebook][stream][density]: summed posteriors
  std::vector<double> first_;  // laid out as the means: summed posterior x observation
  std::vector<double> second_; // laid out as the means: summed posterior x observation^2
  double frames_ = 0;
};

}  // namespace persona::speech

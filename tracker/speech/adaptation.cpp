#include "adaptation.h"

#include <sphinxbase/bio.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include <fmt/format.h>

namespace persona::speech {
namespace fs = std::filesystem;

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// One sphinx "gauden" parameter file: header, byte-order word, then int32 n_codebooks, n_streams,
// n_densities, the stream lengths and a float32 array (its length first), optionally a checksum.
// Read with bio_fread only (byte swapping, checksum): sphinxbase's header, array and checksum
// readers exit the process on bad data.
Result<std::vector<float>> read_gauden(const fs::path& file, int& n_cb, int& n_st, int& n_den, std::vector<int>& lens) {
  auto bad = [&](const std::string& what) { return Error{ErrorCode::invalid_data, what, file.string()}; };
  std::unique_ptr<std::FILE, FileCloser> fp(std::fopen(file.string().c_str(), "rb"));
  if (!fp) return Error{ErrorCode::not_found, "cannot open the acoustic model's Gaussians", file.string()};
  // The text header by hand: bio_readhdr exits the process on a malformed one.
  bool checksum = false;
  char line[256];
  if (!std::fgets(line, sizeof line, fp.get()) || std::string(line) != "s3\n") return bad("not a sphinx parameter file");
  for (int n = 0;; ++n) {
    if (n > 100 || !std::fgets(line, sizeof line, fp.get())) return bad("no end to the file header");
    std::istringstream words(line);
    std::string name, value;
    words >> name >> value;
    if (name == "endhdr") break;
    if (name == "chksum0" && value == "yes") checksum = true;
  }
  uint32 magic = 0;
  if (std::fread(&magic, 4, 1, fp.get()) != 1) return bad("truncated file header");
  int32 swap = 0;
  if (magic == 0x44332211u) swap = 1;
  else if (magic != 0x11223344u) return bad("unknown byte order");
  uint32 sum = 0;
  int32 head[3];
  if (bio_fread(head, 4, 3, fp.get(), swap, &sum) != 3 || head[0] <= 0 || head[1] <= 0 || head[2] <= 0 ||
      head[1] > 8 || head[0] > 100000 || head[2] > 100000)
    return bad("bad codebook dimensions");
  n_cb = head[0];
  n_st = head[1];
  n_den = head[2];
  std::vector<int32> l(static_cast<std::size_t>(n_st));
  if (bio_fread(l.data(), 4, n_st, fp.get(), swap, &sum) != n_st) return bad("truncated stream lengths");
  std::size_t dims = 0;
  lens.clear();
  for (int32 v : l) {
    if (v <= 0 || v > 1000) return bad("bad stream length");
    lens.push_back(v);
    dims += static_cast<std::size_t>(v);
  }
  int32 n = 0;
  if (bio_fread(&n, 4, 1, fp.get(), swap, &sum) != 1 ||
      static_cast<std::size_t>(n) != static_cast<std::size_t>(n_cb) * static_cast<std::size_t>(n_den) * dims)
    return bad("parameter count does not match the dimensions");
  std::vector<float> data(static_cast<std::size_t>(n));
  if (bio_fread(data.data(), 4, n, fp.get(), swap, &sum) != n) return bad("truncated parameters");
  if (checksum) {
    uint32 stored = 0;
    if (bio_fread(&stored, 4, 1, fp.get(), swap, nullptr) != 1 || stored != sum) return bad("checksum mismatch");
  }
  return data;
}

}  // namespace

Result<GaussianCodebooks> GaussianCodebooks::load(const fs::path& means, const fs::path& variances, float variance_floor) {
  GaussianCodebooks g;
  auto m = read_gauden(means, g.n_codebooks, g.n_streams, g.n_densities, g.stream_dims);
  if (!m) return m.error();
  int vc = 0, vs = 0, vd = 0;
  std::vector<int> vl;
  auto v = read_gauden(variances, vc, vs, vd, vl);
  if (!v) return v.error();
  if (vc != g.n_codebooks || vs != g.n_streams || vd != g.n_densities || vl != g.stream_dims)
    return Error{ErrorCode::invalid_data, "means and variances differ in shape", variances.string()};
  g.mean = std::move(m.value());
  g.var = std::move(v.value());
  for (float& x : g.var) x = std::max(x, variance_floor);
  for (int d : g.stream_dims) {
    g.stream_offset.push_back(g.dims);
    g.dims += d;
  }
  return g;
}

MllrEstimator::MllrEstimator(const GaussianCodebooks& model)
    : g_(model),
      occ_(static_cast<std::size_t>(model.n_codebooks * model.n_streams * model.n_densities), 0.0),
      first_(model.mean.size(), 0.0),
      second_(model.mean.size(), 0.0) {}

void MllrEstimator::add_frame(const float* feature, int codebook) {
  if (codebook < 0 || codebook >= g_.n_codebooks) return;
  const auto n_den = static_cast<std::size_t>(g_.n_densities);
  std::vector<double> logp(n_den);
  for (int s = 0; s < g_.n_streams; ++s) {
    const auto dim = static_cast<std::size_t>(g_.stream_dims[static_cast<std::size_t>(s)]);
    const float* o = feature + g_.stream_offset[static_cast<std::size_t>(s)];
    const std::size_t base = g_.at(codebook, s);
    // Posterior of each density given the frame (the codebook's mixture weights taken as equal).
    double best = -1e300;
    for (std::size_t d = 0; d < n_den; ++d) {
      const float* mu = &g_.mean[base + d * dim];
      const float* var = &g_.var[base + d * dim];
      double acc = 0;
      for (std::size_t k = 0; k < dim; ++k) {
        const double diff = double(o[k]) - mu[k];
        acc += diff * diff / var[k] + std::log(double(var[k]));
      }
      logp[d] = -0.5 * acc;
      best = std::max(best, logp[d]);
    }
    double total = 0;
    for (auto& p : logp) total += (p = std::exp(p - best));
    const std::size_t occ_base = occ_at(codebook, s);
    for (std::size_t d = 0; d < n_den; ++d) {
      const double gamma = logp[d] / total;
      if (gamma < 1e-5) continue;
      occ_[occ_base + d] += gamma;
      for (std::size_t k = 0; k < dim; ++k) {
        first_[base + d * dim + k] += gamma * o[k];
        second_[base + d * dim + k] += gamma * double(o[k]) * o[k];
      }
    }
  }
  frames_ += 1;
}

MllrEstimator& MllrEstimator::operator+=(const MllrEstimator& other) {
  for (std::size_t i = 0; i < occ_.size(); ++i) occ_[i] += other.occ_[i];
  for (std::size_t i = 0; i < first_.size(); ++i) {
    first_[i] += other.first_[i];
    second_[i] += other.second_[i];
  }
  frames_ += other.frames_;
  return *this;
}

namespace {

// Header and one stream's A (row-major), b and variance scales h, as ps_mllr_read expects.
void write_stream(std::string& out, const Eigen::MatrixXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& h) {
  out += fmt::format("{}\n", a.rows());
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) out += fmt::format("{:.7g} ", a(i, j));
    out += "\n";
  }
  for (Eigen::Index i = 0; i < b.size(); ++i) out += fmt::format("{:.7g} ", b(i));
  out += "\n";
  for (Eigen::Index i = 0; i < h.size(); ++i) out += fmt::format("{:.7g} ", h(i));
  out += "\n";
}

}  // namespace

std::string MllrEstimator::identity(const GaussianCodebooks& model) {
  std::string out = fmt::format("1\n{}\n", model.n_streams);
  for (int d : model.stream_dims) write_stream(out, Eigen::MatrixXd::Identity(d, d), Eigen::VectorXd::Zero(d), Eigen::VectorXd::Ones(d));
  return out;
}

bool MllrEstimator::check(const std::string& text, const GaussianCodebooks& model, std::string& why) {
  std::istringstream in(text);
  int n_class = 0, n_streams = 0;
  if (!(in >> n_class >> n_streams) || n_class != 1 || n_streams != model.n_streams) {
    why = fmt::format("expected 1 class and {} streams", model.n_streams);
    return false;
  }
  for (int s = 0; s < n_streams; ++s) {
    int dim = 0;
    if (!(in >> dim) || dim != model.stream_dims[static_cast<std::size_t>(s)]) {
      why = fmt::format("stream {} should have {} dimensions", s, model.stream_dims[static_cast<std::size_t>(s)]);
      return false;
    }
    for (int k = 0; k < dim * dim + 2 * dim; ++k) {
      double v = 0;
      if (!(in >> v) || !std::isfinite(v) || (k >= dim * dim + dim && v <= 0)) {
        why = fmt::format("stream {}: number {} is missing, not finite or a variance scale <= 0", s, k);
        return false;
      }
    }
  }
  std::string rest;
  if (in >> rest) {
    why = "text after the last stream";
    return false;
  }
  return true;
}

std::string MllrEstimator::solve(double prior_frames, bool variances) const {
  std::string out = fmt::format("1\n{}\n", g_.n_streams);
  for (int s = 0; s < g_.n_streams; ++s) {
    const int dim = g_.stream_dims[static_cast<std::size_t>(s)];
    const auto udim = static_cast<std::size_t>(dim);
    // Row i of W = [A b] solves G_i w = k_i, G_i = sum occ / var_i xi xi^T, k_i = sum first_i / var_i xi,
    // xi = [mu; 1] (diagonal covariances: one small system per dimension).
    std::vector<Eigen::MatrixXd> gm(udim, Eigen::MatrixXd::Zero(dim + 1, dim + 1));
    std::vector<Eigen::VectorXd> kv(udim, Eigen::VectorXd::Zero(dim + 1));
    double occupancy = 0;
    Eigen::VectorXd xi(dim + 1);
    each_seen(s, [&](double occ, std::size_t at) {
      occupancy += occ;
      for (std::size_t k = 0; k < udim; ++k) xi(static_cast<Eigen::Index>(k)) = g_.mean[at + k];
      xi(dim) = 1.0;
      for (std::size_t i = 0; i < udim; ++i) {
        const double inv = 1.0 / g_.var[at + i];
        gm[i].noalias() += (occ * inv) * xi * xi.transpose();
        kv[i].noalias() += (first_[at + i] * inv) * xi;
      }
    });
    Eigen::MatrixXd a = Eigen::MatrixXd::Identity(dim, dim);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(dim);
    if (occupancy > 0) {
      for (std::size_t i = 0; i < udim; ++i) {
        // The prior: prior_frames of average data lying exactly on the identity row.
        Eigen::VectorXd w0 = Eigen::VectorXd::Zero(dim + 1);
        w0(static_cast<Eigen::Index>(i)) = 1.0;
        const Eigen::MatrixXd p = (prior_frames / occupancy) * gm[i];
        Eigen::MatrixXd lhs = gm[i] + p;
        lhs.diagonal().array() += 1e-6 * lhs.diagonal().mean();
        const Eigen::VectorXd w = lhs.ldlt().solve(kv[i] + p * w0);
        if (!w.allFinite()) continue;
        a.row(static_cast<Eigen::Index>(i)) = w.head(dim).transpose();
        b(static_cast<Eigen::Index>(i)) = w(dim);
      }
    }
    Eigen::VectorXd h = Eigen::VectorXd::Ones(dim);
    if (variances && occupancy > 0) {
      // Scale_i = mean over the data of (o_i - adapted mu_i)^2 / var_i, shrunk like the means.
      Eigen::VectorXd num = Eigen::VectorXd::Zero(dim);
      Eigen::VectorXd mu(dim);
      each_seen(s, [&](double occ, std::size_t at) {
        for (std::size_t k = 0; k < udim; ++k) mu(static_cast<Eigen::Index>(k)) = g_.mean[at + k];
        const Eigen::VectorXd m2 = a * mu + b;
        for (std::size_t i = 0; i < udim; ++i) {
          const auto ii = static_cast<Eigen::Index>(i);
          num(ii) += (second_[at + i] - 2 * m2(ii) * first_[at + i] + occ * m2(ii) * m2(ii)) / g_.var[at + i];
        }
      });
      h = ((num.array() + prior_frames) / (occupancy + prior_frames)).max(0.05).matrix();
    }
    write_stream(out, a, b, h);
  }
  return out;
}

}  // namespace persona::speech

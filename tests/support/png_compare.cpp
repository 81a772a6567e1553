// Compares two screenshots a program under test wrote (the viewer's): the mean absolute grey difference
// over a box of the picture, and each picture's grey standard deviation there (an empty picture has
// none). Usage:
//   persona_png_compare A.png B.png [--box x0,y0,x1,y1 (fractions of the size)] [--min-diff D] [--min-std S]
// Exit 0 when the difference is at least D and both deviations at least S; 1 when not; 2 when a file
// cannot be read or the sizes differ.
#include <stb_image.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Grey {
  int width = 0, height = 0;
  std::vector<double> v;
};

bool load(const char* path, Grey& out) {
  int channels = 0;
  unsigned char* rgb = stbi_load(path, &out.width, &out.height, &channels, 3);
  if (!rgb) return false;
  out.v.resize(std::size_t(out.width) * std::size_t(out.height));
  for (std::size_t i = 0; i < out.v.size(); ++i) out.v[i] = (rgb[3 * i] + rgb[3 * i + 1] + rgb[3 * i + 2]) / 3.0;
  stbi_image_free(rgb);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s A.png B.png [--box x0,y0,x1,y1] [--min-diff D] [--min-std S]\n", argv[0]);
    return 2;
  }
  double box[4] = {0, 0, 1, 1}, min_diff = 0, min_std = 0;
  for (int i = 3; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--box")) {
      if (std::sscanf(argv[i + 1], "%lf,%lf,%lf,%lf", &box[0], &box[1], &box[2], &box[3]) != 4) return 2;
    } else if (!std::strcmp(argv[i], "--min-diff")) {
      min_diff = std::atof(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--min-std")) {
      min_std = std::atof(argv[i + 1]);
    } else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  Grey a, b;
  if (!load(argv[1], a) || !load(argv[2], b)) {
    std::fprintf(stderr, "cannot read %s or %s as an image\n", argv[1], argv[2]);
    return 2;
  }
  if (a.width != b.width || a.height != b.height) {
    std::fprintf(stderr, "sizes differ: %dx%d and %dx%d\n", a.width, a.height, b.width, b.height);
    return 2;
  }
  const int x0 = int(box[0] * a.width), y0 = int(box[1] * a.height);
  const int x1 = int(box[2] * a.width), y1 = int(box[3] * a.height);
  if (x1 <= x0 || y1 <= y0) return 2;
  double diff = 0, sum[2] = {0, 0}, sq[2] = {0, 0};
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(a.width) + std::size_t(x);
      diff += std::abs(a.v[i] - b.v[i]);
      sum[0] += a.v[i];
      sum[1] += b.v[i];
      sq[0] += a.v[i] * a.v[i];
      sq[1] += b.v[i] * b.v[i];
    }
  const double n = double(x1 - x0) * double(y1 - y0);
  double sd[2];
  for (int k = 0; k < 2; ++k) sd[k] = std::sqrt(std::max(0.0, sq[k] / n - (sum[k] / n) * (sum[k] / n)));
  diff /= n;
  std::printf("mean difference %.3f, grey standard deviation %.2f and %.2f\n", diff, sd[0], sd[1]);
  return diff >= min_diff && std::min(sd[0], sd[1]) >= min_std ? 0 : 1;
}

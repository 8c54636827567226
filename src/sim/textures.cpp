// Procedural surface textures (see textures.hpp). Every shape is drawn with wrap-around,
// so each tile is exactly periodic; the pyramid's 2x2 box filter keeps the period.
//
// Base channel (albedo): walls 0.55, floor 0.35, ceiling 0.78, each with a faint
// low-frequency value noise (periods >= 0.5 m: shading, no corners).
// Detail channel (added times the room's texture level, times detail_gain):
//   walls   : posters (photo-like noise, "text" lines, charts; dark frames), small
//             fixtures (switches, sockets, stains) and fine paint speckle;
//   floor   : square tiles with dark grout and per-tile shade, terrazzo flecks, stains;
//   ceiling : acoustic panels with grid lines, perforation dots, bright light panels.
// Everything is in metres at generation and converted to texels.

#include "textures.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace rovar::sim::internal {
namespace {

using Rng = std::mt19937_64;

double Uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

double SignedUniform(Rng& rng, double lo, double hi) {
  const double v = Uniform(rng, lo, hi);
  return std::bernoulli_distribution(0.5)(rng) ? v : -v;
}

int Wrap(int i, int n) { return ((i % n) + n) % n; }

// Periodic value noise in [-1, 1]: `cells` random lattice values per period, smoothstep
// interpolation, added times `amplitude` to `m` (CV_32F, n x n).
void AddValueNoise(cv::Mat& m, int cells, double amplitude, Rng& rng) {
  const int n = m.rows;
  std::vector<float> lattice(static_cast<size_t>(cells) * static_cast<size_t>(cells));
  for (float& v : lattice) v = static_cast<float>(Uniform(rng, -1.0, 1.0));
  auto at = [&](int i, int j) {
    return lattice[static_cast<size_t>(Wrap(j, cells)) * static_cast<size_t>(cells) +
                   static_cast<size_t>(Wrap(i, cells))];
  };
  const double scale = static_cast<double>(cells) / n;
  for (int y = 0; y < n; ++y) {
    const double gy = (y + 0.5) * scale - 0.5;
    const int j = static_cast<int>(std::floor(gy));
    double ty = gy - j;
    ty = ty * ty * (3.0 - 2.0 * ty);
    float* row = m.ptr<float>(y);
    for (int x = 0; x < n; ++x) {
      const double gx = (x + 0.5) * scale - 0.5;
      const int i = static_cast<int>(std::floor(gx));
      double tx = gx - i;
      tx = tx * tx * (3.0 - 2.0 * tx);
      const double top = at(i, j) + tx * (at(i + 1, j) - at(i, j));
      const double bottom = at(i, j + 1) + tx * (at(i + 1, j + 1) - at(i, j + 1));
      row[x] += static_cast<float>(amplitude * (top + ty * (bottom - top)));
    }
  }
}

// A painter on the periodic detail tile, in metres.
class Canvas {
 public:
  Canvas(cv::Mat& m, double texel_m) : m_(m), n_(m.rows), inv_texel_(1.0 / texel_m) {}

  int Texels(double metres) const { return std::max(1, static_cast<int>(metres * inv_texel_)); }

  // Sets (or adds to) the rectangle [x, x + w) x [y, y + h), wrapping.
  void Rect(double x_m, double y_m, double w_m, double h_m, float value, bool add = false) {
    const int x0 = static_cast<int>(std::floor(x_m * inv_texel_));
    const int y0 = static_cast<int>(std::floor(y_m * inv_texel_));
    const int w = Texels(w_m), h = Texels(h_m);
    for (int dy = 0; dy < h; ++dy) {
      float* row = m_.ptr<float>(Wrap(y0 + dy, n_));
      for (int dx = 0; dx < w; ++dx) {
        float& v = row[Wrap(x0 + dx, n_)];
        v = add ? v + value : value;
      }
    }
  }

  // A frame of width `line_m` around the rectangle.
  void Frame(double x_m, double y_m, double w_m, double h_m, double line_m, float value) {
    Rect(x_m, y_m, w_m, line_m, value);
    Rect(x_m, y_m + h_m - line_m, w_m, line_m, value);
    Rect(x_m, y_m, line_m, h_m, value);
    Rect(x_m + w_m - line_m, y_m, line_m, h_m, value);
  }

  void Disc(double cx_m, double cy_m, double r_m, float value) {
    const double cx = cx_m * inv_texel_, cy = cy_m * inv_texel_, r = r_m * inv_texel_;
    const int x0 = static_cast<int>(std::floor(cx - r)), x1 = static_cast<int>(std::ceil(cx + r));
    const int y0 = static_cast<int>(std::floor(cy - r)), y1 = static_cast<int>(std::ceil(cy + r));
    for (int y = y0; y <= y1; ++y) {
      float* row = m_.ptr<float>(Wrap(y, n_));
      for (int x = x0; x <= x1; ++x) {
        const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        if (dx * dx + dy * dy <= r * r) row[Wrap(x, n_)] = value;
      }
    }
  }

  // Periodic value noise restricted to a rectangle (for poster content).
  void NoiseRect(double x_m,
                 double y_m,
                 double w_m,
                 double h_m,
                 double feature_m,
                 double amplitude,
                 Rng& rng) {
    const int x0 = static_cast<int>(std::floor(x_m * inv_texel_));
    const int y0 = static_cast<int>(std::floor(y_m * inv_texel_));
    const int w = Texels(w_m), h = Texels(h_m);
    const double cell = std::max(2.0, feature_m * inv_texel_);
    const int cw = static_cast<int>(std::ceil(w / cell)) + 2;
    const int ch = static_cast<int>(std::ceil(h / cell)) + 2;
    std::vector<float> lattice(static_cast<size_t>(cw) * static_cast<size_t>(ch));
    for (float& v : lattice) v = static_cast<float>(Uniform(rng, -1.0, 1.0));
    for (int dy = 0; dy < h; ++dy) {
      const double gy = dy / cell;
      const int j = static_cast<int>(gy);
      double ty = gy - j;
      ty = ty * ty * (3.0 - 2.0 * ty);
      float* row = m_.ptr<float>(Wrap(y0 + dy, n_));
      for (int dx = 0; dx < w; ++dx) {
        const double gx = dx / cell;
        const int i = static_cast<int>(gx);
        double tx = gx - i;
        tx = tx * tx * (3.0 - 2.0 * tx);
        auto at = [&](int a, int b) {
          return lattice[static_cast<size_t>(b) * static_cast<size_t>(cw) + static_cast<size_t>(a)];
        };
        const double top = at(i, j) + tx * (at(i + 1, j) - at(i, j));
        const double bottom = at(i, j + 1) + tx * (at(i + 1, j + 1) - at(i, j + 1));
        row[Wrap(x0 + dx, n_)] += static_cast<float>(amplitude * (top + ty * (bottom - top)));
      }
    }
  }

 private:
  cv::Mat& m_;
  int n_;
  double inv_texel_;
};

void WallDetail(cv::Mat& d, double period_m, double texel_m, Rng& rng) {
  Canvas c(d, texel_m);
  const double area = period_m * period_m;
  // Fine paint speckle everywhere.
  AddValueNoise(d, std::max(4, static_cast<int>(period_m / 0.04)), 0.05, rng);
  // Posters and notice boards.
  const int posters = static_cast<int>(std::lround(0.9 * area));
  for (int k = 0; k < posters; ++k) {
    const double w = Uniform(rng, 0.25, 1.0), h = Uniform(rng, 0.25, 0.9);
    const double x = Uniform(rng, 0.0, period_m), y = Uniform(rng, 0.0, period_m);
    const float fill = static_cast<float>(SignedUniform(rng, 0.1, 0.4));
    c.Rect(x, y, w, h, fill);
    const int kind = std::uniform_int_distribution<int>(0, 2)(rng);
    const double margin = 0.03;
    if (kind == 0) {  // photo
      c.NoiseRect(x + margin, y + margin, w - 2 * margin, h - 2 * margin, Uniform(rng, 0.02, 0.06),
                  0.45, rng);
    } else if (kind == 1) {  // text: lines of dark "words"
      const double line_h = Uniform(rng, 0.012, 0.03);
      const float ink = fill > 0.0f ? -0.45f : 0.45f;
      for (double ly = y + margin; ly + line_h < y + h - margin; ly += 2.0 * line_h) {
        double lx = x + margin;
        while (lx < x + w - margin) {
          const double word = std::min(Uniform(rng, 0.03, 0.12), x + w - margin - lx);
          if (word > 0.01) c.Rect(lx, ly, word, line_h, ink);
          lx += word + Uniform(rng, 0.01, 0.03);
        }
      }
    } else {  // chart: a grid of shaded cells
      const double cell = Uniform(rng, 0.04, 0.1);
      for (double cy = y + margin; cy + cell < y + h - margin; cy += cell) {
        for (double cx = x + margin; cx + cell < x + w - margin; cx += cell) {
          c.Rect(cx, cy, cell * 0.85, cell * 0.85, static_cast<float>(Uniform(rng, -0.45, 0.45)));
        }
      }
    }
    c.Frame(x, y, w, h, 0.012, -0.5f);
  }
  // Small fixtures and marks: switches, sockets, stains.
  const int fixtures = static_cast<int>(std::lround(12.0 * area));
  for (int k = 0; k < fixtures; ++k) {
    const double x = Uniform(rng, 0.0, period_m), y = Uniform(rng, 0.0, period_m);
    const float value = static_cast<float>(SignedUniform(rng, 0.2, 0.5));
    if (std::bernoulli_distribution(0.5)(rng)) {
      c.Rect(x, y, Uniform(rng, 0.02, 0.09), Uniform(rng, 0.02, 0.09), value);
    } else {
      c.Disc(x, y, Uniform(rng, 0.01, 0.04), value);
    }
  }
}

void FloorDetail(cv::Mat& d, double period_m, double texel_m, Rng& rng) {
  Canvas c(d, texel_m);
  const int tiles = std::max(1, static_cast<int>(std::lround(period_m / 0.5)));
  const double tile = period_m / tiles;
  for (int j = 0; j < tiles; ++j) {
    for (int i = 0; i < tiles; ++i) {
      c.Rect(i * tile, j * tile, tile, tile, static_cast<float>(Uniform(rng, -0.15, 0.15)));
    }
  }
  // Terrazzo: fine noise and flecks.
  AddValueNoise(d, std::max(4, static_cast<int>(period_m / 0.03)), 0.12, rng);
  const int flecks = static_cast<int>(std::lround(60.0 * period_m * period_m));
  for (int k = 0; k < flecks; ++k) {
    c.Disc(Uniform(rng, 0.0, period_m), Uniform(rng, 0.0, period_m), Uniform(rng, 0.006, 0.02),
           static_cast<float>(SignedUniform(rng, 0.2, 0.45)));
  }
  const int stains = static_cast<int>(std::lround(1.5 * period_m * period_m));
  for (int k = 0; k < stains; ++k) {
    c.Disc(Uniform(rng, 0.0, period_m), Uniform(rng, 0.0, period_m), Uniform(rng, 0.03, 0.12),
           static_cast<float>(SignedUniform(rng, 0.1, 0.3)));
  }
  for (int i = 0; i < tiles; ++i) {  // grout on top
    c.Rect(i * tile, 0.0, 0.012, period_m, -0.35f);
    c.Rect(0.0, i * tile, period_m, 0.012, -0.35f);
  }
}

void CeilingDetail(cv::Mat& d, double period_m, double texel_m, Rng& rng) {
  Canvas c(d, texel_m);
  const int panels = std::max(1, static_cast<int>(std::lround(period_m / 0.6)));
  const double panel = period_m / panels;
  const int dots = static_cast<int>(std::lround(300.0 * period_m * period_m));
  for (int k = 0; k < dots; ++k) {
    c.Disc(Uniform(rng, 0.0, period_m), Uniform(rng, 0.0, period_m), Uniform(rng, 0.004, 0.012),
           -0.3f);
  }
  const int lights = std::max(1, static_cast<int>(std::lround(0.15 * period_m * period_m)));
  for (int k = 0; k < lights; ++k) {
    const int i = std::uniform_int_distribution<int>(0, panels - 1)(rng);
    const int j = std::uniform_int_distribution<int>(0, panels - 1)(rng);
    c.Rect(i * panel + 0.05, j * panel + 0.05, panel - 0.1, panel - 0.1, 0.3f);
    c.Frame(i * panel + 0.05, j * panel + 0.05, panel - 0.1, panel - 0.1, 0.02, -0.3f);
  }
  for (int i = 0; i < panels; ++i) {
    c.Rect(i * panel, 0.0, 0.02, period_m, -0.35f);
    c.Rect(0.0, i * panel, period_m, 0.02, -0.35f);
  }
}

}  // namespace

uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

TextureLayers MakeTextureLayers(
    SurfaceClass surface, int size, double texel_m, double detail_gain, uint64_t seed) {
  CHECK(size >= 16 && (size & (size - 1)) == 0) << "texture size must be a power of two >= 16";
  CHECK(texel_m > 0.0) << "texel_m must be > 0";
  Rng rng(Mix64(seed ^ (0x51ed2701ULL * (static_cast<uint64_t>(surface) + 1))));
  const double period_m = size * texel_m;
  TextureLayers out;
  out.texel_m = texel_m;
  out.base.create(size, size, CV_32F);
  out.detail = cv::Mat(size, size, CV_32F, cv::Scalar(0.0f));
  cv::Mat& base = out.base;
  cv::Mat& detail = out.detail;
  const int coarse = std::max(2, static_cast<int>(std::lround(period_m / 1.0)));
  switch (surface) {
    case SurfaceClass::kWall:
      base.setTo(0.55f);
      AddValueNoise(base, coarse, 0.06, rng);
      AddValueNoise(base, 2 * coarse, 0.03, rng);
      WallDetail(detail, period_m, texel_m, rng);
      break;
    case SurfaceClass::kFloor:
      base.setTo(0.35f);
      AddValueNoise(base, coarse, 0.06, rng);
      FloorDetail(detail, period_m, texel_m, rng);
      break;
    case SurfaceClass::kCeiling:
      base.setTo(0.78f);
      AddValueNoise(base, coarse, 0.03, rng);
      CeilingDetail(detail, period_m, texel_m, rng);
      break;
  }
  cv::max(cv::min(detail, 0.6), -0.6, detail);
  detail *= detail_gain;
  return out;
}

TexturePyramid MakePyramid(const TextureLayers& layers, double level) {
  TexturePyramid out;
  out.size = layers.base.rows;
  cv::Mat albedo = layers.base + level * layers.detail;
  cv::max(cv::min(albedo, 0.98), 0.02, albedo);
  cv::Mat level0;
  albedo.convertTo(level0, CV_8U, 255.0);
  out.levels.push_back(level0);
  for (int n = out.size / 2; n >= 1; n /= 2) {
    cv::Mat next;
    cv::resize(out.levels.back(), next, cv::Size(n, n), 0.0, 0.0, cv::INTER_AREA);
    out.levels.push_back(next);
  }
  out.Finish();
  return out;
}

void TexturePyramid::Finish() {
  CHECK(!levels.empty() && levels.size() <= static_cast<size_t>(kMaxLevels))
      << "texture pyramid must have 1.." << kMaxLevels << " levels";
  last_ = static_cast<int>(levels.size()) - 1;
  for (int l = 0; l <= last_; ++l) {
    const cv::Mat& m = levels[static_cast<size_t>(l)];
    CHECK(m.isContinuous() && m.type() == CV_8U && m.rows == (size >> l) && m.cols == m.rows);
    data_[l] = m.ptr<uchar>(0);
    mask_[l] = m.rows - 1;
    shift_[l] = 0;
    while ((1 << shift_[l]) < m.rows) ++shift_[l];
    scale_[l] = 1.0f / static_cast<float>(1 << l);
    offset_[l] = 0.5f * scale_[l] - 0.5f + kShift;
  }
}

}  // namespace rovar::sim::internal

#include "background_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "util/target_clones.h"

namespace mocap {

namespace {

// Relative brightness flicker a static pixel shows in compressed video; floors var_s with the
// sensor noise.
constexpr float kBrightnessFlicker = 0.02f;
// 1.4826 · MAD estimates σ of a Gaussian.
constexpr float kMadToSigma = 1.4826f;
// Learning samples further than this many robust σ from the median are outliers (people).
constexpr float kInlierSigmas = 2.5f;
// The variance of |∇S|² (Sobel / 8, both components) over that of S, for white noise: 2 · 12 / 64.
constexpr float kGradientNoise = 2.0f * 12.0f / 64.0f;

float median(float* v, int n) {
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

float medianAbsDeviation(const float* v, int n, float med, float* scratch) {
  for (int i = 0; i < n; ++i) scratch[i] = std::fabs(v[i] - med);
  return median(scratch, n);
}

// The Sobel gradient (kernel / 8: a unit gradient) at x of the row `s`, with `up` and `down` the
// rows above and below; x − 1 and x + 1 must be readable (a padded plane).
inline void sobelAt(const float* __restrict up, const float* __restrict s,
                    const float* __restrict down, int x, float& gx, float& gy) {
  gx = 0.125f * ((up[x + 1] + 2.0f * s[x + 1] + down[x + 1]) -
                 (up[x - 1] + 2.0f * s[x - 1] + down[x - 1]));
  gy = 0.125f * ((down[x - 1] + 2.0f * down[x] + down[x + 1]) -
                 (up[x - 1] + 2.0f * up[x] + up[x + 1]));
}

// dst = 1 where at least `k` of the 3×3 pixels around (replicated at the border) are 1; src
// and dst are CV_8U planes of 0 and 1. One counting pass serves both the majority vote and the
// erosion; the two take 0.037 ms at 320×240, cv::medianBlur and cv::erode 0.064 ms.
void countAtLeast3x3(const cv::Mat& src, int k, cv::Mat& padded, std::vector<std::uint8_t>& column,
                     cv::Mat& dst) {
  const int w = src.cols, h = src.rows;
  cv::copyMakeBorder(src, padded, 1, 1, 1, 1, cv::BORDER_REPLICATE);  // from src's parent if a ROI
  column.resize(static_cast<size_t>(w) + 2);
  dst.create(src.size(), CV_8U);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* __restrict a = padded.ptr<std::uint8_t>(y);
    const std::uint8_t* __restrict b = padded.ptr<std::uint8_t>(y + 1);
    const std::uint8_t* __restrict c = padded.ptr<std::uint8_t>(y + 2);
    std::uint8_t* __restrict col = column.data();
    for (int x = 0; x < w + 2; ++x) col[x] = static_cast<std::uint8_t>(a[x] + b[x] + c[x]);
    std::uint8_t* __restrict out = dst.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) out[x] = (col[x] + col[x + 1] + col[x + 2]) >= k;
  }
}

}  // namespace

bool BackgroundOptions::Check() const {
  return learn_frames >= 1 && learn_frames <= 1000 && threshold > 0.0 && shadow_min >= 0.0 &&
         shadow_min <= 1.0 && adapt_rate >= 0.0 && adapt_rate <= 1.0 && sensor_noise > 0.0 &&
         min_chroma_sigma > 0.0 && texture_threshold >= 0.0;
}

void BackgroundModel::Planes::resize(size_t n) {
  for (std::vector<float>* v : {&r, &g, &s, &var_r, &var_g, &var_s, &var_n}) v->assign(n, 0.0f);
}

BackgroundModel::BackgroundModel(cv::Size size, const BackgroundOptions& options)
    : size_(size), options_(options) {
  if (size.width <= 0 || size.height <= 0) throw std::invalid_argument("empty background size");
  if (!options.Check()) throw std::invalid_argument("invalid background options");
}

void BackgroundModel::setOptions(const BackgroundOptions& options) {
  if (!options.Check()) throw std::invalid_argument("invalid background options");
  options_ = options;
}

void BackgroundModel::reset() {
  model_ = Planes();
  learning_.clear();
  learned_ = false;
  gain_ = 1.0;
  texture_model_valid_ = false;
}

float BackgroundModel::chromaFloor() const {
  return static_cast<float>(options_.min_chroma_sigma * options_.min_chroma_sigma);
}

float BackgroundModel::sensorFloor() const {
  return static_cast<float>(3.0 * options_.sensor_noise * options_.sensor_noise);
}

float BackgroundModel::brightnessFloor(float mean_s) const {
  const float flicker = kBrightnessFlicker * mean_s;
  return sensorFloor() + flicker * flicker;
}

void BackgroundModel::setPixel(size_t i, float r, float g, float s, float var_r, float var_g,
                               float var_s) {
  const float chroma_floor = chromaFloor();
  model_.r[i] = r;
  model_.g[i] = g;
  model_.s[i] = s;
  model_.var_r[i] = std::max(var_r, chroma_floor);
  model_.var_g[i] = std::max(var_g, chroma_floor);
  model_.var_s[i] = std::max(var_s, brightnessFloor(s));
  model_.var_n[i] = std::max(var_s, sensorFloor());
}

void BackgroundModel::addLearningFrame(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3 && bgr.size() == size_);
  if (learned_) return;
  learning_.push_back(bgr.clone());
  if (static_cast<int>(learning_.size()) >= options_.learn_frames) estimateFromLearningSet();
}

void BackgroundModel::estimateFromLearningSet() {
  const int n = static_cast<int>(learning_.size());
  std::vector<float> r(n), g(n), s(n), rc(n), gc(n), sc(n), scratch(n);
  model_.resize(static_cast<size_t>(size_.area()));
  const float chroma_sigma = std::sqrt(chromaFloor());

  for (int y = 0; y < size_.height; ++y) {
    for (int x = 0; x < size_.width; ++x) {
      for (int i = 0; i < n; ++i) {
        const cv::Vec3b& p = learning_[i].at<cv::Vec3b>(y, x);
        const float sum = static_cast<float>(p[0] + p[1] + p[2]);
        const float inv = 1.0f / std::max(sum, 1.0f);
        r[i] = p[2] * inv;
        g[i] = p[1] * inv;
        s[i] = sum;
      }
      // Robust centre and spread: median and MAD need the background in over half the frames.
      std::copy(r.begin(), r.end(), rc.begin());
      std::copy(g.begin(), g.end(), gc.begin());
      std::copy(s.begin(), s.end(), sc.begin());
      const float mr = median(rc.data(), n), mg = median(gc.data(), n), ms = median(sc.data(), n);
      const float noise_c = static_cast<float>(options_.sensor_noise) / std::max(ms, 1.0f);
      const float tr = kInlierSigmas *
                       std::max(kMadToSigma * medianAbsDeviation(r.data(), n, mr, scratch.data()),
                                chroma_sigma + noise_c);
      const float tg = kInlierSigmas *
                       std::max(kMadToSigma * medianAbsDeviation(g.data(), n, mg, scratch.data()),
                                chroma_sigma + noise_c);
      const float ts = kInlierSigmas *
                       std::max(kMadToSigma * medianAbsDeviation(s.data(), n, ms, scratch.data()),
                                std::sqrt(brightnessFloor(ms)));
      double sr = 0, sg = 0, ss = 0, srr = 0, sgg = 0, sss = 0;
      int inliers = 0;
      for (int i = 0; i < n; ++i) {
        if (std::fabs(r[i] - mr) > tr || std::fabs(g[i] - mg) > tg || std::fabs(s[i] - ms) > ts)
          continue;
        ++inliers;
        sr += r[i], sg += g[i], ss += s[i];
        srr += r[i] * r[i], sgg += g[i] * g[i], sss += s[i] * s[i];
      }
      const size_t at = static_cast<size_t>(y) * size_.width + x;
      if (inliers >= 2) {
        const float mean_r = static_cast<float>(sr / inliers);
        const float mean_g = static_cast<float>(sg / inliers);
        const float mean_s = static_cast<float>(ss / inliers);
        setPixel(at, mean_r, mean_g, mean_s, static_cast<float>(srr / inliers - mean_r * mean_r),
                 static_cast<float>(sgg / inliers - mean_g * mean_g),
                 static_cast<float>(sss / inliers - mean_s * mean_s));
      } else {
        setPixel(at, mr, mg, ms, 0.0f, 0.0f, 0.0f);
      }
    }
  }
  learning_.clear();
  learning_.shrink_to_fit();
  learned_ = true;
  texture_model_valid_ = false;
}

void BackgroundModel::learnFromImage(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3 && bgr.size() == size_);
  learning_.clear();
  model_.resize(static_cast<size_t>(size_.area()));
  for (int y = 0; y < size_.height; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size_.width; ++x) {
      const float sum = static_cast<float>(row[x][0] + row[x][1] + row[x][2]);
      const float inv = 1.0f / std::max(sum, 1.0f);
      setPixel(static_cast<size_t>(y) * size_.width + x, row[x][2] * inv, row[x][1] * inv, sum,
               0.0f, 0.0f, 0.0f);
    }
  }
  learned_ = true;
  texture_model_valid_ = false;
}

double BackgroundModel::estimateGain(const cv::Mat& bgr) const {
  // Median of observed / background brightness over a sparse grid of well-lit pixels: the
  // background dominates the frame, so the median is its gain. Too few well-lit pixels (a dark
  // scene) say nothing, and a gain outside [kMinGain, kMaxGain] is a scene change, not light.
  constexpr int kBins = 512;
  constexpr double kMaxRatio = 4.0, kMinGain = 0.4, kMaxGain = 2.5;
  std::array<int, kBins> hist{};
  int count = 0, grid = 0;
  for (int y = 1; y < size_.height; y += 4) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    const float* mean_s = &model_.s[static_cast<size_t>(y) * size_.width];
    for (int x = 1; x < size_.width; x += 4) {
      ++grid;
      if (mean_s[x] < 60.0f) continue;
      const double ratio = (row[x][0] + row[x][1] + row[x][2]) / mean_s[x];
      const int bin = std::min(kBins - 1, static_cast<int>(ratio / kMaxRatio * kBins));
      ++hist[bin];
      ++count;
    }
  }
  if (count < std::max(16, grid / 4)) return 1.0;
  int acc = 0;
  for (int b = 0; b < kBins; ++b) {
    acc += hist[b];
    if (2 * acc >= count) return std::clamp((b + 0.5) * kMaxRatio / kBins, kMinGain, kMaxGain);
  }
  return 1.0;
}

// classify, markTexture and adapt have AVX2 clones (util/target_clones.h): their per-pixel
// loops run twice as wide.
MOCAP_TARGET_CLONES("avx2")
void BackgroundModel::classify(const cv::Mat& bgr, cv::Mat& classes) {
  CV_Assert(learned_ && bgr.type() == CV_8UC3 && bgr.size() == size_);
  classes.create(size_, CV_8U);
  gain_ = options_.compensate_gain ? estimateGain(bgr) : 1.0;
  cv::split(bgr, planes_);

  const float thr2 = static_cast<float>(options_.threshold * options_.threshold);
  const float shadow_min = static_cast<float>(options_.shadow_min);
  const float gain = static_cast<float>(gain_);
  const float thr2_gain2 = thr2 * gain * gain;
  // Chromaticity noise of an observation of brightness S: var(R/S) ≈ (2/3)·σ²/S² for grey.
  const float chroma_noise = static_cast<float>(2.0 / 3.0 * options_.sensor_noise *
                                                options_.sensor_noise);
  const int w = size_.width;

  for (int y = 0; y < size_.height; ++y) {
    const std::uint8_t* __restrict pb = planes_[0].ptr<std::uint8_t>(y);
    const std::uint8_t* __restrict pg = planes_[1].ptr<std::uint8_t>(y);
    const std::uint8_t* __restrict pr = planes_[2].ptr<std::uint8_t>(y);
    const size_t at = static_cast<size_t>(y) * w;
    const float* __restrict mr = &model_.r[at];
    const float* __restrict mg = &model_.g[at];
    const float* __restrict ms = &model_.s[at];
    const float* __restrict vr = &model_.var_r[at];
    const float* __restrict vg = &model_.var_g[at];
    const float* __restrict vs = &model_.var_s[at];
    std::uint8_t* __restrict out = classes.ptr<std::uint8_t>(y);
    // Branch-free so that the compiler vectorises it; see the class comment for the rules.
    for (int x = 0; x < w; ++x) {
      const float b = pb[x], g = pg[x], r = pr[x];
      const float sum = std::max(b + g + r, 1.0f);
      const float inv = 1.0f / sum;
      const float noise = chroma_noise * inv * inv;
      const float dr = r * inv - mr[x];
      const float dg = g * inv - mg[x];
      const float dc2 = dr * dr / (vr[x] + noise) + dg * dg / (vg[x] + noise);
      const float mean_s = gain * ms[x];
      const float ds = sum - mean_s;
      const int far = ds * ds > thr2_gain2 * vs[x];
      const int other_hue = dc2 > thr2;
      // Brightness counts only beyond the noise (far): then brighter is never a shadow, and
      // darker than shadow_min is too dark for one.
      const int brighter = ds > 0.0f;
      const int too_dark = sum < shadow_min * mean_s;
      const int foreground = other_hue | (far & (brighter | too_dark));
      // kForeground (2) when foreground, else kShadow (1) when far, else kBackground (0)
      out[x] = static_cast<std::uint8_t>(2 * foreground + (far & (foreground ^ 1)));
    }
  }
  if (options_.texture_threshold > 0.0) markTexture(classes);
}

void BackgroundModel::refreshTextureModel(int y0, int y1) {
  // By hand (sobelAt, as the frame's gradient in markTexture), a band of rows at a time, with
  // 1 / S_bg and 1 / the noise in the same pass.
  const int w = size_.width, h = size_.height;
  row_scratch_.resize(3 * (static_cast<size_t>(w) + 2));
  for (int y = y0; y < y1; ++y) {
    // The three rows around y, clamped at the top and bottom, each with a replicated pixel at
    // both ends.
    float* rows[3];
    for (int k = 0; k < 3; ++k) {
      rows[k] = &row_scratch_[k * (static_cast<size_t>(w) + 2)] + 1;
      const float* src = &model_.s[static_cast<size_t>(std::clamp(y + k - 1, 0, h - 1)) * w];
      std::copy(src, src + w, rows[k]);
      rows[k][-1] = src[0];
      rows[k][w] = src[w - 1];
    }
    const size_t at = static_cast<size_t>(y) * w;
    float* bx = texture_model_[0].ptr<float>(y);
    float* by = texture_model_[1].ptr<float>(y);
    float* inv_s = texture_model_[2].ptr<float>(y);
    float* inv_noise = texture_model_[3].ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      sobelAt(rows[0], rows[1], rows[2], x, bx[x], by[x]);
      inv_s[x] = 1.0f / std::max(model_.s[at + x], 1.0f);
      inv_noise[x] = 1.0f / (kGradientNoise * model_.var_n[at + x]);
    }
  }
}

cv::Rect BackgroundModel::activeTiles(const cv::Mat& classes) {
  // Tiles of kTextureTile² pixels holding a few colour foreground pixels (not a speck of noise),
  // and their neighbours: a tile is wider than the silhouette's texture_reach at 320×240.
  constexpr auto kForeground = static_cast<std::uint8_t>(PixelClass::kForeground);
  constexpr int kTileMinForeground = 6;
  const int w = size_.width, h = size_.height;
  const int tiles_x = (w + kTextureTile - 1) / kTextureTile;
  const int tiles_y = (h + kTextureTile - 1) / kTextureTile;
  tile_count_.assign(static_cast<size_t>(tiles_x) * tiles_y, 0);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* __restrict cls = classes.ptr<std::uint8_t>(y);
    int* count = &tile_count_[static_cast<size_t>(y / kTextureTile) * tiles_x];
    for (int tx = 0; tx < tiles_x; ++tx) {
      const int x1 = std::min(w, (tx + 1) * kTextureTile);
      int n = 0;
      for (int x = tx * kTextureTile; x < x1; ++x) n += cls[x] == kForeground;
      count[tx] += n;
    }
  }
  tile_active_.assign(tile_count_.size(), 0);
  int x0 = tiles_x, y0 = tiles_y, x1 = -1, y1 = -1;
  for (int ty = 0; ty < tiles_y; ++ty)
    for (int tx = 0; tx < tiles_x; ++tx) {
      if (tile_count_[static_cast<size_t>(ty) * tiles_x + tx] < kTileMinForeground) continue;
      for (int v = std::max(ty - 1, 0); v <= std::min(ty + 1, tiles_y - 1); ++v)
        for (int u = std::max(tx - 1, 0); u <= std::min(tx + 1, tiles_x - 1); ++u)
          tile_active_[static_cast<size_t>(v) * tiles_x + u] = 1;
      x0 = std::min(x0, std::max(tx - 1, 0));
      y0 = std::min(y0, std::max(ty - 1, 0));
      x1 = std::max(x1, std::min(tx + 1, tiles_x - 1));
      y1 = std::max(y1, std::min(ty + 1, tiles_y - 1));
    }
  if (x1 < 0) return cv::Rect();
  // The active tiles' box, with a margin of markTexture's two 3×3 passes' reach, so that every
  // pixel of an active tile sees its true neighbours.
  return cv::Rect(x0 * kTextureTile - 2, y0 * kTextureTile - 2, (x1 - x0 + 1) * kTextureTile + 4,
                  (y1 - y0 + 1) * kTextureTile + 4) &
         cv::Rect(0, 0, w, h);
}

MOCAP_TARGET_CLONES("avx2")
void BackgroundModel::markTexture(cv::Mat& classes) {
  // Where the pixel is the background seen through a shadow, or in other light, its brightness
  // is ratio · background's, and so is its gradient (ratio varying slowly): the mismatch
  // e = ∇S − ratio·∇S_bg is noise. A person hides the background's gradient and has their own.
  // Sobel's kernel / 8 is a unit gradient; the noise variance of each component is then
  // (12 / 64) · var(S), with var(S) the model's brightness variance without the flicker floor:
  // flicker brightens or darkens a whole neighbourhood and so makes no gradient.
  // What comes from the model (its gradients, 1 / S_bg, the noise) follows the slow adaptation:
  // a sixteenth of its rows is refreshed each frame.
  const int w = size_.width, h = size_.height;
  if (texture_model_[0].size() != size_ || !texture_model_valid_) {
    for (cv::Mat& m : texture_model_) m.create(size_, CV_32F);
    refreshTextureModel(0, h);
    texture_model_valid_ = true;
    texture_refresh_row_ = 0;
  } else {
    // A sixteenth of the rows a frame: all of them every 16 frames, at an even cost (the model
    // adapts by adapt_rate, 1 % a frame by default).
    const int rows = (h + 15) / 16;
    refreshTextureModel(texture_refresh_row_, std::min(h, texture_refresh_row_ + rows));
    texture_refresh_row_ = texture_refresh_row_ + rows >= h ? 0 : texture_refresh_row_ + rows;
  }

  // changed_ = 1 where the pixel is colour foreground or its score passes the threshold. The
  // score is only worth computing near colour foreground, since texture only ever extends it:
  // in the active tiles (activeTiles).
  constexpr auto kForeground = static_cast<std::uint8_t>(PixelClass::kForeground);
  constexpr auto kTexture = static_cast<std::uint8_t>(PixelClass::kTexture);
  const cv::Rect box = activeTiles(classes);
  if (box.empty()) return;  // no colour foreground to extend
  const int tiles_x = (w + kTextureTile - 1) / kTextureTile;
  const int tiles_y = (h + kTextureTile - 1) / kTextureTile;
  const cv::Rect frame(0, 0, w, h);
  // changed_ is set a pixel beyond the box, where the first pass reads.
  const cv::Rect read = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & frame;
  changed_.create(size_, CV_8U);
  for (int y = read.y; y < read.br().y; ++y) {
    const std::uint8_t* __restrict cls = classes.ptr<std::uint8_t>(y);
    std::uint8_t* __restrict out = changed_.ptr<std::uint8_t>(y);
    for (int x = read.x; x < read.br().x; ++x) out[x] = cls[x] == kForeground;
  }

  const float threshold = static_cast<float>(options_.texture_threshold * gain_ * gain_);
  padded_s_.create(h + 2, w + 2, CV_32F);
  for (int ty = 0; ty < tiles_y; ++ty) {
    const std::uint8_t* active = &tile_active_[static_cast<size_t>(ty) * tiles_x];
    if (std::find(active, active + tiles_x, 1) == active + tiles_x) continue;
    const int y0 = ty * kTextureTile, y1 = std::min(h, y0 + kTextureTile);
    // The band's brightness R + G + B, a row above and below it, with a replicated border, so
    // that the Sobel loop has no special cases (and vectorises).
    for (int y = std::max(y0 - 1, 0); y <= std::min(y1, h - 1); ++y) {
      const std::uint8_t* __restrict pb = planes_[0].ptr<std::uint8_t>(y);
      const std::uint8_t* __restrict pg = planes_[1].ptr<std::uint8_t>(y);
      const std::uint8_t* __restrict pr = planes_[2].ptr<std::uint8_t>(y);
      float* __restrict out = padded_s_.ptr<float>(y + 1);
      for (int x = 0; x < w; ++x) out[x + 1] = static_cast<float>(pb[x] + pg[x] + pr[x]);
      out[0] = out[1];
      out[w + 1] = out[w];
    }
    if (y0 == 0) padded_s_.row(1).copyTo(padded_s_.row(0));
    if (y1 == h) padded_s_.row(h).copyTo(padded_s_.row(h + 1));
    for (int tx = 0; tx < tiles_x;) {
      if (!active[tx]) {
        ++tx;
        continue;
      }
      int run_end = tx;
      while (run_end < tiles_x && active[run_end]) ++run_end;
      const int x0 = tx * kTextureTile, x1 = std::min(w, run_end * kTextureTile);
      tx = run_end;
      for (int y = y0; y < y1; ++y) {
        const float* __restrict up = padded_s_.ptr<float>(y) + 1;
        const float* __restrict s = padded_s_.ptr<float>(y + 1) + 1;
        const float* __restrict down = padded_s_.ptr<float>(y + 2) + 1;
        const float* __restrict bx = texture_model_[0].ptr<float>(y);
        const float* __restrict by = texture_model_[1].ptr<float>(y);
        const float* __restrict inv_s = texture_model_[2].ptr<float>(y);
        const float* __restrict inv_noise = texture_model_[3].ptr<float>(y);
        std::uint8_t* __restrict out = changed_.ptr<std::uint8_t>(y);
        for (int x = x0; x < x1; ++x) {
          float fx, fy;
          sobelAt(up, s, down, x, fx, fy);
          const float ratio = std::min(s[x] * inv_s[x], 4.0f);
          const float ex = fx - ratio * bx[x];
          const float ey = fy - ratio * by[x];
          out[x] |= (ex * ex + ey * ey) * inv_noise[x] > threshold;
        }
      }
    }
  }
  // A pixel's score is evidence for a change within a pixel of it (Sobel's reach), not at the
  // pixel itself: an outline scores on both its sides. And over gravel a pixel whose grain is
  // flat by chance scores nothing. So the evidence is first voted on (a 3×3 majority: fills such
  // gaps, drops scattered pixels, e.g. compression artefacts), then eroded by Sobel's reach
  // against pixels with no evidence: the outline's outer side goes, the inside stays.
  countAtLeast3x3(changed_(box), 5, padded_changed_, column_, voted_);
  cv::Mat eroded = changed_(box);
  countAtLeast3x3(voted_, 9, padded_changed_, column_, eroded);
  for (int y = box.y; y < box.br().y; ++y) {
    const std::uint8_t* __restrict inside = changed_.ptr<std::uint8_t>(y);
    std::uint8_t* __restrict out = classes.ptr<std::uint8_t>(y);
    // kTexture is 3: OR-ing it into background (0) or shadow (1) gives it, branch-free.
    static_assert(static_cast<int>(PixelClass::kTexture) == 3);
    for (int x = box.x; x < box.br().x; ++x)
      out[x] |= static_cast<std::uint8_t>((inside[x] & (out[x] != kForeground)) * kTexture);
  }
}

MOCAP_TARGET_CLONES("avx2")
void BackgroundModel::adapt(const cv::Mat& bgr, const cv::Mat& classes) {
  CV_Assert(learned_ && bgr.type() == CV_8UC3 && bgr.size() == size_ &&
            classes.type() == CV_8U && classes.size() == size_);
  if (options_.adapt_rate <= 0.0) return;
  // These rows were last updated kAdaptRowStride frames ago: catch up on all of them at once.
  const float rate =
      static_cast<float>(1.0 - std::pow(1.0 - options_.adapt_rate, kAdaptRowStride));
  const float chroma_floor = chromaFloor();
  const float sensor_floor = sensorFloor();
  const float inv_gain = static_cast<float>(1.0 / gain_);
  adapt_phase_ = (adapt_phase_ + 1) % kAdaptRowStride;
  for (int y = adapt_phase_; y < size_.height; y += kAdaptRowStride) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    const std::uint8_t* cls = classes.ptr<std::uint8_t>(y);
    const size_t at = static_cast<size_t>(y) * size_.width;
    for (int x = 0; x < size_.width; ++x) {
      if (cls[x] != static_cast<std::uint8_t>(PixelClass::kBackground)) continue;
      const size_t i = at + x;
      const float sum = static_cast<float>(row[x][0] + row[x][1] + row[x][2]);
      const float inv = 1.0f / std::max(sum, 1.0f);
      const float dr = row[x][2] * inv - model_.r[i];
      const float dg = row[x][1] * inv - model_.g[i];
      const float ds = sum * inv_gain - model_.s[i];
      model_.r[i] += rate * dr;
      model_.g[i] += rate * dg;
      model_.s[i] += rate * ds;
      model_.var_r[i] = std::max(model_.var_r[i] + rate * (dr * dr - model_.var_r[i]), chroma_floor);
      model_.var_g[i] = std::max(model_.var_g[i] + rate * (dg * dg - model_.var_g[i]), chroma_floor);
      model_.var_s[i] = std::max(model_.var_s[i] + rate * (ds * ds - model_.var_s[i]),
                                 brightnessFloor(model_.s[i]));
      model_.var_n[i] = std::max(model_.var_n[i] + rate * (ds * ds - model_.var_n[i]), sensor_floor);
    }
  }
}

}  // namespace mocap

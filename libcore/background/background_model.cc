#include "background_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace mocap {

namespace {

// Relative brightness flicker a static pixel shows in compressed video; floors var_s with the
// sensor noise.
constexpr float kBrightnessFlicker = 0.02f;
// 1.4826 · MAD estimates σ of a Gaussian.
constexpr float kMadToSigma = 1.4826f;
// Learning samples further than this many robust σ from the median are outliers (people).
constexpr float kInlierSigmas = 2.5f;

float median(float* v, int n) {
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

float medianAbsDeviation(const float* v, int n, float med, float* scratch) {
  for (int i = 0; i < n; ++i) scratch[i] = std::fabs(v[i] - med);
  return median(scratch, n);
}

}  // namespace

bool BackgroundOptions::Check() const {
  return learn_frames >= 1 && learn_frames <= 1000 && threshold > 0.0 && shadow_min >= 0.0 &&
         shadow_min <= 1.0 && adapt_rate >= 0.0 && adapt_rate <= 1.0 && sensor_noise > 0.0 &&
         min_chroma_sigma > 0.0;
}

void BackgroundModel::Planes::resize(size_t n) {
  for (std::vector<float>* v : {&r, &g, &s, &var_r, &var_g, &var_s}) v->assign(n, 0.0f);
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
}

float BackgroundModel::chromaFloor() const {
  return static_cast<float>(options_.min_chroma_sigma * options_.min_chroma_sigma);
}

float BackgroundModel::brightnessFloor(float mean_s) const {
  const float flicker = kBrightnessFlicker * mean_s;
  return static_cast<float>(3.0 * options_.sensor_noise * options_.sensor_noise) + flicker * flicker;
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
}

void BackgroundModel::adapt(const cv::Mat& bgr, const cv::Mat& classes) {
  CV_Assert(learned_ && bgr.type() == CV_8UC3 && bgr.size() == size_ &&
            classes.type() == CV_8U && classes.size() == size_);
  if (options_.adapt_rate <= 0.0) return;
  // These rows were last updated kAdaptRowStride frames ago: catch up on all of them at once.
  const float rate =
      static_cast<float>(1.0 - std::pow(1.0 - options_.adapt_rate, kAdaptRowStride));
  const float chroma_floor = chromaFloor();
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
    }
  }
}

}  // namespace mocap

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
  pixels_.clear();
  learning_.clear();
  learned_ = false;
  gain_ = 1.0;
}

float BackgroundModel::chromaFloor() const {
  return static_cast<float>(options_.min_chroma_sigma * options_.min_chroma_sigma);
}

float BackgroundModel::brightnessFloor() const {
  return static_cast<float>(3.0 * options_.sensor_noise * options_.sensor_noise);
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
  pixels_.resize(static_cast<size_t>(size_.area()));
  const float chroma_floor = chromaFloor();
  const float bright_floor = brightnessFloor();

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
      const float tr = kInlierSigmas * std::max(kMadToSigma * medianAbsDeviation(r.data(), n, mr,
                                                                                  scratch.data()),
                                                std::sqrt(chroma_floor) + noise_c);
      const float tg = kInlierSigmas * std::max(kMadToSigma * medianAbsDeviation(g.data(), n, mg,
                                                                                  scratch.data()),
                                                std::sqrt(chroma_floor) + noise_c);
      const float ts = kInlierSigmas *
                       std::max(kMadToSigma * medianAbsDeviation(s.data(), n, ms, scratch.data()),
                                std::sqrt(bright_floor + (kBrightnessFlicker * ms) *
                                                             (kBrightnessFlicker * ms)));
      double sr = 0, sg = 0, ss = 0, srr = 0, sgg = 0, sss = 0;
      int inliers = 0;
      for (int i = 0; i < n; ++i) {
        if (std::fabs(r[i] - mr) > tr || std::fabs(g[i] - mg) > tg || std::fabs(s[i] - ms) > ts)
          continue;
        ++inliers;
        sr += r[i], sg += g[i], ss += s[i];
        srr += r[i] * r[i], sgg += g[i] * g[i], sss += s[i] * s[i];
      }
      Pixel& px = pixels_[static_cast<size_t>(y) * size_.width + x];
      if (inliers >= 2) {
        px.r = static_cast<float>(sr / inliers);
        px.g = static_cast<float>(sg / inliers);
        px.s = static_cast<float>(ss / inliers);
        px.var_r = static_cast<float>(srr / inliers - px.r * px.r);
        px.var_g = static_cast<float>(sgg / inliers - px.g * px.g);
        px.var_s = static_cast<float>(sss / inliers - px.s * px.s);
      } else {
        px = Pixel{mr, mg, ms, 0.0f, 0.0f, 0.0f};
      }
      px.var_r = std::max(px.var_r, chroma_floor);
      px.var_g = std::max(px.var_g, chroma_floor);
      px.var_s = std::max(px.var_s, bright_floor + (kBrightnessFlicker * px.s) *
                                                       (kBrightnessFlicker * px.s));
    }
  }
  learning_.clear();
  learning_.shrink_to_fit();
  learned_ = true;
}

void BackgroundModel::learnFromImage(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3 && bgr.size() == size_);
  learning_.clear();
  pixels_.resize(static_cast<size_t>(size_.area()));
  const float chroma_floor = chromaFloor();
  const float bright_floor = brightnessFloor();
  for (int y = 0; y < size_.height; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    Pixel* out = &pixels_[static_cast<size_t>(y) * size_.width];
    for (int x = 0; x < size_.width; ++x) {
      const float sum = static_cast<float>(row[x][0] + row[x][1] + row[x][2]);
      const float inv = 1.0f / std::max(sum, 1.0f);
      const float flicker = kBrightnessFlicker * sum;
      out[x] = Pixel{row[x][2] * inv, row[x][1] * inv, sum, chroma_floor, chroma_floor,
                     bright_floor + flicker * flicker};
    }
  }
  learned_ = true;
}

double BackgroundModel::estimateGain(const cv::Mat& bgr) const {
  // Median of observed / background brightness over a sparse grid of well-lit pixels: the
  // background dominates the frame, so the median is its gain.
  constexpr int kBins = 512;
  constexpr double kMaxRatio = 4.0;
  std::array<int, kBins> hist{};
  int count = 0;
  for (int y = 1; y < size_.height; y += 4) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    const Pixel* model = &pixels_[static_cast<size_t>(y) * size_.width];
    for (int x = 1; x < size_.width; x += 4) {
      if (model[x].s < 60.0f) continue;
      const double ratio = (row[x][0] + row[x][1] + row[x][2]) / model[x].s;
      const int bin = std::min(kBins - 1, static_cast<int>(ratio / kMaxRatio * kBins));
      ++hist[bin];
      ++count;
    }
  }
  if (count < 16) return 1.0;
  int acc = 0;
  for (int b = 0; b < kBins; ++b) {
    acc += hist[b];
    if (2 * acc >= count) return (b + 0.5) * kMaxRatio / kBins;
  }
  return 1.0;
}

void BackgroundModel::classify(const cv::Mat& bgr, cv::Mat& classes) {
  CV_Assert(learned_ && bgr.type() == CV_8UC3 && bgr.size() == size_);
  classes.create(size_, CV_8U);
  gain_ = options_.compensate_gain ? estimateGain(bgr) : 1.0;

  const float thr2 = static_cast<float>(options_.threshold * options_.threshold);
  const float shadow_min = static_cast<float>(options_.shadow_min);
  const float gain = static_cast<float>(gain_);
  const float gain2 = gain * gain;
  // Chromaticity noise of an observation of brightness S: var(R/S) ≈ (2/3)·σ²/S² for grey.
  const float chroma_noise = static_cast<float>(2.0 / 3.0 * options_.sensor_noise *
                                                options_.sensor_noise);

  for (int y = 0; y < size_.height; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    const Pixel* model = &pixels_[static_cast<size_t>(y) * size_.width];
    std::uint8_t* out = classes.ptr<std::uint8_t>(y);
    for (int x = 0; x < size_.width; ++x) {
      const Pixel& m = model[x];
      const float sum = static_cast<float>(row[x][0] + row[x][1] + row[x][2]);
      const float inv = 1.0f / std::max(sum, 1.0f);
      const float noise = chroma_noise * inv * inv;
      const float dr = row[x][2] * inv - m.r;
      const float dg = row[x][1] * inv - m.g;
      const float dc2 = dr * dr / (m.var_r + noise) + dg * dg / (m.var_g + noise);
      const float mean_s = gain * m.s;
      const float ds = sum - mean_s;
      const bool far_in_brightness = ds * ds > thr2 * gain2 * m.var_s;

      PixelClass c;
      if (dc2 > thr2)
        c = PixelClass::kForeground;  // another hue
      else if (ds > 0.0f && far_in_brightness)
        c = PixelClass::kForeground;  // brighter: a shadow never brightens
      else if (sum < shadow_min * mean_s)
        c = PixelClass::kForeground;  // the background's hue, but darker than any shadow
      else if (far_in_brightness)
        c = PixelClass::kShadow;
      else
        c = PixelClass::kBackground;
      out[x] = static_cast<std::uint8_t>(c);
    }
  }
}

void BackgroundModel::adapt(const cv::Mat& bgr, const cv::Mat& classes) {
  CV_Assert(learned_ && bgr.type() == CV_8UC3 && bgr.size() == size_ &&
            classes.type() == CV_8U && classes.size() == size_);
  const float rate = static_cast<float>(options_.adapt_rate);
  if (rate <= 0.0f) return;
  const float chroma_floor = chromaFloor();
  const float bright_floor = brightnessFloor();
  const float inv_gain = static_cast<float>(1.0 / gain_);
  for (int y = 0; y < size_.height; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    const std::uint8_t* cls = classes.ptr<std::uint8_t>(y);
    Pixel* model = &pixels_[static_cast<size_t>(y) * size_.width];
    for (int x = 0; x < size_.width; ++x) {
      if (cls[x] != static_cast<std::uint8_t>(PixelClass::kBackground)) continue;
      Pixel& m = model[x];
      const float sum = static_cast<float>(row[x][0] + row[x][1] + row[x][2]);
      const float inv = 1.0f / std::max(sum, 1.0f);
      const float dr = row[x][2] * inv - m.r;
      const float dg = row[x][1] * inv - m.g;
      const float ds = sum * inv_gain - m.s;
      m.r += rate * dr;
      m.g += rate * dg;
      m.s += rate * ds;
      const float flicker = kBrightnessFlicker * m.s;
      m.var_r = std::max(m.var_r + rate * (dr * dr - m.var_r), chroma_floor);
      m.var_g = std::max(m.var_g + rate * (dg * dg - m.var_g), chroma_floor);
      m.var_s = std::max(m.var_s + rate * (ds * ds - m.var_s), bright_floor + flicker * flicker);
    }
  }
}

}  // namespace mocap

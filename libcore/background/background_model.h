// Colour background subtraction by chromaticity and brightness (DESIGN.md §1.6).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace mocap {

/// Options of BackgroundModel. Defaults suit 8-bit video at 320×240.
struct BackgroundOptions {
  /// Frames collected before the model is estimated (a per-pixel median, so people who move
  /// through the learning frames do not end up in the background).
  int learn_frames = 30;
  /// Mahalanobis distance above which a pixel's chromaticity, or its brightening, makes it
  /// foreground.
  double threshold = 3.5;
  /// Lowest brightness ratio (observed / background) a shadow can have; a pixel of the
  /// background's hue that is darker still is foreground (dark clothes on a grey floor).
  double shadow_min = 0.45;
  /// Per-frame rate at which background pixels are blended into the model; 0 freezes it.
  double adapt_rate = 0.01;
  /// Standard deviation of each 8-bit channel's noise; floors the learnt variances and lets
  /// chromaticity count for less in dark pixels, where it is mostly noise.
  double sensor_noise = 2.5;
  /// Smallest chromaticity standard deviation of a pixel (r and g are in 0..1).
  double min_chroma_sigma = 0.006;
  /// Divide out a brightness change of the whole image (a cloud, auto exposure) before the
  /// brightness test, so it is not taken for foreground.
  bool compensate_gain = true;
  /// Texture test: a pixel that passes the colour tests is still changed when the gradient of
  /// its brightness differs from the background's (scaled by the pixel's brightness ratio) by
  /// more than this many times the noise's variance, and so do most of its 3×3 neighbours: a
  /// person of the background's colour (a bald head over a beige path) hides its texture and
  /// brings edges of its own. Such pixels are kTexture, which the silhouette keeps only where
  /// they join colour foreground (extractSilhouette). 0: no test.
  double texture_threshold = 12.0;

  bool Check() const;
};

/// What a pixel is, for BackgroundModel::classify.
/// kTexture: the background's colour but not its texture (BackgroundOptions::texture_threshold).
enum class PixelClass : std::uint8_t {
  kBackground = 0,
  kShadow = 1,
  kForeground = 2,
  kTexture = 3
};

/// A Gaussian per pixel over chromaticity (r, g) = (R, G) / (R + G + B) and over brightness
/// S = R + G + B. A pixel is foreground when
///   - its chromaticity is more than `threshold` (Mahalanobis) from the background's, or
///   - it is brighter than the background by more than `threshold` standard deviations, or
///   - it has the background's hue but is darker than `shadow_min` times its brightness;
/// it is a shadow when it has the background's hue and is darker, but not that dark.
/// A pixel that is not foreground by colour is kTexture when its gradient differs from what the
/// background's gradient, scaled by the pixel's brightness ratio, predicts: a shadow scales the
/// background's texture (and so passes), a person hides it.
/// Chromaticity alone (the paper) misses a person in clothes of the background's hue; the
/// brightness terms catch them while keeping cast shadows out of the silhouette.
class BackgroundModel {
 public:
  /// A model for BGR images (CV_8UC3) of `size`.
  BackgroundModel(cv::Size size, const BackgroundOptions& options);

  cv::Size size() const { return size_; }
  const BackgroundOptions& options() const { return options_; }
  /// Changes the thresholds and the adaptation rate; learn_frames applies to the next learning.
  void setOptions(const BackgroundOptions& options);

  bool learned() const { return learned_; }
  int framesCollected() const { return static_cast<int>(learning_.size()); }

  /// Adds a frame to the learning set; when learn_frames are in, estimates the model from them
  /// (per-pixel median and MAD, then mean and variance of the inliers) and frees them.
  void addLearningFrame(const cv::Mat& bgr);
  /// Sets the model from one image of the empty scene; the variances come from the noise model.
  void learnFromImage(const cv::Mat& bgr);
  /// Forgets the model; learning starts again.
  void reset();

  /// Classifies every pixel of `bgr` into `classes` (CV_8U, PixelClass values). Requires learned().
  void classify(const cv::Mat& bgr, cv::Mat& classes);
  /// Blends `bgr` into the model where `classes` says background. Each call updates every
  /// kAdaptRowStride-th row (the next set of rows each time) at the rate that gives the same
  /// adaptation over that many frames: the model follows at a quarter of the cost.
  void adapt(const cv::Mat& bgr, const cv::Mat& classes);

  static constexpr int kAdaptRowStride = 4;

  /// The global brightness gain divided out by the last classify() (1 when not compensating).
  double lastGain() const { return gain_; }

 private:
  // The model in structure-of-arrays form, so that classify() vectorises.
  struct Planes {
    std::vector<float> r, g, s;              // means
    std::vector<float> var_r, var_g, var_s;  // variances
    std::vector<float> var_n;  // brightness variance floored by the sensor noise alone
    void resize(size_t n);
  };

  void estimateFromLearningSet();
  void setPixel(size_t i, float r, float g, float s, float var_r, float var_g, float var_s);
  double estimateGain(const cv::Mat& bgr) const;
  float chromaFloor() const;
  float sensorFloor() const;
  float brightnessFloor(float mean_s) const;

  cv::Size size_;
  BackgroundOptions options_;
  Planes model_;
  std::vector<cv::Mat> learning_;
  bool learned_ = false;
  double gain_ = 1.0;
  int adapt_phase_ = 0;
  void markTexture(cv::Mat& classes);
  void refreshTextureModel(int y0, int y1);
  // The box of the tiles where markTexture computes its score (tile_active_); empty if none.
  cv::Rect activeTiles(const cv::Mat& classes);
  static constexpr int kTextureTile = 16;

  cv::Mat planes_[3];  // the frame being classified, split into B, G, R
  // markTexture's: the background's brightness gradient (x, y), 1 / its brightness and 1 / the
  // gradient's noise variance; where their refresh is; the frame's brightness with a border;
  // the pixels changed by texture or colour.
  cv::Mat texture_model_[4];
  bool texture_model_valid_ = false;  // false: texture_model_ must be computed whole
  int texture_refresh_row_ = 0;  // the first row the next frame refreshes
  std::vector<float> row_scratch_;
  cv::Mat padded_s_;
  cv::Mat changed_, voted_, padded_changed_;
  std::vector<std::uint8_t> column_;
  std::vector<int> tile_count_;            // colour foreground pixels a tile
  std::vector<std::uint8_t> tile_active_;  // tiles where the texture score is computed
};

}  // namespace mocap

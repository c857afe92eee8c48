// Body shapes: MakeHuman's macro sliders, how they weight the shipped morph targets, and the
// table of our 30 body sizes (models/body/sizes.tsv).
#pragma once

#include <string>
#include <vector>

#include "makehuman_io.h"

namespace mocap {

/// @brief MakeHuman's macro and measurement sliders (BODY-MODELS.md §3).
///
/// Only what the shipped targets support: ethnicity is fixed at asian = 1, muscle and body
/// proportions at 0.5 (their average, which adds nothing), and age at most 0.5 (25 years: the
/// `old` targets are not shipped).
struct BodyShape {
  double gender = 0.5;         ///< 0 = female … 1 = male
  double age = 0.5;            ///< 0 = 1 y, 0.1875 = 10 y, 0.5 = 25 y (see ageSliderFromYears)
  double weight = 0.5;         ///< 0 … 1; 0.5 adds nothing
  double height = 0.5;         ///< 0 … 1; 0.5 adds nothing
  double measure_bust = 0.0;   ///< −1 … 1: the measure-bust-circ decr/incr targets
  double measure_waist = 0.0;  ///< −1 … 1: measure-waist-circ
  double measure_hips = 0.0;   ///< −1 … 1: measure-hips-circ

  bool Check() const;
};

/// @brief MakeHuman's age slider for an age in years (1 … 25): piecewise linear through
/// 1 y = 0, 10 y = 0.1875 and 25 y = 0.5 (BODY-MODELS.md §3).
double ageSliderFromYears(double years);

/// A stored target file and its weight in the blend P = P_base + Σ weight · D.
struct WeightedTarget {
  std::string stored_path;  ///< relative to the catalog's directory
  double weight = 0.0;
};

/// @brief The targets of `catalog` that `shape` blends, with their weights (BODY-MODELS.md §3):
/// a file's weight is the product of the factors of every macro variable its name mentions
/// (`asian-male-young` → asian·male·young); measure targets take their slider's value. Rows that
/// share a stored file are summed, so each file is read once. Zero weights are left out.
std::vector<WeightedTarget> targetWeights(const BodyShape& shape, const std::vector<TargetEntry>& catalog);

/// One of the body sizes of the tree (DESIGN.md §1.3: 10 men, 14 women, 6 children, after the
/// Japanese dress size system); a row of models/body/sizes.tsv.
struct BodySize {
  std::string id;       ///< M01…M10, W01…W14, C01…C06
  std::string name;     ///< the size's label, unique: "A5", "9AR", "boy130", …
  std::string group;    ///< "men", "women" or "children"
  double age_years = 25;
  double height_cm = 0;  ///< JIS figures (see models/body/README.md for which are confirmed)
  double chest_cm = 0;   ///< chest (men, boys) or bust (women, girls)
  double waist_cm = 0;
  double hip_cm = 0;     ///< men and boys: not a JIS figure, what the fitted shape measures
  double weight_kg = 0;  ///< mass of the shaped mesh at 1 kg/L (models/body/README.md)
  BodyShape shape;       ///< MakeHuman sliders that reproduce the figures
};

/// @brief Reads the body size table (tab-separated, a header row naming the columns; see
/// models/body/README.md). Throws BodyDataError with file and line on a bad row.
std::vector<BodySize> readBodySizes(const std::string& path);

}  // namespace mocap

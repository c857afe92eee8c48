/* Draws the benchmarks' figures of docs/benchmarks.md from their CSV files: reads
 * DATA/figure4.csv, accuracy.csv, speed-trees.csv, foundation.csv (and
 * foundation-single-thread.csv when there is one), written by `bench-tracking ... --csv DATA`
 * and `bench-foundation --csv DATA`, and writes IMAGES/bench-figure4.png, bench-accuracy.png,
 * bench-speed-trees.png and bench-foundation.png.
 *
 *   plot-benchmarks [--data DIR] [--images DIR]     (default: docs/data and docs/images)
 *
 * Drawn with OpenCV's lines, rectangles and text only: 640x420, white, axes with ticks.
 * A missing or malformed file is reported and its figure skipped; the exit status says so.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "csv.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using mocap_bench::CsvTable;

/* Colours (BGR), after the common "tab10" palette: distinct, and legible in print. */
const cv::Scalar kBlack (0, 0, 0), kGrey (110, 110, 110), kGrid (228, 228, 228);
const cv::Scalar kBlue (180, 119, 31), kLightBlue (232, 199, 174), kOrange (14, 127, 255);
const cv::Scalar kGreen (44, 160, 44), kRed (40, 39, 214);

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.42, kTitleScale = 0.55;

/* A CSV table of one benchmark, with checked access to its fields. */
class Data {
public:
  Data (const std::string & dir, const std::string & name):path_ (dir + "/" + name + ".csv")
  {
    std::string error;
    if (!mocap_bench::read_csv (path_, table_, error))
      throw std::runtime_error (error);
    if (table_.rows.empty ())
      throw std::runtime_error (path_ + ": no rows");
  }

  size_t rows () const
  {
    return table_.rows.size ();
  }

  const std::string & text (size_t row, const std::string & column) const
  {
    const int c = table_.column (column);
    if (c < 0)
      throw std::runtime_error (path_ + ": no column \"" + column + "\"");
    return table_.rows[row][c];
  }

  double number (size_t row, const std::string & column) const
  {
    const std::string & t = text (row, column);
    char *end = nullptr;
    const double v = std::strtod (t.c_str (), &end);
    if (t.empty () || *end || !std::isfinite (v))
      throw std::runtime_error (path_ + ": row " + std::to_string (row + 1) + ", " + column +
          ": \"" + t + "\" is not a number");
    return v;
  }

  /* The "measured ..." comment (when and where), or "". */
  std::string measured () const
  {
    for (const std::string & c : table_.comments)
      if (c.rfind ("measured ", 0) == 0)
        return c;
    return "";
  }

private:
  std::string path_;
  CsvTable table_;
};

/* A round step for about `n` ticks over `range`: 1, 2 or 5 times a power of ten. */
double
tick_step (double range, int n = 5)
{
  if (!(range > 0) || !std::isfinite (range))
    return 1;
  const double raw = range / n;
  const double power = std::pow (10.0, std::floor (std::log10 (raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * power >= raw)
      return m * power;
  return 10 * power;
}

std::string
format_tick (double v, double step)
{
  char text[32];
  const int decimals = step >= 1 ? 0 : (int) std::ceil (-std::log10 (step) - 1e-9);
  std::snprintf (text, sizeof text, "%.*f", decimals, v);
  return text;
}

cv::Size
text_size (const std::string & text, double scale = kTextScale)
{
  int baseline = 0;
  return cv::getTextSize (text, kFont, scale, 1, &baseline);
}

/* A legend's entry: a filled box (bars), a line with a marker (series) or a dashed line
 * (targets). */
struct Key {
  enum Kind { kBox, kLine, kDashed } kind;
  std::string label;
  cv::Scalar colour;
};

/* A chart: a white image with a title, a plot area with a y axis from `y_lo` to `y_hi`, and
 * either categories or a numeric x axis along the bottom. */
class Chart {
public:
  Chart (const std::string & title, const std::string & y_label, double y_lo, double y_hi,
      const std::string & note = "")
  :  image_ (420, 640, CV_8UC3, cv::Scalar (255, 255, 255)), area_ (72, 62, 640 - 72 - 20,
      420 - 62 - 92), y_lo_ (y_lo), y_hi_ (y_hi)
  {
    if (!(y_hi > y_lo))
      throw std::runtime_error ("nothing to draw for \"" + title + "\" (no values above 0)");
    const cv::Size t = text_size (title, kTitleScale);
    cv::putText (image_, title, cv::Point ((image_.cols - t.width) / 2, 24), kFont,
        kTitleScale, kBlack, 1, cv::LINE_AA);
    if (!note.empty ())
      text (note, cv::Point (image_.cols - 8 - text_size (note, 0.35).width,
              image_.rows - 8), kGrey, 0.35);
    /* grid and y ticks */
    const double step = tick_step (y_hi - y_lo);
    for (double v = std::ceil (y_lo / step) * step; v <= y_hi + 1e-9 * step; v += step) {
      const int py = y (v);
      cv::line (image_, cv::Point (area_.x, py), cv::Point (area_.br ().x, py), kGrid, 1);
      cv::line (image_, cv::Point (area_.x - 5, py), cv::Point (area_.x, py), kBlack, 1);
      const std::string label = format_tick (v, step);
      const cv::Size s = text_size (label);
      text (label, cv::Point (area_.x - 8 - s.width, py + s.height / 2));
    }
    /* the y label, turned a quarter */
    const cv::Size s = text_size (y_label);
    cv::Mat label (s.height + 8, s.width + 4, CV_8UC3, cv::Scalar (255, 255, 255));
    cv::putText (label, y_label, cv::Point (2, s.height + 2), kFont, kTextScale, kBlack, 1,
        cv::LINE_AA);
    cv::rotate (label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int top = std::max (0, area_.y + (area_.height - label.rows) / 2);
    if (top + label.rows <= image_.rows)
      label.copyTo (image_ (cv::Rect (6, top, label.cols, label.rows)));
  }

  int y (double v) const
  {
    return (int) std::lround (area_.br ().y - (v - y_lo_) / (y_hi_ - y_lo_) * area_.height);
  }

  /* The x axis as `n` categories: returns their centres; labels may have '\n'. */
  std::vector<int> categories (const std::vector<std::string> &labels,
      const std::string & x_label)
  {
    std::vector<int> centres;
    const double band = (double) area_.width / labels.size ();
    for (size_t i = 0; i < labels.size (); i++) {
      const int cx = area_.x + (int) std::lround ((i + 0.5) * band);
      centres.push_back (cx);
      cv::line (image_, cv::Point (cx, area_.br ().y), cv::Point (cx, area_.br ().y + 5),
          kBlack, 1);
      std::stringstream lines (labels[i]);
      std::string line;
      for (int row = 0; std::getline (lines, line); row++) {
        text (line, cv::Point (cx - text_size (line).width / 2, area_.br ().y + 20 + 15 * row));
        tick_rows_ = std::max (tick_rows_, row + 1);
      }
    }
    band_ = band;
    x_label_ (x_label);
    return centres;
  }

  /* The x axis as numbers from `lo` to `hi`. */
  void numeric_x (double lo, double hi, const std::string & x_label)
  {
    if (!(hi > lo))
      throw std::runtime_error ("nothing to draw along x");
    x_lo_ = lo, x_hi_ = hi;
    const double step = tick_step (hi - lo, 6);
    for (double v = std::ceil (lo / step) * step; v <= hi + 1e-9 * step; v += step) {
      const int px = x (v);
      cv::line (image_, cv::Point (px, area_.y), cv::Point (px, area_.br ().y), kGrid, 1);
      cv::line (image_, cv::Point (px, area_.br ().y), cv::Point (px, area_.br ().y + 5),
          kBlack, 1);
      const std::string label = format_tick (v, step);
      text (label, cv::Point (px - text_size (label).width / 2, area_.br ().y + 20));
    }
    x_label_ (x_label);
  }

  int x (double v) const
  {
    return (int) std::lround (area_.x + (v - x_lo_) / (x_hi_ - x_lo_) * area_.width);
  }

  double band () const
  {
    return band_;
  }

  /* A filled bar from `v0` to `v1` between pixel columns x0 and x1. */
  void bar (int x0, int x1, double v0, double v1, const cv::Scalar & colour)
  {
    cv::rectangle (image_, cv::Point (x0, y (v1)), cv::Point (x1, y (v0)), colour, cv::FILLED);
    cv::rectangle (image_, cv::Point (x0, y (v1)), cv::Point (x1, y (v0)), kGrey, 1);
  }

  /* A vertical line from `v0` to `v1` at pixel column cx, capped at `v1`. */
  void whisker (int cx, double v0, double v1)
  {
    cv::line (image_, cv::Point (cx, y (v0)), cv::Point (cx, y (v1)), kBlack, 1);
    cv::line (image_, cv::Point (cx - 4, y (v1)), cv::Point (cx + 4, y (v1)), kBlack, 1);
  }

  /* A dashed horizontal line at `v` across the plot (a target; the legend names it). */
  void target (double v, const cv::Scalar & colour)
  {
    dashes (area_.x, area_.br ().x, y (v), colour);
  }

  /* A polyline through `points` (data coordinates) with round markers. */
  void series (const std::vector<cv::Point2d> &points, const cv::Scalar & colour)
  {
    for (size_t i = 0; i + 1 < points.size (); i++)
      cv::line (image_, pixel (points[i]), pixel (points[i + 1]), colour, 2, cv::LINE_AA);
    for (const cv::Point2d & p : points)
      cv::circle (image_, pixel (p), 4, colour, cv::FILLED, cv::LINE_AA);
  }

  cv::Point pixel (const cv::Point2d & p) const
  {
    return cv::Point (x (p.x), y (p.y));
  }

  /* The legend: one row between the title and the plot. */
  void legend (const std::vector<Key> &keys)
  {
    constexpr int kSwatch = 22, kGap = 16;
    int width = 0;
    for (const Key & k : keys)
      width += kSwatch + 6 + text_size (k.label).width + kGap;
    int x0 = (image_.cols - width + kGap) / 2;
    const int cy = area_.y - 16;
    for (const Key & k : keys) {
      switch (k.kind) {
        case Key::kBox:
          cv::rectangle (image_, cv::Rect (x0 + 5, cy - 5, 12, 10), k.colour, cv::FILLED);
          break;
        case Key::kLine:
          cv::line (image_, cv::Point (x0, cy), cv::Point (x0 + kSwatch, cy), k.colour, 2,
              cv::LINE_AA);
          cv::circle (image_, cv::Point (x0 + kSwatch / 2, cy), 4, k.colour, cv::FILLED,
              cv::LINE_AA);
          break;
        case Key::kDashed:
          dashes (x0, x0 + kSwatch, cy, k.colour);
          break;
      }
      text (k.label, cv::Point (x0 + kSwatch + 6, cy + 5));
      x0 += kSwatch + 6 + text_size (k.label).width + kGap;
    }
  }

  void text (const std::string & t, cv::Point at, const cv::Scalar & colour = kBlack,
      double scale = kTextScale)
  {
    cv::putText (image_, t, at, kFont, scale, colour, 1, cv::LINE_AA);
  }

  /* A label centred above pixel column `cx` at value `v`. */
  void value_label (int cx, double v, const std::string & t)
  {
    text (t, cv::Point (cx - text_size (t).width / 2, y (v) - 5));
  }

  /* Draws the axes' lines last, over the bars, and writes the PNG. */
  void save (const std::string & path)
  {
    cv::line (image_, cv::Point (area_.x, area_.y), cv::Point (area_.x, area_.br ().y), kBlack,
        1);
    cv::line (image_, cv::Point (area_.x, area_.br ().y), cv::Point (area_.br ().x,
            area_.br ().y), kBlack, 1);
    bool written = false;
    try {
      written = cv::imwrite (path, image_);
    } catch (const cv::Exception & e) {
      throw std::runtime_error ("cannot write " + path + ": " + e.what ());
    }
    if (!written)
      throw std::runtime_error ("cannot write " + path);
    std::printf ("wrote %s\n", path.c_str ());
  }

private:
  void x_label_ (const std::string & label)
  {
    if (label.empty ())
      return;
    text (label, cv::Point (area_.x + (area_.width - text_size (label).width) / 2,
            area_.br ().y + 24 + 15 * tick_rows_));
  }

  void dashes (int x0, int x1, int py, const cv::Scalar & colour)
  {
    for (int px = x0; px < x1; px += 12)
      cv::line (image_, cv::Point (px, py), cv::Point (std::min (px + 7, x1), py), colour, 2,
          cv::LINE_AA);
  }

  cv::Mat image_;
  cv::Rect area_;
  double y_lo_, y_hi_, x_lo_ = 0, x_hi_ = 1, band_ = 0;
  int tick_rows_ = 1;
};

/* A round upper end for an axis showing values up to `max`, with room above the bars. */
double
axis_top (double max)
{
  const double step = tick_step (max * 1.15);
  return std::max (step, std::ceil (max * 1.15 / step) * step);
}

std::string
fixed (double v, int decimals)
{
  return mocap_bench::csv_number (v, decimals);
}

/* "nwxor" -> "nwXOR", "dm2" -> "DM2", as the docs write them. */
std::string
display_name (std::string name)
{
  const size_t x = name.find ("xor");
  if (x != std::string::npos)
    return name.replace (x, 3, "XOR");
  for (char &c : name)
    c = (char) std::toupper ((unsigned char) c);
  return name;
}

/* (1) Figure 4: fail / error / success runs of each configuration, stacked. */
void
plot_figure4 (const std::string & data, const std::string & images)
{
  const Data d (data, "figure4");
  double runs = 0;
  for (size_t r = 0; r < d.rows (); r++)
    runs = std::max (runs, d.number (r, "runs"));
  Chart chart ("Figure 4: the tracked arm swing, runs per verdict", "runs", 0, runs * 1.1,
      d.measured ());
  std::vector<std::string> labels;
  for (size_t r = 0; r < d.rows (); r++)
    labels.push_back (display_name (d.text (r, "distance")) + " + " +
        display_name (d.text (r, "dynamics")) + "\nmean " + fixed (d.number (r, "err2d_px"),
            2) + " px");
  const std::vector<int> centres = chart.categories (labels, "distance + dynamics");
  const int half = (int) (chart.band () * 0.3);
  for (size_t r = 0; r < d.rows (); r++) {
    double base = 0;
    const std::pair<const char *, cv::Scalar> parts[] = {
      {"success", kGreen}, {"error", kOrange}, {"fail", kRed},
    };
    for (const auto & [column, colour] : parts) {
      const double n = d.number (r, column);
      if (n <= 0)
        continue;
      chart.bar (centres[r] - half, centres[r] + half, base, base + n, colour);
      if (chart.y (base) - chart.y (base + n) >= 14)
        chart.text (fixed (n, 0), cv::Point (centres[r] - text_size (fixed (n, 0)).width / 2,
                (chart.y (base) + chart.y (base + n)) / 2 + 5), cv::Scalar (255, 255, 255));
      base += n;
    }
  }
  chart.target (runs - 2, kBlack);
  chart.legend ({{Key::kBox, "success", kGreen}, {Key::kBox, "error", kOrange}, {Key::kBox,
          "fail", kRed}, {Key::kDashed, "target: >= " + fixed (runs - 2, 0) + " successes",
          kBlack}});
  chart.save (images + "/bench-figure4.png");
}

cv::Scalar
verdict_colour (const std::string & verdict)
{
  return verdict == "success" ? kGreen : verdict == "error" ? kOrange : verdict == "fail" ? kRed :
      kGrey;
}

/* (2) The held-out clips: mean 2D error of each clip, coloured by verdict, and the mean. */
void
plot_accuracy (const std::string & data, const std::string & images)
{
  const Data d (data, "accuracy");
  std::vector<std::string> labels;
  std::vector<double> err;
  double max = 5, sum = 0;
  for (size_t r = 0; r < d.rows (); r++) {
    labels.push_back (d.text (r, "clip") + "\n" + fixed (d.number (r, "frames"), 0) +
        " frames");
    err.push_back (d.number (r, "err2d_px"));
    max = std::max (max, err.back ());
    sum += err.back ();
  }
  labels.push_back ("mean");
  err.push_back (sum / d.rows ());
  Chart chart ("Held-out clips: mean 2D joint error (320x240)", "err2d (px)", 0, axis_top (max),
      d.measured ());
  const std::vector<int> centres = chart.categories (labels, "clip");
  const int half = (int) (chart.band () * 0.3);
  for (size_t i = 0; i < err.size (); i++) {
    const cv::Scalar colour = i < d.rows ()? verdict_colour (d.text (i, "verdict")) : kBlue;
    chart.bar (centres[i] - half, centres[i] + half, 0, err[i], colour);
    chart.value_label (centres[i], err[i], fixed (err[i], 2));
  }
  chart.target (5, kBlack);
  chart.legend ({{Key::kBox, "success", kGreen}, {Key::kBox, "error", kOrange}, {Key::kBox,
          "fail", kRed}, {Key::kBox, "mean", kBlue}, {Key::kDashed, "target: mean <= 5 px",
          kBlack}});
  chart.save (images + "/bench-accuracy.png");
}

/* (3) treefilter's time per frame against the tree's size. */
void
plot_speed_trees (const std::string & data, const std::string & images)
{
  const Data d (data, "speed-trees");
  std::vector<cv::Point2d> median, p95;
  double max_poses = 0, max_ms = 5;
  for (size_t r = 0; r < d.rows (); r++) {
    const double poses = d.number (r, "poses") / 1000;
    if (poses <= 0)
      throw std::runtime_error ("speed-trees.csv: the tree \"" + d.text (r, "tree") +
          "\" has no pose count");
    median.push_back ({poses, d.number (r, "median_ms")});
    p95.push_back ({poses, d.number (r, "p95_ms")});
    max_poses = std::max (max_poses, poses);
    max_ms = std::max (max_ms, p95.back ().y);
  }
  std::sort (median.begin (), median.end (), [] (auto a, auto b) {
        return a.x < b.x;});
  std::sort (p95.begin (), p95.end (), [] (auto a, auto b) {
        return a.x < b.x;});
  Chart chart ("treefilter: time per frame against the tree's size (one core)", "ms / frame", 0,
      axis_top (max_ms), d.measured ());
  const double x_step = tick_step (max_poses, 6);
  chart.numeric_x (0, std::ceil (max_poses / x_step + 0.01) * x_step,
      "tree size (thousand poses)");
  chart.target (5, kOrange);
  chart.target (2, kBlue);
  chart.series (p95, kOrange);
  chart.series (median, kBlue);
  for (const cv::Point2d & p : median) {
    const cv::Point at = chart.pixel (p);
    chart.text (fixed (p.y, 2), cv::Point (at.x - 14, at.y + 18), kBlue);
  }
  for (const cv::Point2d & p : p95) {
    const cv::Point at = chart.pixel (p);
    chart.text (fixed (p.y, 2), cv::Point (at.x - 14, at.y - 14), kOrange);
  }
  chart.legend ({{Key::kLine, "median", kBlue}, {Key::kLine, "p95", kOrange}, {Key::kDashed,
          "target: median <= 2 ms", kBlue}, {Key::kDashed, "p95 <= 5 ms", kOrange}});
  chart.save (images + "/bench-speed-trees.png");
}

/* (4) bgsubtract and silpyramid against OpenCV's MOG2 `segmentation`: median with a p95
 * whisker, with OpenCV's default threads and, when measured, on one thread. */
void
plot_foundation (const std::string & data, const std::string & images)
{
  const Data d (data, "foundation");
  std::unique_ptr<Data> single;
  if (g_file_test ((data + "/foundation-single-thread.csv").c_str (), G_FILE_TEST_EXISTS))
    single = std::make_unique<Data> (data, "foundation-single-thread");
  std::vector<const Data *> sets = {&d};
  if (single)
    sets.push_back (single.get ());
  double max = 1;
  for (const Data *s : sets)
    for (size_t r = 0; r < s->rows (); r++)
      max = std::max (max, s->number (r, "p95_ms"));
  Chart chart ("bgsubtract and silpyramid vs segmentation (MOG2), 640x480",
      "ms / frame (bar: median, line: p95)", 0, axis_top (max), d.measured ());
  std::vector<std::string> labels;
  for (size_t r = 0; r < d.rows (); r++) {
    /* "segmentation method=mog2 (baseline)" -> "segmentation" / "method=mog2" /
     * "(baseline)" */
    std::string label = d.text (r, "element");
    const size_t bracket = label.find (" (");
    if (bracket != std::string::npos)
      label[bracket] = '\n';
    const size_t space = label.find (' ');
    if (space != std::string::npos && space < label.find ('\n'))
      label[space] = '\n';
    labels.push_back (label);
  }
  const std::vector<int> centres = chart.categories (labels, "");
  const cv::Scalar colours[] = {kBlue, kLightBlue};
  const int width = (int) (chart.band () * 0.6 / sets.size ());
  for (size_t s = 0; s < sets.size (); s++) {
    std::map<std::string, size_t> row_of;
    for (size_t r = 0; r < sets[s]->rows (); r++)
      row_of[sets[s]->text (r, "element")] = r;
    for (size_t r = 0; r < d.rows (); r++) {
      const auto found = row_of.find (d.text (r, "element"));
      if (found == row_of.end ())
        continue;
      const double median = sets[s]->number (found->second, "median_ms");
      const double p95 = sets[s]->number (found->second, "p95_ms");
      const int x0 = centres[r] - (int) (sets.size () * width) / 2 + (int) s * width;
      chart.bar (x0, x0 + width, 0, median, colours[s]);
      const int cx = x0 + width / 2;
      chart.whisker (cx, median, p95);
      chart.value_label (cx, p95, fixed (median, 2));
    }
  }
  std::vector<Key> legend = {{Key::kBox, "OpenCV's default threads", kBlue}};
  if (single)
    legend.push_back ({Key::kBox, "OpenCV on one thread", kLightBlue});
  chart.legend (legend);
  chart.save (images + "/bench-foundation.png");
}

}  // namespace

int
main (int argc, char **argv)
{
  std::string data = std::string (MOCAP_SOURCE_DIR) + "/docs/data";
  std::string images = std::string (MOCAP_SOURCE_DIR) + "/docs/images";
  for (int i = 1; i < argc; i++) {
    const std::string a = argv[i];
    if (a == "--data" && i + 1 < argc)
      data = argv[++i];
    else if (a == "--images" && i + 1 < argc)
      images = argv[++i];
    else {
      std::fprintf (stderr, "unknown argument %s\nusage: %s [--data DIR] [--images DIR]\n",
          a.c_str (), argv[0]);
      return 2;
    }
  }
  if (g_mkdir_with_parents (images.c_str (), 0755) != 0) {
    std::fprintf (stderr, "cannot create the directory %s\n", images.c_str ());
    return 1;
  }
  int failed = 0;
  const std::pair<const char *, void (*)(const std::string &, const std::string &)> plots[] = {
    {"figure4 (bench-tracking figure4 --csv DIR)", plot_figure4},
    {"accuracy (bench-tracking accuracy --csv DIR)", plot_accuracy},
    {"speed-trees (bench-tracking speed --csv DIR)", plot_speed_trees},
    {"foundation (bench-foundation --csv DIR)", plot_foundation},
  };
  for (const auto & [name, plot] : plots) {
    try {
      plot (data, images);
    } catch (const std::exception & e) {
      std::fprintf (stderr, "%s: %s\n", name, e.what ());
      failed++;
    }
  }
  return failed ? 1 : 0;
}

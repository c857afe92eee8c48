#include "body_shape.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <map>
#include <sstream>

namespace mocap {
namespace {

/// MakeHuman's three-way "tent" for weight, height, muscle, … (BODY-MODELS.md §3).
struct Tent {
  double min, average, max;
};

Tent tent(double v) {
  const double lo = std::max(0.0, 1.0 - 2.0 * v);
  const double hi = std::max(0.0, 2.0 * v - 1.0);
  return {lo, 1.0 - lo - hi, hi};
}

/// Factor of each reserved name-token for `shape` (BODY-MODELS.md §3, "Factor values").
std::map<std::string, double> macroFactors(const BodyShape& shape) {
  std::map<std::string, double> f;
  f["male"] = shape.gender;
  f["female"] = 1.0 - shape.gender;

  const double a = shape.age;
  double baby = 0, child = 0, young = 0, old = 0;
  if (a < 0.5) {
    baby = std::max(0.0, 1.0 - a / 0.1875);
    young = std::max(0.0, (a - 0.1875) / 0.3125);
    child = std::max(0.0, std::min(1.0, a / 0.1875) - young);
  } else {
    old = 2.0 * a - 1.0;
    young = 1.0 - old;
  }
  f["baby"] = baby;
  f["child"] = child;
  f["young"] = young;
  f["old"] = old;

  // Fixed for the shipped targets (see BodyShape).
  f["asian"] = 1.0;
  f["african"] = 0.0;
  f["caucasian"] = 0.0;
  f["minmuscle"] = 0.0;
  f["averagemuscle"] = 1.0;
  f["maxmuscle"] = 0.0;
  f["uncommonproportions"] = 0.0;
  f["regularproportions"] = 1.0;
  f["idealproportions"] = 0.0;

  const Tent w = tent(shape.weight), h = tent(shape.height);
  f["minweight"] = w.min;
  f["averageweight"] = w.average;
  f["maxweight"] = w.max;
  f["minheight"] = h.min;
  f["averageheight"] = h.average;
  f["maxheight"] = h.max;
  return f;
}

std::vector<std::string> nameTokens(const std::string& path) {
  std::vector<std::string> tokens;
  std::string token;
  for (char c : path) {
    if (c == '/' || c == '-' || c == '_' || c == '.') {
      if (!token.empty()) tokens.push_back(token);
      token.clear();
    } else {
      token += c;
    }
  }
  if (!token.empty()) tokens.push_back(token);
  return tokens;
}

/// The weight of a measurement target `measure-<part>-circ-<decr|incr>` (BODY-MODELS.md §3,
/// last row): decr = max(0, −v), incr = max(0, v); parts without a slider weigh 0.
double measureWeight(const BodyShape& shape, const std::vector<std::string>& tokens) {
  double v = 0.0;
  if (std::find(tokens.begin(), tokens.end(), "bust") != tokens.end()) v = shape.measure_bust;
  else if (std::find(tokens.begin(), tokens.end(), "waist") != tokens.end()) v = shape.measure_waist;
  else if (std::find(tokens.begin(), tokens.end(), "hips") != tokens.end()) v = shape.measure_hips;
  if (std::find(tokens.begin(), tokens.end(), "decr") != tokens.end()) return std::max(0.0, -v);
  if (std::find(tokens.begin(), tokens.end(), "incr") != tokens.end()) return std::max(0.0, v);
  return 0.0;
}

[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw BodyDataError(path + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

std::vector<std::string> splitTabs(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, '\t')) {
    if (!field.empty() && field.back() == '\r') field.pop_back();
    out.push_back(field);
  }
  return out;
}

}  // namespace

bool BodyShape::Check() const {
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  return in(gender, 0, 1) && in(age, 0, 0.5) && in(weight, 0, 1) && in(height, 0, 1) &&
         in(measure_bust, -1, 1) && in(measure_waist, -1, 1) && in(measure_hips, -1, 1);
}

double ageSliderFromYears(double years) {
  // years = 1 + 48·a below 25 (MakeHuman's breakpoints 1, 10 and 25 y lie on one line).
  return (std::clamp(years, 1.0, 25.0) - 1.0) / 48.0;
}

std::vector<WeightedTarget> targetWeights(const BodyShape& shape, const std::vector<TargetEntry>& catalog) {
  const std::map<std::string, double> factors = macroFactors(shape);
  std::map<std::string, double> by_file;
  for (const TargetEntry& entry : catalog) {
    const std::vector<std::string> tokens = nameTokens(entry.logical_path);
    double weight = 1.0;
    if (std::find(tokens.begin(), tokens.end(), "measure") != tokens.end()) {
      weight = measureWeight(shape, tokens);
    } else {
      for (const std::string& t : tokens) {
        const auto it = factors.find(t);
        if (it != factors.end()) weight *= it->second;
      }
    }
    if (weight != 0.0) by_file[entry.stored_path] += weight;
  }
  std::vector<WeightedTarget> out;
  for (const auto& [path, weight] : by_file) out.push_back({path, weight});
  return out;
}

std::vector<BodySize> readBodySizes(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, 0, "cannot open file");
  std::vector<BodySize> sizes;
  std::map<std::string, int> column;
  std::string line;
  int number = 0;
  static const char* const kColumns[] = {"id",        "name",      "group",    "age_years", "height_cm",
                                         "chest_cm",  "waist_cm",  "hip_cm",   "weight_kg", "mh_gender",
                                         "mh_age",    "mh_weight", "mh_height", "mh_bust",  "mh_waist",
                                         "mh_hips"};
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#' || line == "\r") continue;
    const std::vector<std::string> fields = splitTabs(line);
    if (column.empty()) {
      for (size_t i = 0; i < fields.size(); ++i) column[fields[i]] = static_cast<int>(i);
      for (const char* c : kColumns)
        if (!column.count(c)) fail(path, number, std::string("header has no column '") + c + "'");
      continue;
    }
    if (fields.size() != column.size())
      fail(path, number,
           "expected " + std::to_string(column.size()) + " tab-separated fields, found " +
               std::to_string(fields.size()));
    auto text = [&](const char* c) { return fields[column[c]]; };
    auto num = [&](const char* c) {
      const std::string& s = fields[column[c]];
      double v = 0;
      const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || ptr != s.data() + s.size())
        fail(path, number, std::string("column '") + c + "': expected a number, found '" + s + "'");
      return v;
    };
    BodySize s;
    s.id = text("id");
    s.name = text("name");
    s.group = text("group");
    s.age_years = num("age_years");
    s.height_cm = num("height_cm");
    s.chest_cm = num("chest_cm");
    s.waist_cm = num("waist_cm");
    s.hip_cm = num("hip_cm");
    s.weight_kg = num("weight_kg");
    s.shape.gender = num("mh_gender");
    s.shape.age = num("mh_age");
    s.shape.weight = num("mh_weight");
    s.shape.height = num("mh_height");
    s.shape.measure_bust = num("mh_bust");
    s.shape.measure_waist = num("mh_waist");
    s.shape.measure_hips = num("mh_hips");
    if (s.name.empty()) fail(path, number, "empty name");
    if (s.group != "men" && s.group != "women" && s.group != "children")
      fail(path, number, "group must be men, women or children, not '" + s.group + "'");
    if (!s.shape.Check()) fail(path, number, "MakeHuman slider out of range");
    for (const BodySize& other : sizes)
      if (other.name == s.name) fail(path, number, "duplicate name '" + s.name + "'");
    sizes.push_back(std::move(s));
  }
  if (sizes.empty()) fail(path, 0, "no body sizes");
  return sizes;
}

}  // namespace mocap

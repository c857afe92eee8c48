#include "makehuman_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

#include <nlohmann/json.hpp>

namespace mocap {
namespace {

using Json = nlohmann::json;

[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  if (line > 0) throw BodyDataError(path + ":" + std::to_string(line) + ": " + what);
  throw BodyDataError(path + ": " + what);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, 0, "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, 0, "read error");
  return std::move(text).str();
}

/// Walks a text line by line, splitting each line into whitespace-separated fields; keeps the
/// line number for messages.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  /// Advances to the next line; false at the end of the text.
  bool next() {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line_ = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    fields_.clear();
    size_t i = 0;
    while (i < line_.size()) {
      while (i < line_.size() && isSpace(line_[i])) ++i;
      const size_t start = i;
      while (i < line_.size() && !isSpace(line_[i])) ++i;
      if (i > start) fields_.push_back(line_.substr(start, i - start));
    }
    return true;
  }

  int number() const { return number_; }
  const std::vector<std::string_view>& fields() const { return fields_; }
  bool isCommentOrBlank() const { return fields_.empty() || fields_[0][0] == '#'; }

 private:
  static bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

  std::string_view text_;
  size_t pos_ = 0;
  int number_ = 0;
  std::string_view line_;
  std::vector<std::string_view> fields_;
};

template <typename T>
bool parseNumber(std::string_view field, T& out) {
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  const auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last;
}

/// The field as a number, or an error naming the file, line and field.
template <typename T>
T number(const std::string& path, const LineReader& lines, size_t field, const char* what) {
  T value{};
  if (field >= lines.fields().size() || !parseNumber(lines.fields()[field], value))
    fail(path, lines.number(),
         std::string("expected ") + what + ", found '" +
             (field < lines.fields().size() ? std::string(lines.fields()[field]) : std::string()) + "'");
  return value;
}

void checkVertex(const std::string& path, int line, long long vertex, int vertex_count, const char* of) {
  if (vertex < 0 || vertex >= vertex_count)
    fail(path, line,
         "vertex " + std::to_string(vertex) + " out of range (" + of + " has " +
             std::to_string(vertex_count) + " vertices)");
}

/// The line (1-based) holding byte `offset` of `text`, for JSON parse errors.
int lineOfByte(const std::string& text, size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
}

Json parseJson(const std::string& path) {
  const std::string text = readFile(path);
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // nlohmann's byte is 1-based and points just past the offending character.
    fail(path, lineOfByte(text, e.byte > 0 ? e.byte - 1 : 0), std::string("invalid JSON: ") + e.what());
  }
}

std::vector<std::string> stringList(const std::string& path, const std::string& where, const Json& value) {
  std::vector<std::string> out;
  if (value.is_null()) return out;
  if (!value.is_array()) fail(path, 0, where + ": expected a list of names");
  for (const Json& item : value) {
    if (!item.is_string()) fail(path, 0, where + ": expected a list of names");
    out.push_back(item.get<std::string>());
  }
  return out;
}

}  // namespace

ObjMesh readObj(const std::string& path) {
  const std::string text = readFile(path);
  ObjMesh mesh;
  int group = -1;
  LineReader lines(text);
  std::vector<int> face;
  while (lines.next()) {
    if (lines.isCommentOrBlank()) continue;
    const auto& f = lines.fields();
    if (f[0] == "v") {
      if (f.size() < 4) fail(path, lines.number(), "vertex with fewer than 3 coordinates");
      mesh.vertices.emplace_back(number<float>(path, lines, 1, "a coordinate"),
                                 number<float>(path, lines, 2, "a coordinate"),
                                 number<float>(path, lines, 3, "a coordinate"));
    } else if (f[0] == "f") {
      if (f.size() < 4) fail(path, lines.number(), "face with fewer than 3 vertices");
      face.clear();
      for (size_t i = 1; i < f.size(); ++i) {
        const std::string_view ref = f[i].substr(0, f[i].find('/'));
        long long v = 0;
        if (!parseNumber(ref, v) || v == 0)
          fail(path, lines.number(), "bad face vertex '" + std::string(f[i]) + "'");
        // OBJ counts from 1; negative indices count back from the last vertex read.
        const long long count = static_cast<long long>(mesh.vertices.size());
        const long long index = v > 0 ? v - 1 : count + v;
        if (index < 0 || index >= count)
          fail(path, lines.number(),
               "face vertex " + std::to_string(v) + " out of range (" + std::to_string(count) +
                   " vertices defined before it)");
        face.push_back(static_cast<int>(index));
      }
      mesh.faces.push_back(face);
      mesh.face_groups.push_back(group);
    } else if (f[0] == "g") {
      const std::string name = f.size() > 1 ? std::string(f[1]) : std::string();
      auto it = std::find(mesh.group_names.begin(), mesh.group_names.end(), name);
      group = static_cast<int>(it - mesh.group_names.begin());
      if (it == mesh.group_names.end()) mesh.group_names.push_back(name);
    }
  }
  if (mesh.vertices.empty()) fail(path, 0, "no vertices");
  if (mesh.faces.empty()) fail(path, 0, "no faces");
  return mesh;
}

std::vector<TargetOffset> readTarget(const std::string& path, int vertex_count) {
  const std::string text = readFile(path);
  std::vector<TargetOffset> offsets;
  offsets.reserve(text.size() / 24);
  LineReader lines(text);
  while (lines.next()) {
    if (lines.isCommentOrBlank()) continue;
    if (lines.fields().size() != 4)
      fail(path, lines.number(),
           "expected 'vertex dx dy dz', found " + std::to_string(lines.fields().size()) + " fields");
    TargetOffset o;
    o.vertex = number<std::int32_t>(path, lines, 0, "a vertex index");
    checkVertex(path, lines.number(), o.vertex, vertex_count, "the base mesh");
    o.delta = glm::vec3(number<float>(path, lines, 1, "a displacement"), number<float>(path, lines, 2, "a displacement"),
                        number<float>(path, lines, 3, "a displacement"));
    offsets.push_back(o);
  }
  return offsets;
}

ProxyFit readProxy(const std::string& path, int base_vertex_count) {
  const std::string text = readFile(path);
  ProxyFit fit;
  std::array<bool, 3> have_scale{};
  bool in_verts = false;
  LineReader lines(text);
  while (lines.next()) {
    if (lines.isCommentOrBlank()) continue;
    const auto& f = lines.fields();
    if (!in_verts) {
      const int axis = f[0] == "x_scale" ? 0 : f[0] == "y_scale" ? 1 : f[0] == "z_scale" ? 2 : -1;
      if (axis >= 0) {
        if (f.size() != 4) fail(path, lines.number(), "expected '" + std::string(f[0]) + " vertex vertex distance'");
        for (int k = 0; k < 2; ++k) {
          fit.scale_refs[axis][k] = number<int>(path, lines, 1 + k, "a vertex index");
          checkVertex(path, lines.number(), fit.scale_refs[axis][k], base_vertex_count, "the base mesh");
        }
        fit.scale_distance[axis] = number<float>(path, lines, 3, "a distance");
        if (!(fit.scale_distance[axis] > 0.0f)) fail(path, lines.number(), "scale distance must be positive");
        have_scale[axis] = true;
      } else if (f[0] == "verts") {
        in_verts = true;
      }
      continue;
    }
    // Inside `verts`: one line per proxy vertex, until the next section keyword.
    if (!std::isdigit(static_cast<unsigned char>(f[0][0])))
      fail(path, lines.number(), "unsupported proxy section '" + std::string(f[0]) + "'");
    ProxyFit::Vertex v;
    if (f.size() == 1) {
      v.refs = {number<int>(path, lines, 0, "a vertex index"), 0, 0};
      v.weights = glm::vec3(1.0f, 0.0f, 0.0f);
      v.refs[1] = v.refs[2] = v.refs[0];
    } else if (f.size() == 9) {
      for (int k = 0; k < 3; ++k) {
        v.refs[k] = number<int>(path, lines, k, "a vertex index");
        v.weights[k] = number<float>(path, lines, 3 + k, "a weight");
        v.offset[k] = number<float>(path, lines, 6 + k, "an offset");
      }
      const float sum = v.weights[0] + v.weights[1] + v.weights[2];
      if (std::abs(sum - 1.0f) > 1e-3f) fail(path, lines.number(), "reference weights do not sum to 1");
    } else {
      fail(path, lines.number(), "expected 1 or 9 fields in a proxy vertex, found " + std::to_string(f.size()));
    }
    for (int k = 0; k < 3; ++k) checkVertex(path, lines.number(), v.refs[k], base_vertex_count, "the base mesh");
    fit.vertices.push_back(v);
  }
  if (!in_verts || fit.vertices.empty()) fail(path, 0, "no 'verts' section");
  for (int axis = 0; axis < 3; ++axis)
    if (!have_scale[axis]) fail(path, 0, std::string("missing ") + "xyz"[axis] + "_scale");
  return fit;
}

const MhSkeleton::Bone* MhSkeleton::bone(const std::string& name) const {
  for (const Bone& b : bones)
    if (b.name == name) return &b;
  return nullptr;
}

MhSkeleton readSkeleton(const std::string& path, int base_vertex_count) {
  const Json doc = parseJson(path);
  MhSkeleton skeleton;
  if (!doc.is_object() || !doc.contains("bones") || !doc["bones"].is_object())
    fail(path, 0, "no 'bones' object");
  if (doc.contains("joints")) {
    if (!doc["joints"].is_object()) fail(path, 0, "'joints' is not an object");
    for (const auto& [name, list] : doc["joints"].items()) {
      std::vector<int>& verts = skeleton.joints[name];
      if (!list.is_array() || list.empty()) fail(path, 0, "joint '" + name + "': expected a list of vertices");
      for (const Json& v : list) {
        if (!v.is_number_integer()) fail(path, 0, "joint '" + name + "': expected a list of vertices");
        verts.push_back(v.get<int>());
        checkVertex(path, 0, verts.back(), base_vertex_count, "the base mesh");
      }
    }
  }
  for (const auto& [name, b] : doc["bones"].items()) {
    const std::string where = "bone '" + name + "'";
    if (!b.is_object() || !b.contains("head") || !b["head"].is_string() || !b.contains("tail") ||
        !b["tail"].is_string())
      fail(path, 0, where + ": needs 'head' and 'tail' joint names");
    MhSkeleton::Bone bone;
    bone.name = name;
    bone.head = b["head"].get<std::string>();
    bone.tail = b["tail"].get<std::string>();
    if (b.contains("parent") && b["parent"].is_string()) bone.parent = b["parent"].get<std::string>();
    if (b.contains("reference")) bone.reference = stringList(path, where + " 'reference'", b["reference"]);
    if (b.contains("weights_reference"))
      bone.weights_reference = stringList(path, where + " 'weights_reference'", b["weights_reference"]);
    // The default rig keeps its joint positions elsewhere (planes/helper groups); the rigs we use
    // for joints list them, and the caller checks the ones it needs.
    skeleton.bones.push_back(std::move(bone));
  }
  for (const MhSkeleton::Bone& bone : skeleton.bones)
    if (!bone.parent.empty() && !skeleton.bone(bone.parent))
      fail(path, 0, "bone '" + bone.name + "': unknown parent '" + bone.parent + "'");
  return skeleton;
}

MhWeights readWeights(const std::string& path, int base_vertex_count) {
  const Json doc = parseJson(path);
  if (!doc.is_object() || !doc.contains("weights") || !doc["weights"].is_object())
    fail(path, 0, "no 'weights' object");
  MhWeights weights;
  for (const auto& [bone, list] : doc["weights"].items()) {
    auto& out = weights[bone];
    if (!list.is_array()) fail(path, 0, "bone '" + bone + "': expected a list of [vertex, weight]");
    out.reserve(list.size());
    for (const Json& pair : list) {
      if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number_integer() || !pair[1].is_number())
        fail(path, 0, "bone '" + bone + "': expected [vertex, weight], found " + pair.dump());
      const int v = pair[0].get<int>();
      checkVertex(path, 0, v, base_vertex_count, "the base mesh");
      out.emplace_back(v, pair[1].get<float>());
    }
  }
  return weights;
}

std::vector<TargetEntry> readTargetCatalog(const std::string& path) {
  const std::string text = readFile(path);
  std::vector<TargetEntry> entries;
  LineReader lines(text);
  while (lines.next()) {
    if (lines.isCommentOrBlank()) continue;
    const auto& f = lines.fields();
    if (f.size() != 4) fail(path, lines.number(), "expected 'logical_path bytes git_blob stored_path'");
    TargetEntry e;
    e.logical_path = std::string(f[0]);
    e.bytes = number<std::int64_t>(path, lines, 1, "a size in bytes");
    e.stored_path = std::string(f[3]);
    entries.push_back(std::move(e));
  }
  if (entries.empty()) fail(path, 0, "no targets listed");
  return entries;
}

}  // namespace mocap

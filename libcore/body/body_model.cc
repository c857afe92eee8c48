#include "body_model.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "util/data_path.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

/// MakeHuman's mesh unit is the decimetre (BODY-MODELS.md §2); ours the millimetre.
constexpr float kMmPerMeshUnit = 100.0f;

/// Skin weights below this are dropped, as MakeHuman does (BODY-MODELS.md §6, §7).
constexpr float kMinSkinWeight = 1e-4f;

struct Paths {
  std::string sizes, catalog, targets_root, base, proxy_obj, proxy_fit, rig, default_rig, weights;

  explicit Paths(const std::string& directory) {
    const fs::path d(directory);
    const fs::path mh = d / "makehuman";
    sizes = (d / "sizes.tsv").string();
    catalog = (mh / "targets.tsv").string();
    targets_root = mh.string();
    base = (mh / "base.obj").string();
    proxy_obj = (mh / "proxy" / "proxy741.obj").string();
    proxy_fit = (mh / "proxy" / "proxy741.proxy").string();
    rig = (mh / "rigs" / "cmu_mb.mhskel").string();
    default_rig = (mh / "rigs" / "default.mhskel").string();
    weights = (mh / "rigs" / "default_weights.mhw").string();
  }
};

/// Our joint for a bone of cmu_mb: the bone itself, or for the four bones our skeleton drops
/// (LHipJoint, RHipJoint, LThumb, RThumb) the nearest ancestor we keep. A dropped bone never
/// rotates against its parent, so its vertices moving with the parent is exactly its motion.
int keptJoint(const MhSkeleton& rig, const std::string& bone_name) {
  const MhSkeleton::Bone* bone = rig.bone(bone_name);
  while (bone) {
    if (const auto joint = jointFromName(bone->name)) return index(*joint);
    bone = bone->parent.empty() ? nullptr : rig.bone(bone->parent);
  }
  return -1;
}

/// Triangles of a polygon; a quad is cut along its shorter diagonal (on the proxy's own
/// coordinates), which bends least when the quad is not flat.
void triangulate(const std::vector<int>& face, const std::vector<glm::vec3>& positions,
                 std::vector<std::array<std::uint32_t, 3>>& out) {
  auto u = [&](int i) { return static_cast<std::uint32_t>(face[i]); };
  if (face.size() == 4) {
    const float d02 = glm::distance(positions[face[0]], positions[face[2]]);
    const float d13 = glm::distance(positions[face[1]], positions[face[3]]);
    if (d02 <= d13) {
      out.push_back({u(0), u(1), u(2)});
      out.push_back({u(0), u(2), u(3)});
    } else {
      out.push_back({u(0), u(1), u(3)});
      out.push_back({u(1), u(2), u(3)});
    }
    return;
  }
  for (size_t k = 1; k + 1 < face.size(); ++k) out.push_back({u(0), u(k), u(k + 1)});
}

}  // namespace

struct BodyModelLoader::Assets {
  std::string targets_root;
  std::vector<BodySize> sizes;
  std::vector<TargetEntry> catalog;
  std::map<std::string, std::int64_t> stored_bytes;  // stored target → its size in bytes

  std::vector<glm::vec3> base_vertices;    // dm, MakeHuman's frame
  std::vector<int> body_group_vertices;    // base vertices of the `body` group (for height)
  std::vector<std::array<std::uint32_t, 3>> body_group_triangles;  // the closed `body` surface
  ProxyFit proxy;
  std::array<std::vector<int>, kNumJoints> joint_vertices;  // each joint's helper-cube vertices

  // Shape-independent parts of the model.
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<BodyPart> triangle_parts;
  std::vector<std::array<std::uint8_t, 4>> skin_joints;
  std::vector<glm::vec4> skin_weights;
};

namespace {

/// Per base vertex, the weight of each of our 27 joints, from default_weights.mhw through the
/// cmu_mb bones' references (BODY-MODELS.md §7); only for the vertices in `needed`.
std::map<int, std::array<float, kNumJoints>> baseVertexWeights(const MhSkeleton& rig, const MhSkeleton& default_rig,
                                                              const MhWeights& weights, const std::set<int>& needed,
                                                              const std::string& rig_path) {
  // Default bone → our joint. A cmu_mb bone takes the weights of the default bones it lists in
  // `weights_reference`, or else in `reference`.
  std::map<std::string, int> joint_of_default;
  for (const MhSkeleton::Bone& bone : rig.bones) {
    const int joint = keptJoint(rig, bone.name);
    if (joint < 0) throw BodyDataError(rig_path + ": bone '" + bone.name + "' is not under a joint of ours");
    for (const std::string& ref : bone.weights_reference.empty() ? bone.reference : bone.weights_reference)
      joint_of_default.emplace(ref, joint);
  }
  // Default bones no cmu_mb bone names (face, tongue, eyes, breasts, the thumb's tip) go with
  // their nearest named ancestor, as MakeHuman adds unreferenced child chains to the bone that
  // references their parent.
  auto jointFor = [&](const std::string& name) {
    for (const MhSkeleton::Bone* b = default_rig.bone(name); b;
         b = b->parent.empty() ? nullptr : default_rig.bone(b->parent)) {
      const auto it = joint_of_default.find(b->name);
      if (it != joint_of_default.end()) return it->second;
    }
    const auto it = joint_of_default.find(name);
    return it != joint_of_default.end() ? it->second : index(Joint::HIPS);
  };

  // The file's per-vertex sums are not normalised (0.32–1.67): divide by the total, then drop
  // tiny shares (MakeHuman's loader, BODY-MODELS.md §7).
  std::map<int, float> total;
  for (const auto& [bone, list] : weights)
    for (const auto& [v, w] : list)
      if (needed.count(v)) total[v] += w;
  std::map<int, std::array<float, kNumJoints>> out;
  for (int v : needed) out[v].fill(0.0f);
  for (const auto& [bone, list] : weights) {
    const int joint = jointFor(bone);
    for (const auto& [v, w] : list) {
      const auto it = out.find(v);
      if (it == out.end()) continue;
      const float share = w / total[v];
      if (share > kMinSkinWeight) it->second[joint] += share;
    }
  }
  for (auto& [v, w] : out)
    if (total[v] <= 0.0f) w[index(Joint::HIPS)] = 1.0f;  // unweighted vertices go to the root
  return out;
}

}  // namespace

BodyModelLoader::BodyModelLoader(const std::string& directory) {
  const Paths paths(directory.empty() ? dataPath("body") : directory);
  auto a = std::make_unique<Assets>();
  a->targets_root = paths.targets_root;
  a->sizes = readBodySizes(paths.sizes);
  a->catalog = readTargetCatalog(paths.catalog);
  for (const TargetEntry& e : a->catalog) {
    const auto [it, inserted] = a->stored_bytes.emplace(e.stored_path, e.bytes);
    if (!inserted && it->second != e.bytes)
      throw BodyDataError(paths.catalog + ": '" + e.stored_path + "' listed with two sizes");
  }
  for (const auto& [stored, bytes] : a->stored_bytes) {
    const fs::path file = fs::path(a->targets_root) / stored;
    std::error_code ec;
    const auto actual = fs::file_size(file, ec);
    if (ec) throw BodyDataError(file.string() + ": cannot open file (listed in " + paths.catalog + ")");
    if (static_cast<std::int64_t>(actual) != bytes)
      throw BodyDataError(file.string() + ": " + std::to_string(actual) + " bytes, " + paths.catalog + " says " +
                          std::to_string(bytes) + " (truncated or modified)");
  }

  // Base mesh: all vertices are kept (targets, the proxy fit and the joints index them), but only
  // the `body` group is measured; the helper geometry is never rendered (BODY-MODELS.md §2).
  const ObjMesh base = readObj(paths.base);
  a->base_vertices = base.vertices;
  const int n_base = static_cast<int>(base.vertices.size());
  const auto body_group = std::find(base.group_names.begin(), base.group_names.end(), "body");
  if (body_group == base.group_names.end()) throw BodyDataError(paths.base + ": no 'body' group");
  {
    const int g = static_cast<int>(body_group - base.group_names.begin());
    std::vector<char> in_body(n_base, 0);
    for (size_t f = 0; f < base.faces.size(); ++f) {
      if (base.face_groups[f] != g) continue;
      for (int v : base.faces[f]) in_body[v] = 1;
      triangulate(base.faces[f], base.vertices, a->body_group_triangles);
    }
    for (int v = 0; v < n_base; ++v)
      if (in_body[v]) a->body_group_vertices.push_back(v);
    if (a->body_group_vertices.empty()) throw BodyDataError(paths.base + ": the 'body' group has no faces");
  }

  // The proxy: its topology from the OBJ, its placement from the .proxy fit (BODY-MODELS.md §6).
  a->proxy = readProxy(paths.proxy_fit, n_base);
  const ObjMesh proxy_mesh = readObj(paths.proxy_obj);
  if (proxy_mesh.vertices.size() != a->proxy.vertices.size())
    throw BodyDataError(paths.proxy_obj + ": " + std::to_string(proxy_mesh.vertices.size()) + " vertices, but " +
                        paths.proxy_fit + " fits " + std::to_string(a->proxy.vertices.size()));
  for (const auto& face : proxy_mesh.faces) triangulate(face, proxy_mesh.vertices, a->triangles);

  // Joints: each of ours is the head of the cmu_mb bone of the same name, at the mean of the
  // helper-cube vertices the rig lists for it (BODY-MODELS.md §7).
  const MhSkeleton rig = readSkeleton(paths.rig, n_base);
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string name(kJointNames[j]);
    const MhSkeleton::Bone* bone = rig.bone(name);
    if (!bone) throw BodyDataError(paths.rig + ": no bone '" + name + "'");
    const auto it = rig.joints.find(bone->head);
    if (it == rig.joints.end())
      throw BodyDataError(paths.rig + ": bone '" + name + "': no vertices for joint '" + bone->head + "'");
    a->joint_vertices[j] = it->second;
    // Our parent must be the rig's, once the dropped bones are skipped.
    const int parent = bone->parent.empty() ? -1 : keptJoint(rig, bone->parent);
    if (parent != kJointParents[j])
      throw BodyDataError(paths.rig + ": bone '" + name + "' has parent '" + bone->parent +
                          "', which does not match our skeleton");
  }

  // Skinning of the proxy: Σ over its references of (reference weight × the base vertex's joint
  // weights), tiny or negative products dropped, then the 4 heaviest joints (BODY-MODELS.md §6).
  {
    std::set<int> needed;
    for (const ProxyFit::Vertex& v : a->proxy.vertices) needed.insert(v.refs.begin(), v.refs.end());
    const auto base_weights = baseVertexWeights(rig, readSkeleton(paths.default_rig, n_base),
                                                readWeights(paths.weights, n_base), needed, paths.rig);
    for (const ProxyFit::Vertex& v : a->proxy.vertices) {
      std::array<float, kNumJoints> w{};
      for (int k = 0; k < 3; ++k) {
        if (v.weights[k] == 0.0f) continue;  // a single-reference vertex has weights (1, 0, 0)
        const auto& bw = base_weights.at(v.refs[k]);
        for (int j = 0; j < kNumJoints; ++j) {
          const float product = v.weights[k] * bw[j];
          if (product >= kMinSkinWeight) w[j] += product;
        }
      }
      std::array<int, kNumJoints> order;
      for (int j = 0; j < kNumJoints; ++j) order[j] = j;
      std::partial_sort(order.begin(), order.begin() + 4, order.end(), [&](int x, int y) { return w[x] > w[y]; });
      float sum = 0.0f;
      for (int k = 0; k < 4; ++k) sum += w[order[k]];
      std::array<std::uint8_t, 4> joints{};
      glm::vec4 weights(0.0f);
      if (sum <= 0.0f) {
        weights[0] = 1.0f;  // cannot happen with the shipped data; keeps the invariant anyway
      } else {
        for (int k = 0; k < 4; ++k) {
          if (w[order[k]] <= 0.0f) break;
          joints[k] = static_cast<std::uint8_t>(order[k]);
          weights[k] = w[order[k]] / sum;
        }
      }
      a->skin_joints.push_back(joints);
      a->skin_weights.push_back(weights);
    }
  }

  // A triangle's part is that of the joint with the most weight over its three vertices.
  for (const auto& t : a->triangles) {
    std::array<float, kNumJoints> w{};
    for (std::uint32_t v : t)
      for (int k = 0; k < 4; ++k) w[a->skin_joints[v][k]] += a->skin_weights[v][k];
    const int dominant = static_cast<int>(std::max_element(w.begin(), w.end()) - w.begin());
    a->triangle_parts.push_back(kJointParts[dominant]);
  }
  assets_ = std::move(a);
}

BodyModelLoader::~BodyModelLoader() = default;
BodyModelLoader::BodyModelLoader(BodyModelLoader&&) noexcept = default;
BodyModelLoader& BodyModelLoader::operator=(BodyModelLoader&&) noexcept = default;

const std::vector<BodySize>& BodyModelLoader::sizes() const { return assets_->sizes; }

std::vector<std::string> BodyModelLoader::names() const {
  std::vector<std::string> out;
  for (const BodySize& s : assets_->sizes) out.push_back(s.name);
  return out;
}

const BodySize& BodyModelLoader::size(const std::string& name) const {
  for (const BodySize& s : assets_->sizes)
    if (s.name == name) return s;
  std::string valid;
  for (const BodySize& s : assets_->sizes) valid += (valid.empty() ? "" : ", ") + s.name;
  throw BodyDataError("unknown body size '" + name + "'; valid names: " + valid);
}

BodyModel BodyModelLoader::load(const std::string& name) const { return build(size(name)); }

BodyModel BodyModelLoader::build(const BodySize& size) const {
  const Assets& a = *assets_;
  if (!size.shape.Check()) throw BodyDataError("body size '" + size.name + "': MakeHuman slider out of range");

  // Shape the base mesh, helpers included: P = P_base + Σ w · D (BODY-MODELS.md §2, §4).
  std::vector<glm::vec3> p = a.base_vertices;
  const int n_base = static_cast<int>(p.size());
  for (const WeightedTarget& t : targetWeights(size.shape, a.catalog)) {
    const float w = static_cast<float>(t.weight);
    for (const TargetOffset& o : readTarget((fs::path(a.targets_root) / t.stored_path).string(), n_base))
      p[o.vertex] += w * o.delta;
  }

  // Fit the proxy to the shaped mesh: barycentric point plus an offset scaled per axis by how the
  // body's size changed along it (BODY-MODELS.md §6).
  const ProxyFit& fit = a.proxy;
  glm::vec3 scale;
  for (int axis = 0; axis < 3; ++axis)
    scale[axis] = std::abs(p[fit.scale_refs[axis][0]][axis] - p[fit.scale_refs[axis][1]][axis]) /
                  fit.scale_distance[axis];
  BodyModel model;
  model.size = size;
  model.vertices.reserve(fit.vertices.size());
  for (const ProxyFit::Vertex& v : fit.vertices)
    model.vertices.push_back(v.weights[0] * p[v.refs[0]] + v.weights[1] * p[v.refs[1]] + v.weights[2] * p[v.refs[2]] +
                             scale * v.offset);

  for (int j = 0; j < kNumJoints; ++j) {
    glm::vec3 sum(0.0f);
    for (int v : a.joint_vertices[j]) sum += p[v];
    model.skeleton.joints[j] = sum / static_cast<float>(a.joint_vertices[j].size());
  }

  float body_min = p[a.body_group_vertices[0]].y, body_max = body_min;
  for (int v : a.body_group_vertices) {
    body_min = std::min(body_min, p[v].y);
    body_max = std::max(body_max, p[v].y);
  }
  model.measured_height_mm = (body_max - body_min) * kMmPerMeshUnit;
  model.body_volume_litres = static_cast<float>(meshVolume(p, a.body_group_triangles));  // dm³ = L

  // Into the body frame: mm, the lowest rendered vertex on the ground, the Hips above the origin.
  // MakeHuman's axes are already ours (y up, facing +z, the body's left at +x).
  float ground = model.vertices[0].y;
  for (const glm::vec3& v : model.vertices) ground = std::min(ground, v.y);
  const glm::vec3 origin(model.skeleton.joints[0].x, ground, model.skeleton.joints[0].z);
  for (glm::vec3& v : model.vertices) v = (v - origin) * kMmPerMeshUnit;
  for (glm::vec3& j : model.skeleton.joints) j = (j - origin) * kMmPerMeshUnit;

  model.triangles = a.triangles;
  model.triangle_parts = a.triangle_parts;
  model.skin_joints = a.skin_joints;
  model.skin_weights = a.skin_weights;
  return model;
}

std::vector<std::string> bodySizeNames() {
  std::vector<std::string> out;
  for (const BodySize& s : readBodySizes(dataPath("body/sizes.tsv"))) out.push_back(s.name);
  return out;
}

BodyModel loadBodyModel(const std::string& name) { return BodyModelLoader().load(name); }

namespace {

glm::vec3 skinVertex(const BodyModel& body, const std::array<glm::mat4, kNumJoints>& skinning, size_t i) {
  const glm::vec4 rest(body.vertices[i], 1.0f);
  const auto& joints = body.skin_joints[i];
  const glm::vec4& w = body.skin_weights[i];
  glm::vec4 out = w[0] * (skinning[joints[0]] * rest);
  // Weights are sorted heaviest first, so the first zero ends the vertex.
  for (int k = 1; k < 4 && w[k] > 0.0f; ++k) out += w[k] * (skinning[joints[k]] * rest);
  return glm::vec3(out);
}

}  // namespace

void skinVertices(const BodyModel& body, const std::array<glm::mat4, kNumJoints>& skinning,
                  std::vector<glm::vec3>& vertices) {
  const size_t n = body.vertices.size();
  vertices.resize(n);
  for (size_t i = 0; i < n; ++i) vertices[i] = skinVertex(body, skinning, i);
}

void skinVertices(const BodyModel& body, const std::array<glm::mat4, kNumJoints>& skinning,
                  const std::vector<std::uint32_t>& which, std::vector<glm::vec3>& vertices) {
  vertices.resize(body.vertices.size());
  for (std::uint32_t i : which) vertices[i] = skinVertex(body, skinning, i);
}

void vertexNormals(const std::vector<glm::vec3>& vertices,
                   const std::vector<std::array<std::uint32_t, 3>>& triangles, std::vector<glm::vec3>& normals) {
  normals.assign(vertices.size(), glm::vec3(0.0f));
  for (const auto& t : triangles) {
    // The cross product's length is twice the area: larger triangles count for more.
    const glm::vec3 n = glm::cross(vertices[t[1]] - vertices[t[0]], vertices[t[2]] - vertices[t[0]]);
    normals[t[0]] += n;
    normals[t[1]] += n;
    normals[t[2]] += n;
  }
  for (glm::vec3& n : normals) {
    const float len = glm::length(n);
    n = len > 0.0f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
  }
}

void poseBody(const BodyModel& body, const Pose& pose, PosedBody& out) {
  out.joints = forwardKinematics(body.skeleton, pose);
  skinVertices(body, skinningMatrices(body.skeleton, out.joints), out.vertices);
  vertexNormals(out.vertices, body.triangles, out.normals);
}

double meshVolume(const std::vector<glm::vec3>& vertices, const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  // Relative to the centroid, so that a small hole adds only the thin cone from there to it.
  glm::dvec3 centre(0.0);
  for (const glm::vec3& v : vertices) centre += glm::dvec3(v);
  centre /= static_cast<double>(std::max<size_t>(1, vertices.size()));
  double six_volume = 0.0;
  for (const auto& t : triangles) {
    const glm::dvec3 a = glm::dvec3(vertices[t[0]]) - centre, b = glm::dvec3(vertices[t[1]]) - centre,
                     c = glm::dvec3(vertices[t[2]]) - centre;
    six_volume += glm::dot(a, glm::cross(b, c));
  }
  return six_volume / 6.0;
}

}  // namespace mocap

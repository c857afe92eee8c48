#include "retarget.h"

#include <cmath>
#include <filesystem>

namespace mocap {

namespace {

constexpr glm::dquat kIdentity(1.0, 0.0, 0.0, 0.0);

// The smallest rotation taking direction a onto direction b (neither need be unit length).
glm::dquat rotationBetween(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 u = glm::normalize(a), v = glm::normalize(b);
  const double d = glm::dot(u, v);
  if (d < -1.0 + 1e-12) {
    // Opposite: half a turn about any axis perpendicular to u.
    glm::dvec3 axis = glm::cross(u, glm::dvec3(1, 0, 0));
    if (glm::dot(axis, axis) < 1e-12) axis = glm::cross(u, glm::dvec3(0, 1, 0));
    axis = glm::normalize(axis);
    return glm::dquat(0.0, axis.x, axis.y, axis.z);
  }
  const glm::dvec3 c = glm::cross(u, v);
  return glm::normalize(glm::dquat(1.0 + d, c.x, c.y, c.z));
}

// The signed file axis nearest to v, skipping `skip` (an axis index, or −1).
glm::dvec3 snapToAxis(const glm::dvec3& v, int skip, int* chosen = nullptr) {
  int best = -1;
  for (int k = 0; k < 3; ++k)
    if (k != skip && (best < 0 || std::fabs(v[k]) > std::fabs(v[best]))) best = k;
  glm::dvec3 axis(0.0);
  axis[best] = v[best] < 0.0 ? -1.0 : 1.0;
  if (chosen) *chosen = best;
  return axis;
}

// Our joints' first child (−1 for leaves): the bone a joint's rotation turns (skeleton_table.h).
std::array<int, kNumJoints> firstChildren() {
  std::array<int, kNumJoints> first;
  first.fill(-1);
  for (int j = kNumJoints - 1; j > 0; --j) first[kJointParents[j]] = j;
  return first;
}

// Step 1 of retarget.h: the source's rest body frame, columns (left, up, forward) in file axes.
glm::dmat3 sourceBodyAxes(const std::array<int, kNumJoints>& src, const BvhTransforms& rest) {
  const auto at = [&](Joint j) { return rest.positions[src[index(j)]]; };
  const auto mapped = [&](Joint j) { return src[index(j)] >= 0; };
  const glm::dvec3 hips = at(Joint::HIPS);

  glm::dvec3 up(0.0);
  for (const Joint j : {Joint::HEAD, Joint::NECK1, Joint::NECK, Joint::SPINE1, Joint::SPINE})
    if (mapped(j) && glm::length(at(j) - hips) > 0.0) {
      up = at(j) - hips;
      break;
    }
  glm::dvec3 left(0.0);
  if (mapped(Joint::LEFT_UP_LEG) && mapped(Joint::RIGHT_UP_LEG))
    left += at(Joint::LEFT_UP_LEG) - at(Joint::RIGHT_UP_LEG);
  if (mapped(Joint::LEFT_ARM) && mapped(Joint::RIGHT_ARM)) left += at(Joint::LEFT_ARM) - at(Joint::RIGHT_ARM);

  if (glm::dot(up, up) == 0.0) up = glm::dvec3(0, 1, 0);  // BVH's usual convention
  int up_axis = 1;
  const glm::dvec3 up_snapped = snapToAxis(up, -1, &up_axis);
  left -= glm::dot(left, up_snapped) * up_snapped;
  if (glm::dot(left, left) == 0.0) left = up_axis == 0 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const glm::dvec3 left_snapped = snapToAxis(left, up_axis);
  // Ours: left +x, up +y, forward +z, so forward = left × up.
  return glm::dmat3(left_snapped, up_snapped, glm::cross(left_snapped, up_snapped));
}

// Point 6 of retarget.h: a calibration pose in front of the motion.
bool startsWithReferenceFrame(const Bvh& bvh) {
  if (bvh.num_frames < 2 || bvh.joints.empty()) return false;
  const BvhJoint& root = bvh.joints[0];
  bool any_rotation = false, first_zero = true, second_zero = true;
  for (std::size_t k = 0; k < root.channels.size(); ++k) {
    if (root.channels[k] < BvhChannel::kXrotation) continue;
    any_rotation = true;
    first_zero = first_zero && bvh.frame(0)[root.first_channel + k] == 0.0f;
    second_zero = second_zero && bvh.frame(1)[root.first_channel + k] == 0.0f;
  }
  return any_rotation && first_zero && !second_zero;
}

double legLength(const RestSkeleton& s, Joint up, Joint knee, Joint ankle) {
  return glm::length(s.joints[index(knee)] - s.joints[index(up)]) +
         glm::length(s.joints[index(ankle)] - s.joints[index(knee)]);
}

}  // namespace

Motion retarget(const Bvh& bvh, const JointMap& map, const RestSkeleton& skeleton, const RetargetOptions& options) {
  const std::array<int, kNumJoints> src = resolveJointMap(map, bvh);
  const std::array<int, kNumJoints> first_child = firstChildren();
  const BvhTransforms rest = bvhRestTransforms(bvh);

  const glm::dmat3 axes = sourceBodyAxes(src, rest);
  const glm::dmat3 to_body = glm::transpose(axes);
  const glm::dquat axes_q = glm::quat_cast(axes);
  const auto bodyVector = [&](const glm::dvec3& v) { return to_body * v; };
  const auto bodyRotation = [&](const glm::dquat& q) { return glm::normalize(glm::conjugate(axes_q) * q * axes_q); };

  const auto ourRest = [&](int j) { return glm::dvec3(skeleton.joints[j]); };
  const double our_eps = 1e-3;  // mm
  const double source_eps = 1e-6 * std::max(bvh.rest_extent, 1e-9);
  const auto sourceRestBone = [&](int j, int d) { return bodyVector(rest.positions[src[d]] - rest.positions[src[j]]); };

  // Steps 2–3: for each of our joints, the joint whose direction it follows (or −1) and A_j.
  std::array<int, kNumJoints> follow;
  follow.fill(-1);
  std::array<glm::dquat, kNumJoints> align;
  align.fill(kIdentity);
  for (int j = 0; j < kNumJoints; ++j) {
    if (j > 0) align[j] = align[kJointParents[j]];
    if (src[j] < 0) continue;
    // The swing target: the first mapped joint down the chain, through unmapped ones only (they
    // keep their rest pose relative to j, so the whole stretch turns with j).
    int d = first_child[j];
    while (d >= 0 && src[d] < 0) d = first_child[d];
    const auto usable = [&](int to) {
      return src[to] != src[j] && glm::length(ourRest(to) - ourRest(j)) > our_eps &&
             glm::length(sourceRestBone(j, to)) > source_eps;
    };
    if (d >= 0 && usable(d)) follow[j] = d;
    if (j == index(Joint::HIPS)) continue;  // the root's frame is the body frame on both sides
    // The rest alignment: the first usable pair down the chain, mapped or not in between.
    for (int e = first_child[j]; e >= 0; e = first_child[e]) {
      if (src[e] >= 0 && usable(e)) {
        align[j] = rotationBetween(ourRest(e) - ourRest(j), sourceRestBone(j, e));
        break;
      }
    }
  }

  // Step 4: the root's scale and reference point.
  double scale = bvh.millimetresPerUnit();
  const auto mapped = [&](Joint j) { return src[index(j)] >= 0; };
  const bool legs = mapped(Joint::LEFT_UP_LEG) && mapped(Joint::LEFT_LEG) && mapped(Joint::LEFT_FOOT) &&
                    mapped(Joint::RIGHT_UP_LEG) && mapped(Joint::RIGHT_LEG) && mapped(Joint::RIGHT_FOOT);
  if (options.scale_by_leg_length && legs) {
    const auto sourceLeg = [&](Joint up, Joint knee, Joint ankle) {
      return glm::length(sourceRestBone(index(up), index(knee))) +
             glm::length(sourceRestBone(index(knee), index(ankle)));
    };
    const double source_leg = sourceLeg(Joint::LEFT_UP_LEG, Joint::LEFT_LEG, Joint::LEFT_FOOT) +
                              sourceLeg(Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, Joint::RIGHT_FOOT);
    const double our_leg = legLength(skeleton, Joint::LEFT_UP_LEG, Joint::LEFT_LEG, Joint::LEFT_FOOT) +
                           legLength(skeleton, Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, Joint::RIGHT_FOOT);
    if (source_leg > source_eps && our_leg > our_eps) scale = our_leg / source_leg;
  }
  const bool hip_joints = mapped(Joint::LEFT_UP_LEG) && mapped(Joint::RIGHT_UP_LEG);
  const int hips = index(Joint::HIPS), left_hip = index(Joint::LEFT_UP_LEG), right_hip = index(Joint::RIGHT_UP_LEG);
  const auto sourceCentre = [&](const BvhTransforms& t) {
    return hip_joints ? 0.5 * (t.positions[src[left_hip]] + t.positions[src[right_hip]]) : t.positions[src[hips]];
  };
  const glm::dvec3 our_hips_from_centre =
      hip_joints ? ourRest(hips) - 0.5 * (ourRest(left_hip) + ourRest(right_hip)) : glm::dvec3(0.0);

  Motion motion;
  motion.name = std::filesystem::path(bvh.path).stem().string();
  motion.source = bvh.path;
  motion.joint_map = map.name;
  motion.frame_time = bvh.frame_time;
  motion.root_scale = scale;
  motion.first_source_frame = options.skip_reference_frame && startsWithReferenceFrame(bvh) ? 1 : 0;
  const int first = motion.first_source_frame;
  motion.poses.resize(static_cast<std::size_t>(bvh.num_frames - first));

  // Step 5, from the first frame: heading and origin.
  glm::dquat heading = kIdentity;
  glm::dvec3 origin(0.0);
  {
    const BvhTransforms t0 = bvhForwardKinematics(bvh, first);
    if (options.face_forward) {
      const glm::dvec3 facing = bodyRotation(t0.rotations[src[hips]]) * glm::dvec3(0, 0, 1);
      if (std::hypot(facing.x, facing.z) > 1e-3)
        heading = glm::angleAxis(-std::atan2(facing.x, facing.z), glm::dvec3(0, 1, 0));
    }
    if (options.start_at_origin) {
      const glm::dvec3 centre = bodyVector(sourceCentre(t0));
      origin = glm::dvec3(centre.x, 0.0, centre.z);
    }
  }

  std::array<glm::dquat, kNumJoints> world;
  for (int f = first; f < bvh.num_frames; ++f) {
    const BvhTransforms t = bvhForwardKinematics(bvh, f);
    const auto position = [&](int j) { return heading * bodyVector(t.positions[src[j]]); };
    Pose& pose = motion.poses[static_cast<std::size_t>(f - first)];

    world[hips] = glm::normalize(heading * bodyRotation(t.rotations[src[hips]]));
    pose.rotations[hips] = glm::quat(world[hips]);
    const glm::dvec3 centre = heading * (scale * (bodyVector(sourceCentre(t)) - origin));
    pose.root = glm::vec3(centre + world[hips] * our_hips_from_centre);

    for (int j = 1; j < kNumJoints; ++j) {
      const int parent = kJointParents[j];
      if (src[j] < 0) {
        world[j] = world[parent];
        pose.rotations[j] = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
        continue;
      }
      glm::dquat r = heading * bodyRotation(t.rotations[src[j]]) * align[j];
      if (const int d = follow[j]; d >= 0) {
        const glm::dvec3 target = position(d) - position(j);
        if (glm::dot(target, target) > source_eps * source_eps)
          r = rotationBetween(r * (ourRest(d) - ourRest(j)), target) * r;
      }
      world[j] = glm::normalize(r);
      pose.rotations[j] = glm::quat(glm::normalize(glm::conjugate(world[parent]) * world[j]));
    }
  }
  return motion;
}

Motion loadMotion(const std::string& bvh_path, const RestSkeleton& skeleton, const MotionLoadOptions& options) {
  BvhOptions bvh_options;
  bvh_options.unit = options.unit;
  const Bvh bvh = readBvh(bvh_path, bvh_options);
  const JointMap map = options.joint_map.empty() ? detectJointMap(bvh) : readJointMap(options.joint_map);
  return retarget(bvh, map, skeleton, options.retarget);
}

}  // namespace mocap

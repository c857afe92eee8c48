#include "joint_map.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mocap {

namespace {

struct BuiltinMap {
  const char* name;
  std::vector<const char*> required;  // all present: the map fits the file
  std::vector<std::pair<const char*, Joint>> pairs;
};

// The built-in maps. The correspondences follow where the joints are, not only what they are
// called: in the 3ds Max and Biovision namings "LeftShoulder" is the upper arm and the collar
// is "LeftCollar"; spine joints are matched by their height above the hips (ours, from
// MakeHuman's cmu_mb rig: LowerBack +5 cm, Spine +21, Spine1 +36 (the shoulders hang from it),
// Neck +52, Neck1 +57, Head +63). Where a source has no joint for one of ours (the DAZ skeleton
// has no toe, the Biovision one no hand segments), ours keeps its rest pose.
// Our own skeleton, as bvh_writer writes it (posefilesink's BVH, the move clips): every joint by
// its name.
BuiltinMap ownSkeletonMap() {
  BuiltinMap map{"gst-mocap", {"Hips", "LeftUpLeg", "LowerBack", "Neck1", "LeftHandFinger1", "RightHandFinger1"}, {}};
  for (int j = 0; j < kNumJoints; ++j) map.pairs.emplace_back(kJointNames[j].data(), static_cast<Joint>(j));
  return map;
}

const std::vector<BuiltinMap>& builtinMaps() {
  static const std::vector<BuiltinMap> maps = {
      ownSkeletonMap(),
      {"cgspeed-3dsmax",
       {"Hips", "LHipJoint", "LeftHip", "LeftKnee", "LeftElbow", "lowerback", "Chest"},
       {{"Hips", Joint::HIPS},
        {"lowerback", Joint::LOWER_BACK},
        {"Chest", Joint::SPINE},
        {"Chest2", Joint::SPINE1},
        {"lowerneck", Joint::NECK},
        {"Neck", Joint::NECK1},
        {"Head", Joint::HEAD},
        {"LeftCollar", Joint::LEFT_SHOULDER},
        {"LeftShoulder", Joint::LEFT_ARM},
        {"LeftElbow", Joint::LEFT_FORE_ARM},
        {"LeftWrist", Joint::LEFT_HAND},
        {"lhand", Joint::LEFT_FINGER_BASE},
        {"LFingers", Joint::LEFT_HAND_FINGER1},
        {"RightCollar", Joint::RIGHT_SHOULDER},
        {"RightShoulder", Joint::RIGHT_ARM},
        {"RightElbow", Joint::RIGHT_FORE_ARM},
        {"RightWrist", Joint::RIGHT_HAND},
        {"rhand", Joint::RIGHT_FINGER_BASE},
        {"RFingers", Joint::RIGHT_HAND_FINGER1},
        {"LeftHip", Joint::LEFT_UP_LEG},
        {"LeftKnee", Joint::LEFT_LEG},
        {"LeftAnkle", Joint::LEFT_FOOT},
        {"LeftToe", Joint::LEFT_TOE_BASE},
        {"RightHip", Joint::RIGHT_UP_LEG},
        {"RightKnee", Joint::RIGHT_LEG},
        {"RightAnkle", Joint::RIGHT_FOOT},
        {"RightToe", Joint::RIGHT_TOE_BASE}}},
      {"cgspeed-motionbuilder",
       {"Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LowerBack", "Spine1", "LeftForeArm"},
       {{"Hips", Joint::HIPS},
        {"LowerBack", Joint::LOWER_BACK},
        {"Spine", Joint::SPINE},
        {"Spine1", Joint::SPINE1},
        {"Neck", Joint::NECK},
        {"Neck1", Joint::NECK1},
        {"Head", Joint::HEAD},
        {"LeftShoulder", Joint::LEFT_SHOULDER},
        {"LeftArm", Joint::LEFT_ARM},
        {"LeftForeArm", Joint::LEFT_FORE_ARM},
        {"LeftHand", Joint::LEFT_HAND},
        {"LeftFingerBase", Joint::LEFT_FINGER_BASE},
        {"LFingers", Joint::LEFT_HAND_FINGER1},        // most cgspeed files
        {"LeftHandIndex1", Joint::LEFT_HAND_FINGER1},  // subjects 12, 13 and others
        {"RightShoulder", Joint::RIGHT_SHOULDER},
        {"RightArm", Joint::RIGHT_ARM},
        {"RightForeArm", Joint::RIGHT_FORE_ARM},
        {"RightHand", Joint::RIGHT_HAND},
        {"RightFingerBase", Joint::RIGHT_FINGER_BASE},
        {"RFingers", Joint::RIGHT_HAND_FINGER1},
        {"RightHandIndex1", Joint::RIGHT_HAND_FINGER1},
        {"LeftUpLeg", Joint::LEFT_UP_LEG},
        {"LeftLeg", Joint::LEFT_LEG},
        {"LeftFoot", Joint::LEFT_FOOT},
        {"LeftToeBase", Joint::LEFT_TOE_BASE},
        {"RightUpLeg", Joint::RIGHT_UP_LEG},
        {"RightLeg", Joint::RIGHT_LEG},
        {"RightFoot", Joint::RIGHT_FOOT},
        {"RightToeBase", Joint::RIGHT_TOE_BASE}}},
      // hip → abdomen +21 cm → chest +32 → neck +55 → head +62: our Spine, Spine1, Neck, Head;
      // lThigh/lShin/lFoot are hip, knee and ankle (lButtock is a helper above the hip joint);
      // lMid1 is the middle finger's knuckle, about where our LeftHandFinger1 starts.
      {"cgspeed-daz",
       {"hip", "abdomen", "chest", "lShldr", "rShldr", "lThigh", "rThigh"},
       {{"hip", Joint::HIPS},
        {"abdomen", Joint::SPINE},
        {"chest", Joint::SPINE1},
        {"neck", Joint::NECK},
        {"head", Joint::HEAD},
        {"lCollar", Joint::LEFT_SHOULDER},
        {"lShldr", Joint::LEFT_ARM},
        {"lForeArm", Joint::LEFT_FORE_ARM},
        {"lHand", Joint::LEFT_HAND},
        {"lMid1", Joint::LEFT_HAND_FINGER1},
        {"rCollar", Joint::RIGHT_SHOULDER},
        {"rShldr", Joint::RIGHT_ARM},
        {"rForeArm", Joint::RIGHT_FORE_ARM},
        {"rHand", Joint::RIGHT_HAND},
        {"rMid1", Joint::RIGHT_HAND_FINGER1},
        {"lThigh", Joint::LEFT_UP_LEG},
        {"lShin", Joint::LEFT_LEG},
        {"lFoot", Joint::LEFT_FOOT},
        {"rThigh", Joint::RIGHT_UP_LEG},
        {"rShin", Joint::RIGHT_LEG},
        {"rFoot", Joint::RIGHT_FOOT}}},
      // Hips → Chest +12 cm → CS_BVH +28 (the shoulders hang from it) → Neck +39 → Head +52.
      {"biovision",
       {"Hips", "LeftHip", "LeftKnee", "LeftAnkle", "LeftShoulder", "LeftElbow", "LeftWrist", "Chest"},
       {{"Hips", Joint::HIPS},
        {"Chest", Joint::SPINE},
        {"CS_BVH", Joint::SPINE1},
        {"Chest2", Joint::SPINE1},
        {"Neck", Joint::NECK},
        {"Head", Joint::HEAD},
        {"LeftCollar", Joint::LEFT_SHOULDER},
        {"LeftShoulder", Joint::LEFT_ARM},
        {"LeftElbow", Joint::LEFT_FORE_ARM},
        {"LeftWrist", Joint::LEFT_HAND},
        {"RightCollar", Joint::RIGHT_SHOULDER},
        {"RightShoulder", Joint::RIGHT_ARM},
        {"RightElbow", Joint::RIGHT_FORE_ARM},
        {"RightWrist", Joint::RIGHT_HAND},
        {"LeftHip", Joint::LEFT_UP_LEG},
        {"LeftKnee", Joint::LEFT_LEG},
        {"LeftAnkle", Joint::LEFT_FOOT},
        {"RightHip", Joint::RIGHT_UP_LEG},
        {"RightKnee", Joint::RIGHT_LEG},
        {"RightAnkle", Joint::RIGHT_FOOT}}},
      // Hips → Spine +14 cm → Spine1 +24 → Spine2 +34 → Spine3 +44 (the shoulders hang from it)
      // → Neck +54 → Head +64; InHandMiddle is in the palm (our FingerBase), Middle1 the knuckle.
      {"humanik",
       {"Hips", "Spine", "LeftUpLeg", "LeftLeg", "LeftArm", "LeftForeArm", "LeftInHandMiddle"},
       {{"Hips", Joint::HIPS},
        {"Spine", Joint::LOWER_BACK},
        {"Spine1", Joint::SPINE},
        {"Spine3", Joint::SPINE1},
        {"Neck", Joint::NECK},
        {"Head", Joint::HEAD},
        {"LeftShoulder", Joint::LEFT_SHOULDER},
        {"LeftArm", Joint::LEFT_ARM},
        {"LeftForeArm", Joint::LEFT_FORE_ARM},
        {"LeftHand", Joint::LEFT_HAND},
        {"LeftInHandMiddle", Joint::LEFT_FINGER_BASE},
        {"LeftHandMiddle1", Joint::LEFT_HAND_FINGER1},
        {"RightShoulder", Joint::RIGHT_SHOULDER},
        {"RightArm", Joint::RIGHT_ARM},
        {"RightForeArm", Joint::RIGHT_FORE_ARM},
        {"RightHand", Joint::RIGHT_HAND},
        {"RightInHandMiddle", Joint::RIGHT_FINGER_BASE},
        {"RightHandMiddle1", Joint::RIGHT_HAND_FINGER1},
        {"LeftUpLeg", Joint::LEFT_UP_LEG},
        {"LeftLeg", Joint::LEFT_LEG},
        {"LeftFoot", Joint::LEFT_FOOT},
        {"LeftToeBase", Joint::LEFT_TOE_BASE},
        {"RightUpLeg", Joint::RIGHT_UP_LEG},
        {"RightLeg", Joint::RIGHT_LEG},
        {"RightFoot", Joint::RIGHT_FOOT},
        {"RightToeBase", Joint::RIGHT_TOE_BASE}}},
  };
  return maps;
}

std::string ourJointNames() {
  std::string out;
  for (const std::string_view name : kJointNames) {
    if (!out.empty()) out += ' ';
    out += name;
  }
  return out;
}

}  // namespace

JointMap parseJointMap(std::string_view text, const std::string& name) {
  JointMap map;
  map.name = name;
  std::array<int, kNumJoints> target_line{};
  int line_number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find_first_of("\r\n", pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    ++line_number;
    if (end < text.size() && text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ++end;
    pos = end + 1;

    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    std::vector<std::string_view> words;
    std::size_t p = 0;
    while (p < line.size()) {
      while (p < line.size() && (line[p] == ' ' || line[p] == '\t')) ++p;
      const std::size_t q = std::min(line.find_first_of(" \t", p), line.size());
      if (q > p) words.push_back(line.substr(p, q - p));
      p = q;
    }
    if (words.empty()) continue;
    if (words.size() != 2)
      throw MotionError(name, line_number,
                        "expected one 'source target' pair, found " + std::to_string(words.size()) + " word" +
                            (words.size() == 1 ? "" : "s"));
    const std::optional<Joint> target = jointFromName(words[1]);
    if (!target)
      throw MotionError(name, line_number,
                        "'" + std::string(words[1]) + "' is not one of our joints (" + ourJointNames() + ")");
    if (const int previous = target_line[index(*target)]; previous > 0)
      throw MotionError(name, line_number,
                        "target '" + std::string(words[1]) + "' is already mapped on line " + std::to_string(previous));
    target_line[index(*target)] = line_number;
    map.entries.push_back(JointMapEntry{std::string(words[0]), *target, line_number});
  }
  if (target_line[index(Joint::HIPS)] == 0)
    throw MotionError(name, 0, "maps no source joint to Hips, which carries the root's orientation and path");
  return map;
}

JointMap readJointMap(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MotionError(path, 0, "cannot open the joint-map file");
  std::ostringstream content;
  content << in.rdbuf();
  return parseJointMap(content.str(), path);
}

std::vector<std::string> builtinJointMapNames() {
  std::vector<std::string> names;
  for (const BuiltinMap& map : builtinMaps()) names.emplace_back(map.name);
  return names;
}

JointMap builtinJointMap(const std::string& name) {
  for (const BuiltinMap& builtin : builtinMaps()) {
    if (name != builtin.name) continue;
    JointMap map;
    map.name = builtin.name;
    map.builtin = true;
    for (const auto& [source, target] : builtin.pairs) map.entries.push_back(JointMapEntry{source, target, 0});
    return map;
  }
  throw std::invalid_argument("no built-in joint map called '" + name + "'");
}

JointMap detectJointMap(const Bvh& bvh) {
  for (const BuiltinMap& builtin : builtinMaps()) {
    bool fits = true;
    for (const char* joint : builtin.required) fits = fits && bvh.findJoint(joint) >= 0;
    if (fits) return builtinJointMap(builtin.name);
  }
  throw MotionError(bvh.path, 0,
                    "no built-in joint map fits this skeleton (root '" +
                        (bvh.joints.empty() ? std::string() : bvh.joints[0].name) + "', " +
                        std::to_string(bvh.joints.size()) + " joints); give a joint-map file");
}

std::array<int, kNumJoints> resolveJointMap(const JointMap& map, const Bvh& bvh) {
  std::array<int, kNumJoints> source;
  source.fill(-1);
  for (const JointMapEntry& entry : map.entries) {
    const int joint = bvh.findJoint(entry.source);
    if (joint < 0) {
      if (map.builtin) continue;
      throw MotionError(map.name, entry.line,
                        "source joint '" + entry.source + "' (for " + std::string(kJointNames[index(entry.target)]) +
                            ") is not in " + bvh.path);
    }
    if (source[index(entry.target)] >= 0) {
      if (map.builtin) continue;  // an alternative name of a joint already found
      throw MotionError(map.name, entry.line,
                        "target '" + std::string(kJointNames[index(entry.target)]) + "' is mapped twice");
    }
    source[index(entry.target)] = joint;
  }
  if (source[index(Joint::HIPS)] < 0)
    throw MotionError(map.builtin ? bvh.path : map.name, 0,
                      (map.builtin ? "the built-in map " + map.name : std::string("the map")) + " has no joint of " +
                          bvh.path + " for Hips");
  return source;
}

}  // namespace mocap

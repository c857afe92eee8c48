/* gst-mocap — the one definition of our 27-joint skeleton and its body parts.
 *
 * Plain C preprocessor tables with no includes, so that both libcore (C++, no GLib) and the
 * public metadata header (C, installed as <gst/mocap/mocap-skeleton.h>) expand the same list.
 *
 * The joints are MakeHuman's `cmu_mb` rig (named like the CMU BVH joints) without LHipJoint,
 * RHipJoint, LThumb and RThumb, listed so that every parent comes before its children.
 *
 *   X (ENUM_SUFFIX, "Name", parent index or -1, BODY_PART_SUFFIX)
 *
 * A joint's body part is the part its bone (joint → first child) belongs to; the part-ID image
 * and the occlusion flags of DESIGN.md §1.5 use the parts.
 */
#ifndef MOCAP_SKELETON_TABLE_H
#define MOCAP_SKELETON_TABLE_H

#define MOCAP_SKELETON_JOINTS(X)                       \
  X (HIPS,                 "Hips",              -1, TORSO)           \
  X (LOWER_BACK,           "LowerBack",          0, TORSO)           \
  X (SPINE,                "Spine",              1, TORSO)           \
  X (SPINE1,               "Spine1",             2, TORSO)           \
  X (NECK,                 "Neck",               3, HEAD)            \
  X (NECK1,                "Neck1",              4, HEAD)            \
  X (HEAD,                 "Head",               5, HEAD)            \
  X (LEFT_SHOULDER,        "LeftShoulder",       3, TORSO)           \
  X (LEFT_ARM,             "LeftArm",            7, LEFT_UPPER_ARM)  \
  X (LEFT_FORE_ARM,        "LeftForeArm",        8, LEFT_LOWER_ARM)  \
  X (LEFT_HAND,            "LeftHand",           9, LEFT_HAND)       \
  X (LEFT_FINGER_BASE,     "LeftFingerBase",    10, LEFT_HAND)       \
  X (LEFT_HAND_FINGER1,    "LeftHandFinger1",   11, LEFT_HAND)       \
  X (RIGHT_SHOULDER,       "RightShoulder",      3, TORSO)           \
  X (RIGHT_ARM,            "RightArm",          13, RIGHT_UPPER_ARM) \
  X (RIGHT_FORE_ARM,       "RightForeArm",      14, RIGHT_LOWER_ARM) \
  X (RIGHT_HAND,           "RightHand",         15, RIGHT_HAND)      \
  X (RIGHT_FINGER_BASE,    "RightFingerBase",   16, RIGHT_HAND)      \
  X (RIGHT_HAND_FINGER1,   "RightHandFinger1",  17, RIGHT_HAND)      \
  X (LEFT_UP_LEG,          "LeftUpLeg",          0, LEFT_THIGH)      \
  X (LEFT_LEG,             "LeftLeg",           19, LEFT_SHIN)       \
  X (LEFT_FOOT,            "LeftFoot",          20, LEFT_FOOT)       \
  X (LEFT_TOE_BASE,        "LeftToeBase",       21, LEFT_FOOT)       \
  X (RIGHT_UP_LEG,         "RightUpLeg",         0, RIGHT_THIGH)     \
  X (RIGHT_LEG,            "RightLeg",          23, RIGHT_SHIN)      \
  X (RIGHT_FOOT,           "RightFoot",         24, RIGHT_FOOT)      \
  X (RIGHT_TOE_BASE,       "RightToeBase",      25, RIGHT_FOOT)

/* X (ENUM_SUFFIX, "name") */
#define MOCAP_BODY_PARTS(X)                 \
  X (HEAD,            "head")               \
  X (TORSO,           "torso")              \
  X (LEFT_UPPER_ARM,  "left-upper-arm")     \
  X (LEFT_LOWER_ARM,  "left-lower-arm")     \
  X (LEFT_HAND,       "left-hand")          \
  X (RIGHT_UPPER_ARM, "right-upper-arm")    \
  X (RIGHT_LOWER_ARM, "right-lower-arm")    \
  X (RIGHT_HAND,      "right-hand")         \
  X (LEFT_THIGH,      "left-thigh")         \
  X (LEFT_SHIN,       "left-shin")          \
  X (LEFT_FOOT,       "left-foot")          \
  X (RIGHT_THIGH,     "right-thigh")        \
  X (RIGHT_SHIN,      "right-shin")         \
  X (RIGHT_FOOT,      "right-foot")

#define MOCAP_N_JOINTS 27
#define MOCAP_N_BODY_PARTS 14

#endif /* MOCAP_SKELETON_TABLE_H */

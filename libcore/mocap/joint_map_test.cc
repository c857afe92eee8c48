#include "mocap/joint_map.h"

#include <filesystem>
#include <fstream>
#include <map>

#include <unistd.h>

#include "mocap/bvh_writer.h"
#include "mocap/test_support.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;
using mocap::test::expectMotionError;

namespace {

const char* kTwoJoints =
    "HIERARCHY\nROOT pelvis\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "JOINT spine\n{\nOFFSET 0 10 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 5 0\n}\n}\n}\n"
    "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n";

std::string tempFile(const std::string& name, const std::string& text) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("mocap-joint-map-test-" + std::to_string(::getpid()) + "-" + name);
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

}  // namespace

START_TEST(test_parse_map_with_comments) {
  const JointMap map = parseJointMap(
      "# a studio skeleton\r\n"
      "\r\n"
      "pelvis\tHips   # the root\r\n"
      "   spine Spine1\r\n"
      "arm:l LeftArm",
      "studio.map");
  ck_assert_str_eq(map.name.c_str(), "studio.map");
  ck_assert(!map.builtin);
  ck_assert_int_eq(map.entries.size(), 3);
  ck_assert_str_eq(map.entries[0].source.c_str(), "pelvis");
  ck_assert(map.entries[0].target == Joint::HIPS);
  ck_assert_int_eq(map.entries[0].line, 3);
  ck_assert(map.entries[1].target == Joint::SPINE1 && map.entries[1].line == 4);
  ck_assert(map.entries[2].source == "arm:l" && map.entries[2].target == Joint::LEFT_ARM && map.entries[2].line == 5);

  // One source may drive two of our joints.
  const JointMap shared = parseJointMap("pelvis Hips\npelvis LowerBack\n", "shared.map");
  ck_assert_int_eq(shared.entries.size(), 2);
}
END_TEST

START_TEST(test_map_errors) {
  const struct {
    const char* what;
    const char* text;
    int line;
    const char* words;
  } cases[] = {
      {"unknown target", "pelvis Hips\n\n# arms\nupperarm_l LeftUpperArm\n", 4,
       "'LeftUpperArm' is not one of our joints (Hips LowerBack"},
      {"target case matters", "pelvis hips\n", 1, "'hips' is not one of our joints"},
      {"one word", "pelvis Hips\nspine\n", 2, "expected one 'source target' pair, found 1 word"},
      {"three words", "pelvis Hips extra\n", 1, "found 3 words"},
      {"target twice", "pelvis Hips\nspine Spine\nchest Spine\n", 3, "target 'Spine' is already mapped on line 2"},
      {"no Hips", "# nothing\nspine Spine\n", 0, "maps no source joint to Hips"},
      {"empty", "", 0, "maps no source joint to Hips"},
  };
  for (const auto& c : cases)
    expectMotionError([&] { parseJointMap(c.text, "bad.map"); }, "bad.map", c.line, c.words, c.what);
  expectMotionError([] { readJointMap("/nonexistent/studio.map"); }, "/nonexistent/studio.map", 0, "cannot open",
                    "missing map file");
}
END_TEST

// A file's entry for a joint the BVH lacks fails with the map's file and line, the joint and the BVH.
START_TEST(test_resolve_against_bvh) {
  const Bvh bvh = parseBvh(kTwoJoints, "studio.bvh");
  const std::string path = tempFile("studio.map", "pelvis Hips\nspine Spine\n\nchest Spine1  # not in the file\n");
  const JointMap map = readJointMap(path);
  expectMotionError([&] { resolveJointMap(map, bvh); }, path, 4,
                    "source joint 'chest' (for Spine1) is not in studio.bvh", "source not in the BVH");
  std::filesystem::remove(path);

  const std::array<int, kNumJoints> src = resolveJointMap(parseJointMap("pelvis Hips\nspine Spine\n", "ok.map"), bvh);
  ck_assert_int_eq(src[index(Joint::HIPS)], 0);
  ck_assert_int_eq(src[index(Joint::SPINE)], 1);
  ck_assert_int_eq(src[index(Joint::HEAD)], -1);

  // No built-in map fits this skeleton.
  expectMotionError([&] { detectJointMap(bvh); }, "studio.bvh", 0,
                    "no built-in joint map fits this skeleton (root 'pelvis'", "unknown skeleton");
}
END_TEST

// Every shipped clip finds its built-in map, and that map drives the joints that matter.
START_TEST(test_builtin_maps_fit_the_clips) {
  const std::map<std::string, std::string> expected = {{"01_01", "cgspeed-motionbuilder"},
                                                       {"01_03", "cgspeed-motionbuilder"},
                                                       {"02_02_daz", "cgspeed-daz"},
                                                       {"03_03_daz", "cgspeed-daz"},
                                                       {"10_01", "biovision"},
                                                       {"12_03", "cgspeed-motionbuilder"},
                                                       {"131_01", "cgspeed-3dsmax"},
                                                       {"131_02", "cgspeed-3dsmax"},
                                                       {"131_03", "cgspeed-3dsmax"},
                                                       {"13_29", "cgspeed-motionbuilder"},
                                                       {"13_32", "cgspeed-motionbuilder"},
                                                       {"13_39", "cgspeed-motionbuilder"},
                                                       {"13_40", "cgspeed-motionbuilder"},
                                                       {"13_41", "cgspeed-motionbuilder"},
                                                       {"13_42", "cgspeed-motionbuilder"},
                                                       {"cmuGolf", "humanik"}};
  const std::vector<std::string> clips = mocap::test::shippedClips();
  ck_assert_int_eq(clips.size(), expected.size());
  for (const std::string& path : clips) {
    const std::string stem = std::filesystem::path(path).stem().string();
    const Bvh bvh = readBvh(path);
    const JointMap map = detectJointMap(bvh);
    ck_assert_msg(expected.count(stem) && map.name == expected.at(stem), "%s: %s", stem.c_str(), map.name.c_str());
    const std::array<int, kNumJoints> src = resolveJointMap(map, bvh);
    for (const Joint j : {Joint::HIPS, Joint::SPINE, Joint::SPINE1, Joint::NECK, Joint::HEAD, Joint::LEFT_SHOULDER,
                          Joint::LEFT_ARM, Joint::LEFT_FORE_ARM, Joint::LEFT_HAND, Joint::RIGHT_ARM,
                          Joint::RIGHT_FORE_ARM, Joint::RIGHT_HAND, Joint::LEFT_UP_LEG, Joint::LEFT_LEG,
                          Joint::LEFT_FOOT, Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, Joint::RIGHT_FOOT})
      ck_assert_msg(src[index(j)] >= 0, "%s: %s unmapped", stem.c_str(), std::string(kJointNames[index(j)]).c_str());
    // The left of ours is driven by the left of theirs: its rest position is on the +x side.
    const BvhTransforms rest = bvhRestTransforms(bvh);
    ck_assert(rest.positions[src[index(Joint::LEFT_HAND)]].x > rest.positions[src[index(Joint::RIGHT_HAND)]].x);
  }
  // The 3ds Max and MotionBuilder flavours call different joints LeftShoulder.
  const JointMap max = builtinJointMap("cgspeed-3dsmax");
  for (const JointMapEntry& e : max.entries)
    if (e.source == "LeftShoulder") ck_assert(e.target == Joint::LEFT_ARM);
  ck_assert_int_eq(builtinJointMapNames().size(), 6);
}
END_TEST

// What we write ourselves (posefilesink, the move clips) reads back through its own map.
START_TEST(test_our_own_bvh_is_recognised) {
  RestSkeleton skeleton;
  skeleton.joints[0] = glm::vec3(0, 1000, 0);
  for (int j = 1; j < kNumJoints; ++j)
    skeleton.joints[j] = skeleton.joints[kJointParents[j]] + glm::vec3(10.0f * (j % 3) - 10.0f, 80, 5);
  std::vector<Pose> poses(3, Pose::rest(skeleton));
  poses[1].rotations[index(Joint::LEFT_ARM)] = glm::angleAxis(0.5f, glm::vec3(0, 0, 1));
  const Bvh bvh = parseBvh(formatBvh(skeleton, poses, BvhWriteOptions{}), "ours.bvh");
  const JointMap map = detectJointMap(bvh);
  ck_assert_str_eq(map.name.c_str(), "gst-mocap");
  const std::array<int, kNumJoints> resolved = resolveJointMap(map, bvh);
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string expected(kJointNames[j]);
    ck_assert_str_eq(bvh.joints[resolved[j]].name.c_str(), expected.c_str());
  }
}
END_TEST

static Suite* joint_map_suite(void) {
  Suite* s = suite_create("joint_map");
  TCase* tc = tcase_create("maps");
  tcase_add_test(tc, test_parse_map_with_comments);
  tcase_add_test(tc, test_map_errors);
  tcase_add_test(tc, test_resolve_against_bvh);
  tcase_add_test(tc, test_builtin_maps_fit_the_clips);
  tcase_add_test(tc, test_our_own_bvh_is_recognised);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(joint_map_suite)

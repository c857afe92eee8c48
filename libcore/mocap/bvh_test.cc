#include "mocap/bvh.h"

#include <cmath>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

#include "mocap/test_support.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;
using mocap::test::expectMotionError;

namespace {

std::string clip(const std::string& name) { return dataPath("motions/cmu/" + name); }

// A joint's local transform computed the plain way, with matrices: T(position) · R1 · R2 · R3
// in the listed order, each rotation by glm::rotate. Independent of the reader's quaternions.
glm::dmat4 localMatrix(const BvhJoint& joint, const float* row) {
  glm::dvec3 position = joint.offset;
  glm::dmat4 rotation(1.0);
  for (std::size_t k = 0; k < joint.channels.size(); ++k) {
    const double v = row[joint.first_channel + k];
    switch (joint.channels[k]) {
      case BvhChannel::kXposition:
        position.x = v;
        break;
      case BvhChannel::kYposition:
        position.y = v;
        break;
      case BvhChannel::kZposition:
        position.z = v;
        break;
      case BvhChannel::kXrotation:
        rotation = glm::rotate(rotation, glm::radians(v), glm::dvec3(1, 0, 0));
        break;
      case BvhChannel::kYrotation:
        rotation = glm::rotate(rotation, glm::radians(v), glm::dvec3(0, 1, 0));
        break;
      case BvhChannel::kZrotation:
        rotation = glm::rotate(rotation, glm::radians(v), glm::dvec3(0, 0, 1));
        break;
    }
  }
  return glm::translate(glm::dmat4(1.0), position) * rotation;
}

const char* kTiny =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Chest\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 5 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.1\n"
    "0 90 0 0 0 0 0 0 0\n"
    "0 90 0 0 0 0 90 0 0\n";  // line 20: Chest turned 90° about z

std::string replaceLine(std::string text, int line, const std::string& replacement) {
  std::size_t start = 0;
  for (int i = 1; i < line; ++i) start = text.find('\n', start) + 1;
  const std::size_t end = text.find('\n', start);
  return text.replace(start, end - start, replacement);
}

}  // namespace

START_TEST(test_cmu_clip_structure) {
  const Bvh bvh = readBvh(clip("01_01.bvh"));
  ck_assert_int_eq(bvh.joints.size(), 31);
  ck_assert_int_eq(bvh.num_channels, 96);
  ck_assert_int_eq(bvh.num_frames, 2752);
  ck_assert_int_eq(bvh.values.size(), 2752 * 96);
  ck_assert(std::fabs(bvh.frame_time - 0.0083333) < 1e-9);
  ck_assert(bvh.warnings.empty());
  ck_assert_str_eq(bvh.joints[0].name.c_str(), "Hips");
  ck_assert_int_eq(bvh.joints[0].channels.size(), 6);
  ck_assert(bvh.joints[0].channels[3] == BvhChannel::kZrotation);
  const int thumb = bvh.findJoint("LThumb"), hand = bvh.findJoint("LeftHand");
  ck_assert_int_eq(bvh.joints[thumb].parent, hand);
  ck_assert(bvh.joints[thumb].has_end_site);
  ck_assert(std::fabs(bvh.joints[thumb].end_site.z - 0.58547) < 1e-9);
  ck_assert_int_eq(bvh.joints[hand].children.size(), 2);
  ck_assert_int_eq(bvh.joints[bvh.findJoint("LeftUpLeg")].line, 10);
  // Parents come first, columns follow the file order.
  for (std::size_t j = 1; j < bvh.joints.size(); ++j) {
    ck_assert_int_lt(bvh.joints[j].parent, static_cast<int>(j));
    ck_assert_int_eq(bvh.joints[j].first_channel, 6 + 3 * static_cast<int>(j - 1));
  }
}
END_TEST

// FK keeps every bone at its OFFSET's length in every frame (no CMU joint but the root has
// position channels), End Sites included.
START_TEST(test_fk_keeps_bone_lengths_in_every_frame) {
  for (const char* name : {"13_29.bvh", "02_02_daz.bvh", "cmuGolf.bvh"}) {
    const Bvh bvh = readBvh(clip(name));
    double worst = 0.0;
    for (int f = 0; f < bvh.num_frames; ++f) {
      const BvhTransforms t = bvhForwardKinematics(bvh, f);
      for (std::size_t j = 1; j < bvh.joints.size(); ++j) {
        const BvhJoint& joint = bvh.joints[j];
        worst = std::max(
            worst, std::fabs(glm::length(t.positions[j] - t.positions[joint.parent]) - glm::length(joint.offset)));
        if (joint.has_end_site)
          worst =
              std::max(worst, std::fabs(glm::length(t.end_sites[j] - t.positions[j]) - glm::length(joint.end_site)));
      }
    }
    ck_assert_msg(worst < 1e-9 * bvh.rest_extent * 100, "%s: a bone's length changes by %g", name, worst);
  }
}
END_TEST

// The left hand of 01_01, frame 100, by explicit matrix products down the chain
// Hips → LowerBack → Spine → Spine1 → LeftShoulder → LeftArm → LeftForeArm → LeftHand, with the
// columns counted by hand: the root has 6 channels, every other joint 3, in file order.
START_TEST(test_fk_equals_matrix_products) {
  const Bvh bvh = readBvh(clip("01_01.bvh"));
  const int frame = 100;
  const float* row = bvh.frame(frame);
  const char* chain[] = {"Hips", "LowerBack", "Spine", "Spine1", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"};
  glm::dmat4 world(1.0);
  for (const char* name : chain) {
    const int j = bvh.findJoint(name);
    const int column = j == 0 ? 0 : 6 + 3 * (j - 1);
    glm::dvec3 position = bvh.joints[j].offset;
    if (j == 0) position = glm::dvec3(row[0], row[1], row[2]);
    const int r = j == 0 ? 3 : column;
    const glm::dmat4 rotation = glm::rotate(glm::dmat4(1.0), glm::radians(double(row[r])), glm::dvec3(0, 0, 1)) *
                                glm::rotate(glm::dmat4(1.0), glm::radians(double(row[r + 1])), glm::dvec3(0, 1, 0)) *
                                glm::rotate(glm::dmat4(1.0), glm::radians(double(row[r + 2])), glm::dvec3(1, 0, 0));
    world = world * glm::translate(glm::dmat4(1.0), position) * rotation;
  }
  const BvhTransforms t = bvhForwardKinematics(bvh, frame);
  const int hand = bvh.findJoint("LeftHand");
  const glm::dvec3 expected(world[3]);
  ck_assert_msg(glm::length(t.positions[hand] - expected) < 1e-6, "hand at (%f %f %f), matrices say (%f %f %f)",
                t.positions[hand].x, t.positions[hand].y, t.positions[hand].z, expected.x, expected.y, expected.z);
  // Its orientation too: the LFingers offset carried by both.
  const glm::dvec3 fingers = bvh.joints[bvh.findJoint("LFingers")].offset;
  const glm::dvec3 by_matrix = glm::dvec3(world * glm::dvec4(fingers, 0.0));
  ck_assert(glm::length(t.rotations[hand] * fingers - by_matrix) < 1e-6);
  // And for every joint of every clip's frame 1, against the generic matrix product.
  for (const std::string& path : mocap::test::shippedClips()) {
    const Bvh other = readBvh(path);
    const BvhTransforms ot = bvhForwardKinematics(other, 1);
    std::vector<glm::dmat4> m(other.joints.size());
    for (std::size_t j = 0; j < other.joints.size(); ++j) {
      const glm::dmat4 local = localMatrix(other.joints[j], other.frame(1));
      m[j] = other.joints[j].parent < 0 ? local : m[other.joints[j].parent] * local;
      ck_assert_msg(glm::length(ot.positions[j] - glm::dvec3(m[j][3])) < 1e-7 * other.rest_extent, "%s joint %s",
                    path.c_str(), other.joints[j].name.c_str());
      const glm::dmat3 r = glm::mat3_cast(ot.rotations[j]);
      for (int c = 0; c < 3; ++c) ck_assert(glm::length(r[c] - glm::dvec3(m[j][c])) < 1e-9);
    }
  }
}
END_TEST

// cgspeed's MotionBuilder files start with a T-pose frame: arms out sideways within 10° of
// horizontal and straight, legs within 5° of vertical.
START_TEST(test_cgspeed_first_frame_is_a_tpose) {
  for (const char* name : {"01_01.bvh", "01_03.bvh", "12_03.bvh", "13_29.bvh", "13_32.bvh", "13_39.bvh", "13_40.bvh",
                           "13_41.bvh", "13_42.bvh"}) {
    const Bvh bvh = readBvh(clip(name));
    const BvhTransforms t = bvhForwardKinematics(bvh, 0);
    const auto dir = [&](const char* a, const char* b) {
      return glm::normalize(t.positions[bvh.findJoint(b)] - t.positions[bvh.findJoint(a)]);
    };
    for (const auto& [arm, fore, hand, side] : {std::tuple{"LeftArm", "LeftForeArm", "LeftHand", 1.0},
                                                std::tuple{"RightArm", "RightForeArm", "RightHand", -1.0}}) {
      const glm::dvec3 upper = dir(arm, fore), lower = dir(fore, hand);
      ck_assert_msg(std::fabs(upper.y) < std::sin(glm::radians(10.0)) && side * upper.x > 0.98, "%s %s (%f %f %f)",
                    name, arm, upper.x, upper.y, upper.z);
      ck_assert(glm::dot(upper, lower) > std::cos(glm::radians(1.0)));
    }
    for (const char* leg : {"LeftUpLeg", "RightUpLeg"}) {
      const std::string foot = std::string(leg[0] == 'L' ? "Left" : "Right") + "Foot";
      ck_assert(dir(leg, foot.c_str()).y < -std::cos(glm::radians(5.0)));
    }
  }
}
END_TEST

START_TEST(test_units) {
  ck_assert(detectLengthUnit(1.7) == LengthUnit::kMetre);
  ck_assert(detectLengthUnit(26.0) == LengthUnit::kCmuAsf);
  ck_assert(detectLengthUnit(66.0) == LengthUnit::kInch);
  ck_assert(detectLengthUnit(170.0) == LengthUnit::kCentimetre);
  ck_assert(detectLengthUnit(1700.0) == LengthUnit::kMillimetre);
  ck_assert(detectLengthUnit(41.0) == LengthUnit::kCmuAsf);
  ck_assert(detectLengthUnit(44.0) == LengthUnit::kInch);
  ck_assert(detectLengthUnit(99.0) == LengthUnit::kInch);
  ck_assert(detectLengthUnit(102.0) == LengthUnit::kCentimetre);
  ck_assert(std::fabs(millimetresPerUnit(LengthUnit::kCmuAsf) - 56.444) < 1e-3);

  const struct {
    const char* clip;
    LengthUnit unit;
  } expected[] = {{"01_01.bvh", LengthUnit::kCmuAsf},
                  {"131_01.bvh", LengthUnit::kCmuAsf},
                  {"10_01.bvh", LengthUnit::kInch},
                  {"02_02_daz.bvh", LengthUnit::kCentimetre},
                  {"cmuGolf.bvh", LengthUnit::kCentimetre}};
  for (const auto& e : expected) {
    const Bvh bvh = readBvh(clip(e.clip));
    ck_assert_msg(bvh.unit == e.unit, "%s: %s", e.clip, lengthUnitName(bvh.unit));
    // The person is 1.3–2.1 m across in that unit.
    const double mm = bvh.rest_extent * bvh.millimetresPerUnit();
    ck_assert_msg(mm > 1300 && mm < 2100, "%s spans %.0f mm", e.clip, mm);
  }
  // The same text in metres, and the override.
  std::string metres = kTiny;
  metres = replaceLine(metres, 8, "    OFFSET 0 1.2 0");
  metres = replaceLine(metres, 12, "      OFFSET 0 0.5 0");
  ck_assert(parseBvh(metres, "m.bvh").unit == LengthUnit::kMetre);
  BvhOptions options;
  options.unit = LengthUnit::kInch;
  ck_assert(parseBvh(metres, "m.bvh", options).unit == LengthUnit::kInch);
}
END_TEST

START_TEST(test_odd_but_valid_formatting) {
  // CRLF, tabs, lower-case keywords, braces against words, a name with a space, "Frames:2",
  // "Frame Time :", '+' signs, exponents, blank lines at the end, channel orders of all kinds and
  // a joint with 6 channels.
  const std::string text =
      "HIERARCHY\r\n"
      "root Hips{\r\n"
      "\tOFFSET\t0 0 0\r\n"
      "  channels 6 Xrotation Yposition Zrotation Xposition Yrotation Zposition\r\n"
      "\tJOINT  Left Leg  \r\n"
      "\t{  OFFSET 1 -2 0.5\r\n"
      "\t\tCHANNELS 3 Yrotation Xrotation Zrotation\r\n"
      "\t\tend site\r\n"
      "\t\t{ OFFSET 0 -1 0 }\r\n"
      "\t}\r\n"
      "\tJOINT Other\r\n"
      "\t{\r\n"
      "\t\tOFFSET 0 1 0\r\n"
      "\t\tCHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\r\n"
      "\t}\r\n"
      "}\r\n"
      "MOTION\r\n"
      "Frames:2\r\n"
      "Frame Time :\t0.5\r\n"
      "+1 2 3 4 5 6 7 8 9  0 1 0 0 0 0\r\n"
      "\t1e1 2E-1 3 4 5 6 7 8 9 0 1 0 .5 -.5 0 \r\n"
      "\r\n\r\n";
  const Bvh bvh = parseBvh(text, "odd.bvh");
  ck_assert_int_eq(bvh.joints.size(), 3);
  ck_assert_str_eq(bvh.joints[1].name.c_str(), "Left Leg");
  ck_assert_int_eq(bvh.num_channels, 15);
  ck_assert_int_eq(bvh.num_frames, 2);
  ck_assert(bvh.frame_time == 0.5);
  ck_assert(bvh.frame(1)[0] == 10.0f && std::fabs(bvh.frame(1)[1] - 0.2f) < 1e-7f);
  ck_assert(bvh.joints[1].has_end_site && bvh.joints[1].end_site.y == -1.0);
  // Root: the position channels set x, y, z wherever they are listed; rotations X, Z, Y in order.
  const BvhTransforms t = bvhForwardKinematics(bvh, 0);
  ck_assert(glm::length(t.positions[0] - glm::dvec3(4, 2, 6)) < 1e-6);
  const glm::dquat expected = glm::angleAxis(glm::radians(1.0), glm::dvec3(1, 0, 0)) *
                              glm::angleAxis(glm::radians(3.0), glm::dvec3(0, 0, 1)) *
                              glm::angleAxis(glm::radians(5.0), glm::dvec3(0, 1, 0));
  ck_assert(std::fabs(std::fabs(glm::dot(t.rotations[0], expected)) - 1.0) < 1e-9);
  // "Other" has 6 channels: its position channels (0 1 0) replace its OFFSET.
  ck_assert(glm::length(t.positions[2] - (t.positions[0] + t.rotations[0] * glm::dvec3(0, 1, 0))) < 1e-6);
}
END_TEST

START_TEST(test_one_extra_row_is_dropped_with_a_warning) {
  std::string text = std::string(kTiny) + "0 90 0 0 0 0 45 0 0\n";
  const Bvh bvh = parseBvh(text, "extra.bvh");
  ck_assert_int_eq(bvh.num_frames, 2);
  ck_assert_int_eq(bvh.values.size(), 2 * 9);
  ck_assert_int_eq(bvh.warnings.size(), 1);
  ck_assert(bvh.frame(1)[6] == 90.0f);
  // Two extra rows are an error, at the second one.
  expectMotionError([&] { parseBvh(text + "0 90 0 0 0 0 45 0 0\n", "extra.bvh"); }, "extra.bvh", 22,
                    "more data rows than 'Frames: 2'", "two extra rows");
  // The extra row is checked like any other.
  expectMotionError([&] { parseBvh(std::string(kTiny) + "0 90 0\n", "extra.bvh"); }, "extra.bvh", 21,
                    "frame 3 has 3 values", "short extra row");
}
END_TEST

START_TEST(test_tiny_fk) {
  const Bvh bvh = parseBvh(kTiny, "tiny.bvh");
  const BvhTransforms t = bvhForwardKinematics(bvh, 1);
  // Chest at (0, 100, 0); its End Site 5 further along the chest's y, turned 90° about z: −x.
  ck_assert(glm::length(t.positions[1] - glm::dvec3(0, 100, 0)) < 1e-9);
  ck_assert(glm::length(t.end_sites[1] - glm::dvec3(-5, 100, 0)) < 1e-9);
  const BvhTransforms rest = bvhRestTransforms(bvh);
  ck_assert(glm::length(rest.end_sites[1] - glm::dvec3(0, 15, 0)) < 1e-9);
  ck_assert(bvh.rest_extent == 15.0);
}
END_TEST

// Every malformed input gives MotionError at the right line, saying what is wrong.
START_TEST(test_malformed_input) {
  const std::string tiny = kTiny;
  const struct {
    const char* what;
    std::string text;
    int line;
    const char* words;
  } cases[] = {
      {"empty file", "", 1, "expected HIERARCHY"},
      {"not a BVH", "hello world\n", 1, "expected HIERARCHY"},
      {"binary",
       std::string("\x7f"
                   "ELF\x02\x01",
                   6),
       1, "expected HIERARCHY"},
      {"no ROOT", "HIERARCHY\nJOINT x\n", 2, "expected ROOT"},
      {"no name", "HIERARCHY\nROOT\n{\n", 2, "without a name"},
      {"no brace", "HIERARCHY\nROOT Hips\nOFFSET 0 0 0\n", 3, "expected '{'"},
      {"bad keyword", replaceLine(tiny, 8, "    OFSET 0 10 0"), 8, "unexpected 'OFSET'"},
      {"offset not a number", replaceLine(tiny, 8, "    OFFSET 0 ten 0"), 8, "'ten' is not a finite number"},
      {"offset nan", replaceLine(tiny, 8, "    OFFSET 0 nan 0"), 8, "'nan' is not a finite number"},
      {"offset short", replaceLine(tiny, 8, "    OFFSET 0 10"), 9, "'CHANNELS' is not a finite number"},
      {"two offsets", replaceLine(tiny, 9, "    OFFSET 0 1 0"), 9, "a second OFFSET"},
      {"channel count too big", replaceLine(tiny, 9, "    CHANNELS 7 Zrotation Xrotation Yrotation"), 9,
       "count from 0 to 6"},
      {"channel count not a number", replaceLine(tiny, 9, "    CHANNELS three Zrotation"), 9, "count from 0 to 6"},
      {"channel count too big for the names", replaceLine(tiny, 9, "    CHANNELS 4 Zrotation Xrotation Yrotation"), 10,
       "lists 3 channel names, then 'End'"},
      {"channel count too small", replaceLine(tiny, 9, "    CHANNELS 2 Zrotation Xrotation Yrotation"), 9,
       "the count is too small"},
      {"unknown channel", replaceLine(tiny, 9, "    CHANNELS 3 Zrotation Wrotation Yrotation"), 9, "then 'Wrotation'"},
      {"channel twice", replaceLine(tiny, 9, "    CHANNELS 3 Zrotation Zrotation Yrotation"), 9, "listed twice"},
      {"channels in an end site", replaceLine(tiny, 12, "      CHANNELS 3 Zrotation Xrotation Yrotation"), 12,
       "End Site has no CHANNELS"},
      {"joint in an end site", replaceLine(tiny, 12, "      JOINT x"), 12, "a JOINT inside the End Site"},
      {"End without Site", replaceLine(tiny, 10, "    End Sight"), 10, "expected 'End Site'"},
      {"no offset", replaceLine(tiny, 12, ""), 13, "has no OFFSET"},
      {"missing brace", replaceLine(tiny, 14, ""), 16, "MOTION inside joint 'Hips'"},
      {"duplicate name", replaceLine(tiny, 6, "  JOINT Hips"), 6,
       "a second joint called 'Hips' (the first is on line 2)"},
      {"second root", replaceLine(tiny, 16, "ROOT Other"), 16, "a second ROOT"},
      {"no MOTION", replaceLine(tiny, 16, "MOTON"), 16, "expected MOTION"},
      {"frames not a number", replaceLine(tiny, 17, "Frames: two"), 17, "whole number"},
      {"frames negative", replaceLine(tiny, 17, "Frames: -2"), 17, "whole number"},
      {"frames zero", replaceLine(tiny, 17, "Frames: 0"), 17, "without frames"},
      {"frames absurd", replaceLine(tiny, 17, "Frames: 99999999999"), 17, "more than the 10000000 frames"},
      {"frames absurd beyond 64 bits", replaceLine(tiny, 17, "Frames: 999999999999999999999999"), 17, "more than"},
      {"frames lies", replaceLine(tiny, 17, "Frames: 9000000"), 21, "ends after 2 of the 9000000 frames"},
      {"no frame time", replaceLine(tiny, 18, "Time: 0.1"), 18, "expected 'Frame Time:'"},
      {"frame time zero", replaceLine(tiny, 18, "Frame Time: 0"), 18, "Frame Time needs"},
      {"frame time inf", replaceLine(tiny, 18, "Frame Time: inf"), 18, "Frame Time needs"},
      {"row too short", replaceLine(tiny, 19, "0 90 0 0 0 0 0 0"), 19, "frame 1 has 8 values"},
      {"row too long", replaceLine(tiny, 20, "0 90 0 0 0 0 90 0 0 1"), 20, "frame 2 has more than the 9 values"},
      {"row not numeric", replaceLine(tiny, 20, "0 90 0 0 0 0 ninety 0 0"), 20,
       "'ninety' is not a finite number (frame 2, value 7)"},
      {"row with a comma", replaceLine(tiny, 19, "0 90 0 0 0 0 0,5 0 0"), 19, "'0,5' is not a finite number"},
      {"row nan", replaceLine(tiny, 19, "0 90 0 0 0 nan 0 0 0"), 19, "'nan' is not a finite number"},
      {"row inf", replaceLine(tiny, 20, "0 -inf 0 0 0 0 0 0 0"), 20, "'-inf' is not a finite number"},
      {"row overflow", replaceLine(tiny, 20, "0 1e999 0 0 0 0 0 0 0"), 20, "'1e999' is not a finite number"},
      {"row beyond float", replaceLine(tiny, 20, "0 1e200 0 0 0 0 0 0 0"), 20,
       "'1e200' is out of range (frame 2, value 2)"},
      {"truncated data", tiny.substr(0, tiny.size() - 20), 20, "the file ends after 1 of the 2 frames"},
      {"truncated mid-row", tiny.substr(0, tiny.size() - 10), 20, "frame 2 has 5 values"},
      {"truncated hierarchy", tiny.substr(0, tiny.find("      OFFSET 0 5")), 12,
       "the file ends inside the End Site of 'Chest' (opened on line 10)"},
      {"truncated after MOTION", tiny.substr(0, tiny.find("Frames")), 17, "expected 'Frames:'"},
  };
  for (const auto& c : cases)
    expectMotionError([&] { parseBvh(c.text, "bad.bvh"); }, "bad.bvh", c.line, c.words, c.what);

  // Old Mac line ends (CR alone) count as lines too.
  std::string cr = replaceLine(tiny, 20, "0 90 0 0 0 0 x 0 0");
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  expectMotionError([&] { parseBvh(cr, "cr.bvh"); }, "cr.bvh", 20, "'x' is not a finite number", "CR line ends");

  // A file that does not exist.
  expectMotionError([] { readBvh("/nonexistent/walk.bvh"); }, "/nonexistent/walk.bvh", 0, "cannot open",
                    "missing file");
}
END_TEST

// Nesting deeper than kMaxBvhDepth fails at the joint that goes too deep, without recursion.
START_TEST(test_deep_nesting_and_many_joints) {
  std::ostringstream deep;
  deep << "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n";  // lines 1–4
  const int levels = 100000;
  for (int i = 1; i < levels; ++i) deep << "JOINT j" << i << "\n{\nOFFSET 0 1 0\n";
  // The joint at depth kMaxBvhDepth + 1 is j128, declared on line 5 + 3 · 127.
  expectMotionError([&] { parseBvh(deep.str(), "deep.bvh"); }, "deep.bvh", 5 + 3 * (kMaxBvhDepth - 1),
                    "nested deeper than 128", "deep nesting");

  std::ostringstream wide;
  wide << "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n";
  for (int i = 1; i < kMaxBvhJoints + 10; ++i) wide << "JOINT j" << i << "\n{\nOFFSET 0 1 0\n}\n";
  expectMotionError([&] { parseBvh(wide.str(), "wide.bvh"); }, "wide.bvh", 5 + 4 * (kMaxBvhJoints - 1),
                    "more than 4096 joints", "too many joints");
}
END_TEST

static Suite* bvh_suite(void) {
  Suite* s = suite_create("bvh");
  TCase* read = tcase_create("read");
  tcase_add_test(read, test_cmu_clip_structure);
  tcase_add_test(read, test_odd_but_valid_formatting);
  tcase_add_test(read, test_one_extra_row_is_dropped_with_a_warning);
  tcase_add_test(read, test_units);
  suite_add_tcase(s, read);
  TCase* fk = tcase_create("kinematics");
  tcase_add_test(fk, test_tiny_fk);
  tcase_add_test(fk, test_fk_keeps_bone_lengths_in_every_frame);
  tcase_add_test(fk, test_fk_equals_matrix_products);
  tcase_add_test(fk, test_cgspeed_first_frame_is_a_tpose);
  suite_add_tcase(s, fk);
  TCase* bad = tcase_create("errors");
  tcase_add_test(bad, test_malformed_input);
  tcase_add_test(bad, test_deep_nesting_and_many_joints);
  suite_add_tcase(s, bad);
  return s;
}

MOCAP_CHECK_MAIN(bvh_suite)

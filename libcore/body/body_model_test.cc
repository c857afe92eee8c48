#include "body/body_model.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "check_main.h"
#include "util/data_path.h"

using namespace mocap;

namespace {

// Built once in the parent process (an unchecked fixture), then shared by the forked tests.
std::unique_ptr<BodyModelLoader> loader;
std::vector<BodyModel> bodies;
std::string load_error;

void loadAll() {
  try {
    loader = std::make_unique<BodyModelLoader>();
    for (const std::string& name : loader->names()) bodies.push_back(loader->load(name));
  } catch (const std::exception& e) {
    load_error = e.what();  // reported by the tests, which cannot run without the bodies
  }
}

void checkLoaded() { ck_assert_msg(loader && load_error.empty(), "loading failed: %s", load_error.c_str()); }

const BodyModel& body(const std::string& name) {
  for (const BodyModel& b : bodies)
    if (b.size.name == name) return b;
  ck_abort_msg("no body %s", name.c_str());
  return bodies.front();
}

glm::vec3 joint(const BodyModel& b, Joint j) { return b.skeleton.joints[index(j)]; }

float top(const BodyModel& b) {
  float y = -1e9f;
  for (const glm::vec3& v : b.vertices) y = std::max(y, v.y);
  return y;
}

template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const BodyDataError& e) {
    return e.what();
  }
  return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// A copy of models/body in a temporary directory, to break; removed when the test ends.
struct BodyDirCopy {
  std::string dir;
  BodyDirCopy() {
    dir = (std::filesystem::temp_directory_path() / "body_model_test_XXXXXX").string();
    if (!mkdtemp(dir.data())) ck_abort_msg("mkdtemp failed");
    std::filesystem::copy(dataPath("body"), dir, std::filesystem::copy_options::recursive);
  }
  ~BodyDirCopy() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string path(const std::string& relative) const { return dir + "/" + relative; }
};

}  // namespace

START_TEST(test_all_sizes_load) {
  ck_assert_int_eq(bodies.size(), 30);
  std::map<std::string, int> groups;
  for (const BodyModel& b : bodies) {
    ++groups[b.size.group];
    ck_assert_int_eq(b.vertices.size(), 741);
    ck_assert_int_eq(b.triangles.size(), 1460);
    ck_assert_int_eq(b.triangle_parts.size(), b.triangles.size());
    ck_assert_int_eq(b.skin_joints.size(), b.vertices.size());
    ck_assert_int_eq(b.skin_weights.size(), b.vertices.size());
    for (const auto& t : b.triangles)
      for (std::uint32_t v : t) ck_assert_uint_lt(v, b.vertices.size());
  }
  ck_assert_int_eq(groups["men"], 10);
  ck_assert_int_eq(groups["women"], 14);
  ck_assert_int_eq(groups["children"], 6);
  ck_assert(loader->size(kDefaultBodyName).group == "men");
  ck_assert(bodySizeNames() == loader->names());
}
END_TEST

START_TEST(test_heights_match_the_table) {
  for (const BodyModel& b : bodies) {
    const float table_mm = static_cast<float>(b.size.height_cm * 10.0);
    // MakeHuman's own measure of the shaped base mesh reproduces the fitted table to 0.1 %, the
    // rendered proxy to 0.5 %.
    ck_assert_msg(std::abs(b.measured_height_mm - table_mm) < 0.001f * table_mm, "%s: %.1f vs %.1f mm",
                  b.size.name.c_str(), b.measured_height_mm, table_mm);
    ck_assert_msg(std::abs(top(b) - table_mm) < 0.005f * table_mm, "%s: mesh %.1f vs %.1f mm", b.size.name.c_str(),
                  top(b), table_mm);
    float ground = 1e9f;
    for (const glm::vec3& v : b.vertices) ground = std::min(ground, v.y);
    ck_assert_float_eq_tol(ground, 0.0f, 1e-3f);
  }
  // Heights differ as the table says: any two sizes 5 cm apart there are in that order here.
  for (const BodyModel& a : bodies)
    for (const BodyModel& b : bodies)
      if (a.size.height_cm + 5.0 <= b.size.height_cm) ck_assert(top(a) < top(b) - 40.0f);
}
END_TEST

START_TEST(test_volumes_follow_girths) {
  for (const BodyModel& b : bodies)
    ck_assert_msg(std::abs(b.body_volume_litres - b.size.weight_kg) < 0.01 * b.size.weight_kg + 0.05,
                  "%s: table says %.1f kg, the mesh holds %.2f L", b.size.name.c_str(), b.size.weight_kg,
                  b.body_volume_litres);
  // Same height, larger girths: more volume.
  ck_assert(body("A5").body_volume_litres < body("B5").body_volume_litres);
  ck_assert(body("5AR").body_volume_litres < body("9AR").body_volume_litres);
  ck_assert(body("9AR").body_volume_litres < body("15AR").body_volume_litres);
  ck_assert(body("girl100").body_volume_litres < body("boy110").body_volume_litres);
}
END_TEST

START_TEST(test_joints_are_anatomical) {
  for (const BodyModel& b : bodies) {
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (const glm::vec3& v : b.vertices) lo = glm::min(lo, v), hi = glm::max(hi, v);
    for (const glm::vec3& j : b.skeleton.joints)
      ck_assert_msg(glm::all(glm::greaterThan(j, lo)) && glm::all(glm::lessThan(j, hi)), "%s", b.size.name.c_str());
    ck_assert_float_eq_tol(joint(b, Joint::HIPS).x, 0.0f, 1e-3f);
    ck_assert_float_eq_tol(joint(b, Joint::HIPS).z, 0.0f, 1e-3f);
    // Up the spine to the head.
    ck_assert(joint(b, Joint::HEAD).y > joint(b, Joint::NECK1).y);
    ck_assert(joint(b, Joint::NECK1).y > joint(b, Joint::NECK).y);
    ck_assert(joint(b, Joint::NECK).y > joint(b, Joint::SPINE1).y);
    ck_assert(joint(b, Joint::SPINE1).y > joint(b, Joint::SPINE).y);
    ck_assert(joint(b, Joint::SPINE).y > joint(b, Joint::LOWER_BACK).y);
    ck_assert(joint(b, Joint::LOWER_BACK).y > joint(b, Joint::HIPS).y);
    // Down the legs; the toes in front of the ankle (the body faces +z).
    ck_assert(std::abs(joint(b, Joint::HIPS).y - joint(b, Joint::LEFT_UP_LEG).y) < 50.0f);
    ck_assert(joint(b, Joint::LEFT_UP_LEG).y > joint(b, Joint::LEFT_LEG).y);
    ck_assert(joint(b, Joint::LEFT_LEG).y > joint(b, Joint::LEFT_FOOT).y);
    ck_assert(joint(b, Joint::LEFT_TOE_BASE).z > joint(b, Joint::LEFT_FOOT).z + 50.0f);
    // Out along the arms, which hang down and out in the A-pose.
    ck_assert(joint(b, Joint::LEFT_SHOULDER).x < joint(b, Joint::LEFT_ARM).x);
    ck_assert(joint(b, Joint::LEFT_ARM).x < joint(b, Joint::LEFT_FORE_ARM).x);
    ck_assert(joint(b, Joint::LEFT_FORE_ARM).x < joint(b, Joint::LEFT_HAND).x);
    ck_assert(joint(b, Joint::LEFT_ARM).y > joint(b, Joint::LEFT_HAND).y);
    // The body's left is +x, mirrored on the right.
    for (int j = 0; j < kNumJoints; ++j) {
      const std::string_view name = kJointNames[j];
      if (name.substr(0, 4) != "Left") continue;
      const auto right = jointFromName("Right" + std::string(name.substr(4)));
      ck_assert(right.has_value());
      const glm::vec3 l = b.skeleton.joints[j], r = b.skeleton.joints[index(*right)];
      ck_assert_msg(l.x > 5.0f, "%s %s", b.size.name.c_str(), std::string(name).c_str());
      ck_assert(glm::length(l - glm::vec3(-r.x, r.y, r.z)) < 2.0f);
    }
  }
}
END_TEST

START_TEST(test_skin_weights) {
  const BodyModel& b = body(kDefaultBodyName);
  for (size_t i = 0; i < b.vertices.size(); ++i) {
    const glm::vec4 w = b.skin_weights[i];
    ck_assert_float_eq_tol(w[0] + w[1] + w[2] + w[3], 1.0f, 1e-5f);
    for (int k = 0; k < 4; ++k) {
      ck_assert(w[k] >= 0.0f);
      ck_assert_int_lt(b.skin_joints[i][k], kNumJoints);
      if (k > 0) ck_assert(w[k] <= w[k - 1]);
      if (w[k] == 0.0f) ck_assert_int_eq(b.skin_joints[i][k], 0);
    }
  }
  // Shared by all sizes: the skinning does not depend on the shape.
  for (const BodyModel& other : bodies) ck_assert(other.skin_joints == b.skin_joints);
}
END_TEST

START_TEST(test_every_part_has_triangles) {
  const BodyModel& b = body(kDefaultBodyName);
  std::array<int, kNumBodyParts> count{};
  std::array<glm::vec3, kNumBodyParts> centre{};
  for (size_t t = 0; t < b.triangles.size(); ++t) {
    const int p = index(b.triangle_parts[t]);
    ++count[p];
    for (std::uint32_t v : b.triangles[t]) centre[p] += b.vertices[v] / 3.0f;
  }
  for (int p = 0; p < kNumBodyParts; ++p) {
    ck_assert_msg(count[p] >= 10, "%s has %d triangles", std::string(kBodyPartNames[p]).c_str(), count[p]);
    centre[p] /= static_cast<float>(count[p]);
  }
  // Each part's triangles are where that part is.
  auto at = [&](BodyPart p) { return centre[index(p)]; };
  ck_assert(at(BodyPart::HEAD).y > joint(b, Joint::NECK).y);
  ck_assert(at(BodyPart::LEFT_HAND).x > joint(b, Joint::LEFT_HAND).x - 20.0f);
  ck_assert(at(BodyPart::RIGHT_HAND).x < 0.0f);
  ck_assert(at(BodyPart::LEFT_FOOT).y < joint(b, Joint::LEFT_FOOT).y + 30.0f);
  ck_assert(at(BodyPart::LEFT_SHIN).y < joint(b, Joint::LEFT_LEG).y);
  ck_assert(at(BodyPart::LEFT_THIGH).y > joint(b, Joint::LEFT_LEG).y);
  ck_assert(at(BodyPart::LEFT_UPPER_ARM).x < at(BodyPart::LEFT_LOWER_ARM).x);
}
END_TEST

START_TEST(test_skinning_follows_forward_kinematics) {
  const BodyModel& b = body(kDefaultBodyName);
  PosedBody posed;
  poseBody(b, Pose::rest(b.skeleton), posed);
  for (size_t i = 0; i < b.vertices.size(); ++i) ck_assert(glm::length(posed.vertices[i] - b.vertices[i]) < 1e-2f);

  // Raise the left arm: turn the upper arm 70° about +z, which swings the hanging arm up and out.
  Pose pose = Pose::rest(b.skeleton);
  pose.rotations[index(Joint::LEFT_ARM)] = glm::angleAxis(glm::radians(70.0f), glm::vec3(0, 0, 1));
  poseBody(b, pose, posed);
  const auto matrices = skinningMatrices(b.skeleton, posed.joints);
  ck_assert(posed.joints.positions[index(Joint::LEFT_HAND)].y > joint(b, Joint::LEFT_HAND).y + 300.0f);

  // The forearm and everything below it (hand, fingers) turn as one rigid piece with the upper
  // arm's rotation: a vertex weighted to those joints only moves by the forearm's matrix.
  auto belowElbow = [](int j) {
    for (; j >= 0; j = kJointParents[j])
      if (j == index(Joint::LEFT_FORE_ARM)) return true;
    return false;
  };
  int forearm = 0, rigid_count = 0, leg = 0;
  for (size_t i = 0; i < b.vertices.size(); ++i) {
    const auto& joints = b.skin_joints[i];
    const glm::vec4 w = b.skin_weights[i];
    bool rigid = true;
    for (int k = 0; k < 4; ++k) rigid = rigid && (w[k] == 0.0f || belowElbow(joints[k]));
    if (rigid) {
      const glm::vec3 expected(matrices[index(Joint::LEFT_FORE_ARM)] * glm::vec4(b.vertices[i], 1.0f));
      ck_assert(glm::length(posed.vertices[i] - expected) < 1e-2f);
      ck_assert(glm::length(posed.vertices[i] - b.vertices[i]) > 150.0f);
      ++rigid_count;
    }
    if (kJointParts[joints[0]] == BodyPart::LEFT_LOWER_ARM) {
      ck_assert(glm::length(posed.vertices[i] - b.vertices[i]) > 150.0f);
      ++forearm;
    }
    const BodyPart part = kJointParts[joints[0]];
    if (part == BodyPart::LEFT_THIGH || part == BodyPart::LEFT_SHIN || part == BodyPart::LEFT_FOOT ||
        part == BodyPart::RIGHT_THIGH || part == BodyPart::RIGHT_SHIN || part == BodyPart::RIGHT_FOOT) {
      ck_assert(glm::length(posed.vertices[i] - b.vertices[i]) < 1e-2f);
      ++leg;
    }
  }
  ck_assert_int_ge(forearm, 6);  // proxy741 has 8
  ck_assert_int_gt(rigid_count, 20);
  ck_assert_int_gt(leg, 100);

  // The hand follows its joint: the hand's vertices keep their distance to the wrist.
  for (size_t i = 0; i < b.vertices.size(); ++i)
    if (b.skin_joints[i][0] == index(Joint::LEFT_HAND) && b.skin_weights[i][0] > 0.999f)
      ck_assert_float_eq_tol(glm::distance(posed.vertices[i], posed.joints.positions[index(Joint::LEFT_HAND)]),
                             glm::distance(b.vertices[i], joint(b, Joint::LEFT_HAND)), 0.05f);
}
END_TEST

START_TEST(test_normals_point_outwards) {
  const BodyModel& b = body(kDefaultBodyName);
  PosedBody posed;
  poseBody(b, Pose::rest(b.skeleton), posed);
  ck_assert_int_eq(posed.normals.size(), b.vertices.size());
  for (const glm::vec3& n : posed.normals) ck_assert_float_eq_tol(glm::length(n), 1.0f, 1e-4f);
  auto extreme = [&](int axis, float sign) {
    size_t best = 0;
    for (size_t i = 0; i < b.vertices.size(); ++i)
      if (sign * b.vertices[i][axis] > sign * b.vertices[best][axis]) best = i;
    return posed.normals[best];
  };
  ck_assert(extreme(1, 1.0f).y > 0.5f);   // top of the head
  ck_assert(extreme(0, 1.0f).x > 0.3f);   // left hand
  ck_assert(extreme(0, -1.0f).x < -0.3f); // right hand
  ck_assert(extreme(2, 1.0f).z > 0.3f);   // front (toes)
  ck_assert(extreme(2, -1.0f).z < -0.3f); // back
  ck_assert(meshVolume(b.vertices, b.triangles) > 0.0);
}
END_TEST

START_TEST(test_unknown_size_lists_valid_names) {
  const std::string error = errorOf([] { loader->load("XXL"); });
  ck_assert_msg(contains(error, "'XXL'") && contains(error, "A5") && contains(error, "9AR") &&
                    contains(error, "girl140"),
                "%s", error.c_str());
  BodySize bad = loader->size("A5");
  bad.shape.height = 2.0;
  ck_assert(contains(errorOf([&] { loader->build(bad); }), "out of range"));
}
END_TEST

START_TEST(test_broken_data_is_reported) {
  {
    // A target cut short: its size no longer matches the catalog.
    BodyDirCopy copy;
    const std::string target = copy.path("makehuman/targets/macrodetails/asian-male-young.target");
    std::filesystem::resize_file(target, 1000);
    const std::string error = errorOf([&] { BodyModelLoader broken(copy.dir); });
    ck_assert_msg(contains(error, target) && contains(error, "truncated"), "%s", error.c_str());
  }
  {
    // A bad line in the base mesh: file and line.
    BodyDirCopy copy;
    const std::string base = copy.path("makehuman/base.obj");
    std::ofstream(base, std::ios::app) << "f 1 2\n";
    int lines = 0;
    std::ifstream in(base);
    for (std::string line; std::getline(in, line);) ++lines;
    const std::string error = errorOf([&] { BodyModelLoader broken(copy.dir); });
    ck_assert_msg(contains(error, base + ":" + std::to_string(lines) + ":"), "%s", error.c_str());
  }
  {
    BodyDirCopy copy;
    std::filesystem::remove(copy.path("makehuman/proxy/proxy741.obj"));
    const std::string error = errorOf([&] { BodyModelLoader broken(copy.dir); });
    ck_assert_msg(contains(error, "proxy741.obj") && contains(error, "cannot open"), "%s", error.c_str());
  }
  {
    // A target corrupted in place (same size): reported with its line when a body reads it.
    BodyDirCopy copy;
    const std::string target = copy.path("makehuman/targets/macrodetails/asian-male-young.target");
    std::fstream file(target, std::ios::in | std::ios::out);
    std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    const size_t line20 = [&] {
      size_t pos = 0;
      for (int i = 0; i < 19; ++i) pos = text.find('\n', pos) + 1;
      return pos;
    }();
    file.seekp(static_cast<std::streamoff>(line20));
    file << "x";
    file.close();
    const BodyModelLoader broken(copy.dir);
    const std::string error = errorOf([&] { broken.load("A5"); });
    ck_assert_msg(contains(error, target + ":20:"), "%s", error.c_str());
  }
}
END_TEST

static Suite* body_model_suite(void) {
  Suite* s = suite_create("body_model");
  TCase* tc = tcase_create("bodies");
  tcase_add_unchecked_fixture(tc, loadAll, nullptr);
  tcase_add_checked_fixture(tc, checkLoaded, nullptr);
  tcase_add_test(tc, test_all_sizes_load);
  tcase_add_test(tc, test_heights_match_the_table);
  tcase_add_test(tc, test_volumes_follow_girths);
  tcase_add_test(tc, test_joints_are_anatomical);
  tcase_add_test(tc, test_skin_weights);
  tcase_add_test(tc, test_every_part_has_triangles);
  tcase_add_test(tc, test_skinning_follows_forward_kinematics);
  tcase_add_test(tc, test_normals_point_outwards);
  tcase_add_test(tc, test_unknown_size_lists_valid_names);
  tcase_add_test(tc, test_broken_data_is_reported);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(body_model_suite)

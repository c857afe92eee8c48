#include "body/makehuman_io.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "body/body_shape.h"
#include "check_main.h"

using namespace mocap;

namespace {

/// Temporary directories, removed when the (forked) test process ends.
struct TempDirs {
  std::vector<std::string> dirs;
  ~TempDirs() {
    std::error_code ec;
    for (const std::string& d : dirs) std::filesystem::remove_all(d, ec);
  }
} temp_dirs;

/// Writes `text` to a fresh file in a temporary directory and returns its path.
std::string writeTemp(const std::string& name, const std::string& text) {
  std::string dir = (std::filesystem::temp_directory_path() / "makehuman_io_test_XXXXXX").string();
  if (!mkdtemp(dir.data())) return {};
  temp_dirs.dirs.push_back(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// The message of the BodyDataError that `read` throws, or "" if it throws none.
template <typename F>
std::string errorOf(F read) {
  try {
    read();
  } catch (const BodyDataError& e) {
    return e.what();
  }
  return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

START_TEST(test_obj_reads_vertices_faces_groups) {
  const std::string path = writeTemp("quad.obj",
                                     "# a comment\n"
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\n"
                                     "g body\nf 1/1 2/1 3/1 4/1\n"
                                     "g helper\nf -4//1 -3//1 -2//1\n"
                                     "g body\nf 1 3 4\n");
  const ObjMesh mesh = readObj(path);
  ck_assert_int_eq(mesh.vertices.size(), 4);
  ck_assert_int_eq(mesh.faces.size(), 3);
  ck_assert_int_eq(mesh.faces[0].size(), 4);
  ck_assert_int_eq(mesh.faces[1][0], 0);  // -4 of 4 vertices is the first
  ck_assert_int_eq(mesh.group_names.size(), 2);
  ck_assert_int_eq(mesh.face_groups[0], 0);
  ck_assert_int_eq(mesh.face_groups[1], 1);
  ck_assert_int_eq(mesh.face_groups[2], 0);
  ck_assert(mesh.vertices[2] == glm::vec3(1, 1, 0));
}
END_TEST

START_TEST(test_obj_errors_name_file_and_line) {
  std::string path = writeTemp("short.obj", "v 0 0 0\nv 1 0 0\nv 1 1\n");
  std::string error = errorOf([&] { readObj(path); });
  ck_assert_msg(contains(error, path + ":3:") && contains(error, "fewer than 3 coordinates"), "%s", error.c_str());

  path = writeTemp("bad.obj", "v 0 0 0\nv 1 zero 0\n");
  error = errorOf([&] { readObj(path); });
  ck_assert_msg(contains(error, path + ":2:") && contains(error, "'zero'"), "%s", error.c_str());

  path = writeTemp("range.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n");
  error = errorOf([&] { readObj(path); });
  ck_assert_msg(contains(error, path + ":4:") && contains(error, "out of range"), "%s", error.c_str());

  // A file cut in the middle of a face line.
  path = writeTemp("cut.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2");
  error = errorOf([&] { readObj(path); });
  ck_assert_msg(contains(error, path + ":4:"), "%s", error.c_str());

  error = errorOf([] { readObj("/nonexistent/base.obj"); });
  ck_assert_msg(contains(error, "/nonexistent/base.obj") && contains(error, "cannot open"), "%s", error.c_str());
}
END_TEST

START_TEST(test_target_reads_and_rejects_truncation) {
  std::string path = writeTemp("t.target", "# basemesh hm08\n0 .01 -.286 -.048\n\n3 1e-3 +0.5 2\n");
  const auto offsets = readTarget(path, 4);
  ck_assert_int_eq(offsets.size(), 2);
  ck_assert_int_eq(offsets[1].vertex, 3);
  ck_assert_float_eq_tol(offsets[0].delta.y, -0.286f, 1e-6f);
  ck_assert_float_eq_tol(offsets[1].delta.y, 0.5f, 1e-6f);

  path = writeTemp("cut.target", "# header\n0 .01 -.286 -.048\n1 .006 -.2");
  std::string error = errorOf([&] { readTarget(path, 4); });
  ck_assert_msg(contains(error, path + ":3:") && contains(error, "found 3 fields"), "%s", error.c_str());

  path = writeTemp("range.target", "0 0 0 0\n9 0 0 0\n");
  error = errorOf([&] { readTarget(path, 4); });
  ck_assert_msg(contains(error, path + ":2:") && contains(error, "vertex 9 out of range"), "%s", error.c_str());

  path = writeTemp("nan.target", "0 0 0 0\n1 0 x 0\n");
  error = errorOf([&] { readTarget(path, 4); });
  ck_assert_msg(contains(error, path + ":2:") && contains(error, "'x'"), "%s", error.c_str());
}
END_TEST

START_TEST(test_proxy_reads_and_rejects) {
  const std::string good =
      "name p\nx_scale 0 1 2.0\ny_scale 0 2 1.0\nz_scale 1 2 4.0\nverts 0\n"
      " 0 1 2 0.5 0.25 0.25 0.1 0 -0.1\n 3\n";
  std::string path = writeTemp("p.proxy", good);
  const ProxyFit fit = readProxy(path, 4);
  ck_assert_int_eq(fit.vertices.size(), 2);
  ck_assert_int_eq(fit.vertices[1].refs[0], 3);
  ck_assert_float_eq(fit.vertices[1].weights[0], 1.0f);
  ck_assert_float_eq(fit.scale_distance.z, 4.0f);
  ck_assert_int_eq(fit.scale_refs[2][0], 1);

  path = writeTemp("bad.proxy", good + " 0 1 2 0.5 0.5\n");
  std::string error = errorOf([&] { readProxy(path, 4); });
  ck_assert_msg(contains(error, path + ":8:") && contains(error, "1 or 9 fields"), "%s", error.c_str());

  path = writeTemp("range.proxy", good);
  error = errorOf([&] { readProxy(path, 3); });
  ck_assert_msg(contains(error, path + ":7:") && contains(error, "out of range"), "%s", error.c_str());

  path = writeTemp("noscale.proxy", "verts 0\n 1\n");
  error = errorOf([&] { readProxy(path, 4); });
  ck_assert_msg(contains(error, "missing x_scale"), "%s", error.c_str());
}
END_TEST

START_TEST(test_json_files) {
  std::string path = writeTemp("r.mhskel",
                               "{\"bones\": {\"A\": {\"head\": \"a\", \"tail\": \"b\", \"parent\": null,"
                               " \"reference\": [\"root\"]},\n"
                               " \"B\": {\"head\": \"b\", \"tail\": \"c\", \"parent\": \"A\", \"reference\": null,"
                               " \"weights_reference\": [\"x\", \"y\"]}},\n"
                               " \"joints\": {\"a\": [0, 1], \"b\": [2], \"c\": [3]}}\n");
  const MhSkeleton rig = readSkeleton(path, 4);
  ck_assert_int_eq(rig.bones.size(), 2);
  ck_assert(rig.bone("B") && rig.bone("B")->parent == "A" && rig.bone("B")->weights_reference.size() == 2);
  ck_assert(rig.bone("A")->reference == std::vector<std::string>{"root"});
  ck_assert_int_eq(rig.joints.at("a").size(), 2);

  // A syntax error on line 3 is reported there.
  path = writeTemp("broken.mhskel", "{\n \"bones\": {\n \"A\": {\"head\" \"a\"}\n}}\n");
  std::string error = errorOf([&] { readSkeleton(path, 4); });
  ck_assert_msg(contains(error, path + ":3:") && contains(error, "invalid JSON"), "%s", error.c_str());

  path = writeTemp("orphan.mhskel", "{\"bones\": {\"B\": {\"head\": \"b\", \"tail\": \"c\", \"parent\": \"Z\"}}}");
  error = errorOf([&] { readSkeleton(path, 4); });
  ck_assert_msg(contains(error, "unknown parent 'Z'"), "%s", error.c_str());

  path = writeTemp("w.mhw", "{\"weights\": {\"root\": [[0, 0.5], [3, 1.0]], \"spine\": [[0, 0.5]]}}");
  const MhWeights w = readWeights(path, 4);
  ck_assert_int_eq(w.at("root").size(), 2);
  ck_assert_float_eq(w.at("spine")[0].second, 0.5f);
  error = errorOf([&] { readWeights(path, 3); });
  ck_assert_msg(contains(error, "vertex 3 out of range"), "%s", error.c_str());
}
END_TEST

START_TEST(test_size_table_errors) {
  const std::string header =
      "id\tname\tgroup\tage_years\theight_cm\tchest_cm\twaist_cm\thip_cm\tweight_kg\tmh_gender\tmh_age\t"
      "mh_weight\tmh_height\tmh_bust\tmh_waist\tmh_hips\n";
  const std::string row = "M05\tA5\tmen\t25\t170\t92\t80\t93.3\t61.2\t1\t0.5\t0.762\t0.55\t-0.255\t0\t0\n";
  std::string path = writeTemp("sizes.tsv", "# comment\n" + header + row);
  const auto sizes = readBodySizes(path);
  ck_assert_int_eq(sizes.size(), 1);
  ck_assert_str_eq(sizes[0].name.c_str(), "A5");
  ck_assert_float_eq_tol(sizes[0].shape.weight, 0.762, 1e-9);

  path = writeTemp("sizes.tsv", header + row + "M06\tA6\tmen\t25\t17x\t92\t80\t93\t61\t1\t0.5\t0.7\t0.5\t0\t0\t0\n");
  std::string error = errorOf([&] { readBodySizes(path); });
  ck_assert_msg(contains(error, path + ":3:") && contains(error, "height_cm"), "%s", error.c_str());

  path = writeTemp("sizes.tsv", header + row + row);
  error = errorOf([&] { readBodySizes(path); });
  ck_assert_msg(contains(error, path + ":3:") && contains(error, "duplicate name 'A5'"), "%s", error.c_str());

  path = writeTemp("sizes.tsv", header + "M05\tA5\tmen\t25\t170\t92\t80\t93.3\t61.2\t1\t0.5\n");
  error = errorOf([&] { readBodySizes(path); });
  ck_assert_msg(contains(error, path + ":2:") && contains(error, "tab-separated fields"), "%s", error.c_str());
}
END_TEST

static Suite* makehuman_io_suite(void) {
  Suite* s = suite_create("makehuman_io");
  TCase* tc = tcase_create("readers");
  tcase_add_test(tc, test_obj_reads_vertices_faces_groups);
  tcase_add_test(tc, test_obj_errors_name_file_and_line);
  tcase_add_test(tc, test_target_reads_and_rejects_truncation);
  tcase_add_test(tc, test_proxy_reads_and_rejects);
  tcase_add_test(tc, test_json_files);
  tcase_add_test(tc, test_size_table_errors);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(makehuman_io_suite)

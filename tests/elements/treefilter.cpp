/* treefilter and poseeval: the pose meta on every frame, the bus messages, the accuracy on a
 * clip the small test tree was built from, and every bad input as a clear error.
 *
 * The tree is a small one (4,000 poses of 13_29, jumping jacks), built by meson before the test
 * runs (MOCAP_TEST_TREE).
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/check/gstcheck.h>
#include <unistd.h>
#include <gst/app/gstappsink.h>
#include <glib/gstdio.h>

#include <cmath>
#include <string>
#include <vector>

#include "gst/mocap/mocapmeta.h"

namespace {

std::string
data_path (const char *relative)
{
  const gchar *dir = g_getenv ("MOCAP_DATA_DIR");
  fail_unless (dir != NULL, "MOCAP_DATA_DIR is not set");
  return std::string (dir) + "/" + relative;
}

std::string
tree_path ()
{
  const gchar *tree = g_getenv ("MOCAP_TEST_TREE");
  fail_unless (tree != NULL, "MOCAP_TEST_TREE is not set");
  return tree;
}

/* 13_29 from its second second, 3 s, after a second of empty street. */
std::string
source ()
{
  return "mocapsrc motion=\"" + data_path ("motions/cmu/13_29.bvh") +
      "\" lead-in=1 background=scene num-buffers=120 ! video/x-raw,width=320,height=240,"
      "framerate=30/1 ! bgsubtract learn-frames=25 ! silpyramid";
}

struct Run {
  std::vector<GstSample *> samples;
  std::vector<GstMessage *> messages;  /* element messages */
  GstMessage *error = NULL;
  ~Run () {
    for (GstSample *s : samples)
      gst_sample_unref (s);
    for (GstMessage *m : messages)
      gst_message_unref (m);
    if (error)
      gst_message_unref (error);
  }
  const GstStructure *message (const char *name) const {
    for (GstMessage *m : messages)
      if (gst_structure_has_name (gst_message_get_structure (m), name))
        return gst_message_get_structure (m);
    return NULL;
  }
  guint count (const char *name) const {
    guint n = 0;
    for (GstMessage *m : messages)
      n += gst_structure_has_name (gst_message_get_structure (m), name);
    return n;
  }
  std::string error_text () const {
    if (!error)
      return "";
    GError *e = NULL;
    gchar *debug = NULL;
    gst_message_parse_error (error, &e, &debug);
    std::string text = std::string (e->message) + " | " + (debug ? debug : "");
    g_error_free (e);
    g_free (debug);
    return text;
  }
};

/* Runs "<description> ! appsink name=sink" to EOS or error, keeping every sample and every
 * element message. */
void
run (const std::string & description, Run & out)
{
  const std::string desc = description + " ! appsink name=sink sync=false";
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (desc.c_str (), &error);
  fail_unless (pipeline != NULL, "%s: %s", desc.c_str (), error ? error->message : "");
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstBus *bus = gst_element_get_bus (pipeline);
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE) {
    while (GstSample *sample = gst_app_sink_pull_sample (GST_APP_SINK (sink)))
      out.samples.push_back (sample);
  }
  /* the stream has ended (or failed): the messages are all on the bus, EOS's after the rest */
  while (GstMessage *m = gst_bus_timed_pop_filtered (bus, 5 * GST_SECOND,
          (GstMessageType) (GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT | GST_MESSAGE_EOS))) {
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT) {
      out.messages.push_back (m);
      continue;
    }
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR && !out.error) {
      out.error = m;
      break;
    }
    gst_message_unref (m);
    break;
  }
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
}

/* The estimate (not mocapsrc's ground truth) of a buffer. */
const GstMocapPoseMeta *
estimate (GstSample * sample)
{
  return gst_buffer_get_mocap_pose_meta (gst_sample_get_buffer (sample), FALSE);
}

}  // namespace

/* Every frame carries the estimate; the person is found after the lead-in, then tracked, with
 * joints inside the frame and the meta's fields filled. */
GST_START_TEST (test_pose_meta_on_every_frame)
{
  Run r;
  run (source () + " ! treefilter tree=\"" + tree_path () + "\"", r);
  fail_unless (r.error == NULL, "%s", r.error_text ().c_str ());
  fail_unless_equals_int (r.samples.size (), 120);
  guint tracking = 0, lost_or_init = 0;
  for (size_t i = 0; i < r.samples.size (); i++) {
    const GstMocapPoseMeta *m = estimate (r.samples[i]);
    fail_unless (m != NULL, "frame %zu has no pose meta", i);
    fail_if (m->ground_truth);
    fail_unless_equals_string (m->body, "A5");
    if (i < 25) {
      /* the empty street: nobody to find */
      fail_if (m->state == GST_MOCAP_TRACKING_TRACKING, "frame %zu: tracking nobody", i);
      lost_or_init++;
      continue;
    }
    if (m->state != GST_MOCAP_TRACKING_TRACKING)
      continue;
    tracking++;
    fail_unless (m->confidence > 0.0f && m->confidence <= 1.0f);
    fail_unless_equals_int (m->frame_width, 320);
    for (int j = 0; j < GST_MOCAP_N_JOINTS; j++) {
      fail_unless (m->joints_2d[j][0] > 0 && m->joints_2d[j][0] < 320, "joint %d x %f", j,
          m->joints_2d[j][0]);
      fail_unless (m->joints_2d[j][1] > 0 && m->joints_2d[j][1] < 240, "joint %d y %f", j,
          m->joints_2d[j][1]);
    }
    /* the person is some 4 m in front of the camera */
    fail_unless (m->root_position[2] > 2500 && m->root_position[2] < 6000, "depth %f",
        m->root_position[2]);
  }
  fail_unless (lost_or_init == 25);
  fail_unless (tracking >= 85, "tracking in %u of 95 frames", tracking);
}
GST_END_TEST;

/* poseeval posts its verdict at EOS; on the tree's own motion it is accurate. */
GST_START_TEST (test_poseeval_measures_the_tracking)
{
  Run r;
  run (source () + " ! treefilter tree=\"" + tree_path () + "\" ! poseeval", r);
  fail_unless (r.error == NULL, "%s", r.error_text ().c_str ());
  const GstStructure *s = r.message ("poseeval");
  fail_unless (s != NULL, "no poseeval message");
  guint frames = 0;
  gdouble err2d = -1, mpjpe = -1, pck = -1;
  fail_unless (gst_structure_get_uint (s, "frames", &frames));
  fail_unless (gst_structure_get_double (s, "err2d-px", &err2d));
  fail_unless (gst_structure_get_double (s, "mpjpe-mm", &mpjpe));
  fail_unless (gst_structure_get_double (s, "pck", &pck));
  const gchar *verdict = gst_structure_get_string (s, "verdict");
  fail_unless (verdict != NULL);
  /* the lead-in's frames have nobody in them: not counted */
  fail_unless_equals_int (frames, 90);
  fail_unless (err2d > 0 && err2d < 6.0, "err2d %.2f px", err2d);
  fail_unless (mpjpe > 0 && mpjpe < 150.0, "mpjpe %.1f mm", mpjpe);
  fail_unless (pck > 0.8, "pck %.3f", pck);
  fail_if (g_str_equal (verdict, "fail"));
  /* each joint's errors: as many as the joints named, their means the clip's */
  const GValue *names = gst_structure_get_value (s, "joints");
  const GValue *joint2d = gst_structure_get_value (s, "joint-err2d-px");
  const GValue *joint3d = gst_structure_get_value (s, "joint-mpjpe-mm");
  fail_unless (names && joint2d && joint3d);
  const guint n = gst_value_array_get_size (names);
  fail_unless_equals_int (n, 21);
  fail_unless_equals_int (gst_value_array_get_size (joint2d), n);
  fail_unless_equals_int (gst_value_array_get_size (joint3d), n);
  double sum2d = 0, sum3d = 0, wrist3d = 0;
  for (guint j = 0; j < n; j++) {
    sum2d += g_value_get_double (gst_value_array_get_value (joint2d, j));
    const double e3 = g_value_get_double (gst_value_array_get_value (joint3d, j));
    sum3d += e3;
    if (g_str_equal (g_value_get_string (gst_value_array_get_value (names, j)), "LeftHand"))
      wrist3d = e3;
  }
  fail_unless (std::fabs (sum2d / n - err2d) < 1e-6, "joints' 2D mean %.4f, err2d %.4f", sum2d / n,
      err2d);
  fail_unless (std::fabs (sum3d / n - mpjpe) < 1e-6, "joints' 3D mean %.4f, mpjpe %.4f", sum3d / n,
      mpjpe);
  /* the root is aligned: its error is 0, a hand's is not */
  fail_unless (g_value_get_double (gst_value_array_get_value (joint3d, 0)) < 1e-9);
  fail_unless (wrist3d > 1.0, "LeftHand %.2f mm", wrist3d);
}
GST_END_TEST;

/* poseeval's mean 2D error of treefilter with `properties` on the test source. */
double
err2d_with (const std::string & properties)
{
  Run r;
  run (source () + " ! treefilter " + properties + " tree=\"" + tree_path () + "\" ! poseeval", r);
  fail_unless (r.error == NULL, "%s", r.error_text ().c_str ());
  const GstStructure *s = r.message ("poseeval");
  fail_unless (s != NULL, "no poseeval message");
  gdouble err2d = -1;
  fail_unless (gst_structure_get_double (s, "err2d-px", &err2d));
  return err2d;
}

/* fit-limbs: the same tracking, the joints closer to the truth; with fit-interval the full fit
 * only every few frames, the joints still closer than the tree's but not as every frame's. */
GST_START_TEST (test_fit_limbs_brings_the_joints_closer)
{
  const double tree = err2d_with ("fit-limbs=false");
  const double fitted = err2d_with ("fit-limbs=true");
  fail_unless (fitted < tree - 0.1, "fit-limbs: %.2f px, without %.2f px", fitted, tree);
  const double third = err2d_with ("fit-limbs=true fit-interval=3");
  fail_unless (third < tree - 0.05 && third != fitted,
      "fit-interval=3: %.3f px, every frame %.3f, without %.3f", third, fitted, tree);
}
GST_END_TEST;

/* post-messages: one "pose" element message a frame, with the state and the joints. */
GST_START_TEST (test_pose_messages)
{
  Run r;
  run (source () + " ! treefilter post-messages=true tree=\"" + tree_path () + "\"", r);
  fail_unless (r.error == NULL, "%s", r.error_text ().c_str ());
  fail_unless_equals_int (r.count ("pose"), 120);
  const GstStructure *last = NULL;
  for (GstMessage *m : r.messages)
    if (gst_structure_has_name (gst_message_get_structure (m), "pose"))
      last = gst_message_get_structure (m);
  /* the clip is tracked by its end: a pose in every array */
  fail_unless_equals_string (gst_structure_get_string (last, "state"), "tracking");
  gdouble confidence = -1;
  fail_unless (gst_structure_get_double (last, "confidence", &confidence));
  fail_unless (confidence >= 0 && confidence <= 1, "confidence %f", confidence);
  guint node = 0;
  fail_unless (gst_structure_get_uint (last, "node", &node) && node != GST_MOCAP_NO_NODE);
  fail_unless_equals_string (gst_structure_get_string (last, "body"), "A5");
  guint64 timestamp = 0;
  fail_unless (gst_structure_get_uint64 (last, "timestamp", &timestamp));
  fail_unless_equals_uint64 (timestamp, gst_util_uint64_scale (119, GST_SECOND, 30));
  const struct { const char *name; guint size; } arrays[] = {
    {"root", 3}, {"joints-3d", 81}, {"joints-2d", 54}, {"rotations", 108}
  };
  for (const auto & a : arrays) {
    const GValue *v = gst_structure_get_value (last, a.name);
    fail_unless (v && GST_VALUE_HOLDS_ARRAY (v), "%s", a.name);
    fail_unless_equals_int (gst_value_array_get_size (v), a.size);
  }
  fail_unless (GST_VALUE_HOLDS_ARRAY (gst_structure_get_value (last, "occluded")));
}
GST_END_TEST;

/* body=auto: two trees of the same motion and size, for A5 and for the child boy130, where
 * mocap-tree build puts them ($MOCAP_TREE_DIR); the body mocapsrc renders is chosen, said in a
 * "body" message, and named in the pose meta from then on. */
static std::string
auto_tree_dir ()
{
  const gchar *boy = g_getenv ("MOCAP_TEST_TREE_BOY130");
  fail_unless (boy != NULL, "MOCAP_TEST_TREE_BOY130 is not set");
  gchar *dir = g_dir_make_tmp ("treefilter-auto-XXXXXX", NULL);
  fail_unless (dir != NULL);
  const std::string d = dir;
  g_free (dir);
  fail_unless (symlink (tree_path ().c_str (), (d + "/A5.mtree").c_str ()) == 0);
  fail_unless (symlink (boy, (d + "/boy130.mtree").c_str ()) == 0);
  return d;
}

static void
remove_auto_tree_dir (const std::string & d)
{
  g_unlink ((d + "/A5.mtree").c_str ());
  g_unlink ((d + "/boy130.mtree").c_str ());
  g_rmdir (d.c_str ());
}

GST_START_TEST (test_body_auto_chooses_the_body)
{
  const std::string dir = auto_tree_dir ();
  g_setenv ("MOCAP_TREE_DIR", dir.c_str (), TRUE);
  for (const char *body : {"boy130", "A5"}) {
    Run r;
    run ("mocapsrc body=" + std::string (body) + " motion=\"" +
        data_path ("motions/cmu/13_29.bvh") + "\" lead-in=1 background=scene num-buffers=90 ! "
        "video/x-raw,width=320,height=240,framerate=30/1 ! bgsubtract learn-frames=25 ! "
        "silpyramid ! treefilter body=auto", r);
    fail_unless (r.error == NULL, "%s", r.error_text ().c_str ());
    fail_unless_equals_int (r.count ("body"), 1);
    const GstStructure *m = r.message ("body");
    fail_unless_equals_string (gst_structure_get_string (m, "body"), body);
    guint frames = 0;
    fail_unless (gst_structure_get_uint (m, "frames", &frames));
    fail_unless_equals_int (frames, 30);                /* a second at 30 frames/s */
    const GValue *candidates = gst_structure_get_value (m, "candidates");
    fail_unless_equals_int (gst_value_array_get_size (candidates), 2);
    fail_unless_equals_int (gst_value_array_get_size (gst_structure_get_value (m,
                "distances")), 2);
    /* the last frames are the chosen body's, and tracked */
    const GstMocapPoseMeta *last = estimate (r.samples.back ());
    fail_unless_equals_string (last->body, body);
    fail_unless (gst_mocap_pose_meta_has_pose (last));
  }
  /* with no tree where they are looked for: an error that says how to build them */
  remove_auto_tree_dir (dir);
  gchar *empty = g_dir_make_tmp ("treefilter-auto-XXXXXX", NULL);
  g_setenv ("MOCAP_TREE_DIR", empty, TRUE);
  Run r;
  run (source () + " ! treefilter body=auto", r);
  fail_unless (r.error != NULL);
  fail_unless (r.error_text ().find ("mocap-tree build --body") != std::string::npos, "%s",
      r.error_text ().c_str ());
  g_rmdir (empty);
  g_free (empty);
}
GST_END_TEST;

/* The input's size changes mid-stream (320x240 -> 640x480): bgsubtract relearns the background,
 * and treefilter, which has no silhouettes while it does, detects the person afresh once it has
 * them again — a track from before the gap says nothing about after it — and tracks on. */
GST_START_TEST (test_resolution_change_detects_afresh)
{
  const int kNoPose = GST_MOCAP_TRACKING_LOST + 1;
  const std::string desc = "mocapsrc motion=\"" + data_path ("motions/cmu/13_29.bvh") +
      "\" lead-in=1 background=scene num-buffers=150 ! video/x-raw,width=320,height=240,"
      "framerate=30/1 ! videoscale ! capsfilter name=size caps=video/x-raw,width=320,height=240 "
      "! bgsubtract learn-frames=25 ! silpyramid ! treefilter tree=\"" + tree_path () +
      "\" ! appsink name=sink sync=false";
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (desc.c_str (), &error);
  fail_unless (pipeline != NULL, "%s", error ? error->message : "");
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstElement *size = gst_bin_get_by_name (GST_BIN (pipeline), "size");
  fail_unless (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  /* each frame's state, at each size; GST_MOCAP_TRACKING_LOST + 1 for a frame with no pose */
  std::vector<int> before, after;
  guint pulled = 0;
  while (GstSample *sample = gst_app_sink_pull_sample (GST_APP_SINK (sink))) {
    const GstMocapPoseMeta *m = estimate (sample);
    fail_unless (m != NULL, "frame %u has no pose meta", pulled);
    (m->frame_width == 640 ? after : before).push_back (m->node_id == GST_MOCAP_NO_NODE ?
        kNoPose : (int) m->state);
    if (m->frame_width == 640) {
      fail_unless_equals_int (m->frame_height, 480);
      for (int j = 0; j < GST_MOCAP_N_JOINTS && m->state == GST_MOCAP_TRACKING_TRACKING; j++)
        fail_unless (m->joints_2d[j][0] > 0 && m->joints_2d[j][0] < 640 &&
            m->joints_2d[j][1] > 0 && m->joints_2d[j][1] < 480, "joint %d at %f, %f", j,
            m->joints_2d[j][0], m->joints_2d[j][1]);
    }
    gst_sample_unref (sample);
    if (++pulled == 70) {
      GstCaps *bigger = gst_caps_from_string ("video/x-raw,width=640,height=480");
      g_object_set (size, "caps", bigger, NULL);
      gst_caps_unref (bigger);
    }
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (size);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
  fail_unless_equals_int (before.size () + after.size (), 150);
  fail_unless (!before.empty () && before.back () == GST_MOCAP_TRACKING_TRACKING,
      "not tracking before the change");
  fail_unless (after.size () > 60, "%zu frames at 640x480", after.size ());
  /* bgsubtract's 25 frames of learning, then a detection (initialising), then the track */
  size_t first_posed = 0;
  while (first_posed < after.size () && after[first_posed] == kNoPose)
    first_posed++;
  fail_unless (first_posed >= 25, "a pose %zu frames after the change, while relearning",
      first_posed);
  fail_unless (first_posed < after.size () &&
      after[first_posed] == GST_MOCAP_TRACKING_INITIALISING,
      "the first pose after relearning is %s, not a fresh detection",
      first_posed < after.size () ?
      gst_mocap_tracking_state_get_name ((GstMocapTrackingState) after[first_posed]) : "missing");
  guint tracking = 0;
  for (size_t i = first_posed; i < after.size (); i++)
    tracking += after[i] == GST_MOCAP_TRACKING_TRACKING;
  fail_unless (tracking + 10 >= after.size () - first_posed, "tracking in %u of %zu frames",
      tracking, after.size () - first_posed);
}
GST_END_TEST;

/* Bad input: each a GST_ELEMENT_ERROR that says what to do. */
GST_START_TEST (test_bad_input)
{
  {
    Run r;
    run (source () + " ! treefilter tree=/nonexistent/A5.mtree", r);
    fail_unless (r.error != NULL);
    fail_unless (r.error_text ().find ("mocap-tree build") != std::string::npos, "%s",
        r.error_text ().c_str ());
    fail_unless (r.samples.empty ());
  }
  {
    /* a corrupt tree: the real one, truncated */
    gchar *bytes = NULL;
    gsize length = 0;
    fail_unless (g_file_get_contents (tree_path ().c_str (), &bytes, &length, NULL));
    gchar *dir = g_dir_make_tmp ("treefilter-XXXXXX", NULL);
    const std::string bad = std::string (dir) + "/bad.mtree";
    fail_unless (g_file_set_contents (bad.c_str (), bytes, length / 2, NULL));
    g_free (bytes);
    Run r;
    run (source () + " ! treefilter tree=\"" + bad + "\"", r);
    fail_unless (r.error != NULL);
    fail_unless (r.error_text ().find ("truncated") != std::string::npos, "%s",
        r.error_text ().c_str ());
    g_unlink (bad.c_str ());
    g_rmdir (dir);
    g_free (dir);
  }
  {
    /* a tree of another body */
    Run r;
    run (source () + " ! treefilter body=B3 tree=\"" + tree_path () + "\"", r);
    fail_unless (r.error != NULL);
    fail_unless (r.error_text ().find ("not B3") != std::string::npos, "%s",
        r.error_text ().c_str ());
  }
  {
    /* no silpyramid upstream */
    Run r;
    run ("videotestsrc num-buffers=3 ! video/x-raw,width=320,height=240 ! treefilter tree=\"" +
        tree_path () + "\"", r);
    fail_unless (r.error != NULL);
    fail_unless (r.error_text ().find ("put silpyramid before it") != std::string::npos, "%s",
        r.error_text ().c_str ());
  }
  {
    /* poseeval without ground truth */
    Run r;
    run ("videotestsrc num-buffers=40 ! video/x-raw,width=320,height=240 ! bgsubtract ! "
        "silpyramid ! treefilter tree=\"" + tree_path () + "\" ! poseeval", r);
    fail_unless (r.error != NULL);
    fail_unless (r.error_text ().find ("ground-truth") != std::string::npos, "%s",
        r.error_text ().c_str ());
  }
}
GST_END_TEST;

static Suite *
treefilter_suite (void)
{
  Suite *s = suite_create ("treefilter");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 300);
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_pose_meta_on_every_frame);
  tcase_add_test (tc, test_poseeval_measures_the_tracking);
  tcase_add_test (tc, test_pose_messages);
  tcase_add_test (tc, test_fit_limbs_brings_the_joints_closer);
  tcase_add_test (tc, test_bad_input);
  tcase_add_test (tc, test_resolution_change_detects_afresh);
  tcase_add_test (tc, test_body_auto_chooses_the_body);
  return s;
}

GST_CHECK_MAIN (treefilter);

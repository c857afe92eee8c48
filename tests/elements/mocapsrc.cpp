/* mocapsrc: negotiation, timing, seeking, determinism, ground truth, errors.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/check/gstcheck.h>
#include <gst/app/gstappsink.h>
#include <gst/base/gstbasesrc.h>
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

/* A short clip (13_32, a forward jump, 2.8 s) keeps the tests quick. */
std::string
short_motion ()
{
  return "motion=\"" + data_path ("motions/cmu/13_32.bvh") + "\"";
}

struct Run {
  std::vector<GstSample *> samples;
  GstMessage *error = NULL;
  ~Run () {
    for (GstSample *s : samples)
      gst_sample_unref (s);
    if (error)
      gst_message_unref (error);
  }
  GstBuffer *buffer (size_t i) const { return gst_sample_get_buffer (samples[i]); }
};

/* Runs "<description> ! appsink name=sink" to EOS (or error), collecting every sample. */
void
run (const std::string & description, Run & out, guint max = G_MAXUINT)
{
  const std::string desc = description + " ! appsink name=sink sync=false";
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (desc.c_str (), &error);
  fail_unless (pipeline != NULL, "%s: %s", desc.c_str (), error ? error->message : "");
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE) {
    while (out.samples.size () < max) {
      GstSample *sample = gst_app_sink_pull_sample (GST_APP_SINK (sink));
      if (!sample)
        break;
      out.samples.push_back (sample);
    }
  }
  GstBus *bus = gst_element_get_bus (pipeline);
  out.error = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
}

GstMocapPoseMeta *
truth (GstBuffer * buffer)
{
  GstMocapPoseMeta *meta = gst_buffer_get_mocap_pose_meta (buffer, TRUE);
  fail_unless (meta != NULL, "no ground-truth pose");
  return meta;
}

}  // namespace

GST_START_TEST (test_default_frames_carry_the_truth)
{
  Run r;
  run ("mocapsrc num-buffers=5", r);
  fail_unless (r.error == NULL);
  fail_unless_equals_int (r.samples.size (), 5);
  GstStructure *s = gst_caps_get_structure (gst_sample_get_caps (r.samples[0]), 0);
  gint w, h, fn, fd;
  fail_unless (gst_structure_get_int (s, "width", &w) && gst_structure_get_int (s, "height", &h));
  fail_unless (gst_structure_get_fraction (s, "framerate", &fn, &fd));
  fail_unless (w == 640 && h == 480 && fn == 30 && fd == 1, "%dx%d@%d/%d", w, h, fn, fd);
  for (size_t i = 0; i < r.samples.size (); i++) {
    GstBuffer *b = r.buffer (i);
    fail_unless_equals_uint64 (GST_BUFFER_PTS (b), gst_util_uint64_scale (i, GST_SECOND, 30));
    GstMocapPoseMeta *m = truth (b);
    fail_unless (m->ground_truth && m->state == GST_MOCAP_TRACKING_TRACKING);
    fail_unless_equals_string (m->body, "A5");
    fail_unless (m->frame_width == 640 && m->frame_height == 480);
    fail_unless (std::fabs (m->root_position[2] - 3500.0f) < 600.0f, "root depth %.0f",
        m->root_position[2]);
    for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
      const gfloat *q = m->joint_rotations[j];
      fail_unless (std::fabs (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1) < 1e-4);
      fail_unless (m->joints_2d[j][0] > 0 && m->joints_2d[j][0] < 640);
      fail_unless (m->joints_2d[j][1] > 0 && m->joints_2d[j][1] < 480);
    }
    /* head above hips, in the picture */
    fail_unless (m->joints_2d[GST_MOCAP_JOINT_HEAD][1] < m->joints_2d[GST_MOCAP_JOINT_HIPS][1]);
    fail_unless (m->joint_visible & (1u << GST_MOCAP_JOINT_HEAD));
  }
}
GST_END_TEST;

GST_START_TEST (test_caps_size_rate_and_format)
{
  Run big, small;
  run ("mocapsrc " + short_motion () + " num-buffers=3 ! video/x-raw,width=640,height=480", big);
  run ("mocapsrc " + short_motion () + " num-buffers=3 ! "
      "video/x-raw,format=I420,width=320,height=240,framerate=15/1", small);
  fail_unless (big.error == NULL && small.error == NULL);
  fail_unless_equals_int (small.samples.size (), 3);
  fail_unless_equals_int (gst_buffer_get_size (small.buffer (0)), 320 * 240 * 3 / 2);
  fail_unless_equals_uint64 (GST_BUFFER_PTS (small.buffer (2)), 2 * GST_SECOND / 15);
  fail_unless_equals_uint64 (GST_BUFFER_DURATION (small.buffer (0)), GST_SECOND / 15);
  /* frame 0 is the same instant at both sizes: the joints at half the pixel coordinates */
  GstMocapPoseMeta *a = truth (big.buffer (0)), *b = truth (small.buffer (0));
  fail_unless (b->frame_width == 320);
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    fail_unless (std::fabs ((a->joints_2d[j][0] + 0.5f) / 2 - 0.5f - b->joints_2d[j][0]) < 0.05f);
    fail_unless (std::fabs (a->joints_3d[j][1] - b->joints_3d[j][1]) < 1e-3f);
  }
  /* odd sizes (rows not a multiple of 4 bytes) are drawn too, not left black */
  Run odd;
  run ("mocapsrc " + short_motion () + " num-buffers=2 background=grey ! "
      "video/x-raw,format=RGB,width=161,height=121", odd);
  fail_unless (odd.error == NULL && odd.samples.size () == 2);
  {
    GstMapInfo map;
    GstBuffer *b = odd.buffer (1);
    gst_buffer_map (b, &map, GST_MAP_READ);
    guint grey = 0, body = 0;
    for (gsize i = 0; i + 2 < map.size; i += 3) {
      const bool is_grey = ABS (map.data[i] - 128) < 3 && ABS (map.data[i + 1] - 128) < 3;
      grey += is_grey;
      body += !is_grey && (map.data[i] | map.data[i + 1] | map.data[i + 2]);
    }
    gst_buffer_unmap (b, &map);
    fail_unless (grey > 161 * 121 / 2 && body > 200, "grey %u, body %u", grey, body);
  }
  /* frame 2 at 15 fps is frame 4 at 30 fps */
  Run at30;
  run ("mocapsrc " + short_motion () + " num-buffers=5 ! video/x-raw,width=320,height=240,"
      "framerate=30/1", at30);
  GstMocapPoseMeta *c = truth (at30.buffer (4)), *d = truth (small.buffer (2));
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++)
    fail_unless (std::fabs (c->joints_2d[j][0] - d->joints_2d[j][0]) < 1e-3f);
}
GST_END_TEST;

/* The clip (2.8 s) ends the stream: at 30 fps one frame per 1/30 s of motion, half as many at
 * double speed. */
GST_START_TEST (test_motion_time_and_speed)
{
  Run normal, fast;
  run ("mocapsrc " + short_motion () + " ! video/x-raw,width=160,height=120,framerate=30/1",
      normal);
  run ("mocapsrc speed=2 " + short_motion () + " ! video/x-raw,width=160,height=120,"
      "framerate=30/1", fast);
  fail_unless (normal.error == NULL && fast.error == NULL);
  const double clip = 335 / 120.0;      /* 337 frames, the calibration frame dropped */
  fail_unless (std::abs ((int) normal.samples.size () - (int) std::floor (clip * 30) - 1) <= 1,
      "%zu frames", normal.samples.size ());
  fail_unless (std::abs ((int) fast.samples.size () - (int) std::floor (clip * 15) - 1) <= 1,
      "%zu frames at double speed", fast.samples.size ());
  /* frame 10 at double speed shows frame 20's pose */
  GstMocapPoseMeta *a = truth (fast.buffer (10)), *b = truth (normal.buffer (20));
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++)
    fail_unless (std::fabs (a->joints_3d[j][0] - b->joints_3d[j][0]) < 1e-2f);
  /* loop goes on past the end */
  Run looped;
  run ("mocapsrc loop=true " + short_motion () + " ! video/x-raw,width=160,height=120,"
      "framerate=30/1", looped, 150);
  fail_unless_equals_int (looped.samples.size (), 150);
}
GST_END_TEST;

GST_START_TEST (test_seeking)
{
  const std::string desc = "mocapsrc " + short_motion () +
      " ! video/x-raw,width=160,height=120,framerate=30/1 ! appsink name=sink sync=false";
  GstElement *pipeline = gst_parse_launch (desc.c_str (), NULL);
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  gst_element_set_state (pipeline, GST_STATE_PAUSED);
  fail_unless (gst_element_get_state (pipeline, NULL, NULL, GST_CLOCK_TIME_NONE) ==
      GST_STATE_CHANGE_SUCCESS);
  gint64 duration = 0;
  fail_unless (gst_element_query_duration (pipeline, GST_FORMAT_TIME, &duration));
  fail_unless (std::fabs (duration / (double) GST_SECOND - (335 / 120.0 + 1 / 30.0)) < 0.02,
      "duration %" GST_TIME_FORMAT, GST_TIME_ARGS (duration));
  fail_unless (gst_element_seek_simple (pipeline, GST_FORMAT_TIME,
          (GstSeekFlags) (GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE), GST_SECOND));
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  GstSample *sample = gst_app_sink_pull_sample (GST_APP_SINK (sink));
  fail_unless (sample != NULL);
  GstBuffer *buffer = gst_sample_get_buffer (sample);
  fail_unless_equals_uint64 (GST_BUFFER_PTS (buffer), GST_SECOND);
  /* the same pose as frame 30 of a run from the start */
  Run from_start;
  run ("mocapsrc " + short_motion () + " num-buffers=31 ! video/x-raw,width=160,height=120,"
      "framerate=30/1", from_start);
  GstMocapPoseMeta *a = truth (buffer), *b = truth (from_start.buffer (30));
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++)
    fail_unless (std::fabs (a->joints_3d[j][2] - b->joints_3d[j][2]) < 1e-2f);
  gst_sample_unref (sample);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
}
GST_END_TEST;

static bool
same_pixels (GstBuffer * a, GstBuffer * b)
{
  GstMapInfo ma, mb;
  gst_buffer_map (a, &ma, GST_MAP_READ);
  gst_buffer_map (b, &mb, GST_MAP_READ);
  const bool same = ma.size == mb.size && memcmp (ma.data, mb.data, ma.size) == 0;
  gst_buffer_unmap (a, &ma);
  gst_buffer_unmap (b, &mb);
  return same;
}

GST_START_TEST (test_deterministic_for_a_seed)
{
  const std::string base = "mocapsrc noise=4 jitter=20 lighting=0.2 num-buffers=4 " +
      short_motion ();
  const std::string caps = " ! video/x-raw,width=160,height=120";
  Run a, b, c;
  run (base + " seed=3" + caps, a);
  run (base + " seed=3" + caps, b);
  run (base + " seed=4" + caps, c);
  for (size_t i = 0; i < 4; i++) {
    fail_unless (same_pixels (a.buffer (i), b.buffer (i)), "frame %zu differs", i);
    fail_unless (!same_pixels (a.buffer (i), c.buffer (i)), "seed changes nothing");
  }
}
GST_END_TEST;

GST_START_TEST (test_truth_survives_videoscale)
{
  Run direct, scaled;
  run ("mocapsrc num-buffers=2 " + short_motion () + " ! video/x-raw,width=640,height=480",
      direct);
  run ("mocapsrc num-buffers=2 " + short_motion () + " ! video/x-raw,width=640,height=480 ! "
      "videoscale ! video/x-raw,width=320,height=240", scaled);
  GstMocapPoseMeta *a = truth (direct.buffer (1)), *b = truth (scaled.buffer (1));
  fail_unless (b->frame_width == 320 && b->frame_height == 240);
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++)
    fail_unless (std::fabs ((a->joints_2d[j][1] + 0.5f) / 2 - 0.5f - b->joints_2d[j][1]) < 1e-3f);
}
GST_END_TEST;

GST_START_TEST (test_live)
{
  GstElement *src = gst_element_factory_make ("mocapsrc", NULL);
  g_object_set (src, "is-live", TRUE, NULL);
  gboolean live = FALSE;
  g_object_get (src, "is-live", &live, NULL);
  fail_unless (live && gst_base_src_is_live (GST_BASE_SRC (src)));
  gst_object_unref (src);
  Run r;
  run ("mocapsrc is-live=true num-buffers=3 " + short_motion () +
      " ! video/x-raw,width=160,height=120", r);
  fail_unless (r.error == NULL && r.samples.size () == 3);
}
GST_END_TEST;

/* Starting with `properties` fails with an error whose text (message and debug) contains
 * `expected`. */
static void
expect_error (const std::string & properties, const std::string & expected)
{
  Run r;
  run ("mocapsrc " + properties, r, 1);
  fail_unless (r.error != NULL, "no error for %s", properties.c_str ());
  fail_unless (r.samples.empty ());
  GError *err = NULL;
  gchar *debug = NULL;
  gst_message_parse_error (r.error, &err, &debug);
  const std::string text = std::string (err->message) + " " + (debug ? debug : "");
  fail_unless (text.find (expected) != std::string::npos, "%s: \"%s\" lacks \"%s\"",
      properties.c_str (), text.c_str (), expected.c_str ());
  g_error_free (err);
  g_free (debug);
}

GST_START_TEST (test_bad_input)
{
  expect_error ("motion=/nonexistent/walk.bvh", "/nonexistent/walk.bvh");
  gchar *dir = g_dir_make_tmp ("mocapsrc-XXXXXX", NULL);
  const std::string bad = std::string (dir) + "/bad.bvh";
  fail_unless (g_file_set_contents (bad.c_str (), "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 zero 0\n",
          -1, NULL));
  expect_error ("motion=" + bad, "bad.bvh:4");
  const std::string map = std::string (dir) + "/map.txt";
  fail_unless (g_file_set_contents (map.c_str (), "Hips Hips\nLeftArm LeftElbow\n", -1, NULL));
  expect_error ("joint-map=" + map + " " + short_motion (), "map.txt:2");
  expect_error ("body=XXL", "A5");
  expect_error ("background=/nonexistent/room.png", "/nonexistent/room.png");
  expect_error ("background=#12345z", "#12345z");
  g_unlink (bad.c_str ());
  g_unlink (map.c_str ());
  g_rmdir (dir);
  g_free (dir);
}
GST_END_TEST;

GST_START_TEST (test_states_cycle)
{
  const std::string desc = "mocapsrc loop=true " + short_motion () +
      " ! video/x-raw,width=160,height=120 ! fakesink sync=false";
  GstElement *pipeline = gst_parse_launch (desc.c_str (), NULL);
  const GstState cycle[] = { GST_STATE_READY, GST_STATE_PAUSED, GST_STATE_PLAYING,
    GST_STATE_PAUSED, GST_STATE_READY, GST_STATE_NULL, GST_STATE_PLAYING, GST_STATE_NULL
  };
  for (int round = 0; round < 2; round++)
    for (GstState s : cycle) {
      fail_unless (gst_element_set_state (pipeline, s) != GST_STATE_CHANGE_FAILURE);
      fail_unless (gst_element_get_state (pipeline, NULL, NULL, GST_CLOCK_TIME_NONE) ==
          GST_STATE_CHANGE_SUCCESS);
    }
  GstBus *bus = gst_element_get_bus (pipeline);
  fail_unless (gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR) == NULL);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
}
GST_END_TEST;

static Suite *
mocapsrc_suite (void)
{
  Suite *s = suite_create ("mocapsrc");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 300);
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_default_frames_carry_the_truth);
  tcase_add_test (tc, test_caps_size_rate_and_format);
  tcase_add_test (tc, test_motion_time_and_speed);
  tcase_add_test (tc, test_seeking);
  tcase_add_test (tc, test_deterministic_for_a_seed);
  tcase_add_test (tc, test_truth_survives_videoscale);
  tcase_add_test (tc, test_live);
  tcase_add_test (tc, test_bad_input);
  tcase_add_test (tc, test_states_cycle);
  return s;
}

GST_CHECK_MAIN (mocapsrc);

/* silpyramid: harness tests.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "common/frames.h"
#include "gst/mocap/mocapmeta.h"

using mocap_test::Box;
using mocap_test::make_bgr_frame;

static const Box kPerson = { 120, 60, 40, 120 };

/* bgsubtract ! silpyramid, past the learning frames. */
static GstHarness *
learnt_chain (const gchar * pyramid_properties)
{
  gchar *desc = g_strdup_printf ("bgsubtract learn-frames=2 ! silpyramid %s",
      pyramid_properties);
  GstHarness *h = gst_harness_new_parse (desc);
  g_free (desc);
  gchar *caps = mocap_test::bgr_caps (320, 240);
  gst_harness_set_src_caps_str (h, caps);
  g_free (caps);
  for (guint i = 0; i < 2; i++) {
    GstBuffer *out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240, Box (), i));
    GstMocapPyramidMeta *meta = gst_buffer_get_mocap_pyramid_meta (out);
    fail_unless (meta != NULL);
    fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_LEARNING);
    fail_unless_equals_int (meta->n_levels, 0);
    gst_buffer_unref (out);
  }
  return h;
}

static bool
finite_plane (const GstMocapPlane & p)
{
  for (guint y = 0; y < p.height; y++) {
    const gfloat *row = (const gfloat *) gst_mocap_plane_row (&p, y);
    for (guint x = 0; x < p.width; x++)
      if (!std::isfinite (row[x]) || row[x] < 0.0f)
        return false;
  }
  return true;
}

GST_START_TEST (test_levels_cover_the_person)
{
  GstHarness *h = learnt_chain ("");
  GstBuffer *out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240, kPerson, 5));
  GstMocapPyramidMeta *meta = gst_buffer_get_mocap_pyramid_meta (out);
  fail_unless (meta != NULL);
  fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_READY);
  fail_unless_equals_int (meta->distance, GST_MOCAP_DISTANCE_NWXOR);
  fail_unless_equals_int (meta->n_levels, 3);
  fail_unless_equals_int (meta->working_width, 320);
  const guint sizes[3][2] = { {80, 60}, {160, 120}, {320, 240} };

  /* the window holds the person with a margin, at 4:3 */
  const GstMocapRect &w = meta->window;
  fail_unless (w.x < kPerson.x && w.y < kPerson.y && w.x + w.width > kPerson.x + kPerson.w &&
      w.y + w.height > kPerson.y + kPerson.h);
  fail_unless (ABS (w.width * 3 - w.height * 4) <= 4);

  for (guint i = 0; i < 3; i++) {
    const GstMocapPyramidLevel &l = meta->levels[i];
    fail_unless (l.width == sizes[i][0] && l.height == sizes[i][1]);
    fail_unless (l.mask.width == l.width && l.weight.height == l.height);
    fail_unless_equals_int (l.weight.format, GST_MOCAP_PLANE_F32);
    fail_unless_equals_int (l.mask.format, GST_MOCAP_PLANE_U8);
    /* the person's share of the window survives resampling */
    guint inside = 0, skeleton = 0, skeleton_outside = 0;
    for (guint y = 0; y < l.height; y++) {
      const guint8 *m = (const guint8 *) gst_mocap_plane_row (&l.mask, y);
      const guint8 *s = (const guint8 *) gst_mocap_plane_row (&l.skeleton, y);
      for (guint x = 0; x < l.width; x++) {
        inside += m[x] != 0;
        skeleton += s[x] != 0;
        skeleton_outside += s[x] && !m[x];
      }
    }
    const double expected = (double) kPerson.w * kPerson.h / ((double) w.width * w.height) *
        l.width * l.height;
    fail_unless (std::fabs (inside - expected) < 0.1 * expected, "level %u: %u px, expected %.0f",
        i, inside, expected);
    fail_unless (skeleton > 0 && skeleton_outside == 0);
    fail_unless (finite_plane (l.weight) && finite_plane (l.dist_outside) &&
        finite_plane (l.dist_inside) && finite_plane (l.dist_skeleton));
    fail_unless (l.inside_weight_sum > 0.0);
  }
  gst_buffer_unref (out);

  /* nobody in the frame: a meta with no levels */
  out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240, Box (), 6));
  meta = gst_buffer_get_mocap_pyramid_meta (out);
  fail_unless (meta != NULL && meta->n_levels == 0 && meta->state == GST_MOCAP_SILHOUETTE_READY);
  gst_buffer_unref (out);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_levels_and_distance_properties)
{
  GstHarness *h = learnt_chain ("levels=64x48,128x96 distance=xor");
  GstBuffer *out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240, kPerson, 5));
  GstMocapPyramidMeta *meta = gst_buffer_get_mocap_pyramid_meta (out);
  fail_unless_equals_int (meta->n_levels, 2);
  fail_unless_equals_int (meta->levels[1].width, 128);
  fail_unless_equals_int (meta->distance, GST_MOCAP_DISTANCE_XOR);
  const GstMocapPlane &weight = meta->levels[1].weight;
  for (guint y = 0; y < weight.height; y++)
    for (guint x = 0; x < weight.width; x++)
      fail_unless (((const gfloat *) gst_mocap_plane_row (&weight, y))[x] == 1.0f);
  gst_buffer_unref (out);

  /* wxor's inner weights grow with depth; nwxor's stay at most alpha */
  gst_util_set_object_arg (G_OBJECT (gst_harness_find_element (h, "silpyramid")), "distance",
      "wxor");
  out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240, kPerson, 6));
  meta = gst_buffer_get_mocap_pyramid_meta (out);
  fail_unless_equals_int (meta->distance, GST_MOCAP_DISTANCE_WXOR);
  gfloat max_inner = 0;
  const GstMocapPyramidLevel &l = meta->levels[1];
  for (guint y = 0; y < l.height; y++)
    for (guint x = 0; x < l.width; x++)
      if (((const guint8 *) gst_mocap_plane_row (&l.mask, y))[x])
        max_inner = MAX (max_inner, ((const gfloat *) gst_mocap_plane_row (&l.weight, y))[x]);
  fail_unless (max_inner > 5.0f * 5.0f, "wxor inner weight %.1f", max_inner);
  gst_buffer_unref (out);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_without_silhouette_is_an_error)
{
  GstHarness *h = gst_harness_new ("silpyramid");
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  gchar *caps = mocap_test::bgr_caps (320, 240);
  gst_harness_set_src_caps_str (h, caps);
  g_free (caps);
  fail_unless_equals_int (gst_harness_push (h, make_bgr_frame (320, 240, Box (), 0)),
      GST_FLOW_ERROR);
  GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  fail_unless (msg != NULL);
  GError *err = NULL;
  gst_message_parse_error (msg, &err, NULL);
  fail_unless (strstr (err->message, "bgsubtract") != NULL, "%s", err->message);
  g_error_free (err);
  gst_message_unref (msg);
  gst_element_set_bus (h->element, NULL);
  gst_object_unref (bus);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_invalid_levels_fail_at_start)
{
  for (const gchar *levels : { "80x60,160x90", "big", "2x2", "160x120,80x60", "" }) {
    gchar *desc = g_strdup_printf ("videotestsrc num-buffers=1 ! bgsubtract ! "
        "silpyramid levels=\"%s\" ! fakesink", levels);
    GstElement *pipeline = gst_parse_launch (desc, NULL);
    g_free (desc);
    fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_PAUSED),
        GST_STATE_CHANGE_FAILURE);
    GstBus *bus = gst_element_get_bus (pipeline);
    GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    fail_unless (msg != NULL, "no error for levels=%s", levels);
    GError *err = NULL;
    gst_message_parse_error (msg, &err, NULL);
    fail_unless (strstr (err->message, "Invalid levels") != NULL, "%s", err->message);
    g_error_free (err);
    gst_message_unref (msg);
    gst_object_unref (bus);
    gst_element_set_state (pipeline, GST_STATE_NULL);
    gst_object_unref (pipeline);
  }
}
GST_END_TEST;

GST_START_TEST (test_output_shows_a_level)
{
  for (const gchar *mode : { "mask", "skeleton", "weight" }) {
    gchar *props = g_strdup_printf ("output=%s", mode);
    GstHarness *h = learnt_chain (props);
    g_free (props);
    GstBuffer *out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240, kPerson, 5));
    GstMapInfo map;
    gst_buffer_map (out, &map, GST_MAP_READ);
    /* the centre of the frame is the centre of the window: the person's body */
    const guint8 *centre = map.data + 120 * 960 + 160 * 3;
    fail_unless (centre[0] + centre[1] + centre[2] > 150, "%s: centre is dark", mode);
    const guint8 *corner = map.data + 2 * 960 + 2 * 3;
    fail_unless (corner[1] == 0 && corner[2] == 0, "%s: corner is not background", mode);
    gst_buffer_unmap (out, &map);
    gst_buffer_unref (out);
    gst_harness_teardown (h);
  }
}
GST_END_TEST;

GST_START_TEST (test_properties_while_playing)
{
  GstHarness *h = learnt_chain ("");
  GstElement *pyramid = gst_harness_find_element (h, "silpyramid");
  /* another thread keeps changing the properties while frames flow */
  std::atomic<bool> stop (false);
  std::thread changer ([&] {
    const gchar *changes[][2] = { {"distance", "wxor"}, {"core-weight", "2.5"},
    {"margin", "0.4"}, {"output", "weight"}, {"output-level", "0"}, {"distance", "xor"},
    {"output", "frame"}, {"margin", "0.1"}
    };
    for (guint i = 0; !stop; i++) {
      auto &change = changes[i % G_N_ELEMENTS (changes)];
      gst_util_set_object_arg (G_OBJECT (pyramid), change[0], change[1]);
      g_usleep (100);
    }
  });
  for (guint i = 0; i < 30; i++) {
    GstBuffer *out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240,
            i % 2 ? kPerson : Box (), i));
    fail_unless (gst_buffer_get_mocap_pyramid_meta (out) != NULL);
    gst_buffer_unref (out);
  }
  stop = true;
  changer.join ();
  gst_object_unref (pyramid);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_states_cycle)
{
  GstElement *pipeline = gst_parse_launch ("videotestsrc pattern=ball ! bgsubtract "
      "learn-frames=2 ! silpyramid ! fakesink sync=false", NULL);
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
  fail_unless_equals_int (mocap_test::pop_messages (bus, GST_MESSAGE_ERROR), 0);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
}
GST_END_TEST;

static Suite *
silpyramid_suite (void)
{
  Suite *s = suite_create ("silpyramid");
  TCase *tc = tcase_create ("general");
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_levels_cover_the_person);
  tcase_add_test (tc, test_levels_and_distance_properties);
  tcase_add_test (tc, test_without_silhouette_is_an_error);
  tcase_add_test (tc, test_invalid_levels_fail_at_start);
  tcase_add_test (tc, test_output_shows_a_level);
  tcase_add_test (tc, test_properties_while_playing);
  tcase_add_test (tc, test_states_cycle);
  return s;
}

GST_CHECK_MAIN (silpyramid);

/* bgsubtract: harness tests.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <glib/gstdio.h>
#include <gst/video/video.h>

#include <string>
#include <vector>

#include "common/frames.h"
#include "gst/mocap/mocapmeta.h"

using mocap_test::Box;
using mocap_test::make_bgr_frame;

static const Box kPerson = { 120, 60, 40, 120 };        /* in 320x240 frames */

/* A harness around one bgsubtract with the given properties (gst-launch syntax). */
static GstHarness *
harness_for (const gchar * properties)
{
  gchar *desc = g_strdup_printf ("bgsubtract %s", properties);
  GstElement *element = gst_parse_launch (desc, NULL);
  g_free (desc);
  fail_unless (element != NULL);
  return gst_harness_new_with_element (element, "sink", "src");
}

static GstHarness *
harness_320x240 (const gchar * properties)
{
  GstHarness *h = harness_for (properties);
  gchar *caps = mocap_test::bgr_caps (320, 240);
  gst_harness_set_src_caps_str (h, caps);
  g_free (caps);
  return h;
}

static GstMocapSilhouetteMeta *
push_pull (GstHarness * h, GstBuffer * in, GstBuffer ** out)
{
  *out = gst_harness_push_and_pull (h, in);
  fail_unless (*out != NULL);
  GstMocapSilhouetteMeta *meta = gst_buffer_get_mocap_silhouette_meta (*out);
  fail_unless (meta != NULL, "no silhouette meta on the output");
  return meta;
}

GST_START_TEST (test_learns_then_finds_the_person)
{
  GstHarness *h = harness_320x240 ("learn-frames=5");
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  GstBuffer *out;

  for (guint i = 0; i < 5; i++) {
    GstMocapSilhouetteMeta *meta = push_pull (h, make_bgr_frame (320, 240, Box (), i), &out);
    fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_LEARNING);
    fail_unless_equals_int (meta->mask.width, 320);
    fail_unless_equals_int (meta->mask.height, 240);
    guint in, outside;
    mocap_test::count_mask (meta, Box { 0, 0, 320, 240 }, &in, &outside);
    fail_unless_equals_int (in, 0);
    fail_unless_equals_int (meta->person.width, 0);
    gst_buffer_unref (out);
  }
  GstMessage *msg = NULL;
  fail_unless_equals_int (mocap_test::pop_messages (bus, GST_MESSAGE_ELEMENT, &msg), 1);
  const GstStructure *s = gst_message_get_structure (msg);
  fail_unless (gst_structure_has_name (s, "bgsubtract"));
  gboolean learned = FALSE;
  fail_unless (gst_structure_get_boolean (s, "learned", &learned) && learned);
  gst_message_unref (msg);

  GstMocapSilhouetteMeta *meta = push_pull (h, make_bgr_frame (320, 240, kPerson, 99), &out);
  fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_READY);
  guint in, outside;
  mocap_test::count_mask (meta, kPerson, &in, &outside);
  fail_unless (in > 0.98 * kPerson.w * kPerson.h, "person found: %u px", in);
  fail_unless (outside < 20, "false foreground: %u px", outside);
  fail_unless (ABS (meta->person.x - kPerson.x) <= 1 && ABS (meta->person.y - kPerson.y) <= 1);
  fail_unless (ABS (meta->person.width - kPerson.w) <= 2);
  fail_unless (ABS (meta->person.height - kPerson.h) <= 2);
  fail_unless_equals_int (meta->n_blobs, 1);
  fail_unless (meta->foreground_fraction > 0.05f && meta->foreground_fraction < 0.07f);
  gst_buffer_unref (out);

  gst_element_set_bus (h->element, NULL);
  gst_object_unref (bus);
  gst_harness_teardown (h);
}
GST_END_TEST;

/* Every accepted format gives the same silhouette. */
GST_START_TEST (test_every_format)
{
  const gchar *formats[] = { "RGB", "BGR", "RGBx", "BGRx", "xRGB", "xBGR", "RGBA", "BGRA",
    "ARGB", "ABGR", "I420", "NV12"
  };
  for (const gchar *format : formats) {
    gchar *desc = g_strdup_printf ("videoconvert ! video/x-raw,format=%s ! "
        "bgsubtract learn-frames=3", format);
    GstHarness *h = gst_harness_new_parse (desc);
    g_free (desc);
    gchar *caps = mocap_test::bgr_caps (320, 240);
    gst_harness_set_src_caps_str (h, caps);
    g_free (caps);
    GstBuffer *out;
    for (guint i = 0; i < 3; i++)
      gst_buffer_unref (gst_harness_push_and_pull (h, make_bgr_frame (320, 240, Box (), i)));
    GstMocapSilhouetteMeta *meta = push_pull (h, make_bgr_frame (320, 240, kPerson, 7), &out);
    fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_READY);
    guint in, outside;
    mocap_test::count_mask (meta, kPerson, &in, &outside);
    fail_unless (in > 0.97 * kPerson.w * kPerson.h, "%s: person %u px", format, in);
    /* 4:2:0 chroma bleeds into the rows next to the person: allow a one-pixel ring there */
    const bool subsampled = g_str_equal (format, "I420") || g_str_equal (format, "NV12");
    const guint allowed = subsampled ? 2 * (kPerson.w + kPerson.h) + 40 : 40;
    fail_unless (outside < allowed, "%s: false foreground %u px", format, outside);
    gst_buffer_unref (out);
    gst_harness_teardown (h);
  }
}
GST_END_TEST;

GST_START_TEST (test_refuses_other_formats)
{
  for (const gchar *format : { "GRAY8", "YUY2", "RGB16", "v210" }) {
    GstHarness *h = gst_harness_new ("bgsubtract");
    gchar *caps = g_strdup_printf ("video/x-raw,format=%s,width=320,height=240,framerate=30/1",
        format);
    gst_harness_set_src_caps_str (h, caps);
    g_free (caps);
    GstBuffer *buffer = gst_buffer_new_allocate (NULL, 320 * 240 * 4, NULL);
    fail_unless_equals_int (gst_harness_push (h, buffer), GST_FLOW_NOT_NEGOTIATED);
    gst_harness_teardown (h);
  }
}
GST_END_TEST;

static void
check_working_size (int in_w, int in_h, const gchar * props, guint want_w, guint want_h)
{
  gchar *desc = g_strdup_printf ("learn-frames=1 %s", props);
  GstHarness *h = harness_for (desc);
  g_free (desc);
  gchar *caps = mocap_test::bgr_caps (in_w, in_h);
  gst_harness_set_src_caps_str (h, caps);
  g_free (caps);
  GstBuffer *out;
  GstMocapSilhouetteMeta *meta = push_pull (h, make_bgr_frame (in_w, in_h, Box (), 0), &out);
  fail_unless (meta->mask.width == want_w && meta->mask.height == want_h,
      "%dx%d %s: mask %ux%u, wanted %ux%u", in_w, in_h, props, meta->mask.width,
      meta->mask.height, want_w, want_h);
  gst_buffer_unref (out);
  gst_harness_teardown (h);
}

GST_START_TEST (test_working_resolution)
{
  check_working_size (640, 480, "", 320, 240);
  check_working_size (1280, 720, "", 320, 180);
  check_working_size (200, 150, "", 200, 150);
  check_working_size (640, 480, "working-width=160", 160, 120);
  check_working_size (321, 241, "", 320, 240);
}
GST_END_TEST;

GST_START_TEST (test_resolution_change_relearns_and_warns)
{
  GstHarness *h = harness_320x240 ("learn-frames=2");
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  GstBuffer *out;
  for (guint i = 0; i < 3; i++)
    gst_buffer_unref (gst_harness_push_and_pull (h, make_bgr_frame (320, 240, Box (), i)));
  mocap_test::pop_messages (bus, GST_MESSAGE_ELEMENT);
  fail_unless_equals_int (mocap_test::pop_messages (bus, GST_MESSAGE_WARNING), 0);

  gchar *caps = mocap_test::bgr_caps (640, 480);
  gst_harness_set_src_caps_str (h, caps);
  g_free (caps);
  GstMocapSilhouetteMeta *meta = push_pull (h, make_bgr_frame (640, 480, Box (), 5), &out);
  fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_LEARNING);
  gst_buffer_unref (out);
  GstMessage *warning = NULL;
  fail_unless_equals_int (mocap_test::pop_messages (bus, GST_MESSAGE_WARNING, &warning), 1);
  GError *err = NULL;
  gst_message_parse_warning (warning, &err, NULL);
  fail_unless (strstr (err->message, "relearning") != NULL, "%s", err->message);
  g_error_free (err);
  gst_message_unref (warning);

  /* a format change at the same size keeps what was learnt */
  for (guint i = 0; i < 2; i++)
    gst_buffer_unref (gst_harness_push_and_pull (h, make_bgr_frame (640, 480, Box (), 6 + i)));
  gst_harness_set_src_caps_str (h,
      "video/x-raw,format=RGBx,width=640,height=480,framerate=30/1");
  GstBuffer *rgbx = gst_buffer_new_allocate (NULL, 640 * 480 * 4, NULL);
  gst_buffer_memset (rgbx, 0, 100, 640 * 480 * 4);
  meta = push_pull (h, rgbx, &out);
  fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_READY);
  gst_buffer_unref (out);
  fail_unless_equals_int (mocap_test::pop_messages (bus, GST_MESSAGE_WARNING), 0);

  gst_element_set_bus (h->element, NULL);
  gst_object_unref (bus);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_background_image)
{
  /* a picture of the empty scene: no learning frames needed */
  gchar *dir = g_dir_make_tmp ("bgsubtract-XXXXXX", NULL);
  gchar *path = g_build_filename (dir, "empty.ppm", NULL);
  {
    GstBuffer *bg = make_bgr_frame (320, 240, Box (), 1);
    GstMapInfo map;
    gst_buffer_map (bg, &map, GST_MAP_READ);
    std::string ppm = "P6\n320 240\n255\n";
    for (gsize i = 0; i < map.size; i += 3) {
      ppm += (char) map.data[i + 2];
      ppm += (char) map.data[i + 1];
      ppm += (char) map.data[i + 0];
    }
    gst_buffer_unmap (bg, &map);
    gst_buffer_unref (bg);
    fail_unless (g_file_set_contents (path, ppm.data (), (gssize) ppm.size (), NULL));
  }
  gchar *props = g_strdup_printf ("background-location=\"%s\"", path);
  GstHarness *h = harness_320x240 (props);
  g_free (props);
  GstBuffer *out;
  GstMocapSilhouetteMeta *meta = push_pull (h, make_bgr_frame (320, 240, kPerson, 3), &out);
  fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_READY);
  guint in, outside;
  mocap_test::count_mask (meta, kPerson, &in, &outside);
  fail_unless (in > 0.98 * kPerson.w * kPerson.h && outside < 20);
  gst_buffer_unref (out);
  gst_harness_teardown (h);
  g_unlink (path);
  g_rmdir (dir);
  g_free (path);
  g_free (dir);
}
GST_END_TEST;

static void
expect_start_error (const gchar * location, const gchar * expected_text)
{
  gchar *desc = g_strdup_printf ("videotestsrc num-buffers=2 ! bgsubtract "
      "background-location=\"%s\" ! fakesink", location);
  GstElement *pipeline = gst_parse_launch (desc, NULL);
  g_free (desc);
  fail_unless (pipeline != NULL);
  fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_PLAYING),
      GST_STATE_CHANGE_FAILURE);
  GstBus *bus = gst_element_get_bus (pipeline);
  GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  fail_unless (msg != NULL, "no error for %s", location);
  GError *err = NULL;
  gchar *debug = NULL;
  gst_message_parse_error (msg, &err, &debug);
  fail_unless (strstr (err->message, location) != NULL, "message names the file: %s",
      err->message);
  fail_unless (strstr (debug, expected_text) != NULL, "%s", debug);
  g_error_free (err);
  g_free (debug);
  gst_message_unref (msg);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pipeline);
}

GST_START_TEST (test_unreadable_background_is_an_error)
{
  expect_start_error ("/nonexistent/empty-scene.png", "no such file");
  gchar *path = g_build_filename (g_get_tmp_dir (), "bgsubtract-not-an-image.png", NULL);
  fail_unless (g_file_set_contents (path, "this is not a PNG", -1, NULL));
  expect_start_error (path, "not an image");
  g_unlink (path);
  g_free (path);
}
GST_END_TEST;

GST_START_TEST (test_relearn_signal)
{
  GstHarness *h = harness_320x240 ("learn-frames=2");
  GstBuffer *out;
  for (guint i = 0; i < 2; i++)
    gst_buffer_unref (gst_harness_push_and_pull (h, make_bgr_frame (320, 240, Box (), i)));
  GstMocapSilhouetteMeta *meta = push_pull (h, make_bgr_frame (320, 240, kPerson, 2), &out);
  fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_READY);
  gst_buffer_unref (out);

  g_signal_emit_by_name (h->element, "relearn");
  for (guint i = 0; i < 2; i++) {
    meta = push_pull (h, make_bgr_frame (320, 240, Box (), 10 + i), &out);
    fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_LEARNING);
    gst_buffer_unref (out);
  }
  meta = push_pull (h, make_bgr_frame (320, 240, kPerson, 20), &out);
  fail_unless_equals_int (meta->state, GST_MOCAP_SILHOUETTE_READY);
  gst_buffer_unref (out);
  gst_harness_teardown (h);
}
GST_END_TEST;

/* The pixel at (x, y) of a BGR buffer. */
static void
pixel_at (GstBuffer * buffer, int x, int y, guint8 bgr[3])
{
  GstMapInfo map;
  gst_buffer_map (buffer, &map, GST_MAP_READ);
  memcpy (bgr, map.data + (gsize) y * 960 + (gsize) x * 3, 3);
  gst_buffer_unmap (buffer, &map);
}

GST_START_TEST (test_output_modes)
{
  GstHarness *h = harness_320x240 ("learn-frames=2 output=mask");
  for (guint i = 0; i < 2; i++)
    gst_buffer_unref (gst_harness_push_and_pull (h, make_bgr_frame (320, 240, Box (), i)));
  GstBuffer *out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240, kPerson, 2));
  guint8 p[3];
  pixel_at (out, kPerson.x + 20, kPerson.y + 60, p);
  fail_unless (p[0] == 255 && p[1] == 255 && p[2] == 255);
  pixel_at (out, 20, 20, p);
  fail_unless (p[0] == 0 && p[1] == 0 && p[2] == 0);
  gst_buffer_unref (out);

  /* tint: the person changes colour, the rest stays as it was */
  g_object_set (h->element, "output", 2, NULL);
  GstBuffer *in = make_bgr_frame (320, 240, kPerson, 3);
  guint8 before_person[3], before_bg[3];
  pixel_at (in, kPerson.x + 20, kPerson.y + 60, before_person);
  pixel_at (in, 20, 20, before_bg);
  out = gst_harness_push_and_pull (h, in);
  pixel_at (out, kPerson.x + 20, kPerson.y + 60, p);
  fail_unless (p[0] > before_person[0] + 60, "tinted blue channel %u (was %u)", p[0],
      before_person[0]);
  pixel_at (out, 20, 20, p);
  fail_unless (memcmp (p, before_bg, 3) == 0);
  gst_buffer_unref (out);
  gst_harness_teardown (h);
}
GST_END_TEST;

/* A value for property `name` of `element`, parsed from `text` as gst-launch would. */
static void
property_value (GstElement * element, const gchar * name, const gchar * text, GValue * value)
{
  GParamSpec *pspec = g_object_class_find_property (G_OBJECT_GET_CLASS (element), name);
  fail_unless (pspec != NULL);
  g_value_init (value, pspec->value_type);
  fail_unless (gst_value_deserialize (value, text), "%s=%s", name, text);
}

GST_START_TEST (test_properties_while_playing)
{
  GstHarness *h = harness_320x240 ("learn-frames=2");
  const gchar *changes[][2] = { {"threshold", "2.0"}, {"output", "tint"}, {"min-area", "10"},
  {"adapt-rate", "0.2"}, {"shadow-min", "0.2"}
  };
  std::vector<GstHarnessThread *> threads;
  for (auto &change : changes) {
    GValue value = G_VALUE_INIT;
    property_value (h->element, change[0], change[1], &value);
    threads.push_back (gst_harness_stress_property_start_full (h, change[0], &value, 100));
    g_value_unset (&value);
  }
  for (guint i = 0; i < 40; i++) {
    GstBuffer *out = gst_harness_push_and_pull (h, make_bgr_frame (320, 240,
            i % 2 ? kPerson : Box (), i));
    fail_unless (gst_buffer_get_mocap_silhouette_meta (out) != NULL);
    gst_buffer_unref (out);
  }
  for (GstHarnessThread *t : threads)
    gst_harness_stress_thread_stop (t);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_empty_and_short_buffers)
{
  for (gsize size : { (gsize) 0, (gsize) 1000 }) {
    GstHarness *h = harness_320x240 ("");
    GstBus *bus = gst_bus_new ();
    gst_element_set_bus (h->element, bus);
    GstBuffer *buffer = size ? gst_buffer_new_allocate (NULL, size, NULL) : gst_buffer_new ();
    fail_unless_equals_int (gst_harness_push (h, buffer), GST_FLOW_ERROR);
    GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    fail_unless (msg != NULL);
    GError *err = NULL;
    gst_message_parse_error (msg, &err, NULL);
    fail_unless (strstr (err->message, "bytes") != NULL, "%s", err->message);
    g_error_free (err);
    gst_message_unref (msg);
    gst_element_set_bus (h->element, NULL);
    gst_object_unref (bus);
    gst_harness_teardown (h);
  }
}
GST_END_TEST;

GST_START_TEST (test_states_cycle)
{
  GstElement *pipeline = gst_parse_launch ("videotestsrc is-live=false ! bgsubtract "
      "learn-frames=2 ! fakesink sync=false", NULL);
  fail_unless (pipeline != NULL);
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
bgsubtract_suite (void)
{
  Suite *s = suite_create ("bgsubtract");
  TCase *tc = tcase_create ("general");
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_learns_then_finds_the_person);
  tcase_add_test (tc, test_every_format);
  tcase_add_test (tc, test_refuses_other_formats);
  tcase_add_test (tc, test_working_resolution);
  tcase_add_test (tc, test_resolution_change_relearns_and_warns);
  tcase_add_test (tc, test_background_image);
  tcase_add_test (tc, test_unreadable_background_is_an_error);
  tcase_add_test (tc, test_relearn_signal);
  tcase_add_test (tc, test_output_modes);
  tcase_add_test (tc, test_properties_while_playing);
  tcase_add_test (tc, test_empty_and_short_buffers);
  tcase_add_test (tc, test_states_cycle);
  return s;
}

GST_CHECK_MAIN (bgsubtract);

/* Pipelines through bgsubtract ! silpyramid: videotestsrc, and the bundled real video.
 * Any ERROR or WARNING fails the test.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/check/gstcheck.h>

#include <string>

#include "gst/mocap/mocapmeta.h"

namespace {

struct Stats {
  guint frames = 0;
  guint ready = 0;            /* frames whose silhouette is past learning */
  guint with_levels = 0;      /* frames with a person in the pyramid */
  guint several_blobs = 0;    /* frames where several people were seen */
  gdouble max_foreground = 0;
  gdouble sum_foreground = 0;
  guint last_width = 0;
};

GstPadProbeReturn
collect (GstPad * pad, GstPadProbeInfo * info, gpointer data)
{
  Stats *stats = (Stats *) data;
  GstBuffer *buffer = GST_PAD_PROBE_INFO_BUFFER (info);
  GstMocapSilhouetteMeta *sil = gst_buffer_get_mocap_silhouette_meta (buffer);
  GstMocapPyramidMeta *pyr = gst_buffer_get_mocap_pyramid_meta (buffer);
  fail_unless (sil != NULL && pyr != NULL, "frame %u lost its metas", stats->frames);
  stats->frames++;
  if (sil->state == GST_MOCAP_SILHOUETTE_READY) {
    stats->ready++;
    stats->max_foreground = MAX (stats->max_foreground, sil->foreground_fraction);
    stats->sum_foreground += sil->foreground_fraction;
    stats->several_blobs += sil->n_blobs >= 2;
  }
  stats->with_levels += pyr->n_levels > 0;
  GstCaps *caps = gst_pad_get_current_caps (pad);
  gst_structure_get_int (gst_caps_get_structure (caps, 0), "width", (gint *) & stats->last_width);
  gst_caps_unref (caps);
  return GST_PAD_PROBE_OK;
}

/* Runs `description` (its sink named "sink") to EOS; fails on any error or warning. */
Stats
run (const std::string & description)
{
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (description.c_str (), &error);
  fail_unless (pipeline != NULL, "%s: %s", description.c_str (), error ? error->message : "");
  Stats stats;
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstPad *pad = gst_element_get_static_pad (sink, "sink");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, collect, &stats, NULL);
  gst_object_unref (pad);
  gst_object_unref (sink);

  fail_unless (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  GstBus *bus = gst_element_get_bus (pipeline);
  GstMessage *msg = gst_bus_timed_pop_filtered (bus, 120 * GST_SECOND,
      (GstMessageType) (GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING));
  fail_unless (msg != NULL, "timeout");
  if (GST_MESSAGE_TYPE (msg) != GST_MESSAGE_EOS) {
    GError *err = NULL;
    gchar *debug = NULL;
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR)
      gst_message_parse_error (msg, &err, &debug);
    else
      gst_message_parse_warning (msg, &err, &debug);
    fail ("%s: %s (%s)", GST_MESSAGE_TYPE_NAME (msg), err->message, debug);
  }
  gst_message_unref (msg);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pipeline);
  return stats;
}

std::string
video_part (int part)
{
  const gchar *dir = g_getenv ("MOCAP_DATA_DIR");
  fail_unless (dir != NULL, "MOCAP_DATA_DIR is not set");
  gchar *path = g_strdup_printf ("%s/scenes/vtest/vtest_part%d.avi", dir, part);
  fail_unless (g_file_test (path, G_FILE_TEST_EXISTS), "%s is missing", path);
  std::string s = path;
  g_free (path);
  return s;
}

}  // namespace

GST_START_TEST (test_videotestsrc_ball)
{
  /* a white ball moving over black: found once learnt, in every frame */
  const Stats s = run ("videotestsrc pattern=ball num-buffers=60 ! "
      "video/x-raw,width=320,height=240 ! bgsubtract learn-frames=10 min-area=20 ! "
      "silpyramid ! fakesink name=sink");
  fail_unless_equals_int (s.frames, 60);
  fail_unless_equals_int (s.ready, 50);
  fail_unless (s.with_levels >= 49, "ball found in %u of 50 frames", s.with_levels);
  fail_unless (s.max_foreground < 0.05, "foreground %.3f", s.max_foreground);
}
GST_END_TEST;

GST_START_TEST (test_real_video)
{
  /* The bundled street scene: pedestrians all the time, no empty frame to learn from. The
   * median learning must still give a background in which the walkers are found. */
  const Stats s = run ("filesrc location=\"" + video_part (3) + "\" ! decodebin ! "
      "videoconvert ! bgsubtract learn-frames=20 min-area=30 ! silpyramid ! "
      "fakesink name=sink");
  fail_unless_equals_int (s.frames, 45);
  fail_unless_equals_int (s.ready, 25);
  fail_unless_equals_int (s.with_levels, 25);
  fail_unless (s.several_blobs >= 20, "several people in %u of 25 frames", s.several_blobs);
  const double mean = s.sum_foreground / s.ready;
  /* the walkers cover about 1-3 % of the frame; far more would be a broken background */
  fail_unless (mean > 0.003 && s.max_foreground < 0.08, "foreground mean %.4f max %.4f", mean,
      s.max_foreground);
}
GST_END_TEST;

GST_START_TEST (test_real_video_texture_stays_with_the_people)
{
  /* bgsubtract's texture test only extends what colour found (a head of the background's
   * colour): on the street it adds the walkers' missed legs and heads (x1.31 of the mask, on
   * 2026-12-18), never a region of its own. An over-eager test fails here: with its 3x3
   * majority vote made a dilation, the mask is x2.2. */
  const std::string source = "filesrc location=\"" + video_part (3) + "\" ! decodebin ! "
      "videoconvert ! ";
  const Stats colour = run (source + "bgsubtract learn-frames=20 min-area=30 "
      "texture-threshold=0 ! silpyramid ! fakesink name=sink");
  const Stats texture = run (source + "bgsubtract learn-frames=20 min-area=30 ! silpyramid ! "
      "fakesink name=sink");
  fail_unless_equals_int (texture.ready, colour.ready);
  const double ratio = texture.sum_foreground / colour.sum_foreground;
  g_print ("real video: foreground %.4f by colour, %.4f with texture (x%.2f)\n",
      colour.sum_foreground / colour.ready, texture.sum_foreground / texture.ready, ratio);
  fail_unless (ratio >= 1.0 && ratio < 1.6, "the texture test made the mask x%.2f", ratio);
  fail_unless_equals_int (texture.with_levels, colour.with_levels);
}
GST_END_TEST;

GST_START_TEST (test_metas_survive_rescale_and_convert)
{
  const Stats s = run ("videotestsrc pattern=ball num-buffers=20 ! "
      "video/x-raw,format=I420,width=640,height=480 ! bgsubtract learn-frames=5 ! "
      "silpyramid ! videoscale ! video/x-raw,width=160,height=120 ! videoconvert ! "
      "video/x-raw,format=RGBA ! fakesink name=sink");
  fail_unless_equals_int (s.frames, 20);
  fail_unless_equals_int (s.last_width, 160);
  fail_unless (s.with_levels >= 14);
}
GST_END_TEST;

static Suite *
foundation_suite (void)
{
  Suite *s = suite_create ("pipelines-foundation");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 300);
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_videotestsrc_ball);
  tcase_add_test (tc, test_real_video);
  tcase_add_test (tc, test_real_video_texture_stays_with_the_people);
  tcase_add_test (tc, test_metas_survive_rescale_and_convert);
  return s;
}

GST_CHECK_MAIN (foundation);

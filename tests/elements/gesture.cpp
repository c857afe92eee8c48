/* gesture: the moves of mocapsrc's clips as bus messages and metas; switches; errors.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/app/gstappsink.h>

#include <string>
#include <vector>

#include "gst/mocap/mocapmeta.h"

namespace {

const char *const kMoves[] = {
  "transfigure", "crouch", "sidestep-left", "sidestep-right", "swing-right-arm",
  "raise-lower-arms",
};

std::string
clip (const std::string & name)
{
  const gchar *dir = g_getenv ("MOCAP_DATA_DIR");
  fail_unless (dir != NULL, "MOCAP_DATA_DIR is not set");
  return std::string (dir) + "/motions/moves/" + name + ".bvh";
}

/* Small frames at 15 fps keep the rendering quick; the recogniser does not mind. */
std::string
source (const std::string & name, const std::string & extra = "")
{
  return "mocapsrc motion=\"" + clip (name) + "\" " + extra +
      " ! video/x-raw,width=160,height=120,framerate=15/1";
}

struct Run {
  std::vector<GstStructure *> gestures;   /* the "gesture" messages, in order */
  std::vector<GstSample *> samples;       /* with an appsink named "sink" */
  GstMessage *error = NULL;
  GstElement *gesture = NULL;   /* the element named "gesture", if any */
  ~Run () {
    for (GstStructure *s : gestures)
      gst_structure_free (s);
    for (GstSample *s : samples)
      gst_sample_unref (s);
    if (error)
      gst_message_unref (error);
    if (gesture)
      gst_object_unref (gesture);
  }
  GstBuffer *buffer (size_t i) const { return gst_sample_get_buffer (samples[i]); }
};

void
take_gesture (Run & out, GstMessage * message)
{
  const GstStructure *s = gst_message_get_structure (message);
  if (s && gst_structure_has_name (s, "gesture")) {
    fail_unless (out.gesture == NULL || GST_MESSAGE_SRC (message) == GST_OBJECT (out.gesture),
        "a gesture message from %s", GST_MESSAGE_SRC_NAME (message));
    out.gestures.push_back (gst_structure_copy (s));
  }
}

/* Runs `description` to EOS or an error, collecting gesture messages (and, when it ends in an
 * appsink named "sink", every sample). */
void
run (const std::string & description, Run & out)
{
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (description.c_str (), &error);
  fail_unless (pipeline != NULL, "%s: %s", description.c_str (), error ? error->message : "");
  out.gesture = gst_bin_get_by_name (GST_BIN (pipeline), "gesture");
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstBus *bus = gst_element_get_bus (pipeline);
  fail_unless (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  if (sink && GST_IS_APP_SINK (sink)) {
    while (GstSample * sample = gst_app_sink_pull_sample (GST_APP_SINK (sink)))
      out.samples.push_back (sample);
  }
  /* Element messages are posted before the EOS they precede reaches the sink. */
  for (;;) {
    GstMessage *m = gst_bus_timed_pop_filtered (bus, 120 * GST_SECOND,
        (GstMessageType) (GST_MESSAGE_ELEMENT | GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
    fail_unless (m != NULL, "%s: neither EOS nor an error", description.c_str ());
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT) {
      take_gesture (out, m);
      gst_message_unref (m);
      continue;
    }
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR)
      out.error = m;
    else
      gst_message_unref (m);
    break;
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  if (sink)
    gst_object_unref (sink);
  gst_object_unref (pipeline);
}

std::string
error_text (GstMessage * message)
{
  GError *err = NULL;
  gchar *debug = NULL;
  gst_message_parse_error (message, &err, &debug);
  const std::string text = std::string (err->message) + " " + (debug ? debug : "");
  g_error_free (err);
  g_free (debug);
  return text;
}

guint64
field (const GstStructure * s, const char *name)
{
  guint64 v = 0;
  fail_unless (gst_structure_get_uint64 (s, name, &v), "no guint64 %s in %" GST_PTR_FORMAT,
      name, s);
  return v;
}

/* A message's fields, as the doc block lists them. */
void
check_fields (const GstStructure * s, const char *move)
{
  fail_unless_equals_string (gst_structure_get_string (s, "name"), move);
  gdouble confidence = -1;
  fail_unless (gst_structure_get_double (s, "confidence", &confidence));
  fail_unless (confidence >= 0.6 && confidence <= 1.0, "%s: confidence %f", move, confidence);
  const guint64 start = field (s, "start"), timestamp = field (s, "timestamp");
  fail_unless (start < timestamp, "%s: start %" GST_TIME_FORMAT " after %" GST_TIME_FORMAT,
      move, GST_TIME_ARGS (start), GST_TIME_ARGS (timestamp));
  fail_unless (timestamp - start < 2 * GST_SECOND);
  /* a stream from 0 at rate 1: stream and running time are the timestamps */
  fail_unless_equals_uint64 (field (s, "stream-time"), timestamp);
  fail_unless_equals_uint64 (field (s, "running-time"), timestamp);
  const guint64 duration = field (s, "duration");
  fail_unless (duration >= GST_SECOND / 15 - 1 && duration <= GST_SECOND / 15 + 1);
  /* the start and the end are frames' timestamps (at 15 fps) */
  for (guint64 t : {start, timestamp})
    fail_unless_equals_uint64 (gst_util_uint64_scale (gst_util_uint64_scale_round (t, 15,
                GST_SECOND), GST_SECOND, 15), t);
}

}  // namespace

GST_START_TEST (test_each_move_clip_posts_its_move)
{
  for (const char *move : kMoves) {
    Run r;
    run (source (move) + " ! gesture name=gesture pose=truth ! fakesink sync=false", r);
    fail_unless (r.error == NULL, "%s: %s", move, r.error ? error_text (r.error).c_str () : "");
    fail_unless (r.gestures.size () == 1, "%s: %zu gesture messages", move, r.gestures.size ());
    check_fields (r.gestures[0], move);
  }
}
GST_END_TEST;

GST_START_TEST (test_all_moves_in_order)
{
  Run r;
  run (source ("all-moves") + " ! gesture name=gesture pose=truth ! fakesink sync=false", r);
  fail_unless (r.error == NULL);
  fail_unless_equals_int (r.gestures.size (), G_N_ELEMENTS (kMoves));
  guint64 previous_end = 0;
  for (size_t i = 0; i < r.gestures.size (); i++) {
    check_fields (r.gestures[i], kMoves[i]);
    fail_unless (field (r.gestures[i], "start") > previous_end);
    previous_end = field (r.gestures[i], "timestamp");
  }
}
GST_END_TEST;

/* Every buffer carries a gesture meta: what was recognised there, and the last move so far. */
GST_START_TEST (test_meta_on_every_buffer)
{
  Run r;
  run (source ("crouch") + " ! gesture name=gesture pose=truth ! "
      "appsink name=sink sync=false", r);
  fail_unless (r.error == NULL);
  fail_unless (r.samples.size () > 30);
  fail_unless_equals_int (r.gestures.size (), 1);
  int recognised_at = -1;
  for (size_t i = 0; i < r.samples.size (); i++) {
    GstBuffer *b = r.buffer (i);
    GstMocapGestureMeta *meta = gst_buffer_get_mocap_gesture_meta (b);
    fail_unless (meta != NULL, "buffer %zu has no gesture meta", i);
    fail_unless (gst_buffer_get_mocap_pose_meta (b, TRUE) != NULL);
    if (meta->n_recognised > 0) {
      fail_unless (recognised_at < 0, "recognised twice");
      recognised_at = (int) i;
      fail_unless_equals_int (meta->n_recognised, 1);
      fail_unless_equals_string (meta->recognised[0].name, "crouch");
      fail_unless_equals_uint64 (meta->recognised[0].end, GST_BUFFER_PTS (b));
      fail_unless_equals_uint64 (meta->recognised[0].start, field (r.gestures[0], "start"));
      fail_unless_equals_uint64 (field (r.gestures[0], "timestamp"), GST_BUFFER_PTS (b));
      fail_unless (meta->recognised[0].confidence > 0.5f);
    }
    fail_unless (meta->has_last == (recognised_at >= 0), "buffer %zu", i);
    if (meta->has_last)
      fail_unless_equals_string (meta->last.name, "crouch");
  }
  fail_unless (recognised_at > 0);
}
GST_END_TEST;

GST_START_TEST (test_post_messages_off)
{
  Run r;
  run (source ("raise-lower-arms") + " ! gesture name=gesture pose=truth post-messages=false ! "
      "appsink name=sink sync=false", r);
  fail_unless (r.error == NULL);
  fail_unless_equals_int (r.gestures.size (), 0);
  /* the meta still says it */
  int recognised = 0;
  for (size_t i = 0; i < r.samples.size (); i++)
    recognised += gst_buffer_get_mocap_gesture_meta (r.buffer (i))->n_recognised;
  fail_unless_equals_int (recognised, 1);
}
GST_END_TEST;

/* mocapsrc's lead-in has nobody in view (truth lost): no trouble, and the move starts after it. */
GST_START_TEST (test_lead_in)
{
  Run r;
  run (source ("swing-right-arm", "lead-in=1") + " ! gesture name=gesture pose=truth ! "
      "fakesink sync=false", r);
  fail_unless (r.error == NULL);
  fail_unless_equals_int (r.gestures.size (), 1);
  check_fields (r.gestures[0], "swing-right-arm");
  fail_unless (field (r.gestures[0], "start") > GST_SECOND);
}
GST_END_TEST;

/* Without the pose asked for: an error naming the element to put upstream. */
GST_START_TEST (test_missing_pose)
{
  struct {
    const char *pipeline, *expected, *also;
  } cases[] = {
    {"videotestsrc num-buffers=3 ! video/x-raw,width=160,height=120 ! gesture ! fakesink",
        "treefilter", NULL},
    {"videotestsrc num-buffers=3 ! video/x-raw,width=160,height=120 ! gesture pose=truth ! "
          "fakesink", "mocapsrc", NULL},
    {"mocapsrc num-buffers=3 ! video/x-raw,width=160,height=120 ! gesture ! fakesink",
        "treefilter", "only mocapsrc's ground truth"},
  };
  for (const auto & c : cases) {
    Run r;
    run (c.pipeline, r);
    fail_unless (r.error != NULL, "no error for %s", c.pipeline);
    const std::string text = error_text (r.error);
    fail_unless (text.find (c.expected) != std::string::npos, "%s: \"%s\" lacks \"%s\"",
        c.pipeline, text.c_str (), c.expected);
    if (c.also)
      fail_unless (text.find (c.also) != std::string::npos, "%s: \"%s\" lacks \"%s\"",
          c.pipeline, text.c_str (), c.also);
  }
}
GST_END_TEST;

GST_START_TEST (test_properties)
{
  GstElement *gesture = gst_element_factory_make ("gesture", NULL);
  fail_unless (gesture != NULL);
  gint pose = -1;
  gboolean post = FALSE;
  g_object_get (gesture, "pose", &pose, "post-messages", &post, NULL);
  fail_unless_equals_int (pose, 0);     /* estimate */
  fail_unless (post);
  gst_util_set_object_arg (G_OBJECT (gesture), "pose", "truth");
  g_object_set (gesture, "post-messages", FALSE, NULL);
  g_object_get (gesture, "pose", &pose, "post-messages", &post, NULL);
  fail_unless_equals_int (pose, 1);
  fail_unless (!post);
  gst_object_unref (gesture);
}
GST_END_TEST;

/* Buffers pushed by hand: lost poses give an empty meta; untimed buffers are timed by the rate. */
GST_START_TEST (test_harness_lost_and_untimed)
{
  GstHarness *h = gst_harness_new_parse ("gesture pose=truth");
  gst_harness_set_src_caps_str (h, "video/x-raw,format=GRAY8,width=16,height=16,framerate=25/1");
  for (int i = 0; i < 5; i++) {
    GstBuffer *in = gst_buffer_new_allocate (NULL, 16 * 16, NULL);
    GstMocapPoseMeta *pose = gst_buffer_add_mocap_pose_meta (in);
    pose->ground_truth = TRUE;
    pose->state = GST_MOCAP_TRACKING_LOST;
    if (i < 2)
      GST_BUFFER_PTS (in) = i * GST_SECOND / 25;
    GstBuffer *out = gst_harness_push_and_pull (h, in);
    fail_unless (out != NULL);
    GstMocapGestureMeta *meta = gst_buffer_get_mocap_gesture_meta (out);
    fail_unless (meta != NULL);
    fail_unless_equals_int (meta->n_recognised, 0);
    fail_unless (!meta->has_last);
    gst_buffer_unref (out);
  }
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_states_cycle)
{
  const std::string desc = source ("crouch", "loop=true") +
      " ! gesture pose=truth ! fakesink sync=false";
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
gesture_suite (void)
{
  Suite *s = suite_create ("gesture");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 300);
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_each_move_clip_posts_its_move);
  tcase_add_test (tc, test_all_moves_in_order);
  tcase_add_test (tc, test_meta_on_every_buffer);
  tcase_add_test (tc, test_post_messages_off);
  tcase_add_test (tc, test_lead_in);
  tcase_add_test (tc, test_missing_pose);
  tcase_add_test (tc, test_properties);
  tcase_add_test (tc, test_harness_lost_and_untimed);
  tcase_add_test (tc, test_states_cycle);
  return s;
}

GST_CHECK_MAIN (gesture);

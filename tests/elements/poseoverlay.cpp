/* poseoverlay: every mode draws on the body and near it, at any size and format, lined up after
 * a rescale; a lost track shows only the text; missing metas and unknown bodies; states.
 *
 * The reference for "where the body is": mocapsrc renders the same frame over a black and over
 * a white background; the pixels that agree are the body's.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
/* OpenCV first: gstcheck's macros (fail, ...) clash with the C++ library headers it pulls in */
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/app/gstappsink.h>
#include <gst/video/video.h>

#include "gst/mocap/mocapmeta.h"

namespace {

std::string
data_path (const char *relative)
{
  const gchar *dir = g_getenv ("MOCAP_DATA_DIR");
  fail_unless (dir != NULL, "MOCAP_DATA_DIR is not set");
  return std::string (dir) + "/" + relative;
}

/* mocapsrc playing the forward jump (13_32): a short clip, quick to load. */
std::string
source (const std::string & properties = "")
{
  return "mocapsrc motion=\"" + data_path ("motions/cmu/13_32.bvh") + "\" " + properties;
}

struct Run {
  std::vector<GstSample *> samples;
  GstMessage *error = NULL;
  std::vector<std::string> warnings;
  ~Run () {
    for (GstSample *s : samples)
      gst_sample_unref (s);
    if (error)
      gst_message_unref (error);
  }
  GstBuffer *buffer (size_t i) const { return gst_sample_get_buffer (samples[i]); }
  /* Sample i as an RGB image (the pipelines end in format=RGB). */
  cv::Mat rgb (size_t i) const {
    GstVideoInfo info;
    fail_unless (gst_video_info_from_caps (&info, gst_sample_get_caps (samples[i])));
    fail_unless (GST_VIDEO_INFO_FORMAT (&info) == GST_VIDEO_FORMAT_RGB);
    GstMapInfo map;
    fail_unless (gst_buffer_map (buffer (i), &map, GST_MAP_READ));
    cv::Mat out = cv::Mat (info.height, info.width, CV_8UC3, map.data, info.stride[0]).clone ();
    gst_buffer_unmap (buffer (i), &map);
    return out;
  }
};

std::string
message_text (GstMessage * msg)
{
  GError *err = NULL;
  gchar *debug = NULL;
  if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR)
    gst_message_parse_error (msg, &err, &debug);
  else
    gst_message_parse_warning (msg, &err, &debug);
  const std::string text = std::string (err->message) + " " + (debug ? debug : "");
  g_error_free (err);
  g_free (debug);
  return text;
}

/* Moves the errors and warnings now on `bus` into `out`; TRUE if there was an error. */
bool
collect_messages (GstBus * bus, Run & out)
{
  bool failed = false;
  GstMessage *msg;
  while ((msg = gst_bus_pop_filtered (bus,
              (GstMessageType) (GST_MESSAGE_ERROR | GST_MESSAGE_WARNING)))) {
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
      failed = true;
      if (!out.error) {
        out.error = msg;
        continue;
      }
    } else {
      out.warnings.push_back (message_text (msg));
    }
    gst_message_unref (msg);
  }
  return failed;
}

/* Runs "<description> ! appsink" to EOS or an error (after which no EOS comes), collecting
 * every sample and the bus's errors and warnings. */
void
run (const std::string & description, Run & out)
{
  const std::string desc = description + " ! appsink name=sink sync=false";
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (desc.c_str (), &error);
  fail_unless (pipeline != NULL && error == NULL, "%s: %s", desc.c_str (),
      error ? error->message : "");
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstBus *bus = gst_element_get_bus (pipeline);
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE) {
    while (true) {
      GstSample *sample = gst_app_sink_try_pull_sample (GST_APP_SINK (sink), GST_SECOND / 20);
      if (sample)
        out.samples.push_back (sample);
      else if (gst_app_sink_is_eos (GST_APP_SINK (sink)) || collect_messages (bus, out))
        break;
    }
  }
  collect_messages (bus, out);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
}

void
run_ok (const std::string & description, Run & out, size_t frames)
{
  run (description, out);
  fail_unless (out.error == NULL, "%s: %s", description.c_str (),
      out.error ? message_text (out.error).c_str () : "");
  fail_unless_equals_int (out.samples.size (), frames);
}

const char *const TO_RGB = " ! videoconvert ! video/x-raw,format=RGB";

/* The body's pixels in the last of `frames` frames of `caps` (mocapsrc's own size). */
cv::Mat
body_mask (const std::string & size_caps, size_t frames, const std::string & properties = "")
{
  Run black, white;
  const std::string n = "num-buffers=" + std::to_string (frames) + " " + properties;
  run_ok (source ("background=black " + n) + " ! " + size_caps + TO_RGB, black, frames);
  run_ok (source ("background=white " + n) + " ! " + size_caps + TO_RGB, white, frames);
  cv::Mat diff;
  cv::absdiff (black.rgb (frames - 1), white.rgb (frames - 1), diff);
  cv::Mat body;
  cv::cvtColor (diff, body, cv::COLOR_RGB2GRAY);
  return body == 0;
}

/* Pixels where two frames differ. */
cv::Mat
changed (const cv::Mat & a, const cv::Mat & b)
{
  cv::Mat diff;
  cv::absdiff (a, b, diff);
  cv::Mat any = cv::Mat::zeros (a.size (), CV_8U);
  std::vector<cv::Mat> channels;
  cv::split (diff, channels);
  for (const cv::Mat & c : channels)
    any |= c > 0;
  return any;
}

cv::Mat
grown (const cv::Mat & mask, int pixels)
{
  cv::Mat out;
  cv::dilate (mask, out, cv::getStructuringElement (cv::MORPH_ELLIPSE,
          cv::Size (2 * pixels + 1, 2 * pixels + 1)));
  return out;
}

int
count_outside (const cv::Mat & mask, const cv::Mat & region)
{
  cv::Mat outside = mask.clone ();
  outside.setTo (0, region);
  return cv::countNonZero (outside);
}

int
count_inside (const cv::Mat & mask, const cv::Mat & region)
{
  cv::Mat both;
  cv::bitwise_and (mask, region, both);
  return cv::countNonZero (both);
}

/* The overlay of `mode` and the same frames without it, and where they differ. */
struct Overlaid {
  Run with, without;
  cv::Mat painted;              /* in the last frame */
};

void
overlay (const std::string & head, const std::string & overlay_props, size_t frames,
    Overlaid & out)
{
  run_ok (head + " ! poseoverlay " + overlay_props + TO_RGB, out.with, frames);
  run_ok (head + TO_RGB, out.without, frames);
  out.painted = changed (out.with.rgb (frames - 1), out.without.rgb (frames - 1));
}

struct Config {
  const char *caps;             /* what follows mocapsrc: caps, maybe a videoscale */
  int width, height;
  int slack;                    /* px by which a changed pixel may be off the body's mask */
};

/* Small frames, packed and planar, even and odd. mocapsrc itself gives good frames only at
 * widths that are multiples of 4 (at others its frames come out black), so the odd size comes
 * through videoscale, and the body's mask then loses its interpolated edge. 4:2:0 chroma and
 * videoconvert's chroma interpolation spread a change by up to two pixels. */
const Config kConfigs[] = {
  {"video/x-raw,width=160,height=120,format=BGRx", 160, 120, 1},
  {"video/x-raw,width=320,height=240,format=I420", 320, 240, 3},
  {"video/x-raw,width=320,height=240,format=NV12 ! videoscale ! "
        "video/x-raw,width=161,height=121", 161, 121, 5},
};
constexpr size_t kFrames = 3;

}  // namespace

/* The mesh covers the body and stays on it. */
GST_START_TEST (test_mesh_on_the_body)
{
  for (const Config & c : kConfigs) {
    const cv::Mat body = body_mask (c.caps, kFrames);
    Overlaid o;
    overlay (source ("num-buffers=3") + " ! " + c.caps, "pose=truth mode=mesh show-text=false",
        kFrames, o);
    const int on_body = count_inside (o.painted, body), total = cv::countNonZero (body);
    fail_unless (on_body >= 0.95 * total, "%s: %d of %d body pixels painted", c.caps, on_body,
        total);
    const int stray = count_outside (o.painted, grown (body, c.slack));
    fail_unless (stray == 0, "%s: %d pixels painted away from the body", c.caps, stray);
  }
}
GST_END_TEST;

/* Bones and dots near the body, and every joint's pixel painted. */
GST_START_TEST (test_skeleton_on_the_joints)
{
  for (const Config & c : kConfigs) {
    const cv::Mat body = body_mask (c.caps, kFrames);
    Overlaid o;
    overlay (source ("num-buffers=3") + " ! " + c.caps,
        "pose=truth mode=skeleton show-text=false", kFrames, o);
    fail_unless (count_inside (o.painted, body) > cv::countNonZero (body) / 10, "%s", c.caps);
    const int stray = count_outside (o.painted, grown (body, 3 + c.slack));
    fail_unless (stray == 0, "%s: %d pixels painted away from the body", c.caps, stray);
    const GstMocapPoseMeta *m = gst_buffer_get_mocap_pose_meta (o.with.buffer (kFrames - 1),
        TRUE);
    fail_unless (m != NULL);
    for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
      const int x = (int) std::lround (m->joints_2d[j][0]), y = (int) std::lround (m->joints_2d[j][1]);
      fail_unless (o.painted.at<guint8> (y, x), "%s: joint %s at (%d, %d) not painted", c.caps,
          gst_mocap_joint_get_name (j), x, y);
    }
  }
}
GST_END_TEST;

/* Observed against model: both silhouettes coloured, nothing far from the person. The same
 * with the mesh and the skeleton (all). */
GST_START_TEST (test_silhouette_and_all)
{
  const Config & c = kConfigs[1];
  /* the person steps in after 10 frames of background, which bgsubtract learns */
  const size_t frames = 14;
  const std::string head = source ("num-buffers=14 lead-in=0.34") + " ! " + c.caps +
      " ! bgsubtract learn-frames=8";
  const cv::Mat body = body_mask (std::string (c.caps), 4);
  for (const char *mode : {"silhouette", "all"}) {
    Overlaid o;
    overlay (head, std::string ("pose=truth show-text=false mode=") + mode, frames, o);
    fail_unless (o.with.warnings.empty (), "%s: %s", mode,
        o.with.warnings.empty () ? "" : o.with.warnings[0].c_str ());
    const GstMocapSilhouetteMeta *s =
        gst_buffer_get_mocap_silhouette_meta (o.with.buffer (frames - 1));
    fail_unless (s && s->state == GST_MOCAP_SILHOUETTE_READY && s->person.width > 0);
    const int total = cv::countNonZero (body), on_body = count_inside (o.painted, body);
    fail_unless (on_body >= 0.95 * total, "%s: %d of %d body pixels painted", mode, on_body,
        total);
    /* what bgsubtract sees beyond the model: its mask is at 320 px and cleaned (closed) */
    const int stray = count_outside (o.painted, grown (body, 6 + c.slack));
    fail_unless (stray <= total / 50, "%s: %d pixels painted away from the body", mode, stray);
  }
}
GST_END_TEST;

/* mocapsrc at 640x480, scaled to 320x240 before the overlay: the mesh still covers the body
 * as rendered at 320x240, and the skeleton the scaled 2D joints. The camera is not the default
 * one (another focal length, off-centre, tilted), so only a projection fitted to the pose
 * itself lines up. */
GST_START_TEST (test_aligned_after_videoscale)
{
  const std::string camera = "focal-length=360 camera-lateral=400 camera-tilt=6 ";
  const std::string scaled = source (camera + "num-buffers=3") +
      " ! video/x-raw,width=640,height=480 ! videoscale ! video/x-raw,width=320,height=240";
  const cv::Mat body = body_mask ("video/x-raw,width=320,height=240", kFrames, camera);
  Overlaid mesh;
  overlay (scaled, "pose=truth mode=mesh show-text=false", kFrames, mesh);
  const int total = cv::countNonZero (body), on_body = count_inside (mesh.painted, body);
  fail_unless (on_body >= 0.95 * total, "%d of %d body pixels painted", on_body, total);
  fail_unless (count_outside (mesh.painted, grown (body, 1)) == 0);

  Overlaid skeleton;
  overlay (scaled, "pose=truth mode=skeleton show-text=false", kFrames, skeleton);
  const GstMocapPoseMeta *m = gst_buffer_get_mocap_pose_meta (skeleton.with.buffer (2), TRUE);
  fail_unless (m->frame_width == 320);
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    const int x = (int) std::lround (m->joints_2d[j][0]), y = (int) std::lround (m->joints_2d[j][1]);
    fail_unless (skeleton.painted.at<guint8> (y, x), "joint %s at (%d, %d) not painted",
        gst_mocap_joint_get_name (j), x, y);
  }
  fail_unless (count_outside (skeleton.painted, grown (body, 4)) == 0);
}
GST_END_TEST;

/* The lead-in's truth is lost: no body, only the panel in the top-left corner, saying so. */
GST_START_TEST (test_lost_shows_only_the_text)
{
  for (const Config & c : kConfigs) {
    Overlaid o;
    overlay (source ("num-buffers=3 lead-in=1") + " ! " + c.caps, "pose=truth mode=all",
        kFrames, o);
    const GstMocapPoseMeta *m = gst_buffer_get_mocap_pose_meta (o.with.buffer (2), TRUE);
    fail_unless (m->state == GST_MOCAP_TRACKING_LOST);
    const cv::Rect text_area (0, 0, c.width / 2, c.height / 4);
    cv::Mat area = cv::Mat::zeros (o.painted.size (), CV_8U);
    area (text_area).setTo (255);
    const int painted = cv::countNonZero (o.painted);
    fail_unless (painted > 50, "%s: only %d pixels of text", c.caps, painted);
    fail_unless (count_outside (o.painted, area) == 0, "%s: painted outside the text", c.caps);
    /* without the text: nothing at all */
    Overlaid quiet;
    overlay (source ("num-buffers=3 lead-in=1") + " ! " + c.caps,
        "pose=truth mode=all show-text=false", kFrames, quiet);
    fail_unless_equals_int (cv::countNonZero (quiet.painted), 0);
  }
}
GST_END_TEST;

/* The text of the error when a buffer has no pose meta of the kind asked for. */
static std::string
error_for (const std::string & description)
{
  Run r;
  run (description, r);
  fail_unless (r.error != NULL, "no error for %s", description.c_str ());
  fail_unless (GST_MESSAGE_SRC (r.error) &&
      g_str_has_prefix (GST_OBJECT_NAME (GST_MESSAGE_SRC (r.error)), "poseoverlay"));
  return message_text (r.error);
}

GST_START_TEST (test_missing_pose_is_an_error)
{
  const std::string test_src = "videotestsrc num-buffers=2 ! video/x-raw,width=160,height=120";
  std::string text = error_for (test_src + " ! poseoverlay");
  fail_unless (text.find ("treefilter") != std::string::npos, "%s", text.c_str ());
  text = error_for (test_src + " ! poseoverlay pose=truth");
  fail_unless (text.find ("mocapsrc") != std::string::npos, "%s", text.c_str ());
  /* the truth is there, the estimate is not */
  text = error_for (source ("num-buffers=2") + " ! video/x-raw,width=160,height=120 ! "
      "poseoverlay");
  fail_unless (text.find ("treefilter") != std::string::npos &&
      text.find ("pose=truth") != std::string::npos, "%s", text.c_str ());
}
GST_END_TEST;

/* Formats outside the list are refused at negotiation. */
GST_START_TEST (test_unsupported_format_is_refused)
{
  GstElement *overlay = gst_element_factory_make ("poseoverlay", NULL);
  GstPad *sink = gst_element_get_static_pad (overlay, "sink");
  GstCaps *yuy2 = gst_caps_from_string ("video/x-raw,format=YUY2,width=160,height=120,"
      "framerate=30/1");
  GstCaps *i420 = gst_caps_from_string ("video/x-raw,format=I420,width=161,height=121,"
      "framerate=30/1");
  GstCaps *template_caps = gst_pad_get_pad_template_caps (sink);
  fail_if (gst_caps_can_intersect (yuy2, template_caps));
  fail_unless (gst_caps_can_intersect (i420, template_caps));
  fail_unless (gst_pad_query_accept_caps (sink, i420));
  fail_if (gst_pad_query_accept_caps (sink, yuy2));
  gst_caps_unref (template_caps);
  gst_caps_unref (yuy2);
  gst_caps_unref (i420);
  gst_object_unref (sink);
  gst_object_unref (overlay);

  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch ("videotestsrc num-buffers=1 ! "
      "video/x-raw,format=YUY2 ! poseoverlay ! fakesink", &error);
  /* either parse_launch cannot link it, or the pipeline fails to negotiate */
  if (pipeline && !error) {
    GstBus *bus = gst_element_get_bus (pipeline);
    gst_element_set_state (pipeline, GST_STATE_PLAYING);
    GstMessage *msg = gst_bus_timed_pop_filtered (bus, 10 * GST_SECOND,
        (GstMessageType) (GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
    fail_unless (msg && GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR);
    gst_message_unref (msg);
    gst_object_unref (bus);
    gst_element_set_state (pipeline, GST_STATE_NULL);
  }
  g_clear_error (&error);
  if (pipeline)
    gst_object_unref (pipeline);
}
GST_END_TEST;

/* Renames the pose's body on its way into the overlay. */
static GstPadProbeReturn
rename_body (GstPad * pad, GstPadProbeInfo * info, gpointer name)
{
  GstBuffer *buffer = gst_buffer_make_writable (GST_PAD_PROBE_INFO_BUFFER (info));
  GstMocapPoseMeta *m = gst_buffer_get_mocap_pose_meta (buffer, TRUE);
  if (m)
    g_strlcpy (m->body, (const gchar *) name, sizeof m->body);
  GST_PAD_PROBE_INFO_DATA (info) = buffer;
  return GST_PAD_PROBE_OK;
}

/* A body that is no body model: one warning naming it, and the skeleton instead of the mesh. */
GST_START_TEST (test_unknown_body_draws_the_skeleton)
{
  const std::string desc = source ("num-buffers=3") + " ! video/x-raw,width=160,height=120 ! "
      "poseoverlay name=o pose=truth mode=mesh" + TO_RGB + " ! appsink name=sink sync=false";
  GstElement *pipeline = gst_parse_launch (desc.c_str (), NULL);
  GstElement *o = gst_bin_get_by_name (GST_BIN (pipeline), "o");
  GstPad *pad = gst_element_get_static_pad (o, "sink");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, rename_body, (gpointer) "Nobody", NULL);
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  GstSample *sample;
  Run got;
  while ((sample = gst_app_sink_pull_sample (GST_APP_SINK (sink))))
    got.samples.push_back (sample);
  GstBus *bus = gst_element_get_bus (pipeline);
  collect_messages (bus, got);
  gst_object_unref (bus);
  fail_unless (got.error == NULL);
  fail_unless_equals_int (got.warnings.size (), 1);
  const std::string & text = got.warnings[0];
  fail_unless (text.find ("Nobody") != std::string::npos &&
      text.find ("skeleton") != std::string::npos, "%s", text.c_str ());
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pad);
  gst_object_unref (o);
  gst_object_unref (sink);
  gst_object_unref (pipeline);

  Run skeleton;
  run_ok (source ("num-buffers=3") + " ! video/x-raw,width=160,height=120 ! poseoverlay "
      "pose=truth mode=skeleton" + TO_RGB, skeleton, 3);
  fail_unless_equals_int (got.samples.size (), 3);
  fail_unless_equals_int (cv::countNonZero (changed (got.rgb (2), skeleton.rgb (2))), 0);
}
GST_END_TEST;

/* mode=silhouette without bgsubtract: a warning that says to add it, and the model's
 * silhouette alone, on the body. */
GST_START_TEST (test_silhouette_without_bgsubtract_warns)
{
  const Config & c = kConfigs[0];
  Overlaid o;
  overlay (source ("num-buffers=3") + " ! " + c.caps,
      "pose=truth mode=silhouette show-text=false", kFrames, o);
  fail_unless_equals_int (o.with.warnings.size (), 1);
  fail_unless (o.with.warnings[0].find ("bgsubtract") != std::string::npos);
  const cv::Mat body = body_mask (c.caps, kFrames);
  fail_unless (count_inside (o.painted, body) >= 0.95 * cv::countNonZero (body));
  fail_unless (count_outside (o.painted, grown (body, 1)) == 0);
}
GST_END_TEST;

/* Three frames of mocapsrc's truth at 160x120, for the harness. */
static std::vector<GstBuffer *>
truth_frames (GstCaps ** caps)
{
  Run r;
  run_ok (source ("num-buffers=3") + " ! video/x-raw,format=RGB,width=160,height=120", r, 3);
  *caps = gst_caps_ref (gst_sample_get_caps (r.samples[0]));
  std::vector<GstBuffer *> out;
  for (size_t i = 0; i < r.samples.size (); i++)
    out.push_back (gst_buffer_copy_deep (r.buffer (i)));
  return out;
}

/* The last gesture adds a line to the panel. */
GST_START_TEST (test_gesture_in_the_panel)
{
  GstCaps *caps;
  std::vector<GstBuffer *> frames = truth_frames (&caps);
  GstHarness *h = gst_harness_new ("poseoverlay");
  gst_util_set_object_arg (G_OBJECT (h->element), "pose", "truth");
  gst_util_set_object_arg (G_OBJECT (h->element), "mode", "skeleton");
  gst_harness_set_caps (h, gst_caps_ref (caps), gst_caps_ref (caps));
  auto panel_rows = [&](GstBuffer * in) {
    GstBuffer *ref = gst_buffer_copy_deep (in);
    GstBuffer *out = gst_harness_push_and_pull (h, in);
    fail_unless (out != NULL);
    GstMapInfo a, b;
    gst_buffer_map (out, &a, GST_MAP_READ);
    gst_buffer_map (ref, &b, GST_MAP_READ);
    int rows = 0;
    /* the panel's left end: the body is further right */
    for (int y = 0; y < 40; y++)
      if (memcmp (a.data + y * 480, b.data + y * 480, 40 * 3) != 0)
        rows++;
    gst_buffer_unmap (out, &a);
    gst_buffer_unmap (ref, &b);
    gst_buffer_unref (out);
    gst_buffer_unref (ref);
    return rows;
  };
  const int plain = panel_rows (gst_buffer_copy_deep (frames[0]));
  GstBuffer *with = gst_buffer_copy_deep (frames[0]);
  GstMocapGestureMeta *g = gst_buffer_add_mocap_gesture_meta (with);
  g->has_last = TRUE;
  g_strlcpy (g->last.name, "crouch", sizeof g->last.name);
  g->last.confidence = 0.9f;
  g->last.start = 0;
  g->last.end = 0;
  const int gesture = panel_rows (with);
  fail_unless (plain > 3 && gesture > plain + 3, "panel rows: %d without, %d with", plain,
      gesture);
  gst_harness_teardown (h);
  for (GstBuffer *b : frames)
    gst_buffer_unref (b);
  gst_caps_unref (caps);
}
GST_END_TEST;

/* Properties change while buffers flow. */
GST_START_TEST (test_properties_while_playing)
{
  GstCaps *caps;
  std::vector<GstBuffer *> frames = truth_frames (&caps);
  GstHarness *h = gst_harness_new ("poseoverlay");
  gst_util_set_object_arg (G_OBJECT (h->element), "pose", "truth");
  gst_harness_set_caps (h, gst_caps_ref (caps), gst_caps_ref (caps));
  GstHarnessThread *modes = gst_harness_stress_custom_start (h, NULL,
      [](gpointer, gpointer data) {
        static int i = 0;
        const char *names[] = { "mesh", "skeleton", "silhouette", "all" };
        gst_util_set_object_arg (G_OBJECT (((GstHarness *) data)->element), "mode",
            names[i++ % 4]);
      }, h, 100);
  GValue alpha = G_VALUE_INIT;
  g_value_init (&alpha, G_TYPE_DOUBLE);
  g_value_set_double (&alpha, 0.3);
  GstHarnessThread *alphas = gst_harness_stress_property_start_full (h, "alpha", &alpha, 150);
  for (int i = 0; i < 40; i++) {
    GstBuffer *out = gst_harness_push_and_pull (h, gst_buffer_copy_deep (frames[i % 3]));
    fail_unless (out != NULL);
    gst_buffer_unref (out);
  }
  gst_harness_stress_thread_stop (modes);
  gst_harness_stress_thread_stop (alphas);
  g_value_unset (&alpha);
  gst_harness_teardown (h);
  for (GstBuffer *b : frames)
    gst_buffer_unref (b);
  gst_caps_unref (caps);
}
GST_END_TEST;

/* Every state change, twice, and a second run of the same pipeline (a new renderer). */
GST_START_TEST (test_states_cycle)
{
  const std::string desc = source ("loop=true") + " ! video/x-raw,width=160,height=120 ! "
      "poseoverlay pose=truth mode=all ! fakesink sync=false";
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

  GstElement *element = gst_element_factory_make ("poseoverlay", NULL);
  for (GstState s : cycle) {
    fail_unless (gst_element_set_state (element, s) != GST_STATE_CHANGE_FAILURE);
  }
  gst_object_unref (element);
}
GST_END_TEST;

static Suite *
poseoverlay_suite (void)
{
  Suite *s = suite_create ("poseoverlay");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 300);
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_mesh_on_the_body);
  tcase_add_test (tc, test_skeleton_on_the_joints);
  tcase_add_test (tc, test_silhouette_and_all);
  tcase_add_test (tc, test_aligned_after_videoscale);
  tcase_add_test (tc, test_lost_shows_only_the_text);
  tcase_add_test (tc, test_missing_pose_is_an_error);
  tcase_add_test (tc, test_unsupported_format_is_refused);
  tcase_add_test (tc, test_unknown_body_draws_the_skeleton);
  tcase_add_test (tc, test_silhouette_without_bgsubtract_warns);
  tcase_add_test (tc, test_gesture_in_the_panel);
  tcase_add_test (tc, test_properties_while_playing);
  tcase_add_test (tc, test_states_cycle);
  return s;
}

GST_CHECK_MAIN (poseoverlay);

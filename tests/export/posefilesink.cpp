/* posefilesink: NDJSON against the metas, BVH through our reader, gaps and lost frames, a file
 * readable however the pipeline ends (killed, disk full), states, bad input.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "body/body_model.h"
#include "mocap/bvh.h"
#include "render/camera.h"

#include <gst/app/gstappsink.h>
#include <glib/gstdio.h>
#include "gst/mocap/mocapmeta.h"

#include <gst/check/gstcheck.h>  // last: Check's macros (fail) clash with the standard headers
#include <gst/check/gstharness.h>

using json = nlohmann::ordered_json;  /* keeps the order of the keys as written */

namespace {

std::string
data_path (const char *relative)
{
  const gchar *dir = g_getenv ("MOCAP_DATA_DIR");
  fail_unless (dir != NULL, "MOCAP_DATA_DIR is not set");
  return std::string (dir) + "/" + relative;
}

/* A short clip (13_32, a forward jump, 2.8 s) at a small size keeps the tests quick. */
std::string
source (const std::string & properties = "")
{
  return "mocapsrc motion=\"" + data_path ("motions/cmu/13_32.bvh") + "\" " + properties +
      " ! video/x-raw,width=160,height=120,framerate=30/1";
}

/* A temporary directory, removed with what is in it. */
struct TempDir {
  std::string path;
  TempDir () {
    gchar *dir = g_dir_make_tmp ("posefilesink-XXXXXX", NULL);
    path = dir;
    g_free (dir);
  }
  ~TempDir () {
    GDir *dir = g_dir_open (path.c_str (), 0, NULL);
    if (dir) {
      while (const gchar * name = g_dir_read_name (dir))
        g_unlink ((path + "/" + name).c_str ());
      g_dir_close (dir);
    }
    g_rmdir (path.c_str ());
  }
  std::string file (const char *name) const { return path + "/" + name; }
};

std::string
contents (const std::string & path)
{
  gchar *text = NULL;
  gsize size = 0;
  if (!g_file_get_contents (path.c_str (), &text, &size, NULL))
    return "";
  std::string out (text, size);
  g_free (text);
  return out;
}

std::vector<std::string>
lines_of (const std::string & text)
{
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size ()) {
    size_t end = text.find ('\n', start);
    fail_unless (end != std::string::npos, "the last line has no end: %s",
        text.substr (start, 80).c_str ());
    lines.push_back (text.substr (start, end - start));
    start = end + 1;
  }
  return lines;
}

/* Every line parses as a JSON object. */
std::vector<json>
read_ndjson (const std::string & path)
{
  std::vector<json> frames;
  for (const std::string & line : lines_of (contents (path))) {
    json j = json::parse (line, nullptr, false);
    fail_unless (!j.is_discarded () && j.is_object (), "not a JSON object: %s",
        line.substr (0, 80).c_str ());
    frames.push_back (std::move (j));
  }
  return frames;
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
  /* the error's message and debug text */
  std::string error_text () const {
    if (!error)
      return "";
    GError *err = NULL;
    gchar *debug = NULL;
    gst_message_parse_error (error, &err, &debug);
    std::string text = std::string (err->message) + " " + (debug ? debug : "");
    g_error_free (err);
    g_free (debug);
    return text;
  }
  bool error_is (GQuark domain, gint code) const {
    if (!error)
      return false;
    GError *err = NULL;
    gst_message_parse_error (error, &err, NULL);
    const bool is = g_error_matches (err, domain, code);
    g_error_free (err);
    return is;
  }
};

/* Runs `description` to EOS or an error; an appsink called "sink", if any, is drained into
 * out.samples. */
void
run (const std::string & description, Run & out)
{
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (description.c_str (), &error);
  fail_unless (pipeline != NULL, "%s: %s", description.c_str (), error ? error->message : "");
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstBus *bus = gst_element_get_bus (pipeline);
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE) {
    while (sink) {
      GstSample *sample = gst_app_sink_pull_sample (GST_APP_SINK (sink));
      if (!sample)
        break;
      out.samples.push_back (sample);
    }
    while (GstMessage * m = gst_bus_timed_pop_filtered (bus, 60 * GST_SECOND,
            (GstMessageType) (GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING))) {
      if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING) {
        GError *err = NULL;
        gst_message_parse_warning (m, &err, NULL);
        out.warnings.push_back (err->message);
        g_error_free (err);
        gst_message_unref (m);
        continue;
      }
      if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR)
        out.error = m;
      else
        gst_message_unref (m);
      break;
    }
  }
  if (!out.error)
    out.error = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  if (sink)
    gst_object_unref (sink);
  gst_object_unref (pipeline);
}

/* "tee ! queue ! <sink>  t. ! queue ! appsink": the metas the file was written from. */
std::string
with_appsink (const std::string & head, const std::string & sink)
{
  return head + " ! tee name=t ! queue ! " + sink + "  t. ! queue ! appsink name=sink sync=false";
}

GstMocapPoseMeta *
truth (GstBuffer * buffer)
{
  GstMocapPoseMeta *meta = gst_buffer_get_mocap_pose_meta (buffer, TRUE);
  fail_unless (meta != NULL);
  return meta;
}

/* The BVH's world frame from the meta's camera frame, with the default camera. */
struct World {
  glm::dmat4 from_camera;
  glm::dquat rotation;
  explicit World (const mocap::CameraPlacement & placement = {}) {
    mocap::Camera camera;
    camera.placement = placement;
    from_camera = glm::inverse (glm::dmat4 (camera.camFromWorld ()));
    rotation = glm::quat_cast (glm::dmat3 (from_camera));
  }
  glm::dvec3 point (const gfloat * p) const {
    return glm::dvec3 (from_camera * glm::dvec4 (p[0], p[1], p[2], 1.0));
  }
};

glm::dquat
quat_of (const gfloat * q)
{
  return glm::dquat (q[3], q[0], q[1], q[2]);
}

double
angle_between (const glm::dquat & a, const glm::dquat & b)
{
  const glm::dquat d = glm::conjugate (glm::normalize (a)) * glm::normalize (b);
  return 2.0 * std::atan2 (glm::length (glm::dvec3 (d.x, d.y, d.z)), std::fabs (d.w));
}

glm::dquat
local_rotation (const mocap::Bvh & bvh, int joint, int frame)
{
  const mocap::BvhJoint & j = bvh.joints[joint];
  glm::dquat q (1.0, 0.0, 0.0, 0.0);
  for (size_t k = 0; k < j.channels.size (); k++) {
    const double v = glm::radians ((double) bvh.frame (frame)[j.first_channel + k]);
    switch (j.channels[k]) {
      case mocap::BvhChannel::kXrotation:
        q = q * glm::angleAxis (v, glm::dvec3 (1, 0, 0));
        break;
      case mocap::BvhChannel::kYrotation:
        q = q * glm::angleAxis (v, glm::dvec3 (0, 1, 0));
        break;
      case mocap::BvhChannel::kZrotation:
        q = q * glm::angleAxis (v, glm::dvec3 (0, 0, 1));
        break;
      default:
        break;
    }
  }
  return q;
}

mocap::Bvh
read_bvh (const std::string & path)
{
  try {
    return mocap::readBvh (path);
  }
  catch (const std::exception & e) {
    fail ("%s does not read: %s", path.c_str (), e.what ());
  }
  return {};
}

/* A crafted pose meta: every field set from `seed`, so that each can be checked. */
GstMocapPoseMeta *
add_pose (GstBuffer * buffer, gboolean ground_truth, GstMocapTrackingState state, float seed)
{
  GstMocapPoseMeta *m = gst_buffer_add_mocap_pose_meta (buffer);
  m->state = state;
  m->ground_truth = ground_truth;
  m->confidence = 0.25f + seed / 1000.0f;
  m->node_id = 1000 + (guint32) seed;
  g_strlcpy (m->body, ground_truth ? "A5" : "9AR", sizeof m->body);
  m->root_position[0] = seed;
  m->root_position[1] = 2 * seed;
  m->root_position[2] = 3000.0f + seed;
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    glm::quat q = glm::normalize (glm::quat (1.0f, 0.01f * j, -0.02f * seed, 0.003f * j));
    m->joint_rotations[j][0] = q.x;
    m->joint_rotations[j][1] = q.y;
    m->joint_rotations[j][2] = q.z;
    m->joint_rotations[j][3] = q.w;
    for (int c = 0; c < 3; c++)
      m->joints_3d[j][c] = seed + 10.0f * j + c / 3.0f;
    m->joints_2d[j][0] = j + 0.1f * seed;
    m->joints_2d[j][1] = j * 0.5f;
    m->joint_confidence[j] = j / 27.0f;
  }
  m->joint_visible = 0x5555555u & ((1u << GST_MOCAP_N_JOINTS) - 1);
  m->occluded_parts = (1u << GST_MOCAP_BODY_PART_LEFT_HAND) |
      (1u << GST_MOCAP_BODY_PART_RIGHT_FOOT);
  m->frame_width = 16;
  m->frame_height = 12;
  return m;
}

GstBuffer *
timed_buffer (GstClockTime pts, GstClockTime duration)
{
  GstBuffer *b = gst_buffer_new_allocate (NULL, 16 * 12, NULL);
  GST_BUFFER_PTS (b) = pts;
  GST_BUFFER_DURATION (b) = duration;
  return b;
}

/* A harness around a posefilesink with `properties` set, and a bus to read its messages. */
struct Sink {
  GstHarness *h;
  GstElement *element;
  GstBus *bus;
  Sink (const std::string & location, const char *first_property = NULL, ...) {
    element = gst_element_factory_make ("posefilesink", NULL);
    fail_unless (element != NULL);
    g_object_set (element, "location", location.c_str (), NULL);
    if (first_property) {
      va_list args;
      va_start (args, first_property);
      g_object_set_valist (G_OBJECT (element), first_property, args);
      va_end (args);
    }
    bus = gst_bus_new ();
    gst_element_set_bus (element, bus);
    h = gst_harness_new_with_element (element, "sink", NULL);
  }
  ~Sink () {
    gst_harness_teardown (h);
    gst_object_unref (element);
    gst_object_unref (bus);
  }
  GstFlowReturn push (GstBuffer * b) { return gst_harness_push (h, b); }
  void eos () { fail_unless (gst_harness_push_event (h, gst_event_new_eos ())); }
  /* the texts of the messages of `type` posted so far */
  std::vector<std::string> messages (GstMessageType type) {
    std::vector<std::string> texts;
    while (GstMessage * m = gst_bus_pop_filtered (bus, type)) {
      GError *err = NULL;
      gchar *debug = NULL;
      if (type == GST_MESSAGE_ERROR)
        gst_message_parse_error (m, &err, &debug);
      else
        gst_message_parse_warning (m, &err, &debug);
      texts.push_back (std::string (err->message) + " " + (debug ? debug : ""));
      g_error_free (err);
      g_free (debug);
      gst_message_unref (m);
    }
    return texts;
  }
};

bool
contains (const std::string & text, const std::string & words)
{
  return text.find (words) != std::string::npos;
}

}  // namespace

/* Every line is one JSON object, every field that of the meta (floats exactly). */
GST_START_TEST (test_ndjson_matches_the_metas)
{
  TempDir dir;
  const std::string path = dir.file ("truth.ndjson");
  Run r;
  run (with_appsink (source ("num-buffers=6"), "posefilesink pose=truth location=" + path), r);
  fail_unless (r.error == NULL, "%s", r.error_text ().c_str ());
  const std::vector<json> frames = read_ndjson (path);
  fail_unless_equals_int (frames.size (), 6);
  fail_unless_equals_int (r.samples.size (), 6);
  for (size_t i = 0; i < frames.size (); i++) {
    const json & f = frames[i];
    GstBuffer *b = r.buffer (i);
    const GstMocapPoseMeta *m = truth (b);
    fail_unless_equals_int (f.at ("frame").get<int> (), (int) i);
    fail_unless_equals_uint64 (f.at ("pts_ns").get<guint64> (), GST_BUFFER_PTS (b));
    fail_unless_equals_uint64 (f.at ("duration_ns").get<guint64> (), GST_BUFFER_DURATION (b));
    fail_unless_equals_uint64 (f.at ("running_time_ns").get<guint64> (), GST_BUFFER_PTS (b));
    fail_unless_equals_uint64 (f.at ("stream_time_ns").get<guint64> (), GST_BUFFER_PTS (b));
    fail_unless (f.at ("pose") == "truth" && f.at ("state") == "tracking");
    fail_unless (f.at ("body") == "A5" && f.at ("node").is_null ());
    fail_unless (f.at ("confidence").get<float> () == m->confidence);
    fail_unless (f.at ("image_size_px") == json::array ({160, 120}));
    for (int c = 0; c < 3; c++)
      fail_unless (f.at ("root_mm")[c].get<float> () == m->root_position[c]);
    const json & joints = f.at ("joints");
    fail_unless_equals_int (joints.size (), GST_MOCAP_N_JOINTS);
    guint j = 0;
    for (auto it = joints.begin (); it != joints.end (); ++it, ++j) {
      fail_unless_equals_string (it.key ().c_str (), gst_mocap_joint_get_name (j));
      const json & joint = it.value ();
      for (int c = 0; c < 4; c++)
        fail_unless (joint.at ("rotation_xyzw")[c].get<float> () == m->joint_rotations[j][c]);
      for (int c = 0; c < 3; c++)
        fail_unless (joint.at ("position_mm")[c].get<float> () == m->joints_3d[j][c]);
      for (int c = 0; c < 2; c++)
        fail_unless (joint.at ("image_px")[c].get<float> () == m->joints_2d[j][c]);
      fail_unless (joint.at ("confidence").get<float> () == m->joint_confidence[j]);
      fail_unless (joint.at ("visible").get<bool> () == ((m->joint_visible >> j & 1u) != 0));
    }
    std::vector<std::string> hidden;
    for (guint p = 0; p < GST_MOCAP_N_BODY_PARTS; p++)
      if (m->occluded_parts >> p & 1u)
        hidden.push_back (gst_mocap_body_part_get_name (p));
    fail_unless (f.at ("occluded_parts").get<std::vector<std::string>> () == hidden);
    /* no gesture element upstream */
    fail_unless (f.at ("gestures").is_null () && f.at ("last_gesture").is_null ());
  }
}
GST_END_TEST;

/* The estimate is chosen over the truth on the same buffer; lost frames have no pose fields;
 * gestures come from the gesture meta; times follow the segment; odd names do not break it. */
GST_START_TEST (test_ndjson_fields_from_crafted_metas)
{
  TempDir dir;
  const std::string path = dir.file ("poses.ndjson");
  {
    Sink sink (path);
    gst_harness_set_src_caps_str (sink.h, "video/x-raw,format=GRAY8,width=16,height=12,"
        "framerate=10/1");
    GstSegment segment;
    gst_segment_init (&segment, GST_FORMAT_TIME);
    segment.start = GST_SECOND;
    segment.time = 5 * GST_SECOND;
    fail_unless (gst_harness_push_event (sink.h, gst_event_new_segment (&segment)));

    GstBuffer *b = timed_buffer (GST_SECOND, GST_SECOND / 10);
    add_pose (b, FALSE, GST_MOCAP_TRACKING_TRACKING, 7.0f);
    add_pose (b, TRUE, GST_MOCAP_TRACKING_TRACKING, 99.0f);
    GstMocapGestureMeta *g = gst_buffer_add_mocap_gesture_meta (b);
    g->n_recognised = 1;
    g_strlcpy (g->recognised[0].name, "crouch", sizeof g->recognised[0].name);
    g->recognised[0].confidence = 0.75f;
    g->recognised[0].start = GST_SECOND / 2;
    g->recognised[0].end = GST_SECOND;
    g->has_last = TRUE;
    g->last = g->recognised[0];
    fail_unless_equals_int (sink.push (b), GST_FLOW_OK);

    b = timed_buffer (GST_SECOND + GST_SECOND / 10, GST_CLOCK_TIME_NONE);
    add_pose (b, FALSE, GST_MOCAP_TRACKING_LOST, 8.0f);
    gst_buffer_add_mocap_gesture_meta (b);      /* nothing recognised, nothing before */
    fail_unless_equals_int (sink.push (b), GST_FLOW_OK);

    b = timed_buffer (GST_CLOCK_TIME_NONE, GST_CLOCK_TIME_NONE);
    GstMocapPoseMeta *m = add_pose (b, FALSE, GST_MOCAP_TRACKING_INITIALISING, 9.0f);
    m->node_id = 3;                     /* initialising with a candidate: a pose */
    m->joints_3d[3][0] = NAN;
    memcpy (m->body, "b\xff\xfe", 4);   /* not UTF-8 */
    fail_unless_equals_int (sink.push (b), GST_FLOW_OK);

    b = timed_buffer (GST_CLOCK_TIME_NONE, GST_CLOCK_TIME_NONE);
    m = add_pose (b, FALSE, GST_MOCAP_TRACKING_INITIALISING, 10.0f);
    m->node_id = GST_MOCAP_NO_NODE;     /* no candidate yet: no pose */
    fail_unless_equals_int (sink.push (b), GST_FLOW_OK);
    sink.eos ();
    fail_unless (sink.messages (GST_MESSAGE_ERROR).empty ());
  }
  const std::vector<json> f = read_ndjson (path);
  fail_unless_equals_int (f.size (), 4);

  fail_unless (f[0].at ("pose") == "estimate" && f[0].at ("body") == "9AR");
  fail_unless_equals_int (f[0].at ("node").get<int> (), 1007);
  fail_unless (f[0].at ("confidence").get<float> () == 0.25f + 7.0f / 1000.0f);
  fail_unless_equals_uint64 (f[0].at ("pts_ns").get<guint64> (), GST_SECOND);
  fail_unless_equals_uint64 (f[0].at ("running_time_ns").get<guint64> (), 0);
  fail_unless_equals_uint64 (f[0].at ("stream_time_ns").get<guint64> (), 5 * GST_SECOND);
  fail_unless (f[0].at ("root_mm") == json::array ({7.0, 14.0, 3007.0}));
  fail_unless (f[0].at ("image_size_px") == json::array ({16, 12}));
  const json & hand = f[0].at ("joints").at ("LeftHand");
  fail_unless (hand.at ("position_mm")[0].get<float> () == 7.0f + 100.0f);
  fail_unless (hand.at ("confidence").get<float> () == 10 / 27.0f);
  fail_unless (hand.at ("visible") == true);      /* joint 10: even */
  fail_unless (f[0].at ("joints").at ("LeftForeArm").at ("visible") == false);
  fail_unless (f[0].at ("occluded_parts") == json::array ({"left-hand", "right-foot"}));
  const json gesture = {{"name", "crouch"}, {"confidence", 0.75}, {"start_ns", GST_SECOND / 2},
    {"end_ns", GST_SECOND}};
  fail_unless (f[0].at ("gestures") == json::array ({gesture}), "%s",
      f[0].at ("gestures").dump ().c_str ());
  fail_unless (f[0].at ("last_gesture") == gesture);

  fail_unless (f[1].at ("state") == "lost");
  fail_unless (f[1].at ("root_mm").is_null () && f[1].at ("joints").is_null () &&
      f[1].at ("occluded_parts").is_null ());
  fail_unless (f[1].at ("duration_ns").is_null ());
  fail_unless (f[1].at ("gestures") == json::array () && f[1].at ("last_gesture").is_null ());

  fail_unless (f[2].at ("state") == "initialising" && f[2].at ("node") == 3);
  fail_unless (f[2].at ("pts_ns").is_null () && f[2].at ("running_time_ns").is_null ());
  fail_unless (f[2].at ("joints").at ("Spine1").at ("position_mm")[0].is_null ());   /* NaN */
  fail_unless (f[2].at ("body") == "b\xef\xbf\xbd\xef\xbf\xbd");  /* U+FFFD twice */
  fail_unless (f[2].at ("gestures").is_null ());

  fail_unless (f[3].at ("state") == "initialising" && f[3].at ("node").is_null ());
  fail_unless (f[3].at ("root_mm").is_null () && f[3].at ("joints").is_null () &&
      f[3].at ("occluded_parts").is_null ());
}
GST_END_TEST;

/* mocapsrc's truth on another body and camera, as BVH: our reader gives back every joint where
 * the meta has it (in the world frame), every local rotation, and the body's bone lengths. */
GST_START_TEST (test_bvh_round_trips_through_our_reader)
{
  TempDir dir;
  const std::string path = dir.file ("jump.bvh");
  const std::string camera = "camera-height=1500 camera-distance=4000 camera-tilt=6 ";
  Run r;
  run (with_appsink (source ("body=9AR " + camera),
          "posefilesink pose=truth format=bvh unit=cm " + camera + "location=" + path), r);
  fail_unless (r.error == NULL, "%s", r.error_text ().c_str ());
  fail_unless (r.warnings.empty (), "%s", r.warnings.empty () ? "" : r.warnings[0].c_str ());
  const mocap::Bvh bvh = read_bvh (path);
  fail_unless (bvh.warnings.empty ());
  fail_unless_equals_int (bvh.num_frames, (int) r.samples.size ());
  fail_unless (r.samples.size () > 80, "%zu frames", r.samples.size ());
  fail_unless (std::fabs (bvh.frame_time - 1.0 / 30) < 1e-9);
  fail_unless (bvh.unit == mocap::LengthUnit::kCentimetre);
  fail_unless_equals_int (bvh.joints.size (), GST_MOCAP_N_JOINTS);

  mocap::CameraPlacement placement;
  placement.height = 1500;
  placement.distance = 4000;
  placement.tilt = 6;
  const World world (placement);
  const mocap::RestSkeleton rest = mocap::loadBodyModel ("9AR").skeleton;
  double worst_position = 0, worst_local = 0, worst_root = 0;
  for (int f = 0; f < bvh.num_frames; f++) {
    const GstMocapPoseMeta *m = truth (r.buffer (f));
    const mocap::BvhTransforms fk = mocap::bvhForwardKinematics (bvh, f);
    for (int j = 0; j < GST_MOCAP_N_JOINTS; j++) {
      worst_position = std::max (worst_position,
          glm::length (fk.positions[j] * 10.0 - world.point (m->joints_3d[j])));
      if (j > 0)
        worst_local = std::max (worst_local,
            angle_between (local_rotation (bvh, j, f), quat_of (m->joint_rotations[j])));
    }
    worst_root = std::max (worst_root, angle_between (local_rotation (bvh, 0, f),
            world.rotation * quat_of (m->joint_rotations[0])));
  }
  fail_unless (worst_position < 0.05, "a joint %g mm off", worst_position);
  fail_unless (worst_local < 1e-5, "a local rotation %g rad off", worst_local);
  fail_unless (worst_root < 1e-5, "the root %g rad off", worst_root);
  /* the offsets are 9AR's */
  for (int j = 1; j < GST_MOCAP_N_JOINTS; j++) {
    const glm::dvec3 offset (rest.joints[j] - rest.joints[mocap::kJointParents[j]]);
    fail_unless (glm::length (bvh.joints[j].offset * 10.0 - offset) < 1e-3);
  }
  /* the world is mocapsrc's: the first frame stands at the origin, on the ground */
  const mocap::BvhTransforms first = mocap::bvhForwardKinematics (bvh, 0);
  fail_unless (std::fabs (first.positions[0].x) < 5 && std::fabs (first.positions[0].z) < 5);
  fail_unless (std::fabs (first.positions[0].y * 10 - rest.joints[0].y) < 50);
  const double toe = std::min (first.positions[22].y, first.positions[26].y) * 10;
  fail_unless (toe > -30 && toe < 80, "toes at %g mm", toe);
}
GST_END_TEST;

/* Leading lost frames take the first pose; lost frames and frames missing from the stream repeat
 * the last; the file reads after every buffer; a body that is no model falls back to A5 with a
 * warning. */
GST_START_TEST (test_bvh_lost_frames_gaps_and_every_moment)
{
  TempDir dir;
  const std::string path = dir.file ("held.bvh");
  const World world;
  const mocap::Camera camera;
  /* a pose whose root stands at world (x, 900, 0), turned as the world is */
  auto pose_at = [&] (GstClockTime pts, GstMocapTrackingState state, float x) {
    GstBuffer *b = timed_buffer (pts, GST_SECOND / 10);
    GstMocapPoseMeta *m = add_pose (b, FALSE, state, 1.0f);
    g_strlcpy (m->body, "nobody", sizeof m->body);
    const glm::vec3 root = camera.toCamera (glm::vec3 (x, 900.0f, 0.0f));
    for (int c = 0; c < 3; c++)
      m->root_position[c] = root[c];
    const glm::quat q = glm::quat_cast (glm::mat3 (camera.camFromWorld ()));
    m->joint_rotations[0][0] = q.x;
    m->joint_rotations[0][1] = q.y;
    m->joint_rotations[0][2] = q.z;
    m->joint_rotations[0][3] = q.w;
    return b;
  };
  const GstClockTime f = GST_SECOND / 10;
  Sink sink (path, "format", 1 /* bvh */, "unit", 0 /* mm */, NULL);
  gst_harness_set_src_caps_str (sink.h, "video/x-raw,format=GRAY8,width=16,height=12,"
      "framerate=10/1");
  struct Step {
    GstClockTime pts;
    GstMocapTrackingState state;
    float x;
    int frames_after;
  } steps[] = {
    {0, GST_MOCAP_TRACKING_LOST, 0, 0},
    {f, GST_MOCAP_TRACKING_INITIALISING, 100, 2},
    {2 * f, GST_MOCAP_TRACKING_TRACKING, 200, 3},
    /* frames 3 and 4 are missing */
    {5 * f, GST_MOCAP_TRACKING_LOST, 0, 6},
    {6 * f, GST_MOCAP_TRACKING_TRACKING, 300, 7},
  };
  for (const Step & s : steps) {
    fail_unless_equals_int (sink.push (pose_at (s.pts, s.state, s.x)), GST_FLOW_OK);
    if (s.frames_after == 0) {
      fail_unless (contents (path).empty ());
      continue;
    }
    const mocap::Bvh bvh = read_bvh (path);
    fail_unless_equals_int (bvh.num_frames, s.frames_after);
    fail_unless (bvh.warnings.empty ());
  }
  sink.eos ();
  const std::vector<std::string> warnings = sink.messages (GST_MESSAGE_WARNING);
  fail_unless_equals_int (warnings.size (), 1);
  fail_unless (contains (warnings[0], "nobody") && contains (warnings[0], "A5"), "%s",
      warnings[0].c_str ());

  const mocap::Bvh bvh = read_bvh (path);
  fail_unless (std::fabs (bvh.frame_time - 0.1) < 1e-9);
  const float expected_x[] = { 100, 100, 200, 200, 200, 200, 300 };
  for (int i = 0; i < 7; i++) {
    const float *row = bvh.frame (i);
    fail_unless (std::fabs (row[0] - expected_x[i]) < 1e-2, "frame %d at x %f", i, row[0]);
    fail_unless (std::fabs (row[1] - 900) < 1e-2 && std::fabs (row[2]) < 1e-2);
    for (int c = 3; c < 6; c++)
      fail_unless (std::fabs (row[c]) < 1e-3, "root turned by %f", row[c]);
  }
  const mocap::RestSkeleton a5 = mocap::loadBodyModel ("A5").skeleton;
  fail_unless (glm::length (bvh.joints[20].offset - glm::dvec3 (a5.joints[20] - a5.joints[19]))
      < 1e-3);
}
GST_END_TEST;

/* The frame rate from the buffers' duration when the caps have none; an error when neither
 * says it. */
GST_START_TEST (test_bvh_frame_rate)
{
  TempDir dir;
  {
    Sink sink (dir.file ("a.bvh"), "format", 1, NULL);
    gst_harness_set_src_caps_str (sink.h, "application/x-poses");
    GstBuffer *b = timed_buffer (0, GST_SECOND / 25);
    add_pose (b, FALSE, GST_MOCAP_TRACKING_TRACKING, 1.0f);
    fail_unless_equals_int (sink.push (b), GST_FLOW_OK);
    sink.eos ();
  }
  fail_unless (std::fabs (read_bvh (dir.file ("a.bvh")).frame_time - 0.04) < 1e-9);
  Sink sink (dir.file ("b.bvh"), "format", 1, NULL);
  gst_harness_set_src_caps_str (sink.h, "application/x-poses");
  GstBuffer *b = timed_buffer (0, GST_CLOCK_TIME_NONE);
  add_pose (b, FALSE, GST_MOCAP_TRACKING_TRACKING, 1.0f);
  fail_unless_equals_int (sink.push (b), GST_FLOW_ERROR);
  const std::vector<std::string> errors = sink.messages (GST_MESSAGE_ERROR);
  fail_unless (errors.size () == 1 && contains (errors[0], "frame rate"));
}
GST_END_TEST;

/* A stream lost from start to end: no BVH to write, and a warning that says so. */
GST_START_TEST (test_bvh_without_any_pose)
{
  TempDir dir;
  const std::string path = dir.file ("lost.bvh");
  Sink sink (path, "format", 1, NULL);
  gst_harness_set_src_caps_str (sink.h, "video/x-raw,format=GRAY8,width=16,height=12,"
      "framerate=10/1");
  for (int i = 0; i < 4; i++) {
    GstBuffer *b = timed_buffer (i * GST_SECOND / 10, GST_SECOND / 10);
    add_pose (b, FALSE, GST_MOCAP_TRACKING_LOST, i);
    fail_unless_equals_int (sink.push (b), GST_FLOW_OK);
  }
  sink.eos ();
  const std::vector<std::string> warnings = sink.messages (GST_MESSAGE_WARNING);
  fail_unless (warnings.size () == 1 && contains (warnings[0], "No pose in the 4 frames"), "%s",
      warnings.empty () ? "no warning" : warnings[0].c_str ());
  fail_unless (sink.messages (GST_MESSAGE_ERROR).empty ());
  fail_unless (contents (path).empty ());
}
GST_END_TEST;

/* gst-launch-1.0 killed while it writes: both files read. */
GST_START_TEST (test_killed_pipeline_leaves_readable_files)
{
  TempDir dir;
  const std::string ndjson = dir.file ("killed.ndjson"), bvh_path = dir.file ("killed.bvh");
  const gchar *launch = g_getenv ("GST_LAUNCH");
  fail_unless (launch != NULL, "GST_LAUNCH is not set");
  gchar **argv = NULL;
  const std::string command = std::string (launch) + " -q " + source ("loop=true") +
      " ! tee name=t ! queue ! posefilesink pose=truth location=" + ndjson +
      " t. ! queue ! posefilesink pose=truth format=bvh location=" + bvh_path;
  fail_unless (g_shell_parse_argv (command.c_str (), NULL, &argv, NULL));
  GPid pid;
  GError *error = NULL;
  fail_unless (g_spawn_async (NULL, argv, NULL, G_SPAWN_DO_NOT_REAP_CHILD, NULL, NULL, &pid,
          &error), "%s", error ? error->message : "");
  g_strfreev (argv);
  /* until the BVH has a few dozen frames (a header is ~3 kB, a frame ~0.7 kB) */
  struct stat st;
  for (int i = 0; i < 400; i++) {
    if (g_stat (bvh_path.c_str (), &st) == 0 && st.st_size > 40000)
      break;
    g_usleep (50000);
  }
  kill (pid, SIGKILL);
  int status = 0;
  waitpid (pid, &status, 0);
  g_spawn_close_pid (pid);
  fail_unless (WIFSIGNALED (status), "gst-launch-1.0 ended before it was killed");

  const mocap::Bvh bvh = read_bvh (bvh_path);
  fail_unless (bvh.num_frames >= 30, "%d frames", bvh.num_frames);
  const std::vector<json> frames = read_ndjson (ndjson);
  fail_unless (frames.size () >= 10, "%zu lines", frames.size ());
  for (size_t i = 0; i < frames.size (); i++)
    fail_unless_equals_int (frames[i].at ("frame").get<int> (), (int) i);
}
GST_END_TEST;

/* A device with no space: an error that says so, naming the file. */
GST_START_TEST (test_full_device)
{
  Run r;
  run (source ("num-buffers=3") + " ! posefilesink pose=truth location=/dev/full", r);
  fail_unless (r.error_is (GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NO_SPACE_LEFT), "%s",
      r.error_text ().c_str ());
  fail_unless (contains (r.error_text (), "/dev/full"));
  Run b;
  run (source ("num-buffers=3") + " ! posefilesink pose=truth format=bvh location=/dev/full", b);
  fail_unless (b.error_is (GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_OPEN_WRITE));
  fail_unless (contains (b.error_text (), "not a regular file"), "%s", b.error_text ().c_str ());
}
GST_END_TEST;

/* Runs `pipeline` with gst-launch-1.0 in a process whose files cannot grow beyond
 * RLIMIT_FSIZE `limit` bytes (a stand-in for a disk that fills: writes stop in the middle, as
 * on a full disk). Returns what it printed on stderr; its exit status goes to `status`. */
static void
limit_file_size (gpointer data)
{
  struct rlimit limit;
  getrlimit (RLIMIT_FSIZE, &limit);
  limit.rlim_cur = *(rlim_t *) data;
  setrlimit (RLIMIT_FSIZE, &limit);
  signal (SIGXFSZ, SIG_IGN);    /* write() then fails with EFBIG */
}

static std::string
launch (const std::string & pipeline, gint & status, rlim_t file_size_limit = RLIM_INFINITY)
{
  const gchar *gst_launch = g_getenv ("GST_LAUNCH");
  fail_unless (gst_launch != NULL, "GST_LAUNCH is not set");
  gchar **argv = NULL;
  fail_unless (g_shell_parse_argv ((std::string (gst_launch) + " -q " + pipeline).c_str (),
          NULL, &argv, NULL));
  gchar *err = NULL;
  GError *error = NULL;
  fail_unless (g_spawn_sync (NULL, argv, NULL, G_SPAWN_STDOUT_TO_DEV_NULL, limit_file_size,
          &file_size_limit, NULL, &err, &status, &error), "%s", error ? error->message : "");
  g_strfreev (argv);
  std::string text = err ? err : "";
  g_free (err);
  return text;
}

GST_START_TEST (test_disk_fills)
{
  TempDir dir;
  gint status;
  const std::string ndjson = dir.file ("full.ndjson");
  std::string text = launch (source ("num-buffers=60") + " ! posefilesink pose=truth location=" +
      ndjson, status, 15000);
  fail_unless (status != 0 && contains (text, "No space left to write"), "%s", text.c_str ());
  const std::vector<json> frames = read_ndjson (ndjson);
  fail_unless (frames.size () >= 1 && frames.size () < 60);
  fail_unless (contains (text, "first " + std::to_string (frames.size ()) + " lines, complete"),
      "%s", text.c_str ());

  const std::string bvh_path = dir.file ("full.bvh");
  text = launch (source ("num-buffers=60") + " ! posefilesink pose=truth format=bvh location=" +
      bvh_path, status, 15000);
  fail_unless (status != 0 && contains (text, "No space left to write"), "%s", text.c_str ());
  const mocap::Bvh bvh = read_bvh (bvh_path);
  fail_unless (bvh.warnings.empty ());
  fail_unless (bvh.num_frames >= 1 && bvh.num_frames < 60);
  fail_unless (contains (text, "first " + std::to_string (bvh.num_frames) + " frames, complete"),
      "%s", text.c_str ());
}
GST_END_TEST;

/* Starting, stopping and starting again: each start writes the file anew. */
GST_START_TEST (test_states_cycle)
{
  TempDir dir;
  for (const char *format : {"ndjson", "bvh"}) {
    const std::string path = dir.file ((std::string ("cycle.") + format).c_str ());
    const std::string desc = source ("loop=true") + " ! posefilesink pose=truth format=" +
        format + " location=" + path;
    GstElement *pipeline = gst_parse_launch (desc.c_str (), NULL);
    const GstState cycle[] = { GST_STATE_READY, GST_STATE_PAUSED, GST_STATE_PLAYING,
      GST_STATE_PAUSED, GST_STATE_READY, GST_STATE_NULL, GST_STATE_PLAYING, GST_STATE_NULL
    };
    for (int round = 0; round < 2; round++)
      for (GstState s : cycle) {
        fail_unless (gst_element_set_state (pipeline, s) != GST_STATE_CHANGE_FAILURE);
        fail_unless (gst_element_get_state (pipeline, NULL, NULL, GST_CLOCK_TIME_NONE) ==
            GST_STATE_CHANGE_SUCCESS);
        if (s == GST_STATE_PLAYING)
          g_usleep (100000);
      }
    GstBus *bus = gst_element_get_bus (pipeline);
    GstMessage *error = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    fail_unless (error == NULL);
    gst_object_unref (bus);
    gst_object_unref (pipeline);
    /* what the last run wrote reads */
    if (std::string (format) == "bvh")
      fail_unless (read_bvh (path).num_frames >= 1);
    else
      fail_unless (!read_ndjson (path).empty ());
  }
}
GST_END_TEST;

static void
expect_error (const std::string & description, const std::vector<std::string> & words)
{
  Run r;
  run (description, r);
  fail_unless (r.error != NULL, "no error for %s", description.c_str ());
  const std::string text = r.error_text ();
  for (const std::string & w : words)
    fail_unless (contains (text, w), "%s: \"%s\" lacks \"%s\"", description.c_str (),
        text.c_str (), w.c_str ());
}

GST_START_TEST (test_bad_input)
{
  TempDir dir;
  const std::string file = dir.file ("out.ndjson");
  expect_error (source ("num-buffers=1") + " ! posefilesink pose=truth", {"No file name"});
  expect_error (source ("num-buffers=1") + " ! posefilesink pose=truth "
      "location=/nonexistent/dir/out.ndjson", {"/nonexistent/dir/out.ndjson"});
  expect_error (source ("num-buffers=1") + " ! posefilesink pose=truth location=" + dir.path,
      {dir.path, "directory"});
  /* no pose at all, the wrong kind of pose: the element to put upstream */
  expect_error ("videotestsrc num-buffers=2 ! posefilesink location=" + file,
      {"no pose", "treefilter"});
  expect_error ("videotestsrc num-buffers=2 ! posefilesink pose=truth location=" + file,
      {"no pose", "mocapsrc"});
  expect_error (source ("num-buffers=2") + " ! posefilesink location=" + file,
      {"only mocapsrc's ground truth", "treefilter", "pose=truth"});
  expect_error (source ("num-buffers=2") + " ! posefilesink pose=truth format=bvh body=XXL "
      "location=" + file, {"XXL", "A5"});

  /* a stream that loses its poses: an error, and what was written stays readable */
  const std::string path = dir.file ("partial.ndjson");
  Sink sink (path, "pose", 1 /* truth */, NULL);
  gst_harness_set_src_caps_str (sink.h, "video/x-raw,format=GRAY8,width=16,height=12,"
      "framerate=10/1");
  for (int i = 0; i < 3; i++) {
    GstBuffer *b = timed_buffer (i * GST_SECOND / 10, GST_SECOND / 10);
    add_pose (b, TRUE, GST_MOCAP_TRACKING_TRACKING, i);
    fail_unless_equals_int (sink.push (b), GST_FLOW_OK);
  }
  GstBuffer *b = timed_buffer (3 * GST_SECOND / 10, GST_SECOND / 10);
  add_pose (b, FALSE, GST_MOCAP_TRACKING_TRACKING, 3);
  fail_unless_equals_int (sink.push (b), GST_FLOW_ERROR);
  const std::vector<std::string> errors = sink.messages (GST_MESSAGE_ERROR);
  fail_unless (errors.size () == 1 && contains (errors[0], "only an estimate") &&
      contains (errors[0], "mocapsrc"), "%s", errors.empty () ? "" : errors[0].c_str ());
  fail_unless_equals_int (read_ndjson (path).size (), 3);
}
GST_END_TEST;

static Suite *
posefilesink_suite (void)
{
  Suite *s = suite_create ("posefilesink");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 120);
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_ndjson_matches_the_metas);
  tcase_add_test (tc, test_ndjson_fields_from_crafted_metas);
  tcase_add_test (tc, test_bvh_round_trips_through_our_reader);
  tcase_add_test (tc, test_bvh_lost_frames_gaps_and_every_moment);
  tcase_add_test (tc, test_bvh_frame_rate);
  tcase_add_test (tc, test_bvh_without_any_pose);
  tcase_add_test (tc, test_killed_pipeline_leaves_readable_files);
  tcase_add_test (tc, test_full_device);
  tcase_add_test (tc, test_disk_fills);
  tcase_add_test (tc, test_states_cycle);
  tcase_add_test (tc, test_bad_input);
  return s;
}

GST_CHECK_MAIN (posefilesink);

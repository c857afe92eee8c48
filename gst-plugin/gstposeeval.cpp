/* gst-mocap — poseeval: the estimated pose against the ground truth.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-poseeval
 * @title: poseeval
 *
 * Compares, frame by frame, the pose treefilter estimated with the ground truth mocapsrc
 * attached to the same buffer, and at the end of the stream posts an element message named
 * `poseeval` with the clip's accuracy:
 *
 * * `frames` (uint): frames whose ground truth shows a person (mocapsrc's lead-in does not)
 * * `estimated` (uint): frames with an estimated pose
 * * `lost` (uint): frames where the tracker had lost the person
 * * `diverged` (uint): estimated frames whose 2D error exceeded #GstPoseEval:diverged-px
 * * `err2d-px` (double): mean 2D joint error in pixels, scaled to a 320x240 frame
 * * `max-err2d-px` (double): the worst frame's
 * * `mpjpe-mm` (double): mean 3D joint error (mm) after aligning the roots
 * * `pck` (double): fraction of joints within #GstPoseEval:pck-px (at 320x240)
 * * `verdict` (string): the paper's three outcomes — `fail` (lost or diverged in more than
 *   #GstPoseEval:fail-fraction of the frames), `error` (tracked but the mean 2D error is above
 *   #GstPoseEval:success-px) or `success`
 * * `joints` (GstValueArray of strings), `joint-err2d-px` and `joint-mpjpe-mm` (GstValueArrays
 *   of doubles): the mean 2D error and the mean 3D error (the roots aligned) of each evaluated
 *   joint (all but fingers and toes)
 * * `timestamp`, `stream-time`, `running-time`, `duration` (guint64): of the last frame
 *
 * With #GstPoseEval:per-frame, a `poseeval-frame` message for every frame too (`err2d-px`,
 * `mpjpe-mm`, `pck`, `estimated`, and the times). Buffers pass through untouched.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 -m mocapsrc motion=golf.bvh noise=3 ! bgsubtract ! silpyramid ! treefilter ! \
 *     poseeval ! fakesink
 * ]| Prints the accuracy on the bus at the end.
 *
 * Since: 0.1
 */

#include "gstposeeval.h"

#include <memory>
#include <mutex>
#include <string>

#include <gst/video/video.h>

#include "filter/evaluation.h"
#include "gst/mocap/mocapmeta.h"

GST_DEBUG_CATEGORY_STATIC (gst_pose_eval_debug);
#define GST_CAT_DEFAULT gst_pose_eval_debug

namespace {

const mocap::VerdictOptions kVerdictDefaults;
constexpr gboolean DEFAULT_PER_FRAME = FALSE;

enum {
  PROP_0,
  PROP_SUCCESS_PX,
  PROP_DIVERGED_PX,
  PROP_FAIL_FRACTION,
  PROP_PCK_PX,
  PROP_PER_FRAME,
};

struct Settings {
  mocap::VerdictOptions verdict = kVerdictDefaults;
  gboolean per_frame = DEFAULT_PER_FRAME;
};

struct Inner {
  std::mutex lock;
  Settings settings;
  /* streaming thread */
  std::unique_ptr<mocap::AccuracyAccumulator> accuracy;
  GstClockTime last_pts = GST_CLOCK_TIME_NONE, last_duration = GST_CLOCK_TIME_NONE;
};

mocap::JointSet
joint_set (const GstMocapPoseMeta * meta)
{
  mocap::JointSet s;
  for (int j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    s.camera[j] = glm::vec3 (meta->joints_3d[j][0], meta->joints_3d[j][1], meta->joints_3d[j][2]);
    s.image[j] = glm::vec2 (meta->joints_2d[j][0], meta->joints_2d[j][1]);
  }
  s.width = meta->frame_width ? (float) meta->frame_width : 320.0f;
  return s;
}

}  // namespace

struct _GstPoseEval {
  GstBaseTransform parent;
  Inner *inner;
};

#define gst_pose_eval_parent_class parent_class
G_DEFINE_TYPE (GstPoseEval, gst_pose_eval, GST_TYPE_BASE_TRANSFORM);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (poseeval, "poseeval", GST_RANK_NONE, GST_TYPE_POSE_EVAL,
    GST_DEBUG_CATEGORY_INIT (gst_pose_eval_debug, "poseeval", 0, "mocap pose accuracy"));

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink", GST_PAD_SINK,
    GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src", GST_PAD_SRC,
    GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));

static void
gst_pose_eval_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstPoseEval *self = GST_POSE_EVAL (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_SUCCESS_PX:
      s.verdict.success_px = g_value_get_double (value);
      break;
    case PROP_DIVERGED_PX:
      s.verdict.diverged_px = g_value_get_double (value);
      break;
    case PROP_FAIL_FRACTION:
      s.verdict.fail_fraction = g_value_get_double (value);
      break;
    case PROP_PCK_PX:
      s.verdict.pck_px = g_value_get_double (value);
      break;
    case PROP_PER_FRAME:
      s.per_frame = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_pose_eval_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstPoseEval *self = GST_POSE_EVAL (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  const Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_SUCCESS_PX:
      g_value_set_double (value, s.verdict.success_px);
      break;
    case PROP_DIVERGED_PX:
      g_value_set_double (value, s.verdict.diverged_px);
      break;
    case PROP_FAIL_FRACTION:
      g_value_set_double (value, s.verdict.fail_fraction);
      break;
    case PROP_PCK_PX:
      g_value_set_double (value, s.verdict.pck_px);
      break;
    case PROP_PER_FRAME:
      g_value_set_boolean (value, s.per_frame);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
set_times (GstStructure * s, GstBaseTransform * trans, GstClockTime pts, GstClockTime duration)
{
  const GstSegment *segment = &trans->segment;
  gst_structure_set (s,
      "timestamp", G_TYPE_UINT64, pts,
      "stream-time", G_TYPE_UINT64, gst_segment_to_stream_time (segment, GST_FORMAT_TIME, pts),
      "running-time", G_TYPE_UINT64, gst_segment_to_running_time (segment, GST_FORMAT_TIME,
          pts), "duration", G_TYPE_UINT64, duration, NULL);
}

/* A fresh count, with the thresholds of the moment. */
static void
reset_accuracy (GstPoseEval * self)
{
  mocap::VerdictOptions options;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    options = self->inner->settings.verdict;
  }
  self->inner->accuracy = std::make_unique<mocap::AccuracyAccumulator> (options);
  self->inner->last_pts = self->inner->last_duration = GST_CLOCK_TIME_NONE;
}

static gboolean
gst_pose_eval_start (GstBaseTransform * trans)
{
  reset_accuracy (GST_POSE_EVAL (trans));
  return TRUE;
}

static gboolean
gst_pose_eval_stop (GstBaseTransform * trans)
{
  GST_POSE_EVAL (trans)->inner->accuracy.reset ();
  return TRUE;
}

static GstFlowReturn
gst_pose_eval_transform_ip (GstBaseTransform * trans, GstBuffer * buffer)
{
  GstPoseEval *self = GST_POSE_EVAL (trans);
  Inner *inner = self->inner;
  gboolean per_frame;
  double pck_px;
  {
    std::lock_guard<std::mutex> guard (inner->lock);
    per_frame = inner->settings.per_frame;
    pck_px = inner->settings.verdict.pck_px;
  }
  const GstMocapPoseMeta *truth = gst_buffer_get_mocap_pose_meta (buffer, TRUE);
  const GstMocapPoseMeta *estimate = gst_buffer_get_mocap_pose_meta (buffer, FALSE);
  if (!truth) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED,
        ("poseeval received a frame without a ground-truth pose: its source must be mocapsrc."),
        ("Measure on synthetic video: 'mocapsrc ! bgsubtract ! silpyramid ! treefilter ! "
            "poseeval ! ...'."));
    return GST_FLOW_ERROR;
  }
  if (!estimate) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED,
        ("poseeval received a frame without an estimated pose: put treefilter before it."),
        ("A working chain is 'mocapsrc ! bgsubtract ! silpyramid ! treefilter ! poseeval'."));
    return GST_FLOW_ERROR;
  }
  if (truth->state == GST_MOCAP_TRACKING_LOST) {
    /* nobody in view (mocapsrc's lead-in): nothing to measure */
    return GST_FLOW_OK;
  }
  const bool has_pose = gst_mocap_pose_meta_has_pose (estimate);
  mocap::FrameAccuracy frame;
  if (has_pose) {
    frame = mocap::frameAccuracy (joint_set (estimate), joint_set (truth), pck_px);
    inner->accuracy->add (frame);
  } else {
    inner->accuracy->addMissing (estimate->state == GST_MOCAP_TRACKING_LOST);
  }
  inner->last_pts = GST_BUFFER_PTS (buffer);
  inner->last_duration = GST_BUFFER_DURATION (buffer);

  if (per_frame) {
    GstStructure *s = gst_structure_new ("poseeval-frame",
        "estimated", G_TYPE_BOOLEAN, has_pose,
        "err2d-px", G_TYPE_DOUBLE, frame.err2d_px,
        "mpjpe-mm", G_TYPE_DOUBLE, frame.mpjpe_mm,
        "pck", G_TYPE_DOUBLE, frame.pck, NULL);
    set_times (s, trans, GST_BUFFER_PTS (buffer), GST_BUFFER_DURATION (buffer));
    gst_element_post_message (GST_ELEMENT (self), gst_message_new_element (GST_OBJECT (self), s));
  }
  return GST_FLOW_OK;
}

static void
post_summary (GstPoseEval * self)
{
  const mocap::AccuracyAccumulator *a = self->inner->accuracy.get ();
  if (!a)
    return;
  GValue names = G_VALUE_INIT, errors = G_VALUE_INIT, errors3d = G_VALUE_INIT, v = G_VALUE_INIT;
  gst_value_array_init (&names, mocap::evaluatedJoints ().size ());
  gst_value_array_init (&errors, mocap::evaluatedJoints ().size ());
  gst_value_array_init (&errors3d, mocap::evaluatedJoints ().size ());
  const auto per_joint = a->jointErr2dPx ();
  const auto per_joint_3d = a->jointMpjpeMm ();
  for (int j : mocap::evaluatedJoints ()) {
    g_value_init (&v, G_TYPE_STRING);
    g_value_set_string (&v, gst_mocap_joint_get_name ((guint) j));
    gst_value_array_append_and_take_value (&names, &v);
    v = G_VALUE_INIT;
    g_value_init (&v, G_TYPE_DOUBLE);
    g_value_set_double (&v, per_joint[j]);
    gst_value_array_append_and_take_value (&errors, &v);
    v = G_VALUE_INIT;
    g_value_init (&v, G_TYPE_DOUBLE);
    g_value_set_double (&v, per_joint_3d[j]);
    gst_value_array_append_and_take_value (&errors3d, &v);
    v = G_VALUE_INIT;
  }
  GstStructure *s = gst_structure_new ("poseeval",
      "frames", G_TYPE_UINT, a->frames (),
      "estimated", G_TYPE_UINT, a->estimated (),
      "lost", G_TYPE_UINT, a->lost (),
      "diverged", G_TYPE_UINT, a->diverged (),
      "err2d-px", G_TYPE_DOUBLE, a->err2dPx (),
      "max-err2d-px", G_TYPE_DOUBLE, a->maxErr2dPx (),
      "mpjpe-mm", G_TYPE_DOUBLE, a->mpjpeMm (),
      "pck", G_TYPE_DOUBLE, a->pck (),
      "verdict", G_TYPE_STRING, a->verdict ().c_str (), NULL);
  gst_structure_take_value (s, "joints", &names);
  gst_structure_take_value (s, "joint-err2d-px", &errors);
  gst_structure_take_value (s, "joint-mpjpe-mm", &errors3d);
  set_times (s, GST_BASE_TRANSFORM (self), self->inner->last_pts, self->inner->last_duration);
  GST_INFO_OBJECT (self, "%" GST_PTR_FORMAT, s);
  gst_element_post_message (GST_ELEMENT (self), gst_message_new_element (GST_OBJECT (self), s));
}

static gboolean
gst_pose_eval_sink_event (GstBaseTransform * trans, GstEvent * event)
{
  GstPoseEval *self = GST_POSE_EVAL (trans);
  if (GST_EVENT_TYPE (event) == GST_EVENT_EOS)
    post_summary (self);        /* before EOS reaches the sink, so it is on the bus first */
  else if (GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP)
    reset_accuracy (self);      /* a seek starts a new measurement */
  return GST_BASE_TRANSFORM_CLASS (parent_class)->sink_event (trans, event);
}

static void
gst_pose_eval_finalize (GObject * object)
{
  delete GST_POSE_EVAL (object)->inner;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_pose_eval_init (GstPoseEval * self)
{
  self->inner = new Inner ();
  gst_base_transform_set_passthrough (GST_BASE_TRANSFORM (self), TRUE);
}

static void
gst_pose_eval_class_init (GstPoseEvalClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  const GParamFlags flags = (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
      GST_PARAM_MUTABLE_READY);

  gobject_class->set_property = gst_pose_eval_set_property;
  gobject_class->get_property = gst_pose_eval_get_property;
  gobject_class->finalize = gst_pose_eval_finalize;

  g_object_class_install_property (gobject_class, PROP_SUCCESS_PX,
      g_param_spec_double ("success-px", "Success threshold",
          "A clip whose mean 2D error (pixels at 320x240) is at most this is a success", 0.0,
          1000.0, kVerdictDefaults.success_px, flags));
  g_object_class_install_property (gobject_class, PROP_DIVERGED_PX,
      g_param_spec_double ("diverged-px", "Divergence threshold",
          "A frame whose 2D error (pixels at 320x240) exceeds this has lost the person", 0.0,
          1000.0, kVerdictDefaults.diverged_px, flags));
  g_object_class_install_property (gobject_class, PROP_FAIL_FRACTION,
      g_param_spec_double ("fail-fraction", "Failure fraction",
          "A clip lost or diverged in more than this share of its frames fails", 0.0, 1.0,
          kVerdictDefaults.fail_fraction, flags));
  g_object_class_install_property (gobject_class, PROP_PCK_PX,
      g_param_spec_double ("pck-px", "PCK radius",
          "A joint within this many pixels (at 320x240) of the truth counts as correct", 0.0,
          1000.0, kVerdictDefaults.pck_px, flags));
  g_object_class_install_property (gobject_class, PROP_PER_FRAME,
      g_param_spec_boolean ("per-frame", "Per frame",
          "Post a poseeval-frame message with every frame's errors too", DEFAULT_PER_FRAME,
          (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
              GST_PARAM_MUTABLE_PLAYING)));

  gst_element_class_set_static_metadata (element_class,
      "Pose accuracy", "Filter/Analyzer/Video",
      "Compares estimated poses with mocapsrc's ground truth and posts the accuracy (2D and 3D "
      "joint errors, PCK, fail/error/success) as a \"poseeval\" element message at the end of "
      "the stream",
      "gst-mocap developers");
  gst_element_class_add_static_metadata (element_class, "example",
      "gst-launch-1.0 -m mocapsrc num-buffers=120 ! bgsubtract ! silpyramid ! treefilter ! poseeval ! fakesink");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_pose_eval_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_pose_eval_stop);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_pose_eval_transform_ip);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_pose_eval_sink_event);
  trans_class->transform_ip_on_passthrough = TRUE;
}

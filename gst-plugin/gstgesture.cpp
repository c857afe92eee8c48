/* gst-mocap — gesture: the moves of the paper's game, recognised in the pose stream.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-gesture
 * @title: gesture
 *
 * Recognises, in the poses that treefilter estimates (or mocapsrc's ground truth, with
 * #GstGesture:pose), the five moves of the game of Okada and Stenger's paper, and says so on the
 * bus and on the buffers. The moves, in the person's own terms (facing the camera, their left is
 * the right of the image):
 *
 * * `transfigure`: both arms raised out to the sides, then both hands brought onto the chest
 * * `crouch`: the hips go down, knees bent, and stay down a moment
 * * `sidestep-left`, `sidestep-right`: a step sideways, both feet moving, to the person's own
 *   left or right
 * * `swing-right-arm`: the right hand swung quickly from low to high, the left arm staying down
 * * `raise-lower-arms`: both hands raised above the shoulders and quickly lowered again
 *
 * Each performed move is recognised once, when it is complete (hysteresis: it must be left —
 * standing up, lowering the arm, a new stance — before it can be recognised again). Thresholds
 * are in the person's own body lengths, measured from the stream, and windows in seconds of
 * buffer time, so neither the body's size nor the frame rate matters; docs/elements/gesture.md
 * lists them. Poses whose tracking state is not `tracking` give nothing and drop the moves under
 * way, as do gaps of more than half a second; a seek starts afresh.
 *
 * For every recognised move, unless #GstGesture:post-messages is off, an element message named
 * `gesture`:
 *
 * * `name` (string): the move, as above
 * * `confidence` (double): 0..1, the pose's confidence over the move times how clearly the move
 *   passed its thresholds (0.6 when only just)
 * * `start` (guint64): when the move began, as a buffer timestamp (like `timestamp`)
 * * `timestamp` (guint64): the timestamp of the buffer that completed the move, its end
 * * `stream-time` (guint64), `running-time` (guint64): that buffer's stream and running time
 * * `duration` (guint64): that buffer's duration
 *
 * Every buffer leaves with a #GstMocapGestureMeta: the moves recognised at that frame, and the
 * last one recognised so far (what poseoverlay shows).
 *
 * A buffer without the pose asked for is an error that names the element to put upstream:
 * treefilter for the estimate, mocapsrc for the truth.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 -m mocapsrc motion=models/motions/moves/all-moves.bvh ! \
 *     video/x-raw,width=320,height=240 ! gesture pose=truth ! fakesink
 * ]| The six moves, recognised in mocapsrc's ground truth, printed from the bus.
 * |[
 * gst-launch-1.0 -m v4l2src ! videoconvert ! bgsubtract ! silpyramid ! treefilter ! gesture ! \
 *     fakesink
 * ]| Moves from a camera.
 *
 * Since: 0.1
 */

#include "gstgesture.h"

#include <cmath>
#include <mutex>
#include <optional>
#include <vector>

#include "gesture/recogniser.h"
#include "gst/mocap/mocapmeta.h"
#include "posesample.h"

GST_DEBUG_CATEGORY_STATIC (gst_gesture_debug);
#define GST_CAT_DEFAULT gst_gesture_debug

namespace {

constexpr GstGesturePose DEFAULT_POSE = GST_GESTURE_POSE_ESTIMATE;
constexpr gboolean DEFAULT_POST_MESSAGES = TRUE;
/* Buffers without timestamps are timed from the frame rate; this one when nothing gives it. */
constexpr GstClockTime FALLBACK_FRAME_DURATION = GST_SECOND / 30;

enum {
  PROP_0,
  PROP_POSE,
  PROP_POST_MESSAGES,
};

struct Settings {
  GstGesturePose pose = DEFAULT_POSE;
  gboolean post_messages = DEFAULT_POST_MESSAGES;
};

/* Built in start, dropped in stop. */
struct State {
  mocap::GestureRecogniser recogniser;
  std::optional<GstMocapGesture> last;
  GstClockTime frame_duration = GST_CLOCK_TIME_NONE;    /* of the caps' frame rate */
  GstClockTime last_time = GST_CLOCK_TIME_NONE;
  bool warned_untimed = false;
};

struct Inner {
  std::mutex lock;              /* guards settings */
  Settings settings;
  /* streaming thread only (and start/stop, which it does not overlap) */
  std::optional<State> state;
};

GstClockTime
to_clock_time (double seconds)
{
  return seconds <= 0.0 ? 0 : (GstClockTime) std::llround (seconds * GST_SECOND);
}

}  // namespace

struct _GstGesture {
  GstBaseTransform parent;
  Inner *inner;
};

#define gst_gesture_parent_class parent_class
G_DEFINE_TYPE (GstGesture, gst_gesture, GST_TYPE_BASE_TRANSFORM);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (gesture, "gesture", GST_RANK_NONE, GST_TYPE_GESTURE,
    GST_DEBUG_CATEGORY_INIT (gst_gesture_debug, "gesture", 0, "mocap move recognition"));

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink", GST_PAD_SINK,
    GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src", GST_PAD_SRC,
    GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));

#define GST_TYPE_GESTURE_POSE (gst_gesture_pose_get_type ())
static GType
gst_gesture_pose_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_GESTURE_POSE_ESTIMATE, "The estimate (treefilter)", "estimate"},
    {GST_GESTURE_POSE_TRUTH, "The ground truth (mocapsrc)", "truth"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstGesturePose", values));
  return (GType) type;
}

static void
gst_gesture_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstGesture *self = GST_GESTURE (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_POSE:
      s.pose = (GstGesturePose) g_value_get_enum (value);
      break;
    case PROP_POST_MESSAGES:
      s.post_messages = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_gesture_get_property (GObject * object, guint prop_id, GValue * value, GParamSpec * pspec)
{
  GstGesture *self = GST_GESTURE (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  const Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_POSE:
      g_value_set_enum (value, s.pose);
      break;
    case PROP_POST_MESSAGES:
      g_value_set_boolean (value, s.post_messages);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

/* A fresh recogniser: nothing under way, nothing recognised. */
static void
reset_state (GstGesture * self)
{
  std::optional<State> &state = self->inner->state;
  const GstClockTime frame_duration = state ? state->frame_duration : GST_CLOCK_TIME_NONE;
  state.emplace ();
  state->frame_duration = frame_duration;
}

static gboolean
gst_gesture_start (GstBaseTransform * trans)
{
  reset_state (GST_GESTURE (trans));
  return TRUE;
}

static gboolean
gst_gesture_stop (GstBaseTransform * trans)
{
  GST_GESTURE (trans)->inner->state.reset ();
  return TRUE;
}

static gboolean
gst_gesture_set_caps (GstBaseTransform * trans, GstCaps * incaps, GstCaps * outcaps)
{
  GstGesture *self = GST_GESTURE (trans);
  gint fps_n = 0, fps_d = 1;
  const GstStructure *s = gst_caps_get_structure (incaps, 0);
  State *state = self->inner->state ? &*self->inner->state : nullptr;
  if (state) {
    state->frame_duration = gst_structure_get_fraction (s, "framerate", &fps_n, &fps_d) &&
        fps_n > 0 ? gst_util_uint64_scale_int (GST_SECOND, fps_d, fps_n) : GST_CLOCK_TIME_NONE;
  }
  return TRUE;
}

static gboolean
gst_gesture_sink_event (GstBaseTransform * trans, GstEvent * event)
{
  GstGesture *self = GST_GESTURE (trans);
  /* a seek or a new stream: what was under way is gone */
  if ((GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP ||
          GST_EVENT_TYPE (event) == GST_EVENT_STREAM_START) && self->inner->state)
    reset_state (self);
  return GST_BASE_TRANSFORM_CLASS (parent_class)->sink_event (trans, event);
}

/* The error for a buffer without the pose asked for, naming what to put upstream. */
static GstFlowReturn
missing_pose (GstGesture * self, gboolean truth, GstBuffer * buffer)
{
  const gboolean other = gst_buffer_get_mocap_pose_meta (buffer, !truth) != NULL;
  gchar *at = g_strdup_printf ("%" GST_TIME_FORMAT, GST_TIME_ARGS (GST_BUFFER_PTS (buffer)));
  if (!truth)
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("No estimated pose on the buffer at %s: %s "
            "recognises moves in the poses treefilter estimates, so treefilter must come "
            "before it.", at, GST_OBJECT_NAME (self)), ("%sA working chain: ... ! bgsubtract ! "
            "silpyramid ! treefilter ! gesture ! ... To read mocapsrc's ground truth instead, "
            "set pose=truth.", other ? "The buffer carries only mocapsrc's ground truth. " : ""));
  else
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("No ground-truth pose on the buffer at %s: with "
            "pose=truth %s reads the truth that mocapsrc attaches, so mocapsrc must be the "
            "source.", at, GST_OBJECT_NAME (self)), ("%sA working chain: mocapsrc ! ... ! gesture "
            "pose=truth ! ... To read treefilter's estimate instead, set pose=estimate.",
            other ? "The buffer carries only an estimate. " : ""));
  g_free (at);
  return GST_FLOW_ERROR;
}

/* The buffer's time; untimed buffers follow the previous one by a frame. */
static GstClockTime
buffer_time (GstGesture * self, State & state, GstBuffer * buffer)
{
  GstClockTime time = GST_BUFFER_PTS (buffer);
  if (!GST_CLOCK_TIME_IS_VALID (time)) {
    if (!state.warned_untimed) {
      GST_WARNING_OBJECT (self, "buffers without timestamps: timing them from the frame rate");
      state.warned_untimed = true;
    }
    GstClockTime step = GST_BUFFER_DURATION (buffer);
    if (!GST_CLOCK_TIME_IS_VALID (step))
      step = GST_CLOCK_TIME_IS_VALID (state.frame_duration) ? state.frame_duration :
          FALLBACK_FRAME_DURATION;
    time = GST_CLOCK_TIME_IS_VALID (state.last_time) ? state.last_time + step : 0;
  }
  state.last_time = time;
  return time;
}

static GstMocapGesture
meta_gesture (const mocap::Gesture & g)
{
  GstMocapGesture out = { };
  g_strlcpy (out.name, mocap::moveName (g.move), sizeof (out.name));
  out.confidence = g.confidence;
  out.start = to_clock_time (g.start);
  out.end = to_clock_time (g.end);
  return out;
}

static GstMessage *
gesture_message (GstGesture * self, const GstMocapGesture & g, GstClockTime time,
    GstClockTime duration)
{
  const GstSegment *segment = &GST_BASE_TRANSFORM (self)->segment;
  GstStructure *s = gst_structure_new ("gesture",
      "name", G_TYPE_STRING, g.name,
      "confidence", G_TYPE_DOUBLE, (gdouble) g.confidence,
      "start", G_TYPE_UINT64, g.start,
      "timestamp", G_TYPE_UINT64, time,
      "stream-time", G_TYPE_UINT64, gst_segment_to_stream_time (segment, GST_FORMAT_TIME, time),
      "running-time", G_TYPE_UINT64, gst_segment_to_running_time (segment, GST_FORMAT_TIME,
          time), "duration", G_TYPE_UINT64, duration, NULL);
  return gst_message_new_element (GST_OBJECT (self), s);
}

static GstFlowReturn
gst_gesture_transform_ip (GstBaseTransform * trans, GstBuffer * buffer)
{
  GstGesture *self = GST_GESTURE (trans);
  Settings settings;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    settings = self->inner->settings;
  }
  if (!self->inner->state) {
    GST_ELEMENT_ERROR (self, CORE, STATE_CHANGE, (NULL), ("a buffer before start"));
    return GST_FLOW_ERROR;
  }
  State & state = *self->inner->state;
  const gboolean truth = settings.pose == GST_GESTURE_POSE_TRUTH;
  const GstMocapPoseMeta *pose = gst_buffer_get_mocap_pose_meta (buffer, truth);
  if (!pose)
    return missing_pose (self, truth, buffer);

  const GstClockTime time = buffer_time (self, state, buffer);
  const std::vector<mocap::Gesture> found =
      state.recogniser.update (mocap::gst::poseSample (*pose, (double) time / GST_SECOND));

  /* One gesture meta a buffer: an earlier gesture element's gives way to ours. */
  GstMocapGestureMeta *previous = gst_buffer_get_mocap_gesture_meta (buffer);
  if (previous)
    gst_buffer_remove_meta (buffer, (GstMeta *) previous);
  GstMocapGestureMeta *meta = gst_buffer_add_mocap_gesture_meta (buffer);
  std::vector<GstMocapGesture> recognised;
  for (const mocap::Gesture & g : found) {
    recognised.push_back (meta_gesture (g));
    state.last = recognised.back ();
    GST_INFO_OBJECT (self, "%s from %" GST_TIME_FORMAT " to %" GST_TIME_FORMAT
        ", confidence %.2f", recognised.back ().name, GST_TIME_ARGS (recognised.back ().start),
        GST_TIME_ARGS (time), g.confidence);
    if (meta->n_recognised < GST_MOCAP_MAX_GESTURES)
      meta->recognised[meta->n_recognised++] = recognised.back ();
  }
  meta->has_last = state.last.has_value ();
  if (state.last)
    meta->last = *state.last;

  if (settings.post_messages)
    for (const GstMocapGesture & g : recognised)
      gst_element_post_message (GST_ELEMENT (self), gesture_message (self, g, time,
              GST_BUFFER_DURATION (buffer)));
  return GST_FLOW_OK;
}

static void
gst_gesture_finalize (GObject * object)
{
  delete GST_GESTURE (object)->inner;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_gesture_init (GstGesture * self)
{
  self->inner = new Inner ();
  /* the gesture meta goes on every buffer, which must then be writable: never passthrough */
  gst_base_transform_set_passthrough (GST_BASE_TRANSFORM (self), FALSE);
  gst_base_transform_set_in_place (GST_BASE_TRANSFORM (self), TRUE);
}

static void
gst_gesture_class_init (GstGestureClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);

  gobject_class->set_property = gst_gesture_set_property;
  gobject_class->get_property = gst_gesture_get_property;
  gobject_class->finalize = gst_gesture_finalize;

  /**
   * GstGesture:pose:
   *
   * Which pose to read: treefilter's estimate, or mocapsrc's ground truth (to try the
   * recogniser, or measure it, on synthetic video without tracking).
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_POSE,
      g_param_spec_enum ("pose", "Pose",
          "Which pose meta to recognise moves in: treefilter's estimate, or mocapsrc's ground "
          "truth", GST_TYPE_GESTURE_POSE, DEFAULT_POSE,
          (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  /**
   * GstGesture:post-messages:
   *
   * Post a `gesture` element message for every recognised move. The gesture meta goes on the
   * buffers either way.
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_POST_MESSAGES,
      g_param_spec_boolean ("post-messages", "Post messages",
          "Post a \"gesture\" element message for every recognised move (the gesture meta is "
          "attached either way)", DEFAULT_POST_MESSAGES,
          (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
              GST_PARAM_MUTABLE_PLAYING)));

  gst_element_class_set_static_metadata (element_class,
      "Move recognition", "Filter/Analyzer/Video",
      "Recognises the game's moves (transfigure, crouch, sidestep-left/right, swing-right-arm, "
      "raise-lower-arms) in the pose stream; posts a \"gesture\" message for each and attaches "
      "a gesture meta to every buffer", "gst-mocap developers");
  gst_element_class_add_static_metadata (element_class, "example",
      "gst-launch-1.0 -m mocapsrc ! bgsubtract ! silpyramid ! treefilter ! gesture ! fakesink");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_gesture_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_gesture_stop);
  trans_class->set_caps = GST_DEBUG_FUNCPTR (gst_gesture_set_caps);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_gesture_sink_event);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_gesture_transform_ip);

  gst_type_mark_as_plugin_api (GST_TYPE_GESTURE_POSE, (GstPluginAPIFlags) 0);
}

/* gst-mocap — poseoverlay: the estimated 3D body model drawn over the video.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-poseoverlay
 * @title: poseoverlay
 *
 * Draws the pose of every buffer over the frame, as Figure 5 of Okada & Stenger shows their
 * tracker's results: the body model in the estimated pose, rendered with OSMesa and blended in
 * with #GstPoseOverlay:alpha. The pose is the #GstMocapPoseMeta that treefilter attaches, or
 * mocapsrc's ground truth (#GstPoseOverlay:pose). #GstPoseOverlay:mode chooses what is drawn:
 *
 * * `mesh`: the body model shaded, with a dark outline: its left limbs sky blue, its right
 *   limbs orange, torso and head light grey (so that a front/back confusion shows).
 * * `skeleton`: the bones between the pose's 2D joints and the joints as dots, in the same
 *   colours; the body parts the pose marks as hidden (self-occluded) grey and dashed.
 * * `silhouette`: the silhouette bgsubtract observed (its #GstMocapSilhouetteMeta) against the
 *   model's: yellow where they agree, magenta where only the observation is, blue where only
 *   the model is — the pixels the silhouette distance of the tracker counts.
 * * `all`: the mesh where the observation agrees, tinted blue where it does not cover the model,
 *   magenta where the observation has no model, and the skeleton on top.
 *
 * A panel in the top-left corner (#GstPoseOverlay:show-text) gives the tracking state, the
 * confidence, and the last move the gesture element recognised (highlighted for a second after
 * it was). When the track is lost it says "lost" and no body is drawn.
 *
 * The overlay lines up with the frame at any size: the pose meta's 2D joints are in the
 * buffer's pixels (videoscale rescales them), and the projection that relates them to the 3D
 * joints is fitted to the pose itself, every frame, so the rendered mesh's joints fall on the 2D
 * joints however the buffer was scaled upstream. The body model is the one the pose names (its
 * `body`), loaded on the first frame and again when the name changes; for a name that is no
 * body model the element warns and draws the skeleton only.
 *
 * A buffer without a pose meta of the kind asked for is an error that says which element to
 * put upstream.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 v4l2src ! videoconvert ! bgsubtract ! silpyramid ! treefilter ! \
 *     poseoverlay ! videoconvert ! autovideosink
 * ]| The tracker's estimate over the camera's picture.
 * |[
 * gst-launch-1.0 mocapsrc ! poseoverlay pose=truth mode=skeleton ! videoconvert ! autovideosink
 * ]| mocapsrc's ground truth as a skeleton.
 * |[
 * gst-launch-1.0 mocapsrc lead-in=1 ! bgsubtract learn-frames=20 ! videoscale ! \
 *     video/x-raw,width=320,height=240 ! poseoverlay pose=truth mode=silhouette ! \
 *     videoconvert ! autovideosink
 * ]| The observed silhouette against the true one, after a rescale.
 *
 * Since: 0.1
 */

#include "gstposeoverlay.h"

#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "gst/mocap/mocapmeta.h"
#include "mocapcommon.h"
#include "overlay/pose_overlay.h"
#include "overlay/projection_fit.h"
#include "render/renderer.h"

GST_DEBUG_CATEGORY_STATIC (gst_pose_overlay_debug);
#define GST_CAT_DEFAULT gst_pose_overlay_debug

namespace {

constexpr GstPoseOverlayPose DEFAULT_POSE = GST_POSE_OVERLAY_POSE_ESTIMATE;
constexpr GstPoseOverlayMode DEFAULT_MODE = GST_POSE_OVERLAY_MODE_MESH;
const mocap::OverlayOptions kOverlayDefaults;
const gdouble DEFAULT_ALPHA = kOverlayDefaults.alpha;
constexpr gboolean DEFAULT_SHOW_TEXT = TRUE;
/* How long a recognised move stays highlighted in the panel. */
constexpr GstClockTime GESTURE_HIGHLIGHT = GST_SECOND;
/* Frames narrower than this (px) get the panel's short form. */
constexpr gint NARROW_FRAME = 400;
/* A fit worse than this (px) means the 2D joints are no projection of the 3D ones. */
constexpr gdouble FIT_WARN_PX = 1.0;

/* Status colours, BGR. */
const cv::Scalar kTrackingColour (90, 230, 90);
const cv::Scalar kInitialisingColour (60, 220, 255);
const cv::Scalar kLostColour (80, 80, 255);
const cv::Scalar kGestureColour (235, 235, 235);
const cv::Scalar kGestureNewColour (40, 230, 255);

enum {
  PROP_0,
  PROP_POSE,
  PROP_MODE,
  PROP_ALPHA,
  PROP_SHOW_TEXT,
};

struct Settings {
  GstPoseOverlayPose pose = DEFAULT_POSE;
  GstPoseOverlayMode mode = DEFAULT_MODE;
  gdouble alpha = DEFAULT_ALPHA;
  gboolean show_text = DEFAULT_SHOW_TEXT;
};

/* Built in start, dropped in stop; used by the streaming thread only. */
struct State {
  std::unique_ptr<mocap::Renderer> renderer;    /* made in the streaming thread, on first use */
  bool renderer_failed = false;
  std::unique_ptr<mocap::BodyModelLoader> loader;
  std::optional<mocap::BodyModel> body;
  std::string body_name;        /* the name `body` was loaded (or failed to load) for */
  bool body_tried = false;
  mocap::PoseOverlay painter;
  bool warned_no_silhouette = false;
  bool warned_fit = false;
};

struct Inner {
  std::mutex lock;
  Settings settings;
  std::unique_ptr<State> state;
};

}  // namespace

struct _GstPoseOverlay {
  GstVideoFilter parent;
  Inner *inner;
};

#define gst_pose_overlay_parent_class parent_class
G_DEFINE_TYPE (GstPoseOverlay, gst_pose_overlay, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (poseoverlay, "poseoverlay", GST_RANK_NONE,
    GST_TYPE_POSE_OVERLAY, GST_DEBUG_CATEGORY_INIT (gst_pose_overlay_debug, "poseoverlay", 0,
        "mocap pose overlay"));

/* Any size up to the renderer's largest image. */
#define POSE_OVERLAY_CAPS "video/x-raw, format = (string) " MOCAP_VIDEO_FORMATS ", " \
  "width = (int) [ 1, 16384 ], height = (int) [ 1, 16384 ], " \
  "framerate = (fraction) [ 0/1, 2147483647/1 ]"

#define GST_TYPE_POSE_OVERLAY_MODE (gst_pose_overlay_mode_get_type ())
static GType
gst_pose_overlay_mode_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_POSE_OVERLAY_MODE_MESH, "The body model, shaded, in the pose", "mesh"},
    {GST_POSE_OVERLAY_MODE_SKELETON, "Bones between the 2D joints, joints as dots; hidden "
          "parts grey and dashed", "skeleton"},
    {GST_POSE_OVERLAY_MODE_SILHOUETTE, "The observed silhouette against the model's: agreement "
          "yellow, observation only magenta, model only blue", "silhouette"},
    {GST_POSE_OVERLAY_MODE_ALL, "The mesh with the silhouette's disagreements, and the "
          "skeleton", "all"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstPoseOverlayMode", values));
  return (GType) type;
}

#define GST_TYPE_POSE_OVERLAY_POSE (gst_pose_overlay_pose_get_type ())
static GType
gst_pose_overlay_pose_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_POSE_OVERLAY_POSE_ESTIMATE, "The estimate (treefilter)", "estimate"},
    {GST_POSE_OVERLAY_POSE_TRUTH, "The ground truth (mocapsrc)", "truth"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstPoseOverlayPose", values));
  return (GType) type;
}

static void
gst_pose_overlay_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstPoseOverlay *self = GST_POSE_OVERLAY (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_POSE:
      s.pose = (GstPoseOverlayPose) g_value_get_enum (value);
      break;
    case PROP_MODE:
      s.mode = (GstPoseOverlayMode) g_value_get_enum (value);
      break;
    case PROP_ALPHA:
      s.alpha = g_value_get_double (value);
      break;
    case PROP_SHOW_TEXT:
      s.show_text = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_pose_overlay_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstPoseOverlay *self = GST_POSE_OVERLAY (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  const Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_POSE:
      g_value_set_enum (value, s.pose);
      break;
    case PROP_MODE:
      g_value_set_enum (value, s.mode);
      break;
    case PROP_ALPHA:
      g_value_set_double (value, s.alpha);
      break;
    case PROP_SHOW_TEXT:
      g_value_set_boolean (value, s.show_text);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static gboolean
gst_pose_overlay_start (GstBaseTransform * trans)
{
  GstPoseOverlay *self = GST_POSE_OVERLAY (trans);
  self->inner->state = std::make_unique<State> ();
  return TRUE;
}

static gboolean
gst_pose_overlay_stop (GstBaseTransform * trans)
{
  GstPoseOverlay *self = GST_POSE_OVERLAY (trans);
  self->inner->state.reset ();
  return TRUE;
}

static std::string
fixed_string (const gchar * text, gsize size)
{
  return std::string (text, strnlen (text, size));
}

/* The error for a buffer without the pose asked for, naming what to put upstream. */
static GstFlowReturn
missing_pose (GstPoseOverlay * self, gboolean truth, GstBuffer * buffer)
{
  const gboolean other = gst_buffer_get_mocap_pose_meta (buffer, !truth) != NULL;
  const gchar *name = GST_OBJECT_NAME (self);
  gchar *at = g_strdup_printf ("The buffer at %" GST_TIME_FORMAT,
      GST_TIME_ARGS (GST_BUFFER_PTS (buffer)));
  if (!truth && other)
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("%s carries no estimated pose, only mocapsrc's "
            "ground truth.", at), ("Put treefilter upstream of %s to draw its estimate "
            "(... ! bgsubtract ! silpyramid ! treefilter ! poseoverlay), or set pose=truth to "
            "draw the truth.", name));
  else if (!truth)
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("%s carries no pose.", at), ("%s draws the pose "
            "that treefilter estimates: put treefilter upstream of it (... ! bgsubtract ! "
            "silpyramid ! treefilter ! poseoverlay).", name));
  else if (other)
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("%s carries no ground-truth pose, only an "
            "estimate.", at), ("With pose=truth %s draws the truth that mocapsrc attaches: put "
            "mocapsrc at the head of the pipeline, or set pose=estimate to draw the estimate.",
            name));
  else
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("%s carries no pose.", at), ("With pose=truth "
            "%s draws the ground truth that mocapsrc attaches: put mocapsrc upstream of it "
            "(mocapsrc ! ... ! poseoverlay pose=truth).", name));
  g_free (at);
  return GST_FLOW_ERROR;
}

/* The body model the pose names, loaded when the name changes; NULL (after a warning, once per
 * name) when it is no body model. */
static const mocap::BodyModel *
body_for (GstPoseOverlay * self, State & state, const std::string & name)
{
  if (state.body_tried && name == state.body_name)
    return state.body ? &*state.body : nullptr;
  state.body_tried = true;
  state.body_name = name;
  state.body.reset ();
  if (name.empty ()) {
    GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("The pose names no body model: drawing the "
            "skeleton only."), (NULL));
    return nullptr;
  }
  try {
    if (!state.loader)
      state.loader = std::make_unique<mocap::BodyModelLoader> ();
    const gint64 start = g_get_monotonic_time ();
    state.body = state.loader->load (name);
    GST_INFO_OBJECT (self, "body %s loaded in %.0f ms", name.c_str (),
        (g_get_monotonic_time () - start) / 1000.0);
  }
  catch (const std::exception & e) {
    GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("The pose's body \"%s\" is not a body model: "
            "drawing the skeleton only.", name.c_str ()), ("%s", e.what ()));
    return nullptr;
  }
  return &*state.body;
}

/* The element's renderer, made on first use in the streaming thread (OpenGL contexts belong to
 * threads); NULL (after a warning, once) when OSMesa cannot make one. */
static mocap::Renderer *
renderer_for (GstPoseOverlay * self, State & state)
{
  if (!state.renderer && !state.renderer_failed) {
    try {
      state.renderer = std::make_unique<mocap::Renderer> ();
      GST_INFO_OBJECT (self, "rendering with %s", state.renderer->driver ().c_str ());
    }
    catch (const std::exception & e) {
      state.renderer_failed = true;
      GST_ELEMENT_WARNING (self, LIBRARY, INIT, ("Cannot render the body model: drawing the "
              "skeleton only."), ("OSMesa: %s", e.what ()));
    }
  }
  return state.renderer.get ();
}

/* The meta's pose, its 2D joints in pixels of a `width`×`height` frame (the meta says which
 * size they refer to; videoscale keeps that right, this covers an element that did not). */
static mocap::CameraFramePose
camera_frame_pose (const GstMocapPoseMeta * meta, gint width, gint height)
{
  const gdouble sx = meta->frame_width ? (gdouble) width / meta->frame_width : 1.0;
  const gdouble sy = meta->frame_height ? (gdouble) height / meta->frame_height : 1.0;
  mocap::CameraFramePose pose;
  pose.root = glm::vec3 (meta->root_position[0], meta->root_position[1],
      meta->root_position[2]);
  for (int j = 0; j < mocap::kNumJoints; j++) {
    const gfloat *q = meta->joint_rotations[j];
    pose.rotations[j] = glm::quat (q[3], q[0], q[1], q[2]);
    pose.joints_camera[j] = glm::vec3 (meta->joints_3d[j][0], meta->joints_3d[j][1],
        meta->joints_3d[j][2]);
    pose.joints_image[j] = glm::vec2 ((meta->joints_2d[j][0] + 0.5) * sx - 0.5,
        (meta->joints_2d[j][1] + 0.5) * sy - 0.5);
  }
  pose.occluded_parts = meta->occluded_parts;
  return pose;
}

/* Blends `patch` into its rectangle of `frame`, through a view of the frame that is just that
 * rectangle (paintFrame then touches nothing else). Subsampled chroma needs the view to start on
 * a whole chroma sample: the rectangle grows to even coordinates, with transparent pixels. */
static void
paint_patch (GstVideoFrame * frame, const mocap::OverlayPatch & patch)
{
  if (patch.empty ())
    return;
  const GstVideoFormatInfo *finfo = frame->info.finfo;
  gint x_align = 1, y_align = 1;
  for (guint c = 0; c < GST_VIDEO_FORMAT_INFO_N_COMPONENTS (finfo); c++) {
    x_align = MAX (x_align, 1 << GST_VIDEO_FORMAT_INFO_W_SUB (finfo, c));
    y_align = MAX (y_align, 1 << GST_VIDEO_FORMAT_INFO_H_SUB (finfo, c));
  }
  const gint width = GST_VIDEO_FRAME_WIDTH (frame), height = GST_VIDEO_FRAME_HEIGHT (frame);
  const cv::Rect r = patch.rect & cv::Rect (0, 0, width, height);
  if (r.empty ())
    return;
  const gint x0 = r.x - r.x % x_align, y0 = r.y - r.y % y_align;
  const gint x1 = MIN (width, (r.br ().x + x_align - 1) / x_align * x_align);
  const gint y1 = MIN (height, (r.br ().y + y_align - 1) / y_align * y_align);
  cv::Mat bgr = patch.bgr (r - patch.rect.tl ()), alpha = patch.alpha (r - patch.rect.tl ());
  if (x0 != r.x || y0 != r.y || x1 != r.br ().x || y1 != r.br ().y) {
    const int top = r.y - y0, left = r.x - x0, bottom = y1 - r.br ().y, right = x1 - r.br ().x;
    cv::copyMakeBorder (bgr, bgr, top, bottom, left, right, cv::BORDER_CONSTANT, cv::Scalar ());
    cv::copyMakeBorder (alpha, alpha, top, bottom, left, right, cv::BORDER_CONSTANT,
        cv::Scalar ());
  }

  GstVideoFrame view = *frame;
  view.info.width = x1 - x0;
  view.info.height = y1 - y0;
  for (guint c = 0; c < GST_VIDEO_FORMAT_INFO_N_COMPONENTS (finfo); c++) {
    const guint plane = GST_VIDEO_FORMAT_INFO_PLANE (finfo, c);
    const gsize offset = (gsize) (y0 >> GST_VIDEO_FORMAT_INFO_H_SUB (finfo, c)) *
        GST_VIDEO_FRAME_PLANE_STRIDE (frame, plane) +
        (gsize) (x0 >> GST_VIDEO_FORMAT_INFO_W_SUB (finfo, c)) *
        GST_VIDEO_FRAME_COMP_PSTRIDE (frame, c);
    view.data[plane] = (guint8 *) frame->data[plane] + offset;
  }
  mocap::gst::paintFrame (&view, bgr, alpha);
}

/* The panel's text. Frames narrower than NARROW_FRAME get the short form ("tracking 0.87"). */
static std::vector<mocap::StatusLine>
status_lines (const GstMocapPoseMeta * meta, const GstMocapGestureMeta * gestures,
    GstClockTime pts, gint width)
{
  const bool narrow = width < NARROW_FRAME;
  std::vector<mocap::StatusLine> lines;
  const char *suffix = meta->ground_truth && !narrow ? "  (truth)" : "";
  const char *confidence = narrow ? " " : "  confidence ";
  gchar *text;
  switch (meta->state) {
    case GST_MOCAP_TRACKING_TRACKING:
      text = g_strdup_printf ("tracking%s%.2f%s", confidence, meta->confidence, suffix);
      lines.push_back ({text, kTrackingColour});
      break;
    case GST_MOCAP_TRACKING_INITIALISING:
      text = g_strdup_printf ("initialising%s%.2f%s", confidence, meta->confidence, suffix);
      lines.push_back ({text, kInitialisingColour});
      break;
    default:
      text = g_strdup_printf ("lost%s", suffix);
      lines.push_back ({text, kLostColour});
      break;
  }
  g_free (text);
  if (gestures && gestures->has_last) {
    const GstMocapGesture & g = gestures->last;
    const bool recent = gestures->n_recognised > 0 || (GST_CLOCK_TIME_IS_VALID (pts) &&
        GST_CLOCK_TIME_IS_VALID (g.end) && pts >= g.end && pts - g.end < GESTURE_HIGHLIGHT);
    lines.push_back ({(narrow ? "" : "gesture: ") + fixed_string (g.name, sizeof g.name),
          recent ? kGestureNewColour : kGestureColour});
  }
  return lines;
}

static GstFlowReturn
gst_pose_overlay_transform_frame_ip (GstVideoFilter * filter, GstVideoFrame * frame)
{
  GstPoseOverlay *self = GST_POSE_OVERLAY (filter);
  Settings settings;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    settings = self->inner->settings;
  }
  State *state = self->inner->state.get ();
  if (!state) {
    GST_ELEMENT_ERROR (self, CORE, STATE_CHANGE, (NULL), ("a buffer before start"));
    return GST_FLOW_ERROR;
  }
  GstBuffer *buffer = frame->buffer;
  const gboolean truth = settings.pose == GST_POSE_OVERLAY_POSE_TRUTH;
  const GstMocapPoseMeta *meta = gst_buffer_get_mocap_pose_meta (buffer, truth);
  if (!meta)
    return missing_pose (self, truth, buffer);

  const gint64 start = g_get_monotonic_time ();
  const gint width = GST_VIDEO_FRAME_WIDTH (frame), height = GST_VIDEO_FRAME_HEIGHT (frame);
  const cv::Size size (width, height);
  const mocap::CameraFramePose pose = camera_frame_pose (meta, width, height);

  /* Where the pose lies in this frame: the projection fitted to its own joints. A pose meta
   * that holds no pose (lost, or initialising without a candidate yet) has no fit. */
  std::optional<mocap::ProjectionFit> fit;
  if (gst_mocap_pose_meta_has_pose (meta) && pose.Check ()) {
    const std::vector<glm::vec3> points (pose.joints_camera.begin (), pose.joints_camera.end ());
    const std::vector<glm::vec2> pixels (pose.joints_image.begin (), pose.joints_image.end ());
    fit = mocap::fitProjection (points, pixels, width, height);
  }
  if (fit && fit->rms_px > FIT_WARN_PX && !state->warned_fit) {
    state->warned_fit = true;
    GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("The pose's 2D joints are not a projection of "
            "its 3D joints (%.1f px apart): the body model may not line up with them.",
            fit->rms_px), ("fitted fx %.1f fy %.1f cx %.1f cy %.1f from %d joints",
            fit->intrinsics.fx, fit->intrinsics.fy, fit->intrinsics.cx, fit->intrinsics.cy,
            fit->points));
  }

  double joint_error = -1.0;
  if (fit) {
    mocap::OverlayOptions options;
    const GstPoseOverlayMode mode = settings.mode;
    options.mesh = mode == GST_POSE_OVERLAY_MODE_MESH || mode == GST_POSE_OVERLAY_MODE_ALL;
    options.skeleton = mode == GST_POSE_OVERLAY_MODE_SKELETON || mode == GST_POSE_OVERLAY_MODE_ALL;
    options.silhouette = mode == GST_POSE_OVERLAY_MODE_SILHOUETTE ||
        mode == GST_POSE_OVERLAY_MODE_ALL;
    options.alpha = (float) settings.alpha;

    const mocap::BodyModel *body = nullptr;
    mocap::Renderer *renderer = nullptr;
    if (options.mesh || options.silhouette) {
      body = body_for (self, *state, fixed_string (meta->body, sizeof meta->body));
      renderer = body ? renderer_for (self, *state) : nullptr;
      if (!renderer) {
        options.mesh = options.silhouette = false;
        options.skeleton = true;
      }
    }
    cv::Mat observed;
    if (options.silhouette) {
      const GstMocapSilhouetteMeta *silhouette = gst_buffer_get_mocap_silhouette_meta (buffer);
      if (silhouette && silhouette->state == GST_MOCAP_SILHOUETTE_READY &&
          silhouette->mask.data && silhouette->mask.format == GST_MOCAP_PLANE_U8)
        observed = mocap::gst::planeMat (silhouette->mask);
      if (!silhouette && !state->warned_no_silhouette) {
        state->warned_no_silhouette = true;
        GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("The frames carry no silhouette: the "
                "overlay shows the model's silhouette alone."), ("mode=%s compares the "
                "silhouette that bgsubtract observes with the model's: put bgsubtract "
                "upstream of %s.", mode == GST_POSE_OVERLAY_MODE_ALL ? "all" : "silhouette",
                GST_OBJECT_NAME (self)));
      }
    }

    mocap::Camera camera;
    camera.intrinsics = fit->intrinsics;
    try {
      const mocap::OverlayPatch patch = state->painter.draw (renderer, body, camera, pose,
          observed, options);
      paint_patch (frame, patch);
      joint_error = state->painter.jointErrorPx ();
    }
    catch (const std::exception & e) {
      GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Could not draw the pose."), ("%s", e.what ()));
      return GST_FLOW_ERROR;
    }
  }

  if (settings.show_text)
    paint_patch (frame, mocap::drawStatusPanel (status_lines (meta,
                gst_buffer_get_mocap_gesture_meta (buffer), GST_BUFFER_PTS (buffer), width),
            size));

  GST_LOG_OBJECT (self, "%" GST_TIME_FORMAT ": drawn in %.3f ms; projection fit %.4f px rms, "
      "model joints %.4f px from the 2D joints", GST_TIME_ARGS (GST_BUFFER_PTS (buffer)),
      (g_get_monotonic_time () - start) / 1000.0, fit ? fit->rms_px : -1.0, joint_error);
  return GST_FLOW_OK;
}

static GstFlowReturn
gst_pose_overlay_transform_ip (GstBaseTransform * trans, GstBuffer * buffer)
{
  if (!mocap::gst::checkFrame (GST_ELEMENT (trans), buffer, &GST_VIDEO_FILTER (trans)->in_info))
    return GST_FLOW_ERROR;
  return GST_BASE_TRANSFORM_CLASS (parent_class)->transform_ip (trans, buffer);
}

static void
gst_pose_overlay_finalize (GObject * object)
{
  GstPoseOverlay *self = GST_POSE_OVERLAY (object);
  delete self->inner;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_pose_overlay_init (GstPoseOverlay * self)
{
  self->inner = new Inner ();
}

static void
gst_pose_overlay_class_init (GstPoseOverlayClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const GParamFlags playing = (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
      GST_PARAM_MUTABLE_PLAYING);

  gobject_class->set_property = gst_pose_overlay_set_property;
  gobject_class->get_property = gst_pose_overlay_get_property;
  gobject_class->finalize = gst_pose_overlay_finalize;

  /**
   * GstPoseOverlay:pose:
   *
   * Which pose meta to draw: treefilter's estimate or mocapsrc's ground truth. A buffer without
   * it is an error.
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_POSE,
      g_param_spec_enum ("pose", "Pose",
          "Which pose to draw: the estimate (treefilter's pose meta) or the ground truth "
          "(mocapsrc's)", GST_TYPE_POSE_OVERLAY_POSE, DEFAULT_POSE, playing));
  /**
   * GstPoseOverlay:mode:
   *
   * What to draw: the shaded body model, the skeleton, the observed silhouette against the
   * model's, or all of them.
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_MODE,
      g_param_spec_enum ("mode", "Mode",
          "What to draw: the shaded body model, the skeleton, the observed silhouette against "
          "the model's (needs bgsubtract upstream), or all", GST_TYPE_POSE_OVERLAY_MODE,
          DEFAULT_MODE, playing));
  /**
   * GstPoseOverlay:alpha:
   *
   * Opacity of the mesh and of the silhouette colours; the skeleton and the text are opaque.
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_ALPHA,
      g_param_spec_double ("alpha", "Alpha",
          "Opacity of the body model and the silhouette colours (0: invisible, 1: opaque); "
          "bones and text are always opaque", 0.0, 1.0, DEFAULT_ALPHA, playing));
  /**
   * GstPoseOverlay:show-text:
   *
   * Whether to show the panel with the tracking state, the confidence and the last gesture in
   * the top-left corner.
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_TEXT,
      g_param_spec_boolean ("show-text", "Show text",
          "Show the tracking state, the confidence and the last gesture in the top-left corner",
          DEFAULT_SHOW_TEXT, playing));

  gst_element_class_set_static_metadata (element_class,
      "Pose overlay", "Filter/Effect/Video",
      "Draws the estimated 3D body model (rendered with OSMesa), the skeleton or the silhouette "
      "match over the frame, with the tracking state and the last gesture",
      "gst-mocap developers");
  gst_element_class_add_static_metadata (element_class, "example",
      "gst-launch-1.0 mocapsrc ! bgsubtract ! silpyramid ! treefilter ! poseoverlay ! videoconvert ! autovideosink");

  GstCaps *caps = gst_caps_from_string (POSE_OVERLAY_CAPS);
  gst_element_class_add_pad_template (element_class,
      gst_pad_template_new ("sink", GST_PAD_SINK, GST_PAD_ALWAYS, caps));
  gst_element_class_add_pad_template (element_class,
      gst_pad_template_new ("src", GST_PAD_SRC, GST_PAD_ALWAYS, caps));
  gst_caps_unref (caps);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_pose_overlay_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_pose_overlay_stop);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_pose_overlay_transform_ip);
  filter_class->transform_frame_ip = GST_DEBUG_FUNCPTR (gst_pose_overlay_transform_frame_ip);

  gst_type_mark_as_plugin_api (GST_TYPE_POSE_OVERLAY_MODE, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_POSE_OVERLAY_POSE, (GstPluginAPIFlags) 0);
}

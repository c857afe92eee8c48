/* gst-mocap — mocapsrc: a body performing a motion, with the ground truth.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-mocapsrc
 * @title: mocapsrc
 *
 * A source of synthetic video — the videotestsrc of motion capture: one of the 30 body models
 * (#GstMocapSrc:body) performs a motion-capture clip (#GstMocapSrc:motion, any BVH file,
 * retargeted onto the body) in front of a background (#GstMocapSrc:background), seen by a
 * pinhole camera (#GstMocapSrc:camera-height, #GstMocapSrc:camera-distance,
 * #GstMocapSrc:camera-tilt, #GstMocapSrc:focal-length). Every buffer carries a
 * #GstMocapPoseMeta with `ground_truth` set: the pose the body has in that frame, with its 3D
 * joints in the camera frame, 2D joints in the frame's pixels and which body parts are hidden.
 * Downstream elements (poseeval) compare their estimates with it.
 *
 * The frame size and rate are negotiated (640x480 at 30 fps unless downstream asks otherwise);
 * the clip's time is resampled to the output rate, scaled by #GstMocapSrc:speed. Without
 * #GstMocapSrc:loop the stream ends with the clip. Seeking in time works. With
 * #GstMocapSrc:is-live it produces frames at the pace of the clock, like a camera.
 *
 * #GstMocapSrc:lead-in shows the empty background for a while before the person appears, so
 * that bgsubtract can learn it; the ground truth of those frames has state `lost` (nobody in
 * view).
 *
 * To look like a camera rather than a rendering: #GstMocapSrc:noise (sensor noise),
 * #GstMocapSrc:jitter (loose clothing: the outline wobbles), #GstMocapSrc:lighting (the whole
 * image's brightness drifts). #GstMocapSrc:seed makes each variant reproducible: the same
 * properties give the same video, frame for frame.
 *
 * With no properties, body A5 (an average adult man) does the jumping jacks of CMU clip 13_29
 * in front of the bundled street scene.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 mocapsrc ! videoconvert ! autovideosink
 * ]| The built-in motion.
 * |[
 * gst-launch-1.0 mocapsrc motion=walk.bvh body=9AR background=#304050 noise=3 ! \
 *     video/x-raw,width=320,height=240,framerate=15/1 ! bgsubtract ! fakesink
 * ]| Another clip, body and background, at the paper's 320x240 and 15 fps.
 *
 * Since: 0.1
 */

#include "gstmocapsrc.h"

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "body/body_model.h"
#include "gst/mocap/mocapmeta.h"
#include "mocap/retarget.h"
#include "mocapcommon.h"
#include "render/camera.h"
#include "render/renderer.h"
#include "synth/scene.h"
#include "util/data_path.h"

GST_DEBUG_CATEGORY_STATIC (gst_mocap_src_debug);
#define GST_CAT_DEFAULT gst_mocap_src_debug

namespace {

constexpr const char *DEFAULT_MOTION = "motions/cmu/13_29.bvh";        /* in the data directory */
constexpr const char *DEFAULT_BACKGROUND = "scene";
constexpr const char *SCENE_IMAGE = "scenes/vtest/background.png";
constexpr gboolean DEFAULT_LOOP = FALSE;
constexpr gboolean DEFAULT_IS_LIVE = FALSE;
const mocap::SceneOptions kSceneDefaults;
const mocap::CameraPlacement kPlacementDefaults;
constexpr gdouble DEFAULT_FOCAL_LENGTH = mocap::PinholeIntrinsics::kDefaultFocal;
constexpr gint REFERENCE_WIDTH = mocap::PinholeIntrinsics::kDefaultWidth;
constexpr gint DEFAULT_WIDTH = 640, DEFAULT_HEIGHT = 480, DEFAULT_FPS = 30;

enum {
  PROP_0,
  PROP_MOTION,
  PROP_JOINT_MAP,
  PROP_BODY,
  PROP_BACKGROUND,
  PROP_LOOP,
  PROP_IS_LIVE,
  PROP_SPEED,
  PROP_NOISE,
  PROP_JITTER,
  PROP_LIGHTING,
  PROP_SEED,
  PROP_LEAD_IN,
  PROP_CAMERA_HEIGHT,
  PROP_CAMERA_DISTANCE,
  PROP_CAMERA_TILT,
  PROP_CAMERA_LATERAL,
  PROP_FOCAL_LENGTH,
};

struct Settings {
  std::string motion;           /* empty: the built-in motion */
  std::string joint_map;
  std::string body = mocap::kDefaultBodyName;
  std::string background = DEFAULT_BACKGROUND;
  mocap::SceneOptions scene = kSceneDefaults;
  mocap::CameraPlacement placement = kPlacementDefaults;
  gdouble focal_length = DEFAULT_FOCAL_LENGTH;
};

/* Built in start, dropped in stop. */
struct State {
  std::unique_ptr<mocap::SyntheticScene> scene;
  std::string body_name;
  std::unique_ptr<mocap::Renderer> renderer;    /* made in the streaming thread, on first use */
  GstVideoInfo info;
  GstVideoInfo rgb_info;
  GstVideoConverter *converter = nullptr;
  mocap::Camera camera;
  std::vector<guint8> rgb_memory;       /* the frame as rendered, rows padded as rgb_info says */
  cv::Mat rgb;                  /* a view of rgb_memory */
  guint64 frame = 0;            /* the next frame to render */
  /* where the last seek went; turned into a frame once the rate is known */
  GstClockTime seek_position = 0;
  bool seek_pending = true;
  bool negotiated = false;

  ~State () {
    if (converter)
      gst_video_converter_free (converter);
  }
};

struct Inner {
  std::mutex lock;
  Settings settings;
  std::unique_ptr<State> state;
};

}  // namespace

struct _GstMocapSrc {
  GstPushSrc parent;
  Inner *inner;
};

#define gst_mocap_src_parent_class parent_class
G_DEFINE_TYPE (GstMocapSrc, gst_mocap_src, GST_TYPE_PUSH_SRC);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (mocapsrc, "mocapsrc", GST_RANK_NONE, GST_TYPE_MOCAP_SRC,
    GST_DEBUG_CATEGORY_INIT (gst_mocap_src_debug, "mocapsrc", 0,
        "mocap synthetic source with ground truth"));

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src", GST_PAD_SRC,
    GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw, format = (string) " MOCAP_VIDEO_FORMATS ", "
        "width = (int) [ 16, 4096 ], height = (int) [ 16, 4096 ], "
        "framerate = (fraction) [ 1/1, 240/1 ], pixel-aspect-ratio = (fraction) 1/1"));

static void
gst_mocap_src_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstMocapSrc *self = GST_MOCAP_SRC (object);
  if (prop_id == PROP_IS_LIVE) {
    gst_base_src_set_live (GST_BASE_SRC (self), g_value_get_boolean (value));
    return;
  }
  std::lock_guard<std::mutex> guard (self->inner->lock);
  Settings & s = self->inner->settings;
  auto text = [value] () -> std::string {
    const gchar *v = g_value_get_string (value);
    return v ? v : "";
  };
  switch (prop_id) {
    case PROP_MOTION:
      s.motion = text ();
      break;
    case PROP_JOINT_MAP:
      s.joint_map = text ();
      break;
    case PROP_BODY:
      s.body = text ().empty () ? mocap::kDefaultBodyName : text ();
      break;
    case PROP_BACKGROUND:
      s.background = text ().empty () ? DEFAULT_BACKGROUND : text ();
      break;
    case PROP_LOOP:
      s.scene.loop = g_value_get_boolean (value);
      break;
    case PROP_SPEED:
      s.scene.speed = g_value_get_double (value);
      break;
    case PROP_NOISE:
      s.scene.sensor_noise = (float) g_value_get_double (value);
      break;
    case PROP_JITTER:
      s.scene.clothing_jitter = (float) g_value_get_double (value);
      break;
    case PROP_LIGHTING:
      s.scene.lighting = (float) g_value_get_double (value);
      break;
    case PROP_SEED:
      s.scene.seed = g_value_get_uint (value);
      break;
    case PROP_LEAD_IN:
      s.scene.lead_in = g_value_get_double (value);
      break;
    case PROP_CAMERA_HEIGHT:
      s.placement.height = (float) g_value_get_double (value);
      break;
    case PROP_CAMERA_DISTANCE:
      s.placement.distance = (float) g_value_get_double (value);
      break;
    case PROP_CAMERA_TILT:
      s.placement.tilt = (float) g_value_get_double (value);
      break;
    case PROP_CAMERA_LATERAL:
      s.placement.lateral = (float) g_value_get_double (value);
      break;
    case PROP_FOCAL_LENGTH:
      s.focal_length = g_value_get_double (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_mocap_src_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstMocapSrc *self = GST_MOCAP_SRC (object);
  if (prop_id == PROP_IS_LIVE) {
    g_value_set_boolean (value, gst_base_src_is_live (GST_BASE_SRC (self)));
    return;
  }
  std::lock_guard<std::mutex> guard (self->inner->lock);
  const Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_MOTION:
      g_value_set_string (value, s.motion.empty () ? NULL : s.motion.c_str ());
      break;
    case PROP_JOINT_MAP:
      g_value_set_string (value, s.joint_map.empty () ? NULL : s.joint_map.c_str ());
      break;
    case PROP_BODY:
      g_value_set_string (value, s.body.c_str ());
      break;
    case PROP_BACKGROUND:
      g_value_set_string (value, s.background.c_str ());
      break;
    case PROP_LOOP:
      g_value_set_boolean (value, s.scene.loop);
      break;
    case PROP_SPEED:
      g_value_set_double (value, s.scene.speed);
      break;
    case PROP_NOISE:
      g_value_set_double (value, s.scene.sensor_noise);
      break;
    case PROP_JITTER:
      g_value_set_double (value, s.scene.clothing_jitter);
      break;
    case PROP_LIGHTING:
      g_value_set_double (value, s.scene.lighting);
      break;
    case PROP_SEED:
      g_value_set_uint (value, s.scene.seed);
      break;
    case PROP_LEAD_IN:
      g_value_set_double (value, s.scene.lead_in);
      break;
    case PROP_CAMERA_HEIGHT:
      g_value_set_double (value, s.placement.height);
      break;
    case PROP_CAMERA_DISTANCE:
      g_value_set_double (value, s.placement.distance);
      break;
    case PROP_CAMERA_TILT:
      g_value_set_double (value, s.placement.tilt);
      break;
    case PROP_CAMERA_LATERAL:
      g_value_set_double (value, s.placement.lateral);
      break;
    case PROP_FOCAL_LENGTH:
      g_value_set_double (value, s.focal_length);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

/* The background property: "scene", a colour (#rrggbb, 0xrrggbb or a few names) or an image
 * file. Returns an RGB image, or an empty Mat with `error` set. */
static cv::Mat
load_background (const std::string & value, std::string & error)
{
  auto uniform = [] (guint32 rgb) {
    return cv::Mat (3, 4, CV_8UC3, cv::Scalar ((rgb >> 16) & 0xff, (rgb >> 8) & 0xff,
            rgb & 0xff));
  };
  static const struct {
    const char *name;
    guint32 rgb;
  } named[] = {
    {"black", 0x000000}, {"white", 0xffffff}, {"grey", 0x808080}, {"gray", 0x808080},
    {"green", 0x2e8b3a}, {"blue", 0x1f3f8f},
  };
  for (const auto & n : named)
    if (value == n.name)
      return uniform (n.rgb);
  const char *hex = nullptr;
  if (value.size () == 7 && value[0] == '#')
    hex = value.c_str () + 1;
  else if (value.size () == 8 && value.compare (0, 2, "0x") == 0)
    hex = value.c_str () + 2;
  if (hex) {
    gchar *end = NULL;
    const guint64 rgb = g_ascii_strtoull (hex, &end, 16);
    if (end && *end == '\0')
      return uniform ((guint32) rgb);
  }
  const std::string path = value == "scene" ? mocap::dataPath (SCENE_IMAGE) : value;
  cv::Mat image;
  if (g_file_test (path.c_str (), G_FILE_TEST_IS_REGULAR)) {
    try {
      image = cv::imread (path, cv::IMREAD_COLOR);
    }
    catch (const cv::Exception &) {
    }
  }
  if (image.empty ()) {
    error = "Could not read the background \"" + value + "\" (" + path + "): background is "
        "\"scene\", a colour such as #304050 or grey, or a PNG or JPEG picture";
    return image;
  }
  cv::cvtColor (image, image, cv::COLOR_BGR2RGB);
  return image;
}

static gboolean
gst_mocap_src_start (GstBaseSrc * src)
{
  GstMocapSrc *self = GST_MOCAP_SRC (src);
  Settings settings;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    settings = self->inner->settings;
  }
  if (!settings.scene.Check ()) {
    GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS, ("Invalid speed, noise, jitter or lighting."),
        (NULL));
    return FALSE;
  }
  auto state = std::make_unique<State> ();

  mocap::BodyModel body;
  try {
    body = mocap::loadBodyModel (settings.body);
  }
  catch (const std::exception & e) {
    GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND, ("Cannot make the body \"%s\".",
            settings.body.c_str ()), ("%s", e.what ()));
    return FALSE;
  }

  const std::string motion_path = settings.motion.empty () ?
      mocap::dataPath (DEFAULT_MOTION) : settings.motion;
  mocap::Motion motion;
  try {
    mocap::MotionLoadOptions options;
    options.joint_map = settings.joint_map;
    motion = mocap::loadMotion (motion_path, body.skeleton, options);
  }
  catch (const std::exception & e) {
    GST_ELEMENT_ERROR (self, RESOURCE, READ, ("Cannot play the motion \"%s\".",
            motion_path.c_str ()), ("%s", e.what ()));
    return FALSE;
  }

  std::string error;
  cv::Mat background = load_background (settings.background, error);
  if (background.empty ()) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ, ("%s.", error.c_str ()), (NULL));
    return FALSE;
  }

  GST_INFO_OBJECT (self, "body %s, motion %s (%zu poses, %.2f s)", settings.body.c_str (),
      motion_path.c_str (), motion.poses.size (), motion.duration ());
  state->body_name = settings.body;
  state->scene = std::make_unique<mocap::SyntheticScene> (std::move (body), std::move (motion),
      background, settings.scene);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  self->inner->state = std::move (state);
  return TRUE;
}

static gboolean
gst_mocap_src_stop (GstBaseSrc * src)
{
  GstMocapSrc *self = GST_MOCAP_SRC (src);
  std::unique_ptr<State> state;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    state = std::move (self->inner->state);
  }
  return TRUE;
}

static GstCaps *
gst_mocap_src_fixate (GstBaseSrc * src, GstCaps * caps)
{
  caps = gst_caps_make_writable (caps);
  GstStructure *s = gst_caps_get_structure (caps, 0);
  gst_structure_fixate_field_nearest_int (s, "width", DEFAULT_WIDTH);
  gst_structure_fixate_field_nearest_int (s, "height", DEFAULT_HEIGHT);
  gst_structure_fixate_field_nearest_fraction (s, "framerate", DEFAULT_FPS, 1);
  return GST_BASE_SRC_CLASS (parent_class)->fixate (src, caps);
}

static gboolean
gst_mocap_src_set_caps (GstBaseSrc * src, GstCaps * caps)
{
  GstMocapSrc *self = GST_MOCAP_SRC (src);
  GstVideoInfo info;
  if (!gst_video_info_from_caps (&info, caps))
    return FALSE;
  Settings settings;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    settings = self->inner->settings;
  }
  State *state = self->inner->state.get ();
  if (!state)
    return FALSE;

  mocap::Camera camera = mocap::Camera::standard (info.width, info.height);
  const float focal = (float) (settings.focal_length * info.width / REFERENCE_WIDTH);
  camera.intrinsics.fx = camera.intrinsics.fy = focal;
  camera.placement = settings.placement;
  if (!camera.Check ()) {
    GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS, ("Invalid camera: height %.0f mm, distance "
            "%.0f mm, tilt %.1f degrees, focal length %.1f px.", settings.placement.height,
            settings.placement.distance, settings.placement.tilt, settings.focal_length),
        (NULL));
    return FALSE;
  }

  GstVideoInfo rgb_info;
  gst_video_info_set_format (&rgb_info, GST_VIDEO_FORMAT_RGB, info.width, info.height);
  GST_VIDEO_INFO_FPS_N (&rgb_info) = info.fps_n;
  GST_VIDEO_INFO_FPS_D (&rgb_info) = info.fps_d;
  GstVideoConverter *converter = gst_video_converter_new (&rgb_info, &info,
      gst_structure_new ("GstVideoConverter", GST_VIDEO_CONVERTER_OPT_THREADS, G_TYPE_UINT, 1,
          NULL));
  if (!converter) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("Cannot produce %s.",
            gst_video_format_to_string (GST_VIDEO_INFO_FORMAT (&info))), (NULL));
    return FALSE;
  }
  if (state->converter)
    gst_video_converter_free (state->converter);
  state->converter = converter;
  state->info = info;
  state->rgb_info = rgb_info;
  state->camera = camera;
  /* the rendered frame in memory laid out as rgb_info says (rows padded to 4 bytes), so that it
   * maps as a GstVideoFrame whatever the width */
  state->rgb_memory.assign (GST_VIDEO_INFO_SIZE (&rgb_info), 0);
  state->rgb = cv::Mat (info.height, info.width, CV_8UC3, state->rgb_memory.data (),
      GST_VIDEO_INFO_PLANE_STRIDE (&rgb_info, 0));
  state->negotiated = true;
  gst_base_src_set_blocksize (src, (guint) GST_VIDEO_INFO_SIZE (&info));
  GST_INFO_OBJECT (self, "%dx%d %s at %d/%d fps, focal length %.1f px", info.width,
      info.height, gst_video_format_to_string (GST_VIDEO_INFO_FORMAT (&info)), info.fps_n,
      info.fps_d, focal);
  return TRUE;
}

static GstClockTime
frame_time (const State & state, guint64 frame)
{
  return gst_util_uint64_scale (frame, (guint64) state.info.fps_d * GST_SECOND,
      state.info.fps_n);
}

static void
attach_truth (GstBuffer * buffer, const State & state, const mocap::SceneTruth & truth)
{
  GstMocapPoseMeta *meta = gst_buffer_add_mocap_pose_meta (buffer);
  meta->ground_truth = TRUE;
  meta->node_id = GST_MOCAP_NO_NODE;
  g_strlcpy (meta->body, state.body_name.c_str (), sizeof (meta->body));
  meta->frame_width = (guint) state.info.width;
  meta->frame_height = (guint) state.info.height;
  if (!truth.present) {
    /* the lead-in: nobody in view */
    meta->state = GST_MOCAP_TRACKING_LOST;
    meta->confidence = 0.0f;
    return;
  }
  meta->state = GST_MOCAP_TRACKING_TRACKING;
  meta->confidence = 1.0f;
  for (int c = 0; c < 3; c++)
    meta->root_position[c] = truth.root_camera[c];
  for (int j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    const glm::quat & q = truth.rotations[j];
    meta->joint_rotations[j][0] = q.x;
    meta->joint_rotations[j][1] = q.y;
    meta->joint_rotations[j][2] = q.z;
    meta->joint_rotations[j][3] = q.w;
    for (int c = 0; c < 3; c++)
      meta->joints_3d[j][c] = truth.joints_camera[j][c];
    meta->joints_2d[j][0] = truth.joints_image[j].x;
    meta->joints_2d[j][1] = truth.joints_image[j].y;
    meta->joint_confidence[j] = 1.0f;
  }
  meta->joint_visible = truth.joint_visible;
  meta->occluded_parts = 0;
  for (int p = 0; p < GST_MOCAP_N_BODY_PARTS; p++)
    if (!truth.part_visible[p])
      meta->occluded_parts |= 1u << p;
  meta->frame_width = (guint) state.info.width;
  meta->frame_height = (guint) state.info.height;
}

static GstFlowReturn
gst_mocap_src_fill (GstPushSrc * src, GstBuffer * buffer)
{
  GstMocapSrc *self = GST_MOCAP_SRC (src);
  State *state = self->inner->state.get ();
  if (!state || !state->negotiated) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, (NULL), ("a buffer before caps"));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  if (!state->renderer) {
    try {
      state->renderer = std::make_unique<mocap::Renderer> ();
    }
    catch (const std::exception & e) {
      GST_ELEMENT_ERROR (self, LIBRARY, INIT, ("Cannot render: OSMesa failed."), ("%s",
              e.what ()));
      return GST_FLOW_ERROR;
    }
  }

  if (state->seek_pending) {
    /* the first frame at or after the seek position */
    state->frame = gst_util_uint64_scale_ceil (state->seek_position, state->info.fps_n,
        (guint64) state->info.fps_d * GST_SECOND);
    state->seek_pending = false;
  }
  const guint64 frame = state->frame;
  const GstClockTime pts = frame_time (*state, frame);
  mocap::SceneTruth truth;
  bool rendered;
  try {
    rendered = state->scene->render ((gdouble) pts / GST_SECOND, frame, state->camera,
        *state->renderer, state->rgb, truth);
  }
  catch (const std::exception & e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Rendering frame %" G_GUINT64_FORMAT
            " failed.", frame), ("%s", e.what ()));
    return GST_FLOW_ERROR;
  }
  if (!rendered) {
    GST_DEBUG_OBJECT (self, "the motion ended at frame %" G_GUINT64_FORMAT, frame);
    return GST_FLOW_EOS;
  }

  GstVideoFrame out, in;
  GstBuffer *rgb = gst_buffer_new_wrapped_full (GST_MEMORY_FLAG_READONLY,
      state->rgb_memory.data (), state->rgb_memory.size (), 0, state->rgb_memory.size (), NULL,
      NULL);
  bool converted = false;
  if (gst_video_frame_map (&in, &state->rgb_info, rgb, GST_MAP_READ)) {
    if (gst_video_frame_map (&out, &state->info, buffer, GST_MAP_WRITE)) {
      gst_video_converter_frame (state->converter, &in, &out);
      gst_video_frame_unmap (&out);
      converted = true;
    }
    gst_video_frame_unmap (&in);
  }
  gst_buffer_unref (rgb);
  if (!converted) {
    GST_ELEMENT_ERROR (self, CORE, FAILED, ("Cannot write frame %" G_GUINT64_FORMAT ".", frame),
        ("The output buffer (%" G_GSIZE_FORMAT " bytes) does not hold a %dx%d %s frame.",
            gst_buffer_get_size (buffer), state->info.width, state->info.height,
            gst_video_format_to_string (GST_VIDEO_INFO_FORMAT (&state->info))));
    return GST_FLOW_ERROR;
  }

  attach_truth (buffer, *state, truth);
  GST_BUFFER_PTS (buffer) = pts;
  GST_BUFFER_DTS (buffer) = GST_CLOCK_TIME_NONE;
  GST_BUFFER_DURATION (buffer) = frame_time (*state, frame + 1) - pts;
  GST_BUFFER_OFFSET (buffer) = frame;
  GST_BUFFER_OFFSET_END (buffer) = frame + 1;
  state->frame = frame + 1;
  return GST_FLOW_OK;
}

/* Live: basesrc waits on the clock until each buffer's time, as a camera would deliver it. */
static void
gst_mocap_src_get_times (GstBaseSrc * src, GstBuffer * buffer, GstClockTime * start,
    GstClockTime * end)
{
  *start = *end = GST_CLOCK_TIME_NONE;
  if (gst_base_src_is_live (src) && GST_BUFFER_PTS_IS_VALID (buffer)) {
    *start = GST_BUFFER_PTS (buffer);
    if (GST_BUFFER_DURATION_IS_VALID (buffer))
      *end = *start + GST_BUFFER_DURATION (buffer);
  }
}

static gboolean
gst_mocap_src_is_seekable (GstBaseSrc * src)
{
  return !gst_base_src_is_live (src);
}

static gboolean
gst_mocap_src_do_seek (GstBaseSrc * src, GstSegment * segment)
{
  GstMocapSrc *self = GST_MOCAP_SRC (src);
  State *state = self->inner->state.get ();
  if (!state || segment->format != GST_FORMAT_TIME || segment->rate < 0) {
    GST_DEBUG_OBJECT (self, "cannot seek in %s at rate %f",
        gst_format_get_name (segment->format), segment->rate);
    return FALSE;
  }
  state->seek_position = segment->start;
  state->seek_pending = true;
  segment->time = segment->start;
  segment->position = segment->start;
  GST_DEBUG_OBJECT (self, "seek to %" GST_TIME_FORMAT, GST_TIME_ARGS (segment->start));
  return TRUE;
}

static gboolean
gst_mocap_src_query (GstBaseSrc * src, GstQuery * query)
{
  GstMocapSrc *self = GST_MOCAP_SRC (src);
  if (GST_QUERY_TYPE (query) == GST_QUERY_DURATION) {
    GstFormat format;
    gst_query_parse_duration (query, &format, NULL);
    State *state = self->inner->state.get ();
    if (format == GST_FORMAT_TIME && state && state->scene) {
      const gdouble seconds = state->scene->duration ();
      if (std::isfinite (seconds)) {
        /* the last frame is the one at the clip's end: the stream lasts one frame longer */
        const GstClockTime frame_duration = state->negotiated ?
            frame_time (*state, 1) : 0;
        gst_query_set_duration (query, GST_FORMAT_TIME,
            (GstClockTime) (seconds * GST_SECOND) + frame_duration);
      } else {
        gst_query_set_duration (query, GST_FORMAT_TIME, GST_CLOCK_TIME_NONE);
      }
      return TRUE;
    }
  }
  return GST_BASE_SRC_CLASS (parent_class)->query (src, query);
}

static void
gst_mocap_src_finalize (GObject * object)
{
  GstMocapSrc *self = GST_MOCAP_SRC (object);
  delete self->inner;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_mocap_src_init (GstMocapSrc * self)
{
  self->inner = new Inner ();
  gst_base_src_set_format (GST_BASE_SRC (self), GST_FORMAT_TIME);
  gst_base_src_set_live (GST_BASE_SRC (self), DEFAULT_IS_LIVE);
}

static void
gst_mocap_src_class_init (GstMocapSrcClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseSrcClass *basesrc_class = GST_BASE_SRC_CLASS (klass);
  GstPushSrcClass *pushsrc_class = GST_PUSH_SRC_CLASS (klass);
  const GParamFlags flags = (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
  const GParamFlags ready = (GParamFlags) (flags | GST_PARAM_MUTABLE_READY);

  gobject_class->set_property = gst_mocap_src_set_property;
  gobject_class->get_property = gst_mocap_src_get_property;
  gobject_class->finalize = gst_mocap_src_finalize;

  g_object_class_install_property (gobject_class, PROP_MOTION,
      g_param_spec_string ("motion", "Motion",
          "BVH file of the motion to perform, from any skeleton (retargeted by joint names; "
          "see joint-map); unset: CMU 13_29, jumping jacks", NULL, ready));
  g_object_class_install_property (gobject_class, PROP_JOINT_MAP,
      g_param_spec_string ("joint-map", "Joint map",
          "File mapping the BVH's joint names onto ours, one \"source target\" pair a line; "
          "unset: a built-in map chosen by the joint names (CMU, DAZ, Biovision, HumanIK)",
          NULL, ready));
  g_object_class_install_property (gobject_class, PROP_BODY,
      g_param_spec_string ("body", "Body",
          "Body size (Japanese dress sizes: A5, 9AR, boy130, ... see models/body/sizes.tsv)",
          mocap::kDefaultBodyName, ready));
  g_object_class_install_property (gobject_class, PROP_BACKGROUND,
      g_param_spec_string ("background", "Background",
          "\"scene\" (the bundled street), a colour (#rrggbb, black, white, grey, green, "
          "blue) or a PNG/JPEG picture, stretched to the frame", DEFAULT_BACKGROUND, ready));
  g_object_class_install_property (gobject_class, PROP_LOOP,
      g_param_spec_boolean ("loop", "Loop",
          "Play the motion again when it ends, for ever; otherwise the stream ends with it",
          DEFAULT_LOOP, ready));
  g_object_class_install_property (gobject_class, PROP_IS_LIVE,
      g_param_spec_boolean ("is-live", "Is live",
          "Produce frames at the pace of the clock, like a camera", DEFAULT_IS_LIVE, ready));
  g_object_class_install_property (gobject_class, PROP_SPEED,
      g_param_spec_double ("speed", "Speed",
          "Motion time per second of video (0.5 plays the clip at half speed)", 0.01, 100.0,
          kSceneDefaults.speed, ready));
  g_object_class_install_property (gobject_class, PROP_NOISE,
      g_param_spec_double ("noise", "Sensor noise",
          "Standard deviation of the Gaussian noise added to each 8-bit channel", 0.0, 100.0,
          kSceneDefaults.sensor_noise, ready));
  g_object_class_install_property (gobject_class, PROP_JITTER,
      g_param_spec_double ("jitter", "Clothing jitter",
          "Loose clothing: how far (mm) the body's surface wobbles in and out, so the "
          "silhouette's outline moves", 0.0, 200.0, kSceneDefaults.clothing_jitter, ready));
  g_object_class_install_property (gobject_class, PROP_LIGHTING,
      g_param_spec_double ("lighting", "Lighting changes",
          "How much the whole image's brightness drifts (fraction, slowly, as with passing "
          "clouds)", 0.0, 0.9, kSceneDefaults.lighting, ready));
  g_object_class_install_property (gobject_class, PROP_SEED,
      g_param_spec_uint ("seed", "Seed",
          "Seed of the noise, jitter and lighting: the same seed gives the same video", 0,
          G_MAXUINT32, kSceneDefaults.seed, ready));
  g_object_class_install_property (gobject_class, PROP_LEAD_IN,
      g_param_spec_double ("lead-in", "Lead-in",
          "Seconds of the empty background before the person appears (for bgsubtract to "
          "learn it); their frames' ground truth has state lost: nobody in view", 0.0, 3600.0,
          kSceneDefaults.lead_in, ready));
  g_object_class_install_property (gobject_class, PROP_CAMERA_HEIGHT,
      g_param_spec_double ("camera-height", "Camera height",
          "Height of the camera above the ground (mm)", 0.0, 10000.0,
          kPlacementDefaults.height, ready));
  g_object_class_install_property (gobject_class, PROP_CAMERA_DISTANCE,
      g_param_spec_double ("camera-distance", "Camera distance",
          "Horizontal distance from the camera to where the person starts (mm)", 500.0,
          50000.0, kPlacementDefaults.distance, ready));
  g_object_class_install_property (gobject_class, PROP_CAMERA_TILT,
      g_param_spec_double ("camera-tilt", "Camera tilt",
          "How far the camera looks down (degrees; negative: up)", -60.0, 60.0,
          kPlacementDefaults.tilt, ready));
  g_object_class_install_property (gobject_class, PROP_CAMERA_LATERAL,
      g_param_spec_double ("camera-lateral", "Camera lateral offset",
          "Offset of the camera to the person's left (mm)", -10000.0, 10000.0,
          kPlacementDefaults.lateral, ready));
  g_object_class_install_property (gobject_class, PROP_FOCAL_LENGTH,
      g_param_spec_double ("focal-length", "Focal length",
          "Focal length in pixels of a 320-pixel-wide frame, scaled with the output width "
          "(300: a 56 degree horizontal field of view)", 50.0, 5000.0, DEFAULT_FOCAL_LENGTH,
          ready));

  gst_element_class_set_static_metadata (element_class,
      "Synthetic motion-capture source", "Source/Video",
      "Renders a 3D body model performing a motion-capture clip over a background, with the "
      "ground-truth pose attached to every frame", "gst-mocap developers");
  gst_element_class_add_static_metadata (element_class, "example",
      "gst-launch-1.0 mocapsrc num-buffers=300 ! videoconvert ! autovideosink");
  gst_element_class_add_static_pad_template (element_class, &src_template);

  basesrc_class->start = GST_DEBUG_FUNCPTR (gst_mocap_src_start);
  basesrc_class->stop = GST_DEBUG_FUNCPTR (gst_mocap_src_stop);
  basesrc_class->fixate = GST_DEBUG_FUNCPTR (gst_mocap_src_fixate);
  basesrc_class->set_caps = GST_DEBUG_FUNCPTR (gst_mocap_src_set_caps);
  basesrc_class->get_times = GST_DEBUG_FUNCPTR (gst_mocap_src_get_times);
  basesrc_class->is_seekable = GST_DEBUG_FUNCPTR (gst_mocap_src_is_seekable);
  basesrc_class->do_seek = GST_DEBUG_FUNCPTR (gst_mocap_src_do_seek);
  basesrc_class->query = GST_DEBUG_FUNCPTR (gst_mocap_src_query);
  pushsrc_class->fill = GST_DEBUG_FUNCPTR (gst_mocap_src_fill);
}

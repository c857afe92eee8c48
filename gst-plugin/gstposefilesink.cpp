/* gst-mocap — posefilesink: the pose stream written to a file, as NDJSON or as a BVH clip.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-posefilesink
 * @title: posefilesink
 *
 * Writes the pose of every buffer — the #GstMocapPoseMeta that treefilter attaches, or
 * mocapsrc's ground truth (#GstPoseFileSink:pose) — to the file #GstPoseFileSink:location, in
 * one of two formats (#GstPoseFileSink:format):
 *
 * * `ndjson`: one JSON object a frame, one a line: timestamps, tracking state and confidence,
 *   the body, the tree node, the root, every joint's rotation, 3D position (mm, camera frame),
 *   2D position (pixels), confidence and visibility, the hidden body parts, and the moves the
 *   gesture element recognised (from its #GstMocapGestureMeta). docs/elements/posefilesink.md
 *   lists every field.
 * * `bvh`: the captured motion as a Biovision Hierarchy clip of the 27-joint skeleton at the
 *   stream's frame rate, for Blender, three.js and other animation tools. The skeleton's
 *   offsets are those of the body model the pose names (or #GstPoseFileSink:body); lengths are in
 *   #GstPoseFileSink:unit. The root moves in the world frame of mocapsrc and the tree (y up,
 *   ground at y = 0), recovered from the camera frame of the meta with the camera's placement
 *   (#GstPoseFileSink:camera-height, #GstPoseFileSink:camera-distance,
 *   #GstPoseFileSink:camera-tilt, #GstPoseFileSink:camera-lateral; the defaults are the default
 *   camera's). Frames with no pose (tracking lost) repeat the last pose; frames missing from the
 *   stream (a gap in the timestamps) are filled the same way, so the clip keeps the stream's time.
 *
 * The file is readable at every moment, however the pipeline ends: NDJSON is written a whole
 * line at a time; a BVH frame is written whole, then the frame count in the header (a fixed-width
 * field) is rewritten. A write that fails (the disk is full) is cut back to the last whole line
 * or frame before the element posts its error.
 *
 * A buffer without a pose of the kind asked for is an error that says which element to put
 * upstream: posefilesink does not fall back to the other kind.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 mocapsrc num-buffers=90 ! posefilesink pose=truth location=truth.ndjson
 * ]| Three seconds of mocapsrc's ground truth, one JSON object a line.
 * |[
 * gst-launch-1.0 mocapsrc motion=models/motions/cmu/13_32.bvh body=9AR ! \
 *     posefilesink pose=truth format=bvh location=jump.bvh
 * ]| The same motion played on another body, written back as a BVH clip of our skeleton.
 * |[
 * gst-launch-1.0 -e v4l2src ! videoconvert ! bgsubtract ! silpyramid ! treefilter ! \
 *     posefilesink format=bvh location=capture.bvh
 * ]| Motion capture from a camera to a BVH file (-e: Ctrl-C ends the stream properly; without it
 * the file is still readable).
 *
 * Since: 0.1
 */

#include "gstposefilesink.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "body/body_model.h"
#include "gst/mocap/mocapmeta.h"
#include "mocap/bvh_writer.h"
#include "render/camera.h"

GST_DEBUG_CATEGORY_STATIC (gst_pose_file_sink_debug);
#define GST_CAT_DEFAULT gst_pose_file_sink_debug

namespace {

constexpr GstPoseFileSinkFormat DEFAULT_FORMAT = GST_POSE_FILE_SINK_FORMAT_NDJSON;
constexpr GstPoseFileSinkPose DEFAULT_POSE = GST_POSE_FILE_SINK_POSE_ESTIMATE;
constexpr GstPoseFileSinkUnit DEFAULT_UNIT = GST_POSE_FILE_SINK_UNIT_M;
const mocap::CameraPlacement kPlacementDefaults;
/* A longer gap in the timestamps is taken for a jump (a seek, a new source), not for dropped
 * frames, and is not filled. */
constexpr GstClockTime MAX_GAP = 60 * GST_SECOND;

/* JSON whose numbers keep the meta's float precision and print as the shortest text that reads
 * back as the same float; keys in the order they are set. */
using Json = nlohmann::basic_json<nlohmann::ordered_map, std::vector, std::string, bool,
    std::int64_t, std::uint64_t, float>;

enum {
  PROP_0,
  PROP_LOCATION,
  PROP_FORMAT,
  PROP_POSE,
  PROP_BODY,
  PROP_UNIT,
  PROP_CAMERA_HEIGHT,
  PROP_CAMERA_DISTANCE,
  PROP_CAMERA_TILT,
  PROP_CAMERA_LATERAL,
};

struct Settings {
  std::string location;
  GstPoseFileSinkFormat format = DEFAULT_FORMAT;
  GstPoseFileSinkPose pose = DEFAULT_POSE;
  std::string body;             /* empty: the body the first pose names */
  GstPoseFileSinkUnit unit = DEFAULT_UNIT;
  mocap::CameraPlacement placement = kPlacementDefaults;
};

/* The file being written. Its first `complete` bytes are whole lines (NDJSON) or a header and
 * whole frames (BVH); an append that fails is cut back to them, so the file never ends in half a
 * line. Returns errno values: 0 on success. */
class OutputFile {
public:
  ~OutputFile () { close (); }

  int open (const std::string & path) {
    fd_ = ::open (path.c_str (), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0)
      return errno;
    struct stat st;
    regular_ = fstat (fd_, &st) == 0 && S_ISREG (st.st_mode);
    complete_ = 0;
    return 0;
  }

  /* Cuts the file back to its first `size` bytes, which must be complete; what went into a
   * pipe or a device cannot be taken back. */
  int cut (guint64 size) {
    if (!regular_ || ftruncate (fd_, (off_t) size) != 0 ||
        lseek (fd_, (off_t) size, SEEK_SET) < 0) {
      truncate_failed_ = true;
      return regular_ ? errno : ESPIPE;
    }
    complete_ = size;
    return 0;
  }

  int append (const std::string & bytes) {
    gsize done = 0;
    int error = 0;
    while (done < bytes.size ()) {
      const ssize_t n = ::write (fd_, bytes.data () + done, bytes.size () - done);
      if (n < 0 && errno == EINTR)
        continue;
      if (n <= 0) {
        error = n < 0 ? errno : EIO;
        break;
      }
      done += (gsize) n;
    }
    if (error == 0) {
      complete_ += bytes.size ();
      return 0;
    }
    if (done > 0)
      cut (complete_);
    return error;
  }

  int overwrite (guint64 offset, const std::string & bytes) {
    gsize done = 0;
    while (done < bytes.size ()) {
      const ssize_t n = ::pwrite (fd_, bytes.data () + done, bytes.size () - done,
          (off_t) (offset + done));
      if (n < 0 && errno == EINTR)
        continue;
      if (n <= 0)
        return n < 0 ? errno : EIO;
      done += (gsize) n;
    }
    return 0;
  }

  /* To the disk, for a file; nothing to do for a pipe or a device. */
  int sync () {
    if (fd_ >= 0 && regular_ && fdatasync (fd_) != 0)
      return errno;
    return 0;
  }

  int close () {
    if (fd_ < 0)
      return 0;
    const int result = ::close (fd_);
    fd_ = -1;
    return result == 0 ? 0 : errno;
  }

  bool regular () const { return regular_; }
  guint64 complete () const { return complete_; }
  /* A failed append could not be cut back: the file may end in half a line. */
  bool truncate_failed () const { return truncate_failed_; }

private:
  int fd_ = -1;
  bool regular_ = false;
  bool truncate_failed_ = false;
  guint64 complete_ = 0;
};

/* The BVH being written. */
struct BvhState {
  mocap::BvhWriteOptions options;
  std::optional<mocap::RestSkeleton> skeleton;
  std::string skeleton_body;    /* whose rest skeleton it is */
  std::string first_body;       /* the body the first pose named */
  bool rate_known = false;
  bool header_written = false;
  guint64 frames_field = 0;     /* offset of the frame count in the file */
  std::string last_line;        /* the last frame written, repeated for frames without a pose */
  guint64 pending = 0;          /* frames without a pose before the first one */
  bool warned_other_body = false;
  glm::mat4 world_from_camera{1.0f};
  glm::quat world_from_camera_rotation{1.0f, 0.0f, 0.0f, 0.0f};
};

/* Built in start, dropped in stop. */
struct State {
  Settings settings;
  OutputFile file;
  guint64 frames = 0;           /* NDJSON lines, or BVH frames, in the file */
  gint fps_n = 0, fps_d = 1;    /* of the caps; 0/1 when they have none */
  GstClockTime next_running_time = GST_CLOCK_TIME_NONE;  /* of the next BVH frame */
  BvhState bvh;
};

struct Inner {
  std::mutex lock;              /* guards settings */
  Settings settings;
  /* streaming thread only (and start/stop, which it does not overlap) */
  std::unique_ptr<State> state;
};

}  // namespace

struct _GstPoseFileSink {
  GstBaseSink parent;
  Inner *inner;
};

#define gst_pose_file_sink_parent_class parent_class
G_DEFINE_TYPE (GstPoseFileSink, gst_pose_file_sink, GST_TYPE_BASE_SINK);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (posefilesink, "posefilesink", GST_RANK_NONE,
    GST_TYPE_POSE_FILE_SINK, GST_DEBUG_CATEGORY_INIT (gst_pose_file_sink_debug, "posefilesink",
        0, "mocap pose file writer (NDJSON, BVH)"));

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink", GST_PAD_SINK,
    GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);

#define GST_TYPE_POSE_FILE_SINK_FORMAT (gst_pose_file_sink_format_get_type ())
static GType
gst_pose_file_sink_format_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_POSE_FILE_SINK_FORMAT_NDJSON, "One JSON object a frame, one a line", "ndjson"},
    {GST_POSE_FILE_SINK_FORMAT_BVH, "A BVH motion clip of the 27-joint skeleton", "bvh"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstPoseFileSinkFormat", values));
  return (GType) type;
}

#define GST_TYPE_POSE_FILE_SINK_POSE (gst_pose_file_sink_pose_get_type ())
static GType
gst_pose_file_sink_pose_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_POSE_FILE_SINK_POSE_ESTIMATE, "The estimate (treefilter)", "estimate"},
    {GST_POSE_FILE_SINK_POSE_TRUTH, "The ground truth (mocapsrc)", "truth"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstPoseFileSinkPose", values));
  return (GType) type;
}

#define GST_TYPE_POSE_FILE_SINK_UNIT (gst_pose_file_sink_unit_get_type ())
static GType
gst_pose_file_sink_unit_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_POSE_FILE_SINK_UNIT_MM, "Millimetres", "mm"},
    {GST_POSE_FILE_SINK_UNIT_CM, "Centimetres", "cm"},
    {GST_POSE_FILE_SINK_UNIT_M, "Metres (Blender's unit)", "m"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstPoseFileSinkUnit", values));
  return (GType) type;
}

static mocap::LengthUnit
length_unit (GstPoseFileSinkUnit unit)
{
  switch (unit) {
    case GST_POSE_FILE_SINK_UNIT_MM:
      return mocap::LengthUnit::kMillimetre;
    case GST_POSE_FILE_SINK_UNIT_CM:
      return mocap::LengthUnit::kCentimetre;
    default:
      return mocap::LengthUnit::kMetre;
  }
}

static void
gst_pose_file_sink_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstPoseFileSink *self = GST_POSE_FILE_SINK (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  Settings & s = self->inner->settings;
  auto text = [value] () -> std::string {
    const gchar *v = g_value_get_string (value);
    return v ? v : "";
  };
  switch (prop_id) {
    case PROP_LOCATION:
      s.location = text ();
      break;
    case PROP_FORMAT:
      s.format = (GstPoseFileSinkFormat) g_value_get_enum (value);
      break;
    case PROP_POSE:
      s.pose = (GstPoseFileSinkPose) g_value_get_enum (value);
      break;
    case PROP_BODY:
      s.body = text ();
      break;
    case PROP_UNIT:
      s.unit = (GstPoseFileSinkUnit) g_value_get_enum (value);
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
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_pose_file_sink_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstPoseFileSink *self = GST_POSE_FILE_SINK (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  const Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_LOCATION:
      g_value_set_string (value, s.location.empty () ? NULL : s.location.c_str ());
      break;
    case PROP_FORMAT:
      g_value_set_enum (value, s.format);
      break;
    case PROP_POSE:
      g_value_set_enum (value, s.pose);
      break;
    case PROP_BODY:
      g_value_set_string (value, s.body.empty () ? NULL : s.body.c_str ());
      break;
    case PROP_UNIT:
      g_value_set_enum (value, s.unit);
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
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

/* The rest skeleton of body `name`, or an empty optional with `error` set. */
static std::optional<mocap::RestSkeleton>
load_skeleton (const std::string & name, std::string & error)
{
  try {
    return mocap::loadBodyModel (name).skeleton;
  }
  catch (const std::exception & e) {
    error = e.what ();
    return std::nullopt;
  }
}

static gboolean
gst_pose_file_sink_start (GstBaseSink * sink)
{
  GstPoseFileSink *self = GST_POSE_FILE_SINK (sink);
  auto state = std::make_unique<State> ();
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    state->settings = self->inner->settings;
  }
  const Settings & s = state->settings;
  const bool bvh = s.format == GST_POSE_FILE_SINK_FORMAT_BVH;
  if (s.location.empty ()) {
    GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND, ("No file name given to write the poses to."),
        ("Set the location property."));
    return FALSE;
  }
  if (bvh) {
    mocap::Camera camera;
    camera.placement = s.placement;
    if (!camera.Check ()) {
      GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS, ("Invalid camera: height %.0f mm, distance "
              "%.0f mm, tilt %.1f degrees.", s.placement.height, s.placement.distance,
              s.placement.tilt), (NULL));
      return FALSE;
    }
    state->bvh.world_from_camera = glm::inverse (camera.camFromWorld ());
    state->bvh.world_from_camera_rotation =
        glm::normalize (glm::quat_cast (glm::mat3 (state->bvh.world_from_camera)));
    state->bvh.options.unit = length_unit (s.unit);
    if (!s.body.empty ()) {
      std::string error;
      state->bvh.skeleton = load_skeleton (s.body, error);
      if (!state->bvh.skeleton) {
        GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND, ("Cannot load the body \"%s\" for the BVH "
                "skeleton.", s.body.c_str ()), ("%s", error.c_str ()));
        return FALSE;
      }
      state->bvh.skeleton_body = s.body;
    }
  }

  const int error = state->file.open (s.location);
  if (error != 0) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_WRITE, ("Could not open \"%s\" for writing.",
            s.location.c_str ()), ("%s", g_strerror (error)));
    return FALSE;
  }
  if (bvh && !state->file.regular ()) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_WRITE, ("Cannot write a BVH to \"%s\": it is not a "
            "regular file.", s.location.c_str ()), ("format=bvh rewrites the frame count in "
            "the header as frames are added, which a pipe or a device cannot do; use "
            "format=ndjson, or a file."));
    return FALSE;
  }
  GST_INFO_OBJECT (self, "writing %s to %s", bvh ? "BVH" : "NDJSON", s.location.c_str ());
  self->inner->state = std::move (state);
  return TRUE;
}

static gboolean
gst_pose_file_sink_stop (GstBaseSink * sink)
{
  GstPoseFileSink *self = GST_POSE_FILE_SINK (sink);
  std::unique_ptr<State> state = std::move (self->inner->state);
  if (!state)
    return TRUE;
  const int error = state->file.close ();
  if (error != 0) {
    GST_ELEMENT_ERROR (self, RESOURCE, CLOSE, ("Error closing \"%s\".",
            state->settings.location.c_str ()), ("%s", g_strerror (error)));
    return FALSE;
  }
  return TRUE;
}

static gboolean
gst_pose_file_sink_set_caps (GstBaseSink * sink, GstCaps * caps)
{
  GstPoseFileSink *self = GST_POSE_FILE_SINK (sink);
  State *state = self->inner->state.get ();
  if (!state)
    return FALSE;
  gint n = 0, d = 1;
  const GstStructure *s = gst_caps_get_structure (caps, 0);
  if (s && gst_structure_get_fraction (s, "framerate", &n, &d) && n > 0 && d > 0) {
    if (state->bvh.rate_known && (gint64) n * state->fps_d != (gint64) state->fps_n * d)
      GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("The frame rate changed to %d/%d; the BVH "
              "keeps its frame time of %.6f s.", n, d, state->bvh.options.frame_time), (NULL));
    state->fps_n = n;
    state->fps_d = d;
  }
  return TRUE;
}

/* Posts the error of a failed write and returns GST_FLOW_ERROR. */
static GstFlowReturn
write_failed (GstPoseFileSink * self, const State & state, int error)
{
  const char *path = state.settings.location.c_str ();
  const bool bvh = state.settings.format == GST_POSE_FILE_SINK_FORMAT_BVH;
  std::string kept;
  if (state.file.truncate_failed ())
    kept = std::string ("it may end in an incomplete ") + (bvh ? "frame" : "line");
  else if (state.file.complete () == 0)
    kept = "it is empty";
  else
    kept = "it holds the first " + std::to_string (state.frames) + (bvh ? " frames" : " lines") +
        ", complete";
  if (error == ENOSPC || error == EFBIG || error == EDQUOT)
    GST_ELEMENT_ERROR (self, RESOURCE, NO_SPACE_LEFT, ("No space left to write \"%s\": %s.",
            path, kept.c_str ()), ("%s", g_strerror (error)));
  else
    GST_ELEMENT_ERROR (self, RESOURCE, WRITE, ("Could not write \"%s\": %s.", path,
            kept.c_str ()), ("%s", g_strerror (error)));
  return GST_FLOW_ERROR;
}

static Json
clock_time_json (GstClockTime t)
{
  return GST_CLOCK_TIME_IS_VALID (t) ? Json ((std::uint64_t) t) : Json (nullptr);
}

static std::string
fixed_string (const gchar * text, gsize size)
{
  return std::string (text, strnlen (text, size));
}

static Json
gesture_json (const GstMocapGesture & g)
{
  Json j;
  j["name"] = fixed_string (g.name, sizeof g.name);
  j["confidence"] = g.confidence;
  j["start_ns"] = clock_time_json (g.start);
  j["end_ns"] = clock_time_json (g.end);
  return j;
}

/* One NDJSON line (docs/elements/posefilesink.md lists the fields). */
static std::string
ndjson_line (GstPoseFileSink * self, const State & state, GstBuffer * buffer,
    const GstMocapPoseMeta * meta)
{
  const GstSegment & segment = GST_BASE_SINK (self)->segment;
  const GstClockTime pts = GST_BUFFER_PTS (buffer);
  Json j;
  j["frame"] = (std::uint64_t) state.frames;
  j["pts_ns"] = clock_time_json (pts);
  j["duration_ns"] = clock_time_json (GST_BUFFER_DURATION (buffer));
  const bool timed = segment.format == GST_FORMAT_TIME && GST_CLOCK_TIME_IS_VALID (pts);
  j["stream_time_ns"] = clock_time_json (timed ?
      gst_segment_to_stream_time (&segment, GST_FORMAT_TIME, pts) : GST_CLOCK_TIME_NONE);
  j["running_time_ns"] = clock_time_json (timed ?
      gst_segment_to_running_time (&segment, GST_FORMAT_TIME, pts) : GST_CLOCK_TIME_NONE);
  j["pose"] = meta->ground_truth ? "truth" : "estimate";
  const gchar *state_name = gst_mocap_tracking_state_get_name (meta->state);
  j["state"] = state_name ? state_name : "unknown";
  j["confidence"] = meta->confidence;
  j["body"] = fixed_string (meta->body, sizeof meta->body);
  j["node"] = meta->node_id == GST_MOCAP_NO_NODE ? Json (nullptr) : Json (meta->node_id);
  j["image_size_px"] = Json::array ({meta->frame_width, meta->frame_height});

  if (!gst_mocap_pose_meta_has_pose (meta)) {
    j["root_mm"] = nullptr;
    j["joints"] = nullptr;
    j["occluded_parts"] = nullptr;
  } else {
    j["root_mm"] = Json::array ({meta->root_position[0], meta->root_position[1],
            meta->root_position[2]});
    Json joints = Json::object ();
    for (guint n = 0; n < GST_MOCAP_N_JOINTS; n++) {
      const gfloat *q = meta->joint_rotations[n];
      Json joint;
      joint["rotation_xyzw"] = Json::array ({q[0], q[1], q[2], q[3]});
      joint["position_mm"] = Json::array ({meta->joints_3d[n][0], meta->joints_3d[n][1],
              meta->joints_3d[n][2]});
      joint["image_px"] = Json::array ({meta->joints_2d[n][0], meta->joints_2d[n][1]});
      joint["confidence"] = meta->joint_confidence[n];
      joint["visible"] = (meta->joint_visible >> n & 1u) != 0;
      joints[gst_mocap_joint_get_name (n)] = std::move (joint);
    }
    j["joints"] = std::move (joints);
    Json parts = Json::array ();
    for (guint p = 0; p < GST_MOCAP_N_BODY_PARTS; p++)
      if (meta->occluded_parts >> p & 1u)
        parts.push_back (gst_mocap_body_part_get_name (p));
    j["occluded_parts"] = std::move (parts);
  }

  const GstMocapGestureMeta *gestures = gst_buffer_get_mocap_gesture_meta (buffer);
  if (gestures) {
    Json recognised = Json::array ();
    for (guint g = 0; g < MIN (gestures->n_recognised, (guint) GST_MOCAP_MAX_GESTURES); g++)
      recognised.push_back (gesture_json (gestures->recognised[g]));
    j["gestures"] = std::move (recognised);
    j["last_gesture"] = gestures->has_last ? gesture_json (gestures->last) : Json (nullptr);
  } else {
    j["gestures"] = nullptr;
    j["last_gesture"] = nullptr;
  }
  /* Names come from other elements: bytes that are not UTF-8 become U+FFFD, not an exception. */
  return j.dump (-1, ' ', false, Json::error_handler_t::replace) + "\n";
}

/* The pose of the meta in the BVH's world frame, or nothing when it has none. */
static std::optional<mocap::Pose>
world_pose (const BvhState & bvh, const GstMocapPoseMeta * meta)
{
  if (!gst_mocap_pose_meta_has_pose (meta))
    return std::nullopt;
  mocap::Pose pose;
  const glm::vec3 root (meta->root_position[0], meta->root_position[1], meta->root_position[2]);
  pose.root = glm::vec3 (bvh.world_from_camera * glm::vec4 (root, 1.0f));
  bool finite = std::isfinite (pose.root.x) && std::isfinite (pose.root.y) &&
      std::isfinite (pose.root.z);
  for (int j = 0; j < mocap::kNumJoints; j++) {
    const gfloat *q = meta->joint_rotations[j];
    const glm::quat rotation (q[3], q[0], q[1], q[2]);
    finite = finite && std::isfinite (q[0]) && std::isfinite (q[1]) && std::isfinite (q[2]) &&
        std::isfinite (q[3]) && glm::length (rotation) > 0.5f;
    pose.rotations[j] = rotation;
  }
  if (!finite)
    return std::nullopt;
  pose.rotations[0] = glm::normalize (bvh.world_from_camera_rotation * pose.rotations[0]);
  return pose;
}

/* The frame time, from the caps or the first buffer's duration. FALSE (with an error posted)
 * when the stream does not say its rate. */
static gboolean
prepare_rate (GstPoseFileSink * self, State & state, GstBuffer * buffer)
{
  BvhState & bvh = state.bvh;
  if (state.fps_n > 0)
    bvh.options.frame_time = (double) state.fps_d / state.fps_n;
  else if (GST_BUFFER_DURATION_IS_VALID (buffer) && GST_BUFFER_DURATION (buffer) > 0)
    bvh.options.frame_time = (double) GST_BUFFER_DURATION (buffer) / GST_SECOND;
  else {
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("Cannot tell the frame rate of the BVH: the caps "
            "have no framerate and the buffers no duration."), (NULL));
    return FALSE;
  }
  if (!bvh.options.Check ()) {
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("A frame time of %g s cannot be written to a "
            "BVH.", bvh.options.frame_time), (NULL));
    return FALSE;
  }
  bvh.rate_known = true;
  return TRUE;
}

/* At the first pose: the skeleton, of the body property or of the body the pose names. FALSE
 * (with an error posted) when not even the default body loads. */
static gboolean
prepare_skeleton (GstPoseFileSink * self, State & state, const GstMocapPoseMeta * meta)
{
  BvhState & bvh = state.bvh;
  const std::string named = fixed_string (meta->body, sizeof meta->body);
  bvh.first_body = named;
  if (!bvh.skeleton) {
    std::string error = "the pose names no body";
    if (!named.empty ())
      bvh.skeleton = load_skeleton (named, error);
    bvh.skeleton_body = named;
    if (!bvh.skeleton) {
      GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("The pose's body \"%s\" is not a body model: "
              "the BVH has the skeleton of %s.", named.c_str (), mocap::kDefaultBodyName),
          ("%s. Set the body property to choose the skeleton.", error.c_str ()));
      bvh.skeleton = load_skeleton (mocap::kDefaultBodyName, error);
      bvh.skeleton_body = mocap::kDefaultBodyName;
      if (!bvh.skeleton) {
        GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND, ("Cannot load the body \"%s\" for the BVH "
                "skeleton.", mocap::kDefaultBodyName), ("%s", error.c_str ()));
        return FALSE;
      }
    }
  }
  GST_INFO_OBJECT (self, "BVH: skeleton of %s, frame time %.6f s, %s",
      bvh.skeleton_body.c_str (), bvh.options.frame_time,
      mocap::lengthUnitName (bvh.options.unit));
  return TRUE;
}

/* How many frames the stream skipped before this buffer (0 unless its timestamps jump by
 * more than half a frame and less than MAX_GAP). */
static guint64
missing_frames (GstPoseFileSink * self, State & state, GstBuffer * buffer)
{
  const GstSegment & segment = GST_BASE_SINK (self)->segment;
  const GstClockTime pts = GST_BUFFER_PTS (buffer);
  GstClockTime running = GST_CLOCK_TIME_NONE;
  if (segment.format == GST_FORMAT_TIME && GST_CLOCK_TIME_IS_VALID (pts))
    running = gst_segment_to_running_time (&segment, GST_FORMAT_TIME, pts);
  const GstClockTime frame = (GstClockTime) (state.bvh.options.frame_time * GST_SECOND);
  guint64 missing = 0;
  const GstClockTime expected = state.next_running_time;
  if (GST_CLOCK_TIME_IS_VALID (running) && GST_CLOCK_TIME_IS_VALID (expected) &&
      running > expected + frame / 2) {
    if (running - expected < MAX_GAP)
      missing = (running - expected + frame / 2) / frame;
    else
      GST_WARNING_OBJECT (self, "a jump of %" GST_TIME_FORMAT " in the timestamps: not filled",
          GST_TIME_ARGS (running - expected));
  }
  state.next_running_time = GST_CLOCK_TIME_IS_VALID (running) ? running + frame :
      GST_CLOCK_TIME_NONE;
  return missing;
}

static GstFlowReturn
render_bvh (GstPoseFileSink * self, State & state, GstBuffer * buffer,
    const GstMocapPoseMeta * meta)
{
  BvhState & bvh = state.bvh;
  if (!bvh.rate_known && !prepare_rate (self, state, buffer))
    return GST_FLOW_ERROR;
  const guint64 missing = missing_frames (self, state, buffer);
  std::optional<mocap::Pose> pose = world_pose (bvh, meta);
  if (!bvh.header_written && !pose) {
    bvh.pending += missing + 1;
    return GST_FLOW_OK;
  }
  if (!bvh.header_written && !prepare_skeleton (self, state, meta))
    return GST_FLOW_ERROR;

  const std::string body = fixed_string (meta->body, sizeof meta->body);
  if (pose && state.settings.body.empty () && !bvh.warned_other_body && body != bvh.first_body) {
    bvh.warned_other_body = true;
    GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("The pose's body changed from \"%s\" to \"%s\": "
            "the BVH keeps the skeleton of %s.", bvh.first_body.c_str (), body.c_str (),
            bvh.skeleton_body.c_str ()), ("Set the body property to choose the skeleton."));
  }

  std::string line;
  try {
    line = pose ? mocap::bvhFrameLine (*pose, bvh.options) : bvh.last_line;
  }
  catch (const std::exception & e) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED, ("Cannot write the pose of frame %"
            G_GUINT64_FORMAT " to the BVH.", state.frames), ("%s", e.what ()));
    return GST_FLOW_ERROR;
  }
  /* The frames this buffer stands for: the gap before it, held at the last pose, and itself.
   * The first pose also stands for the frames without a pose before it. */
  std::string chunk;
  guint64 count;
  if (!bvh.header_written) {
    count = bvh.pending + missing + 1;
    if (count > (guint64) mocap::kMaxBvhFrames)
      count = mocap::kMaxBvhFrames;
    const mocap::BvhHeader header = mocap::bvhHeader (*bvh.skeleton, bvh.options, (int) count);
    chunk = header.text;
    for (guint64 i = 0; i < count; i++)
      chunk += line;
    bvh.frames_field = header.frames_field;
  } else {
    count = missing + 1;
    chunk.reserve (count * line.size ());
    for (guint64 i = 0; i < missing; i++)
      chunk += bvh.last_line;
    chunk += line;
  }
  if (state.frames + count > (guint64) mocap::kMaxBvhFrames) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED, ("The BVH \"%s\" is full: %d frames.",
            state.settings.location.c_str (), mocap::kMaxBvhFrames), (NULL));
    return GST_FLOW_ERROR;
  }

  const guint64 before = state.file.complete ();
  int error = state.file.append (chunk);
  if (error != 0)
    return write_failed (self, state, error);
  /* The frames are whole in the file before the count says so: a pipeline killed between the
   * two leaves one frame more than the count, which readers take. */
  if (bvh.header_written) {
    error = state.file.overwrite (bvh.frames_field,
        mocap::bvhFramesField ((int) (state.frames + count)));
    if (error != 0) {
      state.file.cut (before);
      return write_failed (self, state, error);
    }
  }
  bvh.header_written = true;
  bvh.last_line = std::move (line);
  state.frames += count;
  return GST_FLOW_OK;
}

/* The error for a buffer without the pose asked for, naming what to put upstream. */
static GstFlowReturn
missing_pose (GstPoseFileSink * self, const State & state, GstBuffer * buffer)
{
  const gboolean truth = state.settings.pose == GST_POSE_FILE_SINK_POSE_TRUTH;
  const gboolean other = gst_buffer_get_mocap_pose_meta (buffer, !truth) != NULL;
  const gchar *name = GST_OBJECT_NAME (self);
  gchar *at = g_strdup_printf ("The buffer at %" GST_TIME_FORMAT,
      GST_TIME_ARGS (GST_BUFFER_PTS (buffer)));
  if (!truth && other)
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("%s carries no estimated pose, only mocapsrc's "
            "ground truth.", at), ("Put treefilter upstream of %s to write its estimate "
            "(... ! silpyramid ! treefilter ! posefilesink), or set pose=truth to write the "
            "truth.", name));
  else if (!truth)
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("%s carries no pose.", at), ("%s writes the pose "
            "that treefilter estimates: put treefilter upstream of it (... ! bgsubtract ! "
            "silpyramid ! treefilter ! posefilesink).", name));
  else if (other)
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("%s carries no ground-truth pose, only an "
            "estimate.", at), ("With pose=truth %s writes the truth that mocapsrc attaches: "
            "put mocapsrc at the head of the pipeline, or set pose=estimate to write the "
            "estimate.", name));
  else
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("%s carries no pose.", at), ("With pose=truth "
            "%s writes the ground truth that mocapsrc attaches: put mocapsrc upstream of it "
            "(mocapsrc ! ... ! posefilesink pose=truth).", name));
  g_free (at);
  return GST_FLOW_ERROR;
}

static GstFlowReturn
gst_pose_file_sink_render (GstBaseSink * sink, GstBuffer * buffer)
{
  GstPoseFileSink *self = GST_POSE_FILE_SINK (sink);
  State *state = self->inner->state.get ();
  if (!state) {
    GST_ELEMENT_ERROR (self, CORE, STATE_CHANGE, (NULL), ("a buffer before start"));
    return GST_FLOW_ERROR;
  }
  const GstMocapPoseMeta *meta = gst_buffer_get_mocap_pose_meta (buffer,
      state->settings.pose == GST_POSE_FILE_SINK_POSE_TRUTH);
  if (!meta)
    return missing_pose (self, *state, buffer);

  if (state->settings.format == GST_POSE_FILE_SINK_FORMAT_BVH)
    return render_bvh (self, *state, buffer, meta);

  const int error = state->file.append (ndjson_line (self, *state, buffer, meta));
  if (error != 0)
    return write_failed (self, *state, error);
  state->frames++;
  return GST_FLOW_OK;
}

static gboolean
gst_pose_file_sink_event (GstBaseSink * sink, GstEvent * event)
{
  GstPoseFileSink *self = GST_POSE_FILE_SINK (sink);
  State *state = self->inner->state.get ();
  if (state && GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP) {
    state->next_running_time = GST_CLOCK_TIME_NONE;
  } else if (state && GST_EVENT_TYPE (event) == GST_EVENT_EOS) {
    if (state->settings.format == GST_POSE_FILE_SINK_FORMAT_BVH && !state->bvh.header_written)
      GST_ELEMENT_WARNING (self, STREAM, FAILED, ("No pose in the %" G_GUINT64_FORMAT
              " frames of the stream: \"%s\" is empty.", state->bvh.pending,
              state->settings.location.c_str ()), ("A BVH needs at least one frame with a "
              "pose; the tracking state of every frame was lost (or there was no frame)."));
    const int error = state->file.sync ();
    if (error != 0) {
      GST_ELEMENT_ERROR (self, RESOURCE, WRITE, ("Could not write \"%s\" to the disk.",
              state->settings.location.c_str ()), ("%s", g_strerror (error)));
      gst_event_unref (event);
      return FALSE;
    }
    GST_INFO_OBJECT (self, "%" G_GUINT64_FORMAT " frames in %s", state->frames,
        state->settings.location.c_str ());
  }
  return GST_BASE_SINK_CLASS (parent_class)->event (sink, event);
}

static void
gst_pose_file_sink_finalize (GObject * object)
{
  GstPoseFileSink *self = GST_POSE_FILE_SINK (object);
  delete self->inner;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_pose_file_sink_init (GstPoseFileSink * self)
{
  self->inner = new Inner ();
  /* like filesink: write as fast as the poses come */
  gst_base_sink_set_sync (GST_BASE_SINK (self), FALSE);
}

static void
gst_pose_file_sink_class_init (GstPoseFileSinkClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseSinkClass *basesink_class = GST_BASE_SINK_CLASS (klass);
  const GParamFlags ready =
      (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);

  gobject_class->set_property = gst_pose_file_sink_set_property;
  gobject_class->get_property = gst_pose_file_sink_get_property;
  gobject_class->finalize = gst_pose_file_sink_finalize;

  /**
   * GstPoseFileSink:location:
   *
   * The file to write (replaced when the element starts).
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_LOCATION,
      g_param_spec_string ("location", "File location",
          "The file to write the poses to (replaced when the element starts)", NULL, ready));
  /**
   * GstPoseFileSink:format:
   *
   * NDJSON (every field of the pose meta, one frame a line) or BVH (the motion, for animation
   * tools).
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_FORMAT,
      g_param_spec_enum ("format", "Format",
          "ndjson: every field of the pose, one JSON object a frame and a line; bvh: the "
          "motion as a BVH clip of the 27-joint skeleton", GST_TYPE_POSE_FILE_SINK_FORMAT,
          DEFAULT_FORMAT, ready));
  /**
   * GstPoseFileSink:pose:
   *
   * Which pose meta to write when a buffer may carry both. A buffer without it is an error.
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_POSE,
      g_param_spec_enum ("pose", "Pose",
          "Which pose to write: treefilter's estimate or mocapsrc's ground truth; a buffer "
          "without it is an error (no falling back to the other)",
          GST_TYPE_POSE_FILE_SINK_POSE, DEFAULT_POSE, ready));
  /**
   * GstPoseFileSink:body:
   *
   * format=bvh: the body model whose rest skeleton gives the BVH's offsets. Unset: the body
   * the first pose names (A5 when that is not a body model, with a warning).
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_BODY,
      g_param_spec_string ("body", "Body",
          "bvh: the body size (A5, 9AR, ... as mocapsrc's) whose rest skeleton gives the "
          "offsets; unset: the body the first pose names", NULL, ready));
  /**
   * GstPoseFileSink:unit:
   *
   * format=bvh: the unit of offsets and root positions. Metres import at the right size into
   * Blender; centimetres are common in other tools.
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_UNIT,
      g_param_spec_enum ("unit", "Unit",
          "bvh: the unit of the offsets and root positions (m is Blender's)",
          GST_TYPE_POSE_FILE_SINK_UNIT, DEFAULT_UNIT, ready));
  /**
   * GstPoseFileSink:camera-height:
   *
   * format=bvh: where the camera of the poses stood, to turn the meta's camera frame into the
   * world frame (ground at y = 0). The defaults are those of mocapsrc and the trees.
   *
   * Since: 0.1
   */
  g_object_class_install_property (gobject_class, PROP_CAMERA_HEIGHT,
      g_param_spec_double ("camera-height", "Camera height",
          "bvh: height of the camera above the ground (mm), as mocapsrc's camera-height",
          0.0, 10000.0, kPlacementDefaults.height, ready));
  g_object_class_install_property (gobject_class, PROP_CAMERA_DISTANCE,
      g_param_spec_double ("camera-distance", "Camera distance",
          "bvh: horizontal distance from the camera to the world origin (mm), as mocapsrc's "
          "camera-distance", 500.0, 50000.0, kPlacementDefaults.distance, ready));
  g_object_class_install_property (gobject_class, PROP_CAMERA_TILT,
      g_param_spec_double ("camera-tilt", "Camera tilt",
          "bvh: how far the camera looks down (degrees; negative: up), as mocapsrc's "
          "camera-tilt", -60.0, 60.0, kPlacementDefaults.tilt, ready));
  g_object_class_install_property (gobject_class, PROP_CAMERA_LATERAL,
      g_param_spec_double ("camera-lateral", "Camera lateral offset",
          "bvh: offset of the camera along the world's +x (mm), as mocapsrc's camera-lateral",
          -10000.0, 10000.0, kPlacementDefaults.lateral, ready));

  gst_element_class_set_static_metadata (element_class,
      "Pose file sink", "Sink/File",
      "Writes the 3D pose of every frame to a file: NDJSON (every field of the pose meta) or "
      "a BVH motion clip for animation tools", "gst-mocap developers");
  gst_element_class_add_static_metadata (element_class, "example",
      "gst-launch-1.0 -e mocapsrc num-buffers=120 ! bgsubtract ! silpyramid ! treefilter ! posefilesink location=poses.ndjson");
  gst_element_class_add_static_pad_template (element_class, &sink_template);

  basesink_class->start = GST_DEBUG_FUNCPTR (gst_pose_file_sink_start);
  basesink_class->stop = GST_DEBUG_FUNCPTR (gst_pose_file_sink_stop);
  basesink_class->set_caps = GST_DEBUG_FUNCPTR (gst_pose_file_sink_set_caps);
  basesink_class->render = GST_DEBUG_FUNCPTR (gst_pose_file_sink_render);
  basesink_class->event = GST_DEBUG_FUNCPTR (gst_pose_file_sink_event);

  gst_type_mark_as_plugin_api (GST_TYPE_POSE_FILE_SINK_FORMAT, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_POSE_FILE_SINK_POSE, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_POSE_FILE_SINK_UNIT, (GstPluginAPIFlags) 0);
}

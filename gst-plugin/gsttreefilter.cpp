/* gst-mocap — treefilter: tree-based Bayesian filtering of the body's pose.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-treefilter
 * @title: treefilter
 *
 * Estimates the 3D pose of the person in every frame from the silhouette pyramid silpyramid
 * attached, and attaches it as a #GstMocapPoseMeta: the 27 joints' rotations, the root's
 * position and the 3D joints (mm, camera frame), the 2D joints in the buffer's pixels, the body
 * parts the pose hides, a confidence, the tracking state and the tree node it came from.
 *
 * It follows Okada & Stenger: the poses of a tree (built by `mocap-tree build` from motion
 * capture and a body model, #GstTreeFilter:tree) are evaluated coarse to fine against the
 * pyramid's weight maps (eq. 3: p(z|x) ∝ exp(−d²/2σ²), σ = #GstTreeFilter:likelihood-sigma);
 * a node whose posterior is low has its subtree skipped, with thresholds from the clustering's
 * distances; the posterior over the surviving leaves is carried to the next frame through a
 * first-order dynamic model in joint-angle space with σ per body part learnt from motion data
 * (eq. 8), and with #GstTreeFilter:dynamics `dm2` the σ of the parts the current estimate hides
 * is multiplied by #GstTreeFilter:occlusion-factor (eq. 9). The body's image position and scale
 * are tracked with it. With no prior — the first frame, or after the person was lost — the same
 * evaluation over the whole tree is a detector: no manual initialisation.
 *
 * A frame with nobody in it gets state `lost` and no pose; so does one no pose of the tree fits.
 *
 * With #GstTreeFilter:fit-limbs the estimate goes beyond the tree's poses: its arms and legs are
 * swung, bone by bone, until the body mesh's silhouette fits the observed one better than the
 * swing costs (a Gaussian prior around the tree's pose), each limb starting from where the last
 * frame's fit left it when that fits better than the tree's pose. Closer joints for 1–2 ms a
 * frame (docs/benchmarks.md); the tracking itself is unchanged.
 *
 * #GstTreeFilter:body `auto` chooses the body model: every body that has a tree where
 * `mocap-tree build` puts it (`mocap-tree path --body NAME`) is tracked in parallel for the
 * first second of frames with a person, the one whose estimates fit the silhouettes best (the
 * lowest mean distance) is kept, and an element message named `body` says which: `body`
 * (string), `tree` (string), `frames` (uint), `candidates` (GstValueArray of strings) and
 * `distances` (GstValueArray of doubles, each candidate's mean distance). Meanwhile the
 * buffers get the pose of the best so far.
 *
 * With #GstTreeFilter:post-messages, every frame's pose is also an element message named `pose`,
 * for applications in any language:
 *
 * * `state` (string): `initialising`, `tracking` or `lost`
 * * `confidence` (double), `node` (uint), `body` (string)
 * * `root` (GstValueArray of 3 doubles): the root (Hips) in mm, camera frame (x right, y down,
 *   z forward)
 * * `joints-3d` (GstValueArray of 81 doubles): x, y, z of the 27 joints, mm, camera frame
 * * `joints-2d` (GstValueArray of 54 doubles): x, y of the 27 joints, buffer pixels
 * * `rotations` (GstValueArray of 108 doubles): x, y, z, w of each joint's local rotation
 * * `occluded` (GstValueArray of strings): the hidden body parts
 * * `timestamp`, `stream-time`, `running-time`, `duration` (guint64)
 *
 * The joints are in the order of #GstMocapJoint (gst_mocap_joint_get_name()). When lost, the
 * arrays are empty.
 *
 * ## Example launch lines
 * |[
 * mocap-tree build --body A5
 * gst-launch-1.0 -m v4l2src ! videoconvert ! bgsubtract ! silpyramid ! treefilter ! fakesink
 * ]| Builds the default tree once, then prints every frame's pose.
 * |[
 * gst-launch-1.0 mocapsrc ! bgsubtract ! silpyramid ! treefilter ! poseeval ! fakesink
 * ]| Tracks a synthetic clip and measures the error against its ground truth.
 *
 * Since: 0.1
 */

#include "gsttreefilter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "filter/occlusion.h"
#include "filter/tree_filter.h"
#include "gst/mocap/mocapmeta.h"
#include "mocapcommon.h"
#include "tree/tree.h"

GST_DEBUG_CATEGORY_STATIC (gst_tree_filter_debug);
#define GST_CAT_DEFAULT gst_tree_filter_debug

namespace {

const mocap::FilterOptions kFilterDefaults;
constexpr GstTreeFilterDynamics DEFAULT_DYNAMICS = GST_TREE_FILTER_DYNAMICS_DM2;
constexpr gboolean DEFAULT_POST_MESSAGES = TRUE;
constexpr double DEFAULT_OCCLUSION_SHARE = 1.0;

enum {
  PROP_0,
  PROP_TREE,
  PROP_BODY,
  PROP_LIKELIHOOD_SIGMA,
  PROP_DYNAMICS,
  PROP_OCCLUSION_FACTOR,
  PROP_OCCLUSION_SHARE,
  PROP_PRIOR_FLOOR,
  PROP_POST_MESSAGES,
  PROP_FIT_LIMBS,
  PROP_FIT_INTERVAL,
};

struct Settings {
  std::string tree;             /* empty: defaultTreePath (body) */
  std::string body = mocap::kDefaultBodyName;
  double likelihood_sigma = kFilterDefaults.likelihood_sigma;
  GstTreeFilterDynamics dynamics = DEFAULT_DYNAMICS;
  double occlusion_factor = kFilterDefaults.occlusion_factor;
  double occlusion_share = DEFAULT_OCCLUSION_SHARE;
  double prior_floor = kFilterDefaults.prior_floor;
  gboolean post_messages = DEFAULT_POST_MESSAGES;
  gboolean fit_limbs = kFilterDefaults.fit_limbs;
  guint fit_interval = kFilterDefaults.fit_interval;
};

/* The tracking of one tree: with body=auto one per available body until the first second of
 * silhouettes has chosen among them, otherwise just one. */
struct Track {
  std::string path;
  mocap::Tree tree;
  std::unique_ptr<mocap::TreeFilter> filter;
  std::unique_ptr<mocap::OcclusionTest> occlusion;
  std::array<bool, mocap::kNumBodyParts> hidden {};     /* parts the last estimate hides */
  mocap::Estimate estimate;                             /* this frame's */
  double distance_sum = 0.0;    /* while choosing: the estimates' distances, */
  int scored = 0;               /* over this many frames */
  double meanDistance () const {
    return scored ? distance_sum / scored : 1e300;
  }
};

struct State {
  std::vector<std::unique_ptr<Track>> tracks;
  size_t active = 0;            /* the track whose pose the buffers get */
  int choose_frames = -1;       /* body=auto: frames with a person still to score (-1: not
                                   started; 0: chosen) */
  bool warned_several = false;
  bool checked_levels = false;
  mocap::Observation observation;  /* this frame's; its memory is reused by the next */
  Track & track () {
    return *tracks[active];
  }
  const Track & track () const {
    return *tracks[active];
  }
};

/* body=auto chooses from this many seconds of frames with a person in them */
constexpr double kChooseSeconds = 1.0;
constexpr const char *kAutoBody = "auto";

struct Inner {
  std::mutex lock;
  Settings settings;
  std::unique_ptr<State> state;
};

GstMocapTrackingState
to_meta (mocap::TrackState s)
{
  switch (s) {
    case mocap::TrackState::kTracking:
      return GST_MOCAP_TRACKING_TRACKING;
    case mocap::TrackState::kLost:
      return GST_MOCAP_TRACKING_LOST;
    case mocap::TrackState::kInitialising:
    default:
      return GST_MOCAP_TRACKING_INITIALISING;
  }
}

void
append_doubles (GValue * array, const float *values, guint n)
{
  GValue v = G_VALUE_INIT;
  for (guint i = 0; i < n; i++) {
    g_value_init (&v, G_TYPE_DOUBLE);
    g_value_set_double (&v, values[i]);
    gst_value_array_append_and_take_value (array, &v);
    v = G_VALUE_INIT;
  }
}

}  // namespace

struct _GstTreeFilter {
  GstVideoFilter parent;
  Inner *inner;
};

#define gst_tree_filter_parent_class parent_class
G_DEFINE_TYPE (GstTreeFilter, gst_tree_filter, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (treefilter, "treefilter", GST_RANK_NONE,
    GST_TYPE_TREE_FILTER, GST_DEBUG_CATEGORY_INIT (gst_tree_filter_debug, "treefilter", 0,
        "mocap tree-based filtering"));

#define GST_TYPE_TREE_FILTER_DYNAMICS (gst_tree_filter_dynamics_get_type ())
static GType
gst_tree_filter_dynamics_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_TREE_FILTER_DYNAMICS_DM1, "First-order model in joint angles (eq. 8)", "dm1"},
    {GST_TREE_FILTER_DYNAMICS_DM2,
        "First-order model with the variance of hidden parts raised (eq. 8 and 9)", "dm2"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstTreeFilterDynamics", values));
  return (GType) type;
}

static void
gst_tree_filter_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstTreeFilter *self = GST_TREE_FILTER (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_TREE:{
      const gchar *v = g_value_get_string (value);
      s.tree = v ? v : "";
      break;
    }
    case PROP_BODY:{
      const gchar *v = g_value_get_string (value);
      s.body = v && *v ? v : mocap::kDefaultBodyName;
      break;
    }
    case PROP_LIKELIHOOD_SIGMA:
      s.likelihood_sigma = g_value_get_double (value);
      break;
    case PROP_DYNAMICS:
      s.dynamics = (GstTreeFilterDynamics) g_value_get_enum (value);
      break;
    case PROP_OCCLUSION_FACTOR:
      s.occlusion_factor = g_value_get_double (value);
      break;
    case PROP_OCCLUSION_SHARE:
      s.occlusion_share = g_value_get_double (value);
      break;
    case PROP_PRIOR_FLOOR:
      s.prior_floor = g_value_get_double (value);
      break;
    case PROP_POST_MESSAGES:
      s.post_messages = g_value_get_boolean (value);
      break;
    case PROP_FIT_LIMBS:
      s.fit_limbs = g_value_get_boolean (value);
      break;
    case PROP_FIT_INTERVAL:
      s.fit_interval = g_value_get_uint (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_tree_filter_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstTreeFilter *self = GST_TREE_FILTER (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  const Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_TREE:
      g_value_set_string (value, s.tree.empty () ? NULL : s.tree.c_str ());
      break;
    case PROP_BODY:
      g_value_set_string (value, s.body.c_str ());
      break;
    case PROP_LIKELIHOOD_SIGMA:
      g_value_set_double (value, s.likelihood_sigma);
      break;
    case PROP_DYNAMICS:
      g_value_set_enum (value, s.dynamics);
      break;
    case PROP_OCCLUSION_FACTOR:
      g_value_set_double (value, s.occlusion_factor);
      break;
    case PROP_OCCLUSION_SHARE:
      g_value_set_double (value, s.occlusion_share);
      break;
    case PROP_PRIOR_FLOOR:
      g_value_set_double (value, s.prior_floor);
      break;
    case PROP_POST_MESSAGES:
      g_value_set_boolean (value, s.post_messages);
      break;
    case PROP_FIT_LIMBS:
      g_value_set_boolean (value, s.fit_limbs);
      break;
    case PROP_FIT_INTERVAL:
      g_value_set_uint (value, s.fit_interval);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static mocap::FilterOptions
filter_options (const Settings & s, const GstVideoInfo * info)
{
  mocap::FilterOptions o = kFilterDefaults;
  o.likelihood_sigma = s.likelihood_sigma;
  o.dynamics = s.dynamics == GST_TREE_FILTER_DYNAMICS_DM1 ? mocap::Dynamics::kDm1 :
      mocap::Dynamics::kDm2;
  o.occlusion_factor = s.occlusion_factor;
  o.prior_floor = s.prior_floor;
  o.fit_limbs = s.fit_limbs;
  o.fit_interval = (int) s.fit_interval;
  if (info && GST_VIDEO_INFO_FPS_N (info) > 0 && GST_VIDEO_INFO_FPS_D (info) > 0)
    o.frame_rate = (double) GST_VIDEO_INFO_FPS_N (info) / GST_VIDEO_INFO_FPS_D (info);
  return o;
}

/* The tree is loaded when the element goes to PAUSED, so that a missing or bad tree is an error
 * before the first frame. */
static gboolean
gst_tree_filter_start (GstBaseTransform * trans)
{
  GstTreeFilter *self = GST_TREE_FILTER (trans);
  Settings settings;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    settings = self->inner->settings;
  }
  const bool automatic = settings.body == kAutoBody;
  std::vector<std::string> paths;
  if (!settings.tree.empty ())
    paths.push_back (settings.tree);
  else if (!automatic)
    paths.push_back (mocap::defaultTreePath (settings.body));
  else {
    for (const std::string & name : mocap::bodySizeNames ()) {
      const std::string p = mocap::defaultTreePath (name);
      if (g_file_test (p.c_str (), G_FILE_TEST_EXISTS))
        paths.push_back (p);
    }
    if (paths.empty ()) {
      GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND,
          ("body=auto found no tree to choose from (looked for \"%s\" and the other bodies' "
              "beside it).", mocap::defaultTreePath (mocap::kDefaultBodyName).c_str ()),
          ("Build one tree per body to choose among: mocap-tree build --body NAME "
              "(mocap-tree build --body list lists them)."));
      return FALSE;
    }
  }
  auto state = std::make_unique<State> ();
  for (const std::string & path : paths) {
    auto track = std::make_unique<Track> ();
    track->path = path;
    const std::string body = settings.tree.empty () && !automatic ? settings.body : "";
    try {
      track->tree = mocap::Tree::load (path, body);
    }
    catch (const mocap::TreeError & e) {
      const gboolean exists = g_file_test (path.c_str (), G_FILE_TEST_EXISTS);
      const std::string wanted = automatic ? std::string ("NAME") : settings.body;
      if (!exists)
        GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND,
            ("There is no tree for body %s at \"%s\".", settings.body.c_str (), path.c_str ()),
            ("Build it with: mocap-tree build --body %s (the README's main command builds the "
                "default body's), or point the tree property at a tree file. %s",
                settings.body.c_str (), e.what ()));
      else
        GST_ELEMENT_ERROR (self, RESOURCE, READ, ("Cannot use the tree \"%s\".", path.c_str ()),
            ("%s. Rebuild it with: mocap-tree build --body %s --output %s", e.what (),
                wanted.c_str (), path.c_str ()));
      return FALSE;
    }
    if (!settings.tree.empty () && !automatic && settings.body != mocap::kDefaultBodyName &&
        track->tree.body () != settings.body) {
      GST_ELEMENT_ERROR (self, RESOURCE, READ, ("The tree \"%s\" is for body %s, not %s.",
              path.c_str (), track->tree.body ().c_str (), settings.body.c_str ()),
          ("Unset body to use the tree's, or build a tree for %s.", settings.body.c_str ()));
      return FALSE;
    }
    try {
      mocap::BodyModel body = mocap::loadBodyModel (track->tree.body ());
      track->filter = std::make_unique<mocap::TreeFilter> (track->tree, body.skeleton,
          filter_options (settings, NULL));
      track->filter->setBody (body);
      track->occlusion = std::make_unique<mocap::OcclusionTest> (std::move (body),
          track->tree.camera ());
    }
    catch (const std::exception & e) {
      GST_ELEMENT_ERROR (self, LIBRARY, INIT, ("Cannot track with the tree \"%s\".",
              path.c_str ()), ("%s", e.what ()));
      return FALSE;
    }
    GST_INFO_OBJECT (self, "tree %s: body %s, %u nodes in %d levels", path.c_str (),
        track->tree.body ().c_str (), track->tree.nodeCount (), track->tree.levelCount ());
    if (!state->tracks.empty () &&
        track->tree.levelCount () != state->tracks.front ()->tree.levelCount ()) {
      GST_ELEMENT_ERROR (self, RESOURCE, READ, ("The trees \"%s\" and \"%s\" have different "
              "levels: body=auto cannot compare them.", state->tracks.front ()->path.c_str (),
              path.c_str ()), ("Build them with the same --levels."));
      return FALSE;
    }
    state->tracks.push_back (std::move (track));
  }
  if (state->tracks.size () == 1)
    state->choose_frames = 0;   /* nothing to choose */
  std::lock_guard<std::mutex> guard (self->inner->lock);
  self->inner->state = std::move (state);
  return TRUE;
}

static gboolean
gst_tree_filter_stop (GstBaseTransform * trans)
{
  GstTreeFilter *self = GST_TREE_FILTER (trans);
  std::unique_ptr<State> state;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    state = std::move (self->inner->state);
  }
  return TRUE;
}

/* The observation of a frame, from the metas (views of their planes: nothing is copied but the
 * prefix sums the evaluation needs), into the last frame's memory. */
static void
make_observation (const GstMocapPyramidMeta * pyramid, const GstMocapSilhouetteMeta * silhouette,
    mocap::Observation & obs)
{
  obs.window = cv::Rect2d (pyramid->window.x, pyramid->window.y, pyramid->window.width,
      pyramid->window.height);
  obs.working = cv::Size ((int) pyramid->working_width, (int) pyramid->working_height);
  obs.person = silhouette ? cv::Rect (silhouette->person.x, silhouette->person.y,
      silhouette->person.width, silhouette->person.height) : cv::Rect ();
  obs.blobs = silhouette ? (int) silhouette->n_blobs : 0;
  obs.levels.resize (pyramid->n_levels);
  for (guint l = 0; l < pyramid->n_levels; l++)
    obs.levels[l].assign (mocap::gst::planeMat (pyramid->levels[l].mask),
        mocap::gst::planeMat (pyramid->levels[l].weight), obs.window, obs.working);
}

static void
attach_pose (GstTreeFilter * self, GstVideoFrame * frame, const State & state,
    const mocap::Estimate & e, const mocap::Observation & obs)
{
  GstMocapPoseMeta *meta = gst_buffer_add_mocap_pose_meta (frame->buffer);
  meta->state = to_meta (e.state);
  meta->ground_truth = FALSE;
  meta->frame_width = (guint) GST_VIDEO_FRAME_WIDTH (frame);
  meta->frame_height = (guint) GST_VIDEO_FRAME_HEIGHT (frame);
  g_strlcpy (meta->body, state.track ().tree.body ().c_str (), sizeof (meta->body));
  if (!e.has_pose)
    return;
  meta->confidence = (gfloat) e.confidence;
  meta->node_id = e.node;
  for (int c = 0; c < 3; c++)
    meta->root_position[c] = e.root_camera[c];
  /* working pixels -> this buffer's pixels (pixel centres) */
  const double sx = (double) meta->frame_width / std::max (1, obs.working.width);
  const double sy = (double) meta->frame_height / std::max (1, obs.working.height);
  meta->joint_visible = 0;
  meta->occluded_parts = 0;
  for (int p = 0; p < GST_MOCAP_N_BODY_PARTS; p++)
    if (state.track ().hidden[p])
      meta->occluded_parts |= 1u << p;
  for (int j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    const glm::quat & q = e.rotations[j];
    meta->joint_rotations[j][0] = q.x;
    meta->joint_rotations[j][1] = q.y;
    meta->joint_rotations[j][2] = q.z;
    meta->joint_rotations[j][3] = q.w;
    for (int c = 0; c < 3; c++)
      meta->joints_3d[j][c] = e.joints_camera[j][c];
    const double x = (e.joints_working[j].x + 0.5) * sx - 0.5;
    const double y = (e.joints_working[j].y + 0.5) * sy - 0.5;
    meta->joints_2d[j][0] = (gfloat) x;
    meta->joints_2d[j][1] = (gfloat) y;
    meta->joint_confidence[j] = (gfloat) e.confidence;
    const bool inside = x >= -0.5 && y >= -0.5 && x < meta->frame_width - 0.5 &&
        y < meta->frame_height - 0.5;
    if (inside && !state.track ().hidden[gst_mocap_joint_get_body_part ((guint) j)])
      meta->joint_visible |= 1u << j;
  }
}

static void
post_pose (GstTreeFilter * self, GstBuffer * buffer, const GstMocapPoseMeta * meta)
{
  GValue root = G_VALUE_INIT, j3 = G_VALUE_INIT, j2 = G_VALUE_INIT, rot = G_VALUE_INIT,
      occluded = G_VALUE_INIT;
  gst_value_array_init (&root, 3);
  gst_value_array_init (&j3, 81);
  gst_value_array_init (&j2, 54);
  gst_value_array_init (&rot, 108);
  gst_value_array_init (&occluded, GST_MOCAP_N_BODY_PARTS);
  if (meta->node_id != GST_MOCAP_NO_NODE) {
    append_doubles (&root, meta->root_position, 3);
    append_doubles (&j3, &meta->joints_3d[0][0], 81);
    append_doubles (&j2, &meta->joints_2d[0][0], 54);
    append_doubles (&rot, &meta->joint_rotations[0][0], 108);
    for (guint p = 0; p < GST_MOCAP_N_BODY_PARTS; p++) {
      if (!(meta->occluded_parts & (1u << p)))
        continue;
      GValue v = G_VALUE_INIT;
      g_value_init (&v, G_TYPE_STRING);
      g_value_set_string (&v, gst_mocap_body_part_get_name (p));
      gst_value_array_append_and_take_value (&occluded, &v);
    }
  }
  const GstSegment *segment = &GST_BASE_TRANSFORM (self)->segment;
  const GstClockTime pts = GST_BUFFER_PTS (buffer);
  GstStructure *s = gst_structure_new ("pose",
      "state", G_TYPE_STRING, gst_mocap_tracking_state_get_name (meta->state),
      "confidence", G_TYPE_DOUBLE, (gdouble) meta->confidence,
      "node", G_TYPE_UINT, meta->node_id,
      "body", G_TYPE_STRING, meta->body,
      "timestamp", G_TYPE_UINT64, pts,
      "stream-time", G_TYPE_UINT64, gst_segment_to_stream_time (segment, GST_FORMAT_TIME, pts),
      "running-time", G_TYPE_UINT64, gst_segment_to_running_time (segment, GST_FORMAT_TIME,
          pts), "duration", G_TYPE_UINT64, GST_BUFFER_DURATION (buffer), NULL);
  gst_structure_take_value (s, "root", &root);
  gst_structure_take_value (s, "joints-3d", &j3);
  gst_structure_take_value (s, "joints-2d", &j2);
  gst_structure_take_value (s, "rotations", &rot);
  gst_structure_take_value (s, "occluded", &occluded);
  gst_element_post_message (GST_ELEMENT (self), gst_message_new_element (GST_OBJECT (self), s));
}

/* body=auto: every track scores the frames with a person by the distance of its estimate (a
 * track with no pose there, the lost distance); the pose of the best so far goes on the
 * buffers. After kChooseSeconds of such frames the best is kept, the others dropped, and a
 * "body" message says which it is. */
static void
choose_body (GstTreeFilter * self, State & state, const GstVideoInfo * info)
{
  bool any = false;
  for (const auto & track : state.tracks)
    any = any || track->estimate.has_pose;
  if (!any)
    return;                     /* nobody in view */
  if (state.choose_frames < 0) {
    const double fps = GST_VIDEO_INFO_FPS_N (info) > 0 && GST_VIDEO_INFO_FPS_D (info) > 0 ?
        (double) GST_VIDEO_INFO_FPS_N (info) / GST_VIDEO_INFO_FPS_D (info) : 30.0;
    state.choose_frames = std::max (1, (int) std::lround (kChooseSeconds * fps));
  }
  /* a tree that finds no pose where another does scores as badly as a lost track */
  for (const auto & track : state.tracks) {
    track->distance_sum += track->estimate.has_pose ? track->estimate.distance :
        kFilterDefaults.lost_distance;
    track->scored++;
  }
  for (size_t i = 0; i < state.tracks.size (); i++)
    if (state.tracks[i]->meanDistance () < state.track ().meanDistance ())
      state.active = i;
  if (--state.choose_frames > 0)
    return;

  GValue bodies = G_VALUE_INIT, distances = G_VALUE_INIT;
  gst_value_array_init (&bodies, (guint) state.tracks.size ());
  gst_value_array_init (&distances, (guint) state.tracks.size ());
  std::string summary;
  for (const auto & track : state.tracks) {
    GValue v = G_VALUE_INIT;
    g_value_init (&v, G_TYPE_STRING);
    g_value_set_string (&v, track->tree.body ().c_str ());
    gst_value_array_append_and_take_value (&bodies, &v);
    g_value_init (&v, G_TYPE_DOUBLE);
    g_value_set_double (&v, track->meanDistance ());
    gst_value_array_append_and_take_value (&distances, &v);
    summary += " " + track->tree.body () + " " + std::to_string (track->meanDistance ());
  }
  const Track & chosen = state.track ();
  GST_INFO_OBJECT (self, "body=auto chose %s (%s) over %d frames; mean distances:%s",
      chosen.tree.body ().c_str (), chosen.path.c_str (), chosen.scored, summary.c_str ());
  GstStructure *s = gst_structure_new ("body", "body", G_TYPE_STRING,
      chosen.tree.body ().c_str (), "tree", G_TYPE_STRING, chosen.path.c_str (),
      "frames", G_TYPE_UINT, (guint) chosen.scored, NULL);
  gst_structure_take_value (s, "candidates", &bodies);
  gst_structure_take_value (s, "distances", &distances);
  gst_element_post_message (GST_ELEMENT (self), gst_message_new_element (GST_OBJECT (self), s));

  std::unique_ptr<Track> keep = std::move (state.tracks[state.active]);
  state.tracks.clear ();
  state.tracks.push_back (std::move (keep));
  state.active = 0;
}

static GstFlowReturn
gst_tree_filter_transform_frame_ip (GstVideoFilter * filter, GstVideoFrame * frame)
{
  GstTreeFilter *self = GST_TREE_FILTER (filter);
  Settings settings;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    settings = self->inner->settings;
  }
  State *state = self->inner->state.get ();
  if (!state) {
    GST_ELEMENT_ERROR (self, CORE, STATE_CHANGE, (NULL), ("a frame before the tree"));
    return GST_FLOW_ERROR;
  }
  const GstMocapPyramidMeta *pyramid = gst_buffer_get_mocap_pyramid_meta (frame->buffer);
  if (!pyramid) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED,
        ("treefilter received a frame without a silhouette pyramid: put silpyramid before it."),
        ("The frame carries no GstMocapPyramidMeta. A working chain is "
            "'... ! videoconvert ! bgsubtract ! silpyramid ! treefilter ! ...'."));
    return GST_FLOW_ERROR;
  }
  const GstMocapSilhouetteMeta *silhouette = gst_buffer_get_mocap_silhouette_meta (frame->buffer);
  if (pyramid->n_levels > 0 && !state->checked_levels) {
    if ((int) pyramid->n_levels != state->track ().tree.levelCount ()) {
      GST_ELEMENT_ERROR (self, STREAM, FORMAT,
          ("silpyramid gives %u levels, but the tree has %d.", pyramid->n_levels,
              state->track ().tree.levelCount ()),
          ("Set silpyramid's levels to as many as the tree's (mocap-tree info shows them)."));
      return GST_FLOW_ERROR;
    }
    state->checked_levels = true;
  }
  if (silhouette && silhouette->n_blobs > 1 && !state->warned_several) {
    GST_ELEMENT_WARNING (self, STREAM, FAILED,
        ("Several people are in view (%u separate silhouettes): tracking the largest.",
            silhouette->n_blobs), ("treefilter tracks one person."));
    state->warned_several = true;
  }

  mocap::Observation & observation = state->observation;
  const bool ready = pyramid->state == GST_MOCAP_SILHOUETTE_READY;
  if (ready)
    make_observation (pyramid, silhouette, observation);
  const mocap::FilterOptions options = filter_options (settings, &filter->in_info);
  try {
    for (const auto & track : state->tracks) {
      track->filter->setOptions (options);
      /* no silhouettes while bgsubtract (re)learns the background, e.g. after the input's size
       * changed: the track from before the gap says nothing about after it, detect afresh */
      if (!ready)
        track->filter->reset ();
      track->estimate = ready ? track->filter->step (observation, &track->hidden) :
          mocap::Estimate ();
      /* eq. 9's hidden parts, of the tree's pose (the one the particles carry, not the fitted
       * one: the tracking stays as it is without fit-limbs) */
      if (track->estimate.has_pose && settings.dynamics == GST_TREE_FILTER_DYNAMICS_DM2)
        track->hidden = track->occlusion->hiddenParts (track->estimate.tree_pose, 1,
            settings.occlusion_share);
      else if (!track->estimate.has_pose)
        track->hidden.fill (false);
    }
  }
  catch (const std::exception & e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Tracking failed."), ("%s", e.what ()));
    return GST_FLOW_ERROR;
  }
  if (state->choose_frames != 0)
    choose_body (self, *state, &filter->in_info);
  const mocap::Estimate & estimate = state->track ().estimate;
  attach_pose (self, frame, *state, estimate, observation);
  if (settings.post_messages)
    post_pose (self, frame->buffer, gst_buffer_get_mocap_pose_meta (frame->buffer, FALSE));
  return GST_FLOW_OK;
}

static GstFlowReturn
gst_tree_filter_transform_ip (GstBaseTransform * trans, GstBuffer * buffer)
{
  if (!mocap::gst::checkFrame (GST_ELEMENT (trans), buffer, &GST_VIDEO_FILTER (trans)->in_info))
    return GST_FLOW_ERROR;
  return GST_BASE_TRANSFORM_CLASS (parent_class)->transform_ip (trans, buffer);
}

static gboolean
gst_tree_filter_sink_event (GstBaseTransform * trans, GstEvent * event)
{
  GstTreeFilter *self = GST_TREE_FILTER (trans);
  /* after a seek the previous frame says nothing about the next: detect afresh */
  if (GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP && self->inner->state)
    for (const auto & track : self->inner->state->tracks)
      track->filter->reset ();
  return GST_BASE_TRANSFORM_CLASS (parent_class)->sink_event (trans, event);
}

static void
gst_tree_filter_finalize (GObject * object)
{
  delete GST_TREE_FILTER (object)->inner;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_tree_filter_init (GstTreeFilter * self)
{
  self->inner = new Inner ();
}

static void
gst_tree_filter_class_init (GstTreeFilterClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const GParamFlags flags = (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
  const GParamFlags playing = (GParamFlags) (flags | GST_PARAM_MUTABLE_PLAYING);
  const GParamFlags ready = (GParamFlags) (flags | GST_PARAM_MUTABLE_READY);

  gobject_class->set_property = gst_tree_filter_set_property;
  gobject_class->get_property = gst_tree_filter_get_property;
  gobject_class->finalize = gst_tree_filter_finalize;

  g_object_class_install_property (gobject_class, PROP_TREE,
      g_param_spec_string ("tree", "Tree",
          "Tree file (mocap-tree build); unset: the body's tree in the default place "
          "(where mocap-tree build writes it)", NULL, ready));
  g_object_class_install_property (gobject_class, PROP_BODY,
      g_param_spec_string ("body", "Body",
          "Body size the tree is for (A5, 9AR, ... see models/body/sizes.tsv); with tree set, "
          "the tree must be this body's. \"auto\": every body with a tree where mocap-tree build "
          "puts it is tracked for the first second with a person, and the best fitting kept "
          "(a \"body\" element message says which)", mocap::kDefaultBodyName, ready));
  g_object_class_install_property (gobject_class, PROP_LIKELIHOOD_SIGMA,
      g_param_spec_double ("likelihood-sigma", "Likelihood sigma",
          "sigma of the likelihood, eq. 3, on the distance normalised to the coarsest level: "
          "smaller trusts the silhouette more against the dynamics", 0.001, 100.0,
          kFilterDefaults.likelihood_sigma, playing));
  g_object_class_install_property (gobject_class, PROP_DYNAMICS,
      g_param_spec_enum ("dynamics", "Dynamics",
          "Dynamic model: dm1 (eq. 8) or dm2 (eq. 8 with hidden parts' variance raised, eq. 9)",
          GST_TYPE_TREE_FILTER_DYNAMICS, DEFAULT_DYNAMICS, playing));
  g_object_class_install_property (gobject_class, PROP_OCCLUSION_FACTOR,
      g_param_spec_double ("occlusion-factor", "Occlusion factor",
          "m of eq. 9: how much more a hidden part may move from frame to frame (dm2)", 1.0,
          50.0, kFilterDefaults.occlusion_factor, playing));
  g_object_class_install_property (gobject_class, PROP_OCCLUSION_SHARE,
      g_param_spec_double ("occlusion-share", "Occlusion share",
          "dm2: a body part counts as hidden when at least this share of its projection is "
          "hidden behind other parts; 1 is the paper's test, only wholly hidden parts", 0.05,
          1.0, DEFAULT_OCCLUSION_SHARE, playing));
  g_object_class_install_property (gobject_class, PROP_PRIOR_FLOOR,
      g_param_spec_double ("prior-floor", "Prior floor",
          "Floor of the dynamics' factor for the body's pose (all but which way the person "
          "faces): how little a jump to a pose far from the last costs. Higher follows a person "
          "turning round better, lower holds the track through ambiguous silhouettes "
          "(docs/elements/treefilter.md)", 1e-6, 0.5, kFilterDefaults.prior_floor, playing));
  g_object_class_install_property (gobject_class, PROP_POST_MESSAGES,
      g_param_spec_boolean ("post-messages", "Post messages",
          "Post every frame's pose as a \"pose\" element message", DEFAULT_POST_MESSAGES,
          playing));
  g_object_class_install_property (gobject_class, PROP_FIT_LIMBS,
      g_param_spec_boolean ("fit-limbs", "Fit limbs",
          "Fit the estimate's arms and legs to the silhouette beyond the tree's poses: closer "
          "joints (held-out clips 5.43 -> 4.96 px) for 1-2 ms a frame more "
          "(docs/elements/treefilter.md)",
          kFilterDefaults.fit_limbs, playing));
  g_object_class_install_property (gobject_class, PROP_FIT_INTERVAL,
      g_param_spec_uint ("fit-interval", "Fit interval",
          "With fit-limbs, the full fit every this many frames; between, each limb only keeps "
          "the last fit where that fits better than the tree's pose: 2 costs 60 % of the fit, "
          "3 under half (docs/elements/treefilter.md)", 1, 1000,
          (guint) kFilterDefaults.fit_interval, playing));

  gst_element_class_set_static_metadata (element_class,
      "Tree-based pose filter", "Filter/Analyzer/Video",
      "Estimates the 3D pose of a body from its silhouette pyramid by tree-based Bayesian "
      "filtering over a hierarchy of model silhouettes, and attaches it as metadata (with "
      "post-messages, also a \"pose\" element message every frame)",
      "gst-mocap developers");
  gst_element_class_add_static_metadata (element_class, "example",
      "gst-launch-1.0 -m mocapsrc ! bgsubtract ! silpyramid ! treefilter ! fakesink");
  GstCaps *caps = gst_caps_from_string ("video/x-raw");
  gst_element_class_add_pad_template (element_class,
      gst_pad_template_new ("sink", GST_PAD_SINK, GST_PAD_ALWAYS, caps));
  gst_element_class_add_pad_template (element_class,
      gst_pad_template_new ("src", GST_PAD_SRC, GST_PAD_ALWAYS, caps));
  gst_caps_unref (caps);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_tree_filter_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_tree_filter_stop);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_tree_filter_sink_event);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_tree_filter_transform_ip);
  filter_class->transform_frame_ip = GST_DEBUG_FUNCPTR (gst_tree_filter_transform_frame_ip);

  gst_type_mark_as_plugin_api (GST_TYPE_TREE_FILTER_DYNAMICS, (GstPluginAPIFlags) 0);
}

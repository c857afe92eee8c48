/* gst-mocap — metadata shared by the mocap elements and by applications.
 *
 * Link with `pkg-config --cflags --libs gstreamer-mocap-1.0`; this library does not pull in
 * the tracking algorithms.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include "mocap-skeleton.h"

G_BEGIN_DECLS

#ifndef GST_MOCAP_API
# define GST_MOCAP_API extern __attribute__ ((visibility ("default")))
#endif

/* ---------------------------------------------------------------------------------------------
 * Images carried by the metas
 * ------------------------------------------------------------------------------------------- */

/**
 * GstMocapPlaneFormat:
 * @GST_MOCAP_PLANE_U8: one unsigned byte a pixel (masks: 0 or 255)
 * @GST_MOCAP_PLANE_F32: one 32-bit float a pixel (distances, weights)
 */
typedef enum {
  GST_MOCAP_PLANE_U8 = 0,
  GST_MOCAP_PLANE_F32 = 1,
} GstMocapPlaneFormat;

/**
 * GstMocapPlane:
 * @format: pixel format
 * @width: width in pixels
 * @height: height in pixels
 * @stride: bytes from one row to the next
 * @data: first pixel; read-only, owned by the meta that holds the plane and valid as long as it
 *
 * A read-only image owned by a meta. Copies of a meta (through tee, queue or a copying
 * transform) share the pixels.
 */
typedef struct {
  GstMocapPlaneFormat format;
  guint width;
  guint height;
  gsize stride;
  gconstpointer data;
} GstMocapPlane;

/**
 * gst_mocap_plane_row:
 * Returns: the first byte of row @y of @plane.
 */
static inline gconstpointer
gst_mocap_plane_row (const GstMocapPlane * plane, guint y)
{
  return (const guint8 *) plane->data + (gsize) y * plane->stride;
}

/**
 * GstMocapRect:
 * An integer rectangle; for windows it may extend beyond the image it refers to.
 */
typedef struct {
  gint x;
  gint y;
  gint width;
  gint height;
} GstMocapRect;

/* ---------------------------------------------------------------------------------------------
 * Silhouette meta (bgsubtract)
 * ------------------------------------------------------------------------------------------- */

/**
 * GstMocapSilhouetteState:
 * @GST_MOCAP_SILHOUETTE_LEARNING: the background model is still being learnt; the mask is empty
 * @GST_MOCAP_SILHOUETTE_READY: the mask is the foreground of this frame
 */
typedef enum {
  GST_MOCAP_SILHOUETTE_LEARNING = 0,
  GST_MOCAP_SILHOUETTE_READY = 1,
} GstMocapSilhouetteState;

GST_MOCAP_API GType gst_mocap_silhouette_state_get_type (void);
#define GST_TYPE_MOCAP_SILHOUETTE_STATE (gst_mocap_silhouette_state_get_type ())

/**
 * GstMocapSilhouetteMeta:
 * @meta: parent
 * @state: learning or ready
 * @mask: the foreground mask (U8, 0 or 255) at the working resolution; it always covers the
 *   whole frame, whatever the buffer's size, so it survives scaling unchanged
 * @person: bounding box of the person in @mask pixels (width 0 when nobody is seen)
 * @person_area: foreground pixels of the person
 * @n_blobs: separate foreground blobs kept (1 for one person; more for several people)
 * @foreground_fraction: foreground pixels / all pixels of @mask
 */
typedef struct {
  GstMeta meta;

  GstMocapSilhouetteState state;
  GstMocapPlane mask;
  GstMocapRect person;
  guint person_area;
  guint n_blobs;
  gfloat foreground_fraction;

  /*< private >*/
  GBytes *storage;
} GstMocapSilhouetteMeta;

GST_MOCAP_API GType gst_mocap_silhouette_meta_api_get_type (void);
#define GST_MOCAP_SILHOUETTE_META_API_TYPE (gst_mocap_silhouette_meta_api_get_type ())
GST_MOCAP_API const GstMetaInfo *gst_mocap_silhouette_meta_get_info (void);
#define GST_MOCAP_SILHOUETTE_META_INFO (gst_mocap_silhouette_meta_get_info ())

/**
 * gst_buffer_add_mocap_silhouette_meta:
 * @buffer: a writable buffer
 * @storage: (transfer none) (nullable): bytes that hold the mask pixels; the meta takes a
 *   reference. %NULL for a meta without a mask (learning).
 *
 * Returns: (transfer none): the new meta, zeroed but for @storage; the caller fills the fields
 *   and points @mask.data into @storage.
 */
GST_MOCAP_API GstMocapSilhouetteMeta *gst_buffer_add_mocap_silhouette_meta (GstBuffer * buffer,
    GBytes * storage);

#define gst_buffer_get_mocap_silhouette_meta(b) \
  ((GstMocapSilhouetteMeta *) gst_buffer_get_meta ((b), GST_MOCAP_SILHOUETTE_META_API_TYPE))

/* ---------------------------------------------------------------------------------------------
 * Pyramid meta (silpyramid)
 * ------------------------------------------------------------------------------------------- */

/**
 * GstMocapDistance:
 * @GST_MOCAP_DISTANCE_XOR: Hamming distance, every pixel weighs 1 (DESIGN.md eq. 4)
 * @GST_MOCAP_DISTANCE_WXOR: core-weighted XOR, w = D(S) + α·D(S̄) (eq. 5, 6)
 * @GST_MOCAP_DISTANCE_NWXOR: normalised core-weighted XOR,
 *   w = D(S) + α·D(S̄)/(D(S̄) + D(S_sk)) (eq. 7)
 */
typedef enum {
  GST_MOCAP_DISTANCE_XOR = 0,
  GST_MOCAP_DISTANCE_WXOR = 1,
  GST_MOCAP_DISTANCE_NWXOR = 2,
} GstMocapDistance;

GST_MOCAP_API GType gst_mocap_distance_get_type (void);
#define GST_TYPE_MOCAP_DISTANCE (gst_mocap_distance_get_type ())

#define GST_MOCAP_PYRAMID_MAX_LEVELS 4

/**
 * GstMocapPyramidLevel:
 * @width: level width
 * @height: level height
 * @mask: the silhouette S in the window (U8, 0/255)
 * @dist_outside: D(S), distance to the silhouette: 0 inside, growing outside (F32, level px)
 * @dist_inside: D(S̄), distance to the background: 0 outside, growing inside (F32, level px)
 * @skeleton: the shape skeleton S_sk, the ridge of D(S̄) (U8, 0/255)
 * @dist_skeleton: D(S_sk), distance to the skeleton (F32, level px), computed within the
 *   silhouette's bounding box grown by one pixel, where eq. 7 uses it; width + height elsewhere
 * @weight: the per-pixel weight w(k) of the meta's distance (F32)
 * @inside_weight_sum: Σ w(k) over the pixels of S (a model silhouette that covers nothing
 *   costs this much)
 *
 * Level pixel (u, v) covers working-resolution pixel
 * (window.x + (u + 0.5)·window.width/width − 0.5, window.y + (v + 0.5)·window.height/height − 0.5).
 */
typedef struct {
  guint width;
  guint height;
  GstMocapPlane mask;
  GstMocapPlane dist_outside;
  GstMocapPlane dist_inside;
  GstMocapPlane skeleton;
  GstMocapPlane dist_skeleton;
  GstMocapPlane weight;
  gdouble inside_weight_sum;
} GstMocapPyramidLevel;

/**
 * GstMocapPyramidMeta:
 * @meta: parent
 * @state: the state of the silhouette it was made from
 * @distance: which weight the levels' @weight planes hold
 * @core_weight: α of eq. 6 and 7
 * @working_width: width of the silhouette mask the window refers to
 * @working_height: height of that mask
 * @window: the window around the person, in working-resolution pixels; every level covers it
 * @n_levels: number of levels, coarse to fine; 0 when there is no person (or still learning)
 * @levels: the levels
 */
typedef struct {
  GstMeta meta;

  GstMocapSilhouetteState state;
  GstMocapDistance distance;
  gfloat core_weight;
  guint working_width;
  guint working_height;
  GstMocapRect window;
  guint n_levels;
  GstMocapPyramidLevel levels[GST_MOCAP_PYRAMID_MAX_LEVELS];

  /*< private >*/
  GBytes *storage;
} GstMocapPyramidMeta;

GST_MOCAP_API GType gst_mocap_pyramid_meta_api_get_type (void);
#define GST_MOCAP_PYRAMID_META_API_TYPE (gst_mocap_pyramid_meta_api_get_type ())
GST_MOCAP_API const GstMetaInfo *gst_mocap_pyramid_meta_get_info (void);
#define GST_MOCAP_PYRAMID_META_INFO (gst_mocap_pyramid_meta_get_info ())

/**
 * gst_buffer_add_mocap_pyramid_meta:
 * @buffer: a writable buffer
 * @storage: (transfer none) (nullable): bytes that hold every plane of every level
 *
 * Returns: (transfer none): the new meta, zeroed but for @storage.
 */
GST_MOCAP_API GstMocapPyramidMeta *gst_buffer_add_mocap_pyramid_meta (GstBuffer * buffer,
    GBytes * storage);

#define gst_buffer_get_mocap_pyramid_meta(b) \
  ((GstMocapPyramidMeta *) gst_buffer_get_meta ((b), GST_MOCAP_PYRAMID_META_API_TYPE))

/* ---------------------------------------------------------------------------------------------
 * Skeleton and pose meta (treefilter; mocapsrc with ground truth)
 * ------------------------------------------------------------------------------------------- */

/**
 * GstMocapJoint:
 * The 27 joints, parents first (MakeHuman's cmu_mb rig without the hip joints and thumbs).
 */
typedef enum {
#define GST_MOCAP_X(e, name, parent, part) GST_MOCAP_JOINT_##e,
  MOCAP_SKELETON_JOINTS (GST_MOCAP_X)
#undef GST_MOCAP_X
} GstMocapJoint;

/**
 * GstMocapBodyPart:
 * The 14 body parts of the occlusion flags.
 */
typedef enum {
#define GST_MOCAP_X(e, name) GST_MOCAP_BODY_PART_##e,
  MOCAP_BODY_PARTS (GST_MOCAP_X)
#undef GST_MOCAP_X
} GstMocapBodyPart;

#define GST_MOCAP_N_JOINTS MOCAP_N_JOINTS
#define GST_MOCAP_N_BODY_PARTS MOCAP_N_BODY_PARTS

/** Returns: the joint's name as in BVH files ("Hips", "LeftForeArm", ...), %NULL if out of range */
GST_MOCAP_API const gchar *gst_mocap_joint_get_name (guint joint);
/** Returns: the joint's parent, or -1 for the root or an out-of-range joint */
GST_MOCAP_API gint gst_mocap_joint_get_parent (guint joint);
/** Returns: the body part the joint's bone belongs to, or -1 if out of range */
GST_MOCAP_API gint gst_mocap_joint_get_body_part (guint joint);
/** Returns: the joint called @name, or -1 */
GST_MOCAP_API gint gst_mocap_joint_from_name (const gchar * name);
/** Returns: the body part's name ("left-lower-arm", ...), %NULL if out of range */
GST_MOCAP_API const gchar *gst_mocap_body_part_get_name (guint part);

/**
 * GstMocapTrackingState:
 * @GST_MOCAP_TRACKING_INITIALISING: no pose yet; detection over the whole tree
 * @GST_MOCAP_TRACKING_TRACKING: the pose follows the previous one
 * @GST_MOCAP_TRACKING_LOST: the person was lost; the pose fields hold nothing
 */
typedef enum {
  GST_MOCAP_TRACKING_INITIALISING = 0,
  GST_MOCAP_TRACKING_TRACKING = 1,
  GST_MOCAP_TRACKING_LOST = 2,
} GstMocapTrackingState;

GST_MOCAP_API GType gst_mocap_tracking_state_get_type (void);
#define GST_TYPE_MOCAP_TRACKING_STATE (gst_mocap_tracking_state_get_type ())
/** Returns: the state's name as in messages and files ("initialising", "tracking", "lost"),
 * %NULL if out of range */
GST_MOCAP_API const gchar *gst_mocap_tracking_state_get_name (GstMocapTrackingState state);

#define GST_MOCAP_BODY_NAME_LEN 32
#define GST_MOCAP_NO_NODE G_MAXUINT32

/**
 * GstMocapPoseMeta:
 * @meta: parent
 * @state: tracking state
 * @ground_truth: %TRUE when the pose is the truth (mocapsrc), %FALSE when it is an estimate
 * @confidence: overall confidence of the estimate, 0..1
 * @node_id: tree node of the estimate, or %GST_MOCAP_NO_NODE
 * @body: the body model's size name (NUL-terminated)
 * @root_position: the root (Hips) in mm, camera frame (x right, y down, z forward)
 * @joint_rotations: each joint's rotation relative to its parent and to the rest pose, as a unit
 *   quaternion (x, y, z, w); the root's is relative to the camera frame
 * @joints_3d: joint positions in mm, camera frame
 * @joints_2d: joint positions in pixels of the buffer the meta is attached to
 * @joint_confidence: per-joint confidence, 0..1
 * @joint_visible: bit j set when joint j is visible (not self-occluded and inside the frame)
 * @occluded_parts: bit p set when body part p is hidden (assigned to no pixel)
 * @frame_width: width the 2D positions refer to (the buffer's width)
 * @frame_height: height the 2D positions refer to
 *
 * Close to GstAnalytics' keypoint model (1.24+): a named group of 27 keypoints with 2D/3D
 * positions, confidence and visibility, and the skeleton links given by
 * gst_mocap_joint_get_parent(). See docs/metadata.md for the mapping.
 */
typedef struct {
  GstMeta meta;

  GstMocapTrackingState state;
  gboolean ground_truth;
  gfloat confidence;
  guint32 node_id;
  gchar body[GST_MOCAP_BODY_NAME_LEN];

  gfloat root_position[3];
  gfloat joint_rotations[GST_MOCAP_N_JOINTS][4];
  gfloat joints_3d[GST_MOCAP_N_JOINTS][3];
  gfloat joints_2d[GST_MOCAP_N_JOINTS][2];
  gfloat joint_confidence[GST_MOCAP_N_JOINTS];
  guint32 joint_visible;
  guint32 occluded_parts;
  guint frame_width;
  guint frame_height;
} GstMocapPoseMeta;

GST_MOCAP_API GType gst_mocap_pose_meta_api_get_type (void);
#define GST_MOCAP_POSE_META_API_TYPE (gst_mocap_pose_meta_api_get_type ())
GST_MOCAP_API const GstMetaInfo *gst_mocap_pose_meta_get_info (void);
#define GST_MOCAP_POSE_META_INFO (gst_mocap_pose_meta_get_info ())

/**
 * gst_buffer_add_mocap_pose_meta:
 * @buffer: a writable buffer
 *
 * Returns: (transfer none): a new pose meta: state initialising, identity rotations, no node,
 *   everything else zero.
 */
GST_MOCAP_API GstMocapPoseMeta *gst_buffer_add_mocap_pose_meta (GstBuffer * buffer);

/**
 * gst_buffer_get_mocap_pose_meta:
 * @buffer: a buffer
 * @ground_truth: which pose to get: the truth (%TRUE) or the estimate (%FALSE)
 *
 * A buffer may carry both (mocapsrc's truth and treefilter's estimate).
 *
 * Returns: (transfer none) (nullable): the pose meta with that @ground_truth flag
 */
GST_MOCAP_API GstMocapPoseMeta *gst_buffer_get_mocap_pose_meta (GstBuffer * buffer,
    gboolean ground_truth);

/**
 * gst_mocap_pose_meta_has_pose:
 * @meta: a pose meta
 *
 * Whether the meta holds a pose: not when the person is lost, nor when an estimate is still
 * initialising with no candidate yet (its @node_id is %GST_MOCAP_NO_NODE). Read the joints
 * only when it does; otherwise they are zero.
 *
 * Returns: %TRUE when the pose fields hold a pose
 */
GST_MOCAP_API gboolean gst_mocap_pose_meta_has_pose (const GstMocapPoseMeta * meta);

/* ---------------------------------------------------------------------------------------------
 * Gesture meta (gesture)
 * ------------------------------------------------------------------------------------------- */

#define GST_MOCAP_GESTURE_NAME_LEN 32
#define GST_MOCAP_MAX_GESTURES 4

/**
 * GstMocapGesture:
 * @name: the move: "transfigure", "crouch", "sidestep-left", "sidestep-right",
 *   "swing-right-arm" or "raise-lower-arms" (NUL-terminated)
 * @confidence: 0..1
 * @start: when the move began (buffer timestamps, like PTS)
 * @end: when it was recognised
 */
typedef struct {
  gchar name[GST_MOCAP_GESTURE_NAME_LEN];
  gfloat confidence;
  GstClockTime start;
  GstClockTime end;
} GstMocapGesture;

/**
 * GstMocapGestureMeta:
 * @meta: parent
 * @n_recognised: moves recognised at this frame (usually 0 or 1)
 * @recognised: those moves
 * @has_last: whether any move was recognised up to this frame
 * @last: the most recent move recognised up to this frame (for overlays)
 *
 * Not tied to the pixels: kept by every transform.
 */
typedef struct {
  GstMeta meta;

  guint n_recognised;
  GstMocapGesture recognised[GST_MOCAP_MAX_GESTURES];
  gboolean has_last;
  GstMocapGesture last;
} GstMocapGestureMeta;

GST_MOCAP_API GType gst_mocap_gesture_meta_api_get_type (void);
#define GST_MOCAP_GESTURE_META_API_TYPE (gst_mocap_gesture_meta_api_get_type ())
GST_MOCAP_API const GstMetaInfo *gst_mocap_gesture_meta_get_info (void);
#define GST_MOCAP_GESTURE_META_INFO (gst_mocap_gesture_meta_get_info ())

/**
 * gst_buffer_add_mocap_gesture_meta:
 * @buffer: a writable buffer
 *
 * Returns: (transfer none): a new, empty gesture meta
 */
GST_MOCAP_API GstMocapGestureMeta *gst_buffer_add_mocap_gesture_meta (GstBuffer * buffer);

#define gst_buffer_get_mocap_gesture_meta(b) \
  ((GstMocapGestureMeta *) gst_buffer_get_meta ((b), GST_MOCAP_GESTURE_META_API_TYPE))

G_END_DECLS

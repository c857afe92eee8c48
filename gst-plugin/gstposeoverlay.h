/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_POSE_OVERLAY (gst_pose_overlay_get_type ())
G_DECLARE_FINAL_TYPE (GstPoseOverlay, gst_pose_overlay, GST, POSE_OVERLAY, GstVideoFilter)

/**
 * GstPoseOverlayMode:
 * @GST_POSE_OVERLAY_MODE_MESH: the body model, shaded, in the pose
 * @GST_POSE_OVERLAY_MODE_SKELETON: bones between the 2D joints, joints as dots; hidden parts
 *   grey and dashed
 * @GST_POSE_OVERLAY_MODE_SILHOUETTE: the observed silhouette against the model's, in three
 *   colours
 * @GST_POSE_OVERLAY_MODE_ALL: the mesh with the silhouette's disagreements, and the skeleton
 */
typedef enum {
  GST_POSE_OVERLAY_MODE_MESH = 0,
  GST_POSE_OVERLAY_MODE_SKELETON = 1,
  GST_POSE_OVERLAY_MODE_SILHOUETTE = 2,
  GST_POSE_OVERLAY_MODE_ALL = 3,
} GstPoseOverlayMode;

/**
 * GstPoseOverlayPose:
 * @GST_POSE_OVERLAY_POSE_ESTIMATE: the estimate (treefilter's pose meta)
 * @GST_POSE_OVERLAY_POSE_TRUTH: the ground truth (mocapsrc's pose meta)
 */
typedef enum {
  GST_POSE_OVERLAY_POSE_ESTIMATE = 0,
  GST_POSE_OVERLAY_POSE_TRUTH = 1,
} GstPoseOverlayPose;

GST_ELEMENT_REGISTER_DECLARE (poseoverlay);

G_END_DECLS

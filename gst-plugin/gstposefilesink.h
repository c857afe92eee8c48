/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/base/gstbasesink.h>

G_BEGIN_DECLS

#define GST_TYPE_POSE_FILE_SINK (gst_pose_file_sink_get_type ())
G_DECLARE_FINAL_TYPE (GstPoseFileSink, gst_pose_file_sink, GST, POSE_FILE_SINK, GstBaseSink)

/**
 * GstPoseFileSinkFormat:
 * @GST_POSE_FILE_SINK_FORMAT_NDJSON: one JSON object a frame, one a line
 * @GST_POSE_FILE_SINK_FORMAT_BVH: a Biovision Hierarchy motion clip of the 27-joint skeleton
 */
typedef enum {
  GST_POSE_FILE_SINK_FORMAT_NDJSON = 0,
  GST_POSE_FILE_SINK_FORMAT_BVH = 1,
} GstPoseFileSinkFormat;

/**
 * GstPoseFileSinkPose:
 * @GST_POSE_FILE_SINK_POSE_ESTIMATE: the estimate (treefilter's pose meta)
 * @GST_POSE_FILE_SINK_POSE_TRUTH: the ground truth (mocapsrc's pose meta)
 */
typedef enum {
  GST_POSE_FILE_SINK_POSE_ESTIMATE = 0,
  GST_POSE_FILE_SINK_POSE_TRUTH = 1,
} GstPoseFileSinkPose;

/**
 * GstPoseFileSinkUnit:
 * @GST_POSE_FILE_SINK_UNIT_MM: millimetres
 * @GST_POSE_FILE_SINK_UNIT_CM: centimetres
 * @GST_POSE_FILE_SINK_UNIT_M: metres
 */
typedef enum {
  GST_POSE_FILE_SINK_UNIT_MM = 0,
  GST_POSE_FILE_SINK_UNIT_CM = 1,
  GST_POSE_FILE_SINK_UNIT_M = 2,
} GstPoseFileSinkUnit;

GST_ELEMENT_REGISTER_DECLARE (posefilesink);

G_END_DECLS

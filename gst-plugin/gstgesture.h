/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS

#define GST_TYPE_GESTURE (gst_gesture_get_type ())
G_DECLARE_FINAL_TYPE (GstGesture, gst_gesture, GST, GESTURE, GstBaseTransform)

/**
 * GstGesturePose:
 * @GST_GESTURE_POSE_ESTIMATE: the estimate (treefilter's pose meta)
 * @GST_GESTURE_POSE_TRUTH: the ground truth (mocapsrc's pose meta)
 *
 * Which pose meta of a buffer the moves are recognised in.
 */
typedef enum {
  GST_GESTURE_POSE_ESTIMATE = 0,
  GST_GESTURE_POSE_TRUTH = 1,
} GstGesturePose;

GST_ELEMENT_REGISTER_DECLARE (gesture);

G_END_DECLS

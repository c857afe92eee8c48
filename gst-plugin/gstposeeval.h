/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS

#define GST_TYPE_POSE_EVAL (gst_pose_eval_get_type ())
G_DECLARE_FINAL_TYPE (GstPoseEval, gst_pose_eval, GST, POSE_EVAL, GstBaseTransform)

GST_ELEMENT_REGISTER_DECLARE (poseeval);

G_END_DECLS

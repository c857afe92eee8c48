/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_TREE_FILTER (gst_tree_filter_get_type ())
G_DECLARE_FINAL_TYPE (GstTreeFilter, gst_tree_filter, GST, TREE_FILTER, GstVideoFilter)

/**
 * GstTreeFilterDynamics:
 * @GST_TREE_FILTER_DYNAMICS_DM1: the first-order model of eq. 8
 * @GST_TREE_FILTER_DYNAMICS_DM2: eq. 8 with the variance of hidden parts raised (eq. 9)
 */
typedef enum {
  GST_TREE_FILTER_DYNAMICS_DM1 = 0,
  GST_TREE_FILTER_DYNAMICS_DM2 = 1,
} GstTreeFilterDynamics;

GST_ELEMENT_REGISTER_DECLARE (treefilter);

G_END_DECLS

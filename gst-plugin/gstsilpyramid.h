/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_SIL_PYRAMID (gst_sil_pyramid_get_type ())
G_DECLARE_FINAL_TYPE (GstSilPyramid, gst_sil_pyramid, GST, SIL_PYRAMID, GstVideoFilter)

/**
 * GstSilPyramidOutput:
 * @GST_SIL_PYRAMID_OUTPUT_FRAME: the frame unchanged (the pyramid is in the meta)
 * @GST_SIL_PYRAMID_OUTPUT_MASK: a level's mask
 * @GST_SIL_PYRAMID_OUTPUT_SKELETON: a level's mask with its shape skeleton
 * @GST_SIL_PYRAMID_OUTPUT_WEIGHT: a level's weight map, like Figure 3 of the paper
 */
typedef enum {
  GST_SIL_PYRAMID_OUTPUT_FRAME = 0,
  GST_SIL_PYRAMID_OUTPUT_MASK = 1,
  GST_SIL_PYRAMID_OUTPUT_SKELETON = 2,
  GST_SIL_PYRAMID_OUTPUT_WEIGHT = 3,
} GstSilPyramidOutput;

GST_ELEMENT_REGISTER_DECLARE (silpyramid);

G_END_DECLS

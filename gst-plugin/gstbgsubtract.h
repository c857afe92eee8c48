/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_BG_SUBTRACT (gst_bg_subtract_get_type ())
G_DECLARE_FINAL_TYPE (GstBgSubtract, gst_bg_subtract, GST, BG_SUBTRACT, GstVideoFilter)

/**
 * GstBgSubtractOutput:
 * @GST_BG_SUBTRACT_OUTPUT_FRAME: the frame unchanged (the silhouette is in the meta)
 * @GST_BG_SUBTRACT_OUTPUT_MASK: the mask, white on black
 * @GST_BG_SUBTRACT_OUTPUT_TINT: the frame with the foreground tinted
 */
typedef enum {
  GST_BG_SUBTRACT_OUTPUT_FRAME = 0,
  GST_BG_SUBTRACT_OUTPUT_MASK = 1,
  GST_BG_SUBTRACT_OUTPUT_TINT = 2,
} GstBgSubtractOutput;

GST_ELEMENT_REGISTER_DECLARE (bgsubtract);

G_END_DECLS

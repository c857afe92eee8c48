/* gst-mocap — what the elements share: the raw formats they take, painting a picture over a
 * frame of any of them, and OpenCV views of the metas' planes.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include <opencv2/core.hpp>

#include "gst/mocap/mocapmeta.h"

/* The packed RGB formats with and without alpha, and the two common YUV ones. */
#define MOCAP_VIDEO_FORMATS \
  "{ RGB, BGR, RGBx, BGRx, xRGB, xBGR, RGBA, BGRA, ARGB, ABGR, I420, NV12 }"
#define MOCAP_VIDEO_CAPS GST_VIDEO_CAPS_MAKE (MOCAP_VIDEO_FORMATS)

namespace mocap::gst {

/* Blends `bgr` (CV_8UC3 of any size; it is stretched over the whole frame) onto `frame`,
 * by `alpha` (CV_8U, the size of `bgr`, 255 = opaque) or opaquely when `alpha` is empty.
 * Works for every format of MOCAP_VIDEO_FORMATS; alpha channels of the frame are kept. */
void paintFrame (GstVideoFrame * frame, const cv::Mat & bgr, const cv::Mat & alpha = cv::Mat ());

/* The frame scaled to `bgr`'s size (area averaging when shrinking) as BGR, for every format of
 * MOCAP_VIDEO_FORMATS. `bgr` must be CV_8UC3 with even width and height. YUV is taken as
 * BT.601 limited range, as OpenCV converts it. */
void frameToBgr (const GstVideoFrame * frame, cv::Mat & bgr);

/* TRUE when `buffer` holds a whole frame of `info`; otherwise posts an error on `element` that
 * says so and returns FALSE. GstVideoFilter alone would only warn and pass the buffer on, and
 * the next element would then report a missing meta instead of the real problem. */
gboolean checkFrame (GstElement * element, GstBuffer * buffer, const GstVideoInfo * info);

/* `size` bytes for a meta's storage, 64-byte aligned, uninitialised. The block returns to a
 * small process-wide pool when the GBytes is freed, so the next frame reuses it instead of
 * asking the system for (and faulting in) fresh pages. */
GBytes *allocBytes (gsize size);

/* A read-only OpenCV view of a plane (no copy). */
cv::Mat planeMat (const GstMocapPlane & plane);

/* Points `plane` at `mat`'s pixels (which must live in the meta's storage). */
void setPlane (GstMocapPlane & plane, const cv::Mat & mat);

}  // namespace mocap::gst

/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "mocapcommon.h"

#include <vector>

#include <opencv2/imgproc.hpp>

namespace mocap::gst {

namespace {

/* `bgr` in the frame's colour space, channels in component order (R, G, B or Y, U, V). */
cv::Mat toComponentOrder (const GstVideoFrame * frame, const cv::Mat & bgr)
{
  cv::Mat out (bgr.size (), CV_8UC3);
  if (GST_VIDEO_INFO_IS_RGB (&frame->info)) {
    cv::cvtColor (bgr, out, cv::COLOR_BGR2RGB);
    return out;
  }
  gdouble kr = 0.299, kb = 0.114;
  gst_video_color_matrix_get_Kr_Kb (frame->info.colorimetry.matrix, &kr, &kb);
  const gboolean full = frame->info.colorimetry.range == GST_VIDEO_COLOR_RANGE_0_255;
  const double kg = 1.0 - kr - kb;
  const double y_scale = full ? 1.0 : 219.0 / 255.0, y_off = full ? 0.0 : 16.0;
  const double c_scale = full ? 1.0 : 224.0 / 255.0;
  for (int y = 0; y < bgr.rows; y++) {
    const cv::Vec3b *src = bgr.ptr<cv::Vec3b> (y);
    cv::Vec3b *dst = out.ptr<cv::Vec3b> (y);
    for (int x = 0; x < bgr.cols; x++) {
      const double b = src[x][0], g = src[x][1], r = src[x][2];
      const double luma = kr * r + kg * g + kb * b;
      dst[x][0] = cv::saturate_cast<uchar> (y_off + y_scale * luma);
      dst[x][1] = cv::saturate_cast<uchar> (128.0 + c_scale * (b - luma) / (2.0 * (1.0 - kb)));
      dst[x][2] = cv::saturate_cast<uchar> (128.0 + c_scale * (r - luma) / (2.0 * (1.0 - kr)));
    }
  }
  return out;
}

}  // namespace

void
paintFrame (GstVideoFrame * frame, const cv::Mat & bgr, const cv::Mat & alpha)
{
  g_return_if_fail (bgr.type () == CV_8UC3 && !bgr.empty ());
  g_return_if_fail (alpha.empty () || (alpha.type () == CV_8U && alpha.size () == bgr.size ()));
  const cv::Mat src = toComponentOrder (frame, bgr);
  const gint frame_w = GST_VIDEO_FRAME_WIDTH (frame), frame_h = GST_VIDEO_FRAME_HEIGHT (frame);

  std::vector<int> xmap;
  for (guint c = 0; c < 3; c++) {
    guint8 *data = (guint8 *) GST_VIDEO_FRAME_COMP_DATA (frame, c);
    const gint stride = GST_VIDEO_FRAME_COMP_STRIDE (frame, c);
    const gint pstride = GST_VIDEO_FRAME_COMP_PSTRIDE (frame, c);
    const gint comp_w = GST_VIDEO_FRAME_COMP_WIDTH (frame, c);
    const gint comp_h = GST_VIDEO_FRAME_COMP_HEIGHT (frame, c);
    /* component pixel -> the frame pixel at its centre -> a pixel of `bgr` */
    xmap.resize (comp_w);
    for (gint x = 0; x < comp_w; x++) {
      const gint fx = (gint) ((x + 0.5) * frame_w / comp_w);
      xmap[x] = std::min (src.cols - 1, (gint) ((fx + 0.5) * src.cols / frame_w));
    }
    for (gint y = 0; y < comp_h; y++) {
      const gint fy = (gint) ((y + 0.5) * frame_h / comp_h);
      const gint sy = std::min (src.rows - 1, (gint) ((fy + 0.5) * src.rows / frame_h));
      const cv::Vec3b *srow = src.ptr<cv::Vec3b> (sy);
      const guint8 *arow = alpha.empty () ? nullptr : alpha.ptr<guint8> (sy);
      guint8 *row = data + (gsize) y * stride;
      for (gint x = 0; x < comp_w; x++) {
        const gint sx = xmap[x];
        guint8 *p = row + (gsize) x * pstride;
        if (!arow) {
          *p = srow[sx][c];
        } else if (arow[sx]) {
          const guint a = arow[sx];
          *p = (guint8) ((*p * (255u - a) + srow[sx][c] * a + 127u) / 255u);
        }
      }
    }
  }
}

gboolean
checkFrame (GstElement * element, GstBuffer * buffer, const GstVideoInfo * info)
{
  GstVideoFrame frame;
  if (gst_video_frame_map (&frame, info, buffer, GST_MAP_READ)) {
    gst_video_frame_unmap (&frame);
    return TRUE;
  }
  GST_ELEMENT_ERROR (element, STREAM, FORMAT,
      ("Received a frame of %" G_GSIZE_FORMAT " bytes, but %s %dx%d frames need %"
          G_GSIZE_FORMAT " bytes.", gst_buffer_get_size (buffer),
          gst_video_format_to_string (GST_VIDEO_INFO_FORMAT (info)),
          GST_VIDEO_INFO_WIDTH (info), GST_VIDEO_INFO_HEIGHT (info), GST_VIDEO_INFO_SIZE (info)),
      ("The element upstream sends buffers that do not match its caps."));
  return FALSE;
}

cv::Mat
planeMat (const GstMocapPlane & plane)
{
  const int type = plane.format == GST_MOCAP_PLANE_F32 ? CV_32F : CV_8U;
  return cv::Mat ((int) plane.height, (int) plane.width, type,
      const_cast<gpointer> (plane.data), plane.stride);
}

void
setPlane (GstMocapPlane & plane, const cv::Mat & mat)
{
  plane.format = mat.type () == CV_32F ? GST_MOCAP_PLANE_F32 : GST_MOCAP_PLANE_U8;
  plane.width = (guint) mat.cols;
  plane.height = (guint) mat.rows;
  plane.stride = mat.step[0];
  plane.data = mat.data;
}

}  // namespace mocap::gst

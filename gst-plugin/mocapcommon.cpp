/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "mocapcommon.h"

#include <mutex>
#include <unordered_map>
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

namespace {

void
resize_into (const cv::Mat & src, cv::Mat & dst, cv::Size size)
{
  if (src.size () == size)
    src.copyTo (dst);
  else
    cv::resize (src, dst, size, 0, 0, src.cols > size.width ? cv::INTER_AREA : cv::INTER_LINEAR);
}

cv::Mat
plane_mat (const GstVideoFrame * frame, guint plane, int type, int width, int height)
{
  return cv::Mat (height, width, type, GST_VIDEO_FRAME_PLANE_DATA (frame, plane),
      GST_VIDEO_FRAME_PLANE_STRIDE (frame, plane));
}

}  // namespace

void
frameToBgr (const GstVideoFrame * frame, cv::Mat & bgr)
{
  g_return_if_fail (bgr.type () == CV_8UC3 && bgr.cols % 2 == 0 && bgr.rows % 2 == 0);
  const GstVideoFormat format = GST_VIDEO_FRAME_FORMAT (frame);
  const int w = GST_VIDEO_FRAME_WIDTH (frame), h = GST_VIDEO_FRAME_HEIGHT (frame);
  const cv::Size size = bgr.size (), half (size.width / 2, size.height / 2);
  /* scratch planes, reused frame after frame by the streaming thread */
  thread_local cv::Mat scaled, yuv, chroma;

  if (format == GST_VIDEO_FORMAT_I420 || format == GST_VIDEO_FORMAT_NV12) {
    const cv::Mat y = plane_mat (frame, 0, CV_8U, w, h);
    const int cw = GST_VIDEO_FRAME_COMP_WIDTH (frame, 1), ch = GST_VIDEO_FRAME_COMP_HEIGHT (frame, 1);
    yuv.create (size.height * 3 / 2, size.width, CV_8U);
    cv::Mat y_out = yuv (cv::Rect (0, 0, size.width, size.height));
    resize_into (y, y_out, size);
    if (format == GST_VIDEO_FORMAT_I420) {
      /* I420 at the working size: U then V, each a quarter of Y, packed after it */
      cv::Mat u_out (half, CV_8U, yuv.ptr (size.height));
      cv::Mat v_out (half, CV_8U, yuv.ptr (size.height) + half.area ());
      resize_into (plane_mat (frame, 1, CV_8U, cw, ch), u_out, half);
      resize_into (plane_mat (frame, 2, CV_8U, cw, ch), v_out, half);
      cv::cvtColor (yuv, bgr, cv::COLOR_YUV2BGR_I420);
    } else {
      cv::Mat uv_out (half, CV_8UC2, yuv.ptr (size.height));
      resize_into (plane_mat (frame, 1, CV_8UC2, cw, ch), uv_out, half);
      cv::cvtColor (yuv, bgr, cv::COLOR_YUV2BGR_NV12);
    }
    return;
  }

  /* packed RGB: scale with all channels, then pick B, G, R out of them */
  const int channels = GST_VIDEO_FRAME_COMP_PSTRIDE (frame, 0);
  const cv::Mat packed = plane_mat (frame, 0, CV_MAKETYPE (CV_8U, channels), w, h);
  resize_into (packed, scaled, size);
  const guint8 *base = (const guint8 *) GST_VIDEO_FRAME_PLANE_DATA (frame, 0);
  int from_to[6];
  for (int c = 0; c < 3; c++) {
    /* component 0, 1, 2 is R, G, B; BGR wants them at 2, 1, 0 */
    const guint8 *comp = (const guint8 *) GST_VIDEO_FRAME_COMP_DATA (frame, c);
    from_to[2 * c] = (int) (comp - base);
    from_to[2 * c + 1] = 2 - c;
  }
  cv::mixChannels (&scaled, 1, &bgr, 1, from_to, 3);
}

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

namespace {

/* Free blocks by size. A stream has one or two sizes of storage, a few of each in flight. */
constexpr gsize kBlockAlign = 64;
constexpr size_t kMaxFreePerSize = 8;

struct BlockPool {
  std::mutex lock;
  std::unordered_map<gsize, std::vector<gpointer>> free;
};

BlockPool &
block_pool ()
{
  static BlockPool *pool = new BlockPool ();    /* lives as long as the process */
  return *pool;
}

struct BlockHeader {
  gsize size;
  alignas (kBlockAlign) guint8 data[1];
};

void
release_block (gpointer user_data)
{
  BlockHeader *header = (BlockHeader *) user_data;
  BlockPool & pool = block_pool ();
  {
    std::lock_guard<std::mutex> guard (pool.lock);
    std::vector<gpointer> &list = pool.free[header->size];
    if (list.size () < kMaxFreePerSize) {
      list.push_back (header);
      return;
    }
  }
  g_aligned_free (header);
}

}  // namespace

GBytes *
allocBytes (gsize size)
{
  BlockHeader *header = nullptr;
  {
    BlockPool & pool = block_pool ();
    std::lock_guard<std::mutex> guard (pool.lock);
    auto it = pool.free.find (size);
    if (it != pool.free.end () && !it->second.empty ()) {
      header = (BlockHeader *) it->second.back ();
      it->second.pop_back ();
    }
  }
  if (!header) {
    header = (BlockHeader *) g_aligned_alloc (1, offsetof (BlockHeader, data) + size,
        kBlockAlign);
    header->size = size;
  }
  return g_bytes_new_with_free_func (header->data, size, release_block, header);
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

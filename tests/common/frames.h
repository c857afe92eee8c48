/* Synthetic frames for the element tests: a static textured background with a little sensor
 * noise, and optionally a "person" (a filled rectangle of another colour).
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include "gst/mocap/mocapmeta.h"

#include <cstdint>
#include <random>

namespace mocap_test {

struct Box {
  int x = 0, y = 0, w = 0, h = 0;
};

/* A BGR frame of the scene; `seed` changes only the noise. */
inline GstBuffer *
make_bgr_frame (int width, int height, Box person, guint seed)
{
  GstVideoInfo info;
  gst_video_info_set_format (&info, GST_VIDEO_FORMAT_BGR, width, height);
  GstBuffer *buffer = gst_buffer_new_allocate (NULL, GST_VIDEO_INFO_SIZE (&info), NULL);
  GstMapInfo map;
  gst_buffer_map (buffer, &map, GST_MAP_WRITE);
  std::mt19937 noise (seed);
  std::uniform_int_distribution<int> jitter (-2, 2);
  for (int y = 0; y < height; y++) {
    guint8 *row = map.data + (gsize) y * GST_VIDEO_INFO_PLANE_STRIDE (&info, 0);
    for (int x = 0; x < width; x++) {
      /* grass above, a grey road below, a fixed texture on both */
      const int texture = ((x * 7919 + y * 104729) % 17) - 8;
      int b, g, r;
      if (y < height / 2) {
        b = 40; g = 150; r = 70;
      } else {
        b = 128; g = 126; r = 122;
      }
      const bool inside = x >= person.x && x < person.x + person.w && y >= person.y &&
          y < person.y + person.h;
      if (inside) {
        b = 60; g = 20; r = 190;
      }
      row[3 * x + 0] = (guint8) CLAMP (b + texture + jitter (noise), 0, 255);
      row[3 * x + 1] = (guint8) CLAMP (g + texture + jitter (noise), 0, 255);
      row[3 * x + 2] = (guint8) CLAMP (r + texture + jitter (noise), 0, 255);
    }
  }
  gst_buffer_unmap (buffer, &map);
  return buffer;
}

inline gchar *
bgr_caps (int width, int height)
{
  return g_strdup_printf ("video/x-raw,format=BGR,width=%d,height=%d,framerate=30/1", width,
      height);
}

/* Pops every message of `type` now on `bus`; returns how many there were. `last` (if given)
 * gets the last one, the caller unrefs it. */
inline guint
pop_messages (GstBus * bus, GstMessageType type, GstMessage ** last = NULL)
{
  guint n = 0;
  GstMessage *msg;
  if (last)
    *last = NULL;
  while ((msg = gst_bus_pop_filtered (bus, type))) {
    n++;
    if (last) {
      if (*last)
        gst_message_unref (*last);
      *last = msg;
    } else {
      gst_message_unref (msg);
    }
  }
  return n;
}

/* Foreground pixels of a silhouette mask inside / outside a box given in mask pixels. */
inline void
count_mask (const GstMocapSilhouetteMeta * meta, Box box, guint * inside, guint * outside)
{
  *inside = *outside = 0;
  for (guint y = 0; y < meta->mask.height; y++) {
    const guint8 *row = (const guint8 *) gst_mocap_plane_row (&meta->mask, y);
    for (guint x = 0; x < meta->mask.width; x++) {
      if (!row[x])
        continue;
      const bool in = (int) x >= box.x && (int) x < box.x + box.w && (int) y >= box.y &&
          (int) y < box.y + box.h;
      (in ? *inside : *outside) += 1;
    }
  }
}

}  // namespace mocap_test

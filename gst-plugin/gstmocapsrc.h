/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/base/gstpushsrc.h>

G_BEGIN_DECLS

#define GST_TYPE_MOCAP_SRC (gst_mocap_src_get_type ())
G_DECLARE_FINAL_TYPE (GstMocapSrc, gst_mocap_src, GST, MOCAP_SRC, GstPushSrc)

GST_ELEMENT_REGISTER_DECLARE (mocapsrc);

G_END_DECLS

/* gst-mocap — the `mocap` plugin: markerless single-camera motion capture.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "config.h"

#include <gst/gst.h>

#include "gstbgsubtract.h"
#include "gstgesture.h"
#include "gstmocapsrc.h"
#include "gstposeeval.h"
#include "gsttreefilter.h"
#include "gstposefilesink.h"
#include "gstposeoverlay.h"
#include "gstsilpyramid.h"

static gboolean
plugin_init (GstPlugin * plugin)
{
  gboolean ret = FALSE;
  ret |= GST_ELEMENT_REGISTER (bgsubtract, plugin);
  ret |= GST_ELEMENT_REGISTER (silpyramid, plugin);
  ret |= GST_ELEMENT_REGISTER (mocapsrc, plugin);
  ret |= GST_ELEMENT_REGISTER (treefilter, plugin);
  ret |= GST_ELEMENT_REGISTER (poseeval, plugin);
  ret |= GST_ELEMENT_REGISTER (posefilesink, plugin);
  ret |= GST_ELEMENT_REGISTER (gesture, plugin);
  ret |= GST_ELEMENT_REGISTER (poseoverlay, plugin);
  return ret;
}

GST_PLUGIN_DEFINE (GST_VERSION_MAJOR, GST_VERSION_MINOR, mocap,
    "Markerless single-camera 3D human motion capture (tree-based filtering over silhouettes)",
    plugin_init, VERSION, GST_LICENSE, GST_PACKAGE_NAME, GST_PACKAGE_ORIGIN)

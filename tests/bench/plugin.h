/* The benchmarks run the plugin of the build tree they belong to, with no environment to set
 * up: the build directory goes in front of GST_PLUGIN_PATH before gst_init(), and a missing
 * element stops the program with a message instead of a crash.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace mocap_bench {

/* Call before gst_init(). */
inline void
use_build_tree_plugin ()
{
  const gchar *old = g_getenv ("GST_PLUGIN_PATH");
  const std::string path = old && *old ? std::string (MOCAP_BUILD_PLUGIN_DIR) + ":" + old :
      std::string (MOCAP_BUILD_PLUGIN_DIR);
  g_setenv ("GST_PLUGIN_PATH", path.c_str (), TRUE);
}

/* Call after gst_init(): exits with a message when one of the NULL-terminated elements is
 * missing. */
inline void
require_elements (const char *first, ...)
{
  va_list args;
  va_start (args, first);
  for (const char *name = first; name; name = va_arg (args, const char *)) {
    GstElementFactory *f = gst_element_factory_find (name);
    if (!f) {
      std::fprintf (stderr, "the element %s is not found: build gst-mocap (./scripts/build.sh) "
          "or install the package that has it (./scripts/install-deps.sh)\n", name);
      std::exit (1);
    }
    gst_object_unref (f);
  }
  va_end (args);
}

}  // namespace mocap_bench

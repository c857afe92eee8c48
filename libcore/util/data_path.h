// Where the project's data (the contents of models/: body models, motions, scenes, trees) is.
#pragma once

#include <string>

namespace mocap {

/// The data directory: $MOCAP_DATA_DIR when set; else the source tree's models/ when it is
/// there (running from a build tree); else the installed data directory
/// (<prefix>/share/gst-mocap).
std::string dataDirectory();

/// A path inside dataDirectory(), e.g. dataPath("motions/cmu/13_29.bvh").
std::string dataPath(const std::string& relative);

}  // namespace mocap

# The in-tree build links the same library the pkg-config file names (gstreamer-mocap-1.0);
# tests/export/install.sh builds this source against the installed header and .pc instead.
example_print_poses = executable('mocap-print-poses', 'print-poses.cpp',
  dependencies : [gst_dep, mocapmeta_dep,
    dependency('gstreamer-app-' + gst_api_version, version : gst_req)],
  install : false)

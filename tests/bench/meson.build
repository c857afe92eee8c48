# Benchmarks: programs that print numbers; built with the project, run by hand (see
# docs/benchmarks.md), never by the test suite.
bench_foundation = executable('bench-foundation', 'bench-foundation.cpp',
  dependencies : [gst_dep, gstapp_dep, opencv_dep],
  cpp_args : ['-DMOCAP_SOURCE_DATA_DIR="@0@"'.format(meson.project_source_root() / 'models'),
              '-DMOCAP_BUILD_PLUGIN_DIR="@0@"'.format(meson.project_build_root() / 'gst-plugin')],
  install : false)

bench_tracking = executable('bench-tracking', 'bench-tracking.cpp',
  dependencies : [gst_dep, gstapp_dep],
  cpp_args : ['-DMOCAP_SOURCE_DATA_DIR="@0@"'.format(meson.project_source_root() / 'models'),
              '-DMOCAP_BUILD_PLUGIN_DIR="@0@"'.format(meson.project_build_root() / 'gst-plugin'),
              '-DMOCAP_TREE_PROGRAM="@0@"'.format(mocap_tree_exe.full_path())],
  install : false)

# The moves recognised in the tracker's estimates and in the truth, scored as gesture_eval does.
bench_gesture = executable('bench-gesture', 'bench-gesture.cpp',
  include_directories : include_directories('../../gst-plugin'),  # posesample.h
  dependencies : [gst_dep, mocapmeta_dep, libcore_dep],
  cpp_args : ['-DMOCAP_BUILD_PLUGIN_DIR="@0@"'.format(meson.project_build_root() / 'gst-plugin')],
  install : false)

# Draws docs/images/bench-*.png from the benchmarks' CSV files (docs/data/*.csv).
plot_benchmarks = executable('plot-benchmarks', 'plot-benchmarks.cpp',
  dependencies : [dependency('glib-2.0'), opencv_imgcodecs_dep],
  cpp_args : ['-DMOCAP_SOURCE_DIR="@0@"'.format(meson.project_source_root())],
  install : false)

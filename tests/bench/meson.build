# Benchmarks: programs that print numbers; built with the project, run by hand (see
# docs/benchmarks.md), never by the test suite.
gstapp_dep = dependency('gstreamer-app-' + gst_api_version, version : gst_req)

bench_foundation = executable('bench-foundation', 'bench-foundation.cpp',
  dependencies : [gst_dep, gstapp_dep, opencv_dep],
  cpp_args : ['-DMOCAP_SOURCE_DATA_DIR="@0@"'.format(meson.project_source_root() / 'models')],
  install : false)

project('gst-mocap', 'cpp',
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0.0',
  default_options : [
    'cpp_std=c++17',
    'warning_level=2',
    'buildtype=release',
    'b_ndebug=if-release',
  ])

gst_api_version = '1.0'
gst_req = '>= 1.22.0'

cxx = meson.get_compiler('cpp')
add_project_arguments(
  cxx.get_supported_arguments(['-Wno-unused-parameter', '-Wno-missing-field-initializers']),
  language : 'cpp')

gst_dep = dependency('gstreamer-' + gst_api_version, version : gst_req)
gstbase_dep = dependency('gstreamer-base-' + gst_api_version, version : gst_req)
gstvideo_dep = dependency('gstreamer-video-' + gst_api_version, version : gst_req)
opencv_dep = dependency('opencv4', modules : ['opencv_core', 'opencv_imgproc'])
threads_dep = dependency('threads')
glm_dep = dependency('glm')
osmesa_dep = dependency('osmesa')
json_dep = dependency('nlohmann_json')

# Where the elements find their data (models, trees, the bundled video) once installed;
# from the build tree they look in the source tree (see libcore/paths).
mocap_datadir = get_option('prefix') / get_option('datadir') / 'gst-mocap'
plugins_install_dir = get_option('libdir') / 'gstreamer-' + gst_api_version

subdir('libcore')
subdir('gst-plugin')
subdir('examples')
subdir('tests')

# The data directory: body models, motions, scenes (and trees, once built into models/), where
# libcore/util/data_path.cc looks when installed.
install_subdir('models', install_dir : mocap_datadir, strip_directory : true)

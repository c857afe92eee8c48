# libgstmocapmeta-1.0: the metas, their enums and the skeleton table, for the elements and for
# applications (pkg-config gstreamer-mocap-1.0). No algorithms, no OpenCV.

# The skeleton table is libcore's; the public header includes it under this name.
fs = import('fs')
skeleton_header = fs.copyfile(
  meson.project_source_root() / 'libcore' / 'body' / 'skeleton_table.h',
  'mocap-skeleton.h',
  install : true,
  install_dir : get_option('includedir') / 'gstreamer-' + gst_api_version / 'gst' / 'mocap')

mocapmeta_headers = files('gst/mocap/mocapmeta.h')

mocapmeta_lib = library('gstmocapmeta-' + gst_api_version,
  'mocapmeta.cpp',
  include_directories : include_directories('.', 'gst/mocap'),
  dependencies : [gst_dep, gstvideo_dep],
  cpp_args : ['-DGST_MOCAP_API=extern __attribute__((visibility("default")))'],
  gnu_symbol_visibility : 'hidden',
  version : meson.project_version(),
  soversion : '0',
  install : true)

install_headers(mocapmeta_headers,
  subdir : 'gstreamer-' + gst_api_version / 'gst' / 'mocap')

mocapmeta_dep = declare_dependency(link_with : mocapmeta_lib,
  include_directories : include_directories('.', 'gst/mocap'),
  sources : skeleton_header,
  dependencies : [gst_dep, gstvideo_dep])

pkg = import('pkgconfig')
pkg.generate(mocapmeta_lib,
  name : 'gstreamer-mocap-' + gst_api_version,
  filebase : 'gstreamer-mocap-' + gst_api_version,
  description : 'gst-mocap metadata: silhouettes, silhouette pyramids and 3D poses',
  subdirs : 'gstreamer-' + gst_api_version,
  requires : ['gstreamer-' + gst_api_version, 'gstreamer-video-' + gst_api_version])

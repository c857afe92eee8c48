subdir('meta')

plugin_conf = configuration_data()
plugin_conf.set_quoted('PACKAGE', meson.project_name())
plugin_conf.set_quoted('VERSION', meson.project_version())
plugin_conf.set_quoted('GST_LICENSE', 'LGPL')
plugin_conf.set_quoted('GST_PACKAGE_NAME', 'gst-mocap')
plugin_conf.set_quoted('GST_PACKAGE_ORIGIN', 'https://github.com/gst-mocap/gst-mocap')
plugin_conf.set_quoted('MOCAP_DATADIR', mocap_datadir)
plugin_conf.set_quoted('MOCAP_SOURCE_DIR', meson.project_source_root())
configure_file(output : 'config.h', configuration : plugin_conf)

plugin_sources = files(
  'plugin.cpp',
  'mocapcommon.cpp',
  'gstbgsubtract.cpp',
  'gstsilpyramid.cpp',
  'gstmocapsrc.cpp',
  'gsttreefilter.cpp',
  'gstposeeval.cpp',
  'gstposefilesink.cpp',
  'gstgesture.cpp',
  'gstposeoverlay.cpp',
)

opencv_imgcodecs_dep = dependency('opencv4')

gstmocap = library('gstmocap', plugin_sources,
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep, mocapmeta_dep, libcore_dep],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : plugins_install_dir)

# Tests and tools run against the plugin in the build tree.
plugin_build_dir = meson.current_build_dir()

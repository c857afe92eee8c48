# The element, metadata and pipeline tests (gst-check on Check). libcore's unit tests are
# defined beside their code in libcore/.

gstcheck_dep = dependency('gstreamer-check-' + gst_api_version, version : gst_req,
  required : get_option('tests'))
if not gstcheck_dep.found()
  subdir_done()
endif

gstapp_dep = dependency('gstreamer-app-' + gst_api_version, version : gst_req)

test_env = environment()
test_env.set('GST_PLUGIN_PATH_1_0', plugin_build_dir)
test_env.set('MOCAP_DATA_DIR', meson.project_source_root() / 'models')
test_env.set('CK_DEFAULT_TIMEOUT', '120')
test_env.set('GST_DEBUG', '*:1')

# [name, sources, extra dependencies]
gst_tests = [
  ['bgsubtract', 'elements/bgsubtract.cpp', []],
  ['silpyramid', 'elements/silpyramid.cpp', []],
  ['mocapsrc', 'elements/mocapsrc.cpp', [gstapp_dep, gstbase_dep]],
  ['gesture', 'elements/gesture.cpp', [gstapp_dep]],
  ['poseoverlay', 'elements/poseoverlay.cpp', [gstapp_dep, opencv_dep]],
  ['mocapmeta', 'meta/mocapmeta.cpp', []],
  ['pipelines-foundation', 'pipelines/foundation.cpp', []],
  ['treefilter', 'elements/treefilter.cpp', [gstapp_dep]],
]

# A small tree for the tracking tests: 4,000 poses of 13_29 (a few seconds to build).
test_tree = custom_target('test-tree',
  output : 'test-13_29.mtree',
  command : [mocap_tree_exe, 'build', '--motion', '13_29', '--poses', '4000', '--output', '@OUTPUT@'],
  env : {'MOCAP_DATA_DIR' : meson.project_source_root() / 'models'},
  build_by_default : false)
test_env.set('MOCAP_TEST_TREE', test_tree.full_path())
# The same for the child boy130: treefilter body=auto chooses between the two.
test_tree_boy130 = custom_target('test-tree-boy130',
  output : 'test-13_29-boy130.mtree',
  command : [mocap_tree_exe, 'build', '--body', 'boy130', '--motion', '13_29', '--poses', '4000',
    '--output', '@OUTPUT@'],
  env : {'MOCAP_DATA_DIR' : meson.project_source_root() / 'models'},
  build_by_default : false)
test_env.set('MOCAP_TEST_TREE_BOY130', test_tree_boy130.full_path())

foreach t : gst_tests
  exe = executable('test-' + t[0], t[1],
    include_directories : include_directories('.'),
    dependencies : [gst_dep, gstvideo_dep, gstcheck_dep, mocapmeta_dep] + t[2],
    install : false)
  env = test_env
  env.set('GST_REGISTRY', meson.current_build_dir() / 'registry-' + t[0] + '.bin')
  test(t[0], exe, env : env, suite : 'gst', timeout : 600,
    depends : [gstmocap, test_tree, test_tree_boy130])
endforeach

subdir('bench')
subdir('export')

# Export and embedding (issue 7): posefilesink, an independent BVH reader (three.js), the
# applications' example, and an install into a temporary directory.

sh = find_program('sh')
gst_launch = find_program('gst-launch-1.0')

export_env = test_env
export_env.set('GST_LAUNCH', gst_launch.full_path())

# posefilesink with gst-check: NDJSON against the metas, BVH through our reader, interruption,
# a full disk, states, bad input.
posefilesink_test = executable('test-posefilesink', 'posefilesink.cpp',
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep, gstcheck_dep, gstapp_dep, mocapmeta_dep,
    libcore_dep, json_dep],
  install : false)
env = export_env
env.set('GST_REGISTRY', meson.current_build_dir() / 'registry-posefilesink.bin')
test('posefilesink', posefilesink_test, env : env, suite : ['gst', 'export'], timeout : 300,
  depends : gstmocap)

# three.js's BVHLoader under Node.js reads posefilesink's BVH (a whole one and one whose
# pipeline was killed) and poses the skeleton where the NDJSON of the same run says the joints
# are. The test installs three (pinned by threejs/package-lock.json) into the build directory.
env = export_env
env.set('GST_REGISTRY', meson.current_build_dir() / 'registry-threejs.bin')
env.set('NPM_PREFIX', meson.current_build_dir() / 'threejs')
test('posefilesink-threejs', sh,
  args : [files('threejs.sh'), meson.current_source_dir() / 'threejs'],
  env : env, suite : 'export', timeout : 300, depends : gstmocap)

# The C++ example reads the pose meta through the public header.
env = export_env
env.set('GST_REGISTRY', meson.current_build_dir() / 'registry-example.bin')
test('example-cpp', sh,
  args : [files('example.sh'), example_print_poses,
    meson.project_source_root() / 'models' / 'motions' / 'cmu' / '13_32.bvh'],
  env : env, suite : 'export', timeout : 120, depends : gstmocap)

# The Python example reads the pose and gesture bus messages with PyGObject.
env = export_env
env.set('GST_REGISTRY', meson.current_build_dir() / 'registry-example-python.bin')
test('example-python', sh,
  args : [files('example-python.sh'),
    meson.project_source_root() / 'examples' / 'python' / 'print-poses.py',
    meson.project_source_root() / 'models' / 'motions' / 'moves' / 'swing-right-arm.bvh',
    test_tree.full_path()],
  env : env, suite : 'export', timeout : 120, depends : [gstmocap, test_tree])

# The game (examples/game) plays the move clips from the ground truth and writes its video.
env = export_env
env.set('GST_REGISTRY', meson.current_build_dir() / 'registry-game.bin')
test('example-game', sh,
  args : [files('game.sh'), example_game, test_tree],
  env : env, suite : 'export', timeout : 120, depends : [gstmocap, test_tree])

# meson install into a temporary directory: the plugin, the metadata library, its headers and
# .pc, the data; then the installed pieces used the way a user would.
env = export_env
env.set('MESON', find_program('meson').full_path())
env.set('MESON_BUILD_ROOT', meson.project_build_root())
env.set('MESON_SOURCE_ROOT', meson.project_source_root())
env.set('MOCAP_PREFIX', get_option('prefix'))
env.set('MOCAP_LIBDIR', get_option('prefix') / get_option('libdir'))
env.set('MOCAP_PLUGINDIR', get_option('prefix') / plugins_install_dir)
env.set('MOCAP_INSTALLED_DATADIR', mocap_datadir)
env.set('MOCAP_INCLUDEDIR', get_option('prefix') / get_option('includedir'))
test('install', sh,
  args : [files('install.sh'), meson.project_source_root() / 'examples' / 'cpp' / 'print-poses.cpp'],
  env : env, suite : 'export', timeout : 300,
  depends : [gstmocap, mocapmeta_lib, test_tree])

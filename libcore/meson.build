# libcore: the algorithms, with no GLib or GStreamer. One folder a module, each with its own
# meson.build that adds its sources to libcore_sources and its Check tests (<name>_test.cc,
# beside the code they test) to libcore_tests.

libcore_inc = include_directories('.')
libcore_sources = []
libcore_tests = []
libcore_benchmarks = []  # programs that print numbers, built after the library
libcore_deps = [opencv_dep, glm_dep, threads_dep]
libcore_args = [
  # lets the compiler if-convert and vectorise the per-pixel loops; nothing here uses FP traps
  '-fno-trapping-math',
  # util/lanes.h passes SIMD vectors by value to always-inlined helpers; GCC's note that such
  # calls' ABI depends on AVX concerns calls between files, which never pass them
  '-Wno-psabi',
  '-DMOCAP_SOURCE_DATA_DIR="@0@"'.format(meson.project_source_root() / 'models'),
  '-DMOCAP_INSTALLED_DATA_DIR="@0@"'.format(mocap_datadir),
]

subdir('util')
subdir('body')
subdir('mocap')
subdir('background')
subdir('silhouette')
subdir('render')
subdir('synth')
subdir('gesture')
subdir('overlay')
subdir('tree')
subdir('filter')

libcore = static_library('mocapcore', libcore_sources,
  include_directories : libcore_inc,
  dependencies : libcore_deps,
  cpp_args : libcore_args,
  pic : true,
  install : false)

libcore_dep = declare_dependency(link_with : libcore,
  include_directories : libcore_inc,
  dependencies : libcore_deps)

# mocap-tree: builds and describes tree files (libcore/tree/).
mocap_tree_exe = executable('mocap-tree', mocap_tree_sources, dependencies : libcore_dep, cpp_args : libcore_args,
  install : true)

foreach b : libcore_benchmarks
  executable(b.split('/')[-1].replace('.cc', ''), b, dependencies : libcore_dep,
    cpp_args : libcore_args, install : false)
endforeach

# The unit tests, run by `meson test` (suite "libcore").
check_dep = dependency('check', required : get_option('tests'))
if check_dep.found()
  foreach t : libcore_tests
    name = t.split('/')[-1].replace('.cc', '')
    exe = executable(name, t,
      include_directories : libcore_inc,
      dependencies : [libcore_dep, check_dep],
      cpp_args : libcore_args,
      install : false)
    # CK_FORK=no: rendering tests share one OSMesa state, which does not survive a fork
    test(name, exe, suite : 'libcore', env : ['CK_DEFAULT_TIMEOUT=120', 'CK_FORK=no'], timeout : 300)
  endforeach
endif

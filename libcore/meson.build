# libcore: the algorithms, with no GLib or GStreamer. One folder a module; each module's tests
# (Check) sit beside its sources as <name>_test.cc.

libcore_inc = include_directories('.')

libcore_sources = files(
  'body/skeleton.cc',
  'background/background_model.cc',
  'background/silhouette_mask.cc',
  'silhouette/pyramid.cc',
)

libcore_deps = [opencv_dep, threads_dep]

libcore = static_library('mocapcore', libcore_sources,
  include_directories : libcore_inc,
  dependencies : libcore_deps,
  pic : true,
  install : false)

libcore_dep = declare_dependency(link_with : libcore,
  include_directories : libcore_inc,
  dependencies : libcore_deps)

# The libcore unit tests, run by `meson test` (suite "libcore").
check_dep = dependency('check', required : get_option('tests'))
libcore_tests = [
  'body/skeleton_test.cc',
  'background/background_model_test.cc',
  'background/silhouette_mask_test.cc',
  'silhouette/pyramid_test.cc',
]
if check_dep.found()
  foreach t : libcore_tests
    name = t.split('/')[-1].replace('.cc', '')
    exe = executable(name, t,
      include_directories : libcore_inc,
      dependencies : [libcore_dep, check_dep],
      install : false)
    test(name, exe, suite : 'libcore', env : ['CK_DEFAULT_TIMEOUT=120'], timeout : 300)
  endforeach
endif

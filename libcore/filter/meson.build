libcore_sources += files('dynamics.cc', 'evaluation.cc', 'limb_fit.cc', 'observation.cc', 'occlusion.cc',
  'tree_filter.cc')
libcore_tests += ['filter/observation_test.cc', 'filter/limb_fit_test.cc', 'filter/dynamics_test.cc', 'filter/tree_filter_test.cc']
libcore_benchmarks += ['filter/tree_filter_bench.cc', 'filter/limb_fit_bench.cc']

libcore_sources += files('distance.cc', 'pyramid.cc')
libcore_tests += ['silhouette/distance_test.cc', 'silhouette/pyramid_test.cc']
libcore_benchmarks += ['silhouette/distance_bench.cc']

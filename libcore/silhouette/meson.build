libcore_sources += files('pyramid.cc')
libcore_tests += ['silhouette/pyramid_test.cc']

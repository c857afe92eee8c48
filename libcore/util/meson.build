libcore_sources += files('data_path.cc')
libcore_tests += ['util/lanes_test.cc']

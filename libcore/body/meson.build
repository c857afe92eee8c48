libcore_sources += files('skeleton.cc', 'pose.cc')
libcore_tests += ['body/skeleton_test.cc', 'body/pose_test.cc']

libcore_sources += files('skeleton.cc', 'pose.cc',
  'makehuman_io.cc', 'body_shape.cc', 'body_model.cc')
libcore_tests += ['body/skeleton_test.cc', 'body/pose_test.cc',
  'body/makehuman_io_test.cc', 'body/body_shape_test.cc', 'body/body_model_test.cc']
libcore_deps += [json_dep]
# Load and skinning times, measured heights and masses of the 30 bodies.
libcore_benchmarks += ['body/body_model_bench.cc']

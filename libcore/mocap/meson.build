libcore_sources += files('bvh.cc', 'joint_map.cc', 'retarget.cc', 'motion.cc')
libcore_tests += [
  'mocap/bvh_test.cc',
  'mocap/joint_map_test.cc',
  'mocap/retarget_test.cc',
  'mocap/motion_test.cc',
]
libcore_sources += files('bvh_writer.cc')
libcore_tests += ['mocap/bvh_writer_test.cc']
libcore_benchmarks += ['mocap/bvh_bench.cc']

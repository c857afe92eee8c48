# The shape hierarchy (DESIGN.md §1.3; docs/tree.md): the pose database, silhouettes at every
# level, clustering, the tree file and its loader. The mocap-tree CLI is built in
# libcore/meson.build, after the library (mocap_tree_sources).
libcore_sources += files('span_code.cc', 'bit_silhouette.cc', 'pose_database.cc', 'clustering.cc',
  'tree.cc', 'tree_builder.cc')
libcore_tests += ['tree/span_code_test.cc', 'tree/pose_database_test.cc', 'tree/tree_builder_test.cc',
  'tree/tree_test.cc']
# Build time, sizes, memory and span costs: build-dir/libcore/tree_bench (docs/tree.md).
libcore_benchmarks += ['tree/tree_bench.cc']
mocap_tree_sources = files('mocap_tree_main.cc')

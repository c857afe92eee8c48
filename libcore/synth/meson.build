libcore_sources += files('scene.cc')
libcore_tests += ['synth/scene_test.cc']
# docs/images/bodies.png: `build/libcore/body_gallery docs/images/bodies.png`
libcore_benchmarks += ['synth/body_gallery.cc']

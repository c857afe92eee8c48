libcore_sources += files('scene.cc')
libcore_tests += ['synth/scene_test.cc']

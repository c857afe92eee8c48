# The camera model and the OSMesa offscreen renderer (silhouettes, part-ID images, shaded
# pictures). OSMesa needs no display or GPU, so the tests run on a headless CI machine as they
# are (package libosmesa6; Mesa picks llvmpipe unless GALLIUM_DRIVER says otherwise).
libcore_sources += files('camera.cc', 'renderer.cc')
libcore_deps += [osmesa_dep]
libcore_tests += ['render/camera_test.cc', 'render/renderer_test.cc']
# A program that prints rendering rates, not a test: build-dir/libcore/render_bench.
libcore_benchmarks += ['render/render_bench.cc']

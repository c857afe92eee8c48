libcore_sources += files('features.cc', 'recogniser.cc', 'move_clips.cc', 'evaluation.cc')
libcore_tests += [
  'gesture/features_test.cc',
  'gesture/recogniser_test.cc',
  'gesture/move_clips_test.cc',
]
# models/motions/moves/*.bvh: `build/libcore/make_move_clips` (writes into the source tree).
# The precision and recall of docs/elements/gesture.md: `build/libcore/gesture_eval`.
libcore_benchmarks += ['gesture/make_move_clips.cc', 'gesture/gesture_eval.cc']

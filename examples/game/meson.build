# The game (docs/game.md). Its rules are plain C++ with no GStreamer (game.cc, tested by
# game_test); the stage is drawn with OpenCV; the application reads the metas through the public
# metadata library only, like examples/cpp. tests/export/game.sh plays it end to end.
game_rules_lib = static_library('mocapgame', 'game.cc', install : false)
game_rules_dep = declare_dependency(link_with : game_rules_lib,
  include_directories : include_directories('.'))

example_game = executable('mocap-game', 'mocap-game.cpp', 'stage.cc',
  dependencies : [gst_dep, gstvideo_dep, mocapmeta_dep, opencv_dep, game_rules_dep],
  install : false)

if check_dep.found()
  # check_main.h is libcore's; nothing else of libcore is used.
  game_test = executable('game_test', 'game_test.cc',
    include_directories : libcore_inc,
    dependencies : [game_rules_dep, check_dep],
    install : false)
  test('game_test', game_test, suite : 'examples', env : ['CK_DEFAULT_TIMEOUT=30'], timeout : 60)
endif

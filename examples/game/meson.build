# The game (docs/game.md). Its rules are plain C++ with no GStreamer (game.cc, tested by
# game_test).
game_rules_lib = static_library('mocapgame', 'game.cc', install : false)
game_rules_dep = declare_dependency(link_with : game_rules_lib,
  include_directories : include_directories('.'))

if check_dep.found()
  # check_main.h is libcore's; nothing else of libcore is used.
  game_test = executable('game_test', 'game_test.cc',
    include_directories : libcore_inc,
    dependencies : [game_rules_dep, check_dep],
    install : false)
  test('game_test', game_test, suite : 'examples', env : ['CK_DEFAULT_TIMEOUT=30'], timeout : 60)
endif

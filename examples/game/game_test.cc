#include "game.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "check_main.h"  // last: Check's macros clash with the standard headers

using namespace mocap_game;

namespace {

// Short numbers so that the times below read easily: attacks telegraphed at 1, 3, 5, ... s and
// striking 1 s later (at 2, 4, 6, ...); shurikens at the even attacks (2, 6, 10 s), bolts at the
// odd ones (4, 8 s).
Rules testRules() {
  Rules r;
  r.first_wind_up = 1.0;
  r.attack_interval = 2.0;
  r.wind_up = 1.0;
  r.strike_damage = 25;
  return r;
}

int count(const std::vector<Event>& events, Event::Kind kind) {
  int n = 0;
  for (const Event& e : events) n += e.kind == kind;
  return n;
}

const Event* find(const std::vector<Event>& events, Event::Kind kind) {
  for (const Event& e : events)
    if (e.kind == kind) return &e;
  return nullptr;
}

void append(std::vector<Event>& all, const std::vector<Event>& more) {
  all.insert(all.end(), more.begin(), more.end());
}

}  // namespace

START_TEST(test_moves_map_to_the_papers_actions) {
  ck_assert(actionForMove("transfigure") == Action::kTransform);
  ck_assert(actionForMove("crouch") == Action::kDuck);
  ck_assert(actionForMove("sidestep-left") == Action::kDodgeLeft);
  ck_assert(actionForMove("sidestep-right") == Action::kDodgeRight);
  ck_assert(actionForMove("swing-right-arm") == Action::kSlash);
  ck_assert(actionForMove("raise-lower-arms") == Action::kThunder);
  ck_assert(!actionForMove("wave"));
  ck_assert(!actionForMove(""));
  ck_assert(!actionForMove("Crouch"));  // the gesture element's names are lower case
}
END_TEST

START_TEST(test_an_attack_lands) {
  Game game(testRules());
  const std::vector<Event> events = game.move(0.5, "swing-right-arm");
  ck_assert_int_eq(events.size(), 2);
  ck_assert(events[0].kind == Event::Kind::kAction);
  ck_assert(events[0].action == Action::kSlash);
  ck_assert_str_eq(events[0].move.c_str(), "swing-right-arm");
  ck_assert(events[1].kind == Event::Kind::kHit);
  ck_assert_int_eq(events[1].damage, 10);
  ck_assert_int_eq(events[1].opponent_health, 90);
  ck_assert_int_eq(game.state().opponent_health, 90);
  ck_assert_int_eq(game.state().player_health, 100);
  ck_assert_int_eq(game.score(), 10);

  const std::vector<Event> thunder = game.move(0.7, "raise-lower-arms");
  ck_assert_int_eq(find(thunder, Event::Kind::kHit)->damage, 15);
  ck_assert_int_eq(game.state().opponent_health, 75);
}
END_TEST

START_TEST(test_the_ninja_hits_harder) {
  Game game(testRules());
  std::vector<Event> events = game.move(0.2, "transfigure");
  ck_assert_int_eq(events.size(), 1);
  ck_assert(events[0].action == Action::kTransform);
  ck_assert(game.state().ninja);
  events = game.move(0.4, "swing-right-arm");
  ck_assert_int_eq(find(events, Event::Kind::kHit)->damage, 20);
  // Once a ninja, always: a second transfigure does nothing.
  events = game.move(0.6, "transfigure");
  ck_assert_int_eq(events.size(), 1);
  ck_assert(events[0].kind == Event::Kind::kNoEffect);
  ck_assert(game.state().last_action == Action::kSlash);
}
END_TEST

START_TEST(test_the_opponent_attacks_on_its_timer) {
  Game game(testRules());
  ck_assert_int_eq(game.advance(0.99).size(), 0);
  std::vector<Event> events = game.advance(1.0);
  ck_assert_int_eq(events.size(), 1);
  ck_assert(events[0].kind == Event::Kind::kWindUp);
  ck_assert(events[0].attack == Attack::kShuriken);
  ck_assert(game.state().pending.has_value());
  ck_assert_int_eq(game.advance(1.99).size(), 0);
  // Not dodged: it strikes at 2 s.
  events = game.advance(2.0);
  ck_assert_int_eq(events.size(), 1);
  ck_assert(events[0].kind == Event::Kind::kStruck);
  ck_assert_double_eq(events[0].time, 2.0);
  ck_assert_int_eq(events[0].damage, 25);
  ck_assert_int_eq(game.state().player_health, 75);
  ck_assert(!game.state().pending);
  // A jump in time carries out everything due in order: a bolt wound up at 3, struck at 4, the
  // next shuriken wound up at 5, each event at its own time.
  events = game.advance(5.5);
  ck_assert_int_eq(events.size(), 3);
  ck_assert(events[0].kind == Event::Kind::kWindUp && events[0].attack == Attack::kBolt);
  ck_assert_double_eq(events[0].time, 3.0);
  ck_assert(events[1].kind == Event::Kind::kStruck && events[1].attack == Attack::kBolt);
  ck_assert_double_eq(events[1].time, 4.0);
  ck_assert(events[2].kind == Event::Kind::kWindUp && events[2].attack == Attack::kShuriken);
  ck_assert_double_eq(events[2].time, 5.0);
  ck_assert_int_eq(game.state().player_health, 50);
  ck_assert_int_eq(game.state().attacks, 2);
}
END_TEST

START_TEST(test_a_duck_avoids_the_shuriken) {
  Game game(testRules());
  game.advance(1.2);  // the shuriken is telegraphed
  std::vector<Event> events = game.move(1.6, "crouch");
  ck_assert_int_eq(events.size(), 1);
  ck_assert(events[0].action == Action::kDuck);
  events = game.advance(2.5);
  const Event* dodged = find(events, Event::Kind::kDodged);
  ck_assert_ptr_nonnull(dodged);
  ck_assert(dodged->attack == Attack::kShuriken);
  ck_assert(dodged->action == Action::kDuck);
  ck_assert_int_eq(count(events, Event::Kind::kStruck), 0);
  ck_assert_int_eq(game.state().player_health, 100);
  ck_assert_int_eq(game.state().dodged, 1);
  ck_assert_int_eq(game.score(), 10);
}
END_TEST

START_TEST(test_a_sidestep_avoids_the_bolt) {
  for (const char* step : {"sidestep-left", "sidestep-right"}) {
    Game game(testRules());
    game.observeBody(0.5, 0.5);
    game.advance(3.1);  // the first shuriken has struck; the bolt is aimed at 0.5
    ck_assert_int_eq(game.state().player_health, 75);
    ck_assert(game.state().pending->attack == Attack::kBolt);
    ck_assert_double_eq(game.state().pending->aim_x, 0.5);
    game.move(3.5, step);
    const std::vector<Event> events = game.advance(4.0);
    ck_assert_int_eq(count(events, Event::Kind::kDodged), 1);
    ck_assert_int_eq(count(events, Event::Kind::kStruck), 0);
    ck_assert_int_eq(game.state().player_health, 75);
  }
}
END_TEST

START_TEST(test_the_wrong_dodge_does_not_help) {
  Game game(testRules());
  game.advance(1.5);
  game.move(1.6, "sidestep-left");  // against a shuriken
  ck_assert_int_eq(count(game.advance(2.0), Event::Kind::kStruck), 1);
  game.advance(3.5);
  game.move(3.6, "crouch");  // against a bolt, standing where it was aimed
  ck_assert_int_eq(count(game.advance(4.0), Event::Kind::kStruck), 1);
  ck_assert_int_eq(game.state().player_health, 50);
  ck_assert_int_eq(game.state().dodged, 0);
}
END_TEST

START_TEST(test_a_dodge_before_the_telegraph_is_too_early) {
  Game game(testRules());
  game.move(0.9, "crouch");  // the shuriken is telegraphed at 1 s
  ck_assert_int_eq(count(game.advance(2.0), Event::Kind::kStruck), 1);
  // One just after the strike is too late for it, and does not carry over to the next shuriken
  // (telegraphed at 5 s, after a bolt at 3).
  game.move(2.1, "crouch");
  const std::vector<Event> events = game.advance(6.0);
  ck_assert_int_eq(count(events, Event::Kind::kStruck), 2);
  ck_assert_int_eq(count(events, Event::Kind::kDodged), 0);
}
END_TEST

START_TEST(test_moving_away_from_the_bolt_avoids_it) {
  Rules rules = testRules();
  Game game(rules);
  game.observeBody(0.1, 0.40);
  game.advance(3.0);  // bolt aimed at 0.40
  game.observeBody(3.5, 0.40 + rules.bolt_radius * 0.5);  // not far enough
  ck_assert_int_eq(count(game.advance(4.0), Event::Kind::kStruck), 1);

  game.advance(7.0);  // the next bolt, at 8 s: aimed where the avatar is now
  const double aim = game.state().pending->aim_x;
  ck_assert_double_eq_tol(aim, 0.40 + rules.bolt_radius * 0.5, 1e-12);
  std::vector<Event> events = game.observeBody(7.8, aim - rules.bolt_radius * 1.5);
  append(events, game.advance(8.0));
  const Event* dodged = find(events, Event::Kind::kDodged);
  ck_assert_ptr_nonnull(dodged);
  ck_assert(!dodged->action);  // no move: it had moved away
  ck_assert_int_eq(count(events, Event::Kind::kStruck), 0);
}
END_TEST

START_TEST(test_the_avatar_follows_the_body) {
  Game game(testRules());
  ck_assert_double_eq(game.state().avatar_x, 0.5);
  ck_assert(!game.state().body_seen);
  game.observeBody(0.1, 0.3);
  ck_assert_double_eq(game.state().avatar_x, 0.3);
  ck_assert(game.state().body_seen);
  game.observeBody(0.2, std::nan(""));  // ignored
  ck_assert_double_eq(game.state().avatar_x, 0.3);
  ck_assert_double_eq(game.state().time, 0.2);
}
END_TEST

START_TEST(test_health_at_zero_ends_the_game) {
  Game game(testRules());
  // Four undodged strikes of 25: the fourth, at 8 s, defeats the avatar.
  std::vector<Event> events = game.advance(7.9);
  ck_assert_int_eq(count(events, Event::Kind::kStruck), 3);
  ck_assert(!game.state().over);
  events = game.advance(8.0);
  ck_assert_int_eq(count(events, Event::Kind::kStruck), 1);
  ck_assert_ptr_nonnull(find(events, Event::Kind::kLost));
  ck_assert_int_eq(game.state().player_health, 0);
  ck_assert(game.state().over);
  ck_assert(!game.state().won);
  // Nothing happens after the end: no attacks, no moves.
  ck_assert_int_eq(game.advance(30.0).size(), 0);
  ck_assert_int_eq(game.move(31.0, "swing-right-arm").size(), 0);
  ck_assert_int_eq(game.state().opponent_health, 100);
  ck_assert_int_eq(game.state().attacks, 4);
}
END_TEST

START_TEST(test_defeating_the_opponent_wins) {
  Rules rules = testRules();
  rules.opponent_health = 20;
  Game game(rules);
  game.advance(1.5);  // a shuriken is on its way
  game.move(1.6, "swing-right-arm");
  const std::vector<Event> events = game.move(1.7, "raise-lower-arms");
  const Event* hit = find(events, Event::Kind::kHit);
  ck_assert_int_eq(hit->damage, 10);  // no more than the health left
  ck_assert_ptr_nonnull(find(events, Event::Kind::kWon));
  ck_assert(game.state().over && game.state().won);
  ck_assert(!game.state().pending);  // the defeated opponent's shuriken never lands
  ck_assert_int_eq(game.advance(2.5).size(), 0);
  ck_assert_int_eq(game.state().player_health, 100);
  ck_assert_int_eq(game.score(), 20);
}
END_TEST

START_TEST(test_an_unknown_move_is_ignored) {
  Game game(testRules());
  game.move(0.2, "transfigure");
  const std::vector<Event> events = game.move(0.5, "moonwalk");
  ck_assert_int_eq(events.size(), 1);
  ck_assert(events[0].kind == Event::Kind::kUnknownMove);
  ck_assert_str_eq(events[0].move.c_str(), "moonwalk");
  ck_assert(game.state().last_action == Action::kTransform);
  ck_assert_int_eq(game.state().opponent_health, 100);
  ck_assert_int_eq(game.state().player_health, 100);
}
END_TEST

START_TEST(test_time_does_not_go_back) {
  Game game(testRules());
  game.advance(2.5);
  ck_assert_int_eq(game.state().attacks, 1);
  // A seek back: the game stays where it was, a move then happens at the game's time.
  ck_assert_int_eq(game.advance(0.5).size(), 0);
  ck_assert_double_eq(game.state().time, 2.5);
  const std::vector<Event> events = game.move(0.5, "crouch");
  ck_assert_double_eq(events[0].time, 2.5);
  ck_assert_int_eq(game.advance(std::nan("")).size(), 0);
}
END_TEST

START_TEST(test_the_same_inputs_give_the_same_game) {
  auto play = [] {
    Game game;  // the default rules
    std::vector<Event> all;
    const char* moves[] = {"transfigure", "crouch", "sidestep-left", "swing-right-arm",
                           "raise-lower-arms", "sidestep-right"};
    for (int frame = 0; frame < 30 * 25; ++frame) {
      const double t = frame / 30.0;
      if (frame % 100 == 50) append(all, game.move(t, moves[(frame / 100) % 6]));
      append(all, game.observeBody(t, 0.5 + 0.1 * std::sin(t)));
    }
    return all;
  };
  const std::vector<Event> a = play(), b = play();
  ck_assert_int_eq(a.size(), b.size());
  ck_assert_int_gt(a.size(), 10);
  for (size_t i = 0; i < a.size(); ++i) {
    ck_assert(a[i].kind == b[i].kind);
    ck_assert_double_eq(a[i].time, b[i].time);
    ck_assert(a[i].describe() == b[i].describe());
  }
}
END_TEST

START_TEST(test_the_rules_are_checked) {
  ck_assert(Rules().Check());
  Rules r;
  r.attack_interval = r.wind_up;  // two attacks at once
  ck_assert(!r.Check());
  r = Rules();
  r.strike_damage = 0;
  ck_assert(!r.Check());
  r = Rules();
  r.wind_up = std::nan("");
  ck_assert(!r.Check());
  bool threw = false;
  try {
    Game game(r);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  ck_assert(threw);
}
END_TEST

START_TEST(test_events_read_well) {
  Game game(testRules());
  std::vector<Event> events = game.move(0.5, "swing-right-arm");
  ck_assert(events[0].describe() == "swing-right-arm -> slash");
  ck_assert(events[1].describe() == "slash hits the opponent: 10 damage, opponent 90");
  events = game.advance(2.0);
  ck_assert(events[0].describe() == "the opponent readies a shuriken: duck!");
  ck_assert(events[1].describe() == "the shuriken hits you: 25 damage, you 75");
}
END_TEST

static Suite* gameSuite() {
  Suite* s = suite_create("game");
  TCase* tc = tcase_create("rules");
  tcase_add_test(tc, test_moves_map_to_the_papers_actions);
  tcase_add_test(tc, test_an_attack_lands);
  tcase_add_test(tc, test_the_ninja_hits_harder);
  tcase_add_test(tc, test_the_opponent_attacks_on_its_timer);
  tcase_add_test(tc, test_a_duck_avoids_the_shuriken);
  tcase_add_test(tc, test_a_sidestep_avoids_the_bolt);
  tcase_add_test(tc, test_the_wrong_dodge_does_not_help);
  tcase_add_test(tc, test_a_dodge_before_the_telegraph_is_too_early);
  tcase_add_test(tc, test_moving_away_from_the_bolt_avoids_it);
  tcase_add_test(tc, test_the_avatar_follows_the_body);
  tcase_add_test(tc, test_health_at_zero_ends_the_game);
  tcase_add_test(tc, test_defeating_the_opponent_wins);
  tcase_add_test(tc, test_an_unknown_move_is_ignored);
  tcase_add_test(tc, test_time_does_not_go_back);
  tcase_add_test(tc, test_the_same_inputs_give_the_same_game);
  tcase_add_test(tc, test_the_rules_are_checked);
  tcase_add_test(tc, test_events_read_well);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(gameSuite)

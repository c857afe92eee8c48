#include "game.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <stdexcept>

namespace mocap_game {

namespace {

struct MoveAction {
  const char* move;
  Action action;
};

// The gesture element's names (docs/elements/gesture.md) and the paper's meaning of each.
constexpr std::array<MoveAction, 6> kMoveActions = {{
    {"transfigure", Action::kTransform},
    {"crouch", Action::kDuck},
    {"sidestep-left", Action::kDodgeLeft},
    {"sidestep-right", Action::kDodgeRight},
    {"swing-right-arm", Action::kSlash},
    {"raise-lower-arms", Action::kThunder},
}};

constexpr std::array<const char*, 6> kActionNames = {"transform", "duck",  "dodge-left",
                                                     "dodge-right", "slash", "thunder"};

bool avoids(Action action, Attack attack) {
  switch (attack) {
    case Attack::kShuriken:
      return action == Action::kDuck;
    case Attack::kBolt:
      return action == Action::kDodgeLeft || action == Action::kDodgeRight;
  }
  return false;
}

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

std::string format(const char* fmt, ...) {
  char line[256];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(line, sizeof line, fmt, args);
  va_end(args);
  return line;
}

}  // namespace

const char* actionName(Action action) { return kActionNames[static_cast<int>(action)]; }

std::optional<Action> actionForMove(std::string_view move) {
  for (const MoveAction& m : kMoveActions)
    if (move == m.move) return m.action;
  return std::nullopt;
}

const char* attackName(Attack attack) { return attack == Attack::kShuriken ? "shuriken" : "bolt"; }

bool Rules::Check() const {
  const bool finite = std::isfinite(first_wind_up) && std::isfinite(attack_interval) &&
                      std::isfinite(wind_up) && std::isfinite(bolt_radius) &&
                      std::isfinite(action_time) && std::isfinite(start_x);
  // One attack at a time: the next is telegraphed only after the last has struck.
  return finite && player_health > 0 && opponent_health > 0 && slash_damage > 0 &&
         thunder_damage > 0 && ninja_factor >= 1 && strike_damage > 0 && dodge_points >= 0 &&
         first_wind_up >= 0.0 && wind_up > 0.0 && attack_interval > wind_up &&
         bolt_radius > 0.0 && action_time > 0.0;
}

std::string Event::describe() const {
  const char* act = action ? actionName(*action) : "";
  const char* att = attack ? attackName(*attack) : "";
  switch (kind) {
    case Kind::kAction:
      return move + " -> " + act;
    case Kind::kNoEffect:
      return move + " -> " + act + ": already the ninja, no effect";
    case Kind::kUnknownMove:
      return "unknown move \"" + move + "\": ignored";
    case Kind::kWindUp:
      if (attack == Attack::kShuriken) return "the opponent readies a shuriken: duck!";
      return format("the opponent calls a bolt down at x %.2f: dodge sideways!", aim_x);
    case Kind::kHit:
      return format("%s hits the opponent: %d damage, opponent %d", act, damage, opponent_health);
    case Kind::kStruck:
      return format("the %s hits you: %d damage, you %d", att, damage, player_health);
    case Kind::kDodged:
      if (!action) return format("the %s misses: you had moved away", att);
      return format("the %s misses: you %s", att,
                    *action == Action::kDuck ? "ducked" : "dodged sideways");
    case Kind::kWon:
      return "the opponent is defeated: you win";
    case Kind::kLost:
      return "you are defeated: the opponent wins";
  }
  return "";
}

Game::Game(const Rules& rules) : rules_(rules) {
  if (!rules_.Check()) throw std::invalid_argument("invalid game rules");
  state_.player_health = rules_.player_health;
  state_.opponent_health = rules_.opponent_health;
  state_.avatar_x = rules_.start_x;
}

Event Game::event(Event::Kind kind, double time) const {
  Event e;
  e.kind = kind;
  e.time = time;
  e.player_health = state_.player_health;
  e.opponent_health = state_.opponent_health;
  return e;
}

std::vector<Event> Game::advance(double time) {
  std::vector<Event> events;
  if (!(time > state_.time)) return events;  // a seek back, or NaN: the game goes on from here
  while (!state_.over) {
    const double next_wind_up = rules_.first_wind_up + next_attack_ * rules_.attack_interval;
    if (state_.pending && state_.pending->strike_time <= time) {
      strike(events);
    } else if (!state_.pending && next_wind_up <= time) {
      windUp(next_wind_up, events);
    } else {
      break;
    }
  }
  state_.time = std::max(state_.time, time);
  return events;
}

void Game::windUp(double time, std::vector<Event>& events) {
  PendingAttack p;
  p.attack = next_attack_ % 2 == 0 ? Attack::kShuriken : Attack::kBolt;
  p.wind_up_start = time;
  p.strike_time = time + rules_.wind_up;
  p.aim_x = state_.avatar_x;
  state_.pending = p;
  state_.time = time;
  ++next_attack_;
  Event e = event(Event::Kind::kWindUp, time);
  e.attack = p.attack;
  e.aim_x = p.aim_x;
  events.push_back(e);
}

void Game::strike(std::vector<Event>& events) {
  const PendingAttack p = *state_.pending;
  state_.pending.reset();
  state_.time = p.strike_time;
  state_.attacks++;
  state_.last_strike = p.attack;
  state_.last_strike_time = p.strike_time;
  state_.last_strike_x = p.aim_x;
  const bool moved_away =
      p.attack == Attack::kBolt && std::abs(state_.avatar_x - p.aim_x) >= rules_.bolt_radius;
  if (p.avoided_by || moved_away) {
    state_.dodged++;
    state_.last_strike_landed = false;
    Event e = event(Event::Kind::kDodged, p.strike_time);
    e.attack = p.attack;
    e.action = p.avoided_by;
    events.push_back(e);
    return;
  }
  state_.last_strike_landed = true;
  const int damage = std::min(rules_.strike_damage, state_.player_health);
  state_.player_health -= damage;
  state_.damage_taken += damage;
  Event e = event(Event::Kind::kStruck, p.strike_time);
  e.attack = p.attack;
  e.damage = damage;
  events.push_back(e);
  if (state_.player_health == 0) {
    state_.over = true;
    events.push_back(event(Event::Kind::kLost, p.strike_time));
  }
}

std::vector<Event> Game::move(double time, std::string_view name) {
  std::vector<Event> events = advance(time);
  if (state_.over) return events;
  const std::optional<Action> action = actionForMove(name);
  if (!action) {
    Event e = event(Event::Kind::kUnknownMove, state_.time);
    e.move = std::string(name);
    events.push_back(e);
    return events;
  }
  if (*action == Action::kTransform && state_.ninja) {
    Event e = event(Event::Kind::kNoEffect, state_.time);
    e.move = std::string(name);
    e.action = action;
    events.push_back(e);
    return events;
  }
  state_.last_action = action;
  state_.last_action_time = state_.time;
  if (*action == Action::kTransform) state_.ninja = true;
  if (state_.pending && !state_.pending->avoided_by && avoids(*action, state_.pending->attack))
    state_.pending->avoided_by = action;

  Event acted = event(Event::Kind::kAction, state_.time);
  acted.move = std::string(name);
  acted.action = action;
  events.push_back(acted);

  if (*action == Action::kSlash || *action == Action::kThunder) {
    const int base = *action == Action::kSlash ? rules_.slash_damage : rules_.thunder_damage;
    const int damage =
        std::min(base * (state_.ninja ? rules_.ninja_factor : 1), state_.opponent_health);
    state_.opponent_health -= damage;
    state_.damage_dealt += damage;
    Event hit = event(Event::Kind::kHit, state_.time);
    hit.action = action;
    hit.damage = damage;
    events.push_back(hit);
    if (state_.opponent_health == 0) {
      state_.over = true;
      state_.won = true;
      state_.pending.reset();  // a defeated opponent's attack never lands
      events.push_back(event(Event::Kind::kWon, state_.time));
    }
  }
  return events;
}

std::vector<Event> Game::observeBody(double time, double x) {
  std::vector<Event> events = advance(time);
  if (std::isfinite(x) && !state_.over) {
    state_.avatar_x = x;
    state_.body_seen = true;
  }
  return events;
}

int Game::score() const { return state_.damage_dealt + rules_.dodge_points * state_.dodged; }

}  // namespace mocap_game

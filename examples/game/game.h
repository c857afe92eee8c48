// The rules of mocap-game, the paper's game in miniature (DESIGN.md §1.8): a player's avatar
// against an opponent, driven by the five moves the gesture element recognises. Plain C++17: no
// GStreamer, no drawing, no clock of its own. The application feeds it times (seconds of stream
// time), the moves recognised and where the tracked body is; the same inputs give the same game.
//
// The paper's moves and what they do here:
//
//   transfigure       transform into the ninja: from then on the avatar's attacks do double damage
//   crouch            duck: avoids the opponent's shuriken (the paper's "avoid hit 1")
//   sidestep-left     dodge sideways (to the image's right, the person's own left) and
//   sidestep-right      (to the image's left): avoid the opponent's bolt ("avoid hit 2")
//   swing-right-arm   slash the opponent ("hit 1")
//   raise-lower-arms  call thunder down on the opponent ("hit 2")
//
// The opponent attacks on a timer: every Rules::attack_interval it telegraphs an attack for
// Rules::wind_up seconds, then strikes. Shurikens and bolts alternate. A shuriken flies at head
// height and misses an avatar that ducked while it was telegraphed; a bolt falls where the avatar
// stood when it was telegraphed and misses one that dodged sideways meanwhile, or that has simply
// moved away (the avatar follows the tracked body across the picture). Whoever's health reaches
// 0 first loses; after that the game ignores everything.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mocap_game {

/// @brief What the avatar does.
enum class Action { kTransform, kDuck, kDodgeLeft, kDodgeRight, kSlash, kThunder };

/// @brief "transform", "duck", "dodge-left", "dodge-right", "slash", "thunder".
const char* actionName(Action action);

/// @brief The action of a gesture message's move name ("crouch" → duck), if it is one of the
/// gesture element's six.
std::optional<Action> actionForMove(std::string_view move);

/// @brief The opponent's attacks.
enum class Attack {
  kShuriken,  ///< thrown at head height: duck
  kBolt,      ///< falls where the avatar stood: dodge sideways
};

/// @brief "shuriken", "bolt".
const char* attackName(Attack attack);

/// @brief The numbers of the game. Times in seconds of stream time, positions in frame widths
/// (0 the picture's left edge, 1 its right).
struct Rules {
  int player_health = 100;
  int opponent_health = 100;
  int slash_damage = 10;      ///< swing-right-arm
  int thunder_damage = 15;    ///< raise-lower-arms, slower to perform: more damage
  int ninja_factor = 2;       ///< the avatar's damage once transformed
  int strike_damage = 20;     ///< an opponent's attack that lands
  int dodge_points = 10;      ///< score for each attack avoided
  double first_wind_up = 5.8;    ///< the opponent starts telegraphing its first attack,
  double attack_interval = 3.7;  ///< then one every this long,
  double wind_up = 1.5;          ///< each telegraphed this long before it strikes.
  /// A bolt misses an avatar this far from where it was aimed, dodge or no dodge.
  double bolt_radius = 0.08;
  /// How long the avatar is drawn ducking, dodging or attacking after the move (for the picture;
  /// what counts for a dodge is when the move was made, see Game::strike).
  double action_time = 1.0;
  double start_x = 0.5;  ///< the avatar's position before the body has been seen

  /// @brief Healths and damages positive, times positive, the first attack not before 0.
  bool Check() const;
};

/// @brief Something that happened, for the application to print.
struct Event {
  enum class Kind {
    kAction,      ///< a move was recognised and the avatar acted (action, move)
    kNoEffect,    ///< a move that did nothing: transfigure when already the ninja (action, move)
    kUnknownMove, ///< a move the game does not know (move)
    kWindUp,      ///< the opponent telegraphs an attack (attack, aim_x for a bolt)
    kHit,         ///< the avatar's attack hit the opponent (action, damage)
    kStruck,      ///< the opponent's attack hit the avatar (attack, damage)
    kDodged,      ///< the opponent's attack missed (attack, action: how it was avoided, or
                  ///< none when the avatar had moved away from a bolt)
    kWon,         ///< the opponent's health reached 0
    kLost,        ///< the avatar's health reached 0
  };
  Kind kind = Kind::kAction;
  double time = 0.0;
  std::string move;               ///< the gesture's name, for kAction, kNoEffect, kUnknownMove
  std::optional<Action> action;   ///< see Kind
  std::optional<Attack> attack;   ///< see Kind
  int damage = 0;
  double aim_x = 0.0;             ///< kWindUp of a bolt: where it will fall
  int player_health = 0;          ///< both healths after the event
  int opponent_health = 0;

  /// @brief One line for a person: "swing-right-arm → slash", "hit: slash, 20 damage", ...
  std::string describe() const;
};

/// @brief The opponent's attack under way.
struct PendingAttack {
  Attack attack = Attack::kShuriken;
  double wind_up_start = 0.0;
  double strike_time = 0.0;
  double aim_x = 0.0;  ///< for a bolt: the avatar's position at wind_up_start
  /// The move the avatar made, while it was telegraphed, that avoids it.
  std::optional<Action> avoided_by;
};

/// @brief Everything a picture of the game needs.
struct GameState {
  double time = 0.0;
  int player_health = 0;
  int opponent_health = 0;
  bool ninja = false;
  double avatar_x = 0.5;
  bool body_seen = false;
  std::optional<Action> last_action;
  double last_action_time = 0.0;
  std::optional<PendingAttack> pending;  ///< the attack being telegraphed, if any
  /// The last attack that struck or missed, and when (for the picture of its impact).
  std::optional<Attack> last_strike;
  bool last_strike_landed = false;
  double last_strike_time = 0.0;
  double last_strike_x = 0.0;  ///< where a bolt fell
  int attacks = 0;  ///< opponent's attacks that have struck or missed so far
  int dodged = 0;
  int damage_dealt = 0;
  int damage_taken = 0;
  bool over = false;
  bool won = false;
};

class Game {
 public:
  /// @brief Throws std::invalid_argument when `rules` fail Check().
  explicit Game(const Rules& rules = {});

  /// @brief Moves the game's clock on to `time`: the opponent's attacks due by then are
  /// telegraphed and struck, in order. A time earlier than the clock (a seek) changes nothing.
  std::vector<Event> advance(double time);

  /// @brief A move recognised at `time` (a gesture message's name): advances to `time`, then the
  /// avatar acts. A move the game does not know, or one after the game is over, changes nothing.
  std::vector<Event> move(double time, std::string_view name);

  /// @brief Where the tracked body is at `time` (its hips, in frame widths): advances to `time`,
  /// then the avatar is there. Non-finite positions are ignored.
  std::vector<Event> observeBody(double time, double x);

  const GameState& state() const { return state_; }
  const Rules& rules() const { return rules_; }

  /// @brief Damage dealt plus Rules::dodge_points for every attack avoided.
  int score() const;

 private:
  void windUp(double time, std::vector<Event>& events);
  void strike(std::vector<Event>& events);
  Event event(Event::Kind kind, double time) const;

  Rules rules_;
  GameState state_;
  int next_attack_ = 0;  ///< index of the next attack to telegraph
};

}  // namespace mocap_game

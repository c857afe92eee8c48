#include "stage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

namespace mocap_game {

namespace {

// BGR; a fourth channel, where the frame has one, is set opaque.
const cv::Scalar kWall(196, 214, 226), kFloor(62, 105, 150), kFloorLine(40, 70, 105);
const cv::Scalar kInk(30, 30, 30), kWhite(245, 245, 245), kGi(235, 235, 235);
const cv::Scalar kNinja(55, 45, 45), kHeadband(40, 40, 220), kOni(60, 60, 200);
const cv::Scalar kSteel(175, 175, 175), kBolt(60, 230, 255), kThunder(255, 190, 40);
const cv::Scalar kWarn(30, 30, 230), kFresh(0, 200, 255), kDim(90, 90, 90);

// How long the picture of a blow lasts, seconds.
constexpr double kFlightTime = 0.35;  // a slash or a shuriken crossing the stage
constexpr double kFlashTime = 0.35;   // a bolt, thunder, an impact

constexpr double kPi = 3.14159265358979323846;

cv::Scalar opaque(const cv::Scalar& c) { return cv::Scalar(c[0], c[1], c[2], 255); }

// The drawing context: the band, its scale, what is where.
struct Stage {
  cv::Mat band;
  double unit;      // pixels per 1/160 of the band's height: the design size is 160 rows
  int ground;       // row of the floor line
  double fighter;   // a standing figure's height, pixels
  int avatar_x;     // pixel columns of the two figures' feet
  int opponent_x;

  cv::Point at(double x, double y) const { return cv::Point(cvRound(x), cvRound(y)); }
  int thick(double t) const { return std::max(1, cvRound(t * unit)); }
};

void line(const Stage& s, cv::Point a, cv::Point b, const cv::Scalar& colour, double width) {
  cv::line(s.band, a, b, opaque(kInk), s.thick(width + 2), cv::LINE_AA);
  cv::line(s.band, a, b, opaque(colour), s.thick(width), cv::LINE_AA);
}

enum class Align { kLeft, kCentre, kRight };

// Text `size` times the design size (Hershey simplex, 9 rows high at 160-row bands), its
// baseline at `origin`; outlined in ink to stand out on anything.
void text(const Stage& s, const std::string& str, cv::Point origin, double size,
          const cv::Scalar& colour, Align align = Align::kLeft, bool outlined = false) {
  const double scale = 0.45 * size * s.unit;
  const int weight = std::max(1, cvRound(size * s.unit));
  int baseline = 0;
  const cv::Size extent = cv::getTextSize(str, cv::FONT_HERSHEY_SIMPLEX, scale, weight, &baseline);
  if (align == Align::kCentre) origin.x -= extent.width / 2;
  if (align == Align::kRight) origin.x -= extent.width;
  if (outlined)
    cv::putText(s.band, str, origin, cv::FONT_HERSHEY_SIMPLEX, scale, opaque(kInk), weight + 3,
                cv::LINE_AA);
  cv::putText(s.band, str, origin, cv::FONT_HERSHEY_SIMPLEX, scale, opaque(colour), weight,
              cv::LINE_AA);
}

// The figures' postures: a joint list in units of the figure's height, x towards where it faces,
// y up from the feet.
enum class Posture { kStand, kDuck, kDodge, kSlash, kThunder, kStruck, kTelegraph };

struct Body {
  cv::Point2d head, neck, hip, elbow[2], hand[2], knee[2], foot[2];  // [0] the front limb
};

Body posture(Posture p) {
  switch (p) {
    case Posture::kDuck:
      return {{0.10, 0.60}, {0.06, 0.50}, {0.0, 0.27}, {{0.16, 0.52}, {-0.02, 0.47}},
              {{0.14, 0.64}, {0.04, 0.60}}, {{0.17, 0.22}, {-0.13, 0.19}},
              {{0.17, 0.0}, {-0.16, 0.0}}};
    case Posture::kDodge:
      return {{0.13, 0.88}, {0.09, 0.77}, {0.0, 0.46}, {{0.22, 0.70}, {-0.10, 0.66}},
              {{0.30, 0.62}, {-0.20, 0.58}}, {{0.14, 0.24}, {-0.10, 0.25}},
              {{0.22, 0.0}, {-0.18, 0.0}}};
    case Posture::kSlash:
      return {{0.03, 0.91}, {0.02, 0.80}, {0.0, 0.48}, {{0.10, 0.93}, {-0.08, 0.66}},
              {{0.17, 1.03}, {-0.06, 0.52}}, {{0.10, 0.25}, {-0.06, 0.25}},
              {{0.16, 0.0}, {-0.11, 0.0}}};
    case Posture::kThunder:
      return {{0.0, 0.91}, {0.0, 0.80}, {0.0, 0.48}, {{0.07, 0.97}, {-0.07, 0.97}},
              {{0.05, 1.12}, {-0.05, 1.12}}, {{0.07, 0.25}, {-0.07, 0.25}},
              {{0.12, 0.0}, {-0.12, 0.0}}};
    case Posture::kStruck:
      return {{-0.13, 0.86}, {-0.08, 0.76}, {0.0, 0.46}, {{0.06, 0.82}, {-0.20, 0.80}},
              {{0.14, 0.92}, {-0.28, 0.90}}, {{0.07, 0.24}, {-0.09, 0.24}},
              {{0.14, 0.0}, {-0.14, 0.0}}};
    case Posture::kTelegraph:  // the arm drawn back over the shoulder
      return {{0.0, 0.91}, {0.0, 0.80}, {0.0, 0.48}, {{0.08, 0.66}, {-0.12, 0.90}},
              {{0.16, 0.56}, {-0.20, 1.00}}, {{0.08, 0.25}, {-0.06, 0.25}},
              {{0.13, 0.0}, {-0.11, 0.0}}};
    case Posture::kStand:
      break;
  }
  return {{0.0, 0.91}, {0.0, 0.80}, {0.0, 0.48}, {{0.10, 0.66}, {-0.06, 0.64}},
          {{0.17, 0.56}, {-0.02, 0.50}}, {{0.08, 0.25}, {-0.06, 0.25}},
          {{0.13, 0.0}, {-0.11, 0.0}}};
}

struct Look {
  cv::Scalar body, accent;
  bool headband = false;  // the ninja
  bool horns = false;     // the oni
};

// Draws a figure with its feet at (foot_x, ground), facing right (facing = 1) or left (-1).
// Returns where its head is.
cv::Point drawFigure(const Stage& s, int foot_x, Posture p, int facing, const Look& look) {
  const Body b = posture(p);
  const double h = s.fighter;
  auto pt = [&](cv::Point2d q) { return s.at(foot_x + facing * q.x * h, s.ground - q.y * h); };
  const double limb = 6.0;
  for (int side = 1; side >= 0; --side) {  // the back limbs first, behind the trunk
    line(s, pt(b.hip), pt(b.knee[side]), look.body, limb);
    line(s, pt(b.knee[side]), pt(b.foot[side]), look.body, limb);
  }
  line(s, pt(b.neck), pt(b.elbow[1]), look.body, limb - 1);
  line(s, pt(b.elbow[1]), pt(b.hand[1]), look.body, limb - 1);
  line(s, pt(b.hip), pt(b.neck), look.body, limb + 4);
  line(s, pt(b.hip) + cv::Point(-s.thick(5), 0), pt(b.hip) + cv::Point(s.thick(5), 0), look.accent,
       3);  // the belt
  line(s, pt(b.neck), pt(b.elbow[0]), look.body, limb - 1);
  line(s, pt(b.elbow[0]), pt(b.hand[0]), look.body, limb - 1);
  const cv::Point head = pt(b.head);
  const int r = std::max(2, cvRound(0.085 * h));
  cv::circle(s.band, head, r + s.thick(1), opaque(kInk), cv::FILLED, cv::LINE_AA);
  cv::circle(s.band, head, r, opaque(look.body), cv::FILLED, cv::LINE_AA);
  if (look.headband) {
    cv::line(s.band, head + cv::Point(-r, -r / 4), head + cv::Point(r, -r / 4), opaque(look.accent),
             std::max(1, r / 2), cv::LINE_AA);
    cv::line(s.band, head + cv::Point(-facing * r, -r / 4),
             head + cv::Point(-facing * 2 * r, r / 3), opaque(look.accent), std::max(1, r / 3),
             cv::LINE_AA);  // its tails
  }
  if (look.horns)
    for (int side : {-1, 1})
      line(s, head + cv::Point(side * r / 2, -r * 3 / 4), head + cv::Point(side * r, -r * 7 / 4),
           kWhite, 2);
  // eyes, towards where it faces
  cv::circle(s.band, head + cv::Point(facing * r / 2, -r / 6), std::max(1, r / 5),
             opaque(look.horns ? cv::Scalar(0, 230, 255) : kWhite), cv::FILLED, cv::LINE_AA);
  return head;
}

void drawShuriken(const Stage& s, cv::Point centre, double angle) {
  const double r = 7.0 * s.unit;
  std::vector<cv::Point> star;
  for (int i = 0; i < 8; ++i) {
    const double a = angle + i * kPi / 4, len = i % 2 == 0 ? r : 0.35 * r;
    star.push_back(s.at(centre.x + len * std::cos(a), centre.y + len * std::sin(a)));
  }
  const std::vector<std::vector<cv::Point>> polys = {star};
  cv::fillPoly(s.band, polys, opaque(kSteel), cv::LINE_AA);
  cv::polylines(s.band, polys, true, opaque(kInk), s.thick(1), cv::LINE_AA);
}

// A zigzag of lightning from the top of the stage down to the floor at column x.
void drawLightning(const Stage& s, int x, const cv::Scalar& colour, double time) {
  const int top = cvRound(32 * s.unit);
  std::vector<cv::Point> zig;
  const int steps = 5;
  for (int i = 0; i <= steps; ++i) {
    const double y = top + (s.ground - top) * i / double(steps);
    const double wiggle = (i % 2 == 0 ? -1 : 1) * 6.0 * s.unit * (i > 0 && i < steps);
    zig.push_back(s.at(x + wiggle + 2.0 * s.unit * std::sin(40.0 * time + i), y));
  }
  cv::polylines(s.band, zig, false, opaque(kInk), s.thick(6), cv::LINE_AA);
  cv::polylines(s.band, zig, false, opaque(colour), s.thick(3), cv::LINE_AA);
}

void drawCloud(const Stage& s, int x) {
  const int y = cvRound(34 * s.unit);
  for (int dx : {-10, 0, 10}) {
    const cv::Point c = s.at(x + dx * s.unit, y + (dx == 0 ? -3 : 0) * s.unit);
    cv::circle(s.band, c, s.thick(dx == 0 ? 9 : 7), opaque(cv::Scalar(110, 100, 100)), cv::FILLED,
               cv::LINE_AA);
  }
}

void drawImpact(const Stage& s, cv::Point centre, const cv::Scalar& colour) {
  for (int i = 0; i < 8; ++i) {
    const double a = i * kPi / 4 + 0.3;
    const cv::Point from = s.at(centre.x + 5 * s.unit * std::cos(a), centre.y + 5 * s.unit * std::sin(a));
    const cv::Point to = s.at(centre.x + 13 * s.unit * std::cos(a), centre.y + 13 * s.unit * std::sin(a));
    cv::line(s.band, from, to, opaque(colour), s.thick(2), cv::LINE_AA);
  }
}

void drawHealthBar(const Stage& s, int x0, int x1, int health, int full, const std::string& label,
                   bool from_right) {
  const int y0 = cvRound(6 * s.unit), y1 = cvRound(24 * s.unit);
  cv::rectangle(s.band, cv::Point(x0, y0), cv::Point(x1, y1), opaque(kInk), cv::FILLED);
  const double f = std::clamp(double(health) / full, 0.0, 1.0);
  const cv::Scalar colour = f > 0.5 ? cv::Scalar(60, 190, 60) : f > 0.25 ? cv::Scalar(0, 200, 230)
                                                                          : cv::Scalar(40, 40, 220);
  const int inset = s.thick(2);
  const int span = x1 - x0 - 2 * inset;
  const int filled = cvRound(span * f);
  if (filled > 0) {
    const int a = from_right ? x1 - inset - filled : x0 + inset;
    cv::rectangle(s.band, cv::Point(a, y0 + inset), cv::Point(a + filled, y1 - inset),
                  opaque(colour), cv::FILLED);
  }
  const int baseline = y1 - cvRound(5 * s.unit);
  const std::string number = std::to_string(health);
  text(s, label, cv::Point(x0 + s.thick(6), baseline), 1.0, kWhite, Align::kLeft, true);
  text(s, number, cv::Point(x1 - s.thick(6), baseline), 1.0, kWhite, Align::kRight, true);
}

std::string actionLabel(Action a) {
  switch (a) {
    case Action::kTransform: return "TRANSFORM!";
    case Action::kDuck: return "DUCK";
    case Action::kDodgeLeft:
    case Action::kDodgeRight: return "DODGE";
    case Action::kSlash: return "SLASH!";
    case Action::kThunder: return "THUNDER!";
  }
  return "";
}

}  // namespace

int stageHeight(int picture_height) { return std::max(16, (picture_height / 3 + 1) / 2 * 2); }

void drawStage(cv::Mat& frame, int stage_top, const Game& game) {
  if (stage_top < 0 || stage_top >= frame.rows || frame.cols < 8) return;
  const GameState& g = game.state();
  const Rules& rules = game.rules();
  const double t = g.time;

  Stage s;
  s.band = frame.rowRange(stage_top, frame.rows);
  s.unit = s.band.rows / 160.0;
  s.ground = cvRound(142 * s.unit);
  s.fighter = 80 * s.unit;
  const int w = s.band.cols;
  s.opponent_x = cvRound(0.86 * w);
  // The avatar under the person, but never on the opponent.
  const int leftmost = cvRound(0.06 * w);
  const int rightmost = std::max(leftmost, s.opponent_x - cvRound(std::max(0.16 * w, 70 * s.unit)));
  s.avatar_x = std::clamp(cvRound(g.avatar_x * w), leftmost, rightmost);

  s.band.setTo(opaque(kWall));
  cv::rectangle(s.band, cv::Point(0, s.ground), cv::Point(w, s.band.rows), opaque(kFloor), cv::FILLED);
  cv::line(s.band, cv::Point(0, s.ground), cv::Point(w, s.ground), opaque(kFloorLine), s.thick(2));

  const bool fresh = g.last_action && t - g.last_action_time < rules.action_time;
  const bool struck = g.last_strike && g.last_strike_landed && t - g.last_strike_time < kFlashTime;

  // The bolt's mark on the floor while it is telegraphed (its cloud comes with the strike).
  if (g.pending && g.pending->attack == Attack::kBolt) {
    const int x = cvRound(g.pending->aim_x * w);
    const double pulse = 0.5 + 0.5 * std::sin(12.0 * (t - g.pending->wind_up_start));
    const cv::Size axes(s.thick(16 + 4 * pulse), s.thick(4 + pulse));
    cv::ellipse(s.band, cv::Point(x, s.ground + s.thick(3)), axes, 0, 0, 360, opaque(kWarn),
                s.thick(2), cv::LINE_AA);
  }

  // The avatar.
  Posture avatar = Posture::kStand;
  int facing = 1, shift = 0;
  if (struck) {
    avatar = Posture::kStruck;
  } else if (fresh) {
    switch (*g.last_action) {
      case Action::kDuck: avatar = Posture::kDuck; break;
      case Action::kDodgeLeft:  // the person's own left: the image's right
      case Action::kDodgeRight: {
        avatar = Posture::kDodge;
        const int dir = *g.last_action == Action::kDodgeLeft ? 1 : -1;
        facing = dir;
        shift = dir * cvRound(18 * s.unit);
        break;
      }
      case Action::kSlash: avatar = Posture::kSlash; break;
      case Action::kThunder: avatar = Posture::kThunder; break;
      case Action::kTransform: break;
    }
  }
  Look player{g.ninja ? kNinja : kGi, g.ninja ? kHeadband : cv::Scalar(160, 90, 30), g.ninja, false};
  if (struck) player.body = cv::Scalar(80, 80, 235);
  if (shift != 0)  // where it dodged from: speed lines
    for (int i = 0; i < 3; ++i) {
      const int y = s.ground - cvRound((25 + 15 * i) * s.unit);
      cv::line(s.band, cv::Point(s.avatar_x - shift, y), cv::Point(s.avatar_x, y),
               opaque(kDim), s.thick(1), cv::LINE_AA);
    }
  const cv::Point avatar_head = drawFigure(s, s.avatar_x + shift, avatar, facing, player);
  if (avatar == Posture::kSlash) {  // the sword, up and forward from the raised hand
    const cv::Point hand = s.at(s.avatar_x + 0.17 * s.fighter, s.ground - 1.03 * s.fighter);
    line(s, hand, hand + s.at(0.30 * s.fighter, -0.22 * s.fighter), kSteel, 2);
  }
  if (fresh && *g.last_action == Action::kTransform) {  // a puff of smoke as the ninja appears
    const double k = (t - g.last_action_time) / rules.action_time;
    for (int i = 0; i < 6; ++i) {
      const double a = i * kPi / 3 + k * 2.0;
      const double r = (20 + 30 * k) * s.unit;
      cv::circle(s.band, s.at(s.avatar_x + r * std::cos(a), s.ground - 0.5 * s.fighter + 0.6 * r * std::sin(a)),
                 s.thick(6 * (1.0 - k) + 1), opaque(cv::Scalar(215, 215, 215)), cv::FILLED, cv::LINE_AA);
    }
  }

  // The opponent, facing the avatar; it draws its arm back while it telegraphs a shuriken.
  bool opponent_hit = false;
  if (g.last_action && (*g.last_action == Action::kSlash || *g.last_action == Action::kThunder)) {
    const double since = t - g.last_action_time;
    const double lands = *g.last_action == Action::kSlash ? kFlightTime : 0.0;  // thunder: at once
    opponent_hit = since >= lands && since < lands + kFlashTime;
  }
  Posture oni = opponent_hit ? Posture::kStruck
                : g.pending && g.pending->attack == Attack::kShuriken ? Posture::kTelegraph
                : g.pending ? Posture::kThunder : Posture::kStand;
  if (g.over && g.won) oni = Posture::kDuck;
  Look opponent{opponent_hit ? cv::Scalar(120, 120, 255) : kOni, kInk, false, true};
  const cv::Point oni_head = drawFigure(s, s.opponent_x, oni, -1, opponent);

  // The avatar's blows.
  if (g.last_action && *g.last_action == Action::kSlash && t - g.last_action_time < kFlightTime) {
    const double k = (t - g.last_action_time) / kFlightTime;
    const int x = cvRound(s.avatar_x + (s.opponent_x - s.avatar_x) * k);
    cv::ellipse(s.band, cv::Point(x, s.ground - cvRound(0.6 * s.fighter)),
                cv::Size(s.thick(10), s.thick(26)), 0, -70, 70, opaque(kWhite), s.thick(4), cv::LINE_AA);
  }
  if (g.last_action && *g.last_action == Action::kThunder && t - g.last_action_time < kFlashTime) {
    drawCloud(s, s.opponent_x);
    drawLightning(s, s.opponent_x, kThunder, t);
  }
  if (opponent_hit) drawImpact(s, oni_head + cv::Point(0, cvRound(0.3 * s.fighter)), kFresh);

  // The opponent's attack under way, and its strike.
  if (g.pending) {
    const PendingAttack& p = *g.pending;
    const bool blink = std::fmod(t - p.wind_up_start, 0.4) < 0.25;
    if (blink) text(s, "!", oni_head + cv::Point(0, -s.thick(14)), 1.6, kWarn, Align::kCentre, true);
    if (p.attack == Attack::kShuriken) {
      const double k = 1.0 - (p.strike_time - t) / kFlightTime;  // flies in the last moments
      const cv::Point hand = oni_head + s.at(0.2 * s.fighter, -0.1 * s.fighter);
      const cv::Point target(s.avatar_x, avatar_head.y);
      const cv::Point at = k <= 0 ? hand : hand + (target - hand) * std::min(k, 1.0);
      drawShuriken(s, at, 20.0 * t);
    }
  }
  if (g.last_strike && t - g.last_strike_time < kFlashTime) {
    const double k = (t - g.last_strike_time) / kFlashTime;
    if (*g.last_strike == Attack::kBolt) {
      drawCloud(s, cvRound(g.last_strike_x * w));
      drawLightning(s, cvRound(g.last_strike_x * w), kBolt, t);
    } else if (!g.last_strike_landed) {  // the shuriken flies on over the ducked avatar
      drawShuriken(s, cv::Point(cvRound(s.avatar_x * (1.0 - k)), avatar_head.y - s.thick(20)), 20.0 * t);
    }
    if (g.last_strike_landed) drawImpact(s, avatar_head + cv::Point(0, s.thick(12)), kWarn);
  }

  // Health bars, the clock and what happened last.
  const int bar = cvRound(0.36 * w);
  drawHealthBar(s, s.thick(6), s.thick(6) + bar, g.player_health, rules.player_health,
                g.ninja ? "NINJA" : "YOU", false);
  drawHealthBar(s, w - s.thick(6) - bar, w - s.thick(6), g.opponent_health, rules.opponent_health,
                "OPPONENT", true);
  char clock[32];
  std::snprintf(clock, sizeof clock, "%.1f s", t);
  text(s, clock, cv::Point(w / 2, cvRound(20 * s.unit)), 1.0, kInk, Align::kCentre);
  // What the avatar just did over its head; what the opponent is about to do between the two.
  if (fresh)
    text(s, actionLabel(*g.last_action), avatar_head + cv::Point(0, -s.thick(24)), 1.3, kFresh,
         Align::kCentre, true);
  if (g.pending && !g.over && std::fmod(t - g.pending->wind_up_start, 0.5) < 0.35) {
    const char* prompt = g.pending->attack == Attack::kShuriken ? "DUCK!" : "STEP ASIDE!";
    text(s, prompt, cv::Point((s.avatar_x + s.opponent_x) / 2, cvRound(62 * s.unit)), 1.4, kWarn,
         Align::kCentre, true);
  }
  // The floor: the score on the left, the last action on the right.
  const int floor_text = s.band.rows - s.thick(5);
  char score[64];
  std::snprintf(score, sizeof score, "score %d   dodged %d/%d", game.score(), g.dodged, g.attacks);
  text(s, score, cv::Point(s.thick(6), floor_text), 0.8, kWhite);
  if (g.last_action) {
    text(s, std::string("last: ") + actionName(*g.last_action),
         cv::Point(w - s.thick(6), floor_text), 0.8, fresh ? kFresh : kWhite, Align::kRight);
  }
  if (g.over)
    text(s, g.won ? "YOU WIN" : "YOU LOSE", cv::Point(w / 2, cvRound(95 * s.unit)), 3.0,
         g.won ? kFresh : kWarn, Align::kCentre, true);
}

}  // namespace mocap_game

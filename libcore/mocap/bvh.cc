#include "bvh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace mocap {

namespace {

std::string formatMessage(const std::string& file, int line, const std::string& message) {
  std::ostringstream out;
  out << file << ':';
  if (line > 0) out << line << ':';
  out << ' ' << message;
  return out.str();
}

bool equalsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

bool startsWithIgnoringCase(std::string_view text, std::string_view prefix) {
  return text.size() >= prefix.size() && equalsIgnoringCase(text.substr(0, prefix.size()), prefix);
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }

// Quoting a token in a message: short, and with control bytes made visible, so that a binary
// file gives a readable error.
std::string quoted(std::string_view token) {
  std::string out = "'";
  const std::size_t shown = std::min<std::size_t>(token.size(), 40);
  for (std::size_t i = 0; i < shown; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c < 0x20 || c >= 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (shown < token.size()) out += "...";
  return out + "'";
}

struct Token {
  std::string_view text;  // empty at the end of the input
  int line = 0;
};

// Reads the text as words and braces, counting lines ("\n", "\r\n" and a lone "\r" each end one).
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  [[noreturn]] void fail(int line, const std::string& message) const { throw MotionError(file_, line, message); }

  int line() const { return line_; }
  std::size_t position() const { return pos_; }
  std::string_view text() const { return text_; }

  Token next() {
    skipSpace();
    Token token;
    token.line = line_;
    if (pos_ >= text_.size()) return token;
    const std::size_t start = pos_;
    if (text_[pos_] == '{' || text_[pos_] == '}') {
      ++pos_;
    } else {
      while (pos_ < text_.size() && !isSpace(text_[pos_]) && text_[pos_] != '{' && text_[pos_] != '}') ++pos_;
    }
    token.text = text_.substr(start, pos_ - start);
    return token;
  }

  // The rest of the current line up to a '{', trimmed: a joint's name (which may hold spaces).
  Token restOfLine() {
    while (pos_ < text_.size() && isBlank(text_[pos_])) ++pos_;
    Token token;
    token.line = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r' && text_[pos_] != '{' &&
           text_[pos_] != '}')
      ++pos_;
    std::size_t end = pos_;
    while (end > start && isBlank(text_[end - 1])) --end;
    token.text = text_.substr(start, end - start);
    return token;
  }

  // Skips blanks to the end of the line; false when something else comes first.
  bool atEndOfLine() {
    while (pos_ < text_.size() && isBlank(text_[pos_])) ++pos_;
    return pos_ >= text_.size() || text_[pos_] == '\n' || text_[pos_] == '\r';
  }

  // The next line (without its terminator); false at the end of the input.
  bool nextLine(std::string_view& line, int& number) {
    if (pos_ >= text_.size()) return false;
    skipLineEnd();
    if (pos_ >= text_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    line = text_.substr(start, pos_ - start);
    number = line_;
    return true;
  }

 private:
  void skipLineEnd() {
    if (pos_ < text_.size() && text_[pos_] == '\r') {
      ++pos_;
      if (pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
      ++line_;
    } else if (pos_ < text_.size() && text_[pos_] == '\n') {
      ++pos_;
      ++line_;
    }
  }

  void skipSpace() {
    while (pos_ < text_.size() && isSpace(text_[pos_])) {
      if (text_[pos_] == '\n' || text_[pos_] == '\r') {
        skipLineEnd();
      } else {
        ++pos_;
      }
    }
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

// A finite number in the whole of `text` (a leading '+' allowed); false for anything else.
bool parseNumber(std::string_view text, double& value) {
  if (!text.empty() && text[0] == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  return result.ec == std::errc() && result.ptr == end && std::isfinite(value);
}

double expectNumber(Lexer& lexer, const std::string& what) {
  const Token token = lexer.next();
  if (token.text.empty()) lexer.fail(token.line, "the file ends where " + what + " should be");
  double value;
  if (!parseNumber(token.text, value))
    lexer.fail(token.line, quoted(token.text) + " is not a finite number (" + what + ")");
  return value;
}

void expectOpenBrace(Lexer& lexer, const std::string& after) {
  const Token token = lexer.next();
  if (token.text != "{")
    lexer.fail(token.line, "expected '{' after " + after + ", found " +
                               (token.text.empty() ? std::string("the end of the file") : quoted(token.text)));
}

bool channelFromName(std::string_view name, BvhChannel& channel) {
  static constexpr std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition}, {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [text, value] : kNames)
    if (equalsIgnoringCase(name, text)) {
      channel = value;
      return true;
    }
  return false;
}

// "Frames:" / "Frames :" / "Frames:123" — the label, then the value's token.
Token expectLabelledValue(Lexer& lexer, Token first, std::string_view label, const std::string& what) {
  if (!startsWithIgnoringCase(first.text, label))
    lexer.fail(first.line, "expected " + what + ", found " +
                               (first.text.empty() ? std::string("the end of the file") : quoted(first.text)));
  std::string_view rest = first.text.substr(label.size());
  if (!rest.empty() && rest[0] == ':') rest.remove_prefix(1);
  if (!rest.empty()) return Token{rest, first.line};
  Token value = lexer.next();
  if (value.text == ":")
    value = lexer.next();
  else if (value.text.size() > 1 && value.text[0] == ':')
    value.text.remove_prefix(1);
  if (value.text.empty()) lexer.fail(value.line, "the file ends where the value of " + what + " should be");
  return value;
}

// One open block while reading the hierarchy: a joint or an End Site.
struct Block {
  int joint;
  bool end_site;
  bool has_offset = false;
  bool has_channels = false;
  int line;
};

void parseHierarchy(Lexer& lexer, Bvh& bvh) {
  Token token = lexer.next();
  if (!equalsIgnoringCase(token.text, "HIERARCHY"))
    lexer.fail(token.line, "expected HIERARCHY at the start of a BVH file, found " +
                               (token.text.empty() ? std::string("an empty file") : quoted(token.text)));
  token = lexer.next();
  if (!equalsIgnoringCase(token.text, "ROOT"))
    lexer.fail(token.line, "expected ROOT, found " +
                               (token.text.empty() ? std::string("the end of the file") : quoted(token.text)));

  std::vector<Block> open;
  const auto addJoint = [&](int parent, int keyword_line) {
    const Token name = lexer.restOfLine();
    if (name.text.empty()) lexer.fail(keyword_line, "a joint without a name");
    if (static_cast<int>(bvh.joints.size()) >= kMaxBvhJoints)
      lexer.fail(keyword_line, "more than " + std::to_string(kMaxBvhJoints) + " joints");
    if (static_cast<int>(open.size()) >= kMaxBvhDepth)
      lexer.fail(keyword_line, "joints nested deeper than " + std::to_string(kMaxBvhDepth));
    const std::string joint_name(name.text);
    if (const int other = bvh.findJoint(joint_name); other >= 0)
      lexer.fail(keyword_line, "a second joint called " + quoted(joint_name) + " (the first is on line " +
                                   std::to_string(bvh.joints[other].line) + ")");
    BvhJoint joint;
    joint.name = joint_name;
    joint.parent = parent;
    joint.line = keyword_line;
    const int index = static_cast<int>(bvh.joints.size());
    if (parent >= 0) bvh.joints[parent].children.push_back(index);
    bvh.joints.push_back(std::move(joint));
    expectOpenBrace(lexer, "joint " + quoted(joint_name));
    open.push_back(Block{index, false, false, false, keyword_line});
  };
  addJoint(-1, token.line);

  while (!open.empty()) {
    token = lexer.next();
    Block& block = open.back();
    BvhJoint& joint = bvh.joints[block.joint];
    const std::string where = block.end_site ? "the End Site of " + quoted(joint.name) : "joint " + quoted(joint.name);
    if (token.text.empty()) {
      lexer.fail(token.line, "the file ends inside " + where + " (opened on line " + std::to_string(block.line) +
                                 "): a '}' is missing");
    } else if (equalsIgnoringCase(token.text, "OFFSET")) {
      if (block.has_offset) lexer.fail(token.line, "a second OFFSET in " + where);
      glm::dvec3 offset;
      for (int k = 0; k < 3; ++k) offset[k] = expectNumber(lexer, "OFFSET of " + where);
      (block.end_site ? joint.end_site : joint.offset) = offset;
      block.has_offset = true;
    } else if (equalsIgnoringCase(token.text, "CHANNELS")) {
      if (block.end_site) lexer.fail(token.line, "an End Site has no CHANNELS (in " + where + ")");
      if (block.has_channels) lexer.fail(token.line, "a second CHANNELS in " + where);
      const Token count_token = lexer.next();
      int count = -1;
      const char* end = count_token.text.data() + count_token.text.size();
      const auto result = std::from_chars(count_token.text.data(), end, count);
      if (result.ec != std::errc() || result.ptr != end || count < 0 || count > 6)
        lexer.fail(count_token.line,
                   "CHANNELS needs a count from 0 to 6, found " +
                       (count_token.text.empty() ? std::string("the end of the file") : quoted(count_token.text)) +
                       " in " + where);
      for (int k = 0; k < count; ++k) {
        const Token name = lexer.next();
        BvhChannel channel;
        if (!channelFromName(name.text, channel))
          lexer.fail(name.line, "CHANNELS " + std::to_string(count) + " in " + where + " lists " + std::to_string(k) +
                                    " channel names, then " +
                                    (name.text.empty() ? std::string("the file ends") : quoted(name.text)));
        if (std::find(joint.channels.begin(), joint.channels.end(), channel) != joint.channels.end())
          lexer.fail(name.line, "channel " + quoted(name.text) + " listed twice in " + where);
        joint.channels.push_back(channel);
      }
      block.has_channels = true;
    } else if (equalsIgnoringCase(token.text, "JOINT")) {
      if (block.end_site) lexer.fail(token.line, "a JOINT inside " + where);
      addJoint(block.joint, token.line);
    } else if (equalsIgnoringCase(token.text, "End")) {
      const Token site = lexer.next();
      if (!equalsIgnoringCase(site.text, "Site"))
        lexer.fail(site.line, "expected 'End Site', found 'End' " + quoted(site.text));
      if (block.end_site) lexer.fail(token.line, "an End Site inside " + where);
      if (joint.has_end_site) lexer.fail(token.line, "a second End Site in " + where);
      joint.has_end_site = true;
      expectOpenBrace(lexer, "End Site");
      open.push_back(Block{block.joint, true, false, false, token.line});
    } else if (token.text == "}") {
      if (!block.has_offset) lexer.fail(token.line, where + " (line " + std::to_string(block.line) + ") has no OFFSET");
      open.pop_back();
    } else if (equalsIgnoringCase(token.text, "ROOT")) {
      lexer.fail(token.line, "a ROOT inside " + where + " (one skeleton per file is supported)");
    } else if (equalsIgnoringCase(token.text, "MOTION")) {
      lexer.fail(token.line,
                 "MOTION inside " + where + " (opened on line " + std::to_string(block.line) + "): a '}' is missing");
    } else {
      BvhChannel channel;
      if (channelFromName(token.text, channel))
        lexer.fail(token.line, "channel name " + quoted(token.text) + " after the CHANNELS list of " + where +
                                   ": the count is too small");
      lexer.fail(token.line, "unexpected " + quoted(token.text) + " in " + where +
                                 "; expected OFFSET, CHANNELS, JOINT, End Site or '}'");
    }
  }

  int column = 0;
  for (BvhJoint& joint : bvh.joints) {
    joint.first_channel = column;
    column += static_cast<int>(joint.channels.size());
  }
  bvh.num_channels = column;
}

void parseMotion(Lexer& lexer, Bvh& bvh) {
  Token token = lexer.next();
  if (equalsIgnoringCase(token.text, "ROOT"))
    lexer.fail(token.line, "a second ROOT (one skeleton per file is supported)");
  if (!equalsIgnoringCase(token.text, "MOTION"))
    lexer.fail(token.line, "expected MOTION after the hierarchy, found " +
                               (token.text.empty() ? std::string("the end of the file") : quoted(token.text)));
  if (bvh.num_channels == 0) lexer.fail(token.line, "the skeleton has no channels, so there is no motion");

  const Token frames_token = expectLabelledValue(lexer, lexer.next(), "Frames", "'Frames:'");
  long long frames = -1;
  {
    const char* end = frames_token.text.data() + frames_token.text.size();
    const auto result = std::from_chars(frames_token.text.data(), end, frames);
    if (result.ec == std::errc::result_out_of_range ||
        (result.ec == std::errc() && result.ptr == end && frames > kMaxBvhFrames))
      lexer.fail(frames_token.line, "Frames: " + std::string(frames_token.text) + " is more than the " +
                                        std::to_string(kMaxBvhFrames) + " frames accepted");
    if (result.ec != std::errc() || result.ptr != end || frames < 0)
      lexer.fail(frames_token.line, "Frames needs a whole number, found " + quoted(frames_token.text));
    if (frames == 0) lexer.fail(frames_token.line, "Frames: 0, a motion without frames");
  }

  Token label = lexer.next();
  if (!equalsIgnoringCase(label.text, "Frame"))
    lexer.fail(label.line, "expected 'Frame Time:', found " +
                               (label.text.empty() ? std::string("the end of the file") : quoted(label.text)));
  const Token time_token = expectLabelledValue(lexer, lexer.next(), "Time", "'Frame Time:'");
  double frame_time;
  if (!parseNumber(time_token.text, frame_time) || frame_time < 1e-6 || frame_time > 60.0)
    lexer.fail(time_token.line,
               "Frame Time needs a number of seconds between 1e-6 and 60, found " + quoted(time_token.text));
  if (!lexer.atEndOfLine()) lexer.fail(time_token.line, "unexpected text after the Frame Time");

  bvh.num_frames = static_cast<int>(frames);
  bvh.frame_time = frame_time;

  // Reserve for what the file can hold, not for what its header claims.
  const std::size_t channels = static_cast<std::size_t>(bvh.num_channels);
  const std::size_t remaining = lexer.text().size() - lexer.position();
  const std::size_t rows_possible = remaining / (2 * channels) + 1;
  bvh.values.reserve(std::min<std::size_t>(rows_possible, static_cast<std::size_t>(frames) + 1) * channels);

  std::string_view line;
  int line_number = 0;
  int rows = 0;
  while (lexer.nextLine(line, line_number)) {
    std::size_t p = 0;
    while (p < line.size() && (isBlank(line[p]) || line[p] == '\r')) ++p;
    if (p == line.size()) continue;  // blank lines, usually at the end
    if (rows == bvh.num_frames + 1)
      lexer.fail(line_number, "more data rows than 'Frames: " + std::to_string(bvh.num_frames) + "'");
    int count = 0;
    while (p < line.size()) {
      std::size_t q = p;
      while (q < line.size() && !isBlank(line[q])) ++q;
      const std::string_view word = line.substr(p, q - p);
      if (count == bvh.num_channels)
        lexer.fail(line_number, "frame " + std::to_string(rows + 1) + " has more than the " +
                                    std::to_string(bvh.num_channels) + " values the hierarchy's channels need");
      double value;
      const auto where = [&] {
        return "(frame " + std::to_string(rows + 1) + ", value " + std::to_string(count + 1) + ")";
      };
      if (!parseNumber(word, value)) lexer.fail(line_number, quoted(word) + " is not a finite number " + where());
      // Values are kept as float; nothing a skeleton moves by comes near its range.
      if (std::fabs(value) > 1e30) lexer.fail(line_number, quoted(word) + " is out of range " + where());
      bvh.values.push_back(static_cast<float>(value));
      ++count;
      p = q;
      while (p < line.size() && isBlank(line[p])) ++p;
    }
    if (count < bvh.num_channels)
      lexer.fail(line_number, "frame " + std::to_string(rows + 1) + " has " + std::to_string(count) +
                                  " values; the "
                                  "hierarchy's channels need " +
                                  std::to_string(bvh.num_channels));
    ++rows;
  }
  if (rows < bvh.num_frames)
    lexer.fail(lexer.line(), "the file ends after " + std::to_string(rows) + " of the " +
                                 std::to_string(bvh.num_frames) + " frames of 'Frames:' (truncated?)");
  if (rows == bvh.num_frames + 1) {
    bvh.values.resize(static_cast<std::size_t>(bvh.num_frames) * channels);
    bvh.warnings.push_back("one data row more than 'Frames: " + std::to_string(bvh.num_frames) +
                           "'; the last row was dropped");
  }
}

}  // namespace

MotionError::MotionError(const std::string& file, int line, const std::string& message)
    : std::runtime_error(formatMessage(file, line, message)), file_(file), line_(line) {}

double millimetresPerUnit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMillimetre:
      return 1.0;
    case LengthUnit::kCentimetre:
      return 10.0;
    case LengthUnit::kMetre:
      return 1000.0;
    case LengthUnit::kInch:
      return 25.4;
    case LengthUnit::kCmuAsf:
      return 25.4 / 0.45;
    case LengthUnit::kAuto:
      break;
  }
  return 0.0;
}

const char* lengthUnitName(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMillimetre:
      return "mm";
    case LengthUnit::kCentimetre:
      return "cm";
    case LengthUnit::kMetre:
      return "m";
    case LengthUnit::kInch:
      return "in";
    case LengthUnit::kCmuAsf:
      return "cmu-asf";
    case LengthUnit::kAuto:
      break;
  }
  return "auto";
}

LengthUnit detectLengthUnit(double rest_extent) {
  // Closest on a log scale to a reference human of 1.6 m (see the header for the boundaries).
  static constexpr double kReferenceMm = 1600.0;
  static constexpr LengthUnit kCandidates[] = {LengthUnit::kMetre, LengthUnit::kCmuAsf, LengthUnit::kInch,
                                               LengthUnit::kCentimetre, LengthUnit::kMillimetre};
  LengthUnit best = LengthUnit::kCentimetre;
  double best_distance = std::numeric_limits<double>::infinity();
  if (!(rest_extent > 0.0)) return best;  // a skeleton of one point: any unit will do
  for (const LengthUnit unit : kCandidates) {
    const double distance = std::fabs(std::log(rest_extent * millimetresPerUnit(unit) / kReferenceMm));
    if (distance < best_distance) {
      best_distance = distance;
      best = unit;
    }
  }
  return best;
}

int Bvh::findJoint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

Bvh parseBvh(std::string_view text, const std::string& name, const BvhOptions& options) {
  Bvh bvh;
  bvh.path = name;
  Lexer lexer(text, name);
  parseHierarchy(lexer, bvh);
  parseMotion(lexer, bvh);

  const BvhTransforms rest = bvhRestTransforms(bvh);
  glm::dvec3 low(std::numeric_limits<double>::infinity()), high(-std::numeric_limits<double>::infinity());
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    low = glm::min(low, glm::min(rest.positions[j], rest.end_sites[j]));
    high = glm::max(high, glm::max(rest.positions[j], rest.end_sites[j]));
  }
  const glm::dvec3 size = high - low;
  bvh.rest_extent = std::max({size.x, size.y, size.z});
  bvh.unit = options.unit == LengthUnit::kAuto ? detectLengthUnit(bvh.rest_extent) : options.unit;
  return bvh;
}

Bvh readBvh(const std::string& path, const BvhOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MotionError(path, 0, "cannot open the BVH file");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw MotionError(path, 0, "cannot read the BVH file");
  return parseBvh(content.str(), path, options);
}

namespace {

glm::dquat channelRotation(BvhChannel channel, double degrees) {
  const double half = glm::radians(degrees) * 0.5;
  const double s = std::sin(half), c = std::cos(half);
  switch (channel) {
    case BvhChannel::kXrotation:
      return glm::dquat(c, s, 0.0, 0.0);
    case BvhChannel::kYrotation:
      return glm::dquat(c, 0.0, s, 0.0);
    case BvhChannel::kZrotation:
      return glm::dquat(c, 0.0, 0.0, s);
    default:
      break;
  }
  return glm::dquat(1.0, 0.0, 0.0, 0.0);
}

BvhTransforms transforms(const Bvh& bvh, const float* row) {
  const std::size_t n = bvh.joints.size();
  BvhTransforms out;
  out.positions.resize(n);
  out.rotations.resize(n);
  out.end_sites.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const BvhJoint& joint = bvh.joints[j];
    glm::dvec3 translation = joint.offset;
    glm::dquat rotation(1.0, 0.0, 0.0, 0.0);
    if (row) {
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const double value = row[joint.first_channel + k];
        switch (joint.channels[k]) {
          case BvhChannel::kXposition:
            translation.x = value;
            break;
          case BvhChannel::kYposition:
            translation.y = value;
            break;
          case BvhChannel::kZposition:
            translation.z = value;
            break;
          default:
            rotation = rotation * channelRotation(joint.channels[k], value);
            break;
        }
      }
    }
    if (joint.parent < 0) {
      out.positions[j] = translation;
      out.rotations[j] = rotation;
    } else {
      const glm::dquat& parent_rotation = out.rotations[joint.parent];
      out.positions[j] = out.positions[joint.parent] + parent_rotation * translation;
      out.rotations[j] = glm::normalize(parent_rotation * rotation);
    }
    out.end_sites[j] = joint.has_end_site ? out.positions[j] + out.rotations[j] * joint.end_site : out.positions[j];
  }
  return out;
}

}  // namespace

BvhTransforms bvhForwardKinematics(const Bvh& bvh, int frame) {
  if (frame < 0 || frame >= bvh.num_frames)
    throw std::out_of_range("bvhForwardKinematics: frame " + std::to_string(frame) + " of " +
                            std::to_string(bvh.num_frames));
  return transforms(bvh, bvh.frame(frame));
}

BvhTransforms bvhRestTransforms(const Bvh& bvh) { return transforms(bvh, nullptr); }

}  // namespace mocap

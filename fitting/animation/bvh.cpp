#include "fitting/animation/bvh.h"

#include <charconv>
#include <cmath>
#include <unordered_set>

#include "core/fs.h"

namespace station::animation {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

// from_chars rejects a leading '+', which some exporters write.
bool parseDouble(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && end == token.data() + token.size();
}

bool parseCount(std::string_view token, std::size_t& out) {
  if (token.empty()) return false;
  unsigned long long v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || end != token.data() + token.size()) return false;
  out = static_cast<std::size_t>(v);
  return true;
}

std::optional<BvhChannel> parseChannel(std::string_view t) {
  if (t.size() != 9) return std::nullopt;
  // Case-insensitive on the axis letter and the word: some exporters write "xrotation" or "XROTATION".
  auto lower = [](char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c); };
  std::string s(t);
  for (char& c : s)
    c = lower(c);
  if (s == "xposition") return BvhChannel::kXposition;
  if (s == "yposition") return BvhChannel::kYposition;
  if (s == "zposition") return BvhChannel::kZposition;
  if (s == "xrotation") return BvhChannel::kXrotation;
  if (s == "yrotation") return BvhChannel::kYrotation;
  if (s == "zrotation") return BvhChannel::kZrotation;
  return std::nullopt;
}

struct Token {
  std::string_view text;
  std::size_t line = 0;
};

// Whitespace tokeniser over the whole text that keeps line numbers; the motion block is read by lines.
class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  // The next token, or an empty token at the end of the text.
  Token next() {
    skipSpace();
    Token t;
    t.line = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !isSpace(text_[pos_]) && text_[pos_] != '\n')
      ++pos_;
    t.text = text_.substr(start, pos_ - start);
    return t;
  }
  Token peek() {
    const std::size_t pos = pos_, line = line_;
    Token t = next();
    pos_ = pos;
    line_ = line;
    return t;
  }
  // The rest of the current line, trimmed (joint names may contain spaces).
  Token restOfLine() {
    while (pos_ < text_.size() && isSpace(text_[pos_]))
      ++pos_;
    Token t;
    t.line = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n')
      ++pos_;
    std::string_view s = text_.substr(start, pos_ - start);
    while (!s.empty() && isSpace(s.back()))
      s.remove_suffix(1);
    t.text = s;
    return t;
  }
  // Moves to the start of the next line (after the current line's newline).
  void skipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n')
      ++pos_;
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
  }
  bool atLineStart() const { return pos_ == 0 || text_[pos_ - 1] == '\n'; }
  bool done() const { return pos_ >= text_.size(); }
  std::size_t line() const { return line_; }
  std::size_t remainingBytes() const { return text_.size() - pos_; }
  // The current line from the current position (not consumed).
  std::string_view currentLine() const {
    std::size_t end = pos_;
    while (end < text_.size() && text_[end] != '\n')
      ++end;
    return text_.substr(pos_, end - pos_);
  }

 private:
  void skipSpace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (isSpace(c)) {
        ++pos_;
      } else {
        break;
      }
    }
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& name, const BvhLimits& limits)
      : lex_(text), name_(name), limits_(limits) {}

  Result<Bvh> parse() {
    Bvh bvh;
    bvh.name = name_;
    Token t = lex_.next();
    if (t.text != "HIERARCHY") {
      return fail(t.line,
                  "expected HIERARCHY at the start, found '" + shorten(t.text) + "'; is this a BVH file?");
    }
    t = lex_.next();
    if (t.text != "ROOT") {
      return fail(t.line, "expected ROOT after HIERARCHY, found '" + shorten(t.text) + "'");
    }
    STATION_TRY(parseJoint(bvh, -1, t.line));
    t = lex_.next();
    if (t.text == "ROOT") {
      return fail(t.line, "a second ROOT: only one skeleton per file is supported");
    }
    if (t.text == "}") return fail(t.line, "unbalanced braces: '}' with no open block");
    if (t.text != "MOTION") {
      return fail(t.line, "expected MOTION after the hierarchy, found '" + shorten(t.text) + "'");
    }
    STATION_TRY(parseMotion(bvh));
    return bvh;
  }

 private:
  Error fail(std::size_t line, const std::string& what) const {
    return Error(ErrorCode::kParse, name_ + ":" + std::to_string(line) + ": " + what);
  }
  static std::string shorten(std::string_view s) {
    if (s.empty()) return "end of file";
    return std::string(s.substr(0, 40));
  }

  Status expect(std::string_view word, std::string_view context) {
    const Token t = lex_.next();
    if (t.text != word) {
      return fail(t.line, "expected '" + std::string(word) + "' " + std::string(context) + ", found '" +
                              shorten(t.text) + "'");
    }
    return ok();
  }

  Result<Eigen::Vector3d> parseOffset(std::string_view owner) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      const Token t = lex_.next();
      double d = 0;
      if (!parseDouble(t.text, d)) {
        return fail(t.line, "OFFSET of " + std::string(owner) + " needs 3 numbers, value " +
                                std::to_string(i + 1) + " is '" + shorten(t.text) + "'");
      }
      if (!std::isfinite(d)) return fail(t.line, "OFFSET of " + std::string(owner) + " is NaN or infinite");
      v[i] = d;
    }
    return v;
  }

  // Parses "NAME { ... }" after ROOT/JOINT; the keyword was consumed at keywordLine.
  Status parseJoint(Bvh& bvh, int parent, std::size_t keywordLine) {
    const Token nameTok = lex_.restOfLine();
    std::string_view jointName = nameTok.text;
    bool braceOnNameLine = false;
    if (jointName.size() >= 1 && jointName.back() == '{') {
      braceOnNameLine = true;
      jointName.remove_suffix(1);
      while (!jointName.empty() && isSpace(jointName.back()))
        jointName.remove_suffix(1);
    }
    if (jointName.empty()) return fail(keywordLine, "ROOT/JOINT without a name");
    if (bvh.joints.size() >= limits_.maxJoints) {
      return fail(keywordLine, "more than " + std::to_string(limits_.maxJoints) + " joints");
    }
    if (!names_.insert(std::string(jointName)).second) {
      return fail(keywordLine,
                  "duplicate joint name '" + std::string(jointName) + "': every joint needs a unique name");
    }
    if (!braceOnNameLine) STATION_TRY(expect("{", "after joint " + std::string(jointName)));
    const int index = static_cast<int>(bvh.joints.size());
    {
      BvhJoint j;
      j.name = std::string(jointName);
      j.parent = parent;
      j.line = keywordLine;
      bvh.joints.push_back(std::move(j));
    }
    bool haveOffset = false, haveChannels = false;
    for (;;) {
      const Token t = lex_.next();
      if (t.text == "OFFSET") {
        if (haveOffset) return fail(t.line, "second OFFSET in joint " + std::string(jointName));
        STATION_ASSIGN_OR_RETURN(Eigen::Vector3d off, parseOffset(jointName));
        bvh.joints[index].offset = off;
        haveOffset = true;
      } else if (t.text == "CHANNELS") {
        if (haveChannels) return fail(t.line, "second CHANNELS in joint " + std::string(jointName));
        STATION_TRY(parseChannels(bvh, index));
        haveChannels = true;
      } else if (t.text == "JOINT") {
        if (!haveChannels) {
          return fail(t.line, "joint " + std::string(jointName) +
                                  " has children but no CHANNELS line "
                                  "before them (CHANNELS is required)");
        }
        STATION_TRY(parseJoint(bvh, index, t.line));
      } else if (t.text == "End") {
        STATION_TRY(expect("Site", "after 'End'"));
        STATION_ASSIGN_OR_RETURN(Eigen::Vector3d site, parseEndSite(jointName));
        bvh.joints[index].endSites.push_back(site);
      } else if (t.text == "}") {
        if (!haveOffset) return fail(t.line, "joint " + std::string(jointName) + " has no OFFSET");
        if (!haveChannels) return fail(t.line, "joint " + std::string(jointName) + " has no CHANNELS line");
        return ok();
      } else if (t.text.empty()) {
        return fail(t.line, "unbalanced braces: the file ends inside joint " + std::string(jointName) +
                                " (opened on line " + std::to_string(keywordLine) + ")");
      } else if (t.text == "MOTION" || t.text == "ROOT") {
        return fail(t.line, "unbalanced braces: '" + std::string(t.text) + "' inside joint " +
                                std::string(jointName) + " (opened on line " + std::to_string(keywordLine) +
                                "); a '}' is missing");
      } else {
        return fail(t.line, "unexpected '" + shorten(t.text) + "' in joint " + std::string(jointName) +
                                " (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
      }
    }
  }

  Status parseChannels(Bvh& bvh, int index) {
    BvhJoint& j = bvh.joints[index];
    const Token countTok = lex_.next();
    std::size_t count = 0;
    if (!parseCount(countTok.text, count)) {
      return fail(countTok.line,
                  "CHANNELS of " + j.name + " needs a count, found '" + shorten(countTok.text) + "'");
    }
    if (count > 6) {
      return fail(countTok.line, "CHANNELS of " + j.name + " says " + std::to_string(count) +
                                     " channels; at most 6 (3 positions, 3 rotations) are possible");
    }
    unsigned seen = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const Token c = lex_.next();
      const auto channel = parseChannel(c.text);
      if (!channel) {
        return fail(c.line, "unknown channel '" + shorten(c.text) + "' in joint " + j.name +
                                " (CHANNELS says " + std::to_string(count) + "; use Xposition..Zrotation)");
      }
      const unsigned bit = 1u << static_cast<unsigned>(*channel);
      if (seen & bit) return fail(c.line, "channel " + std::string(c.text) + " repeated in joint " + j.name);
      seen |= bit;
      j.channels.push_back(*channel);
    }
    j.firstChannel = bvh.channelCount;
    bvh.channelCount += count;
    return ok();
  }

  Result<Eigen::Vector3d> parseEndSite(std::string_view owner) {
    STATION_TRY(expect("{", "after End Site of " + std::string(owner)));
    Token t = lex_.next();
    if (t.text != "OFFSET") {
      return fail(t.line,
                  "End Site of " + std::string(owner) + " needs an OFFSET, found '" + shorten(t.text) + "'");
    }
    STATION_ASSIGN_OR_RETURN(Eigen::Vector3d site, parseOffset("End Site of " + std::string(owner)));
    t = lex_.next();
    if (t.text != "}") {
      return fail(t.line, "End Site of " + std::string(owner) + " may hold only an OFFSET; found '" +
                              shorten(t.text) + "' where '}' was expected");
    }
    return site;
  }

  Status parseMotion(Bvh& bvh) {
    // "Frames: N" (also "Frames:N").
    Token t = lex_.next();
    const std::size_t framesLine = t.line;
    std::string_view countText;
    if (t.text == "Frames:") {
      countText = lex_.next().text;
    } else if (t.text.starts_with("Frames:")) {
      countText = t.text.substr(7);
    } else {
      return fail(t.line, "expected 'Frames:' after MOTION, found '" + shorten(t.text) + "'");
    }
    std::size_t frames = 0;
    if (!parseCount(countText, frames)) {
      return fail(t.line, "'Frames:' needs a non-negative whole number, found '" + shorten(countText) + "'");
    }
    if (frames > limits_.maxFrames) {
      return fail(t.line, "Frames: " + std::to_string(frames) + " is more than the limit of " +
                              std::to_string(limits_.maxFrames));
    }
    // "Frame Time: t" (also "Frame Time:t").
    t = lex_.next();
    if (t.text != "Frame")
      return fail(t.line, "expected 'Frame Time:' after Frames, found '" + shorten(t.text) + "'");
    t = lex_.next();
    std::string_view timeText;
    if (t.text == "Time:") {
      timeText = lex_.next().text;
    } else if (t.text.starts_with("Time:")) {
      timeText = t.text.substr(5);
    } else {
      return fail(t.line, "expected 'Frame Time:', found 'Frame " + shorten(t.text) + "'");
    }
    double frameTime = 0;
    if (!parseDouble(timeText, frameTime) || !std::isfinite(frameTime) || frameTime <= 0) {
      return fail(t.line,
                  "'Frame Time:' needs a positive number of seconds, found '" + shorten(timeText) + "'");
    }
    bvh.frameTimeSeconds = frameTime;
    const std::size_t channels = bvh.channelCount;
    if (channels > 0 && frames > limits_.maxValues / channels) {
      return fail(framesLine, "Frames: " + std::to_string(frames) + " x " + std::to_string(channels) +
                                  " channels is more values than the limit of " +
                                  std::to_string(limits_.maxValues));
    }
    // Every value takes at least two bytes (a digit and a separator); a count the text cannot hold is
    // rejected before anything is allocated from it.
    lex_.skipLine();
    if (channels > 0 && frames * channels > lex_.remainingBytes() / 2 + 1) {
      return fail(framesLine,
                  "Frames: " + std::to_string(frames) + " needs " + std::to_string(frames * channels) +
                      " values but the rest of the file is only " + std::to_string(lex_.remainingBytes()) +
                      " bytes: the frame count is wrong or the file is truncated");
    }
    bvh.frameCount = frames;
    bvh.values.resize(frames * channels);
    std::size_t frame = 0;
    while (!lex_.done()) {
      const std::size_t line = lex_.line();
      const std::string_view text = lex_.currentLine();
      lex_.skipLine();
      std::size_t pos = 0;
      std::size_t count = 0;
      double* out = frame < frames ? bvh.values.data() + frame * channels : nullptr;
      bool blank = true;
      while (pos < text.size()) {
        while (pos < text.size() && isSpace(text[pos]))
          ++pos;
        if (pos >= text.size()) break;
        std::size_t end = pos;
        while (end < text.size() && !isSpace(text[end]))
          ++end;
        const std::string_view token = text.substr(pos, end - pos);
        pos = end;
        blank = false;
        if (out == nullptr) {
          return fail(line, "more frame lines than 'Frames: " + std::to_string(frames) +
                                "' declares; fix the count or remove the extra lines");
        }
        double v = 0;
        if (!parseDouble(token, v)) {
          return fail(line, "frame " + std::to_string(frame) + ", value " + std::to_string(count + 1) +
                                " ('" + shorten(token) + "') is not a number");
        }
        if (!std::isfinite(v)) {
          return fail(line, "frame " + std::to_string(frame) + ", value " + std::to_string(count + 1) + " (" +
                                channelLabel(bvh, count) + ") is NaN or infinite");
        }
        if (count >= channels) {
          return fail(line, "frame " + std::to_string(frame) + " has extra values: more than the " +
                                std::to_string(channels) + " channels of the hierarchy");
        }
        out[count++] = v;
      }
      if (blank) continue;
      if (count < channels) {
        return fail(line, "frame " + std::to_string(frame) + " has " + std::to_string(count) + " values, " +
                              std::to_string(channels) + " expected (missing values from " +
                              channelLabel(bvh, count) + " on)");
      }
      ++frame;
    }
    if (frame < frames && channels > 0) {
      return fail(lex_.line(), "'Frames: " + std::to_string(frames) + "' but only " + std::to_string(frame) +
                                   " frame lines: the file is truncated or the count is wrong");
    }
    return ok();
  }

  // "joint.Xrotation" for the channel at this index within a frame.
  static std::string channelLabel(const Bvh& bvh, std::size_t channel) {
    for (const BvhJoint& j : bvh.joints) {
      if (channel >= j.firstChannel && channel < j.firstChannel + j.channels.size()) {
        return j.name + "." + bvhChannelName(j.channels[channel - j.firstChannel]);
      }
    }
    return "channel " + std::to_string(channel + 1);
  }

  Lexer lex_;
  const std::string& name_;
  const BvhLimits& limits_;
  std::unordered_set<std::string> names_;
};

}  // namespace

const char* bvhChannelName(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::kXposition:
      return "Xposition";
    case BvhChannel::kYposition:
      return "Yposition";
    case BvhChannel::kZposition:
      return "Zposition";
    case BvhChannel::kXrotation:
      return "Xrotation";
    case BvhChannel::kYrotation:
      return "Yrotation";
    case BvhChannel::kZrotation:
      return "Zrotation";
  }
  return "?";
}

std::optional<std::size_t> Bvh::findJoint(std::string_view jointName) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == jointName) return i;
  }
  return std::nullopt;
}

Result<Bvh> readBvh(std::string_view text, const std::string& name, const BvhLimits& limits) {
  Parser parser(text, name, limits);
  return parser.parse();
}

Result<Bvh> loadBvh(const std::filesystem::path& path, const BvhLimits& limits) {
  STATION_ASSIGN_OR_RETURN(std::string text, readMaybeGzip(path));
  return readBvh(text, path.string(), limits);
}

namespace {

// Elementary rotation about one axis, written out: building it through AngleAxis costs several times more.
void multiplyAxisRotation(Eigen::Matrix3d& r, int axis, double degrees) {
  const double a = degrees * kDegToRad;
  const double c = std::cos(a), s = std::sin(a);
  // r = r * R_axis(a), touching only the two columns the rotation mixes.
  const int i = (axis + 1) % 3, k = (axis + 2) % 3;
  const Eigen::Vector3d ci = r.col(i), ck = r.col(k);
  r.col(i) = c * ci + s * ck;
  r.col(k) = c * ck - s * ci;
}

}  // namespace

void bvhLocalRotationTranslation(const BvhJoint& joint, std::span<const double> frameValues,
                                 Eigen::Matrix3d& rotation, Eigen::Vector3d& translation) {
  translation = joint.offset;
  rotation.setIdentity();
  if (frameValues.empty()) return;
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    const double v = frameValues[joint.firstChannel + c];
    switch (joint.channels[c]) {
      case BvhChannel::kXposition:
        translation.x() += v;
        break;
      case BvhChannel::kYposition:
        translation.y() += v;
        break;
      case BvhChannel::kZposition:
        translation.z() += v;
        break;
      // Channel order is multiplication order from the left: R = R_first * R_second * R_third.
      case BvhChannel::kXrotation:
        multiplyAxisRotation(rotation, 0, v);
        break;
      case BvhChannel::kYrotation:
        multiplyAxisRotation(rotation, 1, v);
        break;
      case BvhChannel::kZrotation:
        multiplyAxisRotation(rotation, 2, v);
        break;
    }
  }
}

Eigen::Isometry3d bvhLocalTransform(const BvhJoint& joint, std::span<const double> frameValues) {
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  bvhLocalRotationTranslation(joint, frameValues, r, t);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = r;
  out.translation() = t;
  return out;
}

void bvhForwardKinematics(const Bvh& bvh, std::optional<std::size_t> frame,
                          std::vector<Eigen::Matrix3d>& rotations, std::vector<Eigen::Vector3d>& positions) {
  const std::size_t n = bvh.joints.size();
  rotations.resize(n);
  positions.resize(n);
  const std::span<const double> values =
      frame && *frame < bvh.frameCount ? bvh.frame(*frame) : std::span<const double>{};
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  for (std::size_t i = 0; i < n; ++i) {
    const BvhJoint& j = bvh.joints[i];
    bvhLocalRotationTranslation(j, values, r, t);
    if (j.parent < 0) {
      rotations[i] = r;
      positions[i] = t;
    } else {
      const auto p = static_cast<std::size_t>(j.parent);
      positions[i] = positions[p] + rotations[p] * t;
      rotations[i] = rotations[p] * r;
    }
  }
}

std::vector<Eigen::Isometry3d> bvhGlobalTransforms(const Bvh& bvh, std::optional<std::size_t> frame) {
  std::vector<Eigen::Matrix3d> r;
  std::vector<Eigen::Vector3d> p;
  bvhForwardKinematics(bvh, frame, r, p);
  std::vector<Eigen::Isometry3d> global(bvh.joints.size(), Eigen::Isometry3d::Identity());
  for (std::size_t i = 0; i < global.size(); ++i) {
    global[i].linear() = r[i];
    global[i].translation() = p[i];
  }
  return global;
}

}  // namespace station::animation

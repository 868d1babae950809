// BVH reader: a hand-written tokenizer with line numbers, an iterative parser of
// the hierarchy (no recursion, so deep files cannot overflow the stack) and a
// line-based reader of the motion data that checks the declared frame count
// against the bytes left before allocating.
#include "io/file_util.hpp"

#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/error.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace kcgmm {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

// A printable excerpt of a token for error messages.
using io::quoted;

// Channel values and offsets beyond this (in clip units: cm, inches, metres) are
// not motion capture: 1e300 would pose every joint at infinity.
constexpr double kMaxMagnitude = 1e7;

std::optional<double> parse_double(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double value = 0;
  auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size() || token.empty()) return std::nullopt;
  return value;
}

std::optional<BvhChannel> parse_channel(std::string_view token) {
  static constexpr std::pair<const char*, BvhChannel> names[] = {
      {"Xposition", BvhChannel::x_position}, {"Yposition", BvhChannel::y_position},
      {"Zposition", BvhChannel::z_position}, {"Xrotation", BvhChannel::x_rotation},
      {"Yrotation", BvhChannel::y_rotation}, {"Zrotation", BvhChannel::z_rotation}};
  for (const auto& [name, channel] : names)
    if (iequals(token, name)) return channel;
  return std::nullopt;
}

bool is_keyword(std::string_view token) {
  for (const char* k : {"ROOT", "JOINT", "End", "OFFSET", "CHANNELS", "MOTION", "{", "}"})
    if (iequals(token, k)) return true;
  return false;
}

struct Token {
  std::string_view text;
  int line = 0;
};

class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  // Next whitespace-separated token; empty text at end of input. Braces are
  // tokens of their own even when glued to a word ("Hips{").
  Token next() {
    skip_space();
    Token t{std::string_view(), line_};
    if (pos_ >= text_.size()) return t;
    std::size_t start = pos_;
    if (text_[pos_] == '{' || text_[pos_] == '}') {
      ++pos_;
    } else {
      while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '{' && text_[pos_] != '}') ++pos_;
    }
    t.text = text_.substr(start, pos_ - start);
    return t;
  }

  Token peek() {
    std::size_t pos = pos_;
    int line = line_;
    Token t = next();
    pos_ = pos;
    line_ = line;
    return t;
  }

  // The rest of the current line, trimmed, and the lexer moved to the line's end.
  Token rest_of_line() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    Token t{std::string_view(), line_};
    std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view s = text_.substr(start, pos_ - start);
    while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    t.text = s;
    return t;
  }

  double number(const char* what) {
    Token t = next();
    if (t.text.empty()) fail(t.line, std::string("end of file where ") + what + " was expected");
    auto v = parse_double(t.text);
    if (!v) fail(t.line, std::string(what) + ": " + quoted(t.text) + " is not a number");
    if (!std::isfinite(*v)) fail(t.line, std::string(what) + ": " + quoted(t.text) + " is not finite");
    if (std::abs(*v) > kMaxMagnitude)
      fail(t.line, std::string(what) + ": " + quoted(t.text) + " is out of range (|v| <= 1e7)");
    return *v;
  }

  // Expects `word` (case-insensitive), optionally split from a trailing ':' ("Frames :").
  void expect(std::string_view word, const char* context) {
    Token t = next();
    if (iequals(t.text, word)) return;
    if (!word.empty() && word.back() == ':' && iequals(t.text, word.substr(0, word.size() - 1)) && peek().text == ":") {
      next();
      return;
    }
    fail(t.line, "expected '" + std::string(word) + "' " + context + ", found " +
                     (t.text.empty() ? std::string("end of file") : quoted(t.text)));
  }

  [[noreturn]] void fail(int line, const std::string& reason) const { throw InputError(file_, reason, line); }

  std::size_t position() const { return pos_; }
  int line() const { return line_; }
  void skip_to_next_line(const char* after) {
    Token rest = rest_of_line();
    if (!rest.text.empty()) fail(rest.line, std::string("unexpected ") + quoted(rest.text) + " after " + after);
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
  }

 private:
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

struct OpenJoint {
  int index;
  int brace_line;
  bool has_offset = false;
  bool has_channels = false;
};

void parse_hierarchy(Lexer& lex, BvhClip& clip) {
  lex.expect("HIERARCHY", "at the start of a BVH file");
  std::vector<OpenJoint> open;
  std::unordered_map<std::string, int> name_line;

  // Registers the joint and opens its block; `brace_consumed` when the '{' was
  // already read on the keyword's line ("JOINT Hips {").
  auto open_joint = [&](BvhJoint joint, bool brace_consumed) {
    int brace_line = joint.line;
    if (!brace_consumed) {
      Token brace = lex.next();
      if (brace.text != "{")
        lex.fail(brace.line, "expected '{' after " +
                                 (joint.end_site ? std::string("End Site") : "'" + joint.name + "'") + ", found " +
                                 (brace.text.empty() ? std::string("end of file") : quoted(brace.text)));
      brace_line = brace.line;
    }
    if (!joint.end_site) {
      auto [it, inserted] = name_line.emplace(joint.name, joint.line);
      if (!inserted)
        lex.fail(joint.line,
                 "duplicate joint name '" + joint.name + "' (first at line " + std::to_string(it->second) + ")");
    }
    clip.joints.push_back(std::move(joint));
    open.push_back({static_cast<int>(clip.joints.size()) - 1, brace_line});
  };
  auto joint_name = [&](const Token& keyword) {
    Token name = lex.rest_of_line();
    std::string_view s = name.text;
    bool brace = !s.empty() && s.back() == '{';
    if (brace) {
      s.remove_suffix(1);
      while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    }
    if (s.empty()) lex.fail(keyword.line, std::string(keyword.text) + " without a name");
    if (s.find_first_of("{}") != std::string_view::npos)
      lex.fail(keyword.line, "joint name " + quoted(s) + " contains a brace");
    return std::pair<std::string, bool>(std::string(s), brace);
  };

  for (;;) {
    Token t = lex.next();
    if (t.text.empty()) {
      if (!open.empty()) {
        const BvhJoint& j = clip.joints[open.back().index];
        lex.fail(t.line, "unbalanced braces: end of file inside '" + j.name + "' opened at line " +
                             std::to_string(open.back().brace_line) + " (" + std::to_string(open.size()) +
                             " '{' not closed)");
      }
      lex.fail(t.line, clip.joints.empty() ? "no ROOT in HIERARCHY" : "missing MOTION section after the hierarchy");
    }
    if (iequals(t.text, "ROOT") || iequals(t.text, "JOINT")) {
      bool root = iequals(t.text, "ROOT");
      if (root && !open.empty())
        lex.fail(t.line, "ROOT inside '" + clip.joints[open.back().index].name + "' (unbalanced braces?)");
      if (!root && open.empty()) lex.fail(t.line, "JOINT outside any ROOT (unbalanced braces?)");
      if (!open.empty() && clip.joints[open.back().index].end_site) lex.fail(t.line, "JOINT inside an End Site");
      auto [name, brace] = joint_name(t);
      BvhJoint joint;
      joint.name = name;
      joint.parent = open.empty() ? -1 : open.back().index;
      joint.line = t.line;
      open_joint(std::move(joint), brace);
    } else if (iequals(t.text, "End")) {
      Token site = lex.next();
      if (!iequals(site.text, "Site")) lex.fail(site.line, "expected 'Site' after 'End', found " + quoted(site.text));
      if (open.empty()) lex.fail(t.line, "End Site outside any ROOT (unbalanced braces?)");
      const BvhJoint& parent = clip.joints[open.back().index];
      if (parent.end_site) lex.fail(t.line, "End Site inside an End Site");
      BvhJoint joint;
      joint.name = parent.name + "_end";
      joint.parent = open.back().index;
      joint.end_site = true;
      joint.line = t.line;
      open_joint(std::move(joint), false);
    } else if (iequals(t.text, "OFFSET")) {
      if (open.empty()) lex.fail(t.line, "OFFSET outside any joint");
      OpenJoint& o = open.back();
      if (o.has_offset) lex.fail(t.line, "second OFFSET in '" + clip.joints[o.index].name + "'");
      Vec3 offset;
      for (int k = 0; k < 3; ++k) {
        Token v = lex.peek();
        if (v.line != t.line || v.text.empty() || is_keyword(v.text))
          lex.fail(t.line, "OFFSET needs 3 numbers, found " + std::to_string(k));
        offset[k] = lex.number("OFFSET value");
      }
      Token extra = lex.peek();
      if (extra.line == t.line && !extra.text.empty() && !is_keyword(extra.text))
        lex.fail(t.line, "OFFSET needs 3 numbers, found more (" + quoted(extra.text) + ")");
      clip.joints[o.index].offset = offset;
      o.has_offset = true;
    } else if (iequals(t.text, "CHANNELS")) {
      if (open.empty()) lex.fail(t.line, "CHANNELS outside any joint");
      OpenJoint& o = open.back();
      BvhJoint& joint = clip.joints[o.index];
      if (joint.end_site) lex.fail(t.line, "CHANNELS in an End Site");
      if (o.has_channels) lex.fail(t.line, "second CHANNELS in '" + joint.name + "'");
      Token count_token = lex.next();
      int count = -1;
      auto [end, ec] =
          std::from_chars(count_token.text.data(), count_token.text.data() + count_token.text.size(), count);
      if (ec != std::errc() || end != count_token.text.data() + count_token.text.size())
        lex.fail(count_token.line, "CHANNELS count " + quoted(count_token.text) + " is not a whole number");
      if (count < 0 || count > 6)
        lex.fail(count_token.line,
                 "CHANNELS count " + std::to_string(count) + " in '" + joint.name + "' is not in 0..6");
      for (int k = 0; k < count; ++k) {
        Token name = lex.peek();
        if (name.text.empty() || is_keyword(name.text))
          lex.fail(count_token.line, "CHANNELS " + std::to_string(count) + " in '" + joint.name + "' lists only " +
                                         std::to_string(k) + " channel names");
        lex.next();
        auto channel = parse_channel(name.text);
        if (!channel)
          lex.fail(name.line, "unknown channel name " + quoted(name.text) + " in '" + joint.name +
                                  "' (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)");
        bool position = *channel == BvhChannel::x_position || *channel == BvhChannel::y_position ||
                        *channel == BvhChannel::z_position;
        if (position && std::find(joint.channels.begin(), joint.channels.end(), *channel) != joint.channels.end())
          lex.fail(name.line, "channel " + quoted(name.text) + " listed twice in '" + joint.name + "'");
        joint.channels.push_back(*channel);
      }
      Token extra = lex.peek();
      if (extra.line == count_token.line && !extra.text.empty() && !is_keyword(extra.text))
        lex.fail(extra.line, "CHANNELS " + std::to_string(count) + " in '" + joint.name +
                                 "' is followed by more names (" + quoted(extra.text) + ")");
      o.has_channels = true;
    } else if (t.text == "}") {
      if (open.empty()) lex.fail(t.line, "unbalanced braces: '}' without a matching '{'");
      const BvhJoint& joint = clip.joints[open.back().index];
      if (!open.back().has_offset)
        lex.fail(joint.line, (joint.end_site ? std::string("End Site of '") + clip.joints[joint.parent].name + "'"
                                             : "'" + joint.name + "'") +
                                 " has no OFFSET");
      open.pop_back();
    } else if (iequals(t.text, "MOTION")) {
      if (!open.empty()) {
        const BvhJoint& j = clip.joints[open.back().index];
        lex.fail(t.line, "unbalanced braces: MOTION inside '" + j.name + "' opened at line " +
                             std::to_string(open.back().brace_line) + " (" + std::to_string(open.size()) +
                             " '{' not closed)");
      }
      if (clip.joints.empty()) lex.fail(t.line, "no ROOT in HIERARCHY");
      return;
    } else if (t.text == "{") {
      lex.fail(t.line, "unexpected '{'");
    } else {
      lex.fail(t.line, "unexpected " + quoted(t.text) + " in HIERARCHY");
    }
  }
}

void parse_motion(Lexer& lex, std::string_view text, BvhClip& clip) {
  const std::size_t channels = clip.num_channels();
  lex.expect("Frames:", "after MOTION");
  Token count_token = lex.next();
  unsigned long long count = 0;
  {
    auto [end, ec] = std::from_chars(count_token.text.data(), count_token.text.data() + count_token.text.size(), count);
    if (count_token.text.empty() || end != count_token.text.data() + count_token.text.size() ||
        (ec != std::errc() && ec != std::errc::result_out_of_range))
      lex.fail(count_token.line, "Frames: " + quoted(count_token.text) + " is not a whole number");
    if (ec == std::errc::result_out_of_range) count = std::numeric_limits<unsigned long long>::max();
  }
  const int frames_line = count_token.line;
  lex.expect("Frame", "after the frame count");
  lex.expect("Time:", "after 'Frame'");
  Token time_token = lex.peek();
  clip.frame_time = lex.number("Frame Time");
  if (clip.frame_time <= 0) lex.fail(time_token.line, "Frame Time " + quoted(time_token.text) + " is not positive");
  lex.skip_to_next_line("Frame Time");

  // Each frame of C values needs at least 2C bytes ("0 ... 0\n", the last
  // newline optional), one byte per line when C = 0, so no more than
  // max_frames rows are ever reserved, whatever the header claims; a count
  // beyond that is reported as such when the frame lines run out.
  const std::size_t remaining = text.size() - lex.position();
  const std::size_t bytes_per_frame = std::max<std::size_t>(1, 2 * channels);
  const std::size_t max_frames = (remaining + 1) / bytes_per_frame;
  clip.frames.reserve(std::min<unsigned long long>(count, max_frames));

  std::size_t pos = lex.position();
  int line = lex.line();
  std::vector<double> row;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view content = text.substr(pos, eol - pos);
    std::size_t i = 0;
    row.clear();
    bool blank = true;
    while (i < content.size()) {
      while (i < content.size() && is_space(content[i])) ++i;
      if (i >= content.size()) break;
      std::size_t start = i;
      while (i < content.size() && !is_space(content[i])) ++i;
      std::string_view token = content.substr(start, i - start);
      blank = false;
      if (clip.frames.size() >= count)
        throw InputError(
            clip.file,
            "more frame lines than 'Frames: " + std::to_string(count) + "' (line " + std::to_string(frames_line) + ")",
            line);
      if (row.size() >= channels)
        throw InputError(clip.file,
                         "frame " + std::to_string(clip.frames.size()) + " has more than the " +
                             std::to_string(channels) + " values of the hierarchy's channels",
                         line);
      auto v = parse_double(token);
      if (!v)
        throw InputError(clip.file,
                         "frame " + std::to_string(clip.frames.size()) + ", value " + std::to_string(row.size() + 1) +
                             ": " + quoted(token) + " is not a number",
                         line);
      if (!std::isfinite(*v))
        throw InputError(clip.file,
                         "frame " + std::to_string(clip.frames.size()) + ", value " + std::to_string(row.size() + 1) +
                             ": " + quoted(token) + " is not finite",
                         line);
      if (std::abs(*v) > kMaxMagnitude)
        throw InputError(clip.file,
                         "frame " + std::to_string(clip.frames.size()) + ", value " + std::to_string(row.size() + 1) +
                             ": " + quoted(token) + " is out of range (|v| <= 1e7)",
                         line);
      row.push_back(*v);
    }
    if (!blank || channels == 0) {
      if (row.size() != channels)
        throw InputError(clip.file,
                         "frame " + std::to_string(clip.frames.size()) + " has " + std::to_string(row.size()) +
                             " values, expected " + std::to_string(channels) + " (one per channel)",
                         line);
      if (channels == 0 && clip.frames.size() >= count) {
        // With no channels the frame lines are blank; stop at the declared count.
        break;
      }
      clip.frames.push_back(row);
    }
    pos = eol + 1;
    ++line;
  }
  if (clip.frames.size() < count) {
    std::string reason = "truncated file: 'Frames: " + std::string(count_token.text) + "' (line " +
                         std::to_string(frames_line) + ") but only " + std::to_string(clip.frames.size()) +
                         " frame lines present (the file ends at line " + std::to_string(line - 1) + ")";
    if (count > max_frames)
      reason += "; the " + std::to_string(remaining) + " bytes after the header could hold at most " +
                std::to_string(max_frames) + " frames of " + std::to_string(channels) + " values";
    throw InputError(clip.file, reason, frames_line);
  }
}

}  // namespace

const char* channel_name(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::x_position:
      return "Xposition";
    case BvhChannel::y_position:
      return "Yposition";
    case BvhChannel::z_position:
      return "Zposition";
    case BvhChannel::x_rotation:
      return "Xrotation";
    case BvhChannel::y_rotation:
      return "Yrotation";
    case BvhChannel::z_rotation:
      return "Zrotation";
  }
  return "?";
}

std::size_t BvhClip::num_channels() const {
  std::size_t n = 0;
  for (const BvhJoint& j : joints) n += j.channels.size();
  return n;
}

std::size_t BvhClip::num_joints() const {
  return static_cast<std::size_t>(
      std::count_if(joints.begin(), joints.end(), [](const BvhJoint& j) { return !j.end_site; }));
}

int BvhClip::find_joint(const std::string& name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<int> BvhClip::children(int j) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].parent == j) out.push_back(static_cast<int>(i));
  return out;
}

BvhClip parse_bvh(std::string_view text, const std::string& file) {
  BvhClip clip;
  clip.file = file;
  Lexer lex(text, clip.file);
  parse_hierarchy(lex, clip);
  int first = 0;
  for (BvhJoint& j : clip.joints) {
    j.first_channel = first;
    first += static_cast<int>(j.channels.size());
  }
  parse_motion(lex, text, clip);
  return clip;
}

BvhClip read_bvh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open BVH file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read BVH file");
  return parse_bvh(buffer.str(), path);
}

double BvhClip::frame_rate() const {
  const double rate = 1.0 / frame_time;
  const double whole = std::round(rate);
  return std::abs(rate - whole) <= 1e-4 * rate ? whole : rate;
}

}  // namespace kcgmm

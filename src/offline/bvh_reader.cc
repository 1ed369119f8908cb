// BVH reader: one pass over the whole text held in memory.
//
// The hierarchy is read as whitespace-separated tokens (line breaks do not matter there, braces are
// tokens of their own); the motion section is read line by line, because one frame per line is how
// a wrong number of values on a frame is told apart from a value that wrapped onto the next line.
// Nothing is allocated per token: tokens are views into the text and numbers go through
// std::from_chars. Line and column are only computed when an error is raised.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_set>
#include <utility>
#include <vector>

#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"

namespace mib {

namespace {

// "1 frame", "2 frames".
std::string count_of(long long n, const char* noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

// Whitespace anywhere, and whitespace within a line (everything but '\n': a CR of a CRLF line end
// is trailing blank space of its line).
constexpr bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}
constexpr bool is_blank(char c) { return c != '\n' && is_space(c); }
constexpr bool is_brace(char c) { return c == '{' || c == '}'; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i];
    char y = b[i];
    if (x >= 'a' && x <= 'z') x = static_cast<char>(x - 'a' + 'A');
    if (y >= 'a' && y <= 'z') y = static_cast<char>(y - 'a' + 'A');
    if (x != y) return false;
  }
  return true;
}

// A token for an error message: quoted, escaped, and cut short so that a binary blob in the input
// cannot produce a megabyte-long message.
std::string describe(std::string_view token) {
  if (token.empty()) return "end of file";
  constexpr std::size_t kMaxShown = 40;
  std::string out = "\"";
  for (std::size_t i = 0; i < token.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (token.size() > kMaxShown) out += "...";
  out += '"';
  return out;
}

bool parse_channel(std::string_view name, Channel* out) {
  static constexpr std::pair<std::string_view, Channel> kChannels[] = {
      {"Xposition", Channel::kXposition}, {"Yposition", Channel::kYposition},
      {"Zposition", Channel::kZposition}, {"Xrotation", Channel::kXrotation},
      {"Yrotation", Channel::kYrotation}, {"Zrotation", Channel::kZrotation},
  };
  for (const auto& [text, channel] : kChannels) {
    if (iequals(name, text)) {
      *out = channel;
      return true;
    }
  }
  return false;
}

// Plain decimals ("-12.3456", "0", "7."), which are nearly all the numbers in real files, converted
// inline: with at most 15 significant digits and 22 decimals both the digits and the power of ten
// are exact doubles, so one division gives the correctly rounded value, bit for bit what
// std::from_chars returns (Clinger's fast path). Returns nullptr for anything else (exponents, long
// mantissas, junk), which the caller hands to std::from_chars. `end` is the end of the whole text.
inline const char* parse_plain_decimal(const char* p, const char* end, double* value) {
  static constexpr double kPowersOfTen[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                            1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                            1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const bool negative = p != end && *p == '-';
  if (negative) ++p;
  std::uint64_t mantissa = 0;
  int digits = 0;
  const char* const integer_start = p;
  while (p != end && static_cast<unsigned>(*p - '0') < 10) {
    mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
    ++p;
  }
  digits = static_cast<int>(p - integer_start);
  int decimals = 0;
  if (p != end && *p == '.') {
    ++p;
    const char* const fraction_start = p;
    while (p != end && static_cast<unsigned>(*p - '0') < 10) {
      mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
      ++p;
    }
    decimals = static_cast<int>(p - fraction_start);
    digits += decimals;
  }
  // Leading zeros count as digits here, which only sends a few exact cases to the slow path.
  if (digits == 0 || digits > 15 || decimals > 22) return nullptr;
  if (p != end && !is_space(*p)) return nullptr;  // "1e5", "1.5abc", ...
  const double magnitude = static_cast<double>(mantissa) / kPowersOfTen[decimals];
  *value = negative ? -magnitude : magnitude;
  return p;
}

// How one channel value lands in the pose, precomputed per channel so that the per-frame loop is a
// switch over small integers.
struct ChannelSlot {
  int joint;
  int axis;  // 0 = X, 1 = Y, 2 = Z
  bool rotation;
};

// q * (rotation by `angle` radians about coordinate axis `axis`), written out: the factor has only
// two non-zero components, so this is half the work of a general quaternion product. Equal to
// q * quat_from_axis_angle(axis, angle).
inline void rotate_about_axis(Quat* q, int axis, double angle) {
  const double half = 0.5 * angle;
  const double s = std::sin(half);
  const double c = std::cos(half);
  const double w = q->w();
  const double x = q->x();
  const double y = q->y();
  const double z = q->z();
  switch (axis) {
    case 0:
      *q = Quat(w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s);
      break;
    case 1:
      *q = Quat(w * c - y * s, x * c - z * s, y * c + w * s, z * c + x * s);
      break;
    default:
      *q = Quat(w * c - z * s, x * c + y * s, y * c - x * s, z * c + w * s);
      break;
  }
}

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& source_name, const BvhReadOptions& options)
      : text_(text), source_name_(source_name), options_(options) {}

  Clip parse() {
    skip_byte_order_mark();
    parse_hierarchy();
    Clip clip;
    parse_motion(&clip);
    clip.skeleton = Skeleton(std::move(joints_));
    return clip;
  }

 private:
  struct Token {
    std::string_view text;  // empty at end of input
    std::size_t pos;
  };

  [[noreturn]] void fail(std::size_t pos, std::string message) const {
    pos = std::min(pos, text_.size());
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < pos; ++i) {
      if (text_[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    throw ParseError(source_name_, line, static_cast<int>(pos - line_start) + 1,
                     std::move(message));
  }

  void skip_byte_order_mark() {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  }

  // The next header token: a brace, or a run of characters that are neither whitespace nor braces.
  Token next_token() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
    const std::size_t start = pos_;
    if (pos_ < text_.size()) {
      if (is_brace(text_[pos_])) {
        ++pos_;
      } else {
        while (pos_ < text_.size() && !is_space(text_[pos_]) && !is_brace(text_[pos_])) ++pos_;
      }
    }
    return {text_.substr(start, pos_ - start), start};
  }

  // Reads "KEYWORD:" written either as one token or as "KEYWORD" followed by ":".
  bool read_keyword_with_colon(const Token& token, std::string_view keyword) {
    if (token.text.size() == keyword.size() + 1 && token.text.back() == ':' &&
        iequals(token.text.substr(0, keyword.size()), keyword)) {
      return true;
    }
    if (!iequals(token.text, keyword)) return false;
    const std::size_t saved = pos_;
    if (next_token().text == ":") return true;
    pos_ = saved;
    return false;
  }

  // Parses a whole token as a finite double. `what` names the expected value for messages.
  double parse_number(const Token& token, const char* what = "a number") const {
    if (token.text.empty())
      fail(token.pos, std::string("expected ") + what + ", found end of file");
    double value = 0.0;
    if (!convert_number(token.text, &value)) {
      fail(token.pos, std::string("expected ") + what + ", found " + describe(token.text));
    }
    if (!std::isfinite(value)) {
      fail(token.pos, "expected a finite number, found " + describe(token.text));
    }
    return value;
  }

  // The slow path of number conversion, also used by the header: accepts a leading '+', turns
  // values too small for a double into zero, and reports values too large as infinite.
  static bool convert_number(std::string_view token, double* value) {
    std::string_view digits = token;
    if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+') {
      digits.remove_prefix(1);
    }
    const char* last = digits.data() + digits.size();
    const auto [ptr, ec] = std::from_chars(digits.data(), last, *value);
    if (ptr != last) return false;
    if (ec == std::errc::result_out_of_range) {
      // from_chars reports both overflow and underflow; strtod tells them apart.
      const std::string copy(digits);
      *value = std::strtod(copy.c_str(), nullptr);
      return true;
    }
    return ec == std::errc();
  }

  long long parse_count(const Token& token, const std::string& what) const {
    long long value = -1;
    const char* last = token.text.data() + token.text.size();
    const auto [ptr, ec] = std::from_chars(token.text.data(), last, value);
    if (token.text.empty() || ec != std::errc() || ptr != last || value < 0) {
      fail(token.pos, "expected " + what + ", found " + describe(token.text));
    }
    return value;
  }

  Vec3 parse_offset() {
    Vec3 offset;
    for (int i = 0; i < 3; ++i) offset[i] = parse_number(next_token(), "a number after OFFSET");
    return offset;
  }

  // ROOT/JOINT name: the rest of the line up to a brace, trimmed, so that names with inner spaces
  // (some exporters write them) survive.
  void begin_joint(int parent, const Token& keyword) {
    std::size_t start = pos_;
    while (start < text_.size() && is_blank(text_[start])) ++start;
    std::size_t end = start;
    while (end < text_.size() && text_[end] != '\n' && !is_brace(text_[end])) ++end;
    pos_ = end;
    while (end > start && is_space(text_[end - 1])) --end;
    const std::string_view name = text_.substr(start, end - start);
    const std::string keyword_name(keyword.text);
    if (name.empty()) fail(start, "expected a joint name after " + keyword_name);
    for (std::size_t i = 0; i < name.size(); ++i) {
      const auto c = static_cast<unsigned char>(name[i]);
      if ((c < 0x20 && c != '\t') || c == 0x7f) {
        fail(start + i, "unexpected control character in joint name " + describe(name));
      }
    }
    if (static_cast<long long>(joints_.size()) >= options_.max_joints) {
      fail(start, "too many joints (the limit is " + std::to_string(options_.max_joints) + ")");
    }
    if (!names_.insert(name).second) fail(start, "duplicate joint name " + describe(name));
    const Token brace = next_token();
    if (brace.text != "{") {
      fail(brace.pos,
           "expected '{' after " + keyword_name + " name, found " + describe(brace.text));
    }
    Joint joint;
    joint.name = std::string(name);
    joint.parent = parent;
    joints_.push_back(std::move(joint));
    open_.push_back({static_cast<int>(joints_.size()) - 1, false, false});
  }

  void parse_channels(int joint_index, const Token& keyword) {
    const long long count = parse_count(next_token(), "a channel count after CHANNELS");
    if (count > options_.max_values - total_channels_) {
      fail(keyword.pos,
           "too many channels (the limit is " + std::to_string(options_.max_values) + " values)");
    }
    Joint& joint = joints_[joint_index];
    for (long long i = 0; i < count; ++i) {
      const Token token = next_token();
      Channel channel;
      if (parse_channel(token.text, &channel)) {
        joint.channels.push_back(channel);
        continue;
      }
      if (token.text.empty() || is_structure_keyword(token.text)) {
        fail(token.pos, "expected " + std::to_string(count) +
                            " channel names after CHANNELS, found " + std::to_string(i));
      }
      fail(token.pos, "unknown channel name " + describe(token.text));
    }
    total_channels_ += count;
  }

  static bool is_structure_keyword(std::string_view token) {
    return token == "{" || token == "}" || iequals(token, "JOINT") || iequals(token, "End") ||
           iequals(token, "OFFSET") || iequals(token, "CHANNELS") || iequals(token, "ROOT") ||
           iequals(token, "MOTION");
  }

  void parse_end_site(int joint_index, const Token& keyword) {
    const Token site = next_token();
    if (!iequals(site.text, "Site")) {
      fail(site.pos, "expected \"Site\" after \"End\", found " + describe(site.text));
    }
    const std::string joint_name = describe(joints_[joint_index].name);
    if (joints_[joint_index].end_site) {
      fail(keyword.pos, "joint " + joint_name + " has more than one End Site");
    }
    Token token = next_token();
    if (token.text != "{")
      fail(token.pos, "expected '{' after End Site, found " + describe(token.text));
    token = next_token();
    if (!iequals(token.text, "OFFSET")) {
      fail(token.pos, "expected OFFSET in End Site, found " + describe(token.text));
    }
    joints_[joint_index].end_site = parse_offset();
    token = next_token();
    if (iequals(token.text, "JOINT") || iequals(token.text, "End")) {
      fail(token.pos, "End Site cannot have children, found " + describe(token.text));
    }
    if (token.text != "}") {
      fail(token.pos, "expected '}' to close End Site, found " + describe(token.text));
    }
  }

  void parse_hierarchy() {
    Token token = next_token();
    if (token.text.empty()) fail(token.pos, "empty input: expected HIERARCHY");
    if (!iequals(token.text, "HIERARCHY")) {
      fail(token.pos, "expected HIERARCHY, found " + describe(token.text));
    }
    token = next_token();
    if (!iequals(token.text, "ROOT")) {
      fail(token.pos, "expected ROOT after HIERARCHY, found " + describe(token.text));
    }
    begin_joint(-1, token);
    while (!open_.empty()) {
      OpenJoint& open = open_.back();
      const int index = open.joint;
      token = next_token();
      if (iequals(token.text, "OFFSET")) {
        if (open.has_offset) fail(token.pos, "duplicate OFFSET in joint " + joint_label(index));
        open.has_offset = true;
        joints_[index].offset = parse_offset();
      } else if (iequals(token.text, "CHANNELS")) {
        if (open.has_channels) fail(token.pos, "duplicate CHANNELS in joint " + joint_label(index));
        open.has_channels = true;
        parse_channels(index, token);
      } else if (iequals(token.text, "JOINT")) {
        begin_joint(index, token);
      } else if (iequals(token.text, "End")) {
        parse_end_site(index, token);
      } else if (token.text == "}") {
        if (!open.has_offset) {
          fail(token.pos, "expected OFFSET in joint " + joint_label(index) + " before '}'");
        }
        open_.pop_back();
      } else if (token.text.empty() || iequals(token.text, "MOTION")) {
        fail(token.pos, "expected '}' to close joint " + joint_label(index) + ", found " +
                            describe(token.text));
      } else {
        fail(token.pos, "expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint " +
                            joint_label(index) + ", found " + describe(token.text));
      }
    }
  }

  std::string joint_label(int index) const { return describe(joints_[index].name); }

  void parse_motion(Clip* clip) {
    Token token = next_token();
    if (iequals(token.text, "JOINT") || iequals(token.text, "End")) {
      fail(token.pos, std::string(token.text) + " outside a joint block");
    }
    if (token.text == "}") fail(token.pos, "unbalanced '}': no joint block is open");
    if (!iequals(token.text, "MOTION")) {
      fail(token.pos, "expected MOTION, found " + describe(token.text));
    }
    token = next_token();
    if (!read_keyword_with_colon(token, "Frames")) {
      fail(token.pos, "expected \"Frames:\" after MOTION, found " + describe(token.text));
    }
    const Token count_token = next_token();
    const long long frames = parse_count(count_token, "a frame count after \"Frames:\"");
    if (frames > options_.max_frames) {
      fail(count_token.pos, "frame count " + std::to_string(frames) + " exceeds the limit of " +
                                std::to_string(options_.max_frames));
    }
    const long long num_joints = static_cast<long long>(joints_.size());
    const long long per_frame = std::max(total_channels_, num_joints);
    if (per_frame > 0 && frames > options_.max_values / per_frame) {
      fail(count_token.pos, std::to_string(frames) + " frames of " + std::to_string(per_frame) +
                                " values exceed the limit of " +
                                std::to_string(options_.max_values) + " values");
    }
    token = next_token();
    bool has_time = iequals(token.text, "Frame");
    if (has_time) has_time = read_keyword_with_colon(next_token(), "Time");
    if (!has_time) {
      fail(token.pos,
           "expected \"Frame Time:\" after the frame count, found " + describe(token.text));
    }
    const Token time_token = next_token();
    clip->frame_time = parse_number(time_token, "a frame time after \"Frame Time:\"");
    if (!(clip->frame_time > 0.0)) {
      fail(time_token.pos, "expected a positive frame time, found " + describe(time_token.text));
    }
    skip_blanks();
    if (pos_ < text_.size() && text_[pos_] != '\n') {
      fail(pos_, "expected end of line after the frame time, found " + describe(line_token(pos_)));
    }
    if (pos_ < text_.size()) ++pos_;
    parse_frames(frames, clip);
  }

  void skip_blanks() {
    while (pos_ < text_.size() && is_blank(text_[pos_])) ++pos_;
  }

  // The run of non-whitespace characters starting at `pos`.
  std::string_view line_token(std::size_t pos) const {
    std::size_t end = pos;
    while (end < text_.size() && !is_space(text_[end])) ++end;
    return text_.substr(pos, end - pos);
  }

  bool rest_is_whitespace(std::size_t pos) const {
    for (; pos < text_.size(); ++pos) {
      if (!is_space(text_[pos])) return false;
    }
    return true;
  }

  void parse_frames(long long frames, Clip* clip) {
    const int num_joints = static_cast<int>(joints_.size());
    std::vector<ChannelSlot> slots;
    slots.reserve(static_cast<std::size_t>(total_channels_));
    for (int j = 0; j < num_joints; ++j) {
      for (const Channel c : joints_[j].channels) {
        const int code = static_cast<int>(c);  // positions X, Y, Z, then rotations X, Y, Z
        slots.push_back({j, code % 3, code >= 3});
      }
    }
    const std::size_t num_values = slots.size();
    std::vector<double> row(num_values);

    // Reserve for the frames the remaining text can hold at most (each value takes at least two
    // characters), so that a header promising more frames than the file has allocates nothing
    // absurd before the truncation is found.
    const std::size_t remaining = text_.size() - pos_;
    const std::size_t max_possible = remaining / std::max<std::size_t>(1, 2 * num_values) + 1;
    clip->frames.reserve(std::min(static_cast<std::size_t>(frames), max_possible));

    const char* const end = text_.data() + text_.size();
    for (long long f = 0; f < frames; ++f) {
      if (pos_ >= text_.size() || (num_values > 0 && frames_ran_out(pos_))) {
        fail(text_.size(),
             "expected " + count_of(frames, "frame") + ", found " + std::to_string(f));
      }
      std::size_t after_last = pos_;
      for (std::size_t v = 0; v < num_values; ++v) {
        skip_blanks();
        if (pos_ >= text_.size() || text_[pos_] == '\n') {
          fail(after_last, "expected " + std::to_string(num_values) + " channel values on frame " +
                               std::to_string(f + 1) + ", found " + std::to_string(v));
        }
        const char* first = text_.data() + pos_;
        if (const char* next = parse_plain_decimal(first, end, &row[v])) {
          pos_ = static_cast<std::size_t>(next - text_.data());
        } else {
          const auto [ptr, ec] = std::from_chars(first, end, row[v]);
          if (ec != std::errc() || (ptr != end && !is_space(*ptr)) || !std::isfinite(row[v])) {
            read_value_slowly(&row[v]);
          } else {
            pos_ = static_cast<std::size_t>(ptr - text_.data());
          }
        }
        after_last = pos_;
      }
      skip_blanks();
      if (pos_ < text_.size() && text_[pos_] != '\n') {
        std::size_t found = num_values;
        for (std::size_t p = pos_; p < text_.size() && text_[p] != '\n';) {
          if (is_space(text_[p])) {
            ++p;
            continue;
          }
          ++found;
          while (p < text_.size() && !is_space(text_[p])) ++p;
        }
        fail(pos_, "expected " + std::to_string(num_values) + " channel values on frame " +
                       std::to_string(f + 1) + ", found " + std::to_string(found));
      }
      if (pos_ < text_.size()) ++pos_;  // the '\n'
      clip->frames.push_back(make_pose(slots, row));
    }
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
    if (pos_ < text_.size()) {
      fail(pos_, "expected end of file after " + count_of(frames, "frame") + ", found " +
                     describe(line_token(pos_)));
    }
  }

  // True when the line starting at `pos` is blank and so is everything after it: the frames ran
  // out (a truncated file), as opposed to a blank line in the middle of the motion. Only a blank
  // line leads to the scan of the rest, and a blank line fails either way, so this stays linear.
  bool frames_ran_out(std::size_t pos) const {
    while (pos < text_.size() && is_blank(text_[pos])) ++pos;
    if (pos < text_.size() && text_[pos] != '\n') return false;
    return rest_is_whitespace(pos);
  }

  // A value that the fast path did not accept: find out why, or accept it after all.
  void read_value_slowly(double* value) {
    const std::string_view token = line_token(pos_);
    double parsed = 0.0;
    if (!convert_number(token, &parsed)) fail(pos_, "expected a number, found " + describe(token));
    if (!std::isfinite(parsed)) fail(pos_, "expected a finite number, found " + describe(token));
    *value = parsed;
    pos_ += token.size();
  }

  Pose make_pose(const std::vector<ChannelSlot>& slots, const std::vector<double>& row) const {
    const std::size_t num_joints = joints_.size();
    Pose pose;
    pose.rotations.assign(num_joints, Quat::Identity());
    pose.translations.resize(num_joints);
    for (std::size_t j = 0; j < num_joints; ++j) pose.translations[j] = joints_[j].offset;
    constexpr double kRadiansPerDegree = static_cast<double>(EIGEN_PI) / 180.0;
    for (std::size_t v = 0; v < slots.size(); ++v) {
      const ChannelSlot& slot = slots[v];
      if (slot.rotation) {
        rotate_about_axis(&pose.rotations[slot.joint], slot.axis, row[v] * kRadiansPerDegree);
      } else {
        pose.translations[slot.joint][slot.axis] = row[v];
      }
    }
    return pose;
  }

  struct OpenJoint {
    int joint;
    bool has_offset;
    bool has_channels;
  };

  std::string_view text_;
  const std::string& source_name_;
  const BvhReadOptions& options_;
  std::size_t pos_ = 0;
  std::vector<Joint> joints_;
  std::vector<OpenJoint> open_;  // joints whose block is open, innermost last
  std::unordered_set<std::string_view> names_;
  long long total_channels_ = 0;
};

}  // namespace

Clip parse_bvh(std::string_view text, const std::string& source_name,
               const BvhReadOptions& options) {
  return BvhParser(text, source_name, options).parse();
}

Clip read_bvh(const std::string& path, const BvhReadOptions& options) {
  const std::string text = read_file(path);
  return parse_bvh(text, path, options);
}

}  // namespace mib

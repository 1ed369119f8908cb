#include "mib/offline/keys_file.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "json_syntax_error.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"

namespace mib {
namespace {

using nlohmann::json;

// Checks of one JSON value, each failing with "FILE: PATH: expected ..., got ...".
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw Error(file_ + ": " + where + ": " + what);
  }
  [[noreturn]] void expected(const std::string& where, const std::string& what,
                             const json& got) const {
    fail(where, "expected " + what + ", got " + got.dump());
  }

  void object(const json& value, const std::string& where,
              std::initializer_list<const char*> allowed) const {
    if (!value.is_object()) expected(where, "an object", value);
    for (const auto& [key, item] : value.items()) {
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        known = known || key == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!known) fail(where, "unknown key \"" + key + "\" (expected one of " + list + ")");
    }
  }
  double number(const json& value, const std::string& where) const {
    if (!value.is_number()) expected(where, "a number", value);
    const double v = value.get<double>();
    if (!std::isfinite(v)) expected(where, "a finite number", value);
    return v;
  }
  int frame(const json& value, const std::string& where) const {
    if (!value.is_number_integer() || value.get<long long>() < 0 ||
        value.get<long long>() > 100000000) {
      expected(where, "a frame number >= 0", value);
    }
    return static_cast<int>(value.get<long long>());
  }
  std::string string(const json& value, const std::string& where) const {
    if (!value.is_string() || value.get<std::string>().empty()) {
      expected(where, "a non-empty string", value);
    }
    return value.get<std::string>();
  }
  bool boolean(const json& value, const std::string& where) const {
    if (!value.is_boolean()) expected(where, "true or false", value);
    return value.get<bool>();
  }
  // [x, z] in metres.
  void ground_point(const json& value, const std::string& where, double* x, double* z) const {
    if (!value.is_array() || value.size() != 2) expected(where, "[x, z] in metres", value);
    *x = number(value[0], where + "[0]");
    *z = number(value[1], where + "[1]");
  }
  const json& required(const json& object, const char* key, const std::string& where) const {
    if (!object.contains(key)) fail(where, std::string("missing \"") + key + "\"");
    return object[key];
  }

 private:
  std::string file_;
};

std::string resolve(const std::string& clip, const std::string& keys_path) {
  const std::filesystem::path p(clip);
  if (p.is_absolute()) return clip;
  return (std::filesystem::path(keys_path).parent_path() / p).lexically_normal().string();
}

// The line (from 1) where each element of the top-level array `member` begins in `text` (valid
// JSON): nlohmann keeps no positions, and a key's errors found later (against a model) should
// still say where the key is.
std::vector<int> array_element_lines(const std::string& text, const std::string& member) {
  std::vector<int> lines;
  int line = 1;
  int depth = 0;
  bool in_string = false;
  size_t string_start = 0;
  std::string last_key;  // the last string closed at depth 1 (a member name, or a value)
  bool in_member = false;
  bool expect_element = false;  // inside the member's array, before an element
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '\n') ++line;
    if (in_string) {
      if (ch == '\\') {
        ++i;
      } else if (ch == '"') {
        in_string = false;
        if (depth == 1) last_key = text.substr(string_start, i - string_start);
      }
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(ch))) continue;
    if (expect_element && ch != ']') {
      lines.push_back(line);
      expect_element = false;
    }
    if (ch == '"') {
      in_string = true;
      string_start = i + 1;
    } else if (ch == '{' || ch == '[') {
      if (depth == 1 && ch == '[' && last_key == member) {
        in_member = true;
        expect_element = true;
      }
      ++depth;
    } else if (ch == '}' || ch == ']') {
      --depth;
      if (depth == 1) in_member = false;
      expect_element = false;
    } else if (ch == ',' && in_member && depth == 2) {
      expect_element = true;
    }
  }
  return lines;
}

ClipFrameRef parse_pose(const Checker& c, const json& j, const std::string& where,
                        const std::string& keys_path) {
  ClipFrameRef ref;
  ref.clip = resolve(c.string(c.required(j, "clip", where), where + ".clip"), keys_path);
  ref.frame = c.frame(c.required(j, "frame", where), where + ".frame");
  if (j.contains("mirror")) ref.mirror = c.boolean(j["mirror"], where + ".mirror");
  return ref;
}

// A key's pose, pinned joints and effectors (after its placement is read).
void parse_key_constraints(const Checker& c, const json& k, const std::string& where,
                           const std::string& keys_path, KeySpec* key) {
  if (k.contains("clip") || k.contains("frame") || k.contains("mirror")) {
    key->pose = parse_pose(c, k, where, keys_path);
  } else if (!key->place) {
    c.fail(where,
           "a key without \"clip\" and \"frame\" needs \"place\" (where the character is "
           "at that time)");
  }
  if (k.contains("joints")) {
    const json& joints = k["joints"];
    if (!key->has_pose()) {
      c.fail(where + ".joints",
             "\"joints\" picks joints of the key's pose: give \"clip\" and \"frame\" too");
    }
    if (!joints.is_array()) c.expected(where + ".joints", "an array of joint names", joints);
    std::vector<std::string> names;
    for (size_t i = 0; i < joints.size(); ++i) {
      const std::string at = where + ".joints[" + std::to_string(i) + "]";
      std::string name = c.string(joints[i], at);
      if (std::find(names.begin(), names.end(), name) != names.end()) {
        c.fail(at, "joint \"" + name + "\" is listed twice");
      }
      names.push_back(std::move(name));
    }
    key->joints = std::move(names);
  }
  if (k.contains("effectors")) {
    const json& effectors = k["effectors"];
    if (!effectors.is_object()) {
      c.expected(where + ".effectors", "an object of joint names to [x, y, z] in metres",
                 effectors);
    }
    for (const auto& [name, value] : effectors.items()) {
      const std::string at = where + ".effectors." + name;
      if (!value.is_array() || value.size() != 3) c.expected(at, "[x, y, z] in metres", value);
      EffectorSpec effector;
      effector.joint = name;
      effector.x = c.number(value[0], at + "[0]");
      effector.y = c.number(value[1], at + "[1]");
      effector.z = c.number(value[2], at + "[2]");
      if (key->joints &&
          std::find(key->joints->begin(), key->joints->end(), name) != key->joints->end()) {
        c.fail(at, "\"" + name +
                       "\" is also in \"joints\": a joint is pinned to the pose or to a point, not "
                       "both");
      }
      key->effectors.push_back(std::move(effector));
    }
  }
}

}  // namespace

KeysFile parse_keys_file(const std::string& text, const std::string& path) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw json_syntax_error(text, path, e);
  } catch (const json::exception& e) {
    // A number too large for a double (1e999) is not a syntax error to nlohmann but is one here:
    // every number must be finite.
    std::string message = e.what();
    const size_t bracket = message.find("] ");
    if (bracket != std::string::npos) message = message.substr(bracket + 2);
    throw Error(path + ": invalid JSON: " + message + " (numbers must be finite)");
  }
  const Checker c(path);
  c.object(doc, "the file", {"start", "keys", "path", "path_relative", "trajectory_control"});
  KeysFile file;
  file.path = path;
  const json& start = c.required(doc, "start", "the file");
  c.object(start, "start", {"clip", "frame", "mirror"});
  file.start = parse_pose(c, start, "start", path);

  const json& keys = c.required(doc, "keys", "the file");
  if (!keys.is_array() || keys.empty()) c.expected("keys", "a non-empty array of keys", keys);
  double previous = 0.0;
  const std::vector<int> lines = array_element_lines(text, "keys");
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string where = "keys[" + std::to_string(i) + "]";
    const json& k = keys[i];
    KeySpec key;
    key.line = i < lines.size() ? lines[i] : 0;
    // A key's errors name its line.
    const Checker kc(key.line > 0 ? path + ":" + std::to_string(key.line) : path);
    kc.object(k, where,
              {"clip", "frame", "mirror", "time", "place", "style", "joints", "effectors"});
    key.time_s = kc.number(kc.required(k, "time", where), where + ".time");
    if (!(key.time_s > previous)) {
      kc.fail(where + ".time", "expected a time after " +
                                   (i == 0 ? std::string("the start (0 s)")
                                           : "keys[" + std::to_string(i - 1) + "] (" +
                                                 std::to_string(previous) + " s)") +
                                   ", got " + k["time"].dump());
    }
    previous = key.time_s;
    if (k.contains("place")) {
      const json& p = k["place"];
      kc.object(p, where + ".place", {"position", "facing", "relative"});
      Placement place;
      kc.ground_point(kc.required(p, "position", where + ".place"), where + ".place.position",
                      &place.x, &place.z);
      if (p.contains("facing")) place.facing_deg = kc.number(p["facing"], where + ".place.facing");
      if (p.contains("relative"))
        place.relative = kc.boolean(p["relative"], where + ".place.relative");
      key.place = place;
    }
    if (k.contains("style")) {
      const json& s = k["style"];
      if (s.is_string()) {
        key.style.emplace_back(kc.string(s, where + ".style"), 1.0);
      } else if (s.is_object() && !s.empty()) {
        for (const auto& [name, weight] : s.items()) {
          const double w = kc.number(weight, where + ".style." + name);
          if (w < 0.0) kc.expected(where + ".style." + name, "a weight >= 0", weight);
          key.style.emplace_back(name, w);
        }
      } else {
        kc.expected(where + ".style", "a style name or an object of style weights", s);
      }
    }
    parse_key_constraints(kc, k, where, path, &key);
    file.keys.push_back(std::move(key));
  }

  if (doc.contains("path")) {
    const json& points = doc["path"];
    if (!points.is_array() || points.size() < 2) {
      c.expected("path", "an array of at least 2 points", points);
    }
    for (size_t i = 0; i < points.size(); ++i) {
      const std::string where = "path[" + std::to_string(i) + "]";
      const json& p = points[i];
      c.object(p, where, {"time", "position", "facing"});
      PathPointSpec point;
      point.time_s = c.number(c.required(p, "time", where), where + ".time");
      if (i > 0 && !(point.time_s > file.path_points.back().time_s)) {
        c.fail(where + ".time", "path times must increase, got " + p["time"].dump());
      }
      c.ground_point(c.required(p, "position", where), where + ".position", &point.x, &point.z);
      if (p.contains("facing")) point.facing_deg = c.number(p["facing"], where + ".facing");
      file.path_points.push_back(point);
    }
  }
  if (doc.contains("path_relative")) {
    file.path_relative = c.boolean(doc["path_relative"], "path_relative");
  }
  if (doc.contains("trajectory_control")) {
    const double tau = c.number(doc["trajectory_control"], "trajectory_control");
    if (tau < 0.0 || tau > 1.0) {
      c.expected("trajectory_control", "a number in [0, 1]", doc["trajectory_control"]);
    }
    file.trajectory_control = tau;
  }
  return file;
}

KeysFile read_keys_file(const std::string& path) { return parse_keys_file(read_file(path), path); }

ClipFrameRef parse_clip_frame(const std::string& text, const std::string& option) {
  ClipFrameRef ref;
  std::string rest = text;
  const std::string mirror_suffix = ":mirror";
  if (rest.size() > mirror_suffix.size() &&
      rest.compare(rest.size() - mirror_suffix.size(), mirror_suffix.size(), mirror_suffix) == 0) {
    ref.mirror = true;
    rest.resize(rest.size() - mirror_suffix.size());
  }
  const size_t colon = rest.rfind(':');
  const auto bad = [&] {
    return Error(option + " " + text + ": expected FILE.bvh:FRAME or FILE.bvh:FRAME:mirror");
  };
  if (colon == std::string::npos || colon == 0 || colon + 1 == rest.size()) throw bad();
  const char* first = rest.data() + colon + 1;
  const char* last = rest.data() + rest.size();
  const auto [end, ec] = std::from_chars(first, last, ref.frame);
  if (ec != std::errc() || end != last || ref.frame < 0) throw bad();
  ref.clip = rest.substr(0, colon);
  return ref;
}

}  // namespace mib

#include "mib/offline/keys_file.h"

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

ClipFrameRef parse_pose(const Checker& c, const json& j, const std::string& where,
                        const std::string& keys_path) {
  ClipFrameRef ref;
  ref.clip = resolve(c.string(c.required(j, "clip", where), where + ".clip"), keys_path);
  ref.frame = c.frame(c.required(j, "frame", where), where + ".frame");
  if (j.contains("mirror")) ref.mirror = c.boolean(j["mirror"], where + ".mirror");
  return ref;
}

}  // namespace

KeysFile parse_keys_file(const std::string& text, const std::string& path) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw json_syntax_error(text, path, e);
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
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string where = "keys[" + std::to_string(i) + "]";
    const json& k = keys[i];
    c.object(k, where, {"clip", "frame", "mirror", "time", "place", "style"});
    KeySpec key;
    key.pose = parse_pose(c, k, where, path);
    key.time_s = c.number(c.required(k, "time", where), where + ".time");
    if (!(key.time_s > previous)) {
      c.fail(where + ".time", "expected a time after " +
                                  (i == 0 ? std::string("the start (0 s)")
                                          : "keys[" + std::to_string(i - 1) + "] (" +
                                                std::to_string(previous) + " s)") +
                                  ", got " + k["time"].dump());
    }
    previous = key.time_s;
    if (k.contains("place")) {
      const json& p = k["place"];
      c.object(p, where + ".place", {"position", "facing", "relative"});
      Placement place;
      c.ground_point(c.required(p, "position", where + ".place"), where + ".place.position",
                     &place.x, &place.z);
      if (p.contains("facing")) place.facing_deg = c.number(p["facing"], where + ".place.facing");
      if (p.contains("relative"))
        place.relative = c.boolean(p["relative"], where + ".place.relative");
      key.place = place;
    }
    if (k.contains("style")) {
      const json& s = k["style"];
      if (s.is_string()) {
        key.style.emplace_back(c.string(s, where + ".style"), 1.0);
      } else if (s.is_object() && !s.empty()) {
        for (const auto& [name, weight] : s.items()) {
          const double w = c.number(weight, where + ".style." + name);
          if (w < 0.0) c.expected(where + ".style." + name, "a weight >= 0", weight);
          key.style.emplace_back(name, w);
        }
      } else {
        c.expected(where + ".style", "a style name or an object of style weights", s);
      }
    }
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

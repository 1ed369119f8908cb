// Skeleton profiles as JSON: strict parsing with override semantics, stable formatting, validation.
//
// Profiles are hand-edited, so the parser is strict where a lenient one would hide mistakes:
// unknown and repeated keys are errors (a typo such as "contcts" must not silently keep the derived
// value), every value is type- and range-checked, and each message names the file, the key path
// (e.g. "contacts[2].height") and what was expected. Comments (// and /* */) are accepted because
// override files are notes as much as data.
#include "mib/offline/profile_io.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "json_syntax_error.h"
#include "mib/core/mirror.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"

namespace mib {
namespace {

using nlohmann::json;

constexpr const char* kTopKeys[] = {"name",         "root_bone",   "facing",     "contacts",
                                    "mirror_pairs", "mirror_axis", "unit_scale", "frame_rate"};
constexpr const char* kFacingKeys[] = {"method",        "left_hip",       "right_hip",
                                       "left_shoulder", "right_shoulder", "neck"};
constexpr const char* kContactKeys[] = {"bone", "end_site", "height", "velocity"};

constexpr const char* kHipsAndShoulders = "hips_and_shoulders";
constexpr const char* kNeckHips = "neck_hips";

// Levenshtein distance, for "did you mean" hints on misspelt keys and joint names.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      const size_t substitute = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitute});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The candidate closest to `name` if it is close enough to be a plausible typo, else "".
template <typename Names>
std::string closest_name(const std::string& name, const Names& candidates) {
  std::string best;
  size_t best_distance = std::max<size_t>(2, name.size() / 3) + 1;
  for (const auto& candidate : candidates) {
    const size_t distance = edit_distance(name, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

// A short rendering of a JSON value for "found ..." in messages.
std::string describe(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// Builds messages and values for one source file; every error names `source`.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw Error(source_ + ": " + quoted(path) + ": " + message);
  }
  [[noreturn]] void expected(const std::string& path, const std::string& what,
                             const json& found) const {
    fail(path, "expected " + what + ", found " + describe(found));
  }

  template <size_t N>
  void check_keys(const json& object, const std::string& path,
                  const char* const (&known)[N]) const {
    for (const auto& item : object.items()) {
      const std::string& key = item.key();
      if (std::find_if(std::begin(known), std::end(known),
                       [&](const char* k) { return key == k; }) != std::end(known)) {
        continue;
      }
      const std::string full = path.empty() ? key : path + "." + key;
      const std::string hint = closest_name(key, known);
      std::string known_list;
      for (const char* k : known) known_list += (known_list.empty() ? "" : ", ") + std::string(k);
      throw Error(source_ + ": unknown key " + quoted(full) +
                  (hint.empty() ? " (known keys: " + known_list + ")"
                                : " (did you mean " + quoted(hint) + "?)"));
    }
  }

  const json& object(const json& value, const std::string& path) const {
    if (!value.is_object()) expected(path, "an object", value);
    return value;
  }
  std::string string(const json& value, const std::string& path) const {
    if (!value.is_string()) expected(path, "a string", value);
    return value.get<std::string>();
  }
  std::string joint_name(const json& value, const std::string& path) const {
    if (!value.is_string() || value.get<std::string>().empty()) {
      expected(path, "a joint name", value);
    }
    return value.get<std::string>();
  }
  bool boolean(const json& value, const std::string& path) const {
    if (!value.is_boolean()) expected(path, "true or false", value);
    return value.get<bool>();
  }
  // A finite number; `positive` also rules out zero, otherwise negative numbers only.
  double number(const json& value, const std::string& path, bool positive) const {
    const char* what = positive ? "a positive number" : "a number >= 0";
    if (!value.is_number()) expected(path, what, value);
    const double x = value.get<double>();
    if (!std::isfinite(x) || x < 0.0 || (positive && x == 0.0)) expected(path, what, value);
    return x;
  }

 private:
  std::string source_;
};

// Rejects repeated keys during parsing (nlohmann would keep the last one silently) and keeps the
// key path of the current position so the message can name it.
class DuplicateKeyCheck {
 public:
  explicit DuplicateKeyCheck(std::string source) : source_(std::move(source)) {}

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        advance_array_index();
        frames_.push_back({event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        break;
      case json::parse_event_t::key: {
        Frame& frame = frames_.back();
        frame.key = parsed.get<std::string>();
        if (!frame.keys.insert(frame.key).second) {
          throw Error(source_ + ": duplicate key " + quoted(path()));
        }
        break;
      }
      case json::parse_event_t::value:
        advance_array_index();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool is_array;
    int next_index;
    std::string key;
    std::set<std::string> keys;
  };

  void advance_array_index() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().next_index;
  }

  std::string path() const {
    std::string result;
    for (const Frame& frame : frames_) {
      if (frame.is_array) {
        result += "[" + std::to_string(frame.next_index - 1) + "]";
      } else {
        result += (result.empty() ? "" : ".") + frame.key;
      }
    }
    return result;
  }

  std::string source_;
  std::vector<Frame> frames_;
};

void parse_facing(const Reader& reader, const json& facing, SkeletonProfile* profile) {
  reader.object(facing, "facing");
  reader.check_keys(facing, "facing", kFacingKeys);
  if (facing.contains("method")) {
    const json& value = facing["method"];
    const std::string method = value.is_string() ? value.get<std::string>() : "";
    if (method == kHipsAndShoulders) {
      profile->facing = FacingMethod::kHipsAndShoulders;
    } else if (method == kNeckHips) {
      profile->facing = FacingMethod::kNeckHips;
    } else {
      reader.expected("facing.method", quoted(kHipsAndShoulders) + " or " + quoted(kNeckHips),
                      value);
    }
  }
  const std::pair<const char*, std::string*> names[] = {
      {"left_hip", &profile->left_hip},
      {"right_hip", &profile->right_hip},
      {"left_shoulder", &profile->left_shoulder},
      {"right_shoulder", &profile->right_shoulder},
      {"neck", &profile->neck},
  };
  for (const auto& [key, field] : names) {
    if (facing.contains(key)) *field = reader.joint_name(facing[key], std::string("facing.") + key);
  }
}

// An array replaces the base list as a whole; an element that names a bone already in the base
// inherits that contact's thresholds, so {"bone": "LeftFoot", "height": 0.1} changes one value.
std::vector<ContactBone> parse_contacts(const Reader& reader, const json& contacts,
                                        const std::vector<ContactBone>& base) {
  if (!contacts.is_array()) reader.expected("contacts", "an array of contact objects", contacts);
  std::vector<ContactBone> result;
  for (size_t i = 0; i < contacts.size(); ++i) {
    const std::string path = "contacts[" + std::to_string(i) + "]";
    const json& item = contacts[i];
    if (!item.is_object()) {
      reader.expected(path, "an object such as {\"bone\": \"LeftFoot\"}", item);
    }
    reader.check_keys(item, path, kContactKeys);
    if (!item.contains("bone")) reader.fail(path, "missing key \"bone\"");
    ContactBone contact;
    contact.bone = reader.joint_name(item["bone"], path + ".bone");
    const auto inherited = std::find_if(
        base.begin(), base.end(), [&](const ContactBone& c) { return c.bone == contact.bone; });
    if (inherited != base.end()) contact = *inherited;
    if (item.contains("end_site")) {
      contact.end_site = reader.boolean(item["end_site"], path + ".end_site");
    }
    if (item.contains("height")) {
      contact.height_threshold = reader.number(item["height"], path + ".height", false);
    }
    if (item.contains("velocity")) {
      contact.velocity_threshold = reader.number(item["velocity"], path + ".velocity", true);
    }
    result.push_back(contact);
  }
  return result;
}

std::vector<std::pair<std::string, std::string>> parse_mirror_pairs(const Reader& reader,
                                                                    const json& pairs) {
  if (!pairs.is_array()) reader.expected("mirror_pairs", "an array of [left, right] pairs", pairs);
  std::vector<std::pair<std::string, std::string>> result;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const std::string path = "mirror_pairs[" + std::to_string(i) + "]";
    const json& item = pairs[i];
    if (!item.is_array() || item.size() != 2) {
      reader.expected(path, "a pair of joint names [left, right]", item);
    }
    result.emplace_back(reader.joint_name(item[0], path + "[0]"),
                        reader.joint_name(item[1], path + "[1]"));
  }
  return result;
}

int parse_mirror_axis(const Reader& reader, const json& value) {
  const std::string axis = value.is_string() ? value.get<std::string>() : "";
  if (axis == "x") return 0;
  if (axis == "z") return 2;
  // Y is up in mib, and a mirror plane must be vertical, so "y" is never meant.
  reader.expected("mirror_axis", "\"x\" or \"z\" (the normal of a vertical mirror plane)", value);
}

const char* facing_name(FacingMethod method) {
  return method == FacingMethod::kNeckHips ? kNeckHips : kHipsAndShoulders;
}

const char* axis_name(int axis) {
  switch (axis) {
    case 0:
      return "x";
    case 1:
      return "y";
    default:
      return "z";
  }
}

std::string no_joint(const Skeleton& skeleton, const std::string& path, const std::string& name) {
  if (name.empty()) return quoted(path) + ": empty; expected a joint name";
  std::vector<std::string> names;
  for (const Joint& joint : skeleton.joints()) names.push_back(joint.name);
  const std::string hint = closest_name(name, names);
  return quoted(path) + ": no joint named " + quoted(name) + " in the skeleton" +
         (hint.empty() ? "" : " (did you mean " + quoted(hint) + "?)");
}

}  // namespace

SkeletonProfile parse_profile(const std::string& text, const std::string& source_name,
                              const SkeletonProfile& base) {
  json doc;
  try {
    doc = json::parse(text, DuplicateKeyCheck(source_name), /*allow_exceptions=*/true,
                      /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    throw json_syntax_error(text, source_name, e);
  }
  if (!doc.is_object()) {
    throw Error(source_name + ": expected a JSON object {...} at the top level, found " +
                describe(doc));
  }
  const Reader reader(source_name);
  reader.check_keys(doc, "", kTopKeys);

  SkeletonProfile profile = base;
  if (doc.contains("name")) profile.name = reader.string(doc["name"], "name");
  if (doc.contains("root_bone")) {
    profile.root_bone = reader.joint_name(doc["root_bone"], "root_bone");
  }
  if (doc.contains("facing")) parse_facing(reader, doc["facing"], &profile);
  if (doc.contains("contacts")) {
    profile.contacts = parse_contacts(reader, doc["contacts"], base.contacts);
  }
  if (doc.contains("mirror_pairs")) {
    profile.mirror_pairs = parse_mirror_pairs(reader, doc["mirror_pairs"]);
  }
  if (doc.contains("mirror_axis")) {
    profile.mirror_axis = parse_mirror_axis(reader, doc["mirror_axis"]);
  }
  if (doc.contains("unit_scale")) {
    profile.unit_scale = reader.number(doc["unit_scale"], "unit_scale", true);
  }
  if (doc.contains("frame_rate")) {
    profile.frame_rate = reader.number(doc["frame_rate"], "frame_rate", true);
  }
  return profile;
}

SkeletonProfile read_profile(const std::string& path, const SkeletonProfile& base) {
  return parse_profile(read_file(path), path, base);
}

// Written by hand rather than with dump(2) so that each contact and mirror pair stays on one line
// and the key order is the documented one, which keeps shipped profiles readable and diffs small.
std::string format_profile(const SkeletonProfile& profile) {
  const auto str = [](const std::string& s) { return json(s).dump(); };
  const auto num = [](double x) { return json(x).dump(); };
  std::string out = "{\n";
  out += "  \"name\": " + str(profile.name) + ",\n";
  out += "  \"root_bone\": " + str(profile.root_bone) + ",\n";
  out += "  \"facing\": {\n";
  out += "    \"method\": " + str(facing_name(profile.facing));
  if (profile.facing == FacingMethod::kNeckHips) {
    out += ",\n    \"neck\": " + str(profile.neck) + "\n";
  } else {
    out += ",\n    \"left_hip\": " + str(profile.left_hip);
    out += ",\n    \"right_hip\": " + str(profile.right_hip);
    out += ",\n    \"left_shoulder\": " + str(profile.left_shoulder);
    out += ",\n    \"right_shoulder\": " + str(profile.right_shoulder) + "\n";
  }
  out += "  },\n";
  out += "  \"contacts\": [";
  for (size_t i = 0; i < profile.contacts.size(); ++i) {
    const ContactBone& c = profile.contacts[i];
    out += i == 0 ? "\n" : ",\n";
    out += "    {\"bone\": " + str(c.bone) + ", \"end_site\": " + (c.end_site ? "true" : "false") +
           ", \"height\": " + num(c.height_threshold) +
           ", \"velocity\": " + num(c.velocity_threshold) + "}";
  }
  out += profile.contacts.empty() ? "],\n" : "\n  ],\n";
  out += "  \"mirror_pairs\": [";
  for (size_t i = 0; i < profile.mirror_pairs.size(); ++i) {
    out += i == 0 ? "\n" : ",\n";
    out += "    [" + str(profile.mirror_pairs[i].first) + ", " +
           str(profile.mirror_pairs[i].second) + "]";
  }
  out += profile.mirror_pairs.empty() ? "],\n" : "\n  ],\n";
  out += "  \"mirror_axis\": " + str(axis_name(profile.mirror_axis)) + ",\n";
  out += "  \"unit_scale\": " + num(profile.unit_scale) + ",\n";
  // Frame rates are nearly always whole numbers; write 30 rather than 30.0.
  const bool whole =
      std::abs(profile.frame_rate) < 1e9 && profile.frame_rate == std::round(profile.frame_rate);
  out +=
      "  \"frame_rate\": " +
      (whole ? json(static_cast<long long>(profile.frame_rate)).dump() : num(profile.frame_rate)) +
      "\n";
  out += "}\n";
  return out;
}

void write_profile(const SkeletonProfile& profile, const std::string& path) {
  write_file_atomically(path, format_profile(profile));
}

std::string validate_profile(const SkeletonProfile& profile, const Skeleton& skeleton) {
  const auto missing = [&](const std::string& path, const std::string& name) {
    return skeleton.find(name) < 0 ? no_joint(skeleton, path, name) : std::string();
  };
  std::string error = missing("root_bone", profile.root_bone);
  if (!error.empty()) return error;

  if (profile.facing == FacingMethod::kHipsAndShoulders) {
    const std::pair<const char*, const std::string*> bones[] = {
        {"facing.left_hip", &profile.left_hip},
        {"facing.right_hip", &profile.right_hip},
        {"facing.left_shoulder", &profile.left_shoulder},
        {"facing.right_shoulder", &profile.right_shoulder},
    };
    for (const auto& [path, name] : bones) {
      if (!(error = missing(path, *name)).empty()) return error;
    }
    if (profile.left_hip == profile.right_hip) {
      return "\"facing.right_hip\": must differ from \"facing.left_hip\" (" + profile.left_hip +
             ")";
    }
    if (profile.left_shoulder == profile.right_shoulder) {
      return "\"facing.right_shoulder\": must differ from \"facing.left_shoulder\" (" +
             profile.left_shoulder + ")";
    }
  } else {
    if (!(error = missing("facing.neck", profile.neck)).empty()) return error;
    if (profile.neck == profile.root_bone) {
      return "\"facing.neck\": must differ from \"root_bone\" (" + profile.root_bone + ")";
    }
  }

  for (size_t i = 0; i < profile.contacts.size(); ++i) {
    const ContactBone& c = profile.contacts[i];
    const std::string path = "contacts[" + std::to_string(i) + "]";
    if (!(error = missing(path + ".bone", c.bone)).empty()) return error;
    if (c.end_site && !skeleton.joint(skeleton.find(c.bone)).end_site) {
      return quoted(path + ".end_site") + ": joint " + quoted(c.bone) + " has no end site";
    }
    if (!std::isfinite(c.height_threshold) || c.height_threshold < 0.0) {
      return quoted(path + ".height") + ": must be a number >= 0 (metres)";
    }
    if (!std::isfinite(c.velocity_threshold) || c.velocity_threshold <= 0.0) {
      return quoted(path + ".velocity") + ": must be a positive number (metres per second)";
    }
    for (size_t k = 0; k < i; ++k) {
      if (profile.contacts[k].bone == c.bone && profile.contacts[k].end_site == c.end_site) {
        return quoted(path) + ": repeats contacts[" + std::to_string(k) + "] (" + c.bone + ")";
      }
    }
  }

  for (size_t i = 0; i < profile.mirror_pairs.size(); ++i) {
    const std::string path = "mirror_pairs[" + std::to_string(i) + "]";
    if (!(error = missing(path + "[0]", profile.mirror_pairs[i].first)).empty()) return error;
    if (!(error = missing(path + "[1]", profile.mirror_pairs[i].second)).empty()) return error;
  }
  MirrorMap map;
  std::string mirror_error;
  if (!mirror_map_from_pairs(skeleton, profile.mirror_pairs, &map, &mirror_error)) {
    return "\"mirror_pairs\": " + mirror_error;
  }

  if (profile.mirror_axis != 0 && profile.mirror_axis != 2) {
    return "\"mirror_axis\": must be 0 (x) or 2 (z): the mirror plane must be vertical and Y is up";
  }
  if (!std::isfinite(profile.unit_scale) || profile.unit_scale <= 0.0) {
    return "\"unit_scale\": must be a positive number (metres per file unit)";
  }
  if (!std::isfinite(profile.frame_rate) || profile.frame_rate <= 0.0) {
    return "\"frame_rate\": must be a positive number (frames per second)";
  }
  return {};
}

}  // namespace mib

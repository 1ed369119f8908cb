#include "mib/offline/html_player.h"

#include <fmt/core.h>

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "embedded_files.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/xml_escape.h"

namespace mib {
namespace {

// Beyond this a coordinate is surely not in metres (and would not round to an int64 in mm).
constexpr double kMaxCoordinateM = 1e5;

void check_animation(const HtmlAnimation& animation, bool* with_end_sites) {
  const Skeleton& skeleton = animation.skeleton;
  if (const std::string problem = skeleton.validate(); !problem.empty()) {
    throw Error("html player: bad skeleton: " + problem);
  }
  if (!(animation.fps > 0) || !std::isfinite(animation.fps)) {
    throw Error(fmt::format("html player: fps must be positive and finite, got {}", animation.fps));
  }
  if (animation.frames.empty()) throw Error("html player: no frames");
  const int num_frames = static_cast<int>(animation.frames.size());
  const size_t num_joints = static_cast<size_t>(skeleton.num_joints());
  bool all_rotations = true;
  for (int f = 0; f < num_frames; ++f) {
    const GlobalPose& pose = animation.frames[static_cast<size_t>(f)];
    if (pose.positions.size() != num_joints) {
      throw Error(
          fmt::format("html player: frame {} has {} joint positions, the skeleton has {} joints", f,
                      pose.positions.size(), num_joints));
    }
    if (!pose.rotations.empty() && pose.rotations.size() != num_joints) {
      throw Error(
          fmt::format("html player: frame {} has {} joint rotations, the skeleton has {} joints", f,
                      pose.rotations.size(), num_joints));
    }
    all_rotations = all_rotations && !pose.rotations.empty();
    for (size_t j = 0; j < num_joints; ++j) {
      const Vec3& p = pose.positions[j];
      if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinateM) {
        throw Error(
            fmt::format("html player: frame {}, joint \"{}\": position ({}, {}, {}) is not a "
                        "finite position in "
                        "metres",
                        f, skeleton.joint(static_cast<int>(j)).name, p.x(), p.y(), p.z()));
      }
      if (!pose.rotations.empty() && !pose.rotations[j].coeffs().allFinite()) {
        throw Error(fmt::format("html player: frame {}, joint \"{}\": rotation is not finite", f,
                                skeleton.joint(static_cast<int>(j)).name));
      }
    }
  }
  if (!animation.key_labels.empty() && animation.key_labels.size() != animation.key_frames.size()) {
    throw Error(fmt::format("html player: {} key labels for {} key frames",
                            animation.key_labels.size(), animation.key_frames.size()));
  }
  for (size_t k = 0; k < animation.key_frames.size(); ++k) {
    const int frame = animation.key_frames[k];
    if (frame < 0 || frame >= num_frames) {
      throw Error(fmt::format("html player: key {} is at frame {}, outside the frames 0..{}", k + 1,
                              frame, num_frames - 1));
    }
  }
  if (animation.context_frames < 0 || animation.context_frames > num_frames) {
    throw Error(fmt::format("html player: {} context frames for {} frames",
                            animation.context_frames, num_frames));
  }
  *with_end_sites = all_rotations;
}

std::int64_t millimetres(double metres) { return std::llround(metres * 1000.0); }

// The page's data (web/player/player.js reads it): points are the joints, then the end sites.
nlohmann::json player_data(const HtmlAnimation& animation, bool with_end_sites) {
  const Skeleton& skeleton = animation.skeleton;
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<int> end_site_joints;
  for (const Joint& joint : skeleton.joints()) {
    names.push_back(joint.name);
    parents.push_back(joint.parent);
  }
  if (with_end_sites) {
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      if (!skeleton.joint(j).end_site) continue;
      names.push_back(skeleton.joint(j).name + " (end)");
      parents.push_back(j);
      end_site_joints.push_back(j);
    }
  }
  std::vector<std::int64_t> positions;
  positions.reserve(animation.frames.size() * names.size() * 3);
  const auto add = [&positions](const Vec3& p) {
    for (int axis = 0; axis < 3; ++axis) positions.push_back(millimetres(p[axis]));
  };
  for (const GlobalPose& pose : animation.frames) {
    for (const Vec3& p : pose.positions) add(p);
    for (int j : end_site_joints) add(end_site_position(skeleton, pose, j));
  }
  nlohmann::json keys = nlohmann::json::array();
  for (size_t k = 0; k < animation.key_frames.size(); ++k) {
    keys.push_back({{"frame", animation.key_frames[k]},
                    {"label", animation.key_labels.empty() ? fmt::format("key {}", k + 1)
                                                           : animation.key_labels[k]}});
  }
  return {{"title", animation.title},
          {"fps", animation.fps},
          {"frames", animation.frames.size()},
          {"names", names},
          {"parents", parents},
          {"context", animation.context_frames},
          {"keys", keys},
          {"positions", positions}};
}

// JSON that is safe inside a <script> element: '<', '>' and '&' only occur in strings there, where
// their \u escapes mean the same, so no "</script>" or "<!--" can end or bend the element.
std::string script_safe_json(const nlohmann::json& value) {
  const std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "\\u003c";
        break;
      case '>':
        out += "\\u003e";
        break;
      case '&':
        out += "\\u0026";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Fills the template's @MIB_NAME@ placeholders in one pass, so that inserted text (three.js
// included) is never searched for placeholders itself.
std::string fill_template(std::string_view page, std::string_view title, std::string_view data) {
  std::string out;
  out.reserve(page.size() + embedded::three_js().size() + embedded::motion_view_js().size() +
              embedded::player_js().size() + data.size());
  size_t at = 0;
  while (true) {
    const size_t begin = page.find("@MIB_", at);
    if (begin == std::string_view::npos) break;
    const size_t end = page.find('@', begin + 1);
    if (end == std::string_view::npos) break;
    const std::string_view name = page.substr(begin + 1, end - begin - 1);
    out.append(page.substr(at, begin - at));
    if (name == "MIB_TITLE") {
      out.append(title);
    } else if (name == "MIB_DATA") {
      out.append(data);
    } else if (name == "MIB_PLAYER_CSS") {
      out.append(embedded::player_css());
    } else if (name == "MIB_PLAYER_JS") {
      out.append(embedded::player_js());
    } else if (name == "MIB_MOTION_VIEW_JS") {
      out.append(embedded::motion_view_js());
    } else if (name == "MIB_THREE_JS") {
      out.append(embedded::three_js());
    } else {
      throw Error(fmt::format("html player: unknown placeholder @{}@ in the page template", name));
    }
    at = end + 1;
  }
  out.append(page.substr(at));
  return out;
}

}  // namespace

std::string html_player_data_json(const HtmlAnimation& animation) {
  bool with_end_sites = false;
  check_animation(animation, &with_end_sites);
  nlohmann::json data = player_data(animation, with_end_sites);
  data["title"] = animation.title.empty() ? std::string("mib motion") : animation.title;
  return script_safe_json(data);
}

std::string html_player_page(const HtmlAnimation& animation) {
  const std::string title = animation.title.empty() ? std::string("mib motion") : animation.title;
  return fill_template(embedded::player_html(), xml_escape(title),
                       html_player_data_json(animation));
}

void write_html_player(const HtmlAnimation& animation, const std::string& path) {
  std::string page;
  try {
    page = html_player_page(animation);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", path, e.what()));
  }
  write_file_atomically(path, page);
}

}  // namespace mib

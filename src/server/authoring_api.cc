#include "mib/server/authoring_api.h"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <new>
#include <nlohmann/json.hpp>

#include "mib/authoring/keys_generation.h"
#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/glb.h"
#include "mib/offline/html_player.h"
#include "mib/offline/keys_file.h"
#include "mib/server/request_checks.h"

namespace mib {
namespace {

using nlohmann::json;

// Names that are not valid UTF-8 (file names can be anything) are sent with replacement
// characters rather than failing the response.
std::string dump(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// `object` (a JSON object) with one more member whose value is JSON text already made (the motion,
// which html_player_data_json writes), without parsing it back.
std::string with_raw_member(const json& object, const char* name, const std::string& raw) {
  std::string out = dump(object);
  out.pop_back();  // the closing brace
  if (!object.empty()) out += ',';
  out += fmt::format("\"{}\":", name);
  out += raw;
  out += '}';
  return out;
}

// `value` to `decimals` places, as the nearest double to the decimal (so that it prints short).
double rounded(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

double facing_degrees(const RootTransform& root) {
  const Vec3 forward = root.forward();
  return radians_to_degrees(std::atan2(forward.x(), forward.z()));
}

// The points of the page's motion (joints, then end sites when every frame has rotations; see
// html_player.cc) that carry each contact sensor of the profile.
json contact_points(const RuntimeModel& model, const std::vector<GlobalPose>& frames) {
  const Skeleton& skeleton = model.skeleton;
  bool end_sites = true;
  for (const GlobalPose& pose : frames) end_sites = end_sites && !pose.rotations.empty();
  json points = json::array();
  for (const ContactBone& bone : model.profile.contacts) {
    const int joint = skeleton.find(bone.bone);
    int point = joint;
    if (joint >= 0 && bone.end_site && end_sites && skeleton.joint(joint).end_site) {
      point = skeleton.num_joints();
      for (int j = 0; j < joint; ++j) point += skeleton.joint(j).end_site ? 1 : 0;
    }
    points.push_back({{"name", bone.bone}, {"point", point}});
  }
  return points;
}

}  // namespace

ApiResponse api_error(int status, std::string_view message) {
  ApiResponse response;
  response.status = status;
  response.body = dump(json{{"error", message}});
  return response;
}

AuthoringApi::AuthoringApi(const RuntimeModel& model, std::string model_name, ClipRoots roots,
                           ApiLimits limits)
    : model_(model),
      model_name_(std::move(model_name)),
      roots_(std::move(roots)),
      limits_(limits),
      cache_(std::make_unique<ClipFrameCache>(model)) {}

ApiResponse AuthoringApi::handle(const ApiRequest& request) {
  try {
    return route(request);
  } catch (const Error& e) {
    return api_error(400, e.what());
  } catch (const std::bad_alloc&) {
    return api_error(500, "out of memory");
  } catch (const std::exception& e) {
    return api_error(500, fmt::format("internal error: {}", e.what()));
  }
}

ApiResponse AuthoringApi::route(const ApiRequest& request) {
  struct Route {
    const char* path;
    const char* method;
  };
  static constexpr Route kRoutes[] = {
      {"/api/info", "GET"},  {"/api/clips", "GET"},     {"/api/clip", "GET"},
      {"/api/keys", "POST"}, {"/api/generate", "POST"}, {"/api/export", "POST"},
  };
  for (const Route& r : kRoutes) {
    if (request.path != r.path) continue;
    if (request.method != r.method) {
      return api_error(405, fmt::format("{} takes {}, not {}", r.path, r.method, request.method));
    }
    if (request.body.size() > limits_.max_body_bytes) {
      return api_error(
          413, fmt::format("the request body is larger than {} bytes", limits_.max_body_bytes));
    }
    const std::string_view path = request.path;
    if (path == "/api/info") {
      QueryParams(request.query, {});
      return info();
    }
    if (path == "/api/clips") {
      QueryParams(request.query, {});
      return clips();
    }
    if (path == "/api/clip") return clip(request);
    if (path == "/api/keys") return check_keys(request);
    if (path == "/api/generate") return generate(request);
    return export_motion(request);
  }
  return api_error(
      404, fmt::format("no API route {} (docs/authoring_tool.md lists them)", request.path));
}

ApiResponse AuthoringApi::info() const {
  json contacts = json::array();
  for (const ContactBone& bone : model_.profile.contacts) contacts.push_back(bone.bone);
  const json out = {{"model",
                     {{"name", model_name_},
                      {"fps", model_.profile.frame_rate},
                      {"styles", model_.style_labels},
                      {"joints", model_.skeleton.num_joints()},
                      {"contacts", contacts}}},
                    {"data_folders", roots_.folders()},
                    {"context_frames", KeysGenerationOptions().context},
                    {"limits",
                     {{"max_body_bytes", limits_.max_body_bytes},
                      {"max_keys", limits_.max_keys},
                      {"max_path_points", limits_.max_path_points},
                      {"max_seconds", limits_.max_seconds}}}};
  ApiResponse response;
  response.body = dump(out);
  return response;
}

ApiResponse AuthoringApi::clips() const {
  const std::vector<ClipRoots::Listed> listed = roots_.list(limits_.max_clips + 1);
  json list = json::array();
  for (size_t i = 0; i < listed.size() && i < limits_.max_clips; ++i) {
    list.push_back(
        {{"clip", listed[i].name}, {"folder", listed[i].folder}, {"bytes", listed[i].bytes}});
  }
  ApiResponse response;
  response.body = dump(json{{"clips", list}, {"truncated", listed.size() > limits_.max_clips}});
  return response;
}

void AuthoringApi::make_room(const std::vector<std::string>& keys) {
  size_t added = 0;
  for (const std::string& key : keys) added += cached_.count(key) == 0 ? 1 : 0;
  if (added > 0 && cached_.size() + added > limits_.max_cached_clips) {
    cache_ = std::make_unique<ClipFrameCache>(model_);
    cached_.clear();
  }
  cached_.insert(keys.begin(), keys.end());
}

ApiResponse AuthoringApi::clip(const ApiRequest& request) {
  const QueryParams query(request.query, {"clip", "mirror"});
  const std::string& name = query.required("clip");
  ClipFrameRef ref;
  ref.clip = roots_.resolve(name, "query parameter \"clip\"");
  ref.mirror = query.boolean("mirror", false);

  std::lock_guard<std::mutex> lock(mutex_);
  make_room({ref.clip + (ref.mirror ? "#mirror" : "")});
  const ClipFrameCache::Entry& entry = cache_->get(ref, "clip");
  const MotionSequence& sequence = entry.sequence;
  HtmlAnimation animation;
  animation.title = name + (ref.mirror ? " (mirrored)" : "");
  animation.skeleton = sequence.clip.skeleton;
  animation.fps = sequence.fps();
  animation.frames = sequence.poses;
  json roots = json::array();
  for (const RootTransform& root : sequence.roots.roots) {
    roots.push_back({rounded(root.position.x(), 3), rounded(root.position.z(), 3),
                     rounded(facing_degrees(root), 2)});
  }
  const json out = {{"clip", name},
                    {"mirror", ref.mirror},
                    {"file_frames", entry.file_frames},
                    {"file_fps", entry.file_fps},
                    {"fps", sequence.fps()},
                    {"frames", sequence.num_frames()},
                    {"roots", roots}};
  ApiResponse response;
  response.body = with_raw_member(out, "motion", html_player_data_json(animation));
  return response;
}

namespace {

// A composition from a request body: parsed as a keys file named `name` (a plain file name, so
// its clip names stay relative), within the limits, its clip names kept in `names` (start first)
// and then resolved in the data folders.
KeysFile parse_plan(std::string_view body, const std::string& name, const ClipRoots& roots,
                    const ApiLimits& limits, std::vector<std::string>* names = nullptr) {
  KeysFile plan = parse_keys_file(std::string(body), name);
  if (plan.keys.size() > static_cast<size_t>(limits.max_keys)) {
    throw Error(fmt::format("{}: keys: {} keys, more than the server's limit of {}", name,
                            plan.keys.size(), limits.max_keys));
  }
  if (plan.path_points.size() > static_cast<size_t>(limits.max_path_points)) {
    throw Error(fmt::format("{}: path: {} points, more than the server's limit of {}", name,
                            plan.path_points.size(), limits.max_path_points));
  }
  const double last = plan.keys.back().time_s;
  if (last > limits.max_seconds) {
    throw Error(fmt::format("{}: keys[{}].time: {} s is beyond the server's limit of {} s", name,
                            plan.keys.size() - 1, last, limits.max_seconds));
  }
  if (names != nullptr) {
    names->push_back(plan.start.clip);
    for (const KeySpec& key : plan.keys) names->push_back(key.pose.clip);
  }
  resolve_plan_clips(roots, /*allow_absolute=*/false, &plan);
  return plan;
}

}  // namespace

ApiResponse AuthoringApi::check_keys(const ApiRequest& request) const {
  const QueryParams query(request.query, {"name"});
  const std::string name = query.file_name("name", "keys.json");
  std::vector<std::string> names;
  parse_plan(request.body, name, roots_, limits_, &names);
  // The document as sent (so fields this server does not know survive a round trip through the
  // page), with each clip name in the normal form that /api/clips lists.
  json doc = json::parse(request.body);
  doc["start"]["clip"] = names[0];
  for (size_t k = 0; k < doc["keys"].size(); ++k) {
    if (!names[k + 1].empty()) doc["keys"][k]["clip"] = names[k + 1];
  }
  ApiResponse response;
  response.body = dump(json{{"keys_file", doc}});
  return response;
}

KeysGeneration AuthoringApi::in_between(const KeysFile& plan) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> keys = {plan.start.clip + (plan.start.mirror ? "#mirror" : "")};
  for (const KeySpec& key : plan.keys) {
    keys.push_back(key.pose.clip + (key.pose.mirror ? "#mirror" : ""));
  }
  make_room(keys);
  return generate_from_keys(model_, plan, KeysGenerationOptions(), cache_.get());
}

ApiResponse AuthoringApi::generate(const ApiRequest& request) {
  const QueryParams query(request.query, {"name"});
  const std::string name = query.file_name("name", "composition");
  const auto begin = std::chrono::steady_clock::now();
  const KeysFile plan = parse_plan(request.body, name, roots_, limits_);
  const KeysGeneration generated = in_between(plan);

  HtmlAnimation animation;
  animation.title = name;
  animation.skeleton = generated.skeleton_metres;
  animation.fps = model_.profile.frame_rate;
  animation.frames = generated.world_frames;
  animation.key_frames = generated.key_frames;
  animation.key_labels = generated.key_labels;
  animation.context_frames = generated.context_frames;
  const std::string motion = html_player_data_json(animation);

  json contacts = json::array();
  for (const std::vector<float>& frame : generated.contacts) {
    json values = json::array();
    for (const float c : frame) values.push_back(rounded(c, 2));
    contacts.push_back(values);
  }
  json reach = json::array();
  for (const ReachError& r : generated.reach) {
    reach.push_back({{"position_cm", rounded(100.0 * r.position_m, 2)},
                     {"rotation_deg", rounded(radians_to_degrees(r.rotation_rad), 2)}});
  }
  const int steps = generated.generated_steps;
  const double total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  const json out = {{"frames", generated.clip.num_frames()},
                    {"fps", model_.profile.frame_rate},
                    {"context_frames", generated.context_frames},
                    {"key_frames", generated.key_frames},
                    {"generated_steps", steps},
                    {"reach", reach},
                    {"contact_points", contact_points(model_, generated.world_frames)},
                    {"contacts", contacts},
                    {"ms",
                     {{"in_betweening", rounded(1000.0 * generated.seconds, 2)},
                      {"total", rounded(total_ms, 2)}}}};
  ApiResponse response;
  response.body = with_raw_member(out, "motion", motion);
  return response;
}

ApiResponse AuthoringApi::export_motion(const ApiRequest& request) {
  const QueryParams query(request.query, {"format", "name"});
  const std::string format = query.required("format");
  if (format != "bvh" && format != "glb") {
    throw Error(
        fmt::format("query parameter \"format\": expected \"bvh\" or \"glb\", got \"{}\"", format));
  }
  const std::string name = query.file_name("name", "composition");
  const KeysFile plan = parse_plan(request.body, name, roots_, limits_);
  const KeysGeneration generated = in_between(plan);
  const std::string stem = std::filesystem::path(name).stem().string();
  ApiResponse response;
  if (format == "bvh") {
    response.content_type = "text/plain; charset=utf-8";
    response.filename = stem + ".bvh";
    response.body = format_bvh(generated.clip);
  } else {
    GlbWriteOptions options;
    options.unit_scale = model_.profile.unit_scale;
    response.content_type = "model/gltf-binary";
    response.filename = stem + ".glb";
    response.body = format_glb(generated.clip, response.filename, options);
  }
  return response;
}

}  // namespace mib

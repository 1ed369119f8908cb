#include "dataset_header_json.h"

#include <nlohmann/json.hpp>

#include "mib/offline/error.h"

namespace mib::internal {
namespace {

using nlohmann::ordered_json;

ordered_json blocks_json(const FeatureBlock* blocks, int count) {
  ordered_json list = ordered_json::array();
  for (int i = 0; i < count; ++i) {
    const FeatureBlock& b = blocks[i];
    if (!b.present()) continue;
    list.push_back({{"name", b.name},
                    {"offset", b.offset},
                    {"size", b.size()},
                    {"items", b.items},
                    {"item_size", b.item_size}});
  }
  return list;
}

class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(source_ + ": invalid dataset header: " + what);
  }
  const ordered_json& at(const ordered_json& object, const char* key) const {
    if (!object.is_object() || !object.contains(key)) fail(std::string("missing \"") + key + "\"");
    return object.at(key);
  }
  template <typename T>
  T get(const ordered_json& object, const char* key) const {
    const ordered_json& value = at(object, key);
    try {
      return value.get<T>();
    } catch (const ordered_json::exception&) {
      fail(std::string("\"") + key + "\" has the wrong type");
    }
  }
  template <typename T>
  std::vector<T> list(const ordered_json& object, const char* key, size_t expected_size) const {
    std::vector<T> values = get<std::vector<T>>(object, key);
    if (values.size() != expected_size) {
      fail(std::string("\"") + key + "\" has " + std::to_string(values.size()) +
           " entries, expected " + std::to_string(expected_size));
    }
    return values;
  }

 private:
  const std::string& source_;
};

}  // namespace

std::string format_dataset_header(const DatasetHeader& h) {
  const FeatureLayout layout(h.dims);
  ordered_json j;
  j["format"] = "mib-dataset";
  j["version"] = kDatasetFormatVersion;
  j["samples"] = h.samples;
  j["input_size"] = layout.input_size();
  j["output_size"] = layout.output_size();
  ordered_json l;
  l["joints"] = h.dims.joints;
  l["contacts"] = h.dims.contacts;
  l["phase_channels"] = h.dims.phase_channels;
  l["styles"] = h.dims.styles;
  l["goal_outputs"] = h.dims.goal_outputs;
  l["input_blocks"] = blocks_json(layout.input_blocks().data(), kInputBlockCount);
  l["output_blocks"] = blocks_json(layout.output_blocks().data(), kOutputBlockCount);
  l["input_labels"] = h.input_labels;
  l["output_labels"] = h.output_labels;
  j["layout"] = std::move(l);
  j["input_stats"] = {{"mean", h.input_mean}, {"std", h.input_std}};
  j["output_stats"] = {{"mean", h.output_mean}, {"std", h.output_std}};
  j["profile"] = h.profile;
  if (!h.profile_json.empty()) j["profile_definition"] = ordered_json::parse(h.profile_json);
  if (!h.skeleton_bvh.empty()) j["skeleton_bvh"] = h.skeleton_bvh;
  j["frame_rate"] = h.frame_rate;
  j["bones"] = h.bones;
  j["bone_joints"] = h.bone_joints;
  j["contacts"] = h.contacts;
  j["style_labels"] = h.style_labels;
  j["content_labels"] = h.content_labels;
  j["options"] = {{"split", h.build.split},
                  {"offset_min", h.build.offset_min},
                  {"offset_max", h.build.offset_max},
                  {"offset_policy", h.build.offset_policy},
                  {"seed", h.build.seed},
                  {"phases", h.build.phases},
                  {"mirror", h.build.mirror},
                  {"styles", h.build.styles},
                  {"target_velocity_dropout", h.build.target_velocity_dropout}};
  j["sources"] = h.sources;
  ordered_json sequences = ordered_json::array();
  for (const DatasetSequence& s : h.sequences) {
    sequences.push_back({{"source", s.source},
                         {"mirrored", s.mirrored},
                         {"first_sample", s.first_sample},
                         {"samples", s.samples},
                         {"frames", s.frames},
                         {"content", s.content},
                         {"style", s.style}});
  }
  j["sequences"] = std::move(sequences);
  return j.dump();
}

DatasetHeader parse_dataset_header(const std::string& text, const std::string& source) {
  const Reader r(source);
  ordered_json j;
  try {
    j = ordered_json::parse(text);
  } catch (const ordered_json::exception& e) {
    r.fail(std::string("not JSON (") + e.what() + ")");
  }
  if (r.get<std::string>(j, "format") != "mib-dataset") r.fail("\"format\" is not \"mib-dataset\"");
  DatasetHeader h;
  h.samples = r.get<long long>(j, "samples");
  if (h.samples < 0) r.fail("negative sample count");
  const ordered_json& l = r.at(j, "layout");
  h.dims.joints = r.get<int>(l, "joints");
  h.dims.contacts = r.get<int>(l, "contacts");
  h.dims.phase_channels = r.get<int>(l, "phase_channels");
  h.dims.styles = r.get<int>(l, "styles");
  h.dims.goal_outputs = r.get<bool>(l, "goal_outputs");
  if (h.dims.joints < 0 || h.dims.contacts < 0 || h.dims.phase_channels < 0 || h.dims.styles < 0) {
    r.fail("negative layout dimension");
  }
  const FeatureLayout layout(h.dims);
  const size_t in = static_cast<size_t>(layout.input_size());
  const size_t out = static_cast<size_t>(layout.output_size());
  if (r.get<long long>(j, "input_size") != layout.input_size() ||
      r.get<long long>(j, "output_size") != layout.output_size()) {
    r.fail("input_size/output_size do not match the layout's dimensions");
  }
  h.input_labels = r.list<std::string>(l, "input_labels", in);
  h.output_labels = r.list<std::string>(l, "output_labels", out);
  const ordered_json& is = r.at(j, "input_stats");
  const ordered_json& os = r.at(j, "output_stats");
  h.input_mean = r.list<float>(is, "mean", in);
  h.input_std = r.list<float>(is, "std", in);
  h.output_mean = r.list<float>(os, "mean", out);
  h.output_std = r.list<float>(os, "std", out);
  h.profile = r.get<std::string>(j, "profile");
  if (j.contains("profile_definition")) h.profile_json = j["profile_definition"].dump(2);
  if (j.contains("skeleton_bvh")) h.skeleton_bvh = r.get<std::string>(j, "skeleton_bvh");
  h.frame_rate = r.get<double>(j, "frame_rate");
  h.bones = r.list<std::string>(j, "bones", static_cast<size_t>(h.dims.joints));
  h.bone_joints = r.list<int>(j, "bone_joints", static_cast<size_t>(h.dims.joints));
  h.contacts = r.list<std::string>(j, "contacts", static_cast<size_t>(h.dims.contacts));
  h.style_labels = r.get<std::vector<std::string>>(j, "style_labels");
  if (h.dims.styles > 0 && h.style_labels.size() != static_cast<size_t>(h.dims.styles)) {
    r.fail("\"style_labels\" does not list the layout's " + std::to_string(h.dims.styles) +
           " styles");
  }
  h.content_labels = r.get<std::vector<std::string>>(j, "content_labels");
  const ordered_json& o = r.at(j, "options");
  h.build.split = r.get<std::string>(o, "split");
  h.build.offset_min = r.get<double>(o, "offset_min");
  h.build.offset_max = r.get<double>(o, "offset_max");
  h.build.offset_policy = r.get<std::string>(o, "offset_policy");
  h.build.seed = r.get<uint64_t>(o, "seed");
  h.build.phases = r.get<std::string>(o, "phases");
  h.build.mirror = r.get<bool>(o, "mirror");
  h.build.styles = r.get<bool>(o, "styles");
  if (o.contains("target_velocity_dropout")) {
    h.build.target_velocity_dropout = r.get<double>(o, "target_velocity_dropout");
  }
  h.sources = r.get<std::vector<std::string>>(j, "sources");
  const ordered_json& sequences = r.at(j, "sequences");
  if (!sequences.is_array()) r.fail("\"sequences\" is not a list");
  long long next_sample = 0;
  for (const ordered_json& s : sequences) {
    DatasetSequence seq;
    seq.source = r.get<int>(s, "source");
    seq.mirrored = r.get<bool>(s, "mirrored");
    seq.first_sample = r.get<long long>(s, "first_sample");
    seq.samples = r.get<long long>(s, "samples");
    seq.frames = r.get<int>(s, "frames");
    seq.content = r.get<int>(s, "content");
    seq.style = r.get<int>(s, "style");
    // Sequences tile the rows in order; sequence_of() relies on it.
    if (seq.first_sample != next_sample || seq.samples < 0 || seq.source < 0 ||
        seq.source >= static_cast<int>(h.sources.size()) || seq.content < -1 ||
        seq.content >= static_cast<int>(h.content_labels.size()) || seq.style < -1 ||
        seq.style >= static_cast<int>(h.style_labels.size())) {
      r.fail("sequence " + std::to_string(h.sequences.size()) + " is inconsistent");
    }
    next_sample += seq.samples;
    h.sequences.push_back(seq);
  }
  if (next_sample != h.samples) r.fail("the sequences do not cover the samples");
  return h;
}

}  // namespace mib::internal

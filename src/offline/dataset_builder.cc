#include "mib/offline/dataset_builder.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <system_error>

#include "mib/core/character_state.h"
#include "mib/core/motion_sequence.h"
#include "mib/core/training_sample.h"
#include "mib/offline/bvh.h"
#include "mib/offline/clip_labels.h"
#include "mib/offline/dataset_file.h"
#include "mib/offline/error.h"
#include "mib/offline/phase_file.h"
#include "mib/offline/profile_io.h"

namespace mib {
namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

uint64_t fnv1a64(const std::string& text) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001B3ull;
  }
  return h;
}

// [0, 1) from the top 53 bits: unlike std::uniform_real_distribution, the same on every standard
// library, so a seed gives the same file everywhere.
double unit_draw(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// What the first sequence fixes for the whole dataset.
struct DatasetShape {
  FeatureLayout layout;
  std::vector<int> bone_joints;
  std::vector<std::string> bone_names;
  std::vector<std::string> contact_names;
};

std::string phase_path(const std::string& dir, const std::string& clip, bool mirrored) {
  return (std::filesystem::path(dir) / phase_file_name(clip, mirrored)).string();
}

// The first of the clip's phase files that does not exist, or "".
std::string missing_phase_file(const std::string& dir, const std::string& clip,
                               const std::vector<bool>& variants) {
  for (const bool mirrored : variants) {
    const std::string path = phase_path(dir, clip, mirrored);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return path;
  }
  return "";
}

PhaseFile load_phases(const std::string& path, const std::string& clip,
                      const MotionSequence& sequence) {
  PhaseFile file = read_phase_file(path);
  if (file.series.num_frames() != sequence.num_frames()) {
    throw Error(path + ": has " + std::to_string(file.series.num_frames()) + " frames, but " +
                clip + " has " + std::to_string(sequence.num_frames()) + " at " +
                std::to_string(sequence.fps()) + " fps (recompute the phases)");
  }
  if (std::abs(file.series.fps - sequence.fps()) > 1e-3 * sequence.fps()) {
    throw Error(path + ": phases at " + std::to_string(file.series.fps) + " fps, the clip at " +
                std::to_string(sequence.fps()) + " fps");
  }
  if (file.mirrored != sequence.mirrored) {
    throw Error(path + ": says mirrored " + (file.mirrored ? "1" : "0") + ", expected " +
                (sequence.mirrored ? "1" : "0"));
  }
  return file;
}

// The layout and bones of the dataset, from its first sequence.
DatasetShape dataset_shape(const MotionSequence& sequence, const DatasetBuildOptions& options,
                           int phase_channels, int styles) {
  const Skeleton& skeleton = sequence.clip.skeleton;
  DatasetShape shape;
  shape.bone_joints = feature_bones(skeleton, sequence.root_bones.hips);
  for (const int j : shape.bone_joints) shape.bone_names.push_back(skeleton.joint(j).name);
  for (const ContactBone& bone : options.profile.contacts) shape.contact_names.push_back(bone.bone);
  FeatureDims dims;
  dims.joints = static_cast<int>(shape.bone_joints.size());
  dims.contacts = static_cast<int>(sequence.sensors.size());
  dims.phase_channels = phase_channels;
  dims.styles = styles;
  dims.goal_outputs = options.goal_outputs;
  shape.layout = FeatureLayout(dims);
  return shape;
}

// Every clip must have the first clip's posture bones, by name and index, and as many phase
// channels.
void check_same_shape(const DatasetShape& shape, const MotionSequence& sequence,
                      const PhaseFile* phases, const std::string& clip_path,
                      const std::string& phase_file) {
  const Skeleton& skeleton = sequence.clip.skeleton;
  const std::vector<int> bones = feature_bones(skeleton, sequence.root_bones.hips);
  for (size_t b = 0; b < std::max(bones.size(), shape.bone_joints.size()); ++b) {
    const bool same = b < bones.size() && b < shape.bone_joints.size() &&
                      bones[b] == shape.bone_joints[b] &&
                      skeleton.joint(bones[b]).name == shape.bone_names[b];
    if (!same) {
      throw Error(clip_path + ": its skeleton differs from the first clip's (posture bone " +
                  std::to_string(b) + " is \"" +
                  (b < bones.size() ? skeleton.joint(bones[b]).name : "-") + "\", expected \"" +
                  (b < shape.bone_names.size() ? shape.bone_names[b] : "-") + "\")");
    }
  }
  const int channels = phases ? phases->series.num_channels() : 0;
  if (channels != shape.layout.dims().phase_channels) {
    throw Error(phase_file + ": has " + std::to_string(channels) +
                " phase channels, the first clip's had " +
                std::to_string(shape.layout.dims().phase_channels));
  }
}

}  // namespace

double target_offset_frames(double u, int frame, int num_frames, double offset_min,
                            double offset_max) {
  const double left = static_cast<double>(num_frames - 1 - frame);
  const double high = std::min(offset_max, left);
  if (high <= offset_min) return std::min(offset_min, left);
  return offset_min + u * (high - offset_min);
}

uint64_t sequence_seed(uint64_t seed, const std::string& clip_path, bool mirrored) {
  const std::string name = std::filesystem::path(clip_path).filename().string();
  return splitmix64(splitmix64(seed) ^ fnv1a64(name) ^ (mirrored ? 0x5bd1e995ull : 0ull));
}

TargetOffsetSampler::TargetOffsetSampler(uint64_t seed, const std::string& clip_path, bool mirrored,
                                         double offset_min, double offset_max)
    : rng_(sequence_seed(seed, clip_path, mirrored)),
      offset_min_(offset_min),
      offset_max_(offset_max) {}

double TargetOffsetSampler::next(int frame, int num_frames) {
  return target_offset_frames(unit_draw(rng_), frame, num_frames, offset_min_, offset_max_);
}

namespace {

// The clip's skeleton as a BVH file with one frame, the rest pose.
std::string rest_skeleton_bvh(const Clip& clip) {
  Clip rest;
  rest.skeleton = clip.skeleton;
  rest.frame_time = clip.frame_time;
  rest.frames.push_back(rest_pose(clip.skeleton));
  return format_bvh(rest);
}

}  // namespace

DatasetBuildResult build_dataset(const DatasetBuildOptions& options, const std::string& out_path,
                                 const std::function<void(const DatasetBuildProgress&)>& progress) {
  if (!(options.target_velocity_dropout >= 0.0 && options.target_velocity_dropout <= 1.0)) {
    throw Error("the target velocity dropout must lie in [0, 1], got " +
                std::to_string(options.target_velocity_dropout));
  }
  if (!(options.offset_min > 0.0) || !(options.offset_max >= options.offset_min) ||
      !std::isfinite(options.offset_max)) {
    throw Error("the target offset range must satisfy 0 < min <= max, got " +
                std::to_string(options.offset_min) + " .. " + std::to_string(options.offset_max));
  }
  if (options.clips.empty()) throw Error("no clips to build a dataset from");
  const bool use_phases = !options.phases_dir.empty();

  // Labels first: the style one-hot's size must be known before the first row is written.
  ClipLabelCatalog catalog;
  for (const std::string& clip : options.vocabulary_clips) catalog.add_dataset_of(clip);
  std::vector<std::optional<ClipLabels>> labels;
  labels.reserve(options.clips.size());
  for (const std::string& clip : options.clips) {
    labels.push_back(catalog.read(clip));
    if (options.styles && !labels.back()) {
      std::filesystem::path label_path(clip);
      label_path.replace_extension(".json");
      throw Error(clip + ": --styles needs style labels, but there is no " +
                  label_path.filename().string() + " beside it");
    }
  }
  const std::vector<std::string> style_names =
      options.styles ? catalog.styles() : std::vector<std::string>{};

  DatasetHeader header;
  header.profile = options.profile.name;
  header.profile_json = format_profile(options.profile);
  header.frame_rate = options.profile.frame_rate;
  header.style_labels = catalog.styles();
  header.content_labels = catalog.contents();
  header.build.split = options.split;
  header.build.offset_min = options.offset_min;
  header.build.offset_max = options.offset_max;
  header.build.offset_policy = kOffsetPolicy;
  header.build.seed = options.seed;
  header.build.phases = use_phases ? options.phases_dir : "none";
  header.build.mirror = options.mirror;
  header.build.styles = options.styles;
  header.build.target_velocity_dropout = options.target_velocity_dropout;

  DatasetBuildResult result;
  std::optional<DatasetShape> shape;
  std::unique_ptr<DatasetWriter> writer;
  std::unique_ptr<TrainingSampleEncoder> encoder;
  Eigen::VectorXf x, y;
  std::vector<float> style;

  DatasetBuildProgress report;
  report.clips_total = static_cast<int>(options.clips.size());
  for (size_t c = 0; c < options.clips.size(); ++c) {
    const std::string& clip_path = options.clips[c];
    std::vector<bool> variants = {false};
    if (options.mirror) variants.push_back(true);

    // Both phase files are checked before anything is written, so a skipped clip leaves no
    // half of itself in the file.
    bool skip = false;
    const std::string missing =
        use_phases ? missing_phase_file(options.phases_dir, clip_path, variants) : "";
    if (!missing.empty()) {
      if (!options.skip_missing_phases) {
        throw Error(clip_path + ": no phase file " + missing +
                    " (run mib phases first, or pass --skip-missing-phases)");
      }
      result.skipped.push_back(clip_path + ": no phase file " + missing);
      skip = true;
    }
    const Clip clip = skip ? Clip{} : read_bvh(clip_path);
    if (!skip && clip.num_frames() < 2) {
      result.skipped.push_back(clip_path + ": fewer than 2 frames");
      skip = true;
    }

    bool clip_has_samples = false;
    for (size_t v = 0; v < variants.size() && !skip; ++v) {
      const bool mirrored = variants[v];
      MotionSequenceOptions sequence_options;
      sequence_options.mirrored = mirrored;
      MotionSequence sequence;
      std::string error;
      if (!build_motion_sequence(clip, options.profile, sequence_options, &sequence, &error)) {
        throw Error(clip_path + ": " + error);
      }
      std::optional<PhaseFile> phases;
      if (use_phases) {
        phases =
            load_phases(phase_path(options.phases_dir, clip_path, mirrored), clip_path, sequence);
      }
      if (!shape) {
        shape = dataset_shape(sequence, options, phases ? phases->series.num_channels() : 0,
                              static_cast<int>(style_names.size()));
        writer = std::make_unique<DatasetWriter>(out_path, shape->layout);
        header.skeleton_bvh = rest_skeleton_bvh(clip);
        encoder = std::make_unique<TrainingSampleEncoder>(shape->layout, shape->bone_joints);
        x.resize(shape->layout.input_size());
        y.resize(shape->layout.output_size());
        style.assign(shape->layout.dims().styles, 0.0f);
      } else {
        check_same_shape(*shape, sequence, phases ? &*phases : nullptr, clip_path,
                         use_phases ? phase_path(options.phases_dir, clip_path, mirrored) : "");
      }
      std::fill(style.begin(), style.end(), 0.0f);
      const std::optional<ClipLabels>& clip_labels = labels[c];
      if (!style.empty()) style[label_index(style_names, clip_labels->style)] = 1.0f;

      DatasetSequence record;
      record.source = static_cast<int>(header.sources.size());
      record.mirrored = mirrored;
      record.first_sample = writer->samples();
      record.frames = sequence.num_frames();
      if (clip_labels) {
        record.content = label_index(header.content_labels, clip_labels->content);
        record.style = label_index(header.style_labels, clip_labels->style);
      }
      TargetOffsetSampler offsets(options.seed, clip_path, mirrored, options.offset_min,
                                  options.offset_max);
      // Its own stream, so that the offsets do not depend on the dropout.
      std::mt19937_64 dropout_rng(sequence_seed(options.seed ^ 0x9e3779b97f4a7c15ULL, clip_path,
                                                mirrored));
      const FeatureBlock& target_block = shape->layout.block(InputBlock::kTarget);
      const int n = sequence.num_frames();
      const PhaseSeries* series = phases ? &phases->series : nullptr;
      for (int f = 0; f + 1 < n; ++f) {
        const double offset = offsets.next(f, n);
        if (!encoder->encode(sequence, series, style, f, offset, x, y)) {
          throw Error(clip_path + ": internal error: frame " + std::to_string(f) +
                      " does not fit the dataset's layout");
        }
        if (options.target_velocity_dropout > 0.0 &&
            unit_draw(dropout_rng) < options.target_velocity_dropout) {
          for (int j = 0; j < target_block.items; ++j) {
            x.segment(target_block.offset + j * kBoneValues + 9, 3).setZero();
          }
        }
        if (!x.allFinite() || !y.allFinite()) {
          throw Error(clip_path + (mirrored ? " (mirrored)" : "") + ": frame " + std::to_string(f) +
                      " has a non-finite feature value");
        }
        writer->append(x.data(), y.data());
      }
      record.samples = writer->samples() - record.first_sample;
      header.sequences.push_back(record);
      ++result.sequences;
      clip_has_samples = true;
    }
    if (clip_has_samples) {
      header.sources.push_back(clip_path);
      ++result.clips;
    }
    report.clips_done = static_cast<int>(c + 1);
    report.samples = writer ? writer->samples() : 0;
    report.clip = clip_path;
    if (progress) progress(report);
  }
  if (!writer || writer->samples() == 0) {
    throw Error("no samples: every clip was skipped" +
                (result.skipped.empty() ? std::string() : " (first: " + result.skipped[0] + ")"));
  }
  FeatureNames names;
  names.bones = shape->bone_names;
  names.contacts = shape->contact_names;
  names.styles = style_names;
  header.input_labels = input_labels(shape->layout, names);
  header.output_labels = output_labels(shape->layout, names);
  header.bones = shape->bone_names;
  header.bone_joints = shape->bone_joints;
  header.contacts = shape->contact_names;
  result.samples = writer->samples();
  result.dims = shape->layout.dims();
  result.input_size = shape->layout.input_size();
  result.output_size = shape->layout.output_size();
  writer->finish(std::move(header));
  return result;
}

}  // namespace mib

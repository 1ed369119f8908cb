// The dataset builder on synthetic clips: shapes and sequences, rows identical to direct encoder
// calls, determinism, the target offset policy, phase files, style labels and errors; and one
// build from real Bandai Namco clips.
#include "mib/offline/dataset_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/feature_test_support.h"
#include "mib/core/character_state.h"
#include "mib/core/training_sample.h"
#include "mib/offline/bvh.h"
#include "mib/offline/dataset_file.h"
#include "mib/offline/dataset_split.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/phase_file.h"
#include "mib/offline/profile_io.h"
#include "offline/dataset_test_support.h"
#include "test_support.h"

namespace mib {
namespace {

constexpr int kChannels = 3;

// Two LaFAN1-named clips of the test biped (different lengths and motion) with phase files for
// both and their mirrors.
struct SyntheticData {
  explicit SyntheticData(const test::ScratchDir& dir) {
    std::filesystem::create_directories(dir.path() / "clips");
    std::filesystem::create_directories(dir.path() / "phases");
    phases_dir = dir.file("phases");
    const int lengths[2] = {50, 73};
    for (int i = 0; i < 2; ++i) {
      const std::string clip = dir.file("clips/walk1_subject" + std::to_string(i + 1) + ".bvh");
      write_bvh(test::make_random_clip(test::make_biped(), lengths[i], 20 + i), clip);
      clips.push_back(clip);
      for (const bool mirrored : {false, true}) {
        PhaseFile file;
        file.series = test::make_phases(lengths[i], kChannels, 30.0);
        if (mirrored) file.series.amplitude *= 0.5f;
        file.mirrored = mirrored;
        file.source = std::filesystem::path(clip).filename().string();
        write_phase_file(file, phases_dir + "/" + phase_file_name(clip, mirrored));
      }
    }
    options.profile = test::biped_feature_profile();
    options.clips = clips;
    options.phases_dir = phases_dir;
    options.seed = 7;
  }
  std::vector<std::string> clips;
  std::string phases_dir;
  DatasetBuildOptions options;
};

TEST(DatasetBuilder, BuildsOneSamplePerFramePairOfEveryClipAndMirror) {
  test::ScratchDir dir;
  const SyntheticData data(dir);
  const std::string out = dir.file("out.mibdata");
  const DatasetBuildResult result = build_dataset(data.options, out);
  EXPECT_EQ(result.samples, 2 * (49 + 72));
  EXPECT_EQ(result.clips, 2);
  EXPECT_EQ(result.sequences, 4);
  const DatasetReader reader(out);
  const DatasetHeader& h = reader.header();
  EXPECT_EQ(h.dims.joints, 13);
  EXPECT_EQ(h.dims.contacts, 4);
  EXPECT_EQ(h.dims.phase_channels, kChannels);
  EXPECT_EQ(h.dims.styles, 0);
  EXPECT_EQ(reader.input_size(), 13 * 7 + 24 * 13 + 7 * 4 + 26 * kChannels);
  EXPECT_EQ(reader.output_size(), 84 + 24 * 13 + 4 + 28 * kChannels);
  EXPECT_EQ(h.bones[0], "Hips");
  EXPECT_EQ(h.contacts,
            (std::vector<std::string>{"LeftHand", "RightHand", "LeftFoot", "RightFoot"}));
  EXPECT_EQ(h.profile, "test-biped");
  // The character travels with the data: the whole profile and the skeleton at rest.
  EXPECT_EQ(format_profile(parse_profile(h.profile_json, "header")),
            format_profile(data.options.profile));
  const Clip rest = parse_bvh(h.skeleton_bvh, "header");
  EXPECT_TRUE(skeletons_equal(rest.skeleton, read_bvh(data.clips[0]).skeleton, 1e-9));
  EXPECT_EQ(rest.num_frames(), 1);
  EXPECT_EQ(h.build.phases, data.phases_dir);
  EXPECT_EQ(h.build.offset_policy, "shrink-to-clip");
  EXPECT_EQ(h.sources, data.clips);
  ASSERT_EQ(h.sequences.size(), 4u);
  EXPECT_FALSE(h.sequences[0].mirrored);
  EXPECT_TRUE(h.sequences[1].mirrored);
  EXPECT_EQ(h.sequences[1].source, 0);
  EXPECT_EQ(h.sequences[2].source, 1);
  EXPECT_EQ(h.sequences[3].first_sample, 49 + 49 + 72);
  EXPECT_EQ(h.sequences[3].frames, 73);
  EXPECT_EQ(h.sequences[0].content, -1);
  EXPECT_EQ(h.input_labels[0], "traj[0].pos.x");
  EXPECT_EQ(h.input_labels[91 + 12 * 1 + 1], "posture[Spine].pos.y");

  // The statistics are those of the rows.
  for (int i = 0; i < reader.input_size(); i += 13) {
    double sum = 0.0, squares = 0.0;
    for (long long r = 0; r < reader.samples(); ++r) sum += reader.input_row(r)[i];
    const double mean = sum / static_cast<double>(reader.samples());
    for (long long r = 0; r < reader.samples(); ++r) {
      squares += std::pow(reader.input_row(r)[i] - mean, 2);
    }
    const double std = std::sqrt(squares / static_cast<double>(reader.samples()));
    EXPECT_NEAR(h.input_mean[i], mean, 1e-5 * (1 + std::abs(mean))) << h.input_labels[i];
    EXPECT_NEAR(h.input_std[i], std < 1e-6 ? 1.0 : std, 1e-5 * (1 + std)) << h.input_labels[i];
  }
}

// The rows of the file against TrainingSampleEncoder called directly on the same sequences with
// the same offsets: bit for bit.
TEST(DatasetBuilder, RowsEqualDirectEncoderCallsBitForBit) {
  test::ScratchDir dir;
  const SyntheticData data(dir);
  const std::string out = dir.file("out.mibdata");
  build_dataset(data.options, out);
  const DatasetReader reader(out);
  const FeatureLayout& layout = reader.layout();
  Eigen::VectorXf x(layout.input_size()), y(layout.output_size());
  long long row = 0;
  for (const std::string& clip_path : data.clips) {
    const Clip clip = read_bvh(clip_path);
    for (const bool mirrored : {false, true}) {
      const MotionSequence sequence = test::build_sequence(clip, data.options.profile, mirrored);
      const PhaseFile phases =
          read_phase_file(data.phases_dir + "/" + phase_file_name(clip_path, mirrored));
      TrainingSampleEncoder encoder(layout, feature_bones(sequence.clip.skeleton, 0));
      TargetOffsetSampler offsets(data.options.seed, clip_path, mirrored, 1.0, 60.0);
      for (int f = 0; f + 1 < sequence.num_frames(); ++f, ++row) {
        ASSERT_TRUE(encoder.encode(sequence, &phases.series, {}, f,
                                   offsets.next(f, sequence.num_frames()), x, y));
        ASSERT_EQ(std::memcmp(reader.input_row(row), x.data(), 4 * x.size()), 0) << row;
        ASSERT_EQ(std::memcmp(reader.output_row(row), y.data(), 4 * y.size()), 0) << row;
      }
    }
  }
  EXPECT_EQ(row, reader.samples());
}

TEST(DatasetBuilder, SameSeedGivesTheSameFileAndClipsDoNotDependOnEachOther) {
  test::ScratchDir dir;
  const SyntheticData data(dir);
  build_dataset(data.options, dir.file("a.mibdata"));
  build_dataset(data.options, dir.file("b.mibdata"));
  EXPECT_EQ(test::file_bytes(dir.file("a.mibdata")), test::file_bytes(dir.file("b.mibdata")));
  DatasetBuildOptions other = data.options;
  other.seed = 8;
  build_dataset(other, dir.file("c.mibdata"));
  const DatasetReader a(dir.file("a.mibdata"));
  const DatasetReader c(dir.file("c.mibdata"));
  ASSERT_EQ(a.samples(), c.samples());
  int different = 0;
  for (long long r = 0; r < a.samples(); ++r) {
    different += std::memcmp(a.input_row(r), c.input_row(r), 4 * a.input_size()) != 0;
  }
  EXPECT_GT(different, a.samples() / 2);
  // The second clip alone gives the same rows as in the build of both.
  DatasetBuildOptions second = data.options;
  second.clips = {data.clips[1]};
  build_dataset(second, dir.file("d.mibdata"));
  const DatasetReader d(dir.file("d.mibdata"));
  const long long offset = a.header().sequences[2].first_sample;
  ASSERT_EQ(d.samples(), a.samples() - offset);
  for (long long r = 0; r < d.samples(); ++r) {
    ASSERT_EQ(std::memcmp(d.input_row(r), a.input_row(r + offset),
                          4 * (a.input_size() + a.output_size())),
              0);
  }
}

TEST(DatasetBuilder, TargetOffsetsStayInsideTheClip) {
  // The policy: uniform in [min, min(max, frames left)], or the frames left when fewer remain.
  EXPECT_EQ(target_offset_frames(0.0, 0, 200, 1.0, 60.0), 1.0);
  EXPECT_NEAR(target_offset_frames(0.5, 0, 200, 1.0, 60.0), 30.5, 1e-12);
  EXPECT_NEAR(target_offset_frames(0.5, 190, 200, 1.0, 60.0), 5.0, 1e-12);  // 9 frames left
  EXPECT_EQ(target_offset_frames(0.7, 198, 200, 1.0, 60.0), 1.0);
  EXPECT_EQ(target_offset_frames(0.7, 197, 200, 3.0, 60.0), 2.0);  // fewer than min left
  EXPECT_EQ(target_offset_frames(0.3, 10, 200, 5.0, 5.0), 5.0);

  test::ScratchDir dir;
  SyntheticData data(dir);
  data.options.offset_min = 2.0;
  data.options.offset_max = 40.0;
  build_dataset(data.options, dir.file("out.mibdata"));
  const DatasetReader reader(dir.file("out.mibdata"));
  // The time feature of key 6 is the unrounded offset in seconds.
  const int time = reader.layout().block(InputBlock::kTrajectory).offset + 6 * 7 + 6;
  double lowest = 1e9, highest = 0.0;
  for (const DatasetSequence& s : reader.header().sequences) {
    for (int f = 0; f < s.samples; ++f) {
      const double offset = reader.input_row(s.first_sample + f)[time] * 30.0;
      const double left = s.frames - 1 - f;
      EXPECT_LE(offset, std::min(40.0, left) + 1e-4) << f;
      EXPECT_GE(offset, std::min(2.0, left) - 1e-4) << f;
      lowest = std::min(lowest, offset);
      highest = std::max(highest, offset);
    }
  }
  EXPECT_LT(lowest, 3.0);
  EXPECT_GT(highest, 35.0);
}

TEST(DatasetBuilder, MissingPhaseFileIsNamedOrSkipped) {
  test::ScratchDir dir;
  SyntheticData data(dir);
  const std::string missing = data.phases_dir + "/walk1_subject2.mirror.phases";
  std::filesystem::remove(missing);
  try {
    build_dataset(data.options, dir.file("out.mibdata"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), data.clips[1] + ": no phase file " + missing +
                                         " (run mib phases first, or pass --skip-missing-phases)");
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.mibdata")));
  data.options.skip_missing_phases = true;
  const DatasetBuildResult result = build_dataset(data.options, dir.file("out.mibdata"));
  EXPECT_EQ(result.samples, 2 * 49);
  ASSERT_EQ(result.skipped.size(), 1u);
  EXPECT_EQ(result.skipped[0], data.clips[1] + ": no phase file " + missing);
  EXPECT_EQ(DatasetReader(dir.file("out.mibdata")).header().sources,
            std::vector<std::string>{data.clips[0]});
}

TEST(DatasetBuilder, MismatchedPhaseFileIsAnError) {
  test::ScratchDir dir;
  SyntheticData data(dir);
  PhaseFile file;
  file.series = test::make_phases(40, kChannels, 30.0);
  const std::string path = data.phases_dir + "/walk1_subject1.phases";
  write_phase_file(file, path);
  try {
    build_dataset(data.options, dir.file("out.mibdata"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": has 40 frames, but"), std::string::npos)
        << e.what();
  }
}

TEST(DatasetBuilder, NoPhasesAndNoMirror) {
  test::ScratchDir dir;
  SyntheticData data(dir);
  data.options.phases_dir.clear();
  data.options.mirror = false;
  const DatasetBuildResult result = build_dataset(data.options, dir.file("out.mibdata"));
  EXPECT_EQ(result.samples, 49 + 72);
  EXPECT_EQ(result.dims.phase_channels, 0);
  const DatasetReader reader(dir.file("out.mibdata"));
  EXPECT_EQ(reader.header().build.phases, "none");
  EXPECT_FALSE(reader.layout().block(InputBlock::kPhases).present());
  EXPECT_EQ(reader.header().sequences.size(), 2u);
}

TEST(DatasetBuilder, DifferentSkeletonIsAnError) {
  test::ScratchDir dir;
  SyntheticData data(dir);
  Clip other = test::make_random_clip(test::make_biped(), 30, 3);
  std::vector<Joint> joints = other.skeleton.joints();
  joints[1].name = "Chest";
  other.skeleton = Skeleton(joints);
  const std::string path = dir.file("clips/walk2_subject1.bvh");
  write_bvh(other, path);
  data.options.clips.push_back(path);
  data.options.phases_dir.clear();
  try {
    build_dataset(data.options, dir.file("out.mibdata"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              path +
                  ": its skeleton differs from the first clip's (posture bone 1 is \"Chest\", "
                  "expected \"Spine\")");
  }
}

// Bandai-Namco-like labels: cfg/ beside data/, a JSON per clip.
TEST(DatasetBuilder, StyleLabelsBecomeOneHotKeysAndSequenceLabels) {
  test::ScratchDir dir;
  std::filesystem::create_directories(dir.path() / "set/cfg");
  std::filesystem::create_directories(dir.path() / "set/data");
  write_file_atomically(dir.file("set/cfg/content_label.txt"), "set_walk\nset_run\n");
  write_file_atomically(dir.file("set/cfg/style_label.txt"), "set_happy\nset_sad\nset_tired\n");
  DatasetBuildOptions options;
  options.profile = test::biped_feature_profile();
  const int styles[2] = {2, 0};
  for (int i = 0; i < 2; ++i) {
    const std::string stem = dir.file("set/data/dataset-9_walk_x_00" + std::to_string(i + 1));
    write_bvh(test::make_random_clip(test::make_biped(), 20, i), stem + ".bvh");
    write_file_atomically(stem + ".json", "{\"content\": " + std::to_string(1 - i) +
                                              ", \"style\": " + std::to_string(styles[i]) + "}");
    options.clips.push_back(stem + ".bvh");
  }
  options.styles = true;
  options.mirror = false;
  build_dataset(options, dir.file("out.mibdata"));
  const DatasetReader reader(dir.file("out.mibdata"));
  const DatasetHeader& h = reader.header();
  EXPECT_EQ(h.dims.styles, 3);
  EXPECT_EQ(h.style_labels, (std::vector<std::string>{"set_happy", "set_sad", "set_tired"}));
  EXPECT_EQ(h.content_labels, (std::vector<std::string>{"set_walk", "set_run"}));
  ASSERT_EQ(h.sequences.size(), 2u);
  EXPECT_EQ(h.sequences[0].content, 1);
  EXPECT_EQ(h.sequences[0].style, 2);
  EXPECT_EQ(h.sequences[1].style, 0);
  EXPECT_EQ(h.input_labels[7], "traj[0].style[set_happy]");
  const FeatureLayout& layout = reader.layout();
  for (const DatasetSequence& s : h.sequences) {
    for (int k = 0; k < kFeatureKeys; ++k) {
      for (int st = 0; st < 3; ++st) {
        EXPECT_EQ(reader.input_row(s.first_sample)[k * 10 + 7 + st], st == s.style ? 1.0f : 0.0f);
      }
    }
    const float* y = reader.output_row(s.first_sample + 3);
    for (int st = 0; st < 3; ++st) {
      EXPECT_EQ(y[layout.block(OutputBlock::kRootStyle).offset + st], st == s.style ? 1.f : 0.f);
      const FeatureBlock& keys = layout.block(OutputBlock::kGoalTrajectory);
      EXPECT_EQ(y[keys.offset + 5 * keys.item_size + 6 + st], st == s.style ? 1.f : 0.f);
    }
  }
  // Without labels, --styles is an error; without --styles, labels still mark the sequences.
  options.styles = false;
  build_dataset(options, dir.file("plain.mibdata"));
  const DatasetReader plain(dir.file("plain.mibdata"));
  EXPECT_EQ(plain.header().dims.styles, 0);
  EXPECT_EQ(plain.header().sequences[0].style, 2);
  const SyntheticData unlabelled(dir);
  DatasetBuildOptions bad = unlabelled.options;
  bad.styles = true;
  try {
    build_dataset(bad, dir.file("bad.mibdata"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              unlabelled.clips[0] +
                  ": --styles needs style labels, but there is no walk1_subject1.json beside it");
  }
}

// Two labelled datasets; the clips of one split may all come from one of them, yet the style
// one-hot must be the same for every split so that a model trained on one reads the other.
TEST(DatasetBuilder, StyleVocabularyComesFromEveryDatasetOfTheDataNotOnlyTheSplit) {
  test::ScratchDir dir;
  std::vector<std::string> all_clips;
  for (const std::string set : {"set-a", "set-b"}) {
    std::filesystem::create_directories(dir.path() / set / "cfg");
    std::filesystem::create_directories(dir.path() / set / "data");
    write_file_atomically(dir.file(set + "/cfg/content_label.txt"), set + "_walk\n");
    write_file_atomically(dir.file(set + "/cfg/style_label.txt"),
                          set + "_happy\n" + set + "_sad\n");
    for (const std::string take : {"001", "010"}) {
      const std::string stem = dir.file(set + "/data/" + set + "_walk_happy_" + take);
      write_bvh(test::make_random_clip(test::make_biped(), 20, 3), stem + ".bvh");
      write_file_atomically(stem + ".json", "{\"content\": 0, \"style\": 1}");
      all_clips.push_back(stem + ".bvh");
    }
  }
  DatasetBuildOptions options;
  options.profile = test::biped_feature_profile();
  options.styles = true;
  options.mirror = false;
  options.vocabulary_clips = all_clips;
  options.clips = {all_clips[3]};  // one set-b clip only
  build_dataset(options, dir.file("test.mibdata"));
  options.clips = {all_clips[0], all_clips[2]};
  build_dataset(options, dir.file("train.mibdata"));
  const DatasetReader test_set(dir.file("test.mibdata"));
  const DatasetReader train_set(dir.file("train.mibdata"));
  const std::vector<std::string> expected = {"set-a_happy", "set-a_sad", "set-b_happy",
                                             "set-b_sad"};
  EXPECT_EQ(test_set.header().style_labels, expected);
  EXPECT_EQ(train_set.header().style_labels, expected);
  EXPECT_TRUE(test_set.layout() == train_set.layout());
  EXPECT_EQ(test_set.header().input_labels, train_set.header().input_labels);
  EXPECT_EQ(test_set.header().output_labels, train_set.header().output_labels);
  EXPECT_EQ(test_set.header().style_labels[test_set.header().sequences[0].style], "set-b_sad");
  // Without a vocabulary, only the clips' own datasets count.
  options.vocabulary_clips.clear();
  options.clips = {all_clips[3]};
  build_dataset(options, dir.file("alone.mibdata"));
  EXPECT_EQ(DatasetReader(dir.file("alone.mibdata")).header().style_labels,
            (std::vector<std::string>{"set-b_happy", "set-b_sad"}));
}

TEST(DatasetBuilder, TargetVelocityDropoutZeroesOnlyTargetVelocities) {
  test::ScratchDir dir;
  SyntheticData data(dir);
  build_dataset(data.options, dir.file("plain.mibdata"));
  data.options.target_velocity_dropout = 0.5;
  build_dataset(data.options, dir.file("dropout.mibdata"));
  const DatasetReader plain(dir.file("plain.mibdata"));
  const DatasetReader dropout(dir.file("dropout.mibdata"));
  EXPECT_EQ(dropout.header().build.target_velocity_dropout, 0.5);
  const FeatureBlock& target = plain.layout().block(InputBlock::kTarget);
  long long zeroed = 0;
  for (long long i = 0; i < plain.samples(); ++i) {
    const float* a = plain.input_row(i);
    const float* b = dropout.input_row(i);
    bool dropped = false;
    for (int d = 0; d < plain.input_size(); ++d) {
      const bool velocity = d >= target.offset && d < target.end() &&
                            (d - target.offset) % kBoneValues >= 9;
      if (velocity && b[d] != a[d]) {
        EXPECT_EQ(b[d], 0.0f);
        dropped = true;
      } else if (!velocity) {
        ASSERT_EQ(b[d], a[d]) << i << " " << plain.header().input_labels[static_cast<size_t>(d)];
      }
    }
    zeroed += dropped ? 1 : 0;
    ASSERT_EQ(std::memcmp(plain.output_row(i), dropout.output_row(i),
                          sizeof(float) * static_cast<size_t>(plain.output_size())),
              0);
  }
  EXPECT_GT(zeroed, plain.samples() / 3);
  EXPECT_LT(zeroed, 2 * plain.samples() / 3);
  data.options.target_velocity_dropout = 1.5;
  EXPECT_THROW(build_dataset(data.options, dir.file("bad.mibdata")), Error);
}

TEST(DatasetBuilder, BadOffsetRangeAndNoClipsAreErrors) {
  DatasetBuildOptions options;
  options.clips = {"x.bvh"};
  options.offset_min = 0.0;
  EXPECT_THROW(build_dataset(options, "/nonexistent/out.mibdata"), Error);
  options.offset_min = 10.0;
  options.offset_max = 5.0;
  EXPECT_THROW(build_dataset(options, "/nonexistent/out.mibdata"), Error);
  options.offset_max = 20.0;
  options.clips.clear();
  EXPECT_THROW(build_dataset(options, "/nonexistent/out.mibdata"), Error);
}

// Real data: a few Bandai Namco clips with style labels and phases (the learned phases when `mib
// phases` has written them, else synthetic ones written here).
TEST(DatasetBuilderData, BandaiNamcoClipsWithPhasesAndStyles) {
  MIB_REQUIRE_DATA("bandai-namco/dataset-2/data/dataset-2_walk_normal_001.bvh");
  test::ScratchDir dir;
  const SkeletonProfile profile =
      read_profile(std::string(MIB_SOURCE_DIR) + "/profiles/bandai-namco.json");
  DatasetBuildOptions options;
  options.profile = profile;
  for (const char* name : {"dataset-2_walk_normal_001", "dataset-2_run_active_002",
                           "dataset-2_wave-left-hand_elderly_003"}) {
    options.clips.push_back(
        test::data_path(std::string("bandai-namco/dataset-2/data/") + name + ".bvh"));
  }
  const std::string learned = test::data_path("phases/bandai-namco");
  bool have_learned = true;
  for (const std::string& clip : options.clips) {
    for (const bool mirrored : {false, true}) {
      have_learned =
          have_learned && std::filesystem::exists(learned + "/" + phase_file_name(clip, mirrored));
    }
  }
  options.phases_dir = have_learned ? learned : dir.file("phases");
  if (!have_learned) {
    std::filesystem::create_directories(options.phases_dir);
    for (const std::string& clip : options.clips) {
      const Clip source = read_bvh(clip);
      for (const bool mirrored : {false, true}) {
        PhaseFile file;
        file.series = test::make_phases(source.num_frames(), 5, 30.0);
        file.mirrored = mirrored;
        write_phase_file(file, options.phases_dir + "/" + phase_file_name(clip, mirrored));
      }
    }
  }
  options.styles = true;
  const DatasetBuildResult result = build_dataset(options, dir.file("bandai.mibdata"));
  const DatasetReader reader(dir.file("bandai.mibdata"));
  const DatasetHeader& h = reader.header();
  // 21 posture bones: the world-anchored joint_Root above the hips is not one.
  EXPECT_EQ(h.dims.joints, 21);
  EXPECT_EQ(h.bones[0], "Hips");
  EXPECT_EQ(h.dims.contacts, 5);
  EXPECT_EQ(h.dims.phase_channels, 5);
  EXPECT_EQ(h.dims.styles, 7);  // dataset-2's style labels
  EXPECT_EQ(reader.input_size(), 13 * (7 + 7) + 24 * 21 + 35 + 130);
  EXPECT_EQ(reader.output_size(), 12 + 7 + 36 + 6 * (6 + 7) + 24 * 21 + 5 + 140);
  long long expected = 0;
  for (const DatasetSequence& s : h.sequences) expected += s.frames - 1;
  EXPECT_EQ(h.sequences.size(), 6u);
  EXPECT_EQ(reader.samples(), expected);
  EXPECT_EQ(result.samples, expected);
  EXPECT_EQ(h.content_labels[h.sequences[2].content], "dataset-2_run");
  EXPECT_EQ(h.style_labels[h.sequences[2].style], "dataset-2_active");
  for (long long r = 0; r < reader.samples(); ++r) {
    ASSERT_TRUE(reader.input(r).allFinite()) << r;
    ASSERT_TRUE(reader.output(r).allFinite()) << r;
  }
  for (size_t i = 0; i < h.input_std.size(); ++i) {
    ASSERT_TRUE(std::isfinite(h.input_mean[i]) && h.input_std[i] > 0.0f) << h.input_labels[i];
  }
  // Plausible numbers: the hips about 0.9 m high, the character moving forward on average.
  const int hips_y = reader.layout().block(InputBlock::kPosture).offset + 1;
  EXPECT_EQ(h.input_labels[hips_y], "posture[Hips].pos.y");
  EXPECT_GT(h.input_mean[hips_y], 0.7f);
  EXPECT_LT(h.input_mean[hips_y], 1.1f);
  const int root_vel_z = reader.layout().block(OutputBlock::kRoot).offset + 5;
  EXPECT_EQ(h.output_labels[root_vel_z], "root.vel.z");
  EXPECT_GT(h.output_mean[root_vel_z], 0.2f);
}

}  // namespace
}  // namespace mib

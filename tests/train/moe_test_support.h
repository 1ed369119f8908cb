// Shared by the in-betweening network tests: tiny .mibdata files with a learnable target, the
// test biped as their character, and small training configs.
#ifndef MIB_TESTS_TRAIN_MOE_TEST_SUPPORT_H_
#define MIB_TESTS_TRAIN_MOE_TEST_SUPPORT_H_

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/feature_test_support.h"
#include "mib/offline/bvh.h"
#include "mib/offline/dataset_file.h"
#include "mib/offline/profile_io.h"
#include "mib/train/moe_config.h"
#include "offline/dataset_test_support.h"

namespace mib::test {

// A dataset of `samples` rows for the test biped (J = 2 posture bones, C = 1, P phase channels, no
// goal outputs), in `sequences` sequences (pairs of a clip and its mirror share a source). X is
// random; Y = tanh(A x) for a fixed random A, so a network can learn it. With
// `posture_follows_input`, Y's posture block is X's plus a tenth of that, as real motion's next
// pose is the current one plus a small change. `outlier_source` >= 0: that source's outputs are
// all 100 higher, a take unlike the others.
inline std::string write_moe_dataset(const ScratchDir& dir, const std::string& name, int samples,
                                     int phase_channels = 1, int sequences = 8, unsigned seed = 5,
                                     bool posture_follows_input = false, int outlier_source = -1) {
  FeatureDims dims;
  dims.joints = 2;
  dims.contacts = 1;
  dims.phase_channels = phase_channels;
  dims.goal_outputs = false;
  const FeatureLayout layout(dims);
  const int in = layout.input_size(), out = layout.output_size();
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> a(static_cast<size_t>(in) * static_cast<size_t>(out));
  for (float& v : a) v = normal(rng) / std::sqrt(static_cast<float>(in));
  const std::string path = dir.file(name);
  DatasetWriter writer(path, layout);
  std::vector<float> x(static_cast<size_t>(in)), y(static_cast<size_t>(out));
  for (int r = 0; r < samples; ++r) {
    for (float& v : x) v = normal(rng);
    for (int o = 0; o < out; ++o) {
      float sum = 0.0f;
      for (int i = 0; i < in; ++i)
        sum += a[static_cast<size_t>(o * in + i)] * x[static_cast<size_t>(i)];
      y[static_cast<size_t>(o)] = 2.0f * std::tanh(sum) + 0.5f;
    }
    // The sequence of row r: the one whose [first, next) range below holds it.
    int sequence = 0;
    while (static_cast<long long>(sequence + 1) * samples / sequences <= r) ++sequence;
    if (sequence / 2 == outlier_source) {
      for (float& v : y) v += 100.0f;
    }
    if (posture_follows_input) {
      const FeatureBlock& from = layout.block(InputBlock::kPosture);
      const FeatureBlock& to = layout.block(OutputBlock::kPosture);
      for (int k = 0; k < to.size(); ++k) {
        float& v = y[static_cast<size_t>(to.offset + k)];
        v = x[static_cast<size_t>(from.offset + k)] + 0.1f * v;
      }
    }
    writer.append(x.data(), y.data());
  }
  const Skeleton skeleton = make_biped();
  DatasetHeader h;
  h.input_labels = input_labels(layout, {});
  h.output_labels = output_labels(layout, {});
  h.bones = {"Hips", "Spine"};
  h.bone_joints = {0, 1};
  h.contacts = {"LeftFoot"};
  h.profile = "test-biped";
  h.profile_json = format_profile(biped_feature_profile());
  Clip rest;
  rest.skeleton = skeleton;
  rest.frames.push_back(rest_pose(skeleton));
  h.skeleton_bvh = format_bvh(rest);
  h.build.phases = phase_channels > 0 ? "synthetic" : "none";
  for (int s = 0; s < sequences; ++s) {
    if (s % 2 == 0) h.sources.push_back("clip" + std::to_string(s / 2) + ".bvh");
    DatasetSequence sequence;
    sequence.source = s / 2;
    sequence.mirrored = s % 2 == 1;
    sequence.first_sample = static_cast<long long>(s) * samples / sequences;
    sequence.samples = static_cast<long long>(s + 1) * samples / sequences - sequence.first_sample;
    sequence.frames = static_cast<int>(sequence.samples + 1);
    h.sequences.push_back(sequence);
  }
  writer.finish(h);
  return path;
}

// A small network that trains in well under a second per epoch on one thread.
inline train::MoeConfig small_config() {
  train::MoeConfig c;
  c.experts = 4;
  c.hidden = 32;
  c.gating_hidden = 16;
  c.dropout = 0.0;
  c.batch_size = 16;
  c.epochs = 3;
  c.threads = 1;
  c.validation_fraction = 0.25;
  c.checkpoint_minutes = 0.0;
  c.seed = 11;
  return c;
}

}  // namespace mib::test

#endif  // MIB_TESTS_TRAIN_MOE_TEST_SUPPORT_H_

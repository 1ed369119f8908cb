// The in-betweening network trainer on tiny datasets: it learns, resumes exactly, exports models
// that read back bit for bit and compute what the runtime computes, and handles the plain
// (no-phase) network, the validation split and the config file.
#include "mib/train/moe_trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mib/offline/error.h"
#include "mib/runtime/model.h"
#include "mib/runtime/moe_network.h"
#include "train/moe_test_support.h"

namespace mib::train {
namespace {

TEST(MoeTrainer, OverfitsATinyDataset) {
  const test::ScratchDir dir;
  const std::string path = test::write_moe_dataset(dir, "tiny.mibdata", 64);
  const DatasetReader data(path);
  MoeConfig config = test::small_config();
  config.hidden = 64;
  config.validation_fraction = 0.0;
  config.learning_rate = 3e-3;
  config.weight_decay = 0.0;
  config.restart_period = 10'000;  // keep the learning rate near its peak
  config.epochs = 400;
  MoeTrainer trainer(config, data, path);
  while (!trainer.finished()) ASSERT_TRUE(trainer.train_epoch().has_value());
  const std::vector<MoeEpochReport>& history = trainer.history();
  ASSERT_EQ(history.size(), 400u);
  EXPECT_LT(history.back().train_loss, history.front().train_loss / 100.0)
      << history.front().train_loss << " -> " << history.back().train_loss;
}

// Three epochs straight, against one epoch, a stop after two batches of the second, a checkpoint,
// a fresh trainer resumed from it, and the rest: the same losses and weights, bit for bit.
TEST(MoeTrainer, ResumingAfterAnInterruptionGivesTheSameRun) {
  const test::ScratchDir dir;
  const std::string path = test::write_moe_dataset(dir, "resume.mibdata", 200);
  const DatasetReader data(path);
  MoeConfig config = test::small_config();
  config.dropout = 0.3;  // the masks must repeat too
  config.max_samples_per_epoch = 120;
  MoeTrainer straight(config, data, path);
  while (!straight.finished()) straight.train_epoch();

  const std::string checkpoint = dir.file("run.ckpt");
  {
    MoeTrainer first(config, data, path);
    ASSERT_TRUE(first.train_epoch().has_value());
    const auto stopped = first.train_epoch([](const MoeBatchProgress& p) { return p.batch < 2; });
    ASSERT_FALSE(stopped.has_value());
    EXPECT_EQ(first.batches_done_in_epoch(), 2);
    first.save_checkpoint(checkpoint);
  }
  MoeTrainer resumed = MoeTrainer::resume(checkpoint, data, path);
  EXPECT_EQ(resumed.epochs_done(), 1);
  EXPECT_EQ(resumed.batches_done_in_epoch(), 2);
  while (!resumed.finished()) resumed.train_epoch();

  ASSERT_EQ(resumed.history().size(), straight.history().size());
  for (size_t e = 0; e < straight.history().size(); ++e) {
    EXPECT_EQ(resumed.history()[e].train_loss, straight.history()[e].train_loss) << e;
    EXPECT_EQ(resumed.history()[e].validation_loss, straight.history()[e].validation_loss) << e;
  }
  EXPECT_EQ(resumed.parameters(), straight.parameters());
}

// With phase rollout the network's own phases enter training (the run differs from one
// without), and a resumed run still repeats bit for bit.
TEST(MoeTrainer, PhaseRolloutChangesTheRunAndResumesExactly) {
  const test::ScratchDir dir;
  const std::string path = test::write_moe_dataset(dir, "rollout.mibdata", 240, 2, 4);
  const DatasetReader data(path);
  MoeConfig config = test::small_config();
  config.max_samples_per_epoch = 120;
  MoeTrainer plain(config, data, path);
  while (!plain.finished()) plain.train_epoch();
  config.phase_rollout = 0.5;
  config.phase_rollout_steps = 12;  // past keys too (5 frames a key at 30 fps)
  MoeTrainer straight(config, data, path);
  while (!straight.finished()) straight.train_epoch();
  EXPECT_NE(straight.parameters(), plain.parameters());

  const std::string checkpoint = dir.file("rollout.ckpt");
  {
    MoeTrainer first(config, data, path);
    ASSERT_TRUE(first.train_epoch().has_value());
    ASSERT_FALSE(first.train_epoch([](const MoeBatchProgress& p) { return p.batch < 1; }));
    first.save_checkpoint(checkpoint);
  }
  MoeTrainer resumed = MoeTrainer::resume(checkpoint, data, path);
  EXPECT_EQ(resumed.config().phase_rollout, 0.5);
  while (!resumed.finished()) resumed.train_epoch();
  EXPECT_EQ(resumed.parameters(), straight.parameters());
}

TEST(MoeTrainer, ResumeRefusesOtherData) {
  const test::ScratchDir dir;
  const std::string path = test::write_moe_dataset(dir, "a.mibdata", 64);
  const std::string other = test::write_moe_dataset(dir, "b.mibdata", 80);
  const DatasetReader data(path), other_data(other);
  MoeTrainer trainer(test::small_config(), data, path);
  trainer.save_checkpoint(dir.file("a.ckpt"));
  EXPECT_THROW(MoeTrainer::resume(dir.file("a.ckpt"), other_data, other), Error);
  EXPECT_THROW(MoeTrainer::resume(path, data, path), Error);  // not a checkpoint
}

TEST(MoeTrainer, ExportReadsBackBitForBit) {
  const test::ScratchDir dir;
  const std::string path = test::write_moe_dataset(dir, "export.mibdata", 96);
  const DatasetReader data(path);
  MoeTrainer trainer(test::small_config(), data, path);
  trainer.train_epoch();
  const RuntimeModel model = trainer.runtime_model();
  EXPECT_EQ(model.weights.experts(), 4);
  EXPECT_EQ(model.weights.gating.size(), 3u);
  EXPECT_EQ(model.weights.gating_inputs.size(),
            static_cast<size_t>(data.layout().block(InputBlock::kPhases).size()));
  EXPECT_EQ(model.weights.gating_inputs.size() + model.weights.main_inputs.size(),
            static_cast<size_t>(data.input_size()));
  EXPECT_NE(model.metadata_json.find("\"seed\": 11"), std::string::npos) << model.metadata_json;
  std::string error;
  const std::string file = dir.file("model.mib");
  ASSERT_TRUE(write_model(file, model, WeightPrecision::kFloat32, &error)) << error;
  RuntimeModel back;
  ASSERT_TRUE(read_model(file, &back, &error)) << error;
  const MoeWeights &a = model.weights, &b = back.weights;
  EXPECT_EQ(a.gating_inputs, b.gating_inputs);
  EXPECT_EQ(a.main_inputs, b.main_inputs);
  ASSERT_EQ(a.gating.size(), b.gating.size());
  for (size_t l = 0; l < a.gating.size(); ++l) {
    EXPECT_TRUE(a.gating[l].weight == b.gating[l].weight) << l;
    EXPECT_TRUE(a.gating[l].bias == b.gating[l].bias) << l;
  }
  ASSERT_EQ(a.main.size(), b.main.size());
  for (size_t l = 0; l < a.main.size(); ++l) {
    for (size_t e = 0; e < a.main[l].experts.size(); ++e) {
      EXPECT_TRUE(a.main[l].experts[e].weight == b.main[l].experts[e].weight) << l << " " << e;
      EXPECT_TRUE(a.main[l].experts[e].bias == b.main[l].experts[e].bias) << l << " " << e;
    }
  }
  EXPECT_TRUE(a.input_mean == b.input_mean && a.input_std == b.input_std);
  EXPECT_TRUE(a.output_mean == b.output_mean && a.output_std == b.output_std);
  EXPECT_EQ(back.bones, model.bones);
  EXPECT_EQ(back.metadata_json, model.metadata_json);
}

// The LibTorch forward (eval mode) against the runtime's Eigen MoeNetwork on the same inputs.
TEST(MoeTrainer, MatchesTheRuntimeNetwork) {
  const test::ScratchDir dir;
  const std::string path = test::write_moe_dataset(dir, "parity.mibdata", 128, 2);
  const DatasetReader data(path);
  MoeConfig config = test::small_config();
  config.dropout = 0.3;
  MoeTrainer trainer(config, data, path);
  trainer.train_epoch();
  trainer.train_epoch();
  const RuntimeModel model = trainer.runtime_model();
  MoeNetwork network(model);
  const int count = 32, in = data.input_size(), out = data.output_size();
  std::vector<float> x;
  for (int i = 0; i < count; ++i) {
    x.insert(x.end(), data.input_row(i), data.input_row(i) + in);
  }
  const std::vector<float> expected = trainer.predict(x.data(), count);
  double squared = 0.0;
  Eigen::VectorXf y(out);
  for (int i = 0; i < count; ++i) {
    network.predict(Eigen::Map<const Eigen::VectorXf>(x.data() + i * in, in), y);
    for (int o = 0; o < out; ++o) {
      const double d =
          (y[o] - expected[static_cast<size_t>(i * out + o)]) / model.weights.output_std[o];
      squared += d * d;
    }
  }
  const double mse = squared / (count * out);
  EXPECT_LE(mse, 1e-7);
}

// Where the next posture is the current one plus a small change, a residual-posture network is
// far closer after a few epochs than one predicting the posture itself, and its exported model
// says that the runtime must add the input's posture back.
TEST(MoeTrainer, PostureResidualLearnsTheChange) {
  const test::ScratchDir dir;
  const std::string path = test::write_moe_dataset(dir, "residual.mibdata", 256, 1, 8, 5,
                                                   /*posture_follows_input=*/true);
  const DatasetReader data(path);
  const FeatureBlock& in_block = data.layout().block(InputBlock::kPosture);
  const FeatureBlock& out_block = data.layout().block(OutputBlock::kPosture);
  const int count = 64, in = data.input_size(), out = data.output_size();
  std::vector<float> x;
  for (int i = 0; i < count; ++i) x.insert(x.end(), data.input_row(i), data.input_row(i) + in);
  double error[2] = {0.0, 0.0};
  for (const bool residual : {false, true}) {
    MoeConfig config = test::small_config();
    config.posture_residual = residual;
    MoeTrainer trainer(config, data, path);
    while (!trainer.finished()) ASSERT_TRUE(trainer.train_epoch().has_value());
    EXPECT_EQ(trainer.runtime_model().posture_residual, residual);
    const std::vector<float> predicted = trainer.predict(x.data(), count);
    for (int i = 0; i < count; ++i) {
      for (int k = 0; k < out_block.size(); ++k) {
        double value = predicted[static_cast<size_t>(i * out + out_block.offset + k)];
        if (residual) value += x[static_cast<size_t>(i * in + in_block.offset + k)];
        const double d = value - data.output_row(i)[out_block.offset + k];
        error[residual ? 1 : 0] += d * d;
      }
    }
  }
  EXPECT_LT(error[1], 0.25 * error[0]) << "absolute " << error[0] << ", residual " << error[1];
}

TEST(MoeTrainer, WithoutPhasesTrainsThePlainNetwork) {
  const test::ScratchDir dir;
  const std::string plain = test::write_moe_dataset(dir, "plain.mibdata", 64, 0);
  const std::string phased = test::write_moe_dataset(dir, "phased.mibdata", 64, 1);
  const DatasetReader plain_data(plain), phased_data(phased);
  MoeConfig config = test::small_config();
  MoeTrainer automatic(config, plain_data, plain);
  EXPECT_FALSE(automatic.gated());
  automatic.train_epoch();
  const RuntimeModel model = automatic.runtime_model();
  EXPECT_EQ(model.weights.experts(), 1);
  EXPECT_TRUE(model.weights.gating.empty());
  EXPECT_TRUE(model.weights.gating_inputs.empty());

  config.phases = "none";  // the ablation on a dataset with phases: they are not read
  MoeTrainer forced(config, phased_data, phased);
  EXPECT_FALSE(forced.gated());
  const RuntimeModel forced_model = forced.runtime_model();
  EXPECT_EQ(forced_model.weights.main_inputs.size() +
                static_cast<size_t>(phased_data.layout().block(InputBlock::kPhases).size()),
            static_cast<size_t>(phased_data.input_size()));

  config.phases = "on";
  EXPECT_THROW(MoeTrainer(config, plain_data, plain), Error);
}

TEST(MoeTrainer, HoldsOutWholeClipsWithTheirMirrors) {
  const test::ScratchDir dir;
  // 8 sequences of 40 samples: 4 clips and their mirrors.
  const std::string path = test::write_moe_dataset(dir, "split.mibdata", 320);
  const DatasetReader data(path);
  MoeConfig config = test::small_config();
  config.validation_fraction = 0.25;
  MoeTrainer trainer(config, data, path);
  EXPECT_EQ(trainer.validation_samples(), 80);  // one clip and its mirror
  EXPECT_EQ(trainer.training_samples(), 240);
  config.max_validation_samples = 10;
  EXPECT_EQ(MoeTrainer(config, data, path).validation_samples(), 10);
}

// A held-out take unlike the training data holds nearly all of the validation loss, and the
// breakdown names it (Bandai Namco's only dance did this: RESULTS.md section 0b).
TEST(MoeTrainer, ValidationNamesTheTakeThatHoldsMostOfTheLoss) {
  const test::ScratchDir dir;
  MoeConfig config = test::small_config();
  config.validation_fraction = 0.25;  // 2 of the 8 sources
  const std::string plain = test::write_moe_dataset(dir, "plain.mibdata", 320, 1, 16);
  const DatasetReader plain_data(plain);
  const std::vector<std::string> held = MoeTrainer(config, plain_data, plain).validation_takes();
  ASSERT_EQ(held.size(), 2u);
  const int outlier = std::stoi(held[1].substr(4));  // "clip<k>.bvh"

  // The same draw of X and A, one held-out source 100 higher: the split depends only on the
  // seed and the sequences' sizes, so the same two takes are held out.
  const std::string odd =
      test::write_moe_dataset(dir, "odd.mibdata", 320, 1, 16, 5, false, outlier);
  const DatasetReader data(odd);
  MoeTrainer trainer(config, data, odd);
  EXPECT_EQ(trainer.validation_takes(), held);
  const std::optional<MoeEpochReport> report = trainer.train_epoch();
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->validation_worst_take, held[1]);
  EXPECT_GT(report->validation_worst_share, 0.9);

  const MoeTrainer::ValidationBreakdown breakdown = trainer.validation_breakdown();
  EXPECT_EQ(breakdown.loss, trainer.validation_loss());
  EXPECT_DOUBLE_EQ(breakdown.loss, report->validation_loss);
  ASSERT_EQ(breakdown.take_shares.size(), 2u);
  EXPECT_EQ(breakdown.take_shares[0].first, held[1]);
  EXPECT_EQ(breakdown.take_shares[1].first, held[0]);
  EXPECT_NEAR(breakdown.take_shares[0].second + breakdown.take_shares[1].second, 1.0, 1e-12);

  // Without the outlier no take dominates that much.
  MoeTrainer even(config, plain_data, plain);
  ASSERT_TRUE(even.train_epoch().has_value());
  EXPECT_LT(even.history().back().validation_worst_share, 0.9);
}

TEST(MoeConfig, ParsesKnownKeysAndRejectsOthers) {
  const MoeConfig c =
      parse_config_json(R"({"experts": 4, "hidden": 256, "phases": "none"})", "c.json");
  EXPECT_EQ(c.experts, 4);
  EXPECT_EQ(c.hidden, 256);
  EXPECT_EQ(c.phases, "none");
  EXPECT_EQ(c.batch_size, MoeConfig{}.batch_size);
  EXPECT_EQ(format_config_json(parse_config_json(format_config_json(c), "x")),
            format_config_json(c));
  try {
    parse_config_json(R"({"expert": 4})", "c.json");
    FAIL() << "an unknown key was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("c.json: unknown key \"expert\""), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parse_config_json(R"({"dropout": 1.5})", "c.json"), Error);
  EXPECT_THROW(parse_config_json(R"({"phase_dropout": -0.1})", "c.json"), Error);
  EXPECT_THROW(parse_config_json(R"({"phase_dropout": 1.1})", "c.json"), Error);
  EXPECT_EQ(parse_config_json(R"({"phase_dropout": 0.3})", "c.json").phase_dropout, 0.3);
  EXPECT_THROW(parse_config_json(R"({"phase_jitter": 1.5})", "c.json"), Error);
  EXPECT_THROW(parse_config_json(R"({"phase_jitter_turn": 0.6})", "c.json"), Error);
  EXPECT_THROW(parse_config_json(R"({"phase_jitter_scale": -0.1})", "c.json"), Error);
  EXPECT_EQ(parse_config_json(R"({"phase_jitter": 0.5})", "c.json").phase_jitter, 0.5);
  EXPECT_THROW(parse_config_json(R"({"phase_rollout": 1.5})", "c.json"), Error);
  EXPECT_THROW(parse_config_json(R"({"phase_rollout_steps": 0})", "c.json"), Error);
  EXPECT_THROW(parse_config_json(R"({"phase_rollout_steps": 121})", "c.json"), Error);
  EXPECT_EQ(parse_config_json(R"({"phase_rollout_steps": 2})", "c.json").phase_rollout_steps, 2);
  EXPECT_EQ(MoeConfig{}.phase_dropout, 0.0);  // older checkpoints' configs parse unchanged
  EXPECT_THROW(parse_config_json(R"({"hidden": "big"})", "c.json"), Error);
  EXPECT_THROW(parse_config_json("[1]", "c.json"), Error);
  EXPECT_THROW(parse_config_json("{", "c.json"), Error);
}

}  // namespace
}  // namespace mib::train

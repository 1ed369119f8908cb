// PAE checkpoints as model files: what they record, that loading reproduces the trained network,
// and the errors for files that are not checkpoints.
#include "mib/train/pae_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/train/pae_trainer.h"
#include "synthetic_walk.h"

namespace mib::train {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(MIB_BINARY_DIR) / name).string();
}

// The message of the mib::Error that `load` throws for `path`.
std::string load_error(const std::string& path) {
  try {
    PaeModel::load(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PaeModel, LoadsWhatTheTrainerSaved) {
  set_torch_threads(1);
  const std::vector<PaeClip> clips =
      test::synthetic_pae_clips(test::make_synthetic_walk(1.5, 3.0), true);
  PaeOptions options;
  options.channels = 3;
  options.epochs = 1;
  options.max_windows_per_epoch = 64;
  const PaeDataset dataset(clips, window_samples(options.window_s, 30.0));
  PaeTrainer trainer(options, dataset.num_joints(), 30.0, "{\"name\": \"synthetic\"}");
  trainer.train_epoch(dataset);
  const std::string path = temp_path("pae_model_test.pt");
  trainer.save(path);

  const PaeModel model = PaeModel::load(path);
  EXPECT_EQ(model.options().channels, 3);
  EXPECT_EQ(model.options().max_windows_per_epoch, 64);
  EXPECT_EQ(model.num_joints(), dataset.num_joints());
  EXPECT_EQ(model.fps(), 30.0);
  EXPECT_EQ(model.window_samples(), 61);
  EXPECT_EQ(model.epochs_trained(), 1);
  EXPECT_EQ(model.profile_json(), "{\"name\": \"synthetic\"}");

  const PhaseSeries loaded = model.extract(clips[0].curves);
  const PhaseSeries trained = trainer.model().extract(clips[0].curves);
  ASSERT_EQ(loaded.num_frames(), clips[0].curves.rows());
  ASSERT_EQ(loaded.num_channels(), 3);
  EXPECT_EQ(loaded.fps, 30.0);
  EXPECT_EQ(loaded.phase, trained.phase);
  EXPECT_EQ(loaded.frequency, trained.frequency);
  EXPECT_EQ(loaded.amplitude, trained.amplitude);
  EXPECT_EQ(loaded.offset, trained.offset);
  EXPECT_GE(loaded.phase.minCoeff(), 0.0f);
  EXPECT_LT(loaded.phase.maxCoeff(), 1.0f);
  EXPECT_GE(loaded.frequency.minCoeff(), 0.0f);

  // Curves of another skeleton are refused.
  EXPECT_THROW(model.extract(Eigen::MatrixXf::Zero(10, 9)), Error);

  // A truncated checkpoint is not a checkpoint.
  const std::string bytes = read_file(path);
  const std::string truncated = temp_path("pae_model_test_truncated.pt");
  write_file_atomically(truncated, bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(load_error(truncated).find("not a PAE checkpoint"), std::string::npos);
  std::filesystem::remove(truncated);
  std::filesystem::remove(path);
}

TEST(PaeModel, RefusesFilesThatAreNotCheckpoints) {
  EXPECT_NE(load_error(temp_path("no_such_model.pt")).find("no such model file"),
            std::string::npos);
  const std::string text = temp_path("pae_model_test_text.pt");
  write_file_atomically(text, "HIERARCHY\nROOT Hips\n");
  EXPECT_NE(load_error(text).find("not a PAE checkpoint"), std::string::npos);
  std::filesystem::remove(text);
}

TEST(PaeTrainer, RejectsDataThatDoNotFitOrChanged) {
  set_torch_threads(1);
  const std::vector<PaeClip> clips =
      test::synthetic_pae_clips(test::make_synthetic_walk(1.5, 3.0), true);
  PaeOptions options;
  options.channels = 2;
  options.max_windows_per_epoch = 40;
  const PaeDataset dataset(clips, 61);
  PaeTrainer trainer(options, dataset.num_joints(), 30.0);
  trainer.train_epoch(dataset);
  // Other windows (a different clip length) are other data.
  const std::vector<PaeClip> longer =
      test::synthetic_pae_clips(test::make_synthetic_walk(1.5, 4.0), true);
  EXPECT_THROW(trainer.train_epoch(PaeDataset(longer, 61)), Error);
  // Windows of another length do not fit the network.
  PaeTrainer fresh(options, dataset.num_joints(), 30.0);
  EXPECT_THROW(fresh.train_epoch(PaeDataset(clips, 31)), Error);
  options.channels = 0;
  EXPECT_THROW(PaeTrainer(options, 11, 30.0), Error);
}

}  // namespace
}  // namespace mib::train

// `mib train-delta`: train the learned residual interpolation (runtime/delta_model.h) on BVH
// clips.
//
//   mib train-delta --train FILES/DIRS [--validation FILES/DIRS] [--splits] [--mirror]
//                   [--reverse] --out M.mibdelta
//                   [--steps N] [--batch B] [--hidden 768,768,768] [--lengths 5,45] ...
//                   [--resume | --force]
//
// The checkpoint is <out>.ckpt (saved every --checkpoint-minutes, on Ctrl-C and at the end) and
// the log <out>.log; <out> always holds the model with the lowest validation loss so far.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/core/clip_ops.h"
#include "mib/core/mirror.h"
#include "mib/eval/eval_clips.h"
#include "mib/eval/progress.h"
#include "mib/offline/dataset_split.h"
#include "mib/offline/error.h"
#include "mib/runtime/delta_model.h"
#include "mib/train/delta_trainer.h"
#include "training_run.h"

namespace mib::cli {
namespace {

struct TrainDeltaOptions {
  std::vector<std::string> train;
  std::vector<std::string> validation;
  bool splits = false;
  bool mirror = false;
  bool reverse = false;
  std::string out;
  std::vector<int> lengths;  // min, max
  double checkpoint_minutes = 5.0;
  bool resume = false;
  bool force = false;
  bool quiet = false;
  train::DeltaTrainOptions run;
};

std::vector<Clip> read_clips(const char* what, const std::vector<std::string>& arguments,
                             bool splits, DatasetSplit split, int threads) {
  std::vector<std::string> paths = eval::expand_motion_inputs(arguments);
  if (splits) {
    paths = select_split(paths, split);
    if (paths.empty()) {
      throw Error(fmt::format("--splits: none of the {} files is in the {} split", what,
                              dataset_split_name(split)));
    }
  }
  eval::ProgressLine progress(stderr, isatty(fileno(stderr)) != 0);
  progress.start(fmt::format("reading {} files", what));
  std::vector<eval::EvalClip> read = eval::read_eval_clips(
      paths, threads, [&](int done, int total) { progress.update("", done, total, "files"); });
  progress.finish();
  std::vector<Clip> clips;
  for (eval::EvalClip& clip : read) clips.push_back(std::move(clip.clip));
  return clips;
}

bool export_best(const train::DeltaTrainer& trainer, const std::string& path, RunLog& log) {
  std::string error;
  if (write_delta_model(path, trainer.best_model(), &error)) return true;
  log.line("model not exported (the checkpoint is kept): " + error, "# ");
  std::fprintf(stderr, "mib: warning: model not exported: %s\n", error.c_str());
  return false;
}

void run_train_delta(TrainDeltaOptions options) {
  namespace fs = std::filesystem;
  check_training_output(options.out, options.resume, options.force);
  const std::string checkpoint = options.out + ".ckpt";
  if (options.resume && !fs::exists(checkpoint)) {
    throw Error("--resume: " + checkpoint + " does not exist (train without --resume first)");
  }
  if (!options.resume && !options.force && (fs::exists(options.out) || fs::exists(checkpoint))) {
    throw Error(options.out +
                " exists: pass --resume to continue its training, or --force to start afresh");
  }
  if (!options.lengths.empty()) {
    if (options.lengths.size() != 2) throw Error("--lengths: expected MIN,MAX");
    options.run.min_length = options.lengths[0];
    options.run.max_length = options.lengths[1];
  }
  if (std::string e = options.run.validate(); !e.empty()) throw Error(e);

  std::vector<Clip> train = read_clips("training", options.train, options.splits,
                                       DatasetSplit::kTrain, options.run.threads);
  std::vector<Clip> validation;
  if (!options.validation.empty()) {
    validation = read_clips("validation", options.validation, options.splits, DatasetSplit::kTest,
                            options.run.threads);
  }
  if (options.mirror) {
    // Each training clip once more, mirrored left to right (joints paired by name): twice the
    // motion to learn from. Any vertical plane will do, the windows are seen from the ground.
    const size_t originals = train.size();
    for (size_t i = 0; i < originals; ++i) {
      const MirrorMap map = mirror_map_from_names(train[i].skeleton);
      if (std::all_of(map.begin(), map.end(),
                      [&, j = 0](int partner) mutable { return partner == j++; })) {
        throw Error("--mirror: no left/right joint pairs found in the joint names of the clips");
      }
      train.push_back(mirror_clip(train[i], map));
    }
  }
  if (options.reverse) {
    // Each training clip (mirrored ones too) once more played backwards: twice the windows
    // again; the validation clips stay as they are.
    const size_t forward = train.size();
    for (size_t i = 0; i < forward; ++i) train.push_back(reverse_clip(train[i]));
  }
  const size_t train_clips = train.size(), validation_clips = validation.size();
  train::DeltaTrainer trainer(options.run, std::move(train), std::move(validation));
  if (options.resume) trainer.resume(checkpoint);
  if (trainer.finished()) {
    std::fprintf(stderr, "mib: %s has already trained its %lld steps; pass --steps N to go on\n",
                 options.out.c_str(), trainer.options().steps);
    return;
  }
  RunLog log(options.out + ".log");
  log.line(fmt::format("{} step {} of {}: {} training clips, {} validation clips, {} parameters, "
                       "{} threads",
                       options.resume ? "resuming at" : "training from", trainer.steps_done() + 1,
                       options.run.steps, train_clips, validation_clips, trainer.parameter_count(),
                       options.run.threads),
           "# ");
  if (!options.resume) log.raw("# step train_loss validation_loss seconds lr");
  std::fprintf(stderr, "mib: %zu training clips, %zu validation clips; %lld parameters\n",
               train_clips, validation_clips, trainer.parameter_count());

  catch_stop_signals();
  eval::ProgressLine progress(stderr, isatty(fileno(stderr)) != 0);
  if (!options.quiet) progress.start("training");
  using Clock = std::chrono::steady_clock;
  const Clock::time_point begin = Clock::now();
  Clock::time_point last_save = begin;
  const long long first_step = trainer.steps_done();
  bool stopped = false;
  trainer.train([&](const train::DeltaStepReport& report) {
    if (!options.quiet) {
      progress.update(fmt::format("step loss {:.5f}", report.loss), report.step - first_step,
                      options.run.steps - first_step, "steps");
    }
    if (report.validated) {
      const double seconds = std::chrono::duration<double>(Clock::now() - begin).count();
      log.raw(fmt::format("{} {:.6f} {:.6f} {:.1f} {:.4g}", report.step, report.loss,
                          report.validation_loss, seconds, report.learning_rate));
      if (report.best) export_best(trainer, options.out, log);
    }
    if (stop_signal() != 0) {
      stopped = true;
      return false;
    }
    if (std::chrono::duration<double>(Clock::now() - last_save).count() >
        60.0 * options.checkpoint_minutes) {
      trainer.save_checkpoint(checkpoint);
      last_save = Clock::now();
    }
    return true;
  });
  if (!options.quiet) progress.finish();
  trainer.save_checkpoint(checkpoint);
  release_stop_signals();
  if (stopped) {
    log.line(fmt::format("interrupted at step {}; checkpoint saved", trainer.steps_done()), "# ");
    throw Error(fmt::format("interrupted at step {}: saved {}; continue with --resume",
                            trainer.steps_done(), checkpoint));
  }
  export_best(trainer, options.out, log);
  std::fprintf(stderr, "mib: trained %lld steps; best validation loss %.6f; model %s, log %s.log\n",
               trainer.steps_done(), trainer.best_validation_loss(), options.out.c_str(),
               options.out.c_str());
}

}  // namespace

void register_train_delta_command(CLI::App& app) {
  auto options = std::make_shared<TrainDeltaOptions>();
  CLI::App* command = app.add_subcommand(
      "train-delta",
      "Train the learned residual interpolation (mib eval --delta-model) on BVH clips");
  command->add_option("--train", options->train, "BVH files or folders to train on")
      ->required()
      ->type_name("FILES/DIRS");
  command
      ->add_option("--validation", options->validation,
                   "BVH files or folders whose windows pick the model exported (lowest loss)")
      ->type_name("FILES/DIRS");
  command->add_flag("--splits", options->splits,
                    "Keep only the training takes of --train and the test takes of "
                    "--validation, by the project's fixed splits");
  command->add_flag("--mirror", options->mirror,
                    "Also train on every training clip mirrored left to right (joints paired by "
                    "their names)");
  command->add_flag("--reverse", options->reverse,
                    "Also train on every training clip (and its mirror) played backwards");
  command->add_option("--out", options->out, "The model file to write (.mibdelta)")
      ->required()
      ->type_name("M");
  train::DeltaTrainOptions& run = options->run;
  command->add_option("--steps", run.steps, "Training steps (batches)")->capture_default_str();
  command->add_option("--batch", run.batch, "Windows per step")->capture_default_str();
  command->add_option("--hidden", run.hidden, "Hidden layer widths (default 768,768,768)")
      ->delimiter(',')
      ->type_name("W,W,...");
  command->add_option("--lengths", options->lengths, "Gap lengths trained on (default 5,45)")
      ->delimiter(',')
      ->type_name("MIN,MAX");
  command->add_option("--context", run.context_frames, "Poses before the gap the network reads")
      ->capture_default_str();
  command->add_option("--control-points", run.control_points, "Corrections per gap")
      ->capture_default_str();
  command->add_option("--learning-rate", run.learning_rate, "Peak AdamW learning rate")
      ->capture_default_str();
  command->add_option("--warmup", run.warmup_steps, "Steps of linear warm-up")
      ->capture_default_str();
  command->add_option("--weight-decay", run.weight_decay, "AdamW weight decay")
      ->capture_default_str();
  command
      ->add_option("--validation-windows", run.validation_windows,
                   "Fixed windows drawn from the validation clips")
      ->capture_default_str();
  command->add_option("--validate-every", run.validate_every, "Steps between validations")
      ->capture_default_str();
  command
      ->add_option("--scored-frames", run.scored_frames,
                   "Gap frames of each window in the loss, drawn at random (0: all)")
      ->capture_default_str();
  command
      ->add_option("--dropout", run.dropout,
                   "Fraction of hidden units dropped in training (regularisation)")
      ->capture_default_str();
  command
      ->add_option("--input-noise", run.input_noise,
                   "Gaussian noise on the normalised inputs in training (regularisation)")
      ->capture_default_str();
  command->add_flag("--global-positions,!--no-global-positions", run.global_positions,
                    "Also read the joints' global positions (forward kinematics) of the poses "
                    "(default on)");
  command->add_flag("--difference-inputs,!--no-difference-inputs", run.difference_inputs,
                    "Read the context as velocities and the key as its offset from the last pose "
                    "(default on)");
  command
      ->add_option("--time-warp", run.time_warp,
                   "Train on windows played up to 1+W times faster or slower (0: off)")
      ->capture_default_str();
  command
      ->add_option("--weight-average", run.weight_average,
                   "Validate and export a moving average of the weights with this decay per "
                   "step, e.g. 0.999 (0: off)")
      ->capture_default_str();
  command
      ->add_option("--rotation-weight", run.rotation_weight,
                   "Weight of the loss's global rotation term against its position term's 1")
      ->capture_default_str();
  command->add_option("--seed", run.seed, "Seed of the weights and the windows")
      ->capture_default_str();
  command->add_option("--threads", run.threads, "LibTorch threads")->capture_default_str();
  command
      ->add_option("--checkpoint-minutes", options->checkpoint_minutes,
                   "Minutes between checkpoints")
      ->capture_default_str();
  command->add_flag("--resume", options->resume, "Continue the training saved in <out>.ckpt");
  command->add_flag("--force", options->force, "Start afresh over an existing <out>");
  command->add_flag("-q,--quiet", options->quiet, "No progress line on stderr");
  command->footer(
      "Ctrl-C stops after the current step and saves <out>.ckpt; --resume (with the same\n"
      "files and options) continues exactly where it stopped.\n"
      "Example (LaFAN1 subjects 1-3, mirrored too; subject 4 for validation):\n"
      "  mib train-delta --train lafan1/full/*_subject[123].bvh \\\n"
      "                  lafan1/segments/*_subject[123]_*.bvh --mirror \\\n"
      "                  --validation lafan1/full/*_subject4.bvh --out lafan1.mibdelta");
  command->callback([options] { run_train_delta(*options); });
}

}  // namespace mib::cli

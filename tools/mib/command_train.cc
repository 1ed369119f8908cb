// `mib train`: train the phase-gated mixture-of-experts in-betweening network on a dataset file.
//
//   mib train --dataset D.mibdata --out model.mib [--config C.json] [--resume | --force]
//             [--seed S] [--epochs N] [--threads T] [--max-samples-per-epoch N]
//             [--precision float32|float16|bfloat16] [--quiet]
//
// Beside --out it keeps <out>.ckpt (weights, optimiser state and position, rewritten atomically
// after every epoch, every few minutes inside one, and on Ctrl-C) and <out>.log (one line per
// epoch). The runtime model is exported to --out after every epoch, so a usable model always
// exists. docs/training.md describes the options and the files.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "mib/eval/progress.h"
#include "mib/offline/bvh.h"
#include "mib/offline/dataset_file.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"
#include "mib/runtime/model.h"
#include "mib/train/moe_config.h"
#include "mib/train/moe_trainer.h"
#include "openmp_env.h"
#include "training_run.h"

namespace mib::cli {
namespace {

struct TrainOptions {
  std::string dataset;
  std::string out;
  std::string config;
  std::string profile;  // the character, for datasets that do not record it
  std::string skeleton;
  bool resume = false;
  bool force = false;
  bool quiet = false;
  // Command-line overrides of the config (applied when given).
  std::uint64_t seed = 0;
  int epochs = 0;
  int threads = 0;
  long long max_samples = 0;
  std::string precision;
  double phase_dropout = 0.0;
  double phase_jitter = 0.0;
  double phase_rollout = 0.0;
  const CLI::Option* seed_option = nullptr;
  const CLI::Option* phase_dropout_option = nullptr;
  const CLI::Option* phase_jitter_option = nullptr;
  const CLI::Option* phase_rollout_option = nullptr;
  const CLI::Option* epochs_option = nullptr;
  const CLI::Option* threads_option = nullptr;
  const CLI::Option* max_samples_option = nullptr;
  const CLI::Option* precision_option = nullptr;
};

std::string loss_text(double loss) {
  return std::isfinite(loss) ? fmt::format("{:.6f}", loss) : std::string("-");
}

train::MoeConfig fresh_config(const TrainOptions& options) {
  train::MoeConfig config;
  if (!options.config.empty()) config = train::read_config(options.config);
  if (options.seed_option->count() > 0) config.seed = options.seed;
  if (options.epochs_option->count() > 0) config.epochs = options.epochs;
  if (options.threads_option->count() > 0) config.threads = options.threads;
  if (options.max_samples_option->count() > 0) config.max_samples_per_epoch = options.max_samples;
  if (options.precision_option->count() > 0) config.precision = options.precision;
  if (options.phase_dropout_option->count() > 0) config.phase_dropout = options.phase_dropout;
  if (options.phase_jitter_option->count() > 0) config.phase_jitter = options.phase_jitter;
  if (options.phase_rollout_option->count() > 0) config.phase_rollout = options.phase_rollout;
  if (const std::string problem = train::validate_config(config); !problem.empty()) {
    throw Error(problem);
  }
  return config;
}

// With --resume the checkpoint's config rules; what would change the run's results must agree
// with it, so a user never believes a run used settings it did not.
void check_resumed_config(const TrainOptions& options, const train::MoeConfig& saved,
                          const std::string& checkpoint) {
  auto differs = [&](const std::string& what) {
    return Error(fmt::format(
        "{} differs from the run saved in {}:\n{}\ndrop it to resume, or use --force to start "
        "a new training",
        what, checkpoint, train::format_config_json(saved)));
  };
  if (!options.config.empty()) {
    train::MoeConfig given = train::read_config(options.config);
    given.epochs = saved.epochs;
    given.threads = saved.threads;
    given.precision = saved.precision;
    if (options.phase_dropout_option->count() > 0) given.phase_dropout = saved.phase_dropout;
    if (train::format_config_json(given) != train::format_config_json(saved)) {
      throw differs("--config " + options.config);
    }
  }
  if (options.seed_option->count() > 0 && options.seed != saved.seed) throw differs("--seed");
  if (options.phase_jitter_option->count() > 0 && options.phase_jitter != saved.phase_jitter) {
    throw differs("--phase-jitter");
  }
  if (options.phase_rollout_option->count() > 0 && options.phase_rollout != saved.phase_rollout) {
    throw differs("--phase-rollout");
  }
  if (options.max_samples_option->count() > 0 &&
      options.max_samples != saved.max_samples_per_epoch) {
    throw differs("--max-samples-per-epoch");
  }
}

// Exports the runtime model; a failure is reported and training goes on (the checkpoint stays).
bool export_model(const train::MoeTrainer& trainer, const std::string& path, RunLog& log) {
  std::string error;
  try {
    const RuntimeModel model = trainer.runtime_model();
    if (write_model(path, model, model.precision, &error)) return true;
  } catch (const Error& e) {
    error = e.what();
  }
  const std::string message = "model not exported (the checkpoint is kept): " + error;
  log.line(message, "# ");
  std::fprintf(stderr, "mib: warning: %s\n", message.c_str());
  return false;
}

// A line for the log and the console when one held-out take holds most of the validation loss
// (a take unlike anything left for training: the only dance of Bandai Namco's dataset 1 held
// 98 % of it in RESULTS.md section 0b, and the loss rose while the others' fell); empty otherwise.
std::string dominant_take_note(const train::MoeEpochReport& report, size_t held_out_takes) {
  constexpr double kDominantShare = 0.5;
  if (held_out_takes < 2 || report.validation_worst_share < kDominantShare) return {};
  return fmt::format(
      "validation: {:.0f} % of the loss is one of the {} held-out takes, {}: it is unlike what is "
      "left for training, and the loss says little about the others",
      100.0 * report.validation_worst_share, held_out_takes, report.validation_worst_take);
}

void run_train(const TrainOptions& options) {
  namespace fs = std::filesystem;
  check_training_output(options.out, options.resume, options.force);
  const fs::path out(options.out);
  const std::string checkpoint = options.out + ".ckpt";
  if (options.resume && !fs::exists(checkpoint)) {
    throw Error("--resume: " + checkpoint + " does not exist (train without --resume first)");
  }
  if (!options.resume && !options.force && (fs::exists(out) || fs::exists(checkpoint))) {
    throw Error(options.out +
                " exists: pass --resume to continue its training, or --force to start afresh");
  }

  // The config first: a bad one should fail before the dataset is checked.
  train::MoeConfig config;
  if (options.resume) {
    config = train::MoeTrainer::checkpoint_config(checkpoint);
    check_resumed_config(options, config, checkpoint);
  } else {
    config = fresh_config(options);
  }
  if (!fs::is_regular_file(options.dataset)) {
    throw Error(options.dataset + ": no such dataset file (make one with mib prepare)");
  }
  const DatasetReader data(options.dataset);
  std::unique_ptr<train::MoeTrainer> trainer;
  if (options.resume) {
    trainer = std::make_unique<train::MoeTrainer>(
        train::MoeTrainer::resume(checkpoint, data, options.dataset));
    if (options.epochs_option->count() > 0) trainer->set_epochs(options.epochs);
    if (options.threads_option->count() > 0) trainer->set_threads(options.threads);
    if (options.precision_option->count() > 0) trainer->set_precision(options.precision);
    if (options.phase_dropout_option->count() > 0) {
      trainer->set_phase_dropout(options.phase_dropout);
    }
  } else {
    trainer = std::make_unique<train::MoeTrainer>(config, data, options.dataset);
  }
  if (!options.profile.empty() || !options.skeleton.empty()) {
    if (options.profile.empty() || options.skeleton.empty()) {
      throw Error(
          "--profile and --skeleton go together (the character of a dataset that does "
          "not record it)");
    }
    Clip clip = read_bvh(options.skeleton);
    clip.frames.resize(1);  // the skeleton is what matters; keep one frame
    trainer->set_character(format_profile(read_profile(options.profile)), format_bvh(clip));
  }
  if (!trainer->has_character()) {
    std::fprintf(stderr,
                 "mib: warning: %s records no skeleton or profile, so no model can be exported "
                 "(only the checkpoint); rebuild it with mib prepare, or pass --profile and "
                 "--skeleton\n",
                 options.dataset.c_str());
  }
  const train::MoeConfig& run = trainer->config();
  const int epochs = run.epochs;
  if (trainer->finished()) {
    std::fprintf(stderr,
                 "mib: %s has already trained %d of %d epochs; pass --epochs N (more than %d) to "
                 "train on\n",
                 options.out.c_str(), trainer->epochs_done(), epochs, trainer->epochs_done());
    return;
  }

  RunLog log(options.out + ".log");
  const int first_epoch = trainer->epochs_done();
  const long long first_batch = trainer->batches_done_in_epoch();
  log.line(fmt::format("{} epoch {}{} of {}: {} ({} samples: {} training, {} validation), "
                       "{} network, {} parameters, {} threads",
                       options.resume ? "resuming at" : "training from", first_epoch + 1,
                       first_batch > 0 ? fmt::format(" batch {}", first_batch + 1) : "", epochs,
                       options.dataset, data.samples(), trainer->training_samples(),
                       trainer->validation_samples(), trainer->gated() ? "gated" : "plain",
                       trainer->parameter_count(), run.threads),
           "# ");
  log.line("config: " + train::format_config_json(run, -1), "# ");
  if (!options.resume) log.raw("# epoch train_loss validation_loss seconds samples_per_s lr");
  const long long per_epoch = trainer->samples_per_epoch();
  std::fprintf(stderr,
               "mib: %s: %lld samples (%lld training, %lld validation), input %d, output %d; %s "
               "network, %lld parameters; %lld samples per epoch, epochs %d-%d of %d\n",
               options.dataset.c_str(), data.samples(), trainer->training_samples(),
               trainer->validation_samples(), data.input_size(), data.output_size(),
               trainer->gated() ? "phase-gated" : "plain", trainer->parameter_count(), per_epoch,
               first_epoch + 1, epochs, epochs);

  // Ctrl-C or a kill stops after the current batch and saves the position.
  catch_stop_signals();
  const long long batch_size = run.batch_size;
  const long long total =
      per_epoch * (epochs - first_epoch) - std::min(per_epoch, first_batch * batch_size);
  eval::ProgressLine progress(stderr, isatty(fileno(stderr)) != 0);
  if (!options.quiet) progress.start("training");
  using Clock = std::chrono::steady_clock;
  Clock::time_point last_save = Clock::now();
  long long session_done = 0;
  while (!trainer->finished()) {
    const long long done_before = session_done;
    const std::optional<train::MoeEpochReport> report =
        trainer->train_epoch([&](const train::MoeBatchProgress& batch) {
          const long long in_session =
              batch.samples_done -
              (batch.epoch == first_epoch ? std::min(per_epoch, first_batch * batch_size) : 0);
          session_done = done_before + in_session;
          if (!options.quiet) {
            progress.update(fmt::format("epoch {}/{} batch {}/{} loss {:.5f}", batch.epoch + 1,
                                        epochs, batch.batch, batch.batches, batch.loss),
                            session_done, total, "samples");
          }
          if (stop_signal() != 0) return false;
          if (run.checkpoint_minutes > 0.0 &&
              std::chrono::duration<double>(Clock::now() - last_save).count() >
                  60.0 * run.checkpoint_minutes) {
            trainer->save_checkpoint(checkpoint);
            last_save = Clock::now();
          }
          return true;
        });
    if (!report) {
      trainer->save_checkpoint(checkpoint);
      if (!options.quiet) progress.finish();
      log.line(fmt::format("interrupted at epoch {} batch {}; checkpoint saved",
                           trainer->epochs_done() + 1, trainer->batches_done_in_epoch()),
               "# ");
      throw Error(fmt::format(
          "interrupted (signal {}) at epoch {}, batch {}: saved {}; continue with --resume",
          stop_signal(), trainer->epochs_done() + 1, trainer->batches_done_in_epoch(), checkpoint));
    }
    trainer->save_checkpoint(checkpoint);
    last_save = Clock::now();
    const bool exported = export_model(*trainer, options.out, log);
    const double rate = static_cast<double>(report->samples) / std::max(report->seconds, 1e-9);
    log.raw(fmt::format("{} {} {} {:.1f} {:.0f} {:.4g}", report->epoch + 1,
                        loss_text(report->train_loss), loss_text(report->validation_loss),
                        report->seconds, rate, report->learning_rate));
    if (!options.quiet) progress.finish();
    std::fprintf(stderr,
                 "mib: epoch %d/%d: train loss %s, validation loss %s, lr %.3g, %.1f s (%.0f "
                 "samples/s); saved %s\n",
                 report->epoch + 1, epochs, loss_text(report->train_loss).c_str(),
                 loss_text(report->validation_loss).c_str(), report->learning_rate, report->seconds,
                 rate, exported ? options.out.c_str() : checkpoint.c_str());
    if (const std::string note = dominant_take_note(*report, trainer->validation_takes().size());
        !note.empty()) {
      log.line(note, "# ");
      std::fprintf(stderr, "mib: %s\n", note.c_str());
    }
  }
  release_stop_signals();
  std::fprintf(stderr, "mib: trained %d epochs; model %s, log %s.log\n", trainer->epochs_done(),
               options.out.c_str(), options.out.c_str());
}

}  // namespace

void register_train_command(CLI::App& app) {
  auto options = std::make_shared<TrainOptions>();
  const train::MoeConfig defaults;
  CLI::App* command = app.add_subcommand(
      "train", "Train the phase-gated mixture-of-experts in-betweening network on a dataset");
  command->add_option("--dataset", options->dataset, "Training data (a .mibdata file from prepare)")
      ->required()
      ->type_name("D.mibdata");
  command
      ->add_option("--out", options->out,
                   "The runtime model to write; <out>.ckpt and <out>.log are kept beside it")
      ->required()
      ->type_name("model.mib");
  command
      ->add_option("--config", options->config,
                   "Training config JSON (every key optional; docs/training.md lists them)")
      ->type_name("C.json");
  command
      ->add_option("--profile", options->profile,
                   "With --skeleton: the character's profile, for a dataset that does not record "
                   "it (files made before it was added)")
      ->type_name("P.json");
  command
      ->add_option("--skeleton", options->skeleton,
                   "With --profile: a BVH clip with the dataset's skeleton")
      ->type_name("CLIP.bvh");
  command->add_flag("--resume", options->resume, "Continue the training saved in <out>.ckpt");
  command->add_flag("--force", options->force, "Start afresh even if --out exists");
  options->seed_option =
      command->add_option("--seed", options->seed, "Seed of weights, split, shuffles, dropout")
          ->default_str(std::to_string(defaults.seed));
  options->epochs_option =
      command->add_option("--epochs", options->epochs, "Total epochs (raise it to extend a run)")
          ->check(CLI::PositiveNumber)
          ->default_str(std::to_string(defaults.epochs));
  options->threads_option =
      command->add_option("--threads", options->threads, "LibTorch and BLAS threads")
          ->check(CLI::PositiveNumber)
          ->default_str(std::to_string(defaults.threads));
  options->max_samples_option =
      command
          ->add_option("--max-samples-per-epoch", options->max_samples,
                       "Samples per epoch, a fresh random subset each epoch (0 = all)")
          ->check(CLI::NonNegativeNumber)
          ->default_str("0");
  options->precision_option =
      command->add_option("--precision", options->precision, "Weights stored in the model file")
          ->check(CLI::IsMember({"float32", "float16", "bfloat16"}))
          ->default_str(defaults.precision);
  options->phase_dropout_option =
      command
          ->add_option("--phase-dropout", options->phase_dropout,
                       "Share of training samples whose phase input is zeroed (also when resuming: "
                       "fine-tunes a run)")
          ->check(CLI::Range(0.0, 1.0))
          ->default_str("0");
  options->phase_jitter_option =
      command
          ->add_option("--phase-jitter", options->phase_jitter,
                       "Share of training samples whose phases are turned and scaled per channel "
                       "(the config's phase_jitter_turn and phase_jitter_scale say how far)")
          ->check(CLI::Range(0.0, 1.0))
          ->default_str("0");
  options->phase_rollout_option =
      command
          ->add_option("--phase-rollout", options->phase_rollout,
                       "Share of training samples whose phases the network rolls out itself over "
                       "up to the config's phase_rollout_steps frames before them")
          ->check(CLI::Range(0.0, 1.0))
          ->default_str("0");
  command->add_flag("-q,--quiet", options->quiet, "No progress line on stderr (epoch lines stay)");
  command->footer(
      "The network follows the dataset's layout (phases, goal outputs, styles). After every\n"
      "epoch the checkpoint <out>.ckpt is saved, the model exported to <out> and a line appended\n"
      "to <out>.log; inside an epoch the checkpoint is also saved every checkpoint_minutes and on\n"
      "Ctrl-C, and --resume continues exactly where it stopped.\n"
      "Examples:\n"
      "  mib train --dataset lafan1-train.mibdata --out lafan1.mib\n"
      "  mib train --dataset bandai-train.mibdata --out bandai.mib --config train.json \\\n"
      "            --max-samples-per-epoch 200000 --threads 2\n"
      "  mib train --dataset lafan1-train.mibdata --out lafan1.mib --resume --epochs 200");
  command->callback([options] {
    ensure_passive_openmp_waits();
    run_train(*options);
  });
}

}  // namespace mib::cli

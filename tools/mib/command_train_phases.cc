// `mib train-phases`: train a Periodic Autoencoder (learned phases) on motion files.
//
//   mib train-phases --profile P.json --data DIR... --out pae.pt [--split train|test|all]
//                    [--epochs N] [--channels 5] [--window 2] [--max-windows N] [--seed S]
//                    [--resume | --force] [--threads 2]
//
// Every clip is used as captured and mirrored. The checkpoint is rewritten (atomically) after each
// epoch, so an interrupted run loses at most one epoch and `--resume` continues it exactly; a log
// of the run is appended to `<out>.log`. Progress goes to stderr.
#include <fmt/core.h>
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/eval/progress.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"
#include "mib/train/pae_dataset.h"
#include "mib/train/pae_input.h"
#include "mib/train/pae_options.h"
#include "mib/train/pae_trainer.h"
#include "phase_inputs.h"
#include "training_run.h"

namespace mib::cli {
namespace {

struct TrainPhasesOptions {
  std::string profile;
  std::vector<std::string> data;
  std::string out;
  std::string split = "train";
  train::PaeOptions pae = train::default_options();
  int threads = 2;
  bool resume = false;
  bool force = false;
  bool quiet = false;
  // The options given on the command line, to compare with a checkpoint's on --resume.
  std::vector<const CLI::Option*> model_options;
  const CLI::Option* epochs_option = nullptr;
};

// With --resume the checkpoint's options rule; an option given again must agree with them, so a
// user never believes a run used settings it did not.
void check_resumed_options(const TrainPhasesOptions& options, const train::PaeOptions& saved) {
  const train::PaeOptions& given = options.pae;
  for (const CLI::Option* option : options.model_options) {
    if (option->count() == 0) continue;
    const std::string name = option->get_name();
    bool same = true;
    if (name == "--channels") same = given.channels == saved.channels;
    if (name == "--window") same = given.window_s == saved.window_s;
    if (name == "--cutoff") same = given.cutoff_hz == saved.cutoff_hz;
    if (name == "--batch") same = given.batch_size == saved.batch_size;
    if (name == "--lr") same = given.learning_rate == saved.learning_rate;
    if (name == "--max-windows") same = given.max_windows_per_epoch == saved.max_windows_per_epoch;
    if (name == "--seed") same = given.seed == saved.seed;
    if (!same) {
      throw Error(fmt::format(
          "{} differs from the checkpoint's {} (options):\n{}\ndrop it to resume, or use --force "
          "to start a new training",
          name, options.out, train::format_options_json(saved)));
    }
  }
}

void run_train_phases(const TrainPhasesOptions& options) {
  namespace fs = std::filesystem;
  if (options.threads < 1) throw Error("--threads must be at least 1");
  check_training_output(options.out, options.resume, options.force);
  const fs::path out(options.out);
  if (options.resume && !fs::exists(out)) {
    throw Error("--resume: " + options.out + " does not exist (train without --resume first)");
  }
  if (!options.resume && !options.force && fs::exists(out)) {
    throw Error(options.out +
                " exists: pass --resume to continue its training, or --force to start afresh");
  }
  if (!options.resume && options.profile.empty()) {
    throw Error("--profile is required (e.g. profiles/bandai-namco.json)");
  }
  train::set_torch_threads(options.threads);

  // The training state first: a bad checkpoint should fail before minutes of reading.
  std::unique_ptr<train::PaeTrainer> trainer;
  if (options.resume) {
    trainer = std::make_unique<train::PaeTrainer>(train::PaeTrainer::resume(options.out));
    check_resumed_options(options, trainer->options());
    if (options.epochs_option->count() > 0) trainer->set_epochs(options.pae.epochs);
    if (trainer->finished()) {
      std::fprintf(stderr,
                   "mib: %s has already trained %d of %d epochs; pass --epochs N (more than %d) "
                   "to train on\n",
                   options.out.c_str(), trainer->epochs_done(), trainer->options().epochs,
                   trainer->epochs_done());
      return;
    }
  } else if (const std::string problem = train::validate_options(options.pae); !problem.empty()) {
    throw Error(problem);
  }
  const train::PaeOptions& pae = trainer ? trainer->options() : options.pae;

  const std::vector<std::string> files = phase_input_files(options.data, options.split);
  const Clip first = read_bvh(files.front());
  SkeletonProfile profile;
  if (!options.profile.empty()) {
    profile = read_profile_for(options.profile, first, files.front());
  } else {
    const train::PaeModel model = trainer->model();
    profile = parse_profile_for(model.profile_json(), options.out + " (its recorded profile)",
                                first, files.front());
  }
  const std::string profile_json = format_profile(profile);
  if (trainer && !options.profile.empty() && profile_json != trainer->model().profile_json()) {
    throw Error("--profile " + options.profile + " differs from the profile " + options.out +
                " was trained with; drop --profile to resume with the recorded one");
  }

  eval::ProgressLine progress(stderr, isatty(fileno(stderr)) != 0);
  if (!options.quiet) progress.start(fmt::format("reading {} split", options.split));
  const std::vector<train::PaeClip> clips = train::read_pae_clips(
      files, profile, pae.cutoff_hz, /*mirrored=*/true, options.threads, [&](int done, int total) {
        if (!options.quiet) progress.update("", done, total, "files");
      });
  if (!options.quiet) progress.finish();
  const int samples = train::window_samples(pae.window_s, profile.frame_rate);
  // Clips shorter than one window would mostly teach the network the repeated end frames.
  const train::PaeDataset dataset(clips, samples, samples);
  if (dataset.num_clips() == 0) {
    throw Error(
        fmt::format("every clip is shorter than one window ({} frames, {} s): nothing to "
                    "train on",
                    samples, pae.window_s));
  }
  if (!trainer) {
    trainer = std::make_unique<train::PaeTrainer>(pae, dataset.num_joints(), profile.frame_rate,
                                                  profile_json);
  }

  RunLog log(options.out + ".log");
  const long long per_epoch = trainer->windows_per_epoch(dataset);
  const int first_epoch = trainer->epochs_done();
  const int epochs = trainer->options().epochs;
  log.line(fmt::format("{} {} (profile {}, {} threads)",
                       options.resume ? "resuming at epoch" : "training from epoch",
                       first_epoch + 1, profile.name, options.threads));
  log.line(
      fmt::format("data: {} files ({} split) under {}: {}; {} clips shorter than {} frames "
                  "skipped",
                  files.size(), options.split, fmt::join(options.data, " "), dataset.fingerprint(),
                  dataset.num_skipped(), samples));
  log.line("options: " + train::format_options_json(trainer->options(), -1));
  std::fprintf(stderr,
               "mib: %lld windows from %d clips (%zu files and their mirrors, %d too short); %lld "
               "windows per epoch, epochs %d-%d of %d\n",
               dataset.num_windows(), dataset.num_clips(), files.size(), dataset.num_skipped(),
               per_epoch, first_epoch + 1, epochs, epochs);

  const long long total = per_epoch * (epochs - first_epoch);
  if (!options.quiet) progress.start("training");
  while (!trainer->finished()) {
    const long long before = per_epoch * (trainer->epochs_done() - first_epoch);
    const train::PaeEpochReport report =
        trainer->train_epoch(dataset, [&](const train::PaeBatchProgress& batch) {
          if (options.quiet) return;
          progress.update(
              fmt::format("epoch {}/{} loss {:.5f}", batch.epoch + 1, epochs, batch.loss),
              before + batch.windows_done, total, "windows");
        });
    trainer->save(options.out);
    const std::string summary =
        fmt::format("epoch {}/{}: loss {:.6f}, lr {:.3g}, {:.1f} s ({:.0f} windows/s)",
                    report.epoch + 1, epochs, report.loss, report.learning_rate, report.seconds,
                    static_cast<double>(report.windows) / report.seconds);
    log.line(summary + "; saved");
    if (!options.quiet) progress.finish();
    std::fprintf(stderr, "mib: %s; saved %s\n", summary.c_str(), options.out.c_str());
  }
  if (!options.quiet) progress.finish();
  std::fprintf(stderr, "mib: trained %d epochs; model %s, log %s.log\n", trainer->epochs_done(),
               options.out.c_str(), options.out.c_str());
}

}  // namespace

void register_train_phases_command(CLI::App& app) {
  auto options = std::make_shared<TrainPhasesOptions>();
  CLI::App* command = app.add_subcommand(
      "train-phases", "Train a Periodic Autoencoder (learned phases) on motion files");
  command
      ->add_option("--profile", options->profile,
                   "Skeleton profile JSON (units, frame rate, mirror pairs); required unless "
                   "--resume")
      ->type_name("P.json");
  command->add_option("--data", options->data, "Folders (searched recursively) or BVH files")
      ->required()
      ->type_name("DIR");
  command->add_option("--out", options->out, "The checkpoint to write (model + optimiser)")
      ->required()
      ->type_name("pae.pt");
  command
      ->add_option("--split", options->split,
                   "Which clips: train, test or all (Bandai Namco take ids ending in 0, LaFAN1 "
                   "subject 4 and the five listed dog takes are test)")
      ->check(CLI::IsMember({"train", "test", "all"}))
      ->capture_default_str();
  train::PaeOptions& pae = options->pae;
  options->epochs_option =
      command->add_option("--epochs", pae.epochs, "Total epochs (raise it to extend a --resume)")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
  options->model_options = {
      command->add_option("--channels", pae.channels, "Phase channels")->capture_default_str(),
      command->add_option("--window", pae.window_s, "Window length in seconds")
          ->capture_default_str(),
      command->add_option("--cutoff", pae.cutoff_hz, "Low-pass of the velocities (Hz; 0 = none)")
          ->capture_default_str(),
      command->add_option("--batch", pae.batch_size, "Windows per optimiser step")
          ->capture_default_str(),
      command->add_option("--lr", pae.learning_rate, "Peak learning rate")->capture_default_str(),
      command
          ->add_option("--max-windows", pae.max_windows_per_epoch,
                       "Windows per epoch, a fresh random subset each epoch (0 = all)")
          ->capture_default_str(),
      command->add_option("--seed", pae.seed, "Seed of the weights and shuffles")
          ->capture_default_str(),
  };
  command->add_flag("--resume", options->resume, "Continue the training saved in --out");
  command->add_flag("--force", options->force, "Start afresh even if --out exists");
  command->add_option("--threads", options->threads, "LibTorch and file-reading threads")
      ->capture_default_str();
  command->add_flag("-q,--quiet", options->quiet, "No progress bar on stderr (epoch lines stay)");
  command->footer(
      "Each clip is used as captured and mirrored. The checkpoint is saved after every epoch;\n"
      "--resume continues exactly where it stopped (same files, split and profile). A log is\n"
      "appended to <out>.log. Clips shorter than one window are skipped.\n"
      "Examples:\n"
      "  mib train-phases --profile profiles/bandai-namco.json --data $MIB_DATA/bandai-namco \\\n"
      "                   --out pae-bandai.pt\n"
      "  mib train-phases --profile profiles/lafan1.json --data $MIB_DATA/lafan1 \\\n"
      "                   --out pae-lafan1.pt --epochs 10 --max-windows 60000\n"
      "  mib train-phases --data $MIB_DATA/lafan1 --out pae-lafan1.pt --resume --epochs 20");
  command->callback([options] { run_train_phases(*options); });
}

}  // namespace mib::cli

// `mib eval`: score in-betweening methods on the LaFAN1 benchmark or the long-transition protocol.
//
//   mib eval --protocol lafan1|long --train FILES/DIRS... --test FILES/DIRS...
//            (--model M | --baseline interp|zerovel [--baseline ...]) [--profile P.json]
//            [--lengths 30,60,90] [--json out.json] [--report out.md]
//
// Several methods in one run share the reading, the windows and the training statistics, and the
// report compares them. A summary table goes to stdout, progress to stderr.
#include <fmt/core.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/eval/baselines.h"
#include "mib/eval/delta_in_betweener.h"
#include "mib/eval/eval_clips.h"
#include "mib/eval/in_betweener.h"
#include "mib/eval/model_in_betweener.h"
#include "mib/eval/progress.h"
#include "mib/eval/protocol.h"
#include "mib/eval/report.h"
#include "mib/eval/results_json.h"
#include "mib/offline/dataset_split.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"

namespace mib::cli {
namespace {

struct EvalCommandOptions {
  std::string protocol = "lafan1";
  std::vector<std::string> train;
  std::vector<std::string> test;
  std::vector<std::string> models;
  std::vector<std::string> delta_models;  // learned residual interpolation (mib train-delta)
  bool delta_mirror_average = false;      // each window also mirrored, the answers averaged
  std::vector<std::string> baselines;
  std::string profile;
  std::vector<int> lengths;
  std::string json;
  std::string report;
  int threads = 2;
  bool splits = false;
  bool quiet = false;
  // Model variants (ablations): every model runs once per tau, and also ego-centric only.
  std::vector<double> trajectory_control;
  bool ground_truth_path = false;
  bool compare_bidirectional = false;
  bool compare_arrival_spread = false;
  std::vector<std::string> without;     // run-time features also switched off, one at a time
  std::vector<std::string> foot_ik;     // foot IK modes (model_in_betweener.h); empty: the default
  std::vector<double> inertialization;  // seconds (ControllerOptions); empty: the default
  // m/s: the first of ControllerOptions::foot_touchdown_speed (the second twice it); empty: the
  // default.
  std::vector<double> touchdown_speed;
};

// The in-betweener for a trained model file (the runtime controller).
std::unique_ptr<eval::InBetweener> load_model(const std::string& path, const std::string& name,
                                              ControllerOptions controller,
                                              const EvalCommandOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error("--model " + path + ": no such file");
  return std::make_unique<eval::ModelInBetweener>(path, controller, options.threads,
                                                  options.ground_truth_path, name);
}

// The run-time features --without can switch off, and how.
struct RuntimeFeature {
  const char* name;
  void (*switch_off)(ControllerOptions* options);
};
constexpr RuntimeFeature kRuntimeFeatures[] = {
    {"toe-floor", [](ControllerOptions* o) { o->keep_toes_above_floor = false; }},
    {"feet-blend", [](ControllerOptions* o) { o->blend_feet_in_air = false; }},
    {"foot-release", [](ControllerOptions* o) { o->foot_release = 0.0; }},
    {"segment-plants", [](ControllerOptions* o) { o->plant_feet_over_segment = false; }},
};

const RuntimeFeature* find_runtime_feature(const std::string& name) {
  for (const RuntimeFeature& feature : kRuntimeFeatures) {
    if (name == feature.name) return &feature;
  }
  return nullptr;
}

// Splits a --without value at '+': the features switched off together.
std::vector<std::string> features_of(const std::string& value) {
  std::vector<std::string> features;
  size_t begin = 0;
  while (true) {
    const size_t end = value.find('+', begin);
    features.push_back(value.substr(begin, end - begin));
    if (end == std::string::npos) return features;
    begin = end + 1;
  }
}

// Switches off the run-time features of a --without value (checked by the option's validator).
void switch_off(const std::string& value, ControllerOptions* options) {
  for (const std::string& name : features_of(value)) {
    if (const RuntimeFeature* feature = find_runtime_feature(name)) feature->switch_off(options);
  }
}

// Every variant of the models the options ask for: one per tau, foot IK mode, inertialization
// and touchdown speed (each, without the option, the default), each also ego-centric only with
// --compare-bidirectional, and once without each feature --without names; all of them also
// with the arrival error spread over the segment with --compare-arrival-spread.
std::vector<ControllerOptions> model_variants(const EvalCommandOptions& options) {
  std::vector<double> taus = options.trajectory_control;
  if (taus.empty()) taus.push_back(ControllerOptions{}.trajectory_control);
  std::vector<eval::FootIkMode> modes;
  for (const std::string& name : options.foot_ik) {
    eval::FootIkMode mode;
    if (!eval::parse_foot_ik_mode(name, &mode)) {
      throw Error(
          fmt::format("--foot-ik {}: expected off, ankles, feet, toes or output-toes", name));
    }
    modes.push_back(mode);
  }
  if (modes.empty()) modes.push_back(eval::foot_ik_mode(ControllerOptions{}));
  std::vector<double> easings = options.inertialization;
  if (easings.empty()) easings.push_back(ControllerOptions{}.inertialization);
  std::vector<double> touchdowns = options.touchdown_speed;
  if (touchdowns.empty()) touchdowns.push_back(ControllerOptions{}.foot_touchdown_speed[0]);
  std::vector<ControllerOptions> variants;
  for (const bool bidirectional : {true, false}) {
    if (!bidirectional && !options.compare_bidirectional) continue;
    for (const double tau : taus) {
      for (const eval::FootIkMode mode : modes) {
        for (const double easing : easings) {
          for (const double touchdown : touchdowns) {
            for (size_t off = 0; off <= options.without.size(); ++off) {
              ControllerOptions controller;
              controller.trajectory_control = tau;
              controller.bidirectional = bidirectional;
              eval::set_foot_ik_mode(mode, &controller);
              controller.inertialization = easing;
              controller.foot_touchdown_speed[0] = touchdown;
              controller.foot_touchdown_speed[1] = 2.0 * touchdown;
              if (off > 0) switch_off(options.without[off - 1], &controller);
              variants.push_back(controller);
            }
          }
        }
      }
    }
  }
  // And each of them again with the arrival error spread over the segment.
  if (options.compare_arrival_spread) {
    const size_t blended = variants.size();
    for (size_t i = 0; i < blended; ++i) {
      ControllerOptions spread = variants[i];
      spread.spread_arrival_error = true;
      variants.push_back(spread);
    }
  }
  return variants;
}

// The command as a user would retype it; long file lists are shortened.
std::string command_line(const EvalCommandOptions& options) {
  auto paths = [](const std::vector<std::string>& list) {
    std::string text;
    const size_t shown = list.size() > 6 ? 3 : list.size();
    for (size_t i = 0; i < shown; ++i) text += " " + list[i];
    if (shown < list.size()) text += fmt::format(" ... ({} paths in all)", list.size());
    return text;
  };
  std::string text = "mib eval --protocol " + options.protocol;
  text += " --train" + paths(options.train);
  text += " --test" + paths(options.test);
  for (const std::string& model : options.models) text += " --model " + model;
  for (const std::string& model : options.delta_models) text += " --delta-model " + model;
  if (options.delta_mirror_average) text += " --delta-mirror-average";
  for (const std::string& baseline : options.baselines) text += " --baseline " + baseline;
  if (!options.profile.empty()) text += " --profile " + options.profile;
  if (options.splits) text += " --splits";
  // " --flag a,b,c" for a non-empty list, each value written as `spec` says.
  auto list = [](const char* flag, const auto& values, const char* spec) {
    if (values.empty()) return std::string();
    return fmt::format(" {} ", flag) + fmt::format(fmt::runtime(spec), fmt::join(values, ","));
  };
  text += list("--lengths", options.lengths, "{}");
  text += list("--trajectory-control", options.trajectory_control, "{:g}");
  if (options.ground_truth_path) text += " --ground-truth-path";
  if (options.compare_bidirectional) text += " --compare-bidirectional";
  if (options.compare_arrival_spread) text += " --compare-arrival-spread";
  text += list("--without", options.without, "{}");
  text += list("--foot-ik", options.foot_ik, "{}");
  text += list("--inertialization", options.inertialization, "{:g}");
  text += list("--touchdown-speed", options.touchdown_speed, "{:g}");
  if (!options.json.empty()) text += " --json " + options.json;
  if (!options.report.empty()) text += " --report " + options.report;
  return text;
}

std::vector<eval::EvalClip> read_set(const char* what, const std::vector<std::string>& arguments,
                                     DatasetSplit split, const EvalCommandOptions& options,
                                     eval::ProgressLine* progress) {
  std::vector<std::string> paths = eval::expand_motion_inputs(arguments);
  if (options.splits) {
    paths = select_split(paths, split);
    if (paths.empty()) {
      throw Error(fmt::format("--splits: none of the {} files is in the {} split", what,
                              dataset_split_name(split)));
    }
  }
  if (!options.quiet) progress->start(fmt::format("reading {} files", what));
  std::vector<eval::EvalClip> clips =
      eval::read_eval_clips(paths, options.threads, [&](int done, int total) {
        if (!options.quiet) progress->update("", done, total, "files");
      });
  if (!options.quiet) progress->finish();
  return clips;
}

void print_summary(const eval::EvalResults& results) {
  for (const std::string& key : results.metrics) {
    const eval::MetricInfo* info = eval::find_metric(key);
    if (info == nullptr) continue;
    std::string line = fmt::format(
        "{:<16}", info->unit.empty() ? info->title : info->title + " (" + info->unit + ")");
    std::printf("%s", line.c_str());
    for (const int length : results.lengths) std::printf(" %9d", length);
    std::printf("\n");
    auto row = [&](const std::string& name, const eval::MethodResults& method,
                   const std::string& metric) {
      std::printf("  %-14s", name.c_str());
      for (const int length : results.lengths) {
        const auto found = method.overall.find(length);
        const double value = found == method.overall.end() ? NAN : found->second.value(metric);
        if (std::isfinite(value)) {
          std::printf(" %9.*f", info->decimals + 2, value);
        } else {
          std::printf(" %9s", "-");
        }
      }
      std::printf("\n");
    };
    for (const eval::MethodResults& method : results.methods) {
      row(method.display_name, method, key);
    }
    if (!info->ground_truth.empty() && !results.methods.empty()) {
      row("ground truth", results.methods.front(), info->ground_truth);
    }
  }
  if (!results.methods.empty()) {
    std::printf("%-16s", "windows");
    for (const int length : results.lengths) {
      const auto& overall = results.methods.front().overall;
      const auto found = overall.find(length);
      std::printf(" %9lld", found == overall.end() ? 0LL : found->second.windows);
    }
    std::printf("\n");
  }
}

void run_eval(EvalCommandOptions options) {
  const eval::Protocol protocol = eval::parse_protocol(options.protocol);
  if (options.models.empty() && options.baselines.empty() && options.delta_models.empty()) {
    throw Error(
        "nothing to evaluate: give --baseline interp|zerovel (repeatable), --model M or "
        "--delta-model M");
  }
  if (options.threads < 1) throw Error("--threads must be at least 1");
  if (options.delta_mirror_average && options.delta_models.empty()) {
    throw Error("--delta-mirror-average: give the residual interpolation models (--delta-model M)");
  }
  // Build the methods first, so that a bad name fails before minutes of reading.
  std::vector<std::unique_ptr<eval::InBetweener>> owned;
  std::vector<std::string> seen;
  for (const std::string& name : options.baselines) {
    if (std::find(seen.begin(), seen.end(), name) != seen.end()) continue;
    seen.push_back(name);
    owned.push_back(eval::make_baseline(name));
  }
  if (options.models.empty() &&
      (options.ground_truth_path || options.compare_bidirectional ||
       options.compare_arrival_spread || !options.without.empty() ||
       !options.trajectory_control.empty() || !options.foot_ik.empty() ||
       !options.inertialization.empty() || !options.touchdown_speed.empty())) {
    throw Error(
        "--trajectory-control, --ground-truth-path, --compare-bidirectional, "
        "--compare-arrival-spread, --without, --foot-ik, --inertialization and "
        "--touchdown-speed need --model");
  }
  for (const double speed : options.touchdown_speed) {
    if (!(speed >= 0.0 && speed <= 20.0)) {
      throw Error(fmt::format("--touchdown-speed {}: expected m/s in [0, 20]", speed));
    }
  }
  for (const double seconds : options.inertialization) {
    if (!(seconds >= 0.0 && seconds <= 10.0)) {
      throw Error(fmt::format("--inertialization {}: expected seconds in [0, 10]", seconds));
    }
  }
  for (const double tau : options.trajectory_control) {
    if (!(tau >= 0.0 && tau <= 1.0)) {
      throw Error(fmt::format("--trajectory-control {}: expected values in [0, 1]", tau));
    }
  }
  const std::vector<std::string> names = eval::model_names(options.models);
  for (size_t i = 0; i < options.models.size(); ++i) {
    for (const ControllerOptions& controller : model_variants(options)) {
      owned.push_back(load_model(options.models[i], names[i], controller, options));
    }
  }
  const std::vector<std::string> delta_names = eval::model_names(options.delta_models);
  for (size_t i = 0; i < options.delta_models.size(); ++i) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(options.delta_models[i], ec)) {
      throw Error("--delta-model " + options.delta_models[i] + ": no such file");
    }
    owned.push_back(std::make_unique<eval::DeltaInBetweener>(
        options.delta_models[i], delta_names[i], options.delta_mirror_average));
  }
  std::vector<eval::InBetweener*> methods;
  for (const auto& method : owned) methods.push_back(method.get());

  eval::ProgressLine progress(stderr, isatty(fileno(stderr)) != 0);
  const std::vector<eval::EvalClip> train =
      read_set("training", options.train, DatasetSplit::kTrain, options, &progress);
  const std::vector<eval::EvalClip> test =
      read_set("test", options.test, DatasetSplit::kTest, options, &progress);

  eval::EvalOptions eval_options;
  eval_options.protocol = protocol;
  eval_options.lengths = options.lengths;
  if (!options.profile.empty()) {
    if (protocol == eval::Protocol::kLafan1) {
      std::fprintf(stderr,
                   "mib: note: the lafan1 protocol fixes its conventions; --profile is not used\n");
    } else {
      SkeletonProfile base;
      try {
        base = derive_profile(test.front().clip);
      } catch (const Error&) {
        // The file may define every field; if not, validation below names what is missing.
      }
      eval_options.profile = read_profile(options.profile, base);
    }
  }
  if (!options.quiet) progress.start("evaluating");
  const eval::EvalResults results = eval::evaluate(
      train, test, methods, eval_options,
      [&](const std::string& stage, long long done, long long total) {
        if (!options.quiet)
          progress.update(stage, done, total, stage == "statistics" ? "files" : "windows");
      });
  if (!options.quiet) progress.finish();

  print_summary(results);
  for (const auto& method : owned) {
    const auto* model = dynamic_cast<const eval::ModelInBetweener*>(method.get());
    if (model == nullptr || model->diverged_frames() == 0) continue;
    std::fprintf(stderr,
                 "mib: warning: model %s diverged on %lld of %lld frames; the runtime replaced "
                 "those outputs with the last sane ones (the scores above include them)\n",
                 model->name().c_str(), model->diverged_frames(), model->frames_stepped());
  }
  if (!options.json.empty()) {
    eval::write_results_json(results, options.json);
    std::fprintf(stderr, "mib: wrote %s\n", options.json.c_str());
  }
  if (!options.report.empty()) {
    eval::ReportOptions report_options;
    report_options.command = command_line(options);
    const std::vector<std::string> written =
        eval::write_report(results, options.report, report_options);
    std::fprintf(stderr, "mib: wrote %s and %zu figures beside it\n", options.report.c_str(),
                 written.size() - 1);
  }
}

}  // namespace

void register_eval_command(CLI::App& app) {
  auto options = std::make_shared<EvalCommandOptions>();
  CLI::App* command = app.add_subcommand(
      "eval", "Score in-betweening methods: the LaFAN1 benchmark or long transitions");
  command
      ->add_option("--protocol", options->protocol,
                   "lafan1: the standard benchmark (L2Q, L2P, NPSS at 5/15/30/45 frames); long: "
                   "30-120 frames with foot skate, joint updates and target reach")
      ->check(CLI::IsMember({"lafan1", "long"}))
      ->capture_default_str();
  command
      ->add_option("--train", options->train,
                   "BVH files or folders whose windows give the L2P statistics")
      ->required()
      ->type_name("FILES/DIRS");
  command->add_option("--test", options->test, "BVH files or folders to evaluate on")
      ->required()
      ->type_name("FILES/DIRS");
  command
      ->add_option("--model", options->models,
                   "A trained model file; repeat to compare several (each is reported under its "
                   "file name, or <folder>-<name> where two share one)")
      ->type_name("M");
  command
      ->add_option("--delta-model", options->delta_models,
                   "A learned residual interpolation model (mib train-delta); repeatable")
      ->type_name("M");
  command->add_flag("--delta-mirror-average", options->delta_mirror_average,
                    "In-between each window also mirrored left to right and average the two "
                    "answers (residual interpolation models; joints paired by name)");
  command
      ->add_option("--baseline", options->baselines,
                   "interp or zerovel; repeat (or separate with commas) to compare several")
      ->delimiter(',')
      ->check(CLI::IsMember(eval::baseline_names()))
      ->type_name("NAME");
  command
      ->add_option("--profile", options->profile,
                   "Skeleton profile JSON (long protocol: units and feet); default: derived")
      ->type_name("P.json");
  command->add_option("--lengths", options->lengths, "Transition lengths in frames, e.g. 30,60,90")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->type_name("N,N,...");
  command->add_option("--json", options->json, "Write the results as JSON")->type_name("FILE");
  command
      ->add_option("--report", options->report,
                   "Write a markdown report, with SVG figures beside it")
      ->type_name("FILE.md");
  command->add_flag("--splits", options->splits,
                    "Keep only the training takes of --train and the test takes of --test, by the "
                    "project's fixed splits (shared/data/README.md), so both may name one folder");
  command
      ->add_option("--trajectory-control", options->trajectory_control,
                   "Models: tau values in [0, 1] (e.g. 0,0.5,1), one run of each model per value")
      ->delimiter(',')
      ->type_name("T,T,...");
  command->add_flag("--ground-truth-path", options->ground_truth_path,
                    "Models follow each window's true root path as a user's path (the "
                    "trajectory-control ablation, with --trajectory-control)");
  command->add_flag("--compare-bidirectional", options->compare_bidirectional,
                    "Also run each model with ego-centric predictions only (no goal blend)");
  command->add_flag("--compare-arrival-spread", options->compare_arrival_spread,
                    "Also run each model with each key's arrival error spread over its whole "
                    "segment (mib generate --spread-arrival) instead of blended in over the "
                    "last tenth");
  command
      ->add_option("--without", options->without,
                   "Models: also run each model once without each of these run-time features "
                   "(F+F: without both at once): toe-floor (toe tips kept above the floor), "
                   "feet-blend (planted feet blended into the key only while in the air), "
                   "foot-release (locked feet let go over the last tenth of a segment), "
                   "segment-plants (feet planted over each generated segment)")
      ->delimiter(',')
      ->check(CLI::Validator(
          [](std::string& value) {
            for (const std::string& name : features_of(value)) {
              if (find_runtime_feature(name) != nullptr) continue;
              std::vector<std::string> known;
              for (const RuntimeFeature& feature : kRuntimeFeatures) known.push_back(feature.name);
              return fmt::format("{}: expected {}, or several joined by +", name,
                                 fmt::join(known, ", "));
            }
            return std::string();
          },
          "FEATURE"))
      ->type_name("F,F,...");
  command
      ->add_option("--foot-ik", options->foot_ik,
                   "Models: foot IK variants, one run of each model per value: off, ankles "
                   "(locked from predicted contacts), feet (also their rotation held; the "
                   "default), toes (also toe tips near the floor planted), output-toes (toe "
                   "tips planted on the output only, not on the pose the network reads)")
      ->delimiter(',')
      ->type_name("MODE,...");
  command
      ->add_option("--inertialization", options->inertialization,
                   "Models: seconds over which the output eases from the context into the "
                   "network's motion (0: not at all), one run of each model per value")
      ->delimiter(',')
      ->type_name("S,S,...");
  command
      ->add_option("--touchdown-speed", options->touchdown_speed,
                   "Models: foot IK touchdown speeds (m/s), one run of each model per value V: a "
                   "contact takes hold of a foot only once the network moves it slower than V "
                   "(in full; not at all from 2V; 0: at any speed; default 2)")
      ->delimiter(',')
      ->type_name("V,V,...");
  command->add_option("--threads", options->threads, "Threads reading files and running models")
      ->capture_default_str();
  command->add_flag("-q,--quiet", options->quiet, "No progress on stderr");
  command->footer(
      "Files: train and test folders are searched for .bvh files; all clips must share one\n"
      "skeleton and frame rate. Motion classes come from the file names (Bandai Namco content,\n"
      "LaFAN1 theme).\n"
      "Examples:\n"
      "  mib eval --train lafan1/full/*_subject[123].bvh --test lafan1/full/*_subject4.bvh \\\n"
      "           --baseline interp --baseline zerovel --json out.json --report out.md\n"
      "  mib eval --protocol long --profile profiles/bandai-namco.json --splits \\\n"
      "           --train bandai-namco --test bandai-namco --baseline interp --lengths 30,60,90");
  command->callback([options] { run_eval(*options); });
}

}  // namespace mib::cli

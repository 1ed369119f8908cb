// `mib combine-delta MODEL... --out E.mibdelta [--precision P | --half] [--force]`: residual
// interpolation models (mib train-delta) as one ensemble model, whose corrections are the mean
// of its members'.
//
// Members trained alike on the same data with other seeds make partly independent errors, so
// their mean is closer to the truth than any one of them (RESULTS.md section 0o). They must read
// and write the same windows (context, control points, gap lengths, input flags) for the same
// skeleton. `--precision` stores the layer weights as float16, bfloat16 (half the file) or int8
// (about a third: the first layer stays float16; RESULTS.md shows the metrics they change),
// `--half` as float16; a single MODEL with either converts a model.
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/offline/error.h"
#include "mib/runtime/delta_model.h"

namespace mib::cli {
namespace {

struct CombineDeltaOptions {
  std::vector<std::string> models;
  std::string out;
  bool half = false;
  std::string precision;  // empty: the members'
  bool force = false;
};

void run_combine_delta(const CombineDeltaOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(options.out, ec) && !options.force) {
    throw Error(options.out + " exists: pass --force to replace it");
  }
  std::vector<DeltaModel> members;
  long long networks = 0;
  for (const std::string& path : options.models) {
    DeltaModel model;
    std::string error;
    if (!read_delta_model(path, &model, &error)) throw Error(error);
    networks += static_cast<long long>(model.networks.size());
    members.push_back(std::move(model));
  }
  DeltaModel combined;
  std::string error;
  if (!combine_delta_models(members, &combined, &error)) {
    throw Error(fmt::format("combine-delta: {} (models in the order given: {})", error,
                            fmt::join(options.models, ", ")));
  }
  if (options.half) combined.weight_precision = WeightPrecision::kFloat16;
  if (!options.precision.empty() &&
      !precision_from_name(options.precision, &combined.weight_precision)) {
    throw Error("combine-delta: unknown precision " + options.precision);
  }
  if (!write_delta_model(options.out, combined, &error)) throw Error(error);
  std::printf("%s: %lld network%s, %s weights, %.1f MB\n", options.out.c_str(), networks,
              networks == 1 ? "" : "s", precision_name(combined.weight_precision),
              static_cast<double>(fs::file_size(options.out)) / 1e6);
}

}  // namespace

void register_combine_delta_command(CLI::App& app) {
  auto options = std::make_shared<CombineDeltaOptions>();
  CLI::App* command = app.add_subcommand(
      "combine-delta",
      "Combine residual interpolation models (mib train-delta) into one ensemble model");
  command->add_option("models", options->models, "The member models (.mibdelta)")
      ->required()
      ->check(CLI::ExistingFile)
      ->type_name("MODEL...");
  command->add_option("--out", options->out, "The ensemble model to write")
      ->required()
      ->type_name("E.mibdelta");
  CLI::Option* precision =
      command
          ->add_option(
              "--precision", options->precision,
              "How the file stores the layer weights: float32, float16 or bfloat16 "
              "(half the size), int8 (about a third, the first layer float16; default: the "
              "members')")
          ->check(CLI::IsMember({"float32", "float16", "bfloat16", "int8"}));
  command->add_flag("--half", options->half, "The same as --precision float16")
      ->excludes(precision);
  command->add_flag("--force", options->force, "Replace an existing --out");
  command->callback([options] { run_combine_delta(*options); });
}

}  // namespace mib::cli

#include "mib/train/pae_options.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "mib/offline/error.h"

namespace mib::train {

PaeOptions default_options() { return PaeOptions{}; }

std::string validate_options(const PaeOptions& options) {
  if (options.channels < 1 || options.channels > 64) return "channels must be in [1, 64]";
  if (!(options.window_s > 0.0) || !std::isfinite(options.window_s) || options.window_s > 60.0) {
    return "window must be in (0, 60] seconds";
  }
  if (!(options.cutoff_hz >= 0.0) || !std::isfinite(options.cutoff_hz)) {
    return "cutoff must be a frequency >= 0 (0 = no filtering)";
  }
  if (options.epochs < 1) return "epochs must be at least 1";
  if (options.batch_size < 2) return "batch size must be at least 2 (batch norm needs two windows)";
  if (!(options.learning_rate > 0.0) || !std::isfinite(options.learning_rate)) {
    return "learning rate must be positive";
  }
  if (!(options.min_learning_rate >= 0.0) || options.min_learning_rate > options.learning_rate) {
    return "minimum learning rate must be in [0, learning rate]";
  }
  if (!(options.weight_decay >= 0.0) || !std::isfinite(options.weight_decay)) {
    return "weight decay must be >= 0";
  }
  if (options.restart_period < 1) return "restart period must be at least 1 epoch";
  if (options.restart_multiplier < 1) return "restart multiplier must be at least 1";
  if (options.max_windows_per_epoch < 0) return "max windows per epoch must be >= 0 (0 = all)";
  return "";
}

int window_samples(double window_s, double fps) {
  const long long half = std::llround(0.5 * window_s * fps);
  return static_cast<int>(2 * std::max(1LL, half) + 1);
}

std::string format_options_json(const PaeOptions& options, int indent) {
  nlohmann::ordered_json json;
  json["channels"] = options.channels;
  json["window_s"] = options.window_s;
  json["cutoff_hz"] = options.cutoff_hz;
  json["epochs"] = options.epochs;
  json["batch_size"] = options.batch_size;
  json["learning_rate"] = options.learning_rate;
  json["min_learning_rate"] = options.min_learning_rate;
  json["weight_decay"] = options.weight_decay;
  json["restart_period"] = options.restart_period;
  json["restart_multiplier"] = options.restart_multiplier;
  json["max_windows_per_epoch"] = options.max_windows_per_epoch;
  json["seed"] = options.seed;
  return json.dump(indent);
}

PaeOptions parse_options_json(const std::string& text, const std::string& source) {
  PaeOptions options;
  try {
    const nlohmann::json json = nlohmann::json::parse(text);
    if (!json.is_object()) throw Error(source + ": the PAE options are not a JSON object");
    auto get = [&](const char* key, auto* value) {
      if (json.contains(key)) json.at(key).get_to(*value);
    };
    get("channels", &options.channels);
    get("window_s", &options.window_s);
    get("cutoff_hz", &options.cutoff_hz);
    get("epochs", &options.epochs);
    get("batch_size", &options.batch_size);
    get("learning_rate", &options.learning_rate);
    get("min_learning_rate", &options.min_learning_rate);
    get("weight_decay", &options.weight_decay);
    get("restart_period", &options.restart_period);
    get("restart_multiplier", &options.restart_multiplier);
    get("max_windows_per_epoch", &options.max_windows_per_epoch);
    get("seed", &options.seed);
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("{}: malformed PAE options: {}", source, e.what()));
  }
  if (const std::string problem = validate_options(options); !problem.empty()) {
    throw Error(fmt::format("{}: PAE options out of range: {}", source, problem));
  }
  return options;
}

}  // namespace mib::train

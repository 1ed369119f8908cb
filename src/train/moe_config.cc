#include "mib/train/moe_config.h"

#include <fmt/core.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "mib/offline/error.h"
#include "phase_rollout.h"

namespace mib::train {
namespace {

bool is_precision(const std::string& name) {
  return name == "float32" || name == "float16" || name == "bfloat16";
}

}  // namespace

std::string validate_config(const MoeConfig& c) {
  if (c.experts < 1 || c.experts > 64) return "experts must be in [1, 64]";
  if (c.hidden < 1 || c.hidden > 8192) return "hidden must be in [1, 8192]";
  if (c.gating_hidden < 1 || c.gating_hidden > 8192) return "gating_hidden must be in [1, 8192]";
  if (!(c.dropout >= 0.0 && c.dropout < 1.0)) return "dropout must be in [0, 1)";
  if (c.phases != "auto" && c.phases != "on" && c.phases != "none") {
    return "phases must be \"auto\", \"on\" or \"none\"";
  }
  if (c.epochs < 1) return "epochs must be at least 1";
  if (c.batch_size < 1) return "batch_size must be at least 1";
  if (!(c.phase_dropout >= 0.0 && c.phase_dropout <= 1.0)) return "phase_dropout must be in [0, 1]";
  if (!(c.phase_jitter >= 0.0 && c.phase_jitter <= 1.0)) return "phase_jitter must be in [0, 1]";
  if (!(c.phase_jitter_turn >= 0.0 && c.phase_jitter_turn <= 0.5)) {
    return "phase_jitter_turn must be in [0, 0.5] cycles";
  }
  if (!(c.phase_jitter_scale >= 0.0 && c.phase_jitter_scale <= 1.0)) {
    return "phase_jitter_scale must be in [0, 1]";
  }
  if (!(c.phase_rollout >= 0.0 && c.phase_rollout <= 1.0)) return "phase_rollout must be in [0, 1]";
  if (c.phase_rollout_steps < 1 || c.phase_rollout_steps > kMaxPhaseRolloutSteps) {
    return fmt::format("phase_rollout_steps must be in 1..{}", kMaxPhaseRolloutSteps);
  }
  if (!(c.learning_rate > 0.0) || !std::isfinite(c.learning_rate)) {
    return "learning_rate must be positive";
  }
  if (!(c.min_learning_rate >= 0.0) || c.min_learning_rate > c.learning_rate) {
    return "min_learning_rate must be in [0, learning_rate]";
  }
  if (!(c.weight_decay >= 0.0) || !std::isfinite(c.weight_decay)) {
    return "weight_decay must be >= 0";
  }
  if (c.restart_period < 1) return "restart_period must be at least 1 epoch";
  if (c.restart_multiplier < 1) return "restart_multiplier must be at least 1";
  if (!(c.validation_fraction >= 0.0 && c.validation_fraction < 0.5)) {
    return "validation_fraction must be in [0, 0.5)";
  }
  if (c.max_validation_samples < 0) return "max_validation_samples must be >= 0";
  if (c.max_samples_per_epoch < 0) return "max_samples_per_epoch must be >= 0 (0 = all)";
  if (c.threads < 1) return "threads must be at least 1";
  if (!(c.checkpoint_minutes >= 0.0) || !std::isfinite(c.checkpoint_minutes)) {
    return "checkpoint_minutes must be >= 0 (0 = only after each epoch)";
  }
  if (!is_precision(c.precision)) return "precision must be float32, float16 or bfloat16";
  return "";
}

std::string format_config_json(const MoeConfig& c, int indent) {
  nlohmann::ordered_json json;
  json["experts"] = c.experts;
  json["hidden"] = c.hidden;
  json["gating_hidden"] = c.gating_hidden;
  json["dropout"] = c.dropout;
  json["phases"] = c.phases;
  json["phase_dropout"] = c.phase_dropout;
  json["phase_jitter"] = c.phase_jitter;
  json["phase_jitter_turn"] = c.phase_jitter_turn;
  json["phase_jitter_scale"] = c.phase_jitter_scale;
  json["phase_rollout"] = c.phase_rollout;
  json["phase_rollout_steps"] = c.phase_rollout_steps;
  json["posture_residual"] = c.posture_residual;
  json["epochs"] = c.epochs;
  json["batch_size"] = c.batch_size;
  json["learning_rate"] = c.learning_rate;
  json["min_learning_rate"] = c.min_learning_rate;
  json["weight_decay"] = c.weight_decay;
  json["restart_period"] = c.restart_period;
  json["restart_multiplier"] = c.restart_multiplier;
  json["validation_fraction"] = c.validation_fraction;
  json["max_validation_samples"] = c.max_validation_samples;
  json["max_samples_per_epoch"] = c.max_samples_per_epoch;
  json["threads"] = c.threads;
  json["seed"] = c.seed;
  json["checkpoint_minutes"] = c.checkpoint_minutes;
  json["precision"] = c.precision;
  return json.dump(indent);
}

MoeConfig parse_config_json(const std::string& text, const std::string& source,
                            const MoeConfig& base) {
  MoeConfig c = base;
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("{}: not valid JSON: {}", source, e.what()));
  }
  if (!json.is_object()) throw Error(source + ": the training config is not a JSON object");
  // Every known key, so that a misspelt one is an error instead of silently using a default.
  const nlohmann::ordered_json known =
      nlohmann::ordered_json::parse(format_config_json(MoeConfig{}, -1));
  for (const auto& [key, value] : json.items()) {
    if (!known.contains(key)) {
      std::string keys;
      for (const auto& [name, unused] : known.items()) keys += (keys.empty() ? "" : ", ") + name;
      throw Error(fmt::format("{}: unknown key \"{}\" (known keys: {})", source, key, keys));
    }
  }
  auto get = [&](const char* key, auto* value) {
    if (!json.contains(key)) return;
    try {
      json.at(key).get_to(*value);
    } catch (const nlohmann::json::exception&) {
      throw Error(
          fmt::format("{}: key \"{}\" has the wrong type ({})", source, key, json.at(key).dump()));
    }
  };
  get("experts", &c.experts);
  get("hidden", &c.hidden);
  get("gating_hidden", &c.gating_hidden);
  get("dropout", &c.dropout);
  get("phases", &c.phases);
  get("phase_dropout", &c.phase_dropout);
  get("phase_jitter", &c.phase_jitter);
  get("phase_jitter_turn", &c.phase_jitter_turn);
  get("phase_jitter_scale", &c.phase_jitter_scale);
  get("phase_rollout", &c.phase_rollout);
  get("phase_rollout_steps", &c.phase_rollout_steps);
  get("posture_residual", &c.posture_residual);
  get("epochs", &c.epochs);
  get("batch_size", &c.batch_size);
  get("learning_rate", &c.learning_rate);
  get("min_learning_rate", &c.min_learning_rate);
  get("weight_decay", &c.weight_decay);
  get("restart_period", &c.restart_period);
  get("restart_multiplier", &c.restart_multiplier);
  get("validation_fraction", &c.validation_fraction);
  get("max_validation_samples", &c.max_validation_samples);
  get("max_samples_per_epoch", &c.max_samples_per_epoch);
  get("threads", &c.threads);
  get("seed", &c.seed);
  get("checkpoint_minutes", &c.checkpoint_minutes);
  get("precision", &c.precision);
  if (const std::string problem = validate_config(c); !problem.empty()) {
    throw Error(fmt::format("{}: {}", source, problem));
  }
  return c;
}

MoeConfig read_config(const std::string& path, const MoeConfig& base) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the training config");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  return parse_config_json(text, path, base);
}

}  // namespace mib::train

// `mib bench-train`: how fast the in-betweening network trains here, in C++ (LibTorch) and in
// Python (PyTorch, bench/train_moe.py) with the same model, batch and threads.
//
//   mib bench-train [--json F] [--batch B] [--threads T] [--seconds S] [--no-python]
//
// Both sides time forward, backward and the reference optimiser step of the paper-size network
// (8 experts, 512 hidden, 784 inputs of which 130 gate, 757 outputs) on synthetic data.
#include <fmt/core.h>
#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/train/moe_bench.h"
#include "openmp_env.h"

#ifndef MIB_SOURCE_DIR
#define MIB_SOURCE_DIR "."
#endif

namespace mib::cli {
namespace {

struct BenchTrainOptions {
  train::MoeBenchOptions bench;
  std::string json;
  std::string python = "python3";
  std::string script = std::string(MIB_SOURCE_DIR) + "/bench/train_moe.py";
  bool no_python = false;
};

// Runs `command` through the shell; its stdout, and false with the exit status on failure.
bool run_command(const std::string& command, std::string* output, int* status) {
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return false;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    output->append(buffer.data(), n);
  const int raw = pclose(pipe);
  *status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return *status == 0;
}

std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The interpreter that has torch: --python, or Debian's /usr/bin/python3 when the default
// `python3` on PATH (e.g. a pyenv shim) lacks it.
std::string python_with_torch(const BenchTrainOptions& options) {
  std::vector<std::string> candidates = {options.python};
  if (options.python == "python3") candidates.push_back("/usr/bin/python3");
  std::string output;
  int status = 0;
  for (const std::string& python : candidates) {
    output.clear();
    if (run_command(quoted(python) + " -c 'import torch' 2>&1", &output, &status)) return python;
  }
  throw Error(
      fmt::format("{} cannot import torch ({}): install Debian's python3-torch (apt-get install "
                  "python3-torch), or pass --no-python",
                  options.python,
                  status == 127 ? "python3 not found; install python3"
                                : "exit status " + std::to_string(status)));
}

double python_samples_per_s(const BenchTrainOptions& options, const std::string& python) {
  std::string output;
  int status = 0;
  if (!std::filesystem::is_regular_file(options.script)) {
    throw Error(options.script + ": no such script (pass --script bench/train_moe.py)");
  }
  const train::MoeBenchOptions& b = options.bench;
  // The same threads for PyTorch's intra-op pool and OpenMP (OpenBLAS-openmp's threads).
  const std::string command = fmt::format(
      "OMP_NUM_THREADS={} {} {} --batch {} --threads {} --seconds {} --input {} --gating {} "
      "--output {} --experts {} --hidden {} --gating-hidden {} --dropout {}",
      b.threads, quoted(python), quoted(options.script), b.batch_size, b.threads, b.seconds,
      b.input_size, b.gating_inputs, b.output_size, b.experts, b.hidden, b.gating_hidden,
      b.dropout);
  output.clear();
  if (!run_command(command, &output, &status)) {
    throw Error(fmt::format("{} failed (exit status {}):\n{}", options.script, status, output));
  }
  try {
    const size_t line = output.rfind('{');
    const nlohmann::json json =
        nlohmann::json::parse(output.substr(line == std::string::npos ? 0 : line));
    return json.at("samples_per_s").get<double>();
  } catch (const nlohmann::json::exception&) {
    throw Error(options.script + " printed no samples_per_s:\n" + output);
  }
}

void run_bench_train(const BenchTrainOptions& options) {
  const train::MoeBenchOptions& b = options.bench;
  std::fprintf(
      stderr,
      "mib: bench-train: %d experts, hidden %d, input %d (%d gating), output %d, batch %d, "
      "%d threads, %.0f s per side\n",
      b.experts, b.hidden, b.input_size, b.gating_inputs, b.output_size, b.batch_size, b.threads,
      b.seconds);
  // A missing interpreter or torch fails before the C++ side spends its seconds.
  const std::string python_interpreter = options.no_python ? "" : python_with_torch(options);
  const train::MoeBenchResult cpp = train::bench_moe_training(b);
  std::printf("samples_per_s %.0f  (C++ LibTorch, %lld parameters, %lld batches in %.1f s)\n",
              cpp.samples_per_s, cpp.parameters, cpp.batches, cpp.seconds);
  std::fflush(stdout);
  double python = 0.0;
  if (!options.no_python) {
    python = python_samples_per_s(options, python_interpreter);
    std::printf("python_samples_per_s %.0f  (PyTorch, %s)\n", python, options.script.c_str());
    std::printf("ratio %.2f  (C++ / Python)\n", cpp.samples_per_s / python);
  }
  if (!options.json.empty()) {
    nlohmann::ordered_json json;
    json["batch"] = b.batch_size;
    json["threads"] = b.threads;
    json["seconds"] = b.seconds;
    json["experts"] = b.experts;
    json["hidden"] = b.hidden;
    json["input"] = b.input_size;
    json["gating_inputs"] = b.gating_inputs;
    json["output"] = b.output_size;
    json["parameters"] = cpp.parameters;
    json["samples_per_s"] = cpp.samples_per_s;
    json["python_samples_per_s"] =
        options.no_python ? nlohmann::ordered_json() : nlohmann::ordered_json(python);
    json["ratio"] = options.no_python ? nlohmann::ordered_json()
                                      : nlohmann::ordered_json(cpp.samples_per_s / python);
    write_file_atomically(options.json, json.dump(2) + "\n");
  }
}

}  // namespace

void register_bench_train_command(CLI::App& app) {
  auto options = std::make_shared<BenchTrainOptions>();
  CLI::App* command = app.add_subcommand(
      "bench-train", "Measure the training speed of the in-betweening network (C++ and Python)");
  train::MoeBenchOptions& b = options->bench;
  command->add_option("--json", options->json, "Also write the numbers to this JSON file")
      ->type_name("F");
  command->add_option("--batch", b.batch_size, "Samples per optimiser step")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--threads", b.threads, "LibTorch / PyTorch and BLAS threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--seconds", b.seconds, "Seconds timed on each side")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--experts", b.experts, "Experts")
      ->check(CLI::Range(2, 64))
      ->capture_default_str();
  command->add_option("--hidden", b.hidden, "Hidden units")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--python", options->python, "The Python interpreter")->capture_default_str();
  command->add_option("--script", options->script, "The PyTorch side")->capture_default_str();
  command->add_flag("--no-python", options->no_python, "Only the C++ side");
  command->footer(
      "Prints samples_per_s (C++), python_samples_per_s and their ratio. The Python side needs\n"
      "Debian's python3-torch. Both use the same thread count for the framework and OpenMP.\n"
      "Examples:\n"
      "  mib bench-train\n"
      "  mib bench-train --batch 128 --threads 2 --seconds 10 --json bench-train.json\n"
      "  LD_PRELOAD=libtcmalloc_minimal.so.4 mib bench-train --no-python");
  command->callback([options] {
    ensure_passive_openmp_waits();
    run_bench_train(*options);
  });
}

}  // namespace mib::cli

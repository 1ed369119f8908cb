// Parse speed of the BVH reader on real files held in memory: text -> Clip, including the
// Euler -> quaternion conversion, single-threaded. Reports bytes/s, so the output reads in MB/s.
//
// The files come from the motion-capture data root ($MIB_DATA, else .data/ in the checkout). When
// it is missing, a synthetic file shaped like the Bandai Namco data is generated instead, and the
// benchmark says so in its label.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "mib/offline/bvh.h"
#include "mib/offline/file_util.h"

namespace {

std::string data_root() {
  const char* env = std::getenv("MIB_DATA");
  if (env != nullptr && *env != '\0') return env;
  return std::string(MIB_SOURCE_DIR) + "/.data";
}

// 22 joints in a chain, six channels each, `frames` frames of plausible-looking numbers.
std::string synthetic_bvh(int frames) {
  constexpr int kJoints = 22;
  std::string text = "HIERARCHY\n";
  for (int j = 0; j < kJoints; ++j) {
    const std::string tabs(static_cast<std::size_t>(j), '\t');
    text += tabs + (j == 0 ? "ROOT" : "JOINT") + " joint" + std::to_string(j) + "\n" + tabs +
            "{\n" + tabs + "\tOFFSET 0 12.5 -1.25\n" + tabs +
            "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  }
  for (int j = kJoints - 1; j >= 0; --j)
    text += std::string(static_cast<std::size_t>(j), '\t') + "}\n";
  text += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.0333333\n";
  char number[32];
  for (int f = 0; f < frames; ++f) {
    for (int v = 0; v < kJoints * 6; ++v) {
      const double value = 90.0 * std::sin(0.01 * f + 0.37 * v);
      std::snprintf(number, sizeof number, v == 0 ? "%.6g" : " %.6g", value);
      text += number;
    }
    text += '\n';
  }
  return text;
}

void parse(benchmark::State& state, const std::string& text, const std::string& name) {
  int frames = 0;
  for (auto _ : state) {
    mib::Clip clip = mib::parse_bvh(text, name);
    frames = clip.num_frames();
    benchmark::DoNotOptimize(clip.frames.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(text.size()));
  state.SetLabel(name + " (" + std::to_string(text.size() / 1024) + " KiB, " +
                 std::to_string(frames) + " frames)");
}

void register_benchmarks() {
  struct Source {
    const char* benchmark;
    const char* relative;
  };
  const Source sources[] = {
      {"BM_ParseBvh/lafan1", "lafan1/full/ground2_subject2.bvh"},
      {"BM_ParseBvh/bandai_namco", "bandai-namco/dataset-2/data/dataset-2_walk_normal_001.bvh"},
      {"BM_ParseBvh/mann_dog", "mann-dog/D1_001_KAN01_001.bvh"},
  };
  int registered = 0;
  for (const Source& source : sources) {
    const std::string path = data_root() + "/" + source.relative;
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "bvh_parse_benchmark: %s not found, skipping %s\n", path.c_str(),
                   source.benchmark);
      continue;
    }
    // The lambda owns the text, so each benchmark keeps its file in memory for its lifetime.
    benchmark::RegisterBenchmark(source.benchmark, [text = mib::read_file(path),
                                                    name = std::string(source.relative)](
                                                       benchmark::State& state) {
      parse(state, text, name);
    })->Unit(benchmark::kMillisecond);
    ++registered;
  }
  if (registered == 0) {
    std::fprintf(stderr,
                 "bvh_parse_benchmark: no data root at %s; measuring a synthetic BVH instead\n",
                 data_root().c_str());
    benchmark::RegisterBenchmark("BM_ParseBvh/synthetic", [text = synthetic_bvh(2000)](
                                                              benchmark::State& state) {
      parse(state, text, "synthetic (no data root)");
    })->Unit(benchmark::kMillisecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_benchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

#!/usr/bin/env bash
# The whole test suite, as CI runs it: set-up and Release build, the tests, the parse-speed and
# network benchmarks, then an address+undefined sanitizer build (clang) with the tests again, and
# the BVH and model-file fuzzers (libFuzzer, sanitized, from that build) for a bounded time.
#
# Usage: scripts/test.sh
# Environment: MIB_FUZZ_SECONDS (default 40), MIB_DATA (data root).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
export MIB_DATA=${MIB_DATA:-$root/.data}
jobs=$(nproc)

"$root/scripts/setup.sh"

echo "== tests (Release)"
ctest --test-dir "$root/build" --output-on-failure -j "$jobs"

echo "== benchmarks (Release)"
"$root/build/bench/bvh_parse_benchmark" --benchmark_min_time=0.5
"$root/build/bench/moe_network_benchmark" --benchmark_min_time=0.05

echo "== tests (address + undefined sanitizers)"
# One clang build serves the sanitized tests and the fuzzers: the code the fuzzers exercise is
# instrumented for libFuzzer's coverage as well (cmake/fuzz_coverage_allowlist.txt).
# Line tables (-g1) are all the sanitizers' stack traces need; full debug info doubled the
# compile time. LibTorch itself is not built with sanitizers, so the training layer is tested in
# the Release stage only; everything else, our training-free code, runs again here.
cmake -S "$root" -B "$root/build-sanitize" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" \
  -DMIB_SANITIZE=ON -DMIB_BUILD_FUZZERS=ON -DMIB_BUILD_BENCHMARKS=OFF -DMIB_BUILD_TRAINING=OFF
cmake --build "$root/build-sanitize" --parallel "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$root/build-sanitize" --output-on-failure -j "$jobs"

echo "== fuzzing the BVH reader (libFuzzer, address + undefined)"
"$root/fuzz/run_fuzzer.sh" "$root/build-sanitize/fuzz/bvh_reader_fuzzer" "${MIB_FUZZ_SECONDS:-40}"
echo "== fuzzing the model reader (libFuzzer, address + undefined)"
"$root/fuzz/run_fuzzer.sh" "$root/build-sanitize/fuzz/model_reader_fuzzer" "${MIB_FUZZ_SECONDS:-20}"
echo "== fuzzing the residual interpolation model reader (libFuzzer, address + undefined)"
"$root/fuzz/run_fuzzer.sh" "$root/build-sanitize/fuzz/delta_model_reader_fuzzer" "${MIB_FUZZ_SECONDS:-10}"

echo "== all tests passed"

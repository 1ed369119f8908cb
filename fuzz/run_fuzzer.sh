#!/usr/bin/env bash
# Runs a libFuzzer binary over a temporary copy of fuzz/corpus for a bounded time.
#
# Usage: fuzz/run_fuzzer.sh BINARY SECONDS
# Exits non-zero if the fuzzer finds a crash, leak, timeout or out-of-memory input; the input is
# kept under $MIB_FUZZ_ARTIFACTS (default: fuzz-artifacts/ beside the binary). New corpus entries
# stay in the temporary copy, so the committed corpus only changes by hand.
set -euo pipefail
if [[ $# -ne 2 ]]; then
  echo "usage: $0 BINARY SECONDS" >&2
  exit 2
fi
binary=$1
seconds=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [[ ! -x $binary ]]; then
  echo "run_fuzzer: $binary is not an executable" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/corpus"
cp "$here"/corpus/* "$work/corpus/"
artifacts=${MIB_FUZZ_ARTIFACTS:-$(cd "$(dirname "$binary")" && pwd)/fuzz-artifacts}
mkdir -p "$artifacts"

dict=()
if [[ -f $here/bvh.dict ]]; then dict=(-dict="$here/bvh.dict"); fi

status=0
"$binary" "$work/corpus" "${dict[@]}" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" || status=$?
if [[ $status -ne 0 ]]; then
  echo "run_fuzzer: $(basename "$binary") failed (status $status); inputs in $artifacts:" >&2
  ls -l "$artifacts" >&2 || true
  exit 1
fi
echo "run_fuzzer: no crash in ${seconds}s"

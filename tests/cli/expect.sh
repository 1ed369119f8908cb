#!/usr/bin/env bash
# Usage: expect.sh EXPECTED_EXIT OUTPUT_REGEX COMMAND [ARGS...]
# Runs COMMAND, then checks its exit status and that its combined output matches OUTPUT_REGEX
# (grep -E). Arguments containing $MIB_DATA or $MIB_SOURCE_DIR are expanded; if the data root is
# needed but missing, exits 77 so ctest reports the test as skipped, saying why.
set -u
expected_exit=$1
pattern=$2
shift 2
data_root=${MIB_DATA:-${MIB_SOURCE_DIR}/.data}
args=()
for arg in "$@"; do
  if [[ $arg == *'$MIB_DATA'* && ! -d $data_root ]]; then
    echo "SKIP: motion-capture data not found at $data_root (run scripts/setup.sh)"
    exit 77
  fi
  arg=${arg//'$MIB_DATA'/$data_root}
  arg=${arg//'$MIB_SOURCE_DIR'/$MIB_SOURCE_DIR}
  args+=("$arg")
done
output=$("${args[@]}" 2>&1)
status=$?
printf '%s\n' "$output"
if [[ $status -ne $expected_exit ]]; then
  echo "FAIL: exit status $status, expected $expected_exit"
  exit 1
fi
if [[ -n $pattern ]] && ! grep -Eq -- "$pattern" <<<"$output"; then
  echo "FAIL: output does not match /$pattern/"
  exit 1
fi
exit 0

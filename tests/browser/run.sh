#!/usr/bin/env bash
# Runs one browser test file of tests/browser (CTest: browser_player runs player.test.mjs, the HTML
# player; browser_authoring runs authoring.test.mjs, `mib serve`; label "browser").
# Installs playwright-core into tests/browser/node_modules on first use (npm ci). Exits 77 (skipped)
# when node, npm or Chromium is missing; scripts/setup.sh installs them (nodejs npm chromium).
#   MIB_BIN=build/tools/mib bash tests/browser/run.sh [TEST.mjs]   (default: player.test.mjs)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
chromium=${MIB_CHROMIUM:-/usr/bin/chromium}
test_file=${1:-player.test.mjs}
if [[ ! -f $here/$test_file ]]; then
  echo "run.sh: no test file $here/$test_file" >&2
  exit 2
fi

if [[ -z ${MIB_BIN:-} ]]; then
  echo "run.sh: set MIB_BIN to the built mib binary" >&2
  exit 2
fi
for tool in node npm; do
  if ! command -v "$tool" >/dev/null; then
    echo "run.sh: skipped: $tool is not installed (scripts/setup.sh installs nodejs and npm)"
    exit 77
  fi
done
if [[ ! -x $chromium ]]; then
  echo "run.sh: skipped: Chromium is not installed at $chromium (scripts/setup.sh installs it)"
  exit 77
fi
if [[ ! -d $here/node_modules/playwright-core ]]; then
  echo "run.sh: installing playwright-core into $here/node_modules"
  (cd "$here" && npm ci --no-audit --no-fund --silent)
fi
export MIB_CHROMIUM=$chromium
exec node "$here/$test_file"

#!/usr/bin/env bash
# ctest entry browser.report_page: writes two reports with `armctl reproduce --quick` (the
# thesis, and scenarios/digital.toml: a scenario that is not the thesis) and opens each in
# headless Chromium (report_page_test.mjs). The reports' folders are armctl's own, replaced by
# armctl on the next run.
# usage: run_report_page_test.sh ARMCTL WORK_DIR SOURCE_DIR
set -euo pipefail
armctl=$1
work=$2
src=$3
here="$src/tests/browser"

if ! command -v node > /dev/null; then
  echo "browser.report_page: node is not installed (scripts/install-deps installs it)" >&2
  exit 1
fi
if [ ! -x "${CHROMIUM:-/usr/bin/chromium}" ]; then
  echo "browser.report_page: no Chromium at ${CHROMIUM:-/usr/bin/chromium} (scripts/install-deps installs Debian's chromium)" >&2
  exit 1
fi
if [ ! -d "$here/node_modules/playwright-core" ]; then
  echo "browser.report_page: playwright-core is missing: run scripts/install-deps (npm ci in tests/browser)" >&2
  exit 1
fi

mkdir -p "$work"
"$armctl" reproduce --quick --threads 2 --out "$work/thesis" > "$work/thesis.log"
"$armctl" reproduce --quick --threads 2 --scenario "$src/scenarios/digital.toml" \
  --out "$work/digital" > "$work/digital.log"
node "$here/report_page_test.mjs" "$work/thesis" --thesis --screenshot "$work/thesis-animation.png"
node "$here/report_page_test.mjs" "$work/digital"

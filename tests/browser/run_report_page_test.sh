#!/usr/bin/env bash
# ctest entry browser.report_page: opens two reports of `armctl reproduce --quick` in headless
# Chromium (report_page_test.mjs): the thesis's, which the fixture reproduce.thesis_report wrote
# (THESIS_REPORT; tests/report/write_report.cmake), and one it writes of scenarios/digital.toml
# (a scenario that is not the thesis), and one of scenarios/panda.toml (a [robot]: the 3-D
# player, robot_page_test.mjs), in armctl folders the next run replaces.
# usage: run_report_page_test.sh ARMCTL WORK_DIR SOURCE_DIR THESIS_REPORT
set -euo pipefail
armctl=$1
work=$2
src=$3
thesis=$4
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

if [ "$(cat "$thesis.exit" 2> /dev/null)" != "0" ]; then
  echo "browser.report_page: the thesis report's run failed (exit $(cat "$thesis.exit" 2> /dev/null)): $thesis.err" >&2
  exit 1
fi

mkdir -p "$work"
"$armctl" reproduce --quick --threads 2 --scenario "$src/scenarios/digital.toml" \
  --out "$work/digital" > "$work/digital.log"
node "$here/report_page_test.mjs" "$thesis" --thesis --screenshot "$work/thesis-animation.png"
node "$here/report_page_test.mjs" "$work/digital"
# A [robot]'s report: the 7-axis arm in the 3-D player.
"$armctl" reproduce --scenario "$src/scenarios/panda.toml" --out "$work/panda" > "$work/panda.log"
node "$here/robot_page_test.mjs" "$work/panda" 7 --screenshot "$work/panda-animation.png"

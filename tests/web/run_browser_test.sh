#!/usr/bin/env bash
# Runs one browser test script (a Node ES module using playwright-core) with
# the Debian chromium: run_browser_test.sh SCRIPT.mjs ARGS...
# Exit 77 (meson: skipped) when node, npm or chromium is missing, unless
# CI=true, where a missing tool is a failure.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
script=$1
shift

skip() {
  if [ "${CI:-}" = "true" ]; then
    echo "browser test: $1 (CI=true: failing instead of skipping)" >&2
    exit 1
  fi
  echo "browser test skipped: $1" >&2
  exit 77
}

command -v node >/dev/null || skip "node is not installed (Debian: nodejs)"
chromium=${CHROMIUM:-/usr/bin/chromium}
[ -x "$chromium" ] || skip "no chromium at $chromium (Debian: chromium)"
if [ ! -f "$here/node_modules/playwright-core/package.json" ]; then
  command -v npm >/dev/null || skip "npm is not installed (Debian: npm) to fetch playwright-core"
  # The pinned version of package-lock.json, into tests/web/node_modules.
  (cd "$here" && npm ci --no-audit --no-fund --loglevel=error) || skip "npm ci of playwright-core failed"
fi
# playwright-core downloads no browser: it drives the system chromium.
export PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1
export CHROMIUM="$chromium"
exec node "$script" "$@"

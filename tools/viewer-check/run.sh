#!/usr/bin/env bash
# tools/viewer-check: the recordings, the live server and the layout `spark-rover layout` prints
# in a real Foxglove viewer (Foxglove Studio 1.48, the last open-source release, from its npm
# bundle) in headless Chromium. On demand, not in CI; see assets/FOXGLOVE.md.
#
#   tools/viewer-check/run.sh [SCREENSHOT_DIR]      (default target/viewer-check)
#
# Installs, once, into $VIEWER_CHECK_CACHE (default ~/.cache/spark-rover/viewer-check):
# @foxglove/studio-base@1.48.0 and react/react-dom 17.0.2 (npm), the Python packages of
# requirements.txt at their exact versions (PyPI, in a venv); Chromium from the Debian package (apt-get install chromium, as root) if
# no chromium is on PATH ($CHROMIUM names another). Builds the release binary unless
# $SPARK_ROVER names one. Exit 0 when every check passes, 1 otherwise.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cache="${VIEWER_CHECK_CACHE:-$HOME/.cache/spark-rover/viewer-check}"
out="${1:-$root/target/viewer-check}"
mkdir -p "$cache" "$out"

if [ ! -f "$cache/node_modules/@foxglove/studio-base/assets/index.js" ]; then
  echo "viewer-check: installing the Foxglove Studio 1.48 bundle (npm) into $cache"
  npm install --prefix "$cache" --no-save --no-audit --no-fund --ignore-scripts \
    @foxglove/studio-base@1.48.0 react@17.0.2 react-dom@17.0.2 >/dev/null
fi
# The Python packages at the exact versions of requirements.txt: installed again whenever the
# file differs from what was installed last.
if [ ! -x "$cache/venv/bin/python" ] || ! cmp -s "$here/requirements.txt" "$cache/venv/requirements.txt"; then
  echo "viewer-check: installing $(grep -v '^#' "$here/requirements.txt" | tr '\n' ' ')(PyPI) into $cache/venv"
  python3 -m venv "$cache/venv"
  "$cache/venv/bin/pip" install -q -r "$here/requirements.txt"
  cp "$here/requirements.txt" "$cache/venv/requirements.txt"
fi
chromium="${CHROMIUM:-$(command -v chromium || true)}"
if [ -z "$chromium" ]; then
  echo "viewer-check: installing Chromium (Debian package chromium)"
  apt-get install -y chromium >/dev/null
  chromium="$(command -v chromium)"
fi
bin="${SPARK_ROVER:-}"
if [ -z "$bin" ]; then
  (cd "$root" && cargo build --release --quiet)
  bin="$root/target/release/spark-rover"
fi
echo "viewer-check: $("$chromium" --version), Foxglove Studio 1.48.0, $("$bin" --version 2>/dev/null || echo spark-rover)"
exec "$cache/venv/bin/python" "$here/check.py" --bin "$bin" --cache "$cache" --out "$out" --chromium "$chromium"

#!/usr/bin/env bash
# The numbers a refactor must not change: prints one "sha256  name" line per output of the
# commands below (elapsed times stripped from the JSON). Run it before and after a refactor
# and diff the two listings; any changed line is a changed number.
#   tools/refactor-hashes.sh [BIN] > hashes.txt      (BIN defaults to target/release/spark-rover)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/spark-rover}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
strip_elapsed() {
    python3 -c '
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if "elapsed" not in k and k not in ("seconds", "wall_s")}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(json.dumps(strip(json.load(sys.stdin)), sort_keys=True))'
}
sha256sum tests/golden/* tests/data/record_golden.txt
"$bin" experiment spark --seeds 16 --json 2>/dev/null | strip_elapsed > "$out/spark16.json"
"$bin" experiment representation --json 2>/dev/null | strip_elapsed > "$out/repr.json"
"$bin" run --arena arenas/spark-learning.ron --controller spark --ticks 3000 --seed 1 \
    --record "$out/spark3000.mcap" --trace "$out/spark3000.jsonl" >/dev/null 2>&1
"$bin" reproduce --quick --out "$out/repro" >/dev/null 2>&1
(cd "$out" && sha256sum spark16.json repr.json spark3000.mcap spark3000.jsonl)
(cd "$out/repro" && find . -type f \( -name '*.md' -o -name '*.png' -o -name '*.svg' -o -name '*.json' -o -name '*.mcap' \) | sort | xargs sha256sum)

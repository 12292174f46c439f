#!/usr/bin/env bash
# Verifies Rerun recordings with rerun's own checker: `bash .ci/verify-rrd.sh FILE.rrd...`
# (default: a fresh recording of scenarios/seed12.toml with the A* planner).
#
# Installs rerun-sdk 0.36.3 (the version the recordings are written with) into a venv
# under $HOME/.cache when it is missing; exits 3 when that install fails (no network), so a
# caller can tell "could not check" from "checked and bad" (exit 1). `rerun rrd verify`
# exits 0 even when it found no file to check, so its report is checked too: one
# "verified without error" per file.
set -euo pipefail

VERSION=0.36.3
VENV="${COATI_RERUN_VENV:-$HOME/.cache/coati/rerun-venv}"
RERUN="$VENV/bin/rerun"

if ! "$RERUN" --version 2>/dev/null | grep -q "$VERSION"; then
    echo "installing rerun-sdk==$VERSION into $VENV" >&2
    if ! { python3 -m venv "$VENV" && "$VENV/bin/pip" install --quiet "rerun-sdk==$VERSION"; }; then
        echo "could not install rerun-sdk==$VERSION into $VENV" >&2
        exit 3
    fi
fi

files=("$@")
if [ ${#files[@]} -eq 0 ]; then
    cd "$(dirname "$0")/.."
    out="$(mktemp -d)"
    trap 'rm -rf "$out"' EXIT
    cargo run --release --quiet -- run scenarios/seed12.toml --planner astar --out "$out" >/dev/null
    files=("$out/seed12-astar-s1.rrd")
fi

status=0
for f in "${files[@]}"; do
    if [ ! -s "$f" ]; then
        echo "FAIL $f: missing or empty" >&2
        status=1
        continue
    fi
    report="$("$RERUN" rrd verify "$f" 2>&1)" || true
    if grep -q "^1 file verified without error" <<<"$report"; then
        echo "ok   $f"
    else
        echo "FAIL $f:" >&2
        echo "$report" >&2
        status=1
    fi
done
exit $status

#!/usr/bin/env bash
# Builds the Python package from this clone into a venv under ~/.cache and runs its tests:
# `bash .ci/python.sh`. Exits 3 when it cannot check (no python3 with venv, or PyPI out of
# reach for maturin, numpy and pytest), so a caller can tell "skipped" from "failed" (1).
#
# The package builds into $CARGO_TARGET_DIR (the workspace's target when unset), reusing
# every artifact of the workspace's release build but coati's own crates, which are rebuilt
# from this clone's sources. The tests compare with the binary the workspace built.
set -euo pipefail
cd "$(dirname "$0")/.."

VENV="${COATI_PYTHON_VENV:-$HOME/.cache/coati/python-venv}"
TARGET="${CARGO_TARGET_DIR:-$PWD/target}"

if ! command -v python3 >/dev/null || ! python3 -c 'import venv, ensurepip' 2>/dev/null; then
    echo "python3 with venv not found" >&2
    exit 3
fi
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV" || { echo "could not create a venv in $VENV" >&2; exit 3; }
fi
# The build tools and test dependencies: from PyPI the first time, then already there.
if ! "$VENV/bin/pip" install --quiet --disable-pip-version-check "maturin>=1.9,<2" numpy pytest; then
    echo "could not install maturin, numpy and pytest into $VENV" >&2
    exit 3
fi

# A target directory outside the clone (CI's, shared by its runs from different clones):
# coati's crates as the package builds them are rebuilt from this clone's sources, as
# .ci/run does for the workspace's, since cargo would trust those built from another clone.
[ -z "${CARGO_TARGET_DIR:-}" ] || CARGO_TARGET_DIR="$TARGET" cargo clean --release --manifest-path python/Cargo.toml -p coati-python -p coati-model \
    -p coati-planner -p coati-sim -p coati-validate -p coati-pipeline -p coati-record >/dev/null 2>&1 || true
# Without build isolation: the venv's maturin, so no download here; any failure is the build's.
PATH="$VENV/bin:$PATH" CARGO_TARGET_DIR="$TARGET" "$VENV/bin/pip" install --quiet --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps ./python

# From the tests' directory, where `import coati` is the installed package (python/coati,
# the sources without the native module, is not on the path).
cd python/tests
COATI_BIN="${COATI_BIN:-$TARGET/release/coati}" "$VENV/bin/python" -m pytest -q -p no:cacheprovider .

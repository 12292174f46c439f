#!/usr/bin/env bash
# Fuzzes the parsers of every file coati reads, each target for a bounded time.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
#
# SECONDS_PER_TARGET defaults to 60; the targets default to all of them (scenario, plan,
# report, suite, map, scen, lacam, eecbs, lorr_output, lorr_problem), run one after another on one core. New interesting inputs go to
# fuzz/target/corpus/<target> (not committed). To keep them, copy them into
# fuzz/corpus/<target> and minimise that to the inputs that reach new edges:
#   RUSTC_BOOTSTRAP=1 cargo fuzz cmin --sanitizer none --debug-assertions <target> \
#       corpus/<target> -- -use_counters=0
# A crash, a timeout (10 s for one input) or running
# out of memory (2 GiB) fails the target: libFuzzer saves the input under
# fuzz/artifacts/<target>/ and the script exits 1 after trying every target.
#
# cargo-fuzz needs nightly features; on the stable toolchain RUSTC_BOOTSTRAP=1 enables
# them. The targets are built without a sanitizer (the code under test is safe Rust, so
# a panic is what there is to find, and uninstrumented runs are several times faster) but
# with debug assertions, so that an arithmetic overflow is a crash too.
set -euo pipefail
cd "$(dirname "$0")/../fuzz"

secs="${1:-60}"
[ $# -gt 0 ] && shift
if ! [[ "$secs" =~ ^[0-9]+$ ]] || [ "$secs" -eq 0 ]; then
    echo "usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]" >&2
    exit 2
fi
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scenario plan report suite map scen lacam eecbs lorr_output lorr_problem)

if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked
fi
export RUSTC_BOOTSTRAP=1
flags=(--sanitizer none --debug-assertions)
cargo fuzz build "${flags[@]}"

mkdir -p target/fuzz-logs
failed=()
for t in "${targets[@]}"; do
    mkdir -p "target/corpus/$t"
    log="target/fuzz-logs/$t.log"
    echo "== fuzz target $t for ${secs}s (log: fuzz/$log)"
    if cargo fuzz run "${flags[@]}" "$t" "target/corpus/$t" "corpus/$t" -- \
        -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 >"$log" 2>&1; then
        grep -E '^Done [0-9]+ runs' "$log" || true
    else
        failed+=("$t")
        tail -n 40 "$log"
        echo "== $t FAILED; the input is in fuzz/artifacts/$t/"
    fi
done

if [ ${#failed[@]} -gt 0 ]; then
    echo "fuzzing failed: ${failed[*]}" >&2
    exit 1
fi
echo "fuzzing passed: ${targets[*]}"

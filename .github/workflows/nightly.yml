# The nightly regression of contact counts: every run of scenarios/suite.toml is planned,
# executed in physics and compared with its committed baseline; a run with more contacts,
# fewer arrivals, a lost verdict or a clearance drop fails the job.
name: nightly

on:
  schedule:
    - cron: "17 2 * * *"
  workflow_dispatch:

jobs:
  regress:
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2, 3]
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@1.95
      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            target
          key: cargo-${{ runner.os }}-${{ hashFiles('Cargo.lock') }}
      - name: Regression shard ${{ matrix.shard }} of 3
        run: >
          cargo run --release -- regress --shard ${{ matrix.shard }}/3
          --out out --results out/results-${{ matrix.shard }}.json
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: regress-shard-${{ matrix.shard }}
          path: out/

  merge:
    needs: regress
    if: always()
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@1.95
      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            target
          key: cargo-${{ runner.os }}-${{ hashFiles('Cargo.lock') }}
      - uses: actions/download-artifact@v4
        with:
          path: shards
      - name: Merge the shards into one results file and one JUnit file
        run: >
          cargo run --release -- merge shards/regress-shard-*/results-*.json
          --results nightly/results.json --junit nightly/junit.xml
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: nightly
          path: nightly/

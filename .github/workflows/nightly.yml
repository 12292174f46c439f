# The nightly regression of contact counts: every run of scenarios/suite.toml is planned,
# executed in physics and compared with its committed baseline; a run with more contacts,
# fewer arrivals, a lost verdict or a clearance drop fails the job.
#
# What the morning reader gets: on the run's page, each shard's Markdown summary and the
# whole suite's (counts, the regressed runs with their diffs and the commands that
# reproduce them); as artifacts, the recordings of every regressed run beside its
# baseline's (`rerun x.rrd x.baseline.rrd` shows both side by side), the plans, reports,
# results and JUnit file; and the trend of every run over the nights.
#
# The history of the nights (coati-history/1) lives on the branch `nightly-history`, with
# the trend figures drawn from it: artifacts expire (90 days at most) and belong to one
# run, while the trend is meant to span months, survive a gap of quiet nights, and be read
# on GitHub without downloading anything. Only the nights of the default branch are kept.
name: nightly

on:
  schedule:
    - cron: "17 2 * * *"
  workflow_dispatch:

# One night at a time: two merge jobs must not push the history at once.
concurrency:
  group: nightly
  cancel-in-progress: false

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
          --summary out/summary-${{ matrix.shard }}.md
      - name: The shard's summary on the run's page
        if: always()
        run: cat out/summary-${{ matrix.shard }}.md >> "$GITHUB_STEP_SUMMARY" 2>/dev/null || true
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: regress-shard-${{ matrix.shard }}
          path: |
            out/
            !out/*.rrd
      # The recordings of what regressed: <id>.rrd (this run) and <id>.baseline.rrd.
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: recordings-shard-${{ matrix.shard }}
          path: out/*.rrd
          if-no-files-found: ignore

  merge:
    needs: regress
    if: always()
    runs-on: ubuntu-latest
    permissions:
      contents: write # to push the history to the branch nightly-history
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
          pattern: regress-shard-*
          path: shards
      - name: The history so far (branch nightly-history; a new one the first night)
        run: |
          if git fetch --depth=1 origin nightly-history; then
            git worktree add --detach history FETCH_HEAD
          else
            git worktree add --orphan -b nightly-history history
          fi
      - name: Merge the shards, append the night to the history, draw the trend
        id: merge
        run: |
          set +e
          cargo run --release -- merge shards/regress-shard-*/results-*.json \
            --results nightly/results.json --junit nightly/junit.xml --summary nightly/summary.md \
            --history history/history.jsonl --date "$(date -u +%F)" --commit "$GITHUB_SHA" \
            --plot history/trend
          echo "code=$?" >> "$GITHUB_OUTPUT"
      - name: The suite's summary on the run's page
        if: always()
        run: |
          cat nightly/summary.md >> "$GITHUB_STEP_SUMMARY" 2>/dev/null || true
          echo "The recordings of shard K/3 are the artifact \`recordings-shard-K\` of this run; the trend of every run over the nights is on the branch \`nightly-history\`, folder \`trend/\`." >> "$GITHUB_STEP_SUMMARY"
      - name: Keep the history
        if: always() && github.ref == format('refs/heads/{0}', github.event.repository.default_branch) && (steps.merge.outputs.code == '0' || steps.merge.outputs.code == '1')
        run: |
          cd history
          git add history.jsonl trend
          git -c user.name="coati nightly" -c user.email="nightly@users.noreply.github.com" \
            commit --quiet -m "Night of $(date -u +%F): ${GITHUB_SHA}" || exit 0
          git push origin HEAD:refs/heads/nightly-history
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: nightly
          path: |
            nightly/
            history/history.jsonl
            history/trend/
      - name: Fail on a regression or an error
        if: always() && steps.merge.outputs.code != '0'
        run: exit "${{ steps.merge.outputs.code || 2 }}"

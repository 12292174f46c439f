//! `coati merge`: shard results into one results file, JUnit file and summary, and the
//! night into the history; `coati trend`: the history drawn.

use super::text::{self, Commands};
use crate::cli::{MergeArgs, TrendArgs};
use crate::commands::{Outcome, Written};
use crate::files;
use crate::trend_plot::{self, Gate};
use anyhow::{Result, anyhow};
use coati_validate::Report;
use coati_validate::history::{History, Night};
use coati_validate::regress::{self, Results};
use coati_validate::report::digest;
use coati_validate::suite::{self, SuiteRun};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `coati merge`: shard results into one results file and one JUnit file; with
/// `--summary`, the suite's Markdown summary; with `--history`, the night appended.
pub fn merge(args: &MergeArgs) -> Result<Outcome> {
    // Shards of `coati robust` merge into a robust report.
    if let Some(first) = args.inputs.first()
        && coati_validate::robust::RobustShard::is_shard(&files::read_text(first)?)
    {
        return super::super::robust::merge(args);
    }
    // Every input first: the night, the history so far, the shards.
    let night = match (&args.history, &args.date, &args.commit) {
        (Some(_), Some(d), Some(c)) => Some(Night::new(d, c).map_err(|e| anyhow!(e))?),
        _ => None,
    };
    let history = match &args.history {
        Some(path) => Some(read_history(path, true)?),
        None => None,
    };
    let mut parts = Vec::new();
    for path in &args.inputs {
        let source = path.display().to_string();
        let r = Results::parse(&files::read_text(path)?, &source).map_err(|e| anyhow!("{e}"))?;
        parts.push((source, r));
    }
    let merged = regress::merge(&parts).map_err(|e| anyhow!(e))?;
    let mut written = Written::default();
    files::write_atomic(&args.results, merged.to_json().as_bytes())?;
    written.add(&args.results);
    if let Some(j) = &args.junit {
        written.check("writing the JUnit file")?;
        files::write_atomic(j, regress::junit(&merged, !args.no_timings).as_bytes())?;
        written.add(j);
    }
    if let Some(path) = &args.summary {
        written.check("writing the summary")?;
        // Which shard ran each run, to say where its recordings are.
        let shards: BTreeMap<usize, String> = parts
            .iter()
            .flat_map(|(_, p)| p.runs.iter().filter_map(|r| p.shard.as_ref().map(|s| (r.index, format!("shard {s}")))))
            .collect();
        let suite_runs = suite_runs(&merged);
        let runs: BTreeMap<String, &SuiteRun> = suite_runs.iter().map(|r| (r.id.clone(), r)).collect();
        let commands =
            Commands::new(Path::new(&merged.suite), &args.baseline, regress::DEFAULT_CLEARANCE_TOLERANCE, false);
        let extras = text::merged_extras(&merged, &shards, &runs, &commands, &args.baseline);
        let md = coati_validate::summary::markdown("coati merge", &merged, &extras);
        files::write_atomic(path, md.as_bytes())?;
        written.add(path);
    }
    print!("{}", text::summary_text(&merged, &BTreeMap::new()));
    println!("merged {} runs into {}", merged.runs.len(), args.results.display());
    if let (Some(path), Some(mut history), Some(night)) = (&args.history, history, night) {
        written.check("writing the history")?;
        let replaced = history.add_night(&night, &merged);
        files::write_atomic(path, history.to_text().as_bytes())?;
        written.add(path);
        let again = if replaced > 0 { format!(", replacing the {replaced} of its earlier run") } else { String::new() };
        println!(
            "history: night {} ({} runs) appended to {}{again}; {} nights",
            night.date,
            merged.runs.len(),
            path.display(),
            history.nights().len()
        );
        if let Some(dir) = &args.plot {
            plot(&history, dir, &args.baseline, &mut written)?;
        }
    }
    Ok(if merged.failed() { Outcome::Violation } else { Outcome::Clean })
}

/// `coati trend`: a history's runs drawn over its nights.
pub fn trend(args: &TrendArgs) -> Result<Outcome> {
    let history = read_history(&args.history, false)?;
    if history.entries.is_empty() {
        anyhow::bail!(
            "{}: the history has no night to draw; append nights with coati merge --history",
            args.history.display()
        );
    }
    let mut written = Written::default();
    plot(&history, &args.plot, &args.baseline, &mut written)?;
    Ok(Outcome::Clean)
}

/// Reads a history; a missing file is an empty history when `may_be_new`.
fn read_history(path: &Path, may_be_new: bool) -> Result<History> {
    if may_be_new && !path.exists() {
        return Ok(History::default());
    }
    History::parse(&files::read_text(path)?, &path.display().to_string()).map_err(|e| anyhow!("{e}"))
}

/// One SVG per run in `dir`, with its gate from the baseline in `baselines` when there is
/// one.
fn plot(history: &History, dir: &Path, baselines: &Path, written: &mut Written) -> Result<()> {
    let gates = gates(history, baselines)?;
    let figures = trend_plot::figures(history, &gates)?;
    files::ensure_dir(dir)?;
    for (name, svg) in &figures {
        written.check("drawing the trend")?;
        let path: PathBuf = dir.join(name);
        files::write_atomic(&path, svg.as_bytes())?;
        written.add(&path);
    }
    let with = if gates.is_empty() {
        format!(" (no gates: no baseline of theirs in {})", baselines.display())
    } else {
        format!(", {} with the gate of their baseline in {}", gates.len(), baselines.display())
    };
    println!("trend: {} runs over {} nights drawn in {}{with}", figures.len(), history.nights().len(), dir.display());
    Ok(())
}

/// Each run's gate: its committed baseline, when `baselines` holds one. A baseline that is
/// there but cannot be read is bad input.
fn gates(history: &History, baselines: &Path) -> Result<BTreeMap<String, Gate>> {
    let mut out = BTreeMap::new();
    for s in history.series() {
        let path = baselines.join(format!("{}.report.json", s.run));
        if !path.is_file() {
            continue;
        }
        let report =
            Report::parse(&files::read_text(&path)?, &path.display().to_string()).map_err(|e| anyhow!("{e}"))?;
        out.insert(s.run.to_string(), Gate::of(&report, regress::DEFAULT_CLEARANCE_TOLERANCE));
    }
    Ok(out)
}

/// The suite's runs, when the suite file the results name is here and is the one they ran
/// (for the commands that reproduce a run alone); none otherwise.
fn suite_runs(results: &Results) -> Vec<SuiteRun> {
    let Ok(text) = std::fs::read_to_string(&results.suite) else {
        return Vec::new();
    };
    if digest(text.as_bytes()) != results.suite_digest {
        return Vec::new();
    }
    suite::parse(&text, &results.suite).unwrap_or_default()
}

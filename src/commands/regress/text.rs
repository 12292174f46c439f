//! What `coati regress` and `coati merge` say: the summary on standard output, and what the
//! Markdown summary needs beyond the results (each run's recordings, notes and the commands
//! that reproduce it).

use super::record::Recordings;
use crate::shell::{flags, sh};
use coati_model::Kind;
use coati_validate::finding::Status;
use coati_validate::regress::{DEFAULT_CLEARANCE_TOLERANCE, Results, RunResult};
use coati_validate::suite::SuiteRun;
use coati_validate::summary::RunExtras;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub(super) fn status_name(s: Status) -> &'static str {
    match s {
        Status::Pass => "pass",
        Status::Improved => "improved",
        Status::Regressed => "REGRESSED",
    }
}

/// One line per run, then the findings, recordings and notes of every run that has any.
pub(super) fn summary_text(results: &Results, recordings: &BTreeMap<String, Recordings>) -> String {
    let mut out = String::new();
    let count = |s: Status| results.runs.iter().filter(|r| r.status == s).count();
    for r in &results.runs {
        let c = r.report.contacts;
        out.push_str(&format!(
            "{:<10} {:<36} contacts {}/{}/{}/{}  {}\n",
            status_name(r.status),
            r.id,
            c[Kind::Robot],
            c[Kind::Static],
            c[Kind::Dynamic],
            c[Kind::Wall],
            if r.report.verdict.clean() { "clean" } else { "violation" }
        ));
        if let Some(b) = &r.robust {
            let c = b.contact;
            out.push_str(&format!(
                "{:<10} {:<36} robust: contact in {:.1}% [{:.1}%, {:.1}%] of {} trials (policy {})\n",
                "",
                "",
                c.share * 100.0,
                c.low * 100.0,
                c.high * 100.0,
                b.header.trials,
                b.header.options.policy
            ));
        }
        for f in &r.findings {
            out.push_str(&format!("    {} {}\n", f.kind.label(), f.message));
        }
        if let Some(rec) = recordings.get(&r.id) {
            match (&rec.current, &rec.baseline) {
                (Some(c), Some(b)) => out.push_str(&format!(
                    "    recordings: {} (this run) and {} (the baseline's); open both together: rerun {} {}\n",
                    c.display(),
                    b.display(),
                    sh(&c.display().to_string()),
                    sh(&b.display().to_string())
                )),
                (Some(c), None) if r.status == Status::Regressed => {
                    out.push_str(&format!("    recording: {} (this run)\n", c.display()))
                }
                _ => {}
            }
            for n in &rec.notes {
                out.push_str(&format!("    note: {n}\n"));
            }
        }
    }
    out.push_str(&format!(
        "{} runs: {} pass, {} improved, {} regressed (contacts are robot-robot/static/dynamic/wall)\n",
        results.runs.len(),
        count(Status::Pass),
        count(Status::Improved),
        count(Status::Regressed)
    ));
    out
}

/// The commands that reproduce a run locally, from the repository's root.
pub(super) struct Commands {
    suite: PathBuf,
    /// The regress options that are not the defaults (`--baseline`, `--tolerance`, `--exact`).
    options: String,
}

impl Commands {
    pub(super) fn new(suite: &Path, baseline: &Path, tolerance: f64, exact: bool) -> Commands {
        let mut options = String::new();
        if baseline != Path::new("scenarios/baselines") {
            options.push_str(&format!(" --baseline {}", sh(&baseline.display().to_string())));
        }
        if tolerance != DEFAULT_CLEARANCE_TOLERANCE {
            options.push_str(&format!(" --tolerance {tolerance}"));
        }
        if exact {
            options.push_str(" --exact");
        }
        Commands { suite: suite.to_path_buf(), options }
    }

    /// The run against its baseline (which writes its recordings, when it regresses, into
    /// `recordings/regress`), how to open them, and the run alone when its suite entry is
    /// known.
    pub(super) fn reproduce(&self, id: &str, run: Option<&SuiteRun>, pair: bool) -> Vec<String> {
        let suite = sh(&self.suite.display().to_string());
        let mut lines = vec![
            "# the run against its baseline; a regression writes its recordings into recordings/regress".to_string(),
            format!("cargo run --release -- regress --suite {suite}{} --only {}", self.options, sh(id)),
        ];
        if pair {
            lines.push(format!("rerun recordings/regress/{id}.rrd recordings/regress/{id}.baseline.rrd"));
        }
        if let Some(run) = run {
            let dir = self.suite.parent().unwrap_or(Path::new(""));
            let scenario = sh(&dir.join(&run.scenario).display().to_string());
            let (plan_options, sim_options) = run.options.changed();
            lines.push("# the run alone".into());
            match (run.planner, &run.plan) {
                (Some(planner), _) => lines.push(format!(
                    "cargo run --release -- plan {scenario} --planner {} --seed {}{} -o {id}.plan.json && cargo run --release -- sim {scenario} --plan {id}.plan.json{} --report {id}.report.json",
                    planner.name(),
                    run.seed,
                    flags(&plan_options),
                    flags(&sim_options),
                )),
                (None, plan) => lines.push(format!(
                    "cargo run --release -- sim {scenario} --plan {}{}{} --report {id}.report.json",
                    sh(&dir.join(plan.as_deref().unwrap_or_default()).display().to_string()),
                    flags(&plan_options),
                    flags(&sim_options),
                )),
            }
        }
        lines
    }
}

/// What the Markdown summary adds to each run that regressed or has recordings: the files
/// (by name: they sit in the output directory), the notes, the commands.
pub(super) fn extras(
    results: &Results,
    recordings: &BTreeMap<String, Recordings>,
    runs: &BTreeMap<String, &SuiteRun>,
    commands: &Commands,
) -> BTreeMap<String, RunExtras> {
    let name = |p: &Option<PathBuf>, what: &str| {
        p.as_ref().map(|p| format!("`{}` ({what})", p.file_name().unwrap_or_default().to_string_lossy()))
    };
    let mut out = BTreeMap::new();
    for r in results.runs.iter().filter(|r| r.status == Status::Regressed) {
        let rec = recordings.get(&r.id);
        let files = rec
            .map(|x| {
                [name(&x.current, "this run"), name(&x.baseline, "the baseline's")].into_iter().flatten().collect()
            })
            .unwrap_or_default();
        let pair = rec.is_some_and(Recordings::is_pair);
        out.insert(
            r.id.clone(),
            RunExtras {
                recordings: files,
                notes: rec.map(|x| x.notes.clone()).unwrap_or_default(),
                reproduce: commands.reproduce(&r.id, runs.get(&r.id).copied(), pair),
            },
        );
    }
    out
}

/// What `coati merge` knows of a shard's recordings: their names, by the shard that ran it.
/// A regressed run has the pair unless its baseline in `baselines` has no plan (when that
/// directory is here to tell), then its own recording and the note that says why.
pub(super) fn merged_extras(
    results: &Results,
    shards: &BTreeMap<usize, String>,
    runs: &BTreeMap<String, &SuiteRun>,
    commands: &Commands,
    baselines: &Path,
) -> BTreeMap<String, RunExtras> {
    let mut out = BTreeMap::new();
    for r in results.runs.iter().filter(|r: &&RunResult| r.status == Status::Regressed) {
        let from = shards.get(&r.index).map(|s| format!(" in the output of {s}")).unwrap_or_default();
        let plan = baselines.join(format!("{}.plan.json", r.id));
        let pair = !baselines.is_dir() || plan.exists();
        let (recordings, notes) = if pair {
            (format!("`{0}.rrd` (this run) and `{0}.baseline.rrd` (the baseline's){from}", r.id), Vec::new())
        } else {
            (format!("`{}.rrd` (this run){from}", r.id), vec![super::record::no_plan_note(&plan)])
        };
        out.insert(
            r.id.clone(),
            RunExtras {
                recordings: vec![recordings],
                notes,
                reproduce: commands.reproduce(&r.id, runs.get(&r.id).copied(), pair),
            },
        );
    }
    out
}

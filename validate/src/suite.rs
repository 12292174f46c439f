//! The regression suite file (`scenarios/suite.toml`): which runs the nightly job makes.
//!
//! ```toml
//! [[run]]
//! scenario = "seed12.toml"   # relative to the suite file
//! planner = "coa"
//! seeds = [1, 2]
//! options = { objective = "sound", iterations = 1000 }
//! ```
//! Each entry expands to one run per seed, in file order; a run's id is
//! `<name or scenario file stem>-<planner>-s<seed>` and its baseline is
//! `<baseline dir>/<id>.report.json`.

use coati_planner::PlannerKind;
use coati_planner::scenario::{InputError, Problem};
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSuite {
    #[serde(default)]
    run: Vec<RawEntry>,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEntry {
    scenario: String,
    planner: String,
    #[serde(default)]
    name: Option<String>,
    #[serde(default = "default_seeds")]
    seeds: Vec<u64>,
    #[serde(default)]
    options: BTreeMap<String, toml::Value>,
}

fn default_seeds() -> Vec<u64> {
    vec![1]
}

/// The options a suite entry may set: the command line's planner and simulator options.
pub const OPTION_KEYS: &[&str] = &[
    "objective",
    "waypoints",
    "iterations",
    "population",
    "init",
    "line_noise",
    "randomness",
    "margin",
    "warm_start",
    "max_wait",
    "retries",
    "grid_resolution",
    "max_cells",
    "max_memory",
    "substeps",
    "max_steps",
    "arrival_tolerance",
];

/// One run of the suite.
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteRun {
    /// Position in the expanded suite: what sharding and merging order by.
    pub index: usize,
    pub id: String,
    /// As written in the suite file (relative to it).
    pub scenario: String,
    pub planner: PlannerKind,
    pub seed: u64,
    pub options: BTreeMap<String, toml::Value>,
}

/// Reads a suite and expands it into runs. `source` names the file in messages.
pub fn parse(text: &str, source: &str) -> Result<Vec<SuiteRun>, InputError> {
    let raw: RawSuite = toml::from_str(text).map_err(|e| {
        let position = e.span().map(|s| line_col(text, s.start));
        InputError {
            source: source.into(),
            problems: vec![Problem { position, entry: String::new(), message: e.message().trim_end().to_string() }],
        }
    })?;
    let mut problems = Vec::new();
    let mut runs = Vec::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    if raw.run.is_empty() {
        problems.push(Problem {
            position: None,
            entry: "run".into(),
            message: "no runs: add at least one [[run]] entry".into(),
        });
    }
    for (i, e) in raw.run.iter().enumerate() {
        let entry = format!("run[{i}]");
        let Some(planner) = PlannerKind::from_name(&e.planner) else {
            let known: Vec<&str> = PlannerKind::ALL.iter().map(|p| p.name()).collect();
            problems.push(Problem {
                position: None,
                entry: format!("{entry}.planner"),
                message: format!("unknown planner {:?}; use one of {}", e.planner, known.join(", ")),
            });
            continue;
        };
        for key in e.options.keys() {
            if !OPTION_KEYS.contains(&key.as_str()) {
                problems.push(Problem {
                    position: None,
                    entry: format!("{entry}.options.{key}"),
                    message: format!("unknown option; the options are {}", OPTION_KEYS.join(", ")),
                });
            }
        }
        if e.seeds.is_empty() {
            problems.push(Problem {
                position: None,
                entry: format!("{entry}.seeds"),
                message: "is empty; give at least one seed".into(),
            });
        }
        let stem = e.name.clone().unwrap_or_else(|| {
            let file = e.scenario.rsplit('/').next().unwrap_or(&e.scenario);
            file.strip_suffix(".toml").unwrap_or(file).to_string()
        });
        for &seed in &e.seeds {
            let id = format!("{stem}-{}-s{seed}", planner.name());
            if let Some(first) = seen.insert(id.clone(), i) {
                problems.push(Problem {
                    position: None,
                    entry: entry.clone(),
                    message: format!("run {id} is also made by run[{first}]; give one of them a different `name`"),
                });
            }
            runs.push(SuiteRun {
                index: runs.len(),
                id,
                scenario: e.scenario.clone(),
                planner,
                seed,
                options: e.options.clone(),
            });
        }
    }
    if problems.is_empty() { Ok(runs) } else { Err(InputError { source: source.into(), problems }) }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    (before.matches('\n').count() + 1, before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1)
}

/// A shard: the `k`-th (1-based) of `n` disjoint slices of the suite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// Parses `K/N` with 1 ≤ K ≤ N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {s:?}: expected K/N with 1 <= K <= N, e.g. 2/3");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Round-robin: run `index` belongs to shard `index mod n + 1`, so long and short
    /// entries spread evenly.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expands_entries_per_seed_in_order() {
        let text = "[[run]]\nscenario = \"a.toml\"\nplanner = \"coa\"\nseeds = [1, 2]\noptions = { iterations = 10 }\n[[run]]\nscenario = \"dir/b.toml\"\nplanner = \"astar\"\n";
        let runs = parse(text, "suite.toml").unwrap();
        let ids: Vec<&str> = runs.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(ids, ["a-coa-s1", "a-coa-s2", "b-astar-s1"]);
        assert_eq!(runs[1].options["iterations"], toml::Value::Integer(10));
        assert_eq!(runs[2].index, 2);
    }

    #[test]
    fn bad_suites_name_the_entry() {
        let e = parse("[[run]]\nscenario = \"a.toml\"\nplanner = \"rrt\"\n", "suite.toml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "suite.toml: 1 problem\n  suite.toml: run[0].planner: unknown planner \"rrt\"; use one of coa, astar, thetastar, prioritized"
        );
        let e = parse("[[run]]\nscenario = \"a.toml\"\nplanner = \"coa\"\noptions = { iteration = 3 }\n", "suite.toml")
            .unwrap_err();
        assert!(e.to_string().contains("run[0].options.iteration: unknown option"), "{e}");
        let e = parse("[[run]]\nscenario = \"a.toml\"\nplaner = \"coa\"\n", "suite.toml").unwrap_err();
        assert!(e.to_string().contains("suite.toml:3:1: unknown field `planer`"), "{e}");
        let e = parse(
            "[[run]]\nscenario = \"a.toml\"\nplanner = \"coa\"\n[[run]]\nscenario = \"b/a.toml\"\nplanner = \"coa\"\n",
            "s",
        )
        .unwrap_err();
        assert!(e.to_string().contains("run[1]: run a-coa-s1 is also made by run[0]"), "{e}");
    }

    #[test]
    fn shards_are_disjoint_and_cover_the_suite() {
        let shards: Vec<Shard> = (1..=3).map(|k| Shard::parse(&format!("{k}/3")).unwrap()).collect();
        for i in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.contains(i)).count(), 1);
        }
        assert!(Shard::parse("0/3").is_err() && Shard::parse("4/3").is_err() && Shard::parse("x").is_err());
    }
}

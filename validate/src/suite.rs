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
//! `<baseline dir>/<id>.report.json`. An entry's `options` are [`RunOptions`]: the keys of
//! the planners', the simulator's and the noise's option structs, read by serde from those
//! structs.
//!
//! An entry with `trials = N` is also executed N times under its noise options (`delay`,
//! `actuation_noise`, `obstacle_jitter`, `start_noise`) and its `policy`, the noise seeded
//! by the run's seed, as `coati robust` does; its robust baseline is
//! `<baseline dir>/<id>.robust.json`.

use coati_model::input::{InputError, Problem, line_col};
use coati_model::options::keys_of;
use coati_model::plan::run_id;
use coati_model::{NoiseOptions, SimOptions};
use coati_model::{OptionError, PlanOptions, PlannerKind};
use serde::Deserialize;
use serde::de::DeserializeOwned;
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
    #[serde(default)]
    planner: Option<String>,
    /// A plan file to execute instead of planning (any format `coati sim` reads).
    #[serde(default)]
    plan: Option<String>,
    #[serde(default)]
    name: Option<String>,
    #[serde(default = "default_seeds")]
    seeds: Vec<u64>,
    #[serde(default)]
    options: toml::Table,
    /// Robust trials of each run (none: only the ideal run).
    #[serde(default)]
    trials: Option<u64>,
}

fn default_seeds() -> Vec<u64> {
    vec![1]
}

/// The options of one run: the planners', the simulator's and (for robust trials) the
/// noise's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunOptions {
    pub plan: PlanOptions,
    pub sim: SimOptions,
    pub noise: NoiseOptions,
}

impl RunOptions {
    /// Reads and checks options given as a table of keys (a suite entry's `options`, a
    /// `compare --planner NAME:key=value,...` spec): each key is an option of the planners
    /// or of the simulator, named as in their structs.
    pub fn from_table(table: &toml::Table) -> Result<RunOptions, OptionError> {
        let (plan_keys, sim_keys, noise_keys) =
            (keys_of::<PlanOptions>(), keys_of::<SimOptions>(), keys_of::<NoiseOptions>());
        let (mut plan, mut sim, mut noise) = (toml::Table::new(), toml::Table::new(), toml::Table::new());
        for (k, v) in table {
            let side = if plan_keys.contains(k) {
                &mut plan
            } else if sim_keys.contains(k) {
                &mut sim
            } else if noise_keys.contains(k) {
                &mut noise
            } else {
                let mut all = [plan_keys.as_slice(), sim_keys.as_slice(), noise_keys.as_slice()].concat();
                all.sort();
                return Err(OptionError::new(k, format!("unknown option; the options are {}", all.join(", "))));
            };
            side.insert(k.clone(), v.clone());
        }
        let options = RunOptions { plan: read_options(plan)?, sim: read_options(sim)?, noise: read_options(noise)? };
        options.plan.validate()?;
        options.sim.validate()?;
        options.noise.validate()?;
        Ok(options)
    }

    /// Reads `key=value` pairs: each value as a TOML value (`5`, `0.5`, `true`), else as
    /// the string it is (`paper`, `per-coati`).
    pub fn from_pairs(pairs: &[(String, String)]) -> Result<RunOptions, OptionError> {
        let mut table = toml::Table::new();
        for (k, v) in pairs {
            let value = toml::from_str::<toml::Table>(&format!("v = {v}"))
                .ok()
                .and_then(|mut t| t.remove("v"))
                .unwrap_or_else(|| toml::Value::String(v.clone()));
            table.insert(k.replace('-', "_"), value);
        }
        RunOptions::from_table(&table)
    }
}

impl RunOptions {
    /// The options that differ from their defaults, as `(key, value)` in key order, the
    /// planners' and the simulator's apart, values as the command line takes them (`5`,
    /// `0.5`, `paper`, `per-coati`): what commands that repeat the run must give.
    pub fn changed(&self) -> (Vec<(String, String)>, Vec<(String, String)>) {
        (changed_keys(&self.plan, &PlanOptions::default()), changed_keys(&self.sim, &SimOptions::default()))
    }
}

/// The fields of an options struct that differ from `default`, as `(key, value)` in key
/// order, values as the command line takes them.
pub fn changed_keys<T: serde::Serialize>(value: &T, default: &T) -> Vec<(String, String)> {
    let (Ok(serde_json::Value::Object(v)), Ok(serde_json::Value::Object(d))) =
        (serde_json::to_value(value), serde_json::to_value(default))
    else {
        return Vec::new();
    };
    let mut out: Vec<(String, String)> = v
        .into_iter()
        .filter(|(k, x)| !x.is_null() && d.get(k) != Some(x))
        .map(|(k, x)| (k, x.as_str().map(String::from).unwrap_or_else(|| x.to_string())))
        .collect();
    out.sort();
    out
}

/// An options struct from the keys that belong to it; a value of the wrong type is an
/// error naming its key.
fn read_options<T: DeserializeOwned>(table: toml::Table) -> Result<T, OptionError> {
    for (k, v) in &table {
        let one: toml::Table = [(k.clone(), v.clone())].into_iter().collect();
        if let Err(e) = toml::Value::Table(one).try_into::<T>() {
            return Err(OptionError::new(k, e.to_string().trim_end().to_string()));
        }
    }
    toml::Value::Table(table).try_into::<T>().map_err(|e| OptionError::new("options", e.to_string()))
}

/// One run of the suite.
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteRun {
    /// Position in the expanded suite: what sharding and merging order by.
    pub index: usize,
    pub id: String,
    /// As written in the suite file (relative to it).
    pub scenario: String,
    /// The planner; `None` for a run that executes a plan file.
    pub planner: Option<PlannerKind>,
    /// The plan file a run executes instead of planning, as written (relative to the suite).
    pub plan: Option<String>,
    pub seed: u64,
    pub options: RunOptions,
    /// Robust trials (with `options.noise`, seeded by `seed`), if the entry asks for them.
    pub trials: Option<u64>,
}

/// Reads a suite and expands it into runs. `source` names the file in messages.
pub fn parse(text: &str, source: &str) -> Result<Vec<SuiteRun>, InputError> {
    let raw: RawSuite = toml::from_str(text).map_err(|e| {
        let position = e.span().map(|s| line_col(text, s.start));
        InputError::one(source, Problem::at(position, "", e.message().trim_end()))
    })?;
    let mut problems = Vec::new();
    let mut runs = Vec::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    if raw.run.is_empty() {
        problems.push(Problem::new("run", "no runs: add at least one [[run]] entry"));
    }
    for (i, e) in raw.run.iter().enumerate() {
        let entry = format!("run[{i}]");
        let planner = match (&e.planner, &e.plan) {
            (Some(name), None) => match PlannerKind::from_name(name) {
                Some(p) => Some(p),
                None => {
                    let message = format!("unknown planner {name:?}; use one of {}", PlannerKind::names());
                    problems.push(Problem::new(format!("{entry}.planner"), message));
                    continue;
                }
            },
            (None, Some(_)) => None,
            (Some(_), Some(_)) => {
                let message = "names both a planner and a plan file; a run plans or executes a given plan, not both";
                problems.push(Problem::new(entry.clone(), message));
                continue;
            }
            (None, None) => {
                let message = format!("missing: name a planner ({}) or a plan file (`plan`)", PlannerKind::names());
                problems.push(Problem::new(format!("{entry}.planner"), message));
                continue;
            }
        };
        if e.plan.is_some() && e.seeds != default_seeds() {
            let message = "a run of a plan file has no seeds (its plan is given; the noise of its trials takes seed 1); remove them";
            problems.push(Problem::new(entry.clone(), message));
            continue;
        }
        let options = match RunOptions::from_table(&e.options) {
            Ok(o) => o,
            Err(OptionError { key, message }) => {
                problems.push(Problem::new(format!("{entry}.options.{key}"), message));
                continue;
            }
        };
        if e.trials == Some(0) {
            problems.push(Problem::new(format!("{entry}.trials"), "must be at least 1; leave it out for no trials"));
        }
        if e.trials.is_none() && options.noise.any() {
            let message = "noise options need robust trials: add `trials = N` to the entry, or remove the noise";
            problems.push(Problem::new(format!("{entry}.options"), message));
        }
        if e.seeds.is_empty() {
            problems.push(Problem::new(format!("{entry}.seeds"), "is empty; give at least one seed"));
        }
        let stem = e.name.clone().unwrap_or_else(|| {
            let file = e.scenario.rsplit('/').next().unwrap_or(&e.scenario);
            file.strip_suffix(".toml").unwrap_or(file).to_string()
        });
        for &seed in &e.seeds {
            let id = match planner {
                Some(p) => run_id(&stem, Some(p.name()), Some(seed)),
                None => run_id(&stem, Some("plan"), None),
            };
            if let Some(first) = seen.insert(id.clone(), i) {
                let message = format!("run {id} is also made by run[{first}]; give one of them a different `name`");
                problems.push(Problem::new(entry.clone(), message));
            }
            runs.push(SuiteRun {
                index: runs.len(),
                id,
                scenario: e.scenario.clone(),
                planner,
                plan: e.plan.clone(),
                seed,
                options: options.clone(),
                trials: e.trials,
            });
        }
    }
    InputError::check(source, problems)?;
    Ok(runs)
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
    fn a_run_may_execute_a_plan_file_instead_of_planning() {
        let text = "[[run]]\nscenario = \"lorr/maze.toml\"\nplan = \"lorr/out.json\"\nname = \"maze\"\noptions = { step_time = 3.0 }\n";
        let runs = parse(text, "s.toml").unwrap();
        assert_eq!(
            (runs[0].id.as_str(), runs[0].planner, runs[0].plan.as_deref()),
            ("maze-plan", None, Some("lorr/out.json"))
        );
        assert_eq!(runs[0].options.plan.step_time, 3.0);
        let both = text.replace("name =", "planner = \"coa\"\nname =");
        let e = parse(&both, "s.toml").unwrap_err().to_string();
        assert!(
            e.contains("run[0]: names both a planner and a plan file; a run plans or executes a given plan, not both"),
            "{e}"
        );
        let seeds = text.replace("name =", "seeds = [1, 2]\nname =");
        let e = parse(&seeds, "s.toml").unwrap_err().to_string();
        assert!(
            e.contains("run[0]: a run of a plan file has no seeds (its plan is given; the noise of its trials takes seed 1); remove them"),
            "{e}"
        );
        // Its trials, under delays drawn as a LoRR problem says (the binary reads the file).
        let delayed =
            text.replace("options = { step_time = 3.0 }", "trials = 20\noptions = { delay_from = \"lorr/p.json\" }");
        let runs = parse(&delayed, "s.toml").unwrap();
        assert_eq!((runs[0].trials, runs[0].seed), (Some(20), 1));
        assert_eq!(runs[0].options.noise.delay_from.as_deref(), Some("lorr/p.json"));
        assert_eq!(runs[0].options.noise.lorr_delay, None);
        let neither = text.replace("plan = \"lorr/out.json\"\n", "");
        let e = parse(&neither, "s.toml").unwrap_err().to_string();
        assert!(e.contains("run[0].planner: missing: name a planner (coa, astar, thetastar, prioritized, pibt, lacam) or a plan file (`plan`)"), "{e}");
    }

    #[test]
    fn robust_entries_carry_trials_policy_and_noise() {
        let text = "[[run]]\nscenario = \"a.toml\"\nplanner = \"prioritized\"\ntrials = 50\noptions = { delay = \"0.02:1-5\", policy = \"adg\", actuation_noise = 0.1 }\n";
        let runs = parse(text, "s.toml").unwrap();
        assert_eq!(runs[0].trials, Some(50));
        assert_eq!(runs[0].options.sim.policy, coati_model::Policy::Adg);
        assert_eq!(runs[0].options.noise.delay, Some("0.02:1-5".parse().unwrap()));
        assert_eq!(runs[0].options.noise.actuation_noise, 0.1);
        let e = parse(&text.replace("trials = 50\n", ""), "s.toml").unwrap_err().to_string();
        assert!(e.contains("run[0].options: noise options need robust trials: add `trials = N`"), "{e}");
        let e = parse(&text.replace("0.02:1-5", "0.02:5"), "s.toml").unwrap_err().to_string();
        assert!(e.contains("run[0].options.delay: \"0.02:5\" has no MIN-MAX range"), "{e}");
        let e = parse(&text.replace("trials = 50", "trials = 0"), "s.toml").unwrap_err().to_string();
        assert!(e.contains("run[0].trials: must be at least 1"), "{e}");
    }

    #[test]
    fn expands_entries_per_seed_in_order() {
        let text = "[[run]]\nscenario = \"a.toml\"\nplanner = \"coa\"\nseeds = [1, 2]\noptions = { iterations = 10 }\n[[run]]\nscenario = \"dir/b.toml\"\nplanner = \"astar\"\n";
        let runs = parse(text, "suite.toml").unwrap();
        let ids: Vec<&str> = runs.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(ids, ["a-coa-s1", "a-coa-s2", "b-astar-s1"]);
        assert_eq!(runs[1].options.plan.iterations, 10);
        assert_eq!(runs[2].options, RunOptions::default());
        assert_eq!(runs[2].index, 2);
    }

    #[test]
    fn bad_suites_name_the_entry() {
        let e = parse("[[run]]\nscenario = \"a.toml\"\nplanner = \"rrt\"\n", "suite.toml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "suite.toml: 1 problem\n  suite.toml: run[0].planner: unknown planner \"rrt\"; use one of coa, astar, thetastar, prioritized, pibt, lacam"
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
    fn options_go_to_their_struct_and_a_bad_one_is_named_by_its_key() {
        let pairs = |p: &[(&str, &str)]| {
            RunOptions::from_pairs(&p.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect::<Vec<_>>())
        };
        let o = pairs(&[("warm-start", "5"), ("objective", "paper"), ("substeps", "20"), ("margin", "1")]).unwrap();
        assert_eq!((o.plan.warm_start, o.plan.objective.name(), o.plan.margin), (5, "paper", Some(1.0)));
        assert_eq!(o.sim.substeps, 20);
        let e = pairs(&[("waypoints", "many")]).unwrap_err();
        assert_eq!(e.key, "waypoints");
        assert!(e.message.contains("invalid type: string \"many\", expected usize"), "{e}");
        assert_eq!(
            pairs(&[("substeps", "0")]).unwrap_err().to_string(),
            "substeps: must be at least 1 (physics steps per step), got 0"
        );
        let e = pairs(&[("objective", "best")]).unwrap_err();
        assert!(e.to_string().starts_with("objective: unknown variant `best`, expected `paper` or `sound`"), "{e}");
        let e = pairs(&[("gain", "2")]).unwrap_err();
        assert!(
            e.to_string().starts_with(
                "gain: unknown option; the options are actuation_noise, arrival_tolerance, delay, delay_from, distance_weight"
            ),
            "{e}"
        );
    }

    #[test]
    fn changed_options_are_those_off_their_default_as_the_command_line_spells_them() {
        let pairs = |p: &[(&str, &str)]| {
            RunOptions::from_pairs(&p.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect::<Vec<_>>())
                .unwrap()
                .changed()
        };
        let owned = |p: &[(&str, &str)]| p.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect::<Vec<_>>();
        assert_eq!(pairs(&[]), (vec![], vec![]));
        let got = pairs(&[("warm_start", "5"), ("randomness", "per-coati"), ("substeps", "20"), ("waypoints", "10")]);
        let want = (owned(&[("randomness", "per-coati"), ("warm_start", "5")]), owned(&[("substeps", "20")]));
        assert_eq!(got, want, "a default value is left out");
        let got = pairs(&[("objective", "paper"), ("line_noise", "0.1"), ("max_steps", "90")]);
        assert_eq!(got, (owned(&[("line_noise", "0.1"), ("objective", "paper")]), owned(&[("max_steps", "90")])));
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

//! Robust validation: what many noisy trials of one plan say (`coati-robust/1`), and the
//! shard files (`coati-robust-shard/1`) that `coati merge` combines into the same report.
//!
//! Each trial is reduced at once to a [`TrialOutcome`] (a few numbers, no trace), and the
//! report is a pure function of the [`RobustHeader`] and the outcomes in trial order
//! ([`RobustReport::summarise`]): whichever threads or machines ran the trials, the same
//! inputs give the same bytes. Shares come with their 95% Wilson interval, so a share
//! measured on few trials says how little it knows.

use crate::finding::{Finding, FindingKind};
use coati_model::input::{InputError, JsonFormat, Problem, read_json, write_json};
use coati_model::{Kind, NoiseOptions, PerKind, SimOptions, Summary};
use coati_model::{Plan, Scenario};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub const ROBUST_FORMAT: &str = "coati-robust/1";
pub const SHARD_FORMAT: &str = "coati-robust-shard/1";
const FORMAT: JsonFormat = JsonFormat { tag: ROBUST_FORMAT, what: "robust report" };
const SHARD: JsonFormat = JsonFormat { tag: SHARD_FORMAT, what: "shard of coati robust" };

/// How many of the worst robot pairs a report lists.
pub const WORST_PAIRS: usize = 5;

/// The normal quantile of a two-sided 95% interval.
const Z95: f64 = 1.959_963_984_540_054;

/// What one trial did, all the report needs of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialOutcome {
    pub index: u64,
    /// Contact episodes by kind (robot-robot ones once per pair).
    pub contacts: PerKind<u32>,
    /// The robots (by their place in the scenario) that took part in a contact.
    pub robots_in_contact: Vec<u32>,
    /// The robot pairs that touched, each once, ids in order.
    pub pairs: Vec<(String, String)>,
    /// The smallest clearance of any robot to a robot, a static or a dynamic obstacle.
    pub min_clearance: Option<f64>,
    /// The step the last robot arrived; `None` when some robot never did.
    pub makespan: Option<u64>,
    pub steps_below_d_safe: u64,
    pub max_tracking_error: f64,
    /// The trace digest: `coati sim --trial K` gives the same.
    pub digest: String,
}

impl TrialOutcome {
    pub fn new(index: u64, s: &Summary) -> TrialOutcome {
        let mut contacts = PerKind::<u32>::default();
        let mut pairs = Vec::new();
        for e in &s.episodes {
            contacts[e.kind] += 1;
            if e.kind == Kind::Robot {
                let (a, b) = if e.a <= e.b { (&e.a, &e.b) } else { (&e.b, &e.a) };
                pairs.push((a.clone(), b.clone()));
            }
        }
        pairs.sort();
        pairs.dedup();
        let robots_in_contact =
            s.robots.iter().enumerate().filter(|(_, r)| r.contacts.total() > 0).map(|(i, _)| i as u32).collect();
        let min_clearance = s
            .robots
            .iter()
            .flat_map(|r| Kind::MARGIN.iter().map(|&k| r.min_clearance[k]))
            .filter(|v| v.is_finite())
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
        let all_arrived = s.robots.iter().all(|r| r.arrived);
        let makespan = if all_arrived { s.robots.iter().filter_map(|r| r.arrival_step).max() } else { None };
        TrialOutcome {
            index,
            contacts,
            robots_in_contact,
            pairs,
            min_clearance: min_clearance.map(r6),
            makespan: if s.robots.is_empty() { Some(0) } else { makespan },
            steps_below_d_safe: s.robots.iter().map(|r| r.steps_below_d_safe).sum(),
            max_tracking_error: r6(s.robots.iter().map(|r| r.max_tracking_error).fold(0.0, f64::max)),
            digest: s.digest.clone(),
        }
    }

    pub fn any_contact(&self) -> bool {
        self.contacts.total() > 0
    }
}

/// What every trial of a batch shares: the inputs, the policy, the noise and the seed.
/// Shards of one batch carry the same header.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustHeader {
    pub scenario: String,
    pub planner: String,
    pub plan_seed: Option<u64>,
    /// SHA-256 of the plan file's bytes.
    pub plan_digest: String,
    /// The robots, in scenario order (the report's `robots` gives each one's risk).
    pub robot_ids: Vec<String>,
    pub options: SimOptions,
    pub noise: NoiseOptions,
    /// The delay model `noise.delay_from` was read into (`--delay-from`): what the trials'
    /// LoRR delays were drawn from (from `seed`, not the problem's own seed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lorr_delay: Option<coati_model::lorr::DelayConfig>,
    /// The seed of the noise: trial k draws from (seed, k).
    pub seed: u64,
    /// Trials of the whole batch (every shard).
    pub trials: u64,
    /// The share of trials with a contact the plan may have and still pass.
    pub max_risk: f64,
    /// The run without noise under the same policy.
    pub ideal: IdealRun,
}

impl RobustHeader {
    pub fn new(scenario: &Scenario, plan: &Plan, plan_digest: String, options: &SimOptions) -> RobustHeader {
        RobustHeader {
            scenario: scenario.name.clone(),
            planner: plan.planner.clone().unwrap_or_else(|| "external".into()),
            plan_seed: plan.seed,
            plan_digest,
            robot_ids: scenario.robots.iter().map(|r| r.id.clone()).collect(),
            options: *options,
            noise: NoiseOptions::default(),
            lorr_delay: None,
            seed: 0,
            trials: 0,
            max_risk: 0.0,
            ideal: IdealRun::default(),
        }
    }
}

/// The ideal run under the batch's policy, what every trial departs from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdealRun {
    pub contacts: PerKind<u32>,
    pub min_clearance: Option<f64>,
    pub makespan: Option<u64>,
    pub digest: String,
}

impl IdealRun {
    pub fn new(s: &Summary) -> IdealRun {
        let o = TrialOutcome::new(0, s);
        IdealRun { contacts: o.contacts, min_clearance: o.min_clearance, makespan: o.makespan, digest: o.digest }
    }
}

/// A share of trials with its 95% Wilson score interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Share {
    /// Trials where it happened.
    pub count: u64,
    pub share: f64,
    pub low: f64,
    pub high: f64,
}

impl Share {
    /// `count` of `n` trials; with no trials the interval is all of 0..1.
    pub fn new(count: u64, n: u64) -> Share {
        let (low, high) = wilson(count, n);
        let share = if n == 0 { 0.0 } else { count as f64 / n as f64 };
        Share { count, share: r6(share), low: r6(low), high: r6(high) }
    }

    /// The other share lies entirely above this one: a meaningful increase, which noise
    /// alone makes unlikely.
    pub fn exceeded_by(&self, other: &Share) -> bool {
        other.low > self.high
    }
}

/// The 95% Wilson score interval of `k` successes in `n` trials.
pub fn wilson(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Quantiles by nearest rank (the smallest value with at least that share of the values
/// at or below it), the mean and the extremes; `None` when there are no values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quantiles {
    /// Values the figures are of (trials with a value).
    pub n: u64,
    pub min: Option<f64>,
    pub p01: Option<f64>,
    pub p05: Option<f64>,
    pub p50: Option<f64>,
    pub p95: Option<f64>,
    pub max: Option<f64>,
    pub mean: Option<f64>,
}

impl Quantiles {
    pub fn of(mut xs: Vec<f64>) -> Quantiles {
        xs.sort_by(f64::total_cmp);
        let n = xs.len();
        let q = |p: f64| {
            (n > 0).then(|| {
                let rank = ((p * n as f64).ceil() as usize).clamp(1, n);
                r6(xs[rank - 1])
            })
        };
        Quantiles {
            n: n as u64,
            min: xs.first().copied().map(r6),
            p01: q(0.01),
            p05: q(0.05),
            p50: q(0.5),
            p95: q(0.95),
            max: xs.last().copied().map(r6),
            mean: (n > 0).then(|| r6(xs.iter().sum::<f64>() / n as f64)),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotRisk {
    pub id: String,
    /// Trials in which the robot took part in a contact of any kind.
    pub contact: Share,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairRisk {
    pub a: String,
    pub b: String,
    /// Trials in which the two touched.
    pub contact: Share,
}

/// The trial with the lowest clearance (the first such, by index).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorstTrial {
    pub index: u64,
    pub min_clearance: Option<f64>,
    pub contacts: PerKind<u32>,
    pub digest: String,
}

/// `coati-robust/1`: the verdict of many trials. (The header is flattened into it, which
/// serde cannot combine with `deny_unknown_fields`.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobustReport {
    pub format: String,
    #[serde(flatten)]
    pub header: RobustHeader,
    /// Trials with a contact of any kind.
    pub contact: Share,
    /// Trials with a contact of each kind.
    pub contact_by_kind: PerKind<Share>,
    /// Trials in which every robot arrived.
    pub all_arrived: Share,
    pub robots: Vec<RobotRisk>,
    /// The robot pairs that touched in the most trials (at most [`WORST_PAIRS`]).
    pub worst_pairs: Vec<PairRisk>,
    /// Per trial, the smallest clearance of any robot to anything held to `d_safe`.
    pub min_clearance: Quantiles,
    /// Over the trials in which every robot arrived.
    pub makespan: Quantiles,
    /// Per trial, robot-steps below `d_safe` (all robots).
    pub steps_below_d_safe: Quantiles,
    /// Per trial, the largest distance of any robot from its reference.
    pub max_tracking_error: Quantiles,
    pub worst_trial: Option<WorstTrial>,
    /// The share with a contact is at most `max_risk`.
    pub passed: bool,
}

impl RobustReport {
    /// The report of `outcomes`, one per trial of `header.trials`, in trial order.
    pub fn summarise(header: RobustHeader, outcomes: &[TrialOutcome]) -> RobustReport {
        let n = outcomes.len() as u64;
        let count = |f: &dyn Fn(&TrialOutcome) -> bool| outcomes.iter().filter(|o| f(o)).count() as u64;
        let contact = Share::new(count(&|o| o.any_contact()), n);
        let contact_by_kind = PerKind::from_fn(|k| Share::new(count(&|o| o.contacts[k] > 0), n));
        let all_arrived = Share::new(count(&|o| o.makespan.is_some()), n);
        let robots = header
            .robot_ids
            .iter()
            .enumerate()
            .map(|(i, id)| RobotRisk {
                id: id.clone(),
                contact: Share::new(count(&|o| o.robots_in_contact.contains(&(i as u32))), n),
            })
            .collect();
        let mut pair_counts: BTreeMap<&(String, String), u64> = BTreeMap::new();
        for o in outcomes {
            for p in &o.pairs {
                *pair_counts.entry(p).or_default() += 1;
            }
        }
        let mut pairs: Vec<(&(String, String), u64)> = pair_counts.into_iter().collect();
        // Most trials first; ties by ids (the map's order, kept by a stable sort).
        pairs.sort_by_key(|p| std::cmp::Reverse(p.1));
        let worst_pairs = pairs
            .into_iter()
            .take(WORST_PAIRS)
            .map(|((a, b), c)| PairRisk { a: a.clone(), b: b.clone(), contact: Share::new(c, n) })
            .collect();
        let worst = outcomes.iter().fold(None::<&TrialOutcome>, |w, o| match (w, o.min_clearance) {
            (None, _) => Some(o),
            (Some(w), Some(c)) if w.min_clearance.is_none_or(|wc| c < wc) => Some(o),
            (w, _) => w,
        });
        let passed = contact.share <= header.max_risk;
        RobustReport {
            format: ROBUST_FORMAT.into(),
            contact,
            contact_by_kind,
            all_arrived,
            robots,
            worst_pairs,
            min_clearance: Quantiles::of(outcomes.iter().filter_map(|o| o.min_clearance).collect()),
            makespan: Quantiles::of(outcomes.iter().filter_map(|o| o.makespan.map(|m| m as f64)).collect()),
            steps_below_d_safe: Quantiles::of(outcomes.iter().map(|o| o.steps_below_d_safe as f64).collect()),
            max_tracking_error: Quantiles::of(outcomes.iter().map(|o| o.max_tracking_error).collect()),
            worst_trial: worst.map(|o| WorstTrial {
                index: o.index,
                min_clearance: o.min_clearance,
                contacts: o.contacts,
                digest: o.digest.clone(),
            }),
            passed,
            header,
        }
    }

    pub fn to_json(&self) -> String {
        write_json(self)
    }

    pub fn parse(text: &str, source: &str) -> Result<RobustReport, InputError> {
        read_json(text, source, FORMAT)
    }
}

/// The trials one shard ran, with the batch's header: `coati merge` checks that the shards
/// belong to one batch and cover each trial once.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustShard {
    pub format: String,
    pub shard: String,
    pub header: RobustHeader,
    pub outcomes: Vec<TrialOutcome>,
}

impl RobustShard {
    pub fn to_json(&self) -> String {
        write_json(self)
    }

    pub fn parse(text: &str, source: &str) -> Result<RobustShard, InputError> {
        read_json(text, source, SHARD)
    }

    /// Whether `text` claims to be a shard file (its `format`), without reading the rest.
    pub fn is_shard(text: &str) -> bool {
        #[derive(Deserialize)]
        struct Tag {
            format: Option<String>,
        }
        serde_json::from_str::<Tag>(text).ok().and_then(|t| t.format).is_some_and(|f| f == SHARD_FORMAT)
    }
}

/// The report of the batch that `shards` (each with the file it came from) cover: the same
/// bytes one machine running every trial writes.
pub fn merge(shards: &[(String, RobustShard)]) -> Result<RobustReport, InputError> {
    let Some((first_source, first)) = shards.first() else {
        return Err(InputError::one("merge", Problem::new("inputs", "no shard files given")));
    };
    let mut problems = Vec::new();
    let mut outcomes: Vec<Option<&TrialOutcome>> = vec![None; first.header.trials as usize];
    for (source, s) in shards {
        if s.header != first.header {
            problems.push(problem(
                source,
                format!(
                    "its header (scenario, plan, options, noise, seed, trials or max_risk) differs from {first_source}'s; merge only the shards of one batch"
                ),
            ));
            continue;
        }
        for o in &s.outcomes {
            match outcomes.get_mut(o.index as usize) {
                Some(slot @ None) => *slot = Some(o),
                Some(Some(_)) => problems.push(problem(
                    source,
                    format!("trial {} is in more than one shard; give each shard once", o.index),
                )),
                None => problems.push(problem(
                    source,
                    format!("trial {} is beyond the batch's {} trials", o.index, first.header.trials),
                )),
            }
        }
    }
    let missing: Vec<usize> = outcomes.iter().enumerate().filter(|(_, o)| o.is_none()).map(|(i, _)| i).collect();
    if !missing.is_empty() && problems.is_empty() {
        let shown: Vec<String> = missing.iter().take(5).map(|i| i.to_string()).collect();
        problems.push(problem(
            "shards",
            format!(
                "{} of {} trials are in no shard (trial {}{}); give every shard's results file",
                missing.len(),
                first.header.trials,
                shown.join(", "),
                if missing.len() > 5 { ", ..." } else { "" }
            ),
        ));
    }
    InputError::check("merge", problems)?;
    let outcomes: Vec<TrialOutcome> = outcomes.into_iter().flatten().cloned().collect();
    Ok(RobustReport::summarise(first.header.clone(), &outcomes))
}

/// Every difference that matters between a robust baseline and a new batch: a share of
/// trials with a contact (any, or of one kind) or of trials with every robot arrived that
/// moved so far that the two 95% intervals do not overlap. Shares that move within their
/// intervals are noise, not findings: the nightly job does not flap. A batch of other
/// trials, noise, policy or seed than the baseline's is a change, reported.
pub fn compare(baseline: &RobustReport, current: &RobustReport) -> Vec<Finding> {
    let mut found = Vec::new();
    let show = |s: &Share| format!("{:.2}% [{:.2}%, {:.2}%]", s.share * 100.0, s.low * 100.0, s.high * 100.0);
    let mut shares = vec![("trials with a contact".to_string(), baseline.contact, current.contact, true)];
    for k in Kind::ALL {
        shares.push((
            format!("trials with a {k} contact"),
            baseline.contact_by_kind[k],
            current.contact_by_kind[k],
            true,
        ));
    }
    shares.push(("trials with every robot arrived".to_string(), baseline.all_arrived, current.all_arrived, false));
    for (what, b, c, higher_is_worse) in shares {
        let (rose, fell) = (b.exceeded_by(&c), c.exceeded_by(&b));
        if rose || fell {
            let kind = if rose == higher_is_worse { FindingKind::Regression } else { FindingKind::Improvement };
            found.push(Finding { kind, message: format!("robust: {what}: {} -> {}", show(&b), show(&c)) });
        }
    }
    let (bh, ch) = (&baseline.header, &current.header);
    // The noise as written (a header read back has no `noise.lorr_delay`; its model is
    // `lorr_delay`).
    let noise = |h: &RobustHeader| (NoiseOptions { lorr_delay: None, ..h.noise.clone() }, h.lorr_delay);
    if (bh.trials, bh.seed, noise(bh), bh.options) != (ch.trials, ch.seed, noise(ch), ch.options) {
        found.push(Finding {
            kind: FindingKind::Change,
            message: "robust: the trials, seed, noise or options differ from the baseline's".into(),
        });
    }
    found.sort_by_key(|f| f.kind);
    found
}

fn problem(entry: &str, message: String) -> Problem {
    Problem::new(entry, message)
}

/// Six decimals, as reports have them.
fn r6(x: f64) -> f64 {
    let y = (x * 1e6).round() / 1e6;
    if y == 0.0 { 0.0 } else { y }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_intervals_match_the_textbook() {
        // 0 of 10: 0 to 0.2775 (Wilson's score interval, z = 1.96).
        let (lo, hi) = wilson(0, 10);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.277_540).abs() < 1e-5, "{hi}");
        // 5 of 10: 0.2366 to 0.7634.
        let (lo, hi) = wilson(5, 10);
        assert!((lo - 0.236_593).abs() < 1e-5 && (hi - 0.763_407).abs() < 1e-5, "{lo} {hi}");
        assert_eq!(wilson(3, 0), (0.0, 1.0));
        let base = Share::new(2, 100);
        assert!(!base.exceeded_by(&Share::new(5, 100)));
        assert!(base.exceeded_by(&Share::new(30, 100)));
    }

    #[test]
    fn a_report_reads_back_and_compares_by_its_intervals() {
        let header = RobustHeader {
            scenario: "s".into(),
            planner: "astar".into(),
            plan_seed: Some(1),
            plan_digest: "d".into(),
            robot_ids: vec!["R1".into()],
            options: SimOptions::default(),
            noise: NoiseOptions::default(),
            lorr_delay: None,
            seed: 1,
            trials: 100,
            max_risk: 0.0,
            ideal: IdealRun::default(),
        };
        let outcome = |index: u64, contact: bool| TrialOutcome {
            index,
            contacts: PerKind([u32::from(contact), 0, 0, 0]),
            robots_in_contact: if contact { vec![0] } else { vec![] },
            pairs: vec![],
            min_clearance: Some(if contact { -0.01 } else { 0.5 }),
            makespan: Some(20 + index % 3),
            steps_below_d_safe: index % 4,
            max_tracking_error: 0.1,
            digest: format!("{index}"),
        };
        let batch = |hits: u64| {
            let o: Vec<TrialOutcome> = (0..100).map(|k| outcome(k, k < hits)).collect();
            RobustReport::summarise(header.clone(), &o)
        };
        let base = batch(5);
        assert_eq!(RobustReport::parse(&base.to_json(), "b.json").unwrap(), base);
        assert_eq!((base.contact.count, base.worst_trial.as_ref().map(|w| w.index)), (5, Some(0)));
        // 8 of 100 lies within 5 of 100's interval; 30 of 100 does not.
        assert!(compare(&base, &batch(8)).is_empty());
        let worse = compare(&base, &batch(30));
        assert_eq!(worse.len(), 2, "{worse:?}");
        assert!(worse.iter().all(|f| f.is_regression()));
        assert_eq!(worse[0].message, "robust: trials with a contact: 5.00% [2.15%, 11.18%] -> 30.00% [21.89%, 39.58%]");
        assert!(compare(&batch(30), &base).iter().all(|f| f.kind == FindingKind::Improvement));
    }

    #[test]
    fn quantiles_by_nearest_rank() {
        let q = Quantiles::of((1..=200).rev().map(f64::from).collect());
        assert_eq!((q.p01, q.p05, q.p50, q.p95, q.max), (Some(2.0), Some(10.0), Some(100.0), Some(190.0), Some(200.0)));
        assert_eq!(q.mean, Some(100.5));
        assert_eq!(Quantiles::of(vec![]).p50, None);
    }
}

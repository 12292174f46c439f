//! The kit's verdict beside physics, for a run of a League of Robot Runners output: what the
//! output file says of its run (its `errors`, `numPlannerErrors`, ticks, robots) and, pair by
//! pair, the robots the kit names in its errors against the robots that touched in physics.

use coati_model::lorr::KitVerdict;
use coati_model::{Kind, Plan, Scenario, Summary};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A pair of robots that the kit, physics, or both found in conflict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LorrPair {
    pub a: String,
    pub b: String,
    /// Whether the kit's errors name the pair.
    pub kit: bool,
    /// The first tick the kit's errors name the pair at, when they give one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kit_tick: Option<i64>,
    /// The step the pair's first contact in physics began (absent: no contact).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physics_step: Option<u64>,
}

/// The kit's verdict and physics' side by side.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LorrFacts {
    pub kit: KitVerdict,
    /// Pairs the kit's errors name.
    pub kit_pairs: usize,
    /// Pairs that touched in physics.
    pub physics_pairs: usize,
    /// Pairs both found.
    pub both: usize,
    /// Every pair either found, ordered by robot.
    pub pairs: Vec<LorrPair>,
}

impl LorrFacts {
    /// The facts of `plan` executed as `summary` says, if the plan was read from a LoRR output.
    pub fn of(scenario: &Scenario, plan: &Plan, summary: &Summary) -> Option<LorrFacts> {
        let kit = KitVerdict::of(plan)?;
        let index: BTreeMap<&str, usize> =
            scenario.robots.iter().enumerate().map(|(i, r)| (r.id.as_str(), i)).collect();
        let mut pairs: BTreeMap<(usize, usize), (Option<Option<i64>>, Option<u64>)> = BTreeMap::new();
        for ((a, b), tick) in kit.pairs() {
            pairs.entry((a, b)).or_default().0 = Some(tick);
        }
        let kit_pairs = pairs.len();
        let mut physics = 0;
        for e in summary.contacts(Kind::Robot) {
            let (Some(&a), Some(&b)) = (index.get(e.a.as_str()), index.get(e.b.as_str())) else { continue };
            let entry = pairs.entry((a.min(b), a.max(b))).or_default();
            if entry.1.is_none() {
                physics += 1;
                entry.1 = Some(e.start_step);
            }
        }
        let both = pairs.values().filter(|(k, p)| k.is_some() && p.is_some()).count();
        let id = |i: usize| scenario.robots.get(i).map_or_else(|| format!("robot {i}"), |r| r.id.clone());
        let pairs = pairs
            .into_iter()
            .map(|((a, b), (kit, physics_step))| LorrPair {
                a: id(a),
                b: id(b),
                kit: kit.is_some(),
                kit_tick: kit.flatten(),
                physics_step,
            })
            .collect();
        Some(LorrFacts { kit, kit_pairs, physics_pairs: physics, both, pairs })
    }
}

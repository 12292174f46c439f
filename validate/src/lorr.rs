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

#[cfg(test)]
mod tests {
    use super::*;
    use coati_model::lorr::{KitError, LorrPaths, PLAN_OPTION};
    use coati_model::trace::ContactEpisode;
    use coati_model::{RobotPlan, Vec2};

    fn episode(a: &str, b: &str, start_step: u64) -> ContactEpisode {
        ContactEpisode {
            kind: Kind::Robot,
            a: a.into(),
            b: b.into(),
            start_step,
            end_step: None,
            point: Vec2::ZERO,
            depth: -0.1,
        }
    }

    #[test]
    fn the_pairs_the_kit_names_stand_beside_the_pairs_that_touched() {
        let map = coati_model::mapf::GridMap { width: 4, height: 1, blocked: vec![false; 4] };
        let grid = coati_model::GridSource { path: "m.map".into(), cell: 1.0, map, rects: 0 };
        let o = coati_model::options::GridRobots::default();
        let pairs = [((0, 0), (0, 0)), ((1, 0), (1, 0)), ((2, 0), (2, 0)), ((3, 0), (3, 0))];
        let sc = Scenario::on_grid("s".into(), String::new(), grid, o.params(), o.d_safe, &pairs);
        let kit = KitVerdict {
            version: None,
            paths: LorrPaths::Actual,
            robots: 4,
            ticks: 10,
            agent_max_counter: 1,
            error_count: 3,
            errors: vec![
                KitError { robots: vec![1, 0], tick: Some(7), message: "collision".into() },
                KitError { robots: vec![0, 1], tick: Some(4), message: "collision".into() },
                KitError { robots: vec![2, 3], tick: None, message: "swap".into() },
            ],
            num_planner_errors: Some(3),
            num_schedule_errors: None,
            num_entry_timeouts: None,
            num_task_finished: None,
            notes: vec![],
        };
        let robots = sc.robots.iter().map(|r| RobotPlan::new(&r.id, vec![r.start, r.goal], None)).collect();
        let mut plan = Plan::new("s", robots);
        plan.options.insert(PLAN_OPTION.into(), serde_json::to_value(&kit).unwrap());
        let summary = Summary {
            steps_simulated: 10,
            substeps: 10,
            finished: true,
            robots: vec![],
            dynamic_ids: vec![],
            episodes: vec![episode("A0", "A1", 6), episode("A1", "A2", 3), episode("A0", "A1", 9)],
            margin_episodes: vec![],
            events: vec![],
            digest: String::new(),
        };
        let f = LorrFacts::of(&sc, &plan, &summary).unwrap();
        assert_eq!((f.kit_pairs, f.physics_pairs, f.both), (2, 2, 1));
        let rows: Vec<(&str, &str, bool, Option<i64>, Option<u64>)> =
            f.pairs.iter().map(|p| (p.a.as_str(), p.b.as_str(), p.kit, p.kit_tick, p.physics_step)).collect();
        assert_eq!(
            rows,
            vec![
                ("A0", "A1", true, Some(4), Some(6)),
                ("A1", "A2", false, None, Some(3)),
                ("A2", "A3", true, None, None)
            ]
        );
        assert_eq!(f.kit.num_planner_errors, Some(3));
        // A plan that is not a LoRR output has no such facts.
        plan.options.clear();
        assert_eq!(LorrFacts::of(&sc, &plan, &summary), None);
    }
}

//! A League of Robot Runners problem on any text: as the problem JSON, and as an agents and
//! a tasks file on the bundled maze (32 x 32). Each reads or gives its problems, never a
//! panic; every location read is a free cell of the map, no two agents share one, and each
//! robot's first-task goal is a free cell no other robot has as its goal.
#![no_main]

use coati_model::lorr::{LorrProblem, problem};
use coati_model::mapf::GridMap;
use libfuzzer_sys::fuzz_target;
use std::collections::BTreeSet;
use std::sync::LazyLock;

static MAP: LazyLock<GridMap> = LazyLock::new(|| {
    match GridMap::parse(include_str!("../../scenarios/lorr/maps/maze-32-32-2.map"), "maze-32-32-2.map") {
        Ok(p) => p.map,
        Err(e) => panic!("the bundled map does not parse: {e}"),
    }
});

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(p) = LorrProblem::parse(&text, "fuzz.json") {
        assert!(p.agent_counter >= 1 && p.agent_size > 0.0);
        if let Some(d) = &p.delay {
            assert!(d.min_delay >= 1 && d.max_delay >= d.min_delay && (0.0..=1.0).contains(&d.p_delay));
        }
    }
    match problem::parse_agents(&text, "fuzz.agents", &MAP) {
        Ok(starts) => {
            assert!(starts.iter().all(|&(x, y)| MAP.is_free(x, y)));
            assert_eq!(starts.iter().collect::<BTreeSet<_>>().len(), starts.len());
        }
        Err(e) => assert!(!e.problems.is_empty()),
    }
    match problem::parse_tasks(&text, "fuzz.tasks", &MAP) {
        Ok(tasks) => {
            assert!(tasks.iter().flatten().all(|&(x, y)| MAP.is_free(x, y)));
            if let Ok(goals) = problem::first_task_goals(&tasks, tasks.len().min(50)) {
                assert_eq!(goals.iter().map(|g| g.0).collect::<BTreeSet<_>>().len(), goals.len());
                assert!(goals.iter().all(|&(_, k)| k < tasks.len()));
            }
        }
        Err(e) => assert!(!e.problems.is_empty()),
    }
});

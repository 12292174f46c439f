//! Tests of [`crate::plan`] itself: what a plan records of how it was made.

use super::*;
use crate::testutil::with_world;

/// COA cut short by its time limit returns its best plan so far, and records the iterations
/// it did: planning again with exactly those iterations and no time limit gives the same
/// plan, so the plan's bytes depend on its options, not on the clock.
#[test]
fn a_time_limited_coa_plan_is_made_again_by_the_iterations_it_records() {
    let sc = with_world(
        50.0,
        50.0,
        "[[robots]]\nid = \"R1\"\nstart = [5.0, 5.0]\ngoal = [45.0, 45.0]\n[[robots]]\nid = \"R2\"\nstart = [5.0, 45.0]\ngoal = [45.0, 5.0]\n",
    );
    // A million iterations never finish in a twentieth of a second.
    let options = PlanOptions { iterations: 1_000_000, population: 6, time_limit: 0.05, ..PlanOptions::default() };
    let req = PlanRequest { planner: PlannerKind::Coa, seed: 4, options };
    let control = Control::NONE.with_deadline(Some(req.options.deadline()));
    let cut = plan(&sc, &req, &control).unwrap();
    let done = cut.options["iterations"].as_u64().unwrap() as usize;
    assert!(done < 1_000_000, "{done}");
    assert_eq!(
        cut.options["cut_short"],
        json!({"by": "time_limit", "time_limit": 0.05, "iterations_asked": 1_000_000})
    );
    assert_eq!(cut.convergence.as_ref().map(Vec::len), Some(done));

    let again = PlanRequest {
        options: PlanOptions { iterations: done, time_limit: 3600.0, ..req.options.clone() },
        ..req.clone()
    };
    let full = plan(&sc, &again, &Control::NONE).unwrap();
    assert!(!full.options.contains_key("cut_short"));
    let mut expected = full.clone();
    expected.options.insert("cut_short".into(), cut.options["cut_short"].clone());
    assert_eq!(cut, expected, "the same plan but for the record of the cut");
}

/// LaCAM whose refinement is cut short by the time limit returns its plan so far and records
/// the groups it did in `refine`: planning again with those groups and no time limit gives
/// the same plan.
#[test]
fn a_time_limited_lacam_plan_is_made_again_by_the_groups_it_records() {
    let text = include_str!("../../scenarios/mapf/random-32-32-10.map");
    let map = mapf::GridMap::parse(text, "random-32-32-10.map").unwrap_or_else(|e| panic!("{e}")).map;
    let (starts, goals) = pibt::random_instance(&map, 150, 2).unwrap();
    let pairs: Vec<_> = starts.into_iter().zip(goals).collect();
    let grid = coati_model::GridSource { path: "random-32-32-10.map".into(), cell: 1.0, map, rects: 0 };
    let params = coati_model::RobotParams { radius: 0.3, max_speed: 1.5, max_accel: 2.0 };
    let sc = Scenario::on_grid("r150".into(), String::new(), grid, params, 0.1, &pairs);
    // A hundred million groups never finish in half a second; the search takes milliseconds.
    let options = PlanOptions { lacam_refine: Some(100_000_000), time_limit: 0.5, ..PlanOptions::default() };
    let req = PlanRequest { planner: PlannerKind::Lacam, seed: 2, options };
    let control = Control::NONE.with_deadline(Some(req.options.deadline()));
    let cut = plan(&sc, &req, &control).unwrap_or_else(|e| panic!("{e}"));
    assert!(!cut.options.contains_key("cut_short"), "the search itself ended: {:?}", cut.options);
    let refine = &cut.options["refine"];
    assert_eq!(refine["cut_short"], json!({"by": "time_limit", "time_limit": 0.5}));
    let done = refine["iterations"].as_u64().unwrap() as usize;
    assert!(done > 0 && done < 100_000_000, "{done}");
    let searched = cut.options["searched_cost"].as_u64().unwrap();
    assert!(refine["sum_of_costs"].as_u64().unwrap() < searched, "{refine}");

    let again = PlanRequest {
        options: PlanOptions { lacam_refine: Some(done), time_limit: 3600.0, ..req.options.clone() },
        ..req.clone()
    };
    let full = plan(&sc, &again, &Control::NONE).unwrap_or_else(|e| panic!("{e}"));
    assert!(full.options["refine"].get("cut_short").is_none());
    let mut expected = full.clone();
    expected.options.insert("refine".into(), refine.clone());
    expected.options.insert("lacam_refine".into(), json!(100_000_000));
    assert_eq!(cut, expected, "the same plan but for the record of the cut");
}

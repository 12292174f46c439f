//! The grid planners' physical rule against the simulator: for every pair of simultaneous
//! moves of two agents within two cells of each other, two disks of radius 0.45 driven in
//! rapier through a plan that stops on every cell come as close as the rule's geometry says,
//! and the rule forbids exactly the pairs whose margin physics breaks.

use coati_model::mapf::check::{Motion as CellMotion, classify, closest_approach};
use coati_model::trace::Kind;
use coati_model::{Control, Motion, Plan, RobotPlan, Scenario, SimOptions, Vec2};
use coati_planner::PHYSICAL_TRACKING;
use coati_planner::mapf_grid::physical::{MOVES, PhysicalRule, REACH};

const RADIUS: f64 = 0.45;
const D_SAFE: f64 = 0.05;

fn centre(c: (i64, i64)) -> [f64; 2] {
    [c.0 as f64 + 0.5, c.1 as f64 + 0.5]
}

/// The smallest centre distance of two robots driven through one cell move each (a wait
/// when the move is (0, 0)) after a step of rest, stopping at the end, and the largest
/// tracking error of either.
fn driven(a: ((i64, i64), (i64, i64)), b: ((i64, i64), (i64, i64)), step: f64) -> (f64, f64) {
    let robot = |id: &str, m: ((i64, i64), (i64, i64))| {
        let (s, g) = (centre(m.0), centre(m.1));
        format!("[[robots]]\nid = \"{id}\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n", s[0], s[1], g[0], g[1])
    };
    let text = format!(
        "name = \"pair\"\n[world]\nmin = [0.0, 0.0]\nmax = [12.0, 12.0]\n[robot]\nradius = {RADIUS:?}\nmax_speed = 1.5\nmax_accel = 2.0\n[safety]\nd_safe = {D_SAFE:?}\n{}{}",
        robot("A", a),
        robot("B", b)
    );
    let sc: Scenario = Scenario::parse(&text, "pair.toml").expect("a valid scenario").scenario;
    let path = |id: &str, m: ((i64, i64), (i64, i64))| {
        let (s, g) = (Vec2::from(centre(m.0)), Vec2::from(centre(m.1)));
        RobotPlan::new(id, vec![s, s, g, g], Some(vec![0.0, 1.0, 1.0 + step, 3.0 + step]))
            .with_motion(Motion::StopAtWaypoints)
    };
    let plan = Plan::new("pair", vec![path("A", a), path("B", b)]);
    let summary =
        coati_sim::simulate(&sc, &plan, &SimOptions::default(), &mut [], &Control::NONE).expect("the pair runs");
    let clearance = summary.robots[0].min_clearance[Kind::Robot];
    let tracking = summary.robots.iter().map(|r| r.max_tracking_error).fold(0.0, f64::max);
    (clearance + 2.0 * RADIUS, tracking)
}

/// At the shortest solver step `--physical` allows these robots (5/3 steps: a peak speed of
/// 80% of max_speed), at 2 and at 3 steps.
#[test]
fn the_physical_rule_forbids_exactly_the_moves_whose_margin_physics_breaks() {
    let spacing = 2.0 * RADIUS + D_SAFE + 2.0 * PHYSICAL_TRACKING;
    let rule = PhysicalRule::new(spacing).expect("the spacing is within a cell");
    for step in [5.0 / 3.0, 2.0, 3.0] {
        check_pairs(&rule, step);
    }
}

fn check_pairs(rule: &PhysicalRule, step: f64) {
    let base = (5i64, 5i64);
    let (mut pairs, mut forbidden, mut worst_gap, mut worst_tracking) = (0, 0, 0.0f64, 0.0f64);
    for ox in -REACH..=REACH {
        for oy in -REACH..=REACH {
            for ma in MOVES {
                for mb in MOVES {
                    let b0 = (base.0 + ox, base.1 + oy);
                    let a = (base, (base.0 + ma.0, base.1 + ma.1));
                    let b = (b0, (b0.0 + mb.0, b0.1 + mb.1));
                    let cells =
                        |m: ((i64, i64), (i64, i64))| ((m.0.0 as u32, m.0.1 as u32), (m.1.0 as u32, m.1.1 as u32));
                    let (ca, cb) = (cells(a), cells(b));
                    if matches!(classify(ca, cb), CellMotion::Vertex | CellMotion::Swap) {
                        continue; // MAPF's own conflicts
                    }
                    let planned = closest_approach(ca, cb);
                    let (measured, tracking) = driven(a, b, step);
                    pairs += 1;
                    let forbids = rule.forbids(ca, cb);
                    forbidden += usize::from(forbids);
                    if !forbids {
                        // (The forbidden pairs touch, and contacts push them off course.)
                        worst_gap = worst_gap.max(planned - measured);
                        worst_tracking = worst_tracking.max(tracking);
                    }
                    // The rule and physics agree on every pair: forbidden exactly where the
                    // driven disks break the margin d_safe.
                    assert_eq!(
                        forbids,
                        measured < 2.0 * RADIUS + D_SAFE,
                        "{a:?} {b:?} at step {step}: planned {planned:.4}, driven {measured:.4}"
                    );
                }
            }
        }
    }
    eprintln!(
        "step {step}: {pairs} pairs, {forbidden} forbidden, driven closer than the geometry by at most {worst_gap:.5}, tracking error at most {worst_tracking:.5}"
    );
    assert_eq!((pairs, forbidden), (PAIRS, 16));
    // Each robot may be PHYSICAL_TRACKING off the geometry, and the pair twice that. Both
    // lag their references alike while they move, which cancels between them; what remains
    // is mostly the overshoot where a robot stops.
    assert!(worst_gap <= 2.0 * PHYSICAL_TRACKING, "step {step}: driven closer than the geometry by {worst_gap}");
    assert!(worst_tracking < 0.2, "step {step}: tracking error {worst_tracking}");
}

/// Pairs of moves within two cells that are not vertex or swap conflicts.
const PAIRS: usize = 576;

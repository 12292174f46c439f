//! Grid scale: reading a LaCAM file of 1000 agents for 1000 steps, PIBT and LaCAM (its
//! default budget) for 1000 robots on the warehouse map, executing a 1000-robot PIBT plan on the map against bare rapier stepping
//! of the same bodies and grid colliders, and four ways to make the grid's colliders (merged
//! rectangles, one compound shape, parry's voxels, a cuboid per blocked cell) for stepping
//! and for nearest-obstacle queries.
//!
//! `cargo bench --bench grid`. Each benchmark checks its answer on every iteration.

use coati_model::mapf::{GridMap, SolverFormat, plans, solvers};
use coati_model::{Control, GridSource, Plan, RobotParams, Scenario, SimOptions, Trajectory};
use coati_planner::pibt;
use coati_sim::simulate;
use criterion::{BatchSize, Criterion, SamplingMode, criterion_group, criterion_main};
use rapier2d::prelude::*;

mod bare;
use bare::v;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::Duration;

const WAREHOUSE: &str = include_str!("../scenarios/mapf/warehouse-20-40-10-2-2.map");
const PARAMS: RobotParams = RobotParams { radius: 0.3, max_speed: 1.5, max_accel: 2.0 };
const ROBOTS: usize = 1000;
/// Simulation steps of the execution benchmarks (10 physics steps each).
const STEPS: u64 = 100;

fn warehouse() -> GridMap {
    GridMap::parse(WAREHOUSE, "warehouse-20-40-10-2-2.map").expect("the bundled map reads").map
}

/// 1000 robots on random cells of the warehouse, as `coati gen --map` places them.
fn scenario(map: &GridMap) -> Scenario {
    let (starts, goals) = pibt::random_instance(map, ROBOTS, 1).expect("the warehouse has room");
    let pairs: Vec<_> = starts.into_iter().zip(goals).collect();
    let grid = GridSource { path: "warehouse.map".into(), cell: 1.0, map: map.clone(), rects: 0 };
    Scenario::on_grid("warehouse-a1000".into(), String::new(), grid, PARAMS, 0.1, &pairs)
}

fn pibt_plan(sc: &Scenario) -> Plan {
    let req = coati_planner::PlanRequest::new(coati_model::PlannerKind::Pibt, 1);
    coati_planner::plan(sc, &req, &Control::NONE).expect("PIBT plans the warehouse")
}

/// Deterministic numbers (xorshift64*).
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 33) % n as u64) as usize
    }
}

/// `agents` random walks of `steps` moves over free cells: a LaCAM file's worth of cells.
fn random_walks(map: &GridMap, agents: usize, steps: usize) -> Vec<Vec<(u32, u32)>> {
    let free: Vec<(u32, u32)> = (0..map.cells()).map(|i| map.cell(i)).filter(|&(x, y)| map.is_free(x, y)).collect();
    let mut rng = Rng(7);
    (0..agents)
        .map(|_| {
            let mut at = free[rng.below(free.len())];
            let mut path = vec![at];
            for _ in 0..steps {
                let next: Vec<_> = map.neighbours(at).collect();
                let k = rng.below(next.len() + 1);
                if k < next.len() {
                    at = next[k];
                }
                path.push(at);
            }
            path
        })
        .collect()
}

fn reading(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(5));
    let map = warehouse();
    let walks = random_walks(&map, ROBOTS, 1000);
    let meta = BTreeMap::from([("solver".to_string(), "random-walks".to_string())]);
    let text = solvers::to_lacam(&walks, &meta).expect("the walks write");
    // The scenario the file is a plan of: each robot from its walk's first cell to its last.
    let pairs: Vec<_> = walks.iter().map(|w| (w[0], w[w.len() - 1])).collect();
    let grid = GridSource { path: "warehouse.map".into(), cell: 1.0, map: map.clone(), rects: 0 };
    let sc = Scenario::on_grid("walks".into(), String::new(), grid, PARAMS, 0.1, &pairs);
    g.bench_function("lacam_read_1000_agents_1000_steps", |b| {
        b.iter(|| {
            let parsed = solvers::parse(black_box(&text), "walks.txt", SolverFormat::Lacam).expect("reads");
            assert_eq!(parsed.paths.len(), ROBOTS);
            parsed
        })
    });
    g.bench_function("lacam_to_timed_plan_1000_agents_1000_steps", |b| {
        b.iter(|| {
            let parsed = solvers::parse(black_box(&text), "walks.txt", SolverFormat::Lacam).expect("reads");
            let plan = plans::from_solver(&sc, &parsed, 1.0, "walks.txt").expect("fits the scenario");
            assert_eq!(plan.robots.len(), ROBOTS);
            plan
        })
    });
    let sc = scenario(&map);
    let expected = pibt_plan(&sc);
    g.bench_function("pibt_1000_robots_warehouse", |b| {
        b.iter(|| {
            let plan = pibt_plan(black_box(&sc));
            assert_eq!(plan.robots, expected.robots);
            plan
        })
    });
    let req = coati_planner::PlanRequest::new(coati_model::PlannerKind::Lacam, 1);
    let expected = coati_planner::plan(&sc, &req, &Control::NONE).expect("LaCAM plans the warehouse");
    g.bench_function("lacam_1000_robots_warehouse", |b| {
        b.iter(|| {
            let plan = coati_planner::plan(black_box(&sc), &req, &Control::NONE).expect("LaCAM plans the warehouse");
            assert_eq!(plan.robots, expected.robots);
            plan
        })
    });
    g.finish();
}

/// How the grid's blocked cells become colliders.
#[derive(Clone, Copy, Debug)]
enum Layout {
    /// A cuboid collider per merged rectangle (what the simulator does).
    Merged,
    /// One collider: a compound shape of the merged rectangles.
    Compound,
    /// One collider: parry's voxels, a voxel per blocked cell.
    Voxels,
    /// A cuboid collider per blocked cell.
    Cells,
}

/// The robots of `sc` as plain rapier disks driven along their trajectories, the grid's
/// obstacles laid out as `layout` says, and a BVH over the obstacles for nearest queries.
struct Bare {
    robots: bare::Robots,
    statics: Bvh,
}

impl Bare {
    fn new(sc: &Scenario, layout: Layout) -> Bare {
        let mut robots = bare::Robots::new(sc);
        let world = &mut robots.world;
        let grid = sc.grid.as_ref().expect("a grid scenario");
        let rects: Vec<(Vector, Vector)> = sc
            .static_obstacles
            .iter()
            .filter_map(|o| match o.shape {
                coati_model::Shape::Rect { min, max } => Some((v((min + max) * 0.5), v((max - min) * 0.5))),
                coati_model::Shape::Circle { .. } => None,
            })
            .collect();
        let blocked: Vec<(u32, u32)> =
            (0..grid.map.cells()).map(|i| grid.map.cell(i)).filter(|&(x, y)| !grid.map.is_free(x, y)).collect();
        let colliders: Vec<ColliderBuilder> = match layout {
            Layout::Merged => rects.iter().map(|&(c, h)| ColliderBuilder::cuboid(h.x, h.y).translation(c)).collect(),
            Layout::Compound => vec![ColliderBuilder::compound(
                rects.iter().map(|&(c, h)| (Pose::translation(c.x, c.y), SharedShape::cuboid(h.x, h.y))).collect(),
            )],
            Layout::Voxels => {
                let keys: Vec<IVector> = blocked.iter().map(|&(x, y)| IVector::new(x as i32, y as i32)).collect();
                vec![ColliderBuilder::voxels(Vector::new(1.0, 1.0), &keys)]
            }
            Layout::Cells => blocked
                .iter()
                .map(|&(x, y)| {
                    ColliderBuilder::cuboid(0.5, 0.5).translation(Vector::new(x as f32 + 0.5, y as f32 + 0.5))
                })
                .collect(),
        };
        let handles: Vec<ColliderHandle> = colliders.into_iter().map(|c| world.insert_collider(c, None)).collect();
        let leaves: Vec<(usize, _)> =
            handles.iter().map(|&h| (h.into_raw_parts().0 as usize, world.colliders[h].compute_aabb())).collect();
        let mut statics = Bvh::new();
        for (id, aabb) in leaves {
            statics.insert(aabb, id as u32);
        }
        Bare { robots, statics }
    }

    fn run(&mut self, trajectories: &[Trajectory], substeps: u64) -> f64 {
        self.robots.run(trajectories, substeps)
    }

    /// The distance from every robot's centre to the nearest obstacle surface, summed.
    fn nearest(&self) -> f64 {
        let world = &self.robots.world;
        let broad = world.query_pipeline_with_filter(QueryFilter::default());
        let query = QueryPipeline { bvh: &self.statics, ..broad };
        self.robots
            .bodies
            .iter()
            .map(|&h| {
                let c = world.bodies[h].translation();
                query.project_point(c, Real::MAX, false).map_or(0.0, |(_, p)| (p.point - c).length() as f64)
            })
            .sum()
    }
}

fn execution(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(8));
    g.sampling_mode(SamplingMode::Flat);
    let sc = scenario(&warehouse());
    let plan = pibt_plan(&sc);
    let opts = SimOptions { max_steps: Some(STEPS), ..SimOptions::default() };
    let expected = simulate(&sc, &plan, &opts, &mut [], &Control::NONE).expect("the plan fits");
    assert_eq!(expected.steps_simulated, STEPS, "PIBT's plan lasts longer than {STEPS} steps");
    g.bench_function("sim_1000_robots_warehouse_100_steps", |b| {
        b.iter(|| {
            let s = simulate(black_box(&sc), &plan, &opts, &mut [], &Control::NONE).expect("fits");
            assert_eq!(s.digest, expected.digest);
            s.steps_simulated
        })
    });
    let ordered = plan.ordered(&sc);
    let trajectories: Vec<Trajectory> =
        sc.robots.iter().zip(&ordered).map(|(r, rp)| Trajectory::for_plan(rp, &r.params)).collect();
    let substeps = STEPS * 10;
    for layout in [Layout::Merged, Layout::Compound, Layout::Voxels, Layout::Cells] {
        let expected = Bare::new(&sc, layout).run(&trajectories, substeps);
        g.bench_function(format!("bare_rapier_1000_robots_warehouse_1000_substeps/{layout:?}"), |b| {
            b.iter_batched(
                || Bare::new(&sc, layout),
                |mut bare| {
                    let x = bare.run(&trajectories, substeps);
                    assert_eq!(x.to_bits(), expected.to_bits());
                    x
                },
                BatchSize::LargeInput,
            )
        });
    }
    // Nearest-obstacle queries of 1000 robots at their positions after 50 steps.
    for layout in [Layout::Merged, Layout::Compound, Layout::Voxels, Layout::Cells] {
        let mut bare = Bare::new(&sc, layout);
        bare.run(&trajectories, 500);
        let expected = bare.nearest();
        g.bench_function(format!("nearest_obstacle_1000_robots/{layout:?}"), |b| {
            b.iter(|| {
                let d = black_box(&bare).nearest();
                assert_eq!(d.to_bits(), expected.to_bits());
                d
            })
        });
    }
    g.finish();
}

criterion_group!(benches, reading, execution);
criterion_main!(benches);

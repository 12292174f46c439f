//! Scale: LoRR's largest example problem, 10,000 robots on the iron-harvest map (1912 rows
//! x 1800 columns), and its first 1,000 robots on the same map.
//!
//! - `import`: what `coati import movingai` does with the map and a `.scen` of N agents (the
//!   map read, the agents checked against it, the scenario built, written and read back).
//!   The agents are LoRR's: agent k starts where the problem's agents file puts it, its goal
//!   is the first errand of the k-th task whose first errand no earlier agent has.
//! - `lacam_read`: reading a LaCAM file of N agents for 200 solver steps into a timed plan
//!   of the scenario (what `coati sim --plan` does with it); 10,000 agents is a 22 MB file.
//! - `sim` and `bare`: executing a conflict-free plan of N robots (the lattice plan below)
//!   for 40 steps of 10 physics steps, and bare rapier stepping of the same bodies and
//!   colliders for the same 400 physics steps, velocities set directly, on the threads
//!   RAYON_NUM_THREADS gives (one per core without it): run it with 1 and with 2.
//!   `sim_setup` is the run of 1 step (building the world, step 0, step 1): the cost of a
//!   step is (`sim` - `sim_setup`) / 39.
//!
//! The lattice plan: robots on free cells (x, y) with x and y multiples of 3 whose two right
//! neighbours are free, N of them spread evenly over the map; every robot moves one cell
//! right, one right, one left, one left, and so on, all at the same solver steps, so no two
//! ever come nearer than 3 cells.
//!
//! The map is LoRR's, not bundled: set `COATI_LORR_DIR` to the directory of the Start-Kit's
//! example problems (the one holding `iron_harvest.domain/`); without it the benchmark says
//! so and measures nothing. With `COATI_SCALE_FILES` set to a directory, the `.scen` files of
//! both instances and the LaCAM files are also written there, for the command-line figures.
//!
//! `cargo bench --bench scale`. Each benchmark checks its answer on every iteration.

use coati_model::mapf::{Cell, GridMap, SolverFormat, check_agents, parse_scen, solvers};
use coati_model::{Control, GridSource, Plan, PlanFormat, RobotParams, Scenario, SimOptions, Trajectory, read_plan};
use coati_sim::simulate;
use criterion::{BatchSize, Criterion, SamplingMode, criterion_group, criterion_main};
use rapier2d::prelude::*;

mod bare;
use std::collections::{BTreeMap, BTreeSet};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// `coati import movingai`'s defaults.
const PARAMS: RobotParams = RobotParams { radius: 0.3, max_speed: 1.5, max_accel: 2.0 };
const D_SAFE: f64 = 0.1;
const MAP: &str = "scene_mp_2p_01.map";
const SIZES: [usize; 2] = [1000, 10_000];
/// Solver steps of the lattice plan, and simulation steps per solver step.
const SOLVER_STEPS: usize = 200;
const STEP_TIME: f64 = 2.0;
/// Simulation steps of the execution benchmarks (10 physics steps each).
const STEPS: u64 = 40;

struct Domain {
    map_text: String,
    map: GridMap,
    starts: Vec<usize>,
    errands: Vec<usize>,
}

fn domain() -> Option<Domain> {
    let Some(dir) = std::env::var_os("COATI_LORR_DIR") else {
        eprintln!(
            "scale: skipped; set COATI_LORR_DIR to the directory of LoRR's example problems (the one holding iron_harvest.domain/)"
        );
        return None;
    };
    let dir = PathBuf::from(dir).join("iron_harvest.domain");
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let map_text = read(&dir.join("maps").join(MAP));
    let map = GridMap::parse(&map_text, MAP).expect("the iron-harvest map reads").map;
    // Agents and tasks files: `#` comments, a count, then a location (`row * width + col`) per
    // line; a task's errands are separated by commas.
    let numbers = |text: String| -> Vec<usize> {
        text.lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').next().unwrap_or("").trim().parse().expect("a location"))
            .collect()
    };
    let starts = numbers(read(&dir.join("agents/iron-example_10000.agents")));
    let errands = numbers(read(&dir.join("tasks/iron-example_10000.tasks")));
    Some(Domain { map_text, map, starts, errands })
}

impl Domain {
    fn cell(&self, location: usize) -> Cell {
        let w = self.map.width as usize;
        ((location % w) as u32, (location / w) as u32)
    }

    /// LoRR's first `n` agents: each start, and the first errand of the next task whose first
    /// errand no earlier agent has.
    fn lorr_pairs(&self, n: usize) -> Vec<(Cell, Cell)> {
        let mut used = BTreeSet::new();
        let mut goals = self.errands.iter().filter(|&&g| used.insert(g));
        self.starts[..n].iter().map(|&s| (self.cell(s), self.cell(*goals.next().expect("enough tasks")))).collect()
    }

    /// The lattice plan's cell paths for `n` robots.
    fn lattice(&self, n: usize) -> Vec<Vec<Cell>> {
        let m = &self.map;
        let sites: Vec<Cell> = (0..m.height)
            .step_by(3)
            .flat_map(|y| (0..m.width.saturating_sub(2)).step_by(3).map(move |x| (x, y)))
            .filter(|&(x, y)| (0..3).all(|d| m.is_free(x + d, y)))
            .collect();
        assert!(sites.len() >= n, "{} lattice sites", sites.len());
        (0..n)
            .map(|k| {
                let (x, y) = sites[k * sites.len() / n];
                (0..=SOLVER_STEPS).map(|t| (x + [0, 1, 2, 1][t % 4], y)).collect()
            })
            .collect()
    }
}

/// A `.scen` of `pairs` on the map.
fn scen(map: &GridMap, pairs: &[(Cell, Cell)]) -> String {
    let mut s = String::from("version 1\n");
    for (a, b) in pairs {
        s.push_str(&format!("0\t{MAP}\t{}\t{}\t{}\t{}\t{}\t{}\t0\n", map.width, map.height, a.0, a.1, b.0, b.1));
    }
    s
}

/// What `coati import movingai MAP SCEN` does: the map and the agents read and checked, the
/// scenario built, written and read back as any command reads it.
fn import(map_text: &str, scen_text: &str) -> Scenario {
    let map = GridMap::parse(map_text, MAP).expect("the map reads").map;
    let agents = parse_scen(scen_text, "agents.scen").expect("the scen reads");
    check_agents(&agents, &map, "agents.scen").expect("the agents fit the map");
    let pairs: Vec<(Cell, Cell)> = agents.iter().map(|a| (a.start, a.goal)).collect();
    let grid = GridSource { path: MAP.into(), cell: 1.0, map, rects: 0 };
    let scenario = Scenario::on_grid("iron".into(), String::new(), grid, PARAMS, D_SAFE, &pairs);
    let text = scenario.to_toml();
    let maps = |_: &str| -> Result<(String, String), String> { Ok((MAP.to_string(), map_text.to_string())) };
    Scenario::parse_with(&text, "iron.toml", &maps).unwrap_or_else(|e| panic!("{e}")).scenario
}

fn write_file(name: &str, text: &str) {
    if let Some(dir) = std::env::var_os("COATI_SCALE_FILES") {
        let path = PathBuf::from(dir).join(name);
        std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

fn reading(c: &mut Criterion) {
    let Some(d) = domain() else { return };
    let mut g = c.benchmark_group("scale");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(5));
    for n in SIZES {
        let text = scen(&d.map, &d.lorr_pairs(n));
        write_file(&format!("iron-harvest-a{n}.scen"), &text);
        g.bench_function(format!("import/{n}"), |b| {
            b.iter(|| {
                let sc = import(black_box(&d.map_text), &text);
                assert_eq!(sc.robots.len(), n);
                sc
            })
        });
    }
    for n in SIZES {
        let paths = d.lattice(n);
        let pairs: Vec<(Cell, Cell)> = paths.iter().map(|p| (p[0], p[p.len() - 1])).collect();
        let scen_text = scen(&d.map, &pairs);
        write_file(&format!("iron-harvest-lattice-a{n}.scen"), &scen_text);
        let sc = import(&d.map_text, &scen_text);
        let meta = BTreeMap::from([("solver".to_string(), "lattice".to_string())]);
        let text = solvers::to_lacam(&paths, &meta).expect("the paths write");
        write_file(&format!("iron-harvest-lattice-a{n}.lacam.txt"), &text);
        eprintln!("scale: the LaCAM file of {n} agents x {SOLVER_STEPS} steps is {} bytes", text.len());
        g.bench_function(format!("lacam_read/{n}"), |b| {
            b.iter(|| {
                let plan = read_plan(black_box(&text), "lattice.txt", &sc, None, STEP_TIME).expect("fits");
                assert_eq!(plan.robots.len(), n);
                plan
            })
        });
    }
    // The format is detected from the content: the same as naming it.
    assert_eq!(PlanFormat::detect("agents=1\nsolution=\n0:(0,0),\n"), Some(PlanFormat::Lacam));
    assert_eq!(solvers::detect("agents=1\n"), Some(SolverFormat::Lacam));
    g.finish();
}

/// The bare world: the robots, and the map's obstacles as the rectangles coati merges them
/// into.
struct Bare(bare::Robots);

impl Bare {
    fn new(sc: &Scenario) -> Bare {
        let mut robots = bare::Robots::new(sc);
        for o in &sc.static_obstacles {
            if let coati_model::Shape::Rect { min, max } = o.shape {
                let (c, h) = (bare::v((min + max) * 0.5), bare::v((max - min) * 0.5));
                robots.world.insert_collider(ColliderBuilder::cuboid(h.x, h.y).translation(c), None);
            }
        }
        Bare(robots)
    }

    fn run(&mut self, trajectories: &[Trajectory], substeps: u64) -> f64 {
        self.0.run(trajectories, substeps)
    }
}

fn execution(c: &mut Criterion) {
    let Some(d) = domain() else { return };
    let mut g = c.benchmark_group("scale");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(10));
    g.sampling_mode(SamplingMode::Flat);
    for n in SIZES {
        let paths = d.lattice(n);
        let pairs: Vec<(Cell, Cell)> = paths.iter().map(|p| (p[0], p[p.len() - 1])).collect();
        let sc = import(&d.map_text, &scen(&d.map, &pairs));
        let grid = sc.grid.as_ref().expect("a grid scenario");
        let plan: Plan = coati_model::mapf::plans::timed_plan(&sc, grid, &paths, STEP_TIME);
        // On the calling thread, as `coati sim` runs: the parallel parts go to the global
        // pool, whose size RAYON_NUM_THREADS sets (a run on a pool's worker would step
        // on one thread, as the runs of a batch do).
        let threads = rayon::current_num_threads();
        for (steps, name) in [(1, "sim_setup"), (STEPS, "sim")] {
            let opts = SimOptions { max_steps: Some(steps), ..SimOptions::default() };
            let expected = simulate(&sc, &plan, &opts, &mut [], &Control::NONE).expect("the plan fits");
            assert_eq!(expected.steps_simulated, steps);
            g.bench_function(format!("{name}/{n}/threads_{threads}"), |b| {
                b.iter(|| {
                    let s = simulate(black_box(&sc), &plan, &opts, &mut [], &Control::NONE).expect("fits");
                    assert_eq!(s.digest, expected.digest);
                    s.steps_simulated
                })
            });
        }
        let ordered = plan.ordered(&sc);
        let trajectories: Vec<Trajectory> =
            sc.robots.iter().zip(&ordered).map(|(r, rp)| Trajectory::for_plan(rp, &r.params)).collect();
        let substeps = STEPS * 10;
        let expected = Bare::new(&sc).run(&trajectories, substeps);
        g.bench_function(format!("bare/{n}/threads_{threads}"), |b| {
            b.iter_batched(
                || Bare::new(&sc),
                |mut bare| {
                    let x = bare.run(&trajectories, substeps);
                    assert_eq!(x.to_bits(), expected.to_bits());
                    x
                },
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, reading, execution);
criterion_main!(benches);

//! One run, step by step: the controller drives every robot through the physics steps of a
//! step, contacts become episodes after each physics step, and at the end of each step the
//! clearances within each of its physics steps are measured (`measure.rs`), arrivals and
//! margins noted and the [`StepRecord`] built. A trial's noise enters here: its starts and
//! obstacle schedules when the world is built, its delays (through the reference clocks,
//! `clock.rs`) and actuation errors at the start of every step.

use crate::clock::Clocks;
use crate::contacts::{Contacts, Margins};
use crate::controller::{Controller, Target};
use crate::digest::TraceDigest;
use crate::drive;
use crate::error::SimError;
use crate::execution::{Execution, default_max_steps};
use crate::kit_delay::KitDelays;
use crate::measure::{self, StepMotion};
use crate::noise::TrialNoise;
use crate::world::{self, Body, Collisions, World};
use coati_model::trace::{
    Clearance, Event, Kind, Observer, ObserverError, PerKind, RobotState, RobotSummary, StepRecord, Summary,
};
use coati_model::{Control, Drive, NoiseOptions, Scenario, SimOptions, Trial, Vec2};
use rayon::prelude::*;

struct RobotRun {
    mass: f64,
    arrival_step: Option<u64>,
    travelled: f64,
    min_clearance: Clearance,
    /// Steps during which a clearance to a robot, static or dynamic obstacle was below
    /// `d_safe` (MRPB's time in the danger zone).
    steps_below_d_safe: u64,
    /// The largest distance from the reference at the end of a step.
    max_tracking_error: f64,
    /// A differential robot's largest heading error (`drive.rs`); `None` for omni.
    max_heading_error: Option<f64>,
}

pub(crate) struct Run<'a> {
    exec: &'a Execution<'a>,
    scenario: &'a Scenario,
    opts: SimOptions,
    noise: TrialNoise,
    /// `delay_from`'s delays, drawn tick by tick.
    kit: Option<KitDelays>,
    clocks: Clocks,
    /// The references of the current physics step, and the stops and actuation errors
    /// drawn for the current step.
    references: Vec<(Vec2, Vec2)>,
    stops: Vec<Option<u32>>,
    errors: Vec<Vec2>,
    /// When the last dynamic obstacle has stopped.
    dynamic_end: f64,
    controller: Controller,
    pub(crate) world: World,
    collisions: Collisions,
    /// Robot positions before the current physics step, for the distance travelled.
    before: Vec<Vec2>,
    /// Each robot's impulse of the current physics step (map units, mass times velocity).
    impulses: Vec<Vec2>,
    robots: Vec<RobotRun>,
    pub(crate) max_steps: u64,
    pub(crate) contacts: Contacts,
    margins: Margins,
    /// Where everything was at each physics step of the current step.
    pub(crate) motion: StepMotion,
    minima: measure::Minima,
    events: Vec<Event>,
    digest: TraceDigest,
}

impl<'a> Run<'a> {
    pub(crate) fn new(exec: &'a Execution<'a>, noise: &NoiseOptions, trial: Trial) -> Run<'a> {
        let (scenario, opts) = (exec.scenario, &exec.opts);
        let dt = 1.0 / opts.substeps as f64;
        let lorr_delay = noise.lorr_delay;
        let noise = TrialNoise::draw(scenario, noise, trial);
        let world =
            World::new(scenario, dt, opts.density, &noise.starts, noise.dynamics.iter().map(|m| m.position_at(0.0)));
        let robots: Vec<RobotRun> = world
            .robots
            .iter()
            .zip(&scenario.robots)
            .map(|(body, robot)| RobotRun {
                mass: world.physics.bodies[body.body].mass() as f64,
                arrival_step: None,
                travelled: 0.0,
                min_clearance: Clearance::NONE,
                steps_below_d_safe: 0,
                max_tracking_error: 0.0,
                max_heading_error: robot.drive.differential().map(|_| 0.0),
            })
            .collect();
        let dynamic_end = noise.dynamics.iter().map(|m| m.arrival_time()).fold(0.0, f64::max);
        let max_steps = opts.max_steps.unwrap_or_else(|| default_max_steps(&exec.trajectories, dynamic_end));
        let n = scenario.robots.len();
        let kit = lorr_delay
            .filter(|d| d.p_delay > 0.0)
            .map(|d| KitDelays::new(d, n, exec.tick, crate::noise::stream(trial, 4)));
        let warped = noise.delay().is_some() || exec.adg.is_some() || kit.is_some();
        Run {
            exec,
            scenario,
            opts: *opts,
            noise,
            kit,
            clocks: Clocks::new(n, warped),
            references: vec![(Vec2::ZERO, Vec2::ZERO); n],
            stops: vec![None; n],
            errors: vec![Vec2::ZERO; n],
            dynamic_end,
            controller: Controller { gain: opts.gain },
            world,
            collisions: Collisions::default(),
            before: Vec::new(),
            impulses: Vec::new(),
            robots,
            max_steps,
            contacts: Contacts::new(n, opts.substeps),
            margins: Margins::new(n),
            motion: StepMotion::new(n, scenario.dynamic_obstacles.len(), opts.substeps as usize),
            minima: measure::Minima::new(n, opts.substeps as usize),
            events: Vec::new(),
            digest: TraceDigest::new(),
        }
    }

    /// Hands the record to the digest and every observer, and keeps its events.
    pub(crate) fn publish(
        &mut self,
        record: StepRecord,
        observers: &mut dyn FnMut(&StepRecord) -> Result<(), ObserverError>,
    ) -> Result<(), ObserverError> {
        self.digest.step(&record);
        observers(&record)?;
        self.events.extend(record.events);
        Ok(())
    }

    /// Step 0: a physics step of zero length lets rapier index the bodies (the clearance
    /// queries need its BVH) and report what already touches at the start.
    pub(crate) fn first_step(&mut self) -> (StepRecord, bool) {
        let dt = self.world.physics.integration_parameters.dt;
        self.world.physics.integration_parameters.dt = 0.0;
        self.world.step(&self.collisions);
        self.world.physics.integration_parameters.dt = dt;
        let mut events = Vec::new();
        self.contacts.physics_step(&self.collisions, &self.world, self.scenario, 0, 0, &mut events);
        // Nothing moves at step 0: every physics step of it is the start.
        for k in 0..=self.opts.substeps as usize {
            self.record_motion(k, 0.0);
        }
        self.end_step(0, events)
    }

    /// Where everything is now, as the `k`-th physics-step boundary of the step, at time `t`.
    fn record_motion(&mut self, k: usize, t: f64) {
        for i in 0..self.robots.len() {
            self.motion.set_robot(i, k, self.world.robot_position(i));
        }
        for (d, m) in self.noise.dynamics.iter().enumerate() {
            self.motion.set_dynamic(d, k, m.position_at(t));
        }
    }

    /// Steps from time `step - 1` to `step`. Returns the record and whether the run is
    /// finished (every robot arrived and at rest, every dynamic obstacle stopped).
    pub(crate) fn step(&mut self, step: u64) -> (StepRecord, bool) {
        let n = self.opts.substeps as u64;
        let dt = 1.0 / n as f64;
        let mut events = Vec::new();
        self.record_motion(0, (step - 1) as f64);
        if self.noise.delay().is_some() {
            self.noise.delays(&mut self.stops);
            let robots = &self.robots;
            self.clocks.start_step((step - 1) as f64, &self.stops, self.opts.substeps, &self.exec.trajectories, |i| {
                robots[i].arrival_step.is_some()
            });
        }
        if let Some(kit) = self.kit.as_mut() {
            let clocks = &mut self.clocks;
            kit.before(step as f64, |i, from, until| clocks.hold(i, from, until));
        }
        let actuated = self.noise.actuated();
        if actuated {
            self.noise.actuation(&mut self.errors);
        }
        for j in 0..n {
            let t0 = (step - 1) as f64 + j as f64 * dt;
            let t1 = (step - 1) as f64 + (j + 1) as f64 * dt;
            for (m, &h) in self.noise.dynamics.iter().zip(&self.world.dynamics) {
                self.world.physics.bodies[h].set_next_kinematic_translation(world::vector(m.position_at(t1)));
            }
            // The reference at the start of the physics step: the impulse sets the velocity
            // for the whole step, so p + v·dt lands where the reference will be at its end,
            // without a step of lag.
            let exec = self.exec;
            self.clocks.physics_step(
                self.scenario,
                &exec.trajectories,
                exec.adg.as_ref(),
                t0,
                dt,
                &mut self.references,
            );
            self.control(actuated, dt);
            self.before.clear();
            for i in 0..self.robots.len() {
                let p = self.world.robot_position(i);
                self.before.push(p);
                let robot = &self.scenario.robots[i];
                if let Drive::Differential(d) = &robot.drive {
                    // A differential robot turns and pushes along its heading (`drive.rs`);
                    // the omnidirectional impulse computed for it is not used.
                    let r = &self.robots[i];
                    let target = if r.arrival_step.is_some() {
                        Target::Hold { goal: robot.goal }
                    } else {
                        let (position, velocity) = self.references[i];
                        Target::Track { position, velocity }
                    };
                    let error = if actuated && r.arrival_step.is_none() { self.errors[i] } else { Vec2::ZERO };
                    let wanted = self.controller.wanted(&robot.params, p, target, error * robot.params.max_speed);
                    let facing = self.exec.trajectories[i].direction(self.clocks.at(i, t1));
                    let parked = r.arrival_step.is_some();
                    drive::push(&mut self.world, i, d, &robot.params, self.controller.gain, dt, wanted, facing, parked);
                    continue;
                }
                let body = self.world.robots[i].body;
                self.world.physics.bodies[body].apply_impulse(world::vector(self.impulses[i]), true);
            }
            self.world.step(&self.collisions);
            for (i, r) in self.robots.iter_mut().enumerate() {
                r.travelled += self.world.robot_position(i).dist(self.before[i]);
            }
            let g = (step - 1) * n + j + 1;
            self.contacts.physics_step(&self.collisions, &self.world, self.scenario, step, g, &mut events);
            self.record_motion(j as usize + 1, t1);
        }
        self.end_step(step, events)
    }

    /// Into `impulses`, each robot's controller output for the physics step of length `dt`
    /// (toward its reference, or holding its goal once arrived), robot by robot on the
    /// thread pool: each impulse is a function of its robot's state alone, so none depends
    /// on the number of threads.
    fn control(&mut self, actuated: bool, dt: f64) {
        let (robots, scenario, world) = (&self.robots, self.scenario, &self.world);
        let (references, errors, controller) = (&self.references, &self.errors, &self.controller);
        let impulse = |i: usize| {
            let (r, robot) = (&robots[i], &scenario.robots[i]);
            let (p, v) = (world.robot_position(i), world.robot_velocity(i));
            let target = if r.arrival_step.is_some() {
                Target::Hold { goal: robot.goal }
            } else {
                let (position, velocity) = references[i];
                Target::Track { position, velocity }
            };
            let dv = if actuated && r.arrival_step.is_none() {
                let error = errors[i] * robot.params.max_speed;
                controller.perturbed_velocity_change(&robot.params, dt, p, v, target, error)
            } else {
                controller.velocity_change(&robot.params, dt, p, v, target)
            };
            dv * r.mass
        };
        if in_parallel(robots.len()) {
            (0..robots.len())
                .into_par_iter()
                .with_min_len(ROBOTS_PER_TASK)
                .map(impulse)
                .collect_into_vec(&mut self.impulses);
        } else {
            self.impulses.clear();
            self.impulses.extend((0..robots.len()).map(impulse));
        }
    }

    /// Measurement, arrivals, contact ends and margins at the end of `step`.
    pub(crate) fn end_step(&mut self, step: u64, mut events: Vec<Event>) -> (StepRecord, bool) {
        let t = step as f64;
        let d_safe = self.scenario.d_safe;
        self.world.refit_dynamics();
        let measured = measure::Step::new(self.scenario, &self.world, &self.motion);
        self.contacts.deepen(|i, other| measured.pair_minimum(i, other));
        let step_minima = measure_robots(&measured, &mut self.minima);

        let mut states = Vec::with_capacity(self.robots.len());
        let mut arrivals = Vec::new();
        for i in 0..self.robots.len() {
            let robot = &self.scenario.robots[i];
            let position = self.world.robot_position(i);
            let velocity = self.world.robot_velocity(i);
            let tau = self.clocks.at(i, t);
            let r = &mut self.robots[i];
            if r.arrival_step.is_none()
                && tau >= self.exec.references[i].last_leg
                && position.dist(robot.goal) <= self.opts.arrival_tolerance
                && self.clocks.may_arrive(i, self.exec.adg.as_ref())
            {
                r.arrival_step = Some(step);
                arrivals.push(Event::Arrived { step, robot: robot.id.clone(), point: position });
            }
            let m = &step_minima[i];
            // A step's clearance is its smallest within the step, not its value at the end.
            let clearance = m.map(|_, m| m.0);
            r.min_clearance = r.min_clearance.min(&clearance);
            if step > 0 && Kind::MARGIN.iter().any(|&k| clearance[k] < d_safe) {
                r.steps_below_d_safe += 1;
            }
            let reference = self.exec.trajectories[i].position(tau);
            r.max_tracking_error = r.max_tracking_error.max(position.dist(reference));
            let heading = drive::heading(&self.world, i, &robot.drive);
            if let Some(max) = &mut r.max_heading_error
                && let Some(e) = drive::heading_error(&self.world, i, self.exec.trajectories[i].state(tau).1)
            {
                *max = max.max(e);
            }
            let arrived = r.arrival_step.is_some();
            states.push(RobotState { position, velocity, reference, arrived, clearance, heading });
        }

        // Everything has come to rest: the robots, and the scripted obstacles, which could
        // still hit a robot parked at its goal.
        let finished = step as f64 >= self.dynamic_end
            && self
                .robots
                .iter()
                .zip(&states)
                .all(|(r, s)| r.arrival_step.is_some() && s.velocity.norm() < self.opts.rest_speed);
        let last = finished || step >= self.max_steps;

        // Separations that can no longer be undone (or the run is over).
        self.contacts.settle(step, last, &mut events);
        events.append(&mut arrivals);

        // Margins, physics step by physics step (step 0 is a single instant). A kind whose
        // smallest clearance over the step keeps d_safe can at most close an episode, in
        // the first physics step.
        for (i, m) in step_minima.iter().enumerate() {
            let robot = &self.scenario.robots[i].id;
            for kind in Kind::MARGIN {
                let (min, nearest) = m[kind];
                let name = |b: Option<Body>| b.map(|b| b.id(self.scenario));
                if step == 0 || min >= d_safe {
                    if step == 0 || self.margins.is_open(i, kind) {
                        let substep = u32::from(step > 0);
                        self.margins.update(i, robot, kind, (step, substep), min, d_safe, name(nearest), &mut events);
                    }
                    continue;
                }
                let (values, others) = self.minima.of(i, kind);
                for k in 0..values.len() {
                    let at = (step, k as u32 + 1);
                    self.margins.update(i, robot, kind, at, values[k], d_safe, name(others[k]), &mut events);
                }
            }
        }

        let dynamic = self.noise.dynamics.iter().map(|m| m.position_at(t)).collect();
        (StepRecord { step, robots: states, dynamic, events }, finished)
    }

    pub(crate) fn finish(self, steps_simulated: u64, finished: bool) -> Summary {
        let robots = self
            .scenario
            .robots
            .iter()
            .zip(self.robots)
            .zip(self.contacts.counts)
            .zip(&self.exec.references)
            .map(|(((robot, r), contacts), reference)| RobotSummary {
                id: robot.id.clone(),
                arrived: r.arrival_step.is_some(),
                arrival_step: r.arrival_step,
                travelled: r.travelled,
                min_clearance: r.min_clearance,
                contacts,
                demands: reference.demands.clone(),
                steps_below_d_safe: r.steps_below_d_safe,
                max_tracking_error: r.max_tracking_error,
                max_heading_error: r.max_heading_error,
            })
            .collect();
        Summary {
            steps_simulated,
            substeps: self.opts.substeps,
            finished,
            robots,
            dynamic_ids: self.scenario.dynamic_obstacles.iter().map(|d| d.id.clone()).collect(),
            episodes: self.contacts.episodes,
            margin_episodes: self.margins.episodes,
            events: self.events,
            digest: self.digest.hex(),
        }
    }

    /// For tests of the debounce: the transitions of one physics step, as rapier would
    /// report them.
    #[cfg(test)]
    pub(crate) fn touch(&mut self, step: u64, g: u64, touch: crate::world::Touch, events: &mut Vec<Event>) {
        self.collisions.push(touch);
        self.contacts.physics_step(&self.collisions, &self.world, self.scenario, step, g, events);
    }
}

/// The fewest robots whose run steps on the thread pool when it has several threads: a
/// smaller run steps on a thread of its own ([`Execution::execute_aside`]), because rapier's
/// parallel step costs more than it saves on a few bodies (on two busy cores seed12 took
/// 0.1 s instead of 0.02 s, gen200 3 to 4.7 s instead of 1.2 to 1.5 s). It chooses only
/// where the run steps, never a result.
pub const PARALLEL_FROM_ROBOTS: usize = 500;

/// Robots measured per task of the thread pool at least: below this, splitting the work
/// costs more than it saves. It chooses only how the work is split, never a result.
const ROBOTS_PER_TASK: usize = 64;

/// Whether the per-robot work of `robots` robots goes to the thread pool: only when there
/// is more than one task's worth and more than one thread (handing a job to the pool and
/// waiting for it costs more than a few robots' work). Either way every robot's result is
/// the same function of the world, collected in robot order.
fn in_parallel(robots: usize) -> bool {
    robots >= 2 * ROBOTS_PER_TASK && rayon::current_num_threads() > 1
}

/// Every robot's clearances of each kind within each physics step of the step just made
/// (into `minima`), and the smallest of each over the step: the world's nearest-thing
/// queries and the exact minima, robot by robot (on the thread pool for many robots). Each
/// robot's result is a function of the world alone and they are collected in robot order,
/// so the measurement does not depend on the number of threads.
fn measure_robots(measured: &measure::Step<'_>, minima: &mut measure::Minima) -> Vec<PerKind<(f64, Option<Body>)>> {
    let world = measured.world;
    let one = |scratch: &mut measure::Scratch, (i, part)| {
        let end = PerKind::from_fn(|kind| world.clearance(i, kind));
        measured.minima(i, &end, part, scratch)
    };
    if in_parallel(world.robots.len()) {
        minima
            .par_robots_mut()
            .enumerate()
            .with_min_len(ROBOTS_PER_TASK)
            .map_init(measure::Scratch::default, one)
            .collect()
    } else {
        let mut scratch = measure::Scratch::default();
        minima.robots_mut().enumerate().map(|x| one(&mut scratch, x)).collect()
    }
}

impl Execution<'_> {
    /// Runs `trial`: its noise drawn from `trial.seed` and `trial.index` (see `noise.rs`),
    /// every step pushed to the observers as [`simulate`] does.
    pub fn run(
        &self,
        trial: Trial,
        observers: &mut [&mut dyn Observer],
        control: &Control,
    ) -> Result<Summary, SimError> {
        self.execute(&self.noise, trial, observers, control)
    }

    /// The run without noise under the same policy: what every trial departs from.
    pub fn run_ideal(&self, observers: &mut [&mut dyn Observer], control: &Control) -> Result<Summary, SimError> {
        self.execute(&NoiseOptions::default(), Trial::default(), observers, control)
    }

    fn execute(
        &self,
        noise: &NoiseOptions,
        trial: Trial,
        observers: &mut [&mut dyn Observer],
        control: &Control,
    ) -> Result<Summary, SimError> {
        let small = self.scenario.robots.len() < PARALLEL_FROM_ROBOTS;
        let inline = rayon::current_num_threads() == 1 || (rayon::current_thread_index().is_none() && !small);
        let summary = if inline {
            let mut publish = |record: &StepRecord| observers.iter_mut().try_for_each(|o| o.step(record));
            self.steps(noise, trial, control, &mut publish)?
        } else {
            self.execute_aside(noise, trial, observers, control)?
        };
        for o in observers.iter_mut() {
            o.finish(&summary).map_err(SimError::Observer)?;
        }
        Ok(summary)
    }

    /// A run of fewer than [`PARALLEL_FROM_ROBOTS`] robots, or a run on a worker of a thread
    /// pool of several threads: a run of a batch, whose runs already take every core. rapier's parallel step (0.36.1) waits for its deferred
    /// tree pass with a blocking receive, which never returns once every worker of the pool
    /// is inside a step (every run of the batch would wait for a pass queued behind the
    /// others). So the run steps on a thread of its own, in a pool of one thread, where
    /// rapier and the per-robot work run inline; this thread, blocked meanwhile, hands its
    /// records to the observers (their `finish` is the caller's). The run is the same as
    /// anywhere else, bit for bit.
    fn execute_aside(
        &self,
        noise: &NoiseOptions,
        trial: Trial,
        observers: &mut [&mut dyn Observer],
        control: &Control,
    ) -> Result<Summary, SimError> {
        let observed = !observers.is_empty();
        let (tx, rx) = std::sync::mpsc::sync_channel::<StepRecord>(RECORDS_IN_FLIGHT);
        std::thread::scope(|s| {
            let run = s.spawn(move || {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .use_current_thread()
                    .build()
                    .map_err(|e| SimError::Observer(format!("a thread for the run: {e}").into()))?;
                let mut publish = |record: &StepRecord| -> Result<(), ObserverError> {
                    if observed { tx.send(record.clone()).map_err(|_| "the observers stopped".into()) } else { Ok(()) }
                };
                pool.install(|| self.steps(noise, trial, control, &mut publish))
            });
            let mut failed = None;
            for record in rx.iter() {
                if let Err(e) = observers.iter_mut().try_for_each(|o| o.step(&record)) {
                    failed = Some(e);
                    break;
                }
            }
            // A failed observer ends the run at its next record.
            drop(rx);
            let summary = run.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            if let Some(e) = failed {
                return Err(SimError::Observer(e));
            }
            summary
        })
    }

    /// The run's steps, each record handed to `publish` (then to the digest), until every
    /// robot has arrived and rested or the last step.
    fn steps(
        &self,
        noise: &NoiseOptions,
        trial: Trial,
        control: &Control,
        publish: &mut dyn FnMut(&StepRecord) -> Result<(), ObserverError>,
    ) -> Result<Summary, SimError> {
        let mut run = Run::new(self, noise, trial);
        let (first, mut finished) = run.first_step();
        run.publish(first, publish).map_err(SimError::Observer)?;
        let mut step = 0;
        while step < run.max_steps && !finished {
            control.check().map_err(|stop| SimError::Stopped { step, stop })?;
            step += 1;
            let (record, done) = run.step(step);
            finished = done;
            run.publish(record, publish).map_err(SimError::Observer)?;
        }
        Ok(run.finish(step, finished))
    }
}

/// Records of a run aside (see [`Execution::execute_aside`]) on their way to the observers
/// at most: the run goes on while they are handed over, and waits beyond.
const RECORDS_IN_FLIGHT: usize = 4;

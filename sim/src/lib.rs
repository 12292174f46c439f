//! coati's simulation stage: executes a [`Plan`] in a rapier2d world and streams the trace.
//!
//! [`simulate`] builds the world of a [`Scenario`] (`world.rs`: fixed colliders for static
//! obstacles and walls, kinematic bodies for dynamic obstacles, dynamic bodies for robots),
//! then advances it one step (one unit of time) at a time, each split into
//! [`SimOptions::substeps`] physics steps. Before every physics step each robot's
//! [`Controller`] turns its reference [`Trajectory`] into an impulse and every dynamic
//! obstacle is moved to [`coati_planner::DynamicObstacle::position_at`]; after it,
//! rapier's collision events become contact episodes ([`ContactEpisode`] explains the
//! debounce). Once per step the clearances are measured through the
//! query pipeline, arrivals and margin violations are noted, and the resulting
//! [`StepRecord`] goes to every [`Observer`] and into the trace digest. The run ends with
//! a [`Summary`]. Data flows one way: `&Scenario, &Plan -> StepRecord* -> Summary`; this
//! crate knows nothing of reports, recordings or files.
//!
//! Nothing depends on wall-clock time or on hash-map order, and rapier runs with
//! `enhanced-determinism`, so the same inputs give the same trace, and the same digest,
//! on every machine.

mod controller;
pub mod trace;
mod world;

#[cfg(test)]
mod proptests;
#[cfg(test)]
mod robustness;
#[cfg(test)]
mod tests;

pub use controller::{Controller, Target};
pub use trace::{
    Clearance, ClearanceKind, ContactCounts, ContactEpisode, ContactKind, Demand, DemandKind, Event, EventKind,
    MarginEpisode, Observer, RobotState, RobotSummary, StepRecord, Summary, Trace, TraceCollector,
};

use coati_planner::{InputError, Plan, Scenario, Trajectory, Vec2, timing};
use std::collections::BTreeMap;
use trace::TraceDigest;
use world::{Body, Collisions, Touch, World};

/// How a plan is executed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Physics steps per step (per unit of time).
    pub substeps: u32,
    /// Last step to simulate; `None` for [`default_max_steps`].
    pub max_steps: Option<u64>,
    /// A robot has arrived when its centre is this close to its goal (map units).
    pub arrival_tolerance: f64,
    /// The controller's position gain, 1/step (see [`Controller::gain`]).
    pub gain: f64,
    /// Robot mass per unit of disk area; it only matters when bodies of different sizes
    /// push each other.
    pub density: f64,
    /// A robot is at rest below this speed (map units per step). The run finishes once
    /// every robot has arrived and is at rest; 0.01 is a hundredth of a map unit per step.
    pub rest_speed: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            substeps: 10,
            max_steps: None,
            arrival_tolerance: 0.5,
            gain: Controller::default().gain,
            density: 1.0,
            rest_speed: 0.01,
        }
    }
}

/// The default step limit never goes below this, so robots whose paths are very short
/// still have time to settle.
pub const MIN_MAX_STEPS: u64 = 50;

/// Three times the longest nominal arrival (the last reference trajectory's end, rounded
/// up to a step), and at least [`MIN_MAX_STEPS`]; never before the last dynamic obstacle
/// (arriving at `dynamic_end`) has stopped, so a robot it hits after arriving is seen.
pub fn default_max_steps<'a>(trajectories: impl IntoIterator<Item = &'a Trajectory>, dynamic_end: f64) -> u64 {
    let longest = trajectories.into_iter().map(Trajectory::end_time).fold(0.0, f64::max);
    (longest.ceil() as u64).saturating_mul(3).max(MIN_MAX_STEPS).max(dynamic_end.ceil() as u64 + 1)
}

/// When the last dynamic obstacle reaches its goal and stops.
fn dynamic_end(scenario: &Scenario) -> f64 {
    scenario.dynamic_obstacles.iter().map(|d| d.arrival_time()).fold(0.0, f64::max)
}

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("the plan does not fit the scenario: {0}")]
    Plan(#[from] InputError),
    #[error("simulation option {option}: {message}")]
    Option { option: &'static str, message: String },
    #[error("scenario: {0}")]
    Scenario(String),
}

impl SimOptions {
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |option: &'static str, message: String| Err(SimError::Option { option, message });
        if self.substeps == 0 {
            return bad("substeps", "must be at least 1 (physics steps per step), got 0".into());
        }
        if self.max_steps == Some(0) {
            return bad("max_steps", "must be at least 1, got 0; leave it unset for the default".into());
        }
        for (option, x) in [
            ("arrival_tolerance", self.arrival_tolerance),
            ("gain", self.gain),
            ("density", self.density),
            ("rest_speed", self.rest_speed),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return bad(option, format!("must be a positive finite number, got {x}"));
            }
        }
        Ok(())
    }
}

/// Checks what the plan check does not: values a hand-built scenario could get wrong
/// and rapier cannot work with.
fn check_scenario(scenario: &Scenario) -> Result<(), SimError> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    for r in &scenario.robots {
        let p = r.params;
        if !(positive(p.radius) && positive(p.max_speed) && positive(p.max_accel)) {
            return Err(SimError::Scenario(format!(
                "robot {}: radius, max_speed and max_accel must be positive and finite, got {}, {}, {}",
                r.id, p.radius, p.max_speed, p.max_accel
            )));
        }
        if !(r.start.is_finite() && r.goal.is_finite()) {
            return Err(SimError::Scenario(format!("robot {}: start and goal must be finite", r.id)));
        }
    }
    for d in &scenario.dynamic_obstacles {
        if !(positive(d.radius) && positive(d.speed) && d.start.is_finite() && d.goal.is_finite()) {
            return Err(SimError::Scenario(format!(
                "dynamic obstacle {}: radius and speed must be positive and finite, start and goal finite",
                d.id
            )));
        }
    }
    let w = scenario.world;
    if !(w.min.is_finite() && w.max.is_finite() && w.min.x < w.max.x && w.min.y < w.max.y) {
        return Err(SimError::Scenario("world: min must be below max on both axes".into()));
    }
    if !scenario.d_safe.is_finite() {
        return Err(SimError::Scenario(format!("d_safe must be finite, got {}", scenario.d_safe)));
    }
    Ok(())
}

/// Executes `plan` in `scenario`, pushing every step (step 0, the initial state, first)
/// and then the summary to each observer. Contacts and margin violations are recorded,
/// never fatal: the run goes on to the end.
pub fn simulate(
    scenario: &Scenario,
    plan: &Plan,
    opts: &SimOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<Summary, SimError> {
    opts.validate()?;
    check_scenario(scenario)?;
    plan.check(scenario, "plan")?;
    let mut run = Run::new(scenario, plan, opts);

    let (first, mut finished) = run.first_step();
    run.publish(first, observers);
    let mut step = 0;
    while step < run.max_steps && !finished {
        step += 1;
        let (record, done) = run.step(step);
        finished = done;
        run.publish(record, observers);
    }
    let summary = run.finish(step, finished);
    for o in observers.iter_mut() {
        o.finish(&summary);
    }
    Ok(summary)
}

/// A contact pair's debounce state.
struct PairState {
    episode: usize,
    touching: bool,
    /// Global physics-step index of the last separation, while it may still be undone.
    stopped_at: Option<u64>,
}

struct OpenMargin {
    episode: usize,
}

struct RobotRun {
    trajectory: Trajectory,
    /// The reference is on its last leg from this time on: arrival only counts then, so a
    /// path that passes near its goal earlier is still driven to the end.
    last_leg: f64,
    mass: f64,
    arrival_step: Option<u64>,
    travelled: f64,
    min_clearance: Clearance,
    contacts: ContactCounts,
    margins: [Option<OpenMargin>; 3],
}

struct Run<'a> {
    scenario: &'a Scenario,
    opts: SimOptions,
    controller: Controller,
    world: World,
    collisions: Collisions,
    touches: Vec<Touch>,
    /// Robot positions before the current physics step, for the distance travelled.
    before: Vec<Vec2>,
    robots: Vec<RobotRun>,
    max_steps: u64,
    pairs: BTreeMap<(Body, Body), PairState>,
    episodes: Vec<ContactEpisode>,
    margin_episodes: Vec<MarginEpisode>,
    events: Vec<Event>,
    demands: Vec<Vec<Demand>>,
    digest: TraceDigest,
}

impl<'a> Run<'a> {
    fn new(scenario: &'a Scenario, plan: &Plan, opts: &SimOptions) -> Run<'a> {
        let dt = 1.0 / opts.substeps as f64;
        let world = World::new(scenario, dt, opts.density);
        let ordered = plan.ordered(scenario);
        let mut robots = Vec::with_capacity(scenario.robots.len());
        let mut demands = Vec::with_capacity(scenario.robots.len());
        for ((r, rp), body) in scenario.robots.iter().zip(&ordered).zip(&world.robots) {
            let trajectory = Trajectory::for_plan(rp, &r.params);
            let knots = trajectory.knot_times();
            let last_leg = if knots.len() >= 2 { knots[knots.len() - 2] } else { 0.0 };
            demands.push(match &rp.times {
                Some(times) => timing::demands(&rp.waypoints, times, &r.params),
                None => Vec::new(),
            });
            robots.push(RobotRun {
                trajectory,
                last_leg,
                mass: world.physics.bodies[body.body].mass() as f64,
                arrival_step: None,
                travelled: 0.0,
                min_clearance: Clearance::NONE,
                contacts: ContactCounts::default(),
                margins: [None, None, None],
            });
        }
        let max_steps = opts
            .max_steps
            .unwrap_or_else(|| default_max_steps(robots.iter().map(|r| &r.trajectory), dynamic_end(scenario)));
        Run {
            scenario,
            opts: *opts,
            controller: Controller { gain: opts.gain },
            world,
            collisions: Collisions::default(),
            touches: Vec::new(),
            before: Vec::new(),
            robots,
            max_steps,
            pairs: BTreeMap::new(),
            episodes: Vec::new(),
            margin_episodes: Vec::new(),
            events: Vec::new(),
            demands,
            digest: TraceDigest::new(),
        }
    }

    fn publish(&mut self, record: StepRecord, observers: &mut [&mut dyn Observer]) {
        self.digest.step(&record);
        for o in observers.iter_mut() {
            o.step(&record);
        }
        self.events.extend(record.events);
    }

    /// Step 0: a physics step of zero length lets rapier index the bodies (the clearance
    /// queries need its BVH) and report what already touches at the start.
    fn first_step(&mut self) -> (StepRecord, bool) {
        let dt = self.world.physics.integration_parameters.dt;
        self.world.physics.integration_parameters.dt = 0.0;
        self.world.step(&self.collisions);
        self.world.physics.integration_parameters.dt = dt;
        let mut events = Vec::new();
        self.handle_touches(0, 0, &mut events);
        self.end_step(0, events)
    }

    /// Steps from time `step - 1` to `step`. Returns the record and whether the run is
    /// finished (every robot arrived and at rest, every dynamic obstacle stopped).
    fn step(&mut self, step: u64) -> (StepRecord, bool) {
        let n = self.opts.substeps as u64;
        let dt = 1.0 / n as f64;
        let mut events = Vec::new();
        for j in 0..n {
            let t0 = (step - 1) as f64 + j as f64 * dt;
            let t1 = (step - 1) as f64 + (j + 1) as f64 * dt;
            for (d, &h) in self.scenario.dynamic_obstacles.iter().zip(&self.world.dynamics) {
                self.world.physics.bodies[h].set_next_kinematic_translation(world::vector(d.position_at(t1)));
            }
            self.before.clear();
            for (i, r) in self.robots.iter().enumerate() {
                let robot = &self.scenario.robots[i];
                let (p, v) = (self.world.robot_position(i), self.world.robot_velocity(i));
                self.before.push(p);
                let target = if r.arrival_step.is_some() {
                    Target::Hold { goal: robot.goal }
                } else {
                    // The reference at the start of the physics step: the impulse sets the
                    // velocity for the whole step, so p + v·dt lands where the reference
                    // will be at its end, without a step of lag.
                    let (position, velocity) = r.trajectory.state(t0);
                    Target::Track { position, velocity }
                };
                let dv = self.controller.velocity_change(&robot.params, dt, p, v, target);
                let impulse = world::vector(dv * r.mass);
                self.world.physics.bodies[self.world.robots[i].body].apply_impulse(impulse, true);
            }
            self.world.step(&self.collisions);
            for (i, r) in self.robots.iter_mut().enumerate() {
                r.travelled += self.world.robot_position(i).dist(self.before[i]);
            }
            self.handle_touches(step, (step - 1) * n + j + 1, &mut events);
        }
        self.end_step(step, events)
    }

    /// Turns the collision transitions of the physics step with global index `g` into
    /// episodes and events (see [`ContactEpisode`] for the debounce).
    fn handle_touches(&mut self, step: u64, g: u64, events: &mut Vec<Event>) {
        let n = self.opts.substeps as u64;
        self.touches.clear();
        self.collisions.drain(&mut self.touches);
        for k in 0..self.touches.len() {
            let touch = self.touches[k];
            if !touch.started {
                if let Some(st) = self.pairs.get_mut(&touch.pair)
                    && st.touching
                {
                    st.touching = false;
                    st.stopped_at = Some(g);
                }
                continue;
            }
            if let Some(st) = self.pairs.get_mut(&touch.pair) {
                match st.stopped_at {
                    _ if st.touching => continue,
                    Some(s) if g.saturating_sub(s) <= n => {
                        st.touching = true;
                        st.stopped_at = None;
                        continue;
                    }
                    _ => self.end_episode(touch.pair, events),
                }
            }
            self.start_episode(touch, step, events);
        }
    }

    fn start_episode(&mut self, touch: Touch, step: u64, events: &mut Vec<Event>) {
        let (a, b) = touch.pair;
        let Body::Robot(ia) = a else { return };
        let kind = match b {
            Body::Robot(_) => ContactKind::RobotRobot,
            Body::Static(_) => ContactKind::RobotStatic,
            Body::Dynamic(_) => ContactKind::RobotDynamic,
            Body::Wall(_) => ContactKind::RobotWall,
        };
        self.robots[ia].contacts.add(kind);
        if let Body::Robot(ib) = b {
            self.robots[ib].contacts.add(kind);
        }
        let point = touch.point.unwrap_or_else(|| self.world.robot_position(ia));
        let (a_id, b_id) = (a.id(self.scenario).to_string(), b.id(self.scenario).to_string());
        self.pairs.insert(touch.pair, PairState { episode: self.episodes.len(), touching: true, stopped_at: None });
        self.episodes.push(ContactEpisode {
            kind,
            a: a_id.clone(),
            b: b_id.clone(),
            start_step: step,
            end_step: None,
            point,
        });
        events.push(Event {
            step,
            kind: EventKind::ContactStarted,
            a: a_id,
            b: Some(b_id),
            contact: Some(kind),
            margin: None,
            point: Some(point),
            value: None,
        });
    }

    /// Closes the episode of a pair whose separation is final.
    fn end_episode(&mut self, pair: (Body, Body), events: &mut Vec<Event>) {
        let n = self.opts.substeps as u64;
        let Some(st) = self.pairs.remove(&pair) else {
            return;
        };
        let Some(g) = st.stopped_at else { return };
        // Physics step g belongs to step ceil(g / n).
        let end = g.div_ceil(n);
        let e = &mut self.episodes[st.episode];
        e.end_step = Some(end);
        events.push(Event {
            step: end,
            kind: EventKind::ContactEnded,
            a: e.a.clone(),
            b: Some(e.b.clone()),
            contact: Some(e.kind),
            margin: None,
            point: None,
            value: None,
        });
    }

    /// Measurement, arrivals, contact ends and margins at the end of `step`.
    fn end_step(&mut self, step: u64, mut events: Vec<Event>) -> (StepRecord, bool) {
        let t = step as f64;
        let d_safe = self.scenario.d_safe;
        self.world.refit_dynamics();

        let mut states = Vec::with_capacity(self.robots.len());
        let mut nearest = Vec::with_capacity(self.robots.len());
        let mut arrivals = Vec::new();
        for i in 0..self.robots.len() {
            let robot = &self.scenario.robots[i];
            let position = self.world.robot_position(i);
            let velocity = self.world.robot_velocity(i);
            let r = &mut self.robots[i];
            if r.arrival_step.is_none() && t >= r.last_leg && position.dist(robot.goal) <= self.opts.arrival_tolerance {
                r.arrival_step = Some(step);
                arrivals.push(Event {
                    step,
                    kind: EventKind::Arrived,
                    a: robot.id.clone(),
                    b: None,
                    contact: None,
                    margin: None,
                    point: Some(position),
                    value: None,
                });
            }
            let mut clearance = Clearance::NONE;
            let mut others: [Option<Body>; 4] = [None; 4];
            for kind in ClearanceKind::ALL {
                if let Some((c, body)) = self.world.clearance(i, kind) {
                    clearance.set(kind, c);
                    others[kind as usize] = Some(body);
                }
            }
            let r = &mut self.robots[i];
            r.min_clearance = r.min_clearance.min(&clearance);
            states.push(RobotState {
                position,
                velocity,
                reference: r.trajectory.position(t),
                arrived: r.arrival_step.is_some(),
                clearance,
            });
            nearest.push(others);
        }

        // Everything has come to rest: the robots, and the scripted obstacles, which could
        // still hit a robot parked at its goal.
        let finished = step as f64 >= dynamic_end(self.scenario)
            && self
                .robots
                .iter()
                .zip(&states)
                .all(|(r, s)| r.arrival_step.is_some() && s.velocity.norm() < self.opts.rest_speed);
        let last = finished || step >= self.max_steps;

        // Separations that can no longer be undone (or the run is over).
        let n = self.opts.substeps as u64;
        let g = step * n;
        let ended: Vec<(Body, Body)> = self
            .pairs
            .iter()
            .filter(|(_, st)| !st.touching && st.stopped_at.is_some_and(|s| last || g.saturating_sub(s) >= n))
            .map(|(pair, _)| *pair)
            .collect();
        for pair in ended {
            self.end_episode(pair, &mut events);
        }
        events.append(&mut arrivals);

        for (i, state) in states.iter().enumerate() {
            for (k, kind) in ClearanceKind::MARGIN.into_iter().enumerate() {
                let value = state.clearance.get(kind);
                let other = nearest[i][kind as usize].map(|b| b.id(self.scenario).to_string());
                self.margin(i, k, kind, step, value, d_safe, other, &mut events);
            }
        }

        let dynamic = self.scenario.dynamic_obstacles.iter().map(|d| d.position_at(t)).collect();
        (StepRecord { step, robots: states, dynamic, events }, finished)
    }

    /// Opens, extends or closes robot `i`'s margin episode of `kind` (slot `k`).
    #[allow(clippy::too_many_arguments)]
    fn margin(
        &mut self,
        i: usize,
        k: usize,
        kind: ClearanceKind,
        step: u64,
        value: f64,
        d_safe: f64,
        other: Option<String>,
        events: &mut Vec<Event>,
    ) {
        let robot_id = &self.scenario.robots[i].id;
        let open = &mut self.robots[i].margins[k];
        if value < d_safe {
            match open {
                Some(m) => {
                    let e = &mut self.margin_episodes[m.episode];
                    if value < e.min {
                        e.min = value;
                        e.min_step = step;
                        if let Some(o) = other {
                            e.other = o;
                        }
                    }
                }
                None => {
                    *open = Some(OpenMargin { episode: self.margin_episodes.len() });
                    let other = other.unwrap_or_default();
                    events.push(Event {
                        step,
                        kind: EventKind::MarginStarted,
                        a: robot_id.clone(),
                        b: Some(other.clone()),
                        contact: None,
                        margin: Some(kind),
                        point: None,
                        value: Some(value),
                    });
                    self.margin_episodes.push(MarginEpisode {
                        robot: robot_id.clone(),
                        kind,
                        other,
                        start_step: step,
                        end_step: None,
                        min: value,
                        min_step: step,
                    });
                }
            }
        } else if let Some(m) = open.take() {
            let e = &mut self.margin_episodes[m.episode];
            e.end_step = Some(step);
            events.push(Event {
                step,
                kind: EventKind::MarginEnded,
                a: robot_id.clone(),
                b: Some(e.other.clone()),
                contact: None,
                margin: Some(kind),
                point: None,
                value: Some(e.min),
            });
        }
    }

    fn finish(self, steps_simulated: u64, finished: bool) -> Summary {
        let robots = self
            .scenario
            .robots
            .iter()
            .zip(self.robots)
            .zip(self.demands)
            .map(|((robot, r), demands)| RobotSummary {
                id: robot.id.clone(),
                arrived: r.arrival_step.is_some(),
                arrival_step: r.arrival_step,
                travelled: r.travelled,
                min_clearance: r.min_clearance,
                contacts: r.contacts,
                demands,
            })
            .collect();
        Summary {
            steps_simulated,
            substeps: self.opts.substeps,
            finished,
            robots,
            dynamic_ids: self.scenario.dynamic_obstacles.iter().map(|d| d.id.clone()).collect(),
            episodes: self.episodes,
            margin_episodes: self.margin_episodes,
            events: self.events,
            digest: self.digest.hex(),
        }
    }
}

//! [`Execution`]: a plan checked once, with what every run of it shares (the reference
//! trajectories, what the plan's times ask, the Action Dependency Graph); `run.rs` runs it.

use crate::adg::{Adg, Places};
use crate::error::SimError;
use coati_model::trace::Demand;
use coati_model::{NoiseOptions, Plan, Policy, Scenario, SimOptions, Trajectory, timing};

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

/// What one robot's every run shares besides its reference trajectory: when its last leg
/// begins and what the plan's times ask of it.
pub(crate) struct Reference {
    /// The reference is on its last leg from this plan time on: arrival only counts then,
    /// so a path that passes near its goal earlier is still driven to the end.
    pub(crate) last_leg: f64,
    pub(crate) demands: Vec<Demand>,
}

/// A plan ready to be executed any number of times: the inputs checked once, the reference
/// trajectories and (under the `adg` policy) the Action Dependency Graph built once, shared
/// by every trial (and by threads: runs borrow it).
pub struct Execution<'a> {
    pub(crate) scenario: &'a Scenario,
    pub(crate) opts: SimOptions,
    pub(crate) noise: NoiseOptions,
    pub(crate) references: Vec<Reference>,
    pub(crate) trajectories: Vec<Trajectory>,
    pub(crate) adg: Option<Adg>,
    /// Run time of one tick of the plan (its solver step), for `delay_from`'s delays.
    pub(crate) tick: f64,
}

impl<'a> Execution<'a> {
    /// Checks the options, the noise, the scenario and the plan, and builds what every run
    /// of it shares.
    pub fn new(
        scenario: &'a Scenario,
        plan: &Plan,
        opts: &SimOptions,
        noise: &NoiseOptions,
    ) -> Result<Execution<'a>, SimError> {
        opts.validate()?;
        noise.validate()?;
        if let Some(file) = &noise.delay_from
            && noise.lorr_delay.is_none()
        {
            return Err(SimError::Option(coati_model::OptionError::new(
                "delay_from",
                format!("{file} was not read into a delay model; read its delayConfig (or [lorr.delay]) first"),
            )));
        }
        check_scenario(scenario)?;
        plan.check(scenario, "plan")?;
        let ordered = plan.ordered(scenario);
        let mut references = Vec::with_capacity(scenario.robots.len());
        let mut trajectories = Vec::with_capacity(scenario.robots.len());
        for (r, rp) in scenario.robots.iter().zip(&ordered) {
            let trajectory = Trajectory::for_plan(rp, &r.params);
            let knots = trajectory.knot_times();
            let last_leg = if knots.len() >= 2 { knots[knots.len() - 2] } else { 0.0 };
            let demands = timing::plan_demands(rp, &r.params);
            references.push(Reference { last_leg, demands });
            trajectories.push(trajectory);
        }
        let adg = (opts.policy == Policy::Adg).then(|| {
            let places = match opts.place_cell {
                Some(size) => Places::Cells { size },
                None => Places::Swept { margin: opts.place_margin },
            };
            Adg::build(scenario, &trajectories, places)
        });
        let tick = coati_model::mapf::plans::step_time_of(plan);
        Ok(Execution { scenario, opts: *opts, noise: noise.clone(), references, trajectories, adg, tick })
    }

    pub fn scenario(&self) -> &Scenario {
        self.scenario
    }

    pub fn options(&self) -> &SimOptions {
        &self.opts
    }

    pub fn noise(&self) -> &NoiseOptions {
        &self.noise
    }

    /// The robots' reference trajectories, in scenario order.
    pub fn trajectories(&self) -> &[Trajectory] {
        &self.trajectories
    }

    /// The Action Dependency Graph, under the `adg` policy.
    pub fn adg(&self) -> Option<&Adg> {
        self.adg.as_ref()
    }
}

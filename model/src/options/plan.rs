//! The planners' settings, defined once ([`PlanOptions`]), and the planners' names
//! ([`PlannerKind`]). The algorithms live in the planner crate; suites, reports and the
//! command line need only these.

use super::OptionError;
use serde::{Deserialize, Serialize};
use std::fmt;

/// COA's objective: the paper's Eq. 2 to 5 on waypoints, or the same terms measured on
/// the motion the robots will drive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveKind {
    Paper,
    Sound,
}

impl ObjectiveKind {
    pub fn name(self) -> &'static str {
        match self {
            ObjectiveKind::Paper => "paper",
            ObjectiveKind::Sound => "sound",
        }
    }
}

/// The planners coati has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum PlannerKind {
    /// The paper's Coati Optimization Algorithm.
    Coa,
    /// The paper's grid A* baseline.
    Astar,
    /// Any-angle Theta* on the same grid: the single-robot shortest-path baseline.
    Thetastar,
    /// Robots planned one after another in space and time, waiting for each other.
    Prioritized,
    /// Priority Inheritance with Backtracking on a grid map: one cell per step, no vertex
    /// or swap conflicts.
    Pibt,
    /// LaCAM with PIBT as its configuration generator on a grid map: complete (says when no
    /// solution exists) and improving its solution within its budget.
    Lacam,
}

impl PlannerKind {
    pub const ALL: [PlannerKind; 6] = [
        PlannerKind::Coa,
        PlannerKind::Astar,
        PlannerKind::Thetastar,
        PlannerKind::Prioritized,
        PlannerKind::Pibt,
        PlannerKind::Lacam,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Coa => "coa",
            PlannerKind::Astar => "astar",
            PlannerKind::Thetastar => "thetastar",
            PlannerKind::Prioritized => "prioritized",
            PlannerKind::Pibt => "pibt",
            PlannerKind::Lacam => "lacam",
        }
    }

    pub fn from_name(name: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether the planner draws random numbers (and so is run with several seeds).
    pub fn is_stochastic(self) -> bool {
        matches!(self, PlannerKind::Coa | PlannerKind::Pibt | PlannerKind::Lacam)
    }

    /// Whether the planner plans grid scenarios only (one cell per step).
    pub fn grid_only(self) -> bool {
        matches!(self, PlannerKind::Pibt | PlannerKind::Lacam)
    }

    /// The names of every planner, for messages: `coa, astar, thetastar, prioritized`.
    pub fn names() -> String {
        PlannerKind::ALL.map(PlannerKind::name).join(", ")
    }
}

impl fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How COA draws its initial population (the paper does not say).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Init {
    /// Uniform over the world: the textbook COA.
    Uniform,
    /// Evenly spaced on the start–goal segment, plus uniform noise of ±`line_noise` of the
    /// world's size on each axis.
    Line,
}

/// Whether r and K of Eq. 6, 8 and 11 are drawn once per dimension or once per coati and
/// phase. The paper's symbols carry no dimension index; the MATLAB reference draws them per
/// coati. Measured (docs/planners.md): per coati is better with the paper objective, per
/// dimension with the sound one, so each objective gets that as its default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Randomness {
    PerDimension,
    PerCoati,
}

/// Extra clearance the sound objective asks for beyond `d_safe` by default, map units:
/// room for the controller's tracking error in physics.
pub const DEFAULT_SOUND_MARGIN: f64 = 0.25;
/// The same for `prioritized`, which plans robots closer to each other in time.
pub const DEFAULT_PRIORITIZED_MARGIN: f64 = 0.5;

/// The planners' settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(default, deny_unknown_fields)]
pub struct PlanOptions {
    /// COA's objective.
    #[cfg_attr(feature = "cli", arg(long, value_enum, default_value_t = PlanOptions::default().objective))]
    pub objective: ObjectiveKind,
    /// COA: waypoints per robot, start and goal included.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().waypoints))]
    pub waypoints: usize,
    /// COA: iterations T.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().iterations))]
    pub iterations: usize,
    /// COA: population size.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().population))]
    pub population: usize,
    /// COA: initial population.
    #[cfg_attr(feature = "cli", arg(long, value_enum, default_value_t = PlanOptions::default().init))]
    pub init: Init,
    /// COA: noise of the line initialisation, as a fraction of the world's size.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().line_noise))]
    pub line_noise: f64,
    /// COA: draw r and K once per dimension or once per coati and phase
    /// [default: per-coati with the paper objective, per-dimension with the sound one].
    #[cfg_attr(feature = "cli", arg(long, value_enum))]
    pub randomness: Option<Randomness>,
    /// COA: members of the initial population seeded from the thetastar paths (0: none).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().warm_start))]
    pub warm_start: usize,
    /// Clearance planned beyond d_safe, map units (sound objective and prioritized)
    /// [default: 0.25 for coa, 0.5 for prioritized].
    #[cfg_attr(feature = "cli", arg(long))]
    pub margin: Option<f64>,
    /// Prioritized: the longest wait at one place on the way, steps (waiting at the start
    /// is not limited).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().max_wait))]
    pub max_wait: f64,
    /// Prioritized: how often one robot may be blocked (each time the order changes)
    /// before planning gives up.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().retries))]
    pub retries: usize,
    /// Prioritized: weight of distance against time in each robot's search; a detour costs
    /// 1 + this times the time it takes, so a robot waits rather than take a detour that
    /// saves less.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().distance_weight))]
    pub distance_weight: f64,
    /// Prioritized: the search states one robot may expand before it gives up.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().max_expansions))]
    pub max_expansions: usize,
    /// Grid planners: map units per cell.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().grid_resolution))]
    pub grid_resolution: f64,
    /// Grid planners: the most grid nodes a search may allocate.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().max_cells))]
    pub max_cells: usize,
    /// The memory a planner may plan to use, MB (COA, pibt, lacam): what would not fit is
    /// refused before planning starts, with the estimate [default on the command line: half
    /// the machine's available memory, 4096 where it cannot be read]. It never changes a plan.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = machine_memory_mb()))]
    pub max_memory: u64,
    /// Grid planners (pibt): steps per solver time step (one move to a neighbouring cell
    /// or a wait).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().step_time))]
    pub step_time: f64,
    /// PIBT: the most solver steps to plan before giving up [default: 4 × the longest
    /// distance from a start to its goal, plus the map's width and height].
    #[cfg_attr(feature = "cli", arg(long))]
    pub pibt_steps: Option<usize>,
    /// LaCAM: high-level iterations to run [default: until a solution is found; with
    /// `--lacam-refine 0`, then on until iterations x agents reaches 2,000,000 (10,000
    /// iterations at most), or until the search proves its solution optimal]. A plan cut
    /// short by the time limit records the iterations done, which make it again.
    #[cfg_attr(feature = "cli", arg(long))]
    pub lacam_iterations: Option<usize>,
    /// LaCAM: groups of agents the refinement after the search plans again, each by
    /// space-time A* around the others, keeping new paths that cost no more [default: until
    /// 4,000,000 A* expansions (about a second on a core), 20,000 groups at most, or until every
    /// agent's cost is its distance; 0: no refinement]. A plan cut short by the time limit
    /// records the groups done, which make it again.
    #[cfg_attr(feature = "cli", arg(long))]
    pub lacam_refine: Option<usize>,
    /// Grid planners (pibt, lacam): plans clean in physics by construction. The robots stop
    /// on every cell, and a move that MAPF allows but that brings two robots' centres closer
    /// than 2 x radius + d_safe (following round a corner, when that is above 0.7071 cells)
    /// waits a step; the planners never rotate agents. Needs a step time in which the robots
    /// can stop on every cell.
    #[cfg_attr(feature = "cli", arg(long))]
    pub physical: bool,
    /// The longest a planner may plan, seconds: then COA and LaCAM return their best plan
    /// so far (the plan records the iterations done, which make it again; LaCAM stops with
    /// an error when it has none yet) and the other planners stop with an error.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = PlanOptions::default().time_limit))]
    pub time_limit: f64,
}

/// The command line's default memory budget, MB: half of `MemAvailable` in `/proc/meminfo`,
/// or 4096 (the libraries' default) where that cannot be read. Only the command line's
/// default reads the machine; a budget bounds what planning may hold and never changes a plan.
#[cfg(feature = "cli")]
pub fn machine_memory_mb() -> u64 {
    let available_kb = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        text.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|rest| rest.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
    });
    match available_kb {
        Some(kb) if kb > 0 => (kb * 1024 / 2 / 1_000_000).max(1),
        _ => PlanOptions::default().max_memory,
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            objective: ObjectiveKind::Sound,
            waypoints: 10,
            iterations: 1000,
            population: 30,
            init: Init::Line,
            line_noise: 0.05,
            randomness: None,
            warm_start: 0,
            margin: None,
            max_wait: 2000.0,
            retries: 10,
            distance_weight: 30.0,
            max_expansions: 400_000,
            grid_resolution: 1.0,
            max_cells: 16_000_000,
            max_memory: 4096,
            step_time: 1.0,
            pibt_steps: None,
            lacam_iterations: None,
            lacam_refine: None,
            physical: false,
            time_limit: 3600.0,
        }
    }
}

impl fmt::Display for ObjectiveKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl PlanOptions {
    /// Checks every value on its own (what needs a scenario, such as the memory COA would
    /// use, is checked when planning).
    pub fn validate(&self) -> Result<(), OptionError> {
        let bad = |key: &str, message: String| Err(OptionError::new(key, message));
        if self.waypoints < 2 {
            return bad("waypoints", format!("must be at least 2 (start and goal), got {}", self.waypoints));
        }
        if self.population < 2 {
            return bad("population", format!("must be at least 2, got {}", self.population));
        }
        if self.warm_start > self.population {
            return bad(
                "warm_start",
                format!("seeds {} members but the population has {}", self.warm_start, self.population),
            );
        }
        if !(self.line_noise.is_finite() && self.line_noise >= 0.0) {
            return bad("line_noise", format!("must be a non-negative number, got {}", self.line_noise));
        }
        if let Some(m) = self.margin
            && !(m.is_finite() && m >= 0.0)
        {
            return bad("margin", format!("must be a non-negative number, got {m}"));
        }
        if !(self.max_wait.is_finite() && self.max_wait >= 0.0) {
            return bad("max_wait", format!("must be a non-negative number of steps, got {}", self.max_wait));
        }
        if !(self.distance_weight.is_finite() && self.distance_weight >= 0.0) {
            return bad("distance_weight", format!("must be a non-negative number, got {}", self.distance_weight));
        }
        if self.max_expansions == 0 {
            return bad("max_expansions", "must be at least 1".into());
        }
        if !(self.step_time.is_finite() && self.step_time > 0.0) {
            return bad("step_time", format!("must be a positive number of steps, got {}", self.step_time));
        }
        if self.pibt_steps == Some(0) {
            return bad("pibt_steps", "must be at least 1; leave it unset for the default".into());
        }
        if self.lacam_iterations == Some(0) {
            return bad("lacam_iterations", "must be at least 1; leave it unset for the default".into());
        }
        if !(self.time_limit.is_finite() && self.time_limit > 0.0) {
            return bad("time_limit", format!("must be a positive number of seconds, got {}", self.time_limit));
        }
        if !(self.grid_resolution.is_finite() && self.grid_resolution > 0.0) {
            return bad("grid_resolution", format!("must be a positive number, got {}", self.grid_resolution));
        }
        Ok(())
    }

    /// COA's randomness: as given, else the measured better one for the objective.
    pub fn randomness(&self) -> Randomness {
        self.randomness.unwrap_or(match self.objective {
            ObjectiveKind::Paper => Randomness::PerCoati,
            ObjectiveKind::Sound => Randomness::PerDimension,
        })
    }

    /// When planning must end, if it starts now.
    pub fn deadline(&self) -> std::time::Instant {
        let now = std::time::Instant::now();
        now.checked_add(std::time::Duration::from_secs_f64(self.time_limit)).unwrap_or(now)
    }

    /// The clearance `prioritized` plans beyond `d_safe`.
    pub fn prioritized_margin(&self) -> f64 {
        self.margin.unwrap_or(DEFAULT_PRIORITIZED_MARGIN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::{OptionNames, keys_of};

    #[test]
    fn keys_come_from_the_struct_and_values_read_by_them() {
        let keys = keys_of::<PlanOptions>();
        assert!(keys.contains(&"line_noise".to_string()) && keys.contains(&"randomness".to_string()), "{keys:?}");
        assert_eq!(keys.len(), 22);
        let o: PlanOptions =
            serde_json::from_str(r#"{"objective": "paper", "randomness": "per-coati", "margin": 1, "waypoints": 4}"#)
                .unwrap();
        assert_eq!(
            (o.objective, o.randomness(), o.margin, o.waypoints),
            (ObjectiveKind::Paper, Randomness::PerCoati, Some(1.0), 4)
        );
        assert_eq!(o.iterations, 1000, "unset options keep their default");
        let e = serde_json::from_str::<PlanOptions>(r#"{"iteration": 3}"#).unwrap_err();
        assert!(e.to_string().starts_with("unknown field `iteration`, expected one of `objective`"), "{e}");
    }

    #[test]
    fn validation_names_the_key_and_flags_are_rendered_from_it() {
        let cases = [
            (
                PlanOptions { waypoints: 1, ..Default::default() },
                "waypoints",
                "must be at least 2 (start and goal), got 1",
            ),
            (PlanOptions { population: 1, ..Default::default() }, "population", "must be at least 2, got 1"),
            (
                PlanOptions { warm_start: 31, ..Default::default() },
                "warm_start",
                "seeds 31 members but the population has 30",
            ),
            (
                PlanOptions { line_noise: -1.0, ..Default::default() },
                "line_noise",
                "must be a non-negative number, got -1",
            ),
            (
                PlanOptions { margin: Some(f64::NAN), ..Default::default() },
                "margin",
                "must be a non-negative number, got NaN",
            ),
            (
                PlanOptions { grid_resolution: 0.0, ..Default::default() },
                "grid_resolution",
                "must be a positive number, got 0",
            ),
        ];
        for (o, key, message) in cases {
            let e = o.validate().unwrap_err();
            assert_eq!(e.to_string(), format!("{key}: {message}"));
            assert_eq!(e.describe(OptionNames::Flags), format!("--{}: {message}", key.replace('_', "-")));
        }
        assert_eq!(PlanOptions::default().validate(), Ok(()));
    }
}

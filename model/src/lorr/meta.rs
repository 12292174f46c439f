//! What a scenario keeps of the League of Robot Runners problem it was imported from (its
//! `[lorr]` table): how many ticks an action takes, the side of a robot's safety square, the
//! delay model, and where each robot's goal was taken from. A leaf module: the scenario's
//! types, reader and writer use it, and it uses nothing of theirs.

/// The `[lorr]` table of a scenario imported with `coati import lorr`.
#[derive(Clone, Debug, PartialEq)]
pub struct LorrInfo {
    /// Ticks one Forward or Rotate action takes (the problem's `agentCounter`).
    pub agent_counter: u32,
    /// Side of a robot's safety square, in cells (the problem's `agentSize`).
    pub agent_size: f64,
    /// Where each robot's goal comes from.
    pub goals: GoalSource,
    /// The problem's `delayConfig`, when it has one.
    pub delay: Option<DelayConfig>,
}

/// Where the goals of an imported LoRR problem come from. A LoRR run is lifelong (each
/// robot gets task after task), so a one-shot scenario must pick one goal per robot.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum GoalSource {
    /// The first errand of each robot's first task (the tasks file's line i for robot i,
    /// the next unused task where that cell is already an earlier robot's goal).
    FirstTask,
    /// Where each robot's replayed path ends in a LoRR output: a scenario to execute that
    /// output against, whose reports judge contacts and clearances, not arrivals.
    PathEnd,
}

impl GoalSource {
    pub const ALL: [GoalSource; 2] = [GoalSource::FirstTask, GoalSource::PathEnd];

    pub fn name(self) -> &'static str {
        match self {
            GoalSource::FirstTask => "first-task",
            GoalSource::PathEnd => "path-end",
        }
    }

    pub fn from_name(s: &str) -> Option<GoalSource> {
        GoalSource::ALL.into_iter().find(|g| g.name() == s)
    }
}

/// How often delays happen: the problem's `eventModel`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum EventModel {
    Bernoulli,
    Poisson,
}

/// How long a delay lasts: the problem's `durationModel`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum DurationModel {
    Uniform,
    Gaussian,
}

impl EventModel {
    pub fn name(self) -> &'static str {
        match self {
            EventModel::Bernoulli => "bernoulli",
            EventModel::Poisson => "poisson",
        }
    }

    pub fn from_name(s: &str) -> Option<EventModel> {
        [EventModel::Bernoulli, EventModel::Poisson].into_iter().find(|m| m.name() == s)
    }
}

impl DurationModel {
    pub fn name(self) -> &'static str {
        match self {
            DurationModel::Uniform => "uniform",
            DurationModel::Gaussian => "gaussian",
        }
    }

    pub fn from_name(s: &str) -> Option<DurationModel> {
        [DurationModel::Uniform, DurationModel::Gaussian].into_iter().find(|m| m.name() == s)
    }
}

/// The problem's `delayConfig`, as the kit names it (ticks for durations).
#[derive(Clone, Debug, PartialEq)]
pub struct DelayConfig {
    pub seed: u64,
    pub min_delay: u32,
    pub max_delay: u32,
    pub event_model: EventModel,
    /// Bernoulli: the probability that a robot not in a delay starts one at a tick;
    /// poisson: the mean number of delays a tick starts is `p_delay` times the robots.
    pub p_delay: f64,
    pub duration_model: DurationModel,
    /// Gaussian durations: the mean is `min_delay + (max_delay - min_delay) · ratio`.
    pub gauss_mean_ratio: Option<f64>,
    /// Gaussian durations: the deviation is `(max_delay - min_delay) · ratio`; draws are
    /// rounded and clamped to `[min_delay, max_delay]`.
    pub gauss_std_ratio: Option<f64>,
}

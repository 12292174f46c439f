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
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EventModel {
    Bernoulli,
    Poisson,
}

/// How long a delay lasts: the problem's `durationModel`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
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

/// The problem's `delayConfig`, as the kit names it (ticks for durations). A report records
/// it under the `[lorr.delay]` names (`coati robust --delay-from`).
///
/// What a delay is (the 2026 Start-Kit's delay generator): at every tick, each robot not
/// already in a delay may start one (bernoulli: each with probability `p_delay`; poisson: a
/// Poisson number of them with mean `p_delay` times the robots, at most the robots free,
/// picked uniformly); a delay of `d` ticks started at tick `k` makes the robot wait in ticks
/// `k` to `k + d - 1`, and it may start another at tick `k + d`.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DelayConfig {
    /// The kit's own seed (its generator's). coati's trials draw from their own seed.
    pub seed: u64,
    pub min_delay: u32,
    pub max_delay: u32,
    pub event_model: EventModel,
    /// Bernoulli: the probability that a robot not in a delay starts one at a tick;
    /// poisson: the mean number of delays a tick starts is `p_delay` times the robots.
    pub p_delay: f64,
    pub duration_model: DurationModel,
    /// Gaussian durations: the mean is `min_delay + (max_delay - min_delay) · ratio` (0.5
    /// when absent, the kit's default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauss_mean_ratio: Option<f64>,
    /// Gaussian durations: the deviation is `(max_delay - min_delay) · ratio` (0 when
    /// absent, the kit's default); draws are rounded (halves away from zero) and clamped
    /// to `[min_delay, max_delay]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauss_std_ratio: Option<f64>,
}

impl DelayConfig {
    /// The mean and deviation of gaussian durations, in ticks.
    pub fn gaussian(&self) -> (f64, f64) {
        let span = (self.max_delay - self.min_delay) as f64;
        (
            self.min_delay as f64 + span * self.gauss_mean_ratio.unwrap_or(0.5),
            span * self.gauss_std_ratio.unwrap_or(0.0),
        )
    }

    /// The model in a line, for people: `bernoulli p 0.0003 per robot per tick, gaussian
    /// durations of 5 to 12 ticks (mean 8.5, deviation 1.54)`.
    pub fn describe(&self) -> String {
        let events = match self.event_model {
            EventModel::Bernoulli => format!("bernoulli p {} per robot per tick", self.p_delay),
            EventModel::Poisson => format!("poisson, mean {} × robots delays per tick", self.p_delay),
        };
        let durations = match self.duration_model {
            DurationModel::Uniform => format!("uniform durations of {} to {} ticks", self.min_delay, self.max_delay),
            DurationModel::Gaussian => {
                let (mean, sd) = self.gaussian();
                format!(
                    "gaussian durations of {} to {} ticks (mean {}, deviation {})",
                    self.min_delay,
                    self.max_delay,
                    (mean * 100.0).round() / 100.0,
                    (sd * 100.0).round() / 100.0
                )
            }
        };
        format!("{events}, {durations}")
    }
}

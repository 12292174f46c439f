//! The noise of robust trials, defined once ([`NoiseOptions`]), and which trial a run is
//! ([`Trial`]). Drawing a trial's noise is the simulator's work; this is what a user
//! chooses and what a report records.

use super::OptionError;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// Which trial: the seed of the noise and the trial's index. The ideal run needs none.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Trial {
    pub seed: u64,
    pub index: u64,
}

/// Random stops: at every step each robot that is moving is stopped with `probability`,
/// for a whole number of steps drawn uniformly from `min..=max`. Written `P:MIN-MAX`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delay {
    pub probability: f64,
    pub min: u32,
    pub max: u32,
}

/// The longest stop a delay may ask for, steps: beyond it a run is a different question.
pub const MAX_DELAY_STEPS: u32 = 1_000_000;

impl FromStr for Delay {
    type Err = String;

    fn from_str(s: &str) -> Result<Delay, String> {
        let form = "write it P:MIN-MAX, e.g. 0.02:1-5 (probability per step, stop of MIN to MAX steps)";
        let (p, range) = s.split_once(':').ok_or_else(|| format!("{s:?} has no ':'; {form}"))?;
        let (min, max) = range.split_once('-').ok_or_else(|| format!("{s:?} has no MIN-MAX range; {form}"))?;
        let probability: f64 = p.trim().parse().map_err(|_| format!("probability {p:?} is not a number; {form}"))?;
        let steps =
            |x: &str| x.trim().parse::<u32>().map_err(|_| format!("{x:?} is not a whole number of steps; {form}"));
        let d = Delay { probability, min: steps(min)?, max: steps(max)? };
        d.check()?;
        Ok(d)
    }
}

impl Delay {
    pub(crate) fn check(&self) -> Result<(), String> {
        if !(self.probability.is_finite() && (0.0..=1.0).contains(&self.probability)) {
            return Err(format!("the probability must be between 0 and 1, got {}", self.probability));
        }
        if self.min == 0 || self.min > self.max || self.max > MAX_DELAY_STEPS {
            return Err(format!(
                "the stop must last 1 to {MAX_DELAY_STEPS} steps with MIN <= MAX, got {}-{}",
                self.min, self.max
            ));
        }
        Ok(())
    }
}

impl fmt::Display for Delay {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}-{}", self.probability, self.min, self.max)
    }
}

/// Dynamic obstacles off schedule: each starts up to `steps` early or late and moves at its
/// speed times a factor up to `1 ± speed` (both uniform). Written `T` or `T:F`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jitter {
    pub steps: f64,
    pub speed: f64,
}

impl FromStr for Jitter {
    type Err = String;

    fn from_str(s: &str) -> Result<Jitter, String> {
        let form = "write it T or T:F, e.g. 3:0.1 (up to 3 steps early or late, speed within ±10%)";
        let (t, f) = s.split_once(':').unwrap_or((s, "0"));
        let number = |x: &str| x.trim().parse::<f64>().map_err(|_| format!("{x:?} is not a number; {form}"));
        let j = Jitter { steps: number(t)?, speed: number(f)? };
        j.check()?;
        Ok(j)
    }
}

impl Jitter {
    pub(crate) fn check(&self) -> Result<(), String> {
        if !(self.steps.is_finite() && self.steps >= 0.0) {
            return Err(format!("the shift T must be a non-negative number of steps, got {}", self.steps));
        }
        if !(self.speed.is_finite() && (0.0..1.0).contains(&self.speed)) {
            return Err(format!("the speed factor F must be at least 0 and below 1, got {}", self.speed));
        }
        Ok(())
    }
}

impl fmt::Display for Jitter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.steps, self.speed)
    }
}

/// Serde for the `P:MIN-MAX` and `T:F` forms: the string a suite file and the command line
/// share (a jitter may also be a bare number of steps).
macro_rules! string_form {
    ($t:ty) => {
        impl Serialize for $t {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }

        impl<'de> Deserialize<'de> for $t {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<$t, D::Error> {
                #[derive(Deserialize)]
                #[serde(untagged)]
                enum Form {
                    Text(String),
                    Number(f64),
                }
                let text = match Form::deserialize(d)? {
                    Form::Text(s) => s,
                    Form::Number(x) => x.to_string(),
                };
                text.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}

string_form!(Delay);
string_form!(Jitter);

/// The noise of robust trials, each model off by default and drawn anew for every trial.
/// Defined once, like [`super::SimOptions`]: the command line (`--delay 0.02:1-5`) and
/// suite files (`delay = "0.02:1-5"`) read this struct.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(default, deny_unknown_fields)]
pub struct NoiseOptions {
    /// P:MIN-MAX: at every step each moving robot stops with probability P for MIN to MAX
    /// whole steps (uniform). Its reference waits: it brakes at 0.8 × max_accel, stands
    /// for the drawn number of steps, then goes on from where it stopped.
    #[cfg_attr(feature = "cli", arg(long, value_name = "P:MIN-MAX"))]
    pub delay: Option<Delay>,
    /// SIGMA: Gaussian noise on the velocity the controller commands, per axis and redrawn
    /// every step, of standard deviation SIGMA × max_speed (map units per step; the robot
    /// still keeps to max_speed and max_accel). 0: off.
    #[cfg_attr(feature = "cli", arg(long, value_name = "SIGMA", default_value_t = 0.0))]
    pub actuation_noise: f64,
    /// T[:F]: every dynamic obstacle starts up to T steps early or late and moves at its
    /// speed times up to 1 ± F (both uniform).
    #[cfg_attr(feature = "cli", arg(long, value_name = "T[:F]"))]
    pub obstacle_jitter: Option<Jitter>,
    /// R: robots start up to R map units from their start (uniform in the disk), never
    /// touching anything. 0: off.
    #[cfg_attr(feature = "cli", arg(long, value_name = "R", default_value_t = 0.0))]
    pub start_noise: f64,
    /// FILE: delays drawn as a League of Robot Runners problem's delayConfig says (its
    /// problem JSON, or a scenario imported from one, which keeps it as [lorr.delay]): at
    /// every tick (a solver step of the plan) each robot not in a delay starts one
    /// (bernoulli or poisson events) of a drawn number of ticks (uniform or gaussian,
    /// within minDelay-maxDelay); while in it, its reference does not advance where the
    /// plan moves it.
    #[cfg_attr(feature = "cli", arg(long, value_name = "FILE"))]
    pub delay_from: Option<String>,
    /// The delay model read from `delay_from`, filled in by whoever reads files (the
    /// binary); never read from or written to a suite or report under this key (a robust
    /// report's header records it as `lorr_delay`).
    #[cfg_attr(feature = "cli", arg(skip))]
    #[serde(skip)]
    pub lorr_delay: Option<crate::lorr::DelayConfig>,
}

impl NoiseOptions {
    /// Checks every model under its key.
    pub fn validate(&self) -> Result<(), OptionError> {
        if let Some(d) = &self.delay {
            d.check().map_err(|m| OptionError::new("delay", m))?;
        }
        if let Some(j) = &self.obstacle_jitter {
            j.check().map_err(|m| OptionError::new("obstacle_jitter", m))?;
        }
        if !(self.actuation_noise.is_finite() && self.actuation_noise >= 0.0) {
            return Err(OptionError::new(
                "actuation_noise",
                format!("must be a non-negative number (a fraction of max_speed), got {}", self.actuation_noise),
            ));
        }
        if self.delay_from.as_deref().is_some_and(|f| f.trim().is_empty()) {
            return Err(OptionError::new(
                "delay_from",
                "is empty; give a LoRR problem file (or a scenario imported from one)",
            ));
        }
        if !(self.start_noise.is_finite() && self.start_noise >= 0.0) {
            return Err(OptionError::new(
                "start_noise",
                format!("must be a non-negative number of map units, got {}", self.start_noise),
            ));
        }
        Ok(())
    }

    /// Whether any model is on: without one, every trial is the ideal run.
    pub fn any(&self) -> bool {
        self.delay.is_some_and(|d| d.probability > 0.0)
            || self.actuation_noise > 0.0
            || self.obstacle_jitter.is_some_and(|j| j.steps > 0.0 || j.speed > 0.0)
            || self.start_noise > 0.0
            || self.delay_from.is_some()
            || self.lorr_delay.is_some_and(|d| d.p_delay > 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_string_forms_read_and_write_back() {
        let d: Delay = "0.02:1-5".parse().unwrap();
        assert_eq!(d, Delay { probability: 0.02, min: 1, max: 5 });
        assert_eq!(d.to_string(), "0.02:1-5");
        let j: Jitter = "3:0.1".parse().unwrap();
        assert_eq!((j.steps, j.speed), (3.0, 0.1));
        assert_eq!("2.5".parse::<Jitter>().unwrap(), Jitter { steps: 2.5, speed: 0.0 });
        let o: NoiseOptions = toml::from_str("delay = \"0.05:2-2\"\nobstacle_jitter = 4\nstart_noise = 0.3\n").unwrap();
        assert_eq!(o.delay, Some(Delay { probability: 0.05, min: 2, max: 2 }));
        assert_eq!(o.obstacle_jitter, Some(Jitter { steps: 4.0, speed: 0.0 }));
        assert!(serde_json::to_string(&o).unwrap().contains("\"delay\":\"0.05:2-2\""));
        assert!(!NoiseOptions::default().any());
        assert!(o.any());
    }

    #[test]
    fn bad_forms_and_values_say_what_to_write() {
        let cases = [
            ("0.02", "\"0.02\" has no ':'; write it P:MIN-MAX, e.g. 0.02:1-5"),
            ("0.02:5", "\"0.02:5\" has no MIN-MAX range"),
            ("x:1-5", "probability \"x\" is not a number"),
            ("0.02:1-y", "\"y\" is not a whole number of steps"),
            ("1.5:1-5", "the probability must be between 0 and 1, got 1.5"),
            ("0.1:5-1", "the stop must last 1 to 1000000 steps with MIN <= MAX, got 5-1"),
            ("0.1:0-3", "the stop must last 1 to 1000000 steps with MIN <= MAX, got 0-3"),
        ];
        for (text, message) in cases {
            let e = text.parse::<Delay>().unwrap_err();
            assert!(e.starts_with(message), "{text}: {e}");
        }
        assert!("-1".parse::<Jitter>().unwrap_err().starts_with("the shift T must be a non-negative number"));
        assert!("2:1".parse::<Jitter>().unwrap_err().starts_with("the speed factor F must be at least 0 and below 1"));
        let e = NoiseOptions { actuation_noise: -0.1, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "actuation_noise: must be a non-negative number (a fraction of max_speed), got -0.1");
        let e = NoiseOptions { start_noise: f64::NAN, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "start_noise: must be a non-negative number of map units, got NaN");
        let e = NoiseOptions { delay: Some(Delay { probability: 2.0, min: 1, max: 1 }), ..Default::default() }
            .validate()
            .unwrap_err();
        assert_eq!(e.to_string(), "delay: the probability must be between 0 and 1, got 2");
        let e = toml::from_str::<NoiseOptions>("delay = \"0.1:3-1\"\n").unwrap_err();
        assert!(e.to_string().contains("the stop must last 1 to 1000000 steps with MIN <= MAX, got 3-1"), "{e}");
    }
}

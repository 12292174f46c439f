//! Robust trials: one plan executed many times under delays and noise, each trial reduced
//! to its [`TrialOutcome`] and the batch to a `coati-robust/1` [`RobustReport`].

use crate::run::Inputs;
use coati_model::options::Delay;
use coati_model::{Control, NoiseOptions, Plan, Policy, SimOptions, Trial};
use coati_sim::{Execution, SimError};
use coati_validate::report::digest;
use coati_validate::robust::{IdealRun, RobustHeader, RobustReport, Share, TrialOutcome};
use rayon::prelude::*;

/// What a batch is asked: the noise's seed, how many trials, the share of trials with a
/// contact it may have and still pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Batch {
    pub seed: u64,
    pub trials: u64,
    pub max_risk: f64,
}

/// The header of a batch of `exec`: the inputs, the options, the noise and the ideal run
/// (executed here).
pub fn header(
    exec: &Execution,
    plan: &Plan,
    plan_bytes: &[u8],
    batch: Batch,
    control: &Control,
) -> Result<RobustHeader, SimError> {
    let ideal = exec.run_ideal(&mut [], control)?;
    let mut header = RobustHeader::new(exec.scenario(), plan, digest(plan_bytes), exec.options());
    header.noise = exec.noise().clone();
    header.lorr_delay = exec.noise().lorr_delay;
    header.seed = batch.seed;
    header.trials = batch.trials;
    header.max_risk = batch.max_risk;
    header.ideal = IdealRun::new(&ideal);
    Ok(header)
}

/// Trials `indices` of `exec` with the noise of `seed`, in parallel, their outcomes in the
/// order of `indices` whatever the threads.
pub fn trials(exec: &Execution, seed: u64, indices: &[u64], control: &Control) -> Result<Vec<TrialOutcome>, SimError> {
    indices
        .par_iter()
        .map(|&k| {
            let s = exec.run(Trial { seed, index: k }, &mut [], control)?;
            Ok(TrialOutcome::new(k, &s))
        })
        .collect()
}

/// Every trial of a batch, summarised: the robust report of `coati robust` (without
/// shards) and of a suite entry with `trials`.
pub fn report(inputs: Inputs, batch: Batch, control: &Control) -> Result<RobustReport, SimError> {
    let exec = Execution::new(inputs.scenario, inputs.plan, inputs.sim, inputs.noise)?;
    let header = header(&exec, inputs.plan, inputs.plan_bytes, batch, control)?;
    let indices: Vec<u64> = (0..batch.trials).collect();
    Ok(RobustReport::summarise(header, &trials(&exec, batch.seed, &indices, control)?))
}

/// One line of [`delay_sweep`]: a policy and the share of trials with a contact at each
/// delay probability.
pub type Series = (Policy, Vec<(f64, Share)>);

/// The batch again at delay probabilities 0, P/4, P/2, 3P/4 and P of `delay`, under both
/// policies: how the risk grows with the delays. `done`, the report of the batch already
/// run at P under `inputs.sim.policy`, is reused for that point.
pub fn delay_sweep(
    inputs: Inputs,
    delay: Delay,
    batch: Batch,
    done: &RobustReport,
    control: &Control,
) -> Result<Vec<Series>, SimError> {
    let mut series = Vec::new();
    for policy in [Policy::Time, Policy::Adg] {
        let sim = SimOptions { policy, ..*inputs.sim };
        let mut points = Vec::new();
        for step in 0..=4 {
            let p = delay.probability * step as f64 / 4.0;
            if step == 4 && policy == inputs.sim.policy {
                points.push((p, done.contact));
                continue;
            }
            let noise = NoiseOptions { delay: Some(Delay { probability: p, ..delay }), ..inputs.noise.clone() };
            let at = Inputs { sim: &sim, noise: &noise, ..inputs };
            points.push((p, report(at, batch, control)?.contact));
        }
        series.push((policy, points));
    }
    Ok(series)
}

//! One person's stream of tasks: MIGU's accuracy with and without learning their pointing
//! bias online (see [`crate::bias`]).
//!
//! The scenarios are taken in name order as the tasks of one person. Each is grounded twice:
//! by the method, and with the bias learned so far taken out of the pointing. Accuracy is
//! the belief's, before any question, as in [`super::evaluate`]. The learner then hears
//! what a robot would: its question answered truthfully, and, when the candidate it goes on
//! to execute is the one meant, the person accepting the result. Only an accepted goal
//! updates the bias (a rejected one says what was not meant, not where the finger went).

use super::{calibration, load_scenario, ranked_hits, scenario_folders, scored};
use crate::bias::PointingBias;
use crate::errors::Result;
use crate::likelihood::GestureNoise;
use crate::pipeline::{Settings, ground};
use std::path::Path;

/// One task of the stream.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StreamTask {
    /// Whether the method's belief ranks the target first (ties as a share).
    pub hit_without: f64,
    /// Whether the belief with the learned bias taken out does.
    pub hit_with: f64,
    /// The target's negative log-likelihood, without and with.
    pub nll: [f64; 2],
    /// The Brier score, without and with.
    pub brier: [f64; 2],
    /// Whether the task's accepted goal updated the bias.
    pub learned: bool,
    /// The learned bias after the task, `(side, up)` (degrees).
    pub bias_deg: [f64; 2],
    /// Its standard deviation per angle (degrees).
    pub sd_deg: [f64; 2],
}

/// The stream's result.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StreamResult {
    /// Tasks in the stream.
    pub tasks: usize,
    /// Accuracy over the stream without learning.
    pub accuracy_without: f64,
    /// Accuracy over the stream with the bias learned as it goes.
    pub accuracy_with: f64,
    /// Accuracy over the second half of the stream, without and with.
    pub second_half: [f64; 2],
    /// Mean negative log-likelihood of the target, without and with.
    pub nll: [f64; 2],
    /// Mean Brier score, without and with.
    pub brier: [f64; 2],
    /// The bias learned by the end.
    pub bias: PointingBias,
    /// Every task, in order: the learning curve.
    pub curve: Vec<StreamTask>,
}

/// Runs the stream over the scenario folders under `dir`, from `prior`.
pub fn stream(dir: &Path, noise: &GestureNoise, prior: PointingBias) -> Result<StreamResult> {
    let folders = scenario_folders(dir)?;
    let plain = Settings {
        noise: *noise,
        ..Settings::default()
    };
    let mut bias = prior;
    let mut curve = Vec::with_capacity(folders.len());
    for f in &folders {
        let (obs, truth) = load_scenario(f)?;
        let attrs = |i: usize| obs.vlm.candidates.get(i).map(|c| &c.attributes);
        let mut truthful = |_: usize, q: &crate::decision::Query| {
            Some(attrs(truth.target).and_then(|a| a.get(&q.attribute)) == Some(&q.value))
        };
        let without = scored(
            f,
            ground(&obs, &plain, &mut crate::ScriptedAnswers::default()),
        )?;
        let learning = Settings {
            bias: Some(bias),
            ..plain
        };
        let with = scored(f, ground(&obs, &learning, &mut truthful))?;
        let k = with.references.len() - 1;
        let hit = |g: &crate::Grounding| ranked_hits(&g.target().belief.hypotheses, truth.target).0;
        let scores =
            |g: &crate::Grounding| calibration(&g.target().belief.hypotheses, truth.target);
        let (a, b) = (scores(&without), scores(&with));
        let accepted = with.target().chosen == Some(truth.target);
        let learned = accepted
            && with
                .confirmed(k, truth.target)
                .is_some_and(|(p, aim)| bias.observe(&p, &aim, noise, &obs.camera.up()));
        curve.push(StreamTask {
            hit_without: hit(&without),
            hit_with: hit(&with),
            nll: [a.0, b.0],
            brier: [a.1, b.1],
            learned,
            bias_deg: bias.mean_deg(),
            sd_deg: bias.sd_deg(),
        });
    }
    let mean = |xs: &[StreamTask], f: fn(&StreamTask) -> f64| {
        xs.iter().map(f).sum::<f64>() / xs.len().max(1) as f64
    };
    let half = &curve[curve.len() / 2..];
    Ok(StreamResult {
        tasks: curve.len(),
        accuracy_without: mean(&curve, |t| t.hit_without),
        accuracy_with: mean(&curve, |t| t.hit_with),
        second_half: [mean(half, |t| t.hit_without), mean(half, |t| t.hit_with)],
        nll: [mean(&curve, |t| t.nll[0]), mean(&curve, |t| t.nll[1])],
        brier: [mean(&curve, |t| t.brier[0]), mean(&curve, |t| t.brier[1])],
        bias,
        curve,
    })
}

/// The stream as text: the totals, then the curve every tenth task (accuracy so far,
/// without and with, and the bias learned).
pub fn stream_table(r: &StreamResult) -> String {
    let mut out = format!(
        "{} tasks by one person: accuracy {:.1}% without learning the bias, {:.1}% with \
         (second half {:.1}% and {:.1}%; NLL {:.2} and {:.2}, Brier {:.2} and {:.2}); bias \
         learned from {} accepted goals: side {:+.2}°, up {:+.2}° (sd {:.2}°, {:.2}°)\n",
        r.tasks,
        100.0 * r.accuracy_without,
        100.0 * r.accuracy_with,
        100.0 * r.second_half[0],
        100.0 * r.second_half[1],
        r.nll[0],
        r.nll[1],
        r.brier[0],
        r.brier[1],
        r.bias.updates,
        r.bias.mean_deg()[0],
        r.bias.mean_deg()[1],
        r.bias.sd_deg()[0],
        r.bias.sd_deg()[1],
    );
    out.push_str(&format!(
        "{:>6} {:>10} {:>10} {:>9} {:>9}\n",
        "tasks", "without", "with", "side °", "up °"
    ));
    let (mut a, mut b) = (0.0, 0.0);
    for (i, t) in r.curve.iter().enumerate() {
        a += t.hit_without;
        b += t.hit_with;
        let n = i + 1;
        if n % 10 == 0 || n == r.curve.len() {
            out.push_str(&format!(
                "{n:>6} {:>9.1}% {:>9.1}% {:>+9.2} {:>+9.2}\n",
                100.0 * a / n as f64,
                100.0 * b / n as f64,
                t.bias_deg[0],
                t.bias_deg[1]
            ));
        }
    }
    out
}

//! The grounding benchmark: MIGU and every ablation variant on a folder of scenarios, with
//! accuracy, top-2 accuracy, scaled 2D deviation, negative log-likelihood and Brier score.

use crate::baselines::GestureModel;
use crate::errors::{GroundingError, Result};
use crate::generate::Truth;
use crate::likelihood::GestureNoise;
use crate::observation::Observation;
use crate::pipeline::{ScriptedAnswers, Settings, ground};
use std::collections::BTreeMap;
use std::path::Path;

pub mod stream;

/// Beliefs below this count as this much in the NLL, so one confident miss stays finite.
const MIN_PROBABILITY: f64 = 1e-6;

/// The variants of the ablation table, by name, with the geometric model at `noise`.
pub fn variants(noise: &GestureNoise) -> Vec<(&'static str, Settings)> {
    let s = Settings {
        noise: *noise,
        ..Settings::default()
    };
    vec![
        (
            "w/o semantics",
            Settings {
                uniform_semantics: true,
                ..s
            },
        ),
        (
            "w/o geometry",
            Settings {
                model: Some(GestureModel::Uniform),
                ..s
            },
        ),
        (
            "geo -> ray-distance",
            Settings {
                model: Some(GestureModel::RayDistance { sigma: 0.1 }),
                ..s
            },
        ),
        (
            "geo -> ray-angle",
            Settings {
                model: Some(GestureModel::RayAngle { sigma: 1.0 }),
                ..s
            },
        ),
        (
            "geo -> distance-threshold",
            Settings {
                model: Some(GestureModel::DistanceThreshold { radius: 0.2 }),
                ..s
            },
        ),
        (
            "sem -> VLM+detector",
            Settings {
                boxes_only: true,
                ..s
            },
        ),
        ("migu", s),
    ]
}

/// Averages of the metrics for one variant.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Share of scenarios whose most likely candidate is the target.
    pub accuracy: f64,
    /// Share whose target is among the two most likely.
    pub top2: f64,
    /// Image distance from the predicted to the true target point, over the image diagonal.
    pub deviation: f64,
    /// Mean -ln b(target), with b floored at 1e-6.
    pub nll: f64,
    /// Mean Σ_h (b(h) - [h = target])².
    pub brier: f64,
}

/// The benchmark's results: metrics by variant, over all scenarios and by kind of scenario.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct BenchResult {
    /// Number of scenarios.
    pub scenarios: usize,
    /// Metrics by variant, over every scenario.
    pub variants: BTreeMap<String, Metrics>,
    /// Scenarios of each kind (`semantic`, `geometric`, `both`, `region`; `tabletop`, `room`).
    pub counts: BTreeMap<String, usize>,
    /// Metrics by kind of scenario, then by variant.
    pub by_kind: BTreeMap<String, BTreeMap<String, Metrics>>,
    /// Scenarios whose pointing gesture could not be read, by why (see
    /// [`crate::pointing::unread_kind`]): every variant scores them on semantics alone.
    pub unread: BTreeMap<String, usize>,
    /// Scenarios whose pointing the self-check flagged (and repaired or partly dropped; see
    /// [`crate::pointing::plausible`]).
    pub flagged: usize,
}

/// Runs every variant on every scenario folder under `dir` (those with observation.json
/// and truth.json): metrics by variant, over all scenarios and by ambiguity and range.
pub fn evaluate(dir: &Path, noise: &GestureNoise) -> Result<BenchResult> {
    let folders = scenario_folders(dir)?;
    let mut result = BenchResult {
        scenarios: folders.len(),
        ..Default::default()
    };
    for f in &folders {
        let (obs, truth) = load_scenario(f)?;
        let cam = &obs.camera;
        let project = |p: &[f64; 3]| {
            let c = cam.pose().inverse() * nalgebra::Point3::from(*p);
            (c.x / c.z * cam.fx + cam.cx, c.y / c.z * cam.fy + cam.cy)
        };
        let diagonal = (cam.width as f64).hypot(cam.height as f64);
        let kinds = [truth.ambiguity.clone(), truth.range.clone()];
        for k in &kinds {
            *result.counts.entry(k.clone()).or_default() += 1;
        }
        for (name, settings) in variants(noise) {
            let g = scored(f, ground(&obs, &settings, &mut ScriptedAnswers::default()))?;
            if name == "migu" {
                if let Some(why) = &g.target().gesture_unread {
                    *result
                        .unread
                        .entry(crate::pointing::unread_kind(why).to_string())
                        .or_default() += 1;
                }
                result.flagged += usize::from(!g.gesture_flags.is_empty());
            }
            let b = &g.target().belief.hypotheses;
            let mut order: Vec<usize> = (0..b.len()).collect();
            order.sort_by(|&x, &y| b[y].total_cmp(&b[x]).then(x.cmp(&y)));
            let (accuracy, top2) = ranked_hits(b, truth.target);
            let (nll, brier) = calibration(b, truth.target);
            let mut one = Metrics {
                accuracy,
                top2,
                nll,
                brier,
                deviation: 0.0,
            };
            let predicted = g.target().belief.best_point[order[0]]
                .map(|i| g.points[i].coords.into())
                .unwrap_or(truth.point);
            let (pu, pv) = project(&predicted);
            let (tu, tv) = project(&truth.point);
            one.deviation = (pu - tu).hypot(pv - tv) / diagonal;
            result
                .variants
                .entry(name.to_string())
                .or_default()
                .add(&one);
            for k in &kinds {
                result
                    .by_kind
                    .entry(k.clone())
                    .or_default()
                    .entry(name.to_string())
                    .or_default()
                    .add(&one);
            }
        }
    }
    let n = folders.len() as f64;
    for m in result.variants.values_mut() {
        m.scale(1.0 / n);
    }
    for (kind, by_variant) in &mut result.by_kind {
        let n = result.counts[kind] as f64;
        for m in by_variant.values_mut() {
            m.scale(1.0 / n);
        }
    }
    Ok(result)
}

/// The scenario folders under `dir` (those with observation.json and truth.json), in name
/// order.
pub(crate) fn scenario_folders(dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    let mut folders: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| GroundingError::Io {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("observation.json").is_file() && p.join("truth.json").is_file())
        .collect();
    folders.sort();
    if folders.is_empty() {
        return Err(GroundingError::Io {
            path: dir.display().to_string(),
            message: "no scenarios (folders with observation.json and truth.json)".into(),
        });
    }
    Ok(folders)
}

/// A scenario folder's observation and truth.
pub(crate) fn load_scenario(f: &Path) -> Result<(Observation, Truth)> {
    let obs = Observation::load(&f.join("observation.json"))?;
    let tpath = f.join("truth.json");
    let text = std::fs::read_to_string(&tpath).map_err(|e| GroundingError::Io {
        path: tpath.display().to_string(),
        message: e.to_string(),
    })?;
    let truth: Truth = serde_json::from_str(&text).map_err(|e| GroundingError::Input {
        file: tpath.display().to_string(),
        path: String::new(),
        message: e.to_string(),
    })?;
    Ok((obs, truth))
}

/// A scenario's grounding, with a reference to score: an error naming the scenario when
/// grounding failed or refused the instruction before grounding any reference.
pub(crate) fn scored(f: &Path, g: Result<crate::Grounding>) -> Result<crate::Grounding> {
    let at = |message: String| GroundingError::Io {
        path: f.display().to_string(),
        message,
    };
    let g = g.map_err(|e| at(e.to_string()))?;
    if g.references.is_empty() {
        return Err(at(format!(
            "the instruction is refused before any reference is grounded, so there is no belief \
             to score: {}",
            g.refused.as_deref().unwrap_or("no reason given")
        )));
    }
    Ok(g)
}

/// The negative log-likelihood of the target under belief `b` (floored at
/// [`MIN_PROBABILITY`]) and the Brier score.
pub(crate) fn calibration(b: &[f64], target: usize) -> (f64, f64) {
    let nll = -b
        .get(target)
        .copied()
        .unwrap_or(0.0)
        .max(MIN_PROBABILITY)
        .ln();
    let brier = b
        .iter()
        .enumerate()
        .map(|(h, p)| (p - f64::from(u8::from(h == target))).powi(2))
        .sum();
    (nll, brier)
}

/// Top-1 and top-2 hits of the target under belief `b`, counting ties at a cut as a
/// share: a target tied with two others for first scores 1/3, not whatever the order of
/// the candidate list makes of it.
fn ranked_hits(b: &[f64], target: usize) -> (f64, f64) {
    let Some(&p) = b.get(target) else {
        return (0.0, 0.0);
    };
    let above = b.iter().filter(|&&q| q > p).count();
    let tied = b.iter().filter(|&&q| q == p).count(); // includes the target
    // The target's rank is uniform over above+1 ..= above+tied.
    let within = |k: usize| (k.saturating_sub(above)).min(tied) as f64 / tied as f64;
    (within(1), within(2))
}

impl Metrics {
    fn add(&mut self, o: &Metrics) {
        self.accuracy += o.accuracy;
        self.top2 += o.top2;
        self.deviation += o.deviation;
        self.nll += o.nll;
        self.brier += o.brier;
    }

    fn scale(&mut self, k: f64) {
        self.accuracy *= k;
        self.top2 *= k;
        self.deviation *= k;
        self.nll *= k;
        self.brier *= k;
    }
}

/// Accuracy and Brier score of each variant by kind of scenario, one row per variant.
pub fn kind_table(r: &BenchResult) -> String {
    let kinds: Vec<&String> = r.by_kind.keys().collect();
    let mut s = format!("{:<28}", "Acc. / Brier by kind");
    for k in &kinds {
        s += &format!("{:>16}", format!("{k} ({})", r.counts[*k]));
    }
    s += "\n";
    for (n, _) in variants(&GestureNoise::default()) {
        let label = if n == "migu" { "MIGU (full)" } else { n };
        s += &format!("{label:<28}");
        for k in &kinds {
            match r.by_kind[*k].get(n) {
                Some(m) => s += &format!("{:>10.0}% {:>4.2}", m.accuracy * 100.0, m.brier),
                None => s += &format!("{:>16}", "-"),
            }
        }
        s += "\n";
    }
    s
}

/// The table in the layout of the paper's ablation table, MIGU last.
pub fn table(results: &BTreeMap<String, Metrics>) -> String {
    let mut s = format!(
        "{:<28}{:>8}{:>8}{:>11}{:>8}{:>8}\n",
        "Variant", "Acc.", "Top-2", "Deviation", "NLL", "Brier"
    );
    let names: Vec<&str> = variants(&GestureNoise::default())
        .iter()
        .map(|(n, _)| *n)
        .collect();
    for n in names {
        if let Some(m) = results.get(n) {
            let label = if n == "migu" { "MIGU (full)" } else { n };
            s += &format!(
                "{:<28}{:>7.0}%{:>7.0}%{:>11.4}{:>8.2}{:>8.2}\n",
                label,
                m.accuracy * 100.0,
                m.top2 * 100.0,
                m.deviation,
                m.nll,
                m.brier
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::ranked_hits;

    #[test]
    fn ties_share_the_hit() {
        assert_eq!(ranked_hits(&[0.2, 0.5, 0.3], 1), (1.0, 1.0));
        assert_eq!(ranked_hits(&[0.2, 0.5, 0.3], 0), (0.0, 0.0));
        assert_eq!(ranked_hits(&[0.2, 0.5, 0.3], 2), (0.0, 1.0));
        // Three tied for first: a third at top-1, two thirds at top-2, whatever the order.
        let third = 1.0 / 3.0;
        for t in 0..3 {
            let (a, b) = ranked_hits(&[third, third, third], t);
            assert!((a - third).abs() < 1e-12 && (b - 2.0 * third).abs() < 1e-12);
        }
        // Tied for second behind a leader.
        assert_eq!(ranked_hits(&[0.5, 0.25, 0.25], 2), (0.0, 0.5));
    }
}

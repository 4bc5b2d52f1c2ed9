//! Semantic prior and fusion, equations (10)-(12): each hypothesis spreads its confidence
//! over the 3D points of its mask; the fused score of a point is its gesture likelihood
//! times that prior; a hypothesis scores its best point (max pooling); normalising gives
//! the belief. All in the log domain, so that far-off points cannot underflow.

use crate::baselines::{GestureModel, ray_log_score};
use crate::likelihood::{GestureNoise, Pointing};
use nalgebra::Point3;
use rayon::prelude::*;

/// A candidate from the vision-language model, resolved to scene points.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Its label.
    pub label: String,
    /// Confidence c_h in [0, 1].
    pub confidence: f64,
    /// Indices of the scene points inside its mask, X_h.
    pub points: Vec<usize>,
}

/// Whether the semantic prior is used (the modality ablation removes it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Semantics {
    /// c_h as given.
    Confidence,
    /// Every candidate equally confident.
    Uniform,
}

/// The fused belief.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Belief {
    /// b(h), in candidate order.
    pub hypotheses: Vec<f64>,
    /// For each candidate, the point attaining its max (the grounded point of a region);
    /// ties go to the lowest point index. `None` for an empty mask.
    pub best_point: Vec<Option<usize>>,
    /// The spatial belief over the scene points in any mask, as (index, probability),
    /// proportional to the sum over hypotheses of the fused scores.
    pub points: Vec<(usize, f64)>,
}

fn log_sum_exp(xs: impl Iterator<Item = f64> + Clone) -> f64 {
    let m = xs.clone().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + xs.map(|x| (x - m).exp()).sum::<f64>().ln()
}

/// log p(g_obs | x) under a gesture model; without a pointing, every point scores zero.
pub fn gesture_log_score(
    model: &GestureModel,
    pointing: Option<&Pointing>,
    noise: &GestureNoise,
    x: &Point3<f64>,
) -> f64 {
    match (model, pointing) {
        (_, None) | (GestureModel::Uniform, _) => 0.0,
        (GestureModel::Geometric, Some(p)) => p.log_likelihood(x, noise),
        (other, Some(p)) => ray_log_score(other, p, x),
    }
}

/// Fuses the gesture with the candidates over `points`. With no evidence at all (every
/// score zero), the belief is uniform over candidates with points.
pub fn fuse(
    points: &[Point3<f64>],
    candidates: &[Candidate],
    pointing: Option<&Pointing>,
    model: &GestureModel,
    noise: &GestureNoise,
    semantics: Semantics,
) -> Belief {
    // Gesture scores once per point used by any candidate, in parallel: a frame's masks
    // hold tens of thousands of pixels, and each score depends on its point alone.
    let mut used = vec![false; points.len()];
    for c in candidates {
        for &i in c.points.iter().filter(|&&i| i < points.len()) {
            used[i] = true;
        }
    }
    let score: Vec<f64> = points
        .par_iter()
        .zip(&used)
        .with_min_len(1024)
        .map(|(x, &u)| {
            if u {
                gesture_log_score(model, pointing, noise, x)
            } else {
                f64::NAN
            }
        })
        .collect();
    let log_c = |c: &Candidate| match semantics {
        Semantics::Confidence => c.confidence.max(0.0).ln(),
        Semantics::Uniform => 0.0,
    };
    let mut best_point = Vec::with_capacity(candidates.len());
    let mut tilde = Vec::with_capacity(candidates.len());
    for c in candidates {
        let mut best: Option<(f64, usize)> = None;
        for &i in c.points.iter().filter(|&&i| i < points.len()) {
            let s = score[i];
            if best.is_none_or(|(b, bi)| s > b || (s == b && i < bi)) {
                best = Some((s, i));
            }
        }
        best_point.push(best.map(|(_, i)| i));
        tilde.push(best.map_or(f64::NEG_INFINITY, |(s, _)| s + log_c(c)));
    }
    let z = log_sum_exp(tilde.iter().copied());
    let with_points = best_point.iter().filter(|b| b.is_some()).count().max(1) as f64;
    let hypotheses = if z == f64::NEG_INFINITY {
        best_point
            .iter()
            .map(|b| if b.is_some() { 1.0 / with_points } else { 0.0 })
            .collect()
    } else {
        tilde.iter().map(|t| (t - z).exp()).collect()
    };
    // Spatial belief: sum over hypotheses of the fused scores at each point (log domain).
    let mut acc = vec![f64::NAN; points.len()];
    for c in candidates {
        let lc = log_c(c);
        for &i in c.points.iter().filter(|&&i| i < points.len()) {
            let x = score[i] + lc;
            acc[i] = if acc[i].is_nan() {
                x
            } else {
                let m = acc[i].max(x);
                if m == f64::NEG_INFINITY {
                    m
                } else {
                    m + ((acc[i] - m).exp() + (x - m).exp()).ln()
                }
            };
        }
    }
    // Normalised with one exponential per point: weights against the largest, then shares.
    let top = acc
        .iter()
        .filter(|l| !l.is_nan())
        .fold(f64::NEG_INFINITY, |m, &l| m.max(l));
    let mut points: Vec<(usize, f64)> = acc
        .iter()
        .enumerate()
        .filter(|(_, l)| !l.is_nan())
        .map(|(i, &l)| {
            (
                i,
                if top == f64::NEG_INFINITY {
                    1.0
                } else {
                    (l - top).exp()
                },
            )
        })
        .collect();
    let total: f64 = points.iter().map(|(_, w)| w).sum();
    points.iter_mut().for_each(|(_, w)| *w /= total);
    Belief {
        hypotheses,
        best_point,
        points,
    }
}

//! The alternatives to the geometric model in the method's ablation: likelihoods that use
//! only the pointing ray from the fingertip.

use crate::likelihood::Pointing;
use nalgebra::Point3;

/// How a point is scored against the pointing gesture.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", tag = "model")]
pub enum GestureModel {
    /// The method: eye-finger geometry with viewing and depth noise (equations 1-9).
    Geometric,
    /// Gaussian in the distance of the point to the pointing ray (σ in metres).
    RayDistance {
        /// Standard deviation (m).
        sigma: f64,
    },
    /// Gaussian in the angle between the ray and the direction to the point (σ in radians).
    RayAngle {
        /// Standard deviation (rad); the ablation uses 1 rad.
        sigma: f64,
    },
    /// Uniform within a distance of the ray, zero beyond.
    DistanceThreshold {
        /// The threshold (m); the ablation uses 0.2 m.
        radius: f64,
    },
    /// No geometry: every point equally likely.
    Uniform,
}

/// log-score of `x` under a ray-based model (not the geometric one).
pub fn ray_log_score(model: &GestureModel, p: &Pointing, x: &Point3<f64>) -> f64 {
    let v = x - p.fingertip;
    let along = v.dot(&p.direction);
    // Distance to the ray (behind the fingertip: to the fingertip itself).
    let dist = if along > 0.0 {
        (v - p.direction.into_inner() * along).norm()
    } else {
        v.norm()
    };
    match *model {
        GestureModel::RayDistance { sigma } => -0.5 * (dist / sigma).powi(2),
        GestureModel::RayAngle { sigma } => {
            let n = v.norm();
            let angle = if n > 0.0 {
                (along / n).clamp(-1.0, 1.0).acos()
            } else {
                0.0
            };
            -0.5 * (angle / sigma).powi(2)
        }
        GestureModel::DistanceThreshold { radius } => {
            if along > 0.0 && dist <= radius {
                0.0
            } else {
                f64::NEG_INFINITY
            }
        }
        GestureModel::Uniform | GestureModel::Geometric => 0.0,
    }
}

//! A read pointing checked against the body that made it. Depth windows that slip off a thin
//! finger put the fingertip on the wall behind it; a finger seen end-on gives a direction the
//! four landmarks cannot fix. Such a reading is flagged, and it falls back: a fingertip no
//! hand or arm could hold drops the keyframe, and a direction no eye-aligned pointing makes
//! is replaced by the line from the eye through the fingertip, with a wide covariance.

use crate::likelihood::Pointing;
use nalgebra::{Matrix3, Point3, Unit, Vector3};

/// Farthest an outstretched arm holds the fingertip from the eye (m): about 0.75 m for a
/// tall adult, with a margin for the eye's estimate.
pub const ARM_REACH_M: f64 = 1.0;
/// Farthest the index fingertip lies from the wrist (m): about 0.2 m for an adult hand.
pub const HAND_LENGTH_M: f64 = 0.25;
/// Largest angle between the finger and the eye's line through the fingertip (degrees):
/// people align eye, fingertip and target to a few degrees; a fit beyond this is wrong.
pub const OFF_SIGHT_DEG: f64 = 45.0;
/// Nearest the finger may point to the camera (degrees): a finger seen end-on is
/// foreshortened to a few pixels, and its fitted direction means little.
pub const TOWARD_CAMERA_DEG: f64 = 15.0;
/// Angular standard deviation of the fallback direction, eye through fingertip (rad).
const FALLBACK_SIGMA: f64 = 0.1;

/// What is wrong with a read pointing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Implausible {
    /// The fingertip is farther from the eye than an arm reaches (m).
    TipFarFromEye(f64),
    /// The fingertip is farther from the wrist than a hand is long (m).
    TipFarFromWrist(f64),
    /// The finger points this far (degrees) from the eye's line through the fingertip.
    OffSight(f64),
    /// The finger points this close (degrees) to the camera.
    TowardCamera(f64),
}

impl Implausible {
    /// Whether the fingertip itself is implausible (the keyframe is dropped), not only the
    /// direction.
    pub fn tip(&self) -> bool {
        matches!(self, Self::TipFarFromEye(_) | Self::TipFarFromWrist(_))
    }
}

impl std::fmt::Display for Implausible {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TipFarFromEye(m) => write!(
                f,
                "fingertip {m:.2} m from the eye, beyond an arm's reach ({ARM_REACH_M} m)"
            ),
            Self::TipFarFromWrist(m) => write!(
                f,
                "fingertip {m:.2} m from the wrist, beyond a hand's length ({HAND_LENGTH_M} m)"
            ),
            Self::OffSight(d) => write!(
                f,
                "finger {d:.0}° off the eye's line through the fingertip (at most {OFF_SIGHT_DEG}°)"
            ),
            Self::TowardCamera(d) => write!(
                f,
                "finger pointing {d:.0}° from the camera, seen end-on (at least {TOWARD_CAMERA_DEG}°)"
            ),
        }
    }
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let n = a.norm() * b.norm();
    if n <= 0.0 {
        return 0.0;
    }
    (a.dot(b) / n).clamp(-1.0, 1.0).acos().to_degrees()
}

/// What is implausible about `p`, given the wrist when it was seen and the camera's centre.
/// A wrist nearer the camera than the fingertip is, by more than a hand, finds the tip on
/// what lies behind the hand.
pub fn check(p: &Pointing, wrist: Option<Point3<f64>>, camera: &Point3<f64>) -> Vec<Implausible> {
    let mut out = Vec::new();
    let sight = p.fingertip - p.eye;
    if sight.norm() > ARM_REACH_M {
        out.push(Implausible::TipFarFromEye(sight.norm()));
    }
    // Only a tip seen behind the wrist is blamed: depth that slips off a hand lands on what
    // is behind it, so a wrist seen behind the tip is the wrist's own slip.
    if let Some(w) = wrist.filter(|w| (p.fingertip - camera).norm() > (w - camera).norm()) {
        let d = (p.fingertip - w).norm();
        if d > HAND_LENGTH_M {
            out.push(Implausible::TipFarFromWrist(d));
        }
    }
    let g = p.direction.into_inner();
    let off = angle_deg(&g, &sight);
    if off > OFF_SIGHT_DEG {
        out.push(Implausible::OffSight(off));
    }
    let to_camera = angle_deg(&g, &(camera - p.fingertip));
    if to_camera < TOWARD_CAMERA_DEG {
        out.push(Implausible::TowardCamera(to_camera));
    }
    out
}

/// `p` with its direction replaced by the eye's line through the fingertip, its
/// covariance [`FALLBACK_SIGMA`] across it; `None` when the fingertip is at the eye.
pub fn along_sight(p: &Pointing) -> Option<Pointing> {
    let g = Unit::try_new(p.fingertip - p.eye, 1e-9)?;
    let across = Matrix3::identity() - g.into_inner() * g.transpose();
    Some(Pointing {
        direction: g,
        fit_covariance: across * FALLBACK_SIGMA.powi(2),
        ..*p
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pointing(tip: [f64; 3], dir: [f64; 3]) -> Pointing {
        Pointing {
            eye: Point3::new(0.0, 0.0, 1.6),
            fingertip: Point3::from(tip),
            direction: Unit::new_normalize(Vector3::from(dir)),
            fit_covariance: Matrix3::identity() * 1e-4,
        }
    }

    #[test]
    fn a_reaching_finger_passes_and_each_implausibility_is_named() {
        let camera = Point3::new(2.0, 0.0, 1.2);
        let wrist = Some(Point3::new(0.35, 0.0, 1.35));
        let fine = pointing([0.5, 0.0, 1.3], [1.0, 0.3, -0.6]);
        assert!(check(&fine, wrist, &camera).is_empty());
        // A tip on the wall behind the person, as the camera sees it.
        let wall = pointing([-2.5, 0.0, 1.3], [1.0, 0.0, -0.2]);
        let flags = check(&wall, wrist, &camera);
        assert!(
            flags
                .iter()
                .any(|f| matches!(f, Implausible::TipFarFromEye(_)))
        );
        assert!(
            flags
                .iter()
                .any(|f| matches!(f, Implausible::TipFarFromWrist(_)))
        );
        assert!(
            flags
                .iter()
                .all(|f| !f.tip() || f.to_string().contains("beyond"))
        );
        // A wrist whose own depth slipped behind the hand does not blame the tip.
        let slipped = Some(Point3::new(-3.0, 0.0, 1.35));
        assert!(check(&fine, slipped, &camera).is_empty());
        // A fit that turned back toward the person.
        let back = pointing([0.5, 0.0, 1.3], [-1.0, 0.0, 0.2]);
        let flags = check(&back, wrist, &camera);
        assert!(
            matches!(flags.as_slice(), [Implausible::OffSight(d)] if *d > 90.0),
            "{flags:?}"
        );
        // Straight at the camera.
        let end_on = pointing([0.5, 0.0, 1.3], [1.5, 0.0, -0.1]);
        assert!(
            check(&end_on, wrist, &camera)
                .iter()
                .any(|f| matches!(f, Implausible::TowardCamera(_)))
        );
        let fixed = along_sight(&back).unwrap();
        assert!(check(&fixed, wrist, &camera).is_empty());
        assert!(fixed.fit_covariance.trace() > back.fit_covariance.trace());
    }
}

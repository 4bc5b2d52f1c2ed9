//! A person's pointing bias, learned online: beyond the method, which takes every person's
//! finger to point at the target on average.
//!
//! People point with a systematic error of a few degrees, their own (above distal targets,
//! to one side with the dominant eye). In the method's model the eye sights the target and
//! the finger points from the fingertip at the point sighted; the bias turns the line of
//! sight, a rotation about the eye by two angles `b = (b_side, b_up)` (rad) about the axes
//! of the sight's own frame: `side = u × up` (horizontal, to its right) and
//! `lift = side × u` (toward the vertical). The belief over `b` is Gaussian, `N(μ, Σ)`, from
//! a prior of a few degrees.
//!
//! - **Correction.** A pointing is read turned back about the eye by `μ` (fingertip and
//!   direction), so the likelihood of equation (9) compares it with what an unbiased person
//!   would have sighted. The bias's uncertainty is added to its fit covariance (`E Σ Eᵀ`,
//!   `E = [side lift]`; the far-target limit of the sight's angle seen from the finger), so
//!   an unsure bias widens the likelihood instead of moving it.
//! - **Update.** Once the target `x` of a pointing is confirmed (a "yes", or a goal the
//!   person accepted), the sight the finger shows is the direction from the eye to the
//!   point of the finger's ray as far from the eye as `x`; its angles from the true sight,
//!   `δ = Eᵀ Log_u(v)`, are a measurement of `b` with the viewing noise `σ_u² I` plus the
//!   fit covariance carried out along the ray. The posterior is the Kalman update, closed
//!   form: `S = Σ + R`, `K = Σ S⁻¹`, `μ ← μ + K (δ − μ)`, `Σ ← (I − K) Σ`. A deviation beyond
//!   the 99.9% gate of `S` (a confirmation of the wrong thing) is not taken.

use crate::likelihood::{GestureNoise, Pointing, log_map, tangent_basis};
use nalgebra::{Matrix2, Matrix3x2, Point3, Rotation3, Unit, Vector2, Vector3};

/// Standard deviation of the prior over each angle of a person's bias (degrees).
pub const PRIOR_DEG: f64 = 5.0;

/// The χ² gate (2 degrees of freedom, 99.9%) beyond which a deviation is an outlier.
const GATE: f64 = 13.8;

/// The Gaussian belief over one person's pointing bias.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointingBias {
    /// Mean `(side, up)` angles (rad): positive turns the direction to its right and up.
    pub mean: [f64; 2],
    /// Covariance of the angles (rad²), row-major.
    pub covariance: [[f64; 2]; 2],
    /// Confirmed pointings the belief has taken.
    pub updates: u32,
}

impl Default for PointingBias {
    /// The prior: no bias, [`PRIOR_DEG`] on each angle.
    fn default() -> Self {
        PointingBias::prior(PRIOR_DEG.to_radians())
    }
}

impl PointingBias {
    /// No bias, `sigma` (rad) on each angle.
    pub fn prior(sigma: f64) -> Self {
        let v = sigma * sigma;
        PointingBias {
            mean: [0.0, 0.0],
            covariance: [[v, 0.0], [0.0, v]],
            updates: 0,
        }
    }

    /// Reads a bias written by `migu ground bench --stream --save-bias`; a file that is not
    /// one (malformed JSON, angles beyond 45°, a covariance that is not positive definite)
    /// is refused with where and why.
    pub fn load(path: &std::path::Path) -> crate::Result<PointingBias> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| crate::GroundingError::Io {
            path: file.clone(),
            message: e.to_string(),
        })?;
        let wrong = |at: String, message: String| crate::GroundingError::Input {
            file: file.clone(),
            path: at,
            message,
        };
        let b: PointingBias = serde_json::from_str(&text).map_err(|e| {
            wrong(
                format!("line {}, column {}", e.line(), e.column()),
                e.to_string(),
            )
        })?;
        if !b
            .mean
            .iter()
            .all(|m| m.is_finite() && m.abs() <= 45f64.to_radians())
        {
            return Err(wrong(
                "mean".into(),
                format!("expected two angles within ±45° (in rad), got {:?}", b.mean),
            ));
        }
        let c = b.sigma();
        let symmetric = (c[(0, 1)] - c[(1, 0)]).abs() <= 1e-12 * c.abs().max();
        if !(c.iter().all(|x| x.is_finite())
            && symmetric
            && c[(0, 0)] > 0.0
            && c.determinant() > 0.0)
        {
            return Err(wrong(
                "covariance".into(),
                format!(
                    "expected a symmetric positive definite 2x2 matrix, got {:?}",
                    b.covariance
                ),
            ));
        }
        Ok(b)
    }

    fn mu(&self) -> Vector2<f64> {
        Vector2::new(self.mean[0], self.mean[1])
    }

    fn sigma(&self) -> Matrix2<f64> {
        let c = &self.covariance;
        Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1])
    }

    /// The mean bias in degrees, `(side, up)`.
    pub fn mean_deg(&self) -> [f64; 2] {
        self.mean.map(f64::to_degrees)
    }

    /// The standard deviation of each angle, in degrees.
    pub fn sd_deg(&self) -> [f64; 2] {
        [0, 1].map(|i| self.covariance[i][i].max(0.0).sqrt().to_degrees())
    }

    /// `p` read with the bias taken out: turned back about the eye by the mean, its fit
    /// covariance widened by the bias's uncertainty. `up` is the world's vertical.
    pub fn correct(&self, p: &Pointing, up: &Vector3<f64>) -> Pointing {
        let Some(sight) = Unit::try_new(p.fingertip - p.eye, 1e-9) else {
            return *p;
        };
        let e = frame(&sight, up);
        let back = turn(&sight, &(e * -self.mu()));
        Pointing {
            fingertip: p.eye + back * (p.fingertip - p.eye),
            direction: back * p.direction,
            fit_covariance: p.fit_covariance + e * self.sigma() * e.transpose(),
            ..*p
        }
    }

    /// Takes the confirmed target `target` of the uncorrected pointing `p` into the belief;
    /// false when the belief is unchanged: the deviation is an outlier, or the finger's ray
    /// never gets as far from the eye as the target.
    pub fn observe(
        &mut self,
        p: &Pointing,
        target: &Point3<f64>,
        noise: &GestureNoise,
        up: &Vector3<f64>,
    ) -> bool {
        let Some(delta) = sighting(p, target) else {
            return false;
        };
        let (delta, along, u) = delta;
        let e = frame(&u, up);
        let delta = e.transpose() * delta;
        let r = Matrix2::identity() * noise.sigma_u.powi(2)
            + e.transpose() * p.fit_covariance * e * (along * along);
        let sigma = self.sigma();
        let Some(s_inv) = (sigma + r).try_inverse() else {
            return false;
        };
        let innovation = delta - self.mu();
        if (innovation.transpose() * s_inv * innovation)[0] > GATE {
            return false;
        }
        let k = sigma * s_inv;
        let mu = self.mu() + k * innovation;
        let post = (Matrix2::identity() - k) * sigma;
        let post = (post + post.transpose()) * 0.5;
        self.mean = [mu[0], mu[1]];
        self.covariance = [[post[(0, 0)], post[(0, 1)]], [post[(1, 0)], post[(1, 1)]]];
        self.updates += 1;
        true
    }
}

/// The sight error of pointing `p` at `target`: the tangent vector at the true sight `u`
/// (eye to target) toward the sight the finger shows (eye to the point of the finger's ray
/// as far from the eye), with the ray's length there over the target's distance (how far a
/// finger direction error carries), and `u`.
fn sighting(p: &Pointing, target: &Point3<f64>) -> Option<(Vector3<f64>, f64, Unit<Vector3<f64>>)> {
    let to = target - p.eye;
    let d = to.norm();
    let u = Unit::try_new(to, 1e-9)?;
    let a = p.fingertip - p.eye;
    let g = p.direction.into_inner();
    // |a + t g| = d, the far root.
    let ag = a.dot(&g);
    let disc = ag * ag - a.norm_squared() + d * d;
    let t = -ag + disc.max(0.0).sqrt();
    if disc < 0.0 || t <= 0.0 {
        return None;
    }
    let v = (a + g * t) / d;
    Some((log_map(&u, &v), t / d, u))
}

/// The rotation that turns unit `w` along the tangent vector `v` by its length.
fn turn(w: &Unit<Vector3<f64>>, v: &Vector3<f64>) -> Rotation3<f64> {
    let angle = v.norm();
    match Unit::try_new(w.cross(v), 1e-12) {
        Some(axis) => Rotation3::from_axis_angle(&axis, angle),
        None => Rotation3::identity(),
    }
}

/// The frame `[side lift]` of direction `g`: horizontal to its right, and up across it.
/// A direction along the vertical has no side: any orthonormal basis serves.
fn frame(g: &Unit<Vector3<f64>>, up: &Vector3<f64>) -> Matrix3x2<f64> {
    let side = g.cross(up);
    if side.norm() < 1e-6 {
        return tangent_basis(g);
    }
    let side = side.normalize();
    let lift = side.cross(g).normalize();
    Matrix3x2::from_columns(&[side, lift])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    const UP: Vector3<f64> = Vector3::new(0.0, 0.0, 1.0);

    /// A pointing from `eye` whose finger aims at `target` turned by `(side, up)` radians.
    fn pointing_at(target: &Point3<f64>, side: f64, up: f64) -> Pointing {
        let eye = Point3::new(0.0, 0.0, 1.6);
        let to = (target - eye).normalize();
        let s = to.cross(&UP).normalize();
        let l = s.cross(&to);
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(l), -side)
            * Rotation3::from_axis_angle(&Unit::new_normalize(s), up);
        let d = r * to;
        Pointing {
            eye,
            fingertip: eye + d * 0.6,
            direction: Unit::new_normalize(d),
            fit_covariance: Matrix3::identity() * 1e-6,
        }
    }

    #[test]
    fn a_person_who_points_up_and_right_is_learned_and_corrected() {
        let truth = [2.0f64.to_radians(), 4.0f64.to_radians()];
        let noise = GestureNoise::default();
        let jitter = Normal::new(0.0, 1.5f64.to_radians()).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut b = PointingBias::default();
        for k in 0..60 {
            let target = Point3::new(1.0 + 0.02 * k as f64, -0.4 + 0.013 * k as f64, 0.75);
            let p = pointing_at(
                &target,
                truth[0] + jitter.sample(&mut rng),
                truth[1] + jitter.sample(&mut rng),
            );
            assert!(b.observe(&p, &target, &noise, &UP));
        }
        let [side, up] = b.mean_deg();
        assert!((side - 2.0).abs() < 0.8, "side {side}°");
        assert!((up - 4.0).abs() < 0.8, "up {up}°");
        assert!(b.sd_deg().iter().all(|&s| s < 1.0), "{:?}", b.sd_deg());
        // The corrected finger points at a new target again, where the raw one is off by
        // more than the bias (seen from the fingertip, nearer the target than the eye).
        let target = Point3::new(1.2, 0.1, 0.75);
        let p = pointing_at(&target, truth[0], truth[1]);
        let aim = |q: &Pointing| {
            let to = (target - q.fingertip).normalize();
            q.direction.dot(&to).clamp(-1.0, 1.0).acos().to_degrees()
        };
        assert!(aim(&p) > 4.4, "raw {}°", aim(&p));
        let c = b.correct(&p, &UP);
        assert!(aim(&c) < 1.0, "corrected {}°", aim(&c));
        // The correction widens the fit by the bias's own uncertainty.
        assert!(c.fit_covariance.trace() > p.fit_covariance.trace());
    }

    #[test]
    fn the_prior_turns_nothing_and_a_wrong_confirmation_is_refused() {
        let noise = GestureNoise::default();
        let target = Point3::new(1.2, 0.0, 0.75);
        let p = pointing_at(&target, 0.0, 0.0);
        let c = PointingBias::default().correct(&p, &UP);
        assert!((c.direction.into_inner() - p.direction.into_inner()).norm() < 1e-12);
        // A "confirmed" target 40° off the finger is not a bias of a few degrees.
        let mut b = PointingBias::default();
        let off = pointing_at(&target, 40f64.to_radians(), 0.0);
        assert!(!b.observe(&off, &target, &noise, &UP));
        assert_eq!(b, PointingBias::default());
    }
}

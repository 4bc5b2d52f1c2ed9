//! The geometric pointing likelihood, equations (1)-(9) of the method: viewing-direction
//! and depth uncertainty around the eye's line of sight to a candidate point, propagated to
//! the finger-to-target direction, and a Gaussian in the tangent plane of the sphere at the
//! candidate direction, evaluated on the logarithmic map of the observed direction.

use nalgebra::{Matrix2, Matrix3, Matrix3x2, Point3, Unit, Vector2, Vector3};

/// Noise parameters of the gesture model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GestureNoise {
    /// Angular standard deviation of the viewing direction, σ_u (rad).
    pub sigma_u: f64,
    /// Relative depth noise, α_d: σ_d = α_d · d.
    pub alpha_d: f64,
}

impl Default for GestureNoise {
    /// σ_u = 0.044 rad and α_d = 0.04, the values the method takes from the literature.
    fn default() -> Self {
        GestureNoise {
            sigma_u: 0.044,
            alpha_d: 0.04,
        }
    }
}

/// One pointing observation: eye, fingertip, observed direction and its fit covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pointing {
    /// Eye position E.
    pub eye: Point3<f64>,
    /// Fingertip position F.
    pub fingertip: Point3<f64>,
    /// Observed unit pointing direction g_obs.
    pub direction: Unit<Vector3<f64>>,
    /// Covariance of the hand-direction estimate, Σ_fit.
    pub fit_covariance: Matrix3<f64>,
}

/// Below this finger-to-target distance (m) a point gives no directional evidence.
const MIN_RANGE: f64 = 1e-6;

/// An orthonormal basis `[b1, b2]` of the plane orthogonal to `mu`, chosen deterministically.
pub fn tangent_basis(mu: &Vector3<f64>) -> Matrix3x2<f64> {
    // Start from the axis least aligned with mu, for numerical safety.
    let a = mu.iamin();
    let mut e = Vector3::zeros();
    e[a] = 1.0;
    let b1 = (e - mu * mu.dot(&e)).normalize();
    let b2 = mu.cross(&b1);
    Matrix3x2::from_columns(&[b1, b2])
}

/// The logarithmic map on the sphere, equation (8): the tangent vector at `mu` pointing to
/// `g` with length the angle between them (see [`geodesic`]).
pub fn log_map(mu: &Vector3<f64>, g: &Vector3<f64>) -> Vector3<f64> {
    let (direction, angle) = geodesic(mu, g);
    direction * angle
}

/// The unit tangent at `mu` toward `g` and the angle between them: the logarithmic map as
/// direction and length. The angle comes from `atan2` of the sine and cosine parts, exact
/// near 0 and near π (where `acos` of the cosine loses half the digits). With `g` along
/// ±`mu` every tangent direction serves, and the first vector of [`tangent_basis`] is taken.
pub fn geodesic(mu: &Vector3<f64>, g: &Vector3<f64>) -> (Vector3<f64>, f64) {
    let c = mu.dot(g);
    let t = g - mu * c;
    // Once more: near ±mu the difference is all rounding, and what is left along mu would
    // be scaled up with the rest.
    let t = t - mu * mu.dot(&t);
    let s = t.norm();
    if s < 1e-12 {
        let angle = if c > 0.0 { 0.0 } else { std::f64::consts::PI };
        return (tangent_basis(mu).column(0).into_owned(), angle);
    }
    (t / s, s.atan2(c))
}

/// The tangent-plane quantities of one candidate point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tangent {
    /// Nominal finger-to-target direction μ_i.
    pub mu: Vector3<f64>,
    /// Basis B_i of the tangent plane at μ_i.
    pub basis: Matrix3x2<f64>,
    /// Geometric covariance C_i^geo, equation (6).
    pub geometric: Matrix2<f64>,
    /// Total covariance C_i, equation (7).
    pub total: Matrix2<f64>,
    /// Tangent residual z_i = B_iᵀ Log_μ(g_obs).
    pub residual: Vector2<f64>,
}

impl Pointing {
    /// Σ_y of equation (4) for candidate `x`: depth noise along the line of sight, angular
    /// noise across it, scaled by the viewing distance.
    pub fn y_covariance(&self, x: &Point3<f64>, noise: &GestureNoise) -> Matrix3<f64> {
        let v = x - self.eye;
        let d = v.norm().max(MIN_RANGE);
        let u = v / d;
        let uu = u * u.transpose();
        let sd = noise.alpha_d * d;
        uu * (sd * sd) + (Matrix3::identity() - uu) * (d * d * noise.sigma_u * noise.sigma_u)
    }

    /// Equations (1)-(8) for candidate `x`; `None` when `x` is at the fingertip.
    pub fn tangent(&self, x: &Point3<f64>, noise: &GestureNoise) -> Option<Tangent> {
        let y = x - self.fingertip;
        let r = y.norm();
        if r < MIN_RANGE {
            return None;
        }
        let mu = y / r;
        let basis = tangent_basis(&mu);
        // Bᵀ Σ_y B without the 3x3 products: with BᵀB = I, equation (4) projects to
        // d²σ_u² I + (σ_d² - d²σ_u²) w wᵀ, w = Bᵀu.
        let v = x - self.eye;
        let d = v.norm().max(MIN_RANGE);
        let w = basis.transpose() * (v / d);
        let across = d * d * noise.sigma_u * noise.sigma_u;
        let along = (noise.alpha_d * d).powi(2);
        let geometric =
            (Matrix2::identity() * across + w * w.transpose() * (along - across)) / (r * r);
        let total = geometric + basis.transpose() * self.fit_covariance * basis;
        let residual = basis.transpose() * log_map(&mu, &self.direction);
        Some(Tangent {
            mu,
            basis,
            geometric,
            total,
            residual,
        })
    }

    /// log p(g_obs | x), equation (9); `-inf` for a point at the fingertip or a degenerate
    /// covariance.
    ///
    /// The same quantities as [`Pointing::tangent`] in scalar form, since fusion evaluates
    /// this for every masked pixel: the tangent basis taken along the residual (the
    /// quadratic form and the determinant do not depend on the basis), so the residual is
    /// `(θ, 0)`, and the 2x2 covariance and its inverse written out.
    pub fn log_likelihood(&self, x: &Point3<f64>, noise: &GestureNoise) -> f64 {
        let y = x - self.fingertip;
        let r2 = y.norm_squared();
        if r2 < MIN_RANGE * MIN_RANGE {
            return f64::NEG_INFINITY;
        }
        let mu = y / r2.sqrt();
        let (b1, theta) = geodesic(&mu, &self.direction);
        let b2 = mu.cross(&b1);
        let v = x - self.eye;
        let d = v.norm().max(MIN_RANGE);
        let (w1, w2) = (b1.dot(&v) / d, b2.dot(&v) / d);
        let across = d * d * noise.sigma_u * noise.sigma_u;
        let extra = (noise.alpha_d * d).powi(2) - across;
        let (sb1, sb2) = (self.fit_covariance * b1, self.fit_covariance * b2);
        let c11 = (across + w1 * w1 * extra) / r2 + b1.dot(&sb1);
        let c12 = w1 * w2 * extra / r2 + b1.dot(&sb2);
        let c22 = (across + w2 * w2 * extra) / r2 + b2.dot(&sb2);
        let det = c11 * c22 - c12 * c12;
        if !(det > 0.0 && det.is_finite()) {
            return f64::NEG_INFINITY;
        }
        let m = theta * theta * c22 / det;
        -0.5 * m - (2.0 * std::f64::consts::PI).ln() - 0.5 * det.ln()
    }
}

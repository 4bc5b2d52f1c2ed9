//! Time-optimal parameterisation of a path under joint velocity and acceleration limits, by
//! reachability analysis (TOPP-RA: Pham and Pham, "A new approach to time-optimal path
//! parameterization based on reachability analysis", IEEE T-RO 2018).
//!
//! Along a path `q(s)` the state is `x = ṡ²` and the control `u = s̈`, constant on each
//! interval of a grid over `s`, so `x` is linear in `s` there: `x_{i+1} = x_i + 2 Δ_i u_i`.
//! A joint's velocity is `q'(s) ṡ` and its acceleration `q'(s) u + q''(s) x`: each limit
//! is linear in `(u, x)`. Every interval's constraints are imposed at both of its ends
//! (TOPP-RA's interpolation scheme), so on straight pieces they hold exactly in between. A
//! backward pass finds, at each grid point, the largest `x` from which the path's end can
//! still be reached at rest; a forward pass then takes the largest `u` that stays inside.
//!
//! Each stage's program has two variables, `(u, x)`. Eliminating `u` (Fourier–Motzkin: every
//! lower bound on `u` against every upper bound) gives the stage's range of `x` exactly, in
//! a few hundred multiplications; a general solver's set-up per stage (clarabel's included)
//! costs more than that many times over.

use super::blend::BlendedPath;

/// Joint limits the parameterisation respects.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Velocity limit per joint (positive).
    pub velocity: Vec<f64>,
    /// Acceleration limit per joint (positive).
    pub acceleration: Vec<f64>,
}

impl Limits {
    /// Both limits multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Limits {
        Limits {
            velocity: self.velocity.iter().map(|v| v * factor).collect(),
            acceleration: self.acceleration.iter().map(|a| a * factor).collect(),
        }
    }
}

/// The time-optimal profile along a path.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Grid over the arc length.
    pub s: Vec<f64>,
    /// `ṡ²` at each grid point.
    pub x: Vec<f64>,
    /// `s̈` on each interval (one fewer than grid points).
    pub u: Vec<f64>,
    /// Time at each grid point.
    pub t: Vec<f64>,
}

impl Profile {
    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }
}

/// How finely the path is gridded: the longest interval is this fraction of the path...
const INTERVALS: f64 = 200.0;
/// ...and on an arc this fraction of its radius (the tangent turns 1.5° an interval).
const ARC_STEP: f64 = 0.025;

/// The grid over `path`: every piece boundary, pieces cut into equal intervals.
pub fn grid(path: &BlendedPath) -> Vec<f64> {
    let length = path.length();
    let longest = (length / INTERVALS).max(1e-9);
    let mut s = vec![0.0];
    for (p, &start) in path.pieces.iter().zip(&path.starts) {
        let step = match p {
            super::blend::Piece::Arc { radius, .. } => longest.min(ARC_STEP * radius),
            super::blend::Piece::Line { .. } => longest,
        };
        // Two intervals at least, so a piece between two stops has a point to speed up at.
        let n = (p.length() / step).ceil().max(2.0) as usize;
        for k in 1..=n {
            s.push(start + p.length() * k as f64 / n as f64);
        }
    }
    s
}

/// One linear constraint `alpha u + beta x <= gamma` of a stage.
#[derive(Debug, Clone, Copy)]
struct Row {
    alpha: f64,
    beta: f64,
    gamma: f64,
}

/// Appends the constraints of the interval from `s0` to `s1` on `(u, x_0)` (without the
/// reach set) to `rows`; returns the largest `x_0` the velocity limits allow. `d` and `c`
/// are scratch space for the tangents and curvatures.
fn stage(
    path: &BlendedPath,
    limits: &Limits,
    (s0, s1): (f64, f64),
    scratch: &mut [Vec<f64>; 4],
    rows: &mut Vec<Row>,
) -> f64 {
    let delta = s1 - s0;
    let [d0, c0, d1, c1] = scratch;
    path.derivatives(s0, false, d0, c0);
    path.derivatives(s1, true, d1, c1);
    let mut x_max = f64::INFINITY;
    for j in 0..limits.velocity.len() {
        let (v, a) = (limits.velocity[j], limits.acceleration[j]);
        if d0[j].abs() > 1e-12 {
            x_max = x_max.min((v / d0[j]).powi(2));
        }
        // At the start: d0 u + c0 x; at the end: d1 u + c1 (x + 2 delta u).
        for (alpha, beta) in [(d0[j], c0[j]), (d1[j] + 2.0 * delta * c1[j], c1[j])] {
            if alpha == 0.0 && beta == 0.0 {
                continue; // a joint that does not move here
            }
            rows.push(Row {
                alpha,
                beta,
                gamma: a,
            });
            rows.push(Row {
                alpha: -alpha,
                beta: -beta,
                gamma: a,
            });
        }
        // The velocity at the end: x + 2 delta u <= (v / d1)^2.
        if d1[j].abs() > 1e-12 {
            rows.push(Row {
                alpha: 2.0 * delta,
                beta: 1.0,
                gamma: (v / d1[j]).powi(2),
            });
        }
    }
    // The end's x stays non-negative: x + 2 delta u >= 0.
    rows.push(Row {
        alpha: -2.0 * delta,
        beta: -1.0,
        gamma: 0.0,
    });
    x_max
}

/// The range of `u` the rows allow at `x` (empty when `lo > hi`).
fn u_range(rows: &[Row], x: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for r in rows {
        let rhs = r.gamma - r.beta * x;
        if r.alpha > 1e-15 {
            hi = hi.min(rhs / r.alpha);
        } else if r.alpha < -1e-15 {
            lo = lo.max(rhs / r.alpha);
        }
    }
    (lo, hi)
}

/// The largest `x` in `[0, x_max]` for which some `u` meets every row. With `L(x)` the
/// largest lower bound the rows put on `u` and `U(x)` the smallest upper one, `f = L - U` is
/// convex and piecewise linear, and the answer is its largest root below `x_max` (or
/// `x_max`): Newton's method from the right, which for such an `f` steps from piece to piece
/// and ends on the root exactly, in a few steps (Fourier–Motzkin's every lower bound against
/// every upper one gives the same answer in hundreds).
fn x_reach(rows: &[Row], x_max: f64) -> f64 {
    let mut x = x_max;
    for r in rows.iter().filter(|r| r.alpha.abs() <= 1e-15) {
        if r.beta > 0.0 {
            x = x.min(r.gamma / r.beta);
        }
    }
    if !x.is_finite() {
        // No velocity bound: start from where some pair of rows crosses, far enough.
        x = 1e12;
    }
    for _ in 0..64 {
        let (mut lo, mut lo_slope, mut hi, mut hi_slope) =
            (f64::NEG_INFINITY, 0.0, f64::INFINITY, 0.0);
        for r in rows {
            if r.alpha.abs() <= 1e-15 {
                continue;
            }
            let (value, slope) = ((r.gamma - r.beta * x) / r.alpha, -r.beta / r.alpha);
            if r.alpha < 0.0 && value > lo {
                (lo, lo_slope) = (value, slope);
            } else if r.alpha > 0.0 && value < hi {
                (hi, hi_slope) = (value, slope);
            }
        }
        let f = lo - hi;
        if f <= 1e-12 * (1.0 + lo.abs().max(hi.abs())) || !f.is_finite() {
            return x.max(0.0);
        }
        let slope = lo_slope - hi_slope;
        if slope <= 0.0 {
            return 0.0; // infeasible here and at every smaller x (f is convex)
        }
        x -= f / slope;
        if x <= 0.0 {
            return 0.0;
        }
    }
    x.max(0.0)
}

/// The time-optimal profile along `path` from rest to rest, coming to rest also at the
/// path's unblended corners ([`BlendedPath::stops`]).
pub fn parameterize(path: &BlendedPath, limits: &Limits) -> Profile {
    let s = grid(path);
    let n = s.len();
    let stops = path.stops();
    let at_stop = |v: f64| stops.iter().any(|&st| (st - v).abs() < 1e-12);
    // Every interval's rows, built once for both passes; the reach row goes last.
    let dof = limits.velocity.len();
    let mut scratch = [
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; dof],
    ];
    let mut rows = Vec::with_capacity((n - 1) * (5 * dof + 2));
    let mut bounds = Vec::with_capacity(n);
    let mut x_max = Vec::with_capacity(n - 1);
    for i in 0..n - 1 {
        bounds.push(rows.len());
        x_max.push(stage(
            path,
            limits,
            (s[i], s[i + 1]),
            &mut scratch,
            &mut rows,
        ));
        rows.push(Row {
            alpha: 2.0 * (s[i + 1] - s[i]),
            beta: 1.0,
            gamma: 0.0,
        });
    }
    bounds.push(rows.len());
    // Backward: the largest x at each grid point from which the end is reachable.
    let mut reach = vec![0.0; n];
    for i in (0..n - 1).rev() {
        let stage_rows = &mut rows[bounds[i]..bounds[i + 1]];
        stage_rows[stage_rows.len() - 1].gamma = reach[i + 1];
        if !at_stop(s[i]) {
            reach[i] = x_reach(stage_rows, x_max[i]);
        }
    }
    reach[0] = 0.0;
    // Forward: the largest control that stays reachable.
    let mut x = vec![0.0; n];
    let mut u = vec![0.0; n - 1];
    for i in 0..n - 1 {
        let delta = s[i + 1] - s[i];
        let (lo, hi) = u_range(&rows[bounds[i]..bounds[i + 1]], x[i]);
        u[i] = if hi.is_finite() { hi.max(lo) } else { lo };
        x[i + 1] = (x[i] + 2.0 * delta * u[i]).clamp(0.0, reach[i + 1]);
        u[i] = (x[i + 1] - x[i]) / (2.0 * delta);
    }
    let mut t = vec![0.0; n];
    for i in 0..n - 1 {
        let speed = x[i].sqrt() + x[i + 1].sqrt();
        t[i + 1] = t[i]
            + if speed > 0.0 {
                2.0 * (s[i + 1] - s[i]) / speed
            } else {
                0.0
            };
    }
    Profile { s, x, u, t }
}

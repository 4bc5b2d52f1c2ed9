//! Inverse kinematics: damped least squares on the geometric Jacobian, joint limits
//! enforced every step (continuous joints wrap), seeded random restarts, and up to K
//! distinct solutions.

use crate::chain::Chain;
use crate::robot::Group;
use nalgebra::{Isometry3, Matrix6, Matrix6xX, Vector6};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Position tolerance (m).
    pub position_tolerance: f64,
    /// Rotation tolerance (rad).
    pub rotation_tolerance: f64,
    /// Iterations per attempt.
    pub max_iterations: usize,
    /// Attempts (the first from the seed configuration, the rest random).
    pub max_attempts: usize,
    /// Solutions wanted.
    pub solutions: usize,
    /// Random seed for restarts.
    pub seed: u64,
    /// Damping of the least-squares step.
    pub damping: f64,
    /// Two solutions are distinct when some joint differs by more than this (rad or m).
    pub distinct: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            position_tolerance: 1e-3,
            rotation_tolerance: 1e-2,
            max_iterations: 60,
            max_attempts: 200,
            solutions: 1,
            seed: 0,
            damping: 0.02,
            distinct: 0.1,
        }
    }
}

/// One solution.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Group positions.
    pub q: Vec<f64>,
    /// Remaining position error (m).
    pub position_error: f64,
    /// Remaining rotation error (rad).
    pub rotation_error: f64,
}

/// Why no solution was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IkFailure {
    /// A sentence for the user.
    pub reason: String,
}

/// The 6D error (position, rotation vector) from `current` to `target`, in the world frame.
fn error(current: &Isometry3<f64>, target: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

fn wrap(a: f64) -> f64 {
    let pi = std::f64::consts::PI;
    (a + pi).rem_euclid(2.0 * pi) - pi
}

/// A reusable solver for one chain.
pub struct IkSolver<'a> {
    chain: &'a Chain,
    group: &'a Group,
    jac: Matrix6xX<f64>,
}

impl<'a> IkSolver<'a> {
    /// A solver for `group` along `chain`.
    pub fn new(chain: &'a Chain, group: &'a Group) -> Self {
        IkSolver {
            chain,
            group,
            jac: Matrix6xX::zeros(chain.dof),
        }
    }

    fn clamp(&self, q: &mut [f64]) {
        for (v, x) in self.group.variables.iter().zip(q.iter_mut()) {
            *x = if v.wraps {
                wrap(*x).clamp(v.limits.lower, v.limits.upper)
            } else {
                x.clamp(v.limits.lower, v.limits.upper)
            };
        }
    }

    /// Runs damped least squares from `q`; true when within tolerance.
    fn descend(
        &mut self,
        target: &Isometry3<f64>,
        q: &mut [f64],
        o: &IkOptions,
    ) -> (bool, f64, f64) {
        let lambda2 = o.damping * o.damping;
        let (mut ep, mut er) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..o.max_iterations {
            let tip = self.chain.jacobian(q, &mut self.jac);
            let e = error(&tip, target);
            ep = e.fixed_rows::<3>(0).norm();
            er = e.fixed_rows::<3>(3).norm();
            if ep <= o.position_tolerance && er <= o.rotation_tolerance {
                return (true, ep, er);
            }
            let jjt: Matrix6<f64> =
                &self.jac * self.jac.transpose() + Matrix6::identity() * lambda2;
            let Some(chol) = jjt.cholesky() else { break };
            let y = chol.solve(&e);
            let mut dq = self.jac.transpose() * y;
            // Keep steps small enough for the linearisation to hold.
            let m = dq.amax();
            if m > 0.4 {
                dq *= 0.4 / m;
            }
            for (x, d) in q.iter_mut().zip(dq.iter()) {
                *x += d;
            }
            self.clamp(q);
        }
        let tip = self.chain.forward(q);
        let e = error(&tip, target);
        ep = ep.min(e.fixed_rows::<3>(0).norm());
        er = er.min(e.fixed_rows::<3>(3).norm());
        (
            e.fixed_rows::<3>(0).norm() <= o.position_tolerance
                && e.fixed_rows::<3>(3).norm() <= o.rotation_tolerance,
            ep,
            er,
        )
    }

    /// Solves for `target`, starting from `seed_q` (or the middle of the limits), then from
    /// random configurations. Solutions come in the order found, the one nearest the seed first.
    pub fn solve(
        &mut self,
        target: &Isometry3<f64>,
        seed_q: Option<&[f64]>,
        o: &IkOptions,
    ) -> Result<Vec<IkSolution>, IkFailure> {
        let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
        let mut found: Vec<IkSolution> = Vec::new();
        let mut best = (f64::INFINITY, f64::INFINITY);
        let start: Vec<f64> = match seed_q {
            Some(s) => s.to_vec(),
            None => self
                .group
                .variables
                .iter()
                .map(|v| 0.5 * (v.limits.lower + v.limits.upper))
                .collect(),
        };
        for attempt in 0..o.max_attempts {
            let mut q = if attempt == 0 {
                start.clone()
            } else {
                self.group.sample(&mut rng)
            };
            self.clamp(&mut q);
            let (ok, ep, er) = self.descend(target, &mut q, o);
            if ep + er < best.0 + best.1 {
                best = (ep, er);
            }
            if ok
                && found
                    .iter()
                    .all(|s| s.q.iter().zip(&q).any(|(a, b)| (a - b).abs() > o.distinct))
            {
                found.push(IkSolution {
                    q,
                    position_error: ep,
                    rotation_error: er,
                });
                if found.len() >= o.solutions {
                    break;
                }
            }
        }
        if found.is_empty() {
            return Err(IkFailure {
                reason: format!(
                    "no solution within {} m / {} rad after {} attempts (closest: {:.4} m, {:.4} rad); the target may be out of reach",
                    o.position_tolerance, o.rotation_tolerance, o.max_attempts, best.0, best.1
                ),
            });
        }
        Ok(found)
    }
}

//! Trajectories a controller can follow without stopping at every waypoint: the path's
//! corners blended ([`BlendedPath`]), the blended path timed optimally ([`topp`]) within
//! every joint's velocity and acceleration limit, and kept inside the collision-checked
//! corridor: a blend that collides is made smaller until the path is clear (at worst the
//! corner is not cut and the robot stops there, as the stop-and-go timing does everywhere).

use super::blend::BlendedPath;
use super::timing::{Trajectory, TrajectoryPoint, time_parameterize};
use super::topp::{self, Limits};
use migu_robots::robot::{Group, Variable};

/// How far a blend may cut a corner by default (joint-space distance, rad for the arm).
pub const DEFAULT_DEVIATION: f64 = 0.1;

/// How much smaller each retry makes a colliding path's blends, and how many retries before
/// the corners are not cut at all.
const SHRINK: f64 = 0.25;
const SHRINKS: usize = 4;

/// The limits a group's timing respects: the model's velocity limits (1 rad/s or m/s where
/// it gives none) and `acceleration_scale` times them (URDF gives no acceleration limits).
pub fn limits(group: &Group, acceleration_scale: f64) -> Limits {
    let velocity: Vec<f64> = group
        .variables
        .iter()
        .map(|v| {
            if v.limits.velocity > 0.0 {
                v.limits.velocity
            } else {
                1.0
            }
        })
        .collect();
    let acceleration = velocity
        .iter()
        .map(|v| v * acceleration_scale.max(1e-3))
        .collect();
    Limits {
        velocity,
        acceleration,
    }
}

/// Whether a group's corners may be blended: a group that moves the base is driven turn,
/// drive, turn, and cutting a corner would move it sideways.
pub fn blendable(group: &Group) -> bool {
    group
        .variables
        .iter()
        .all(|v| matches!(v.variable, Variable::Joint(_)))
}

/// How far over a limit a trajectory may read and count as within: the acceleration of a
/// cubic over a short interval is a difference of nearly equal positions over a squared
/// time, good to about this.
pub const LIMIT_TOLERANCE: f64 = 1e-6;

/// Whether a trajectory stays within `limits` (relative tolerance [`LIMIT_TOLERANCE`]), by
/// [`Trajectory::peaks`]; `Err` names the first joint over and by how much.
pub fn within_limits(traj: &Trajectory, limits: &Limits) -> Result<(), String> {
    let (v, a) = traj.peaks();
    for j in 0..v.len() {
        let name = &traj.joints[j];
        if v[j] > limits.velocity[j] * (1.0 + LIMIT_TOLERANCE) {
            return Err(format!(
                "`{name}` moves at {:.6} against its limit {:.6}",
                v[j], limits.velocity[j]
            ));
        }
        if a[j] > limits.acceleration[j] * (1.0 + LIMIT_TOLERANCE) {
            return Err(format!(
                "`{name}` accelerates at {:.6} against its limit {:.6}",
                a[j], limits.acceleration[j]
            ));
        }
    }
    Ok(())
}

/// The samples of a profile along a path: at each grid point the position, the velocity
/// `q' ṡ` and the acceleration `q' s̈ + q'' ṡ²` after it.
fn sampled(group: &Group, path: &BlendedPath, profile: &topp::Profile) -> Trajectory {
    let n = profile.s.len();
    let points = (0..n)
        .map(|i| {
            let last = i + 1 == n;
            let (q, d, c) = path.eval(profile.s[i], last);
            let u = profile.u[if last { i - 1 } else { i }];
            let (x, speed) = (profile.x[i], profile.x[i].sqrt());
            TrajectoryPoint {
                time: profile.t[i],
                positions: q.as_slice().to_vec(),
                velocities: (&d * speed).as_slice().to_vec(),
                accelerations: (&d * u + &c * x).as_slice().to_vec(),
            }
        })
        .collect();
    Trajectory {
        joints: group.variables.iter().map(|v| v.name.clone()).collect(),
        points,
    }
}

/// The time-optimal trajectory along `waypoints` with each corner blended by at most its
/// `deviation` entry. Samples are read by cubic Hermite interpolation, which is exact on
/// the straight pieces and close on the arcs; where the interpolation overshoots a limit
/// between samples (by a fraction of a per cent, on an arc), the whole trajectory is slowed
/// by exactly the factor that brings it within ([`Trajectory::peaks`] is exact and slowing
/// by `k` divides velocities by `k`, accelerations by `k²`). The stop-and-go timing when
/// the path has no length.
pub fn time_optimal(
    group: &Group,
    waypoints: &[Vec<f64>],
    acceleration_scale: f64,
    deviations: &[f64],
) -> Trajectory {
    let lim = limits(group, acceleration_scale);
    let path = BlendedPath::with_deviations(waypoints, deviations);
    if path.pieces.is_empty() {
        return time_parameterize(group, waypoints, acceleration_scale);
    }
    let profile = topp::parameterize(&path, &lim);
    let mut traj = sampled(group, &path, &profile);
    // The ends exactly where the path's are, not where arc length and rounding put them.
    if let (Some(p), Some(w)) = (traj.points.first_mut(), waypoints.first()) {
        p.positions.clone_from(w);
    }
    if let (Some(p), Some(w)) = (traj.points.last_mut(), waypoints.last()) {
        p.positions.clone_from(w);
    }
    let (v, a) = traj.peaks();
    let over = (0..v.len())
        .map(|j| (v[j] / lim.velocity[j]).max((a[j] / lim.acceleration[j]).sqrt()))
        .fold(1.0, f64::max);
    if !traj.duration().is_finite() || !over.is_finite() {
        return time_parameterize(group, waypoints, acceleration_scale);
    }
    if over > 1.0 {
        // A hair more than the excess, so rounding cannot leave it a hair over.
        traj.slowed(over * (1.0 + 1e-9))
    } else {
        traj
    }
}

/// [`time_optimal`] kept inside the corridor `collides` checks: the parts of the trajectory
/// off the waypoints' polyline ([`off_path`], sampled `resolution` apart) are checked, the
/// polyline being checked already; while one collides, every blend is made [`SHRINK`] times
/// smaller, and at last the corners are not cut. `Err` says where even the unblended
/// trajectory collides (it cannot: it runs on the polyline).
pub fn time_optimal_checked(
    group: &Group,
    waypoints: &[Vec<f64>],
    acceleration_scale: f64,
    deviation: f64,
    resolution: f64,
    mut collides: impl FnMut(&[Vec<f64>]) -> Option<String>,
) -> Result<Trajectory, String> {
    let mut deviation = if blendable(group) { deviation } else { 0.0 };
    for attempt in 0..=SHRINKS + 1 {
        if attempt > SHRINKS {
            deviation = 0.0;
        }
        let traj = time_optimal(
            group,
            waypoints,
            acceleration_scale,
            &vec![deviation; waypoints.len()],
        );
        let why = off_path(&traj, waypoints, resolution)
            .iter()
            .find_map(|run| collides(run));
        match why {
            None => return Ok(traj),
            Some(why) if deviation == 0.0 => return Err(why),
            Some(_) => deviation *= SHRINK,
        }
    }
    unreachable!("the last attempt does not blend")
}

/// How far a sample may lie from the polyline and count as on it: rounding, not geometry.
const ON_PATH: f64 = 1e-9;

/// The parts of `traj` off the polyline through `path`: runs of its [`dense`] samples that
/// leave the polyline, each with the sample on it before and after. Checking these and the
/// polyline checks everything the trajectory runs through; a trajectory that keeps to the
/// polyline has none.
pub fn off_path(traj: &Trajectory, path: &[Vec<f64>], resolution: f64) -> Vec<Vec<Vec<f64>>> {
    let samples = dense(traj, resolution);
    let on: Vec<bool> = samples
        .iter()
        .map(|q| distance_to_polyline(q, path) <= ON_PATH)
        .collect();
    let mut runs = Vec::new();
    let mut i = 0;
    while i < samples.len() {
        if on[i] {
            i += 1;
            continue;
        }
        let start = i.saturating_sub(1);
        while i < samples.len() && !on[i] {
            i += 1;
        }
        let end = i.min(samples.len() - 1);
        runs.push(samples[start..=end].to_vec());
    }
    runs
}

/// The Euclidean distance from `q` to the nearest segment of the polyline through `path`.
fn distance_to_polyline(q: &[f64], path: &[Vec<f64>]) -> f64 {
    let to_point = |p: &[f64]| {
        q.iter()
            .zip(p)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    };
    if path.len() < 2 {
        return path.first().map_or(f64::INFINITY, |p| to_point(p));
    }
    path.windows(2)
        .map(|w| {
            let (mut len2, mut dot) = (0.0, 0.0);
            for j in 0..q.len() {
                let d = w[1][j] - w[0][j];
                len2 += d * d;
                dot += d * (q[j] - w[0][j]);
            }
            let along = if len2 > 0.0 {
                (dot / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (0..q.len())
                .map(|j| (q[j] - w[0][j] - along * (w[1][j] - w[0][j])).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Configurations of a trajectory no more than `resolution` apart in any joint (and every
/// sample), for a collision check of what the controller will follow.
pub fn dense(traj: &Trajectory, resolution: f64) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    for w in traj.points.windows(2) {
        let h = w[1].time - w[0].time;
        let step = w[0]
            .positions
            .iter()
            .zip(&w[1].positions)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // On a straight piece the samples lie on the chord; on an arc the cubic bows from it
        // by a small fraction of the step.
        let k = ((step / resolution).ceil() as usize).max(1);
        for i in 0..k {
            out.push(traj.sample(w[0].time + h * i as f64 / k as f64));
        }
    }
    if let Some(last) = traj.points.last() {
        out.push(last.positions.clone());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    // The arm alone: with the torso (0.1 m/s) in every segment, the torso's travel sets
    // the duration and there is little corner to cut.
    fn arm() -> Group {
        migu_robots::Robot::fetch()
            .unwrap()
            .group("arm")
            .unwrap()
            .clone()
    }

    fn zigzag(n: usize) -> Vec<Vec<f64>> {
        (0..6)
            .map(|k| {
                (0..n)
                    .map(|j| 0.3 * ((k * (j + 1)) as f64 * 0.9).sin())
                    .collect()
            })
            .collect()
    }

    /// Twelve waypoints along a smooth curve, as a shortcut RRT path turns gently.
    fn curve(n: usize) -> Vec<Vec<f64>> {
        (0..12)
            .map(|k| {
                (0..n)
                    .map(|j| 0.8 * (0.25 * k as f64 + j as f64).sin())
                    .collect()
            })
            .collect()
    }

    /// Blending and optimal timing make a gently turning path much faster than stopping at
    /// each waypoint, within the limits, from rest to rest, through the ends.
    #[test]
    fn optimal_timing_beats_stop_and_go_within_the_limits() {
        let g = arm();
        let w = curve(g.variables.len());
        let stop = time_parameterize(&g, &w, 2.0);
        let fast = time_optimal(&g, &w, 2.0, &vec![DEFAULT_DEVIATION; w.len()]);
        assert!(
            fast.duration() < 0.5 * stop.duration(),
            "{} against {}",
            fast.duration(),
            stop.duration()
        );
        within_limits(&fast, &limits(&g, 2.0)).unwrap();
        let (q0, v0, _) = fast.state(0.0);
        let (q1, v1, _) = fast.state(fast.duration());
        assert!(q0.iter().zip(&w[0]).all(|(a, b)| (a - b).abs() < 1e-9));
        assert!(q1.iter().zip(&w[11]).all(|(a, b)| (a - b).abs() < 1e-9));
        assert!(v0.iter().chain(&v1).all(|v| v.abs() < 1e-9));
    }

    /// Without blends the optimal timing is the stop-and-go one's duration or shorter: one
    /// joint's bang-bang per segment is what both do; TOPP-RA's grid costs a little.
    #[test]
    fn unblended_timing_matches_stop_and_go() {
        let g = arm();
        let w = zigzag(g.variables.len());
        let stop = time_parameterize(&g, &w, 2.0);
        let unblended = time_optimal(&g, &w, 2.0, &vec![0.0; w.len()]);
        let ratio = unblended.duration() / stop.duration();
        assert!((0.9..1.02).contains(&ratio), "ratio {ratio}");
    }
}

//! Time parameterisation: each segment is a synchronised trapezoidal velocity profile that
//! starts and ends at rest, within every joint's velocity and acceleration limit.

use migu_robots::robot::Group;

/// One timed sample.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryPoint {
    /// Seconds from the start.
    pub time: f64,
    /// Joint positions.
    pub positions: Vec<f64>,
    /// Joint velocities.
    pub velocities: Vec<f64>,
}

/// A timed joint trajectory.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory {
    /// Joint names, in the order of positions.
    pub joints: Vec<String>,
    /// Samples, at waypoints and at the ends of each segment's acceleration phases.
    pub points: Vec<TrajectoryPoint>,
}

impl Trajectory {
    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.time)
    }

    /// The positions at `time` (clamped to the trajectory), by cubic Hermite interpolation
    /// between the samples' positions and velocities: exact for the trapezoidal profiles
    /// [`time_parameterize`] makes, whose pieces are at most quadratic.
    pub fn sample(&self, time: f64) -> Vec<f64> {
        let pts = &self.points;
        let Some(first) = pts.first() else {
            return Vec::new();
        };
        if time <= first.time || pts.len() == 1 {
            return first.positions.clone();
        }
        let k = pts.partition_point(|p| p.time <= time);
        if k >= pts.len() {
            return pts[pts.len() - 1].positions.clone();
        }
        let (a, b) = (&pts[k - 1], &pts[k]);
        let h = b.time - a.time;
        if h <= 0.0 {
            return b.positions.clone();
        }
        let s = (time - a.time) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        (0..a.positions.len())
            .map(|j| {
                h00 * a.positions[j]
                    + h10 * h * a.velocities[j]
                    + h01 * b.positions[j]
                    + h11 * h * b.velocities[j]
            })
            .collect()
    }

    /// Refuses a trajectory that cannot be sampled: `Err` names the sample and what is
    /// wrong (not `n` positions and velocities, numbers not finite, time going back).
    pub fn check(&self, n: usize) -> Result<(), String> {
        if self.joints.len() != n {
            return Err(format!(
                "joints: expected {n} names, found {}",
                self.joints.len()
            ));
        }
        let mut last = 0.0;
        for (i, p) in self.points.iter().enumerate() {
            let at = |m: String| Err(format!("points[{i}]: {m}"));
            if p.positions.len() != n || p.velocities.len() != n {
                return at(format!("expected {n} positions and {n} velocities"));
            }
            let finite = |v: &[f64]| v.iter().all(|x| x.is_finite() && x.abs() <= 1e4);
            if !finite(&p.positions) || !finite(&p.velocities) {
                return at("expected finite positions and velocities".into());
            }
            // A day at most: a plan is not longer, and the samples stay countable.
            if !(p.time.is_finite() && p.time >= last && p.time <= 86_400.0) {
                return at(format!("time {} goes back or beyond a day", p.time));
            }
            last = p.time;
        }
        Ok(())
    }

    /// The same path `factor` times slower (times multiplied, velocities divided).
    pub fn slowed(mut self, factor: f64) -> Trajectory {
        for p in &mut self.points {
            p.time *= factor;
            for v in &mut p.velocities {
                *v /= factor;
            }
        }
        self
    }
}

/// Times a path of group positions. Acceleration limits are `acceleration_scale` times the
/// velocity limits (URDF gives no acceleration limits).
pub fn time_parameterize(group: &Group, path: &[Vec<f64>], acceleration_scale: f64) -> Trajectory {
    let vmax: Vec<f64> = group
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
    let amax: Vec<f64> = vmax
        .iter()
        .map(|v| v * acceleration_scale.max(1e-3))
        .collect();
    let joints = group.variables.iter().map(|v| v.name.clone()).collect();
    let n = vmax.len();
    let mut points = Vec::new();
    let mut t = 0.0;
    if let Some(first) = path.first() {
        points.push(TrajectoryPoint {
            time: 0.0,
            positions: first.clone(),
            velocities: vec![0.0; n],
        });
    }
    for w in path.windows(2) {
        let d: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| b - a).collect();
        // The slowest joint sets the duration; a symmetric trapezoid (or triangle) for it.
        let mut duration: f64 = 0.0;
        let mut k_slow = 0;
        for k in 0..n {
            let dist = d[k].abs();
            let tk = if dist >= vmax[k] * vmax[k] / amax[k] {
                dist / vmax[k] + vmax[k] / amax[k]
            } else {
                2.0 * (dist / amax[k]).sqrt()
            };
            if tk > duration {
                duration = tk;
                k_slow = k;
            }
        }
        if duration <= 0.0 {
            continue;
        }
        // Every joint follows the same normalised profile, scaled by its distance.
        let dist = d[k_slow].abs();
        let ta = if dist >= vmax[k_slow] * vmax[k_slow] / amax[k_slow] {
            vmax[k_slow] / amax[k_slow]
        } else {
            duration / 2.0
        };
        let peak = 1.0 / (duration - ta); // normalised peak speed (fraction of the segment per second)
        let s_at = |tt: f64| {
            if tt <= ta {
                0.5 * peak / ta * tt * tt
            } else if tt <= duration - ta {
                0.5 * peak * ta + peak * (tt - ta)
            } else {
                let r = duration - tt;
                1.0 - 0.5 * peak / ta * r * r
            }
        };
        for &tt in &[ta, duration - ta, duration] {
            let s = s_at(tt).clamp(0.0, 1.0);
            let speed = if tt >= duration - 1e-12 { 0.0 } else { peak };
            points.push(TrajectoryPoint {
                time: t + tt,
                positions: w[0].iter().zip(&d).map(|(a, dd)| a + dd * s).collect(),
                velocities: d.iter().map(|dd| dd * speed).collect(),
            });
        }
        t += duration;
    }
    points.dedup_by(|b, a| (b.time - a.time).abs() < 1e-12);
    Trajectory { joints, points }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sampling runs through every waypoint, stays between consecutive waypoints, and moves
    /// no joint faster than its limit between samples 1 ms apart.
    #[test]
    fn sampling_follows_the_profile_within_the_limits() {
        let robot = migu_robots::Robot::fetch().unwrap();
        let group = robot.group("arm").unwrap();
        let n = group.variables.len();
        let path = vec![vec![0.0; n], vec![0.5; n], vec![-0.2; n]];
        let traj = time_parameterize(group, &path, 2.0);
        let vmax: Vec<f64> = group.variables.iter().map(|v| v.limits.velocity).collect();
        let mut waypoint_times = vec![0.0];
        let mut t: f64 = 0.0;
        for w in path.windows(2) {
            let at = traj
                .points
                .iter()
                .find(|p| {
                    p.time > t + 1e-9
                        && p.positions
                            .iter()
                            .zip(&w[1])
                            .all(|(a, b)| (a - b).abs() < 1e-12)
                })
                .expect("every waypoint is a sample");
            t = at.time;
            waypoint_times.push(t);
        }
        for (w, &tw) in path.iter().zip(&waypoint_times) {
            let q = traj.sample(tw);
            assert!(q.iter().zip(w).all(|(a, b)| (a - b).abs() < 1e-9));
        }
        let steps = (traj.duration() * 1000.0).ceil() as usize;
        let mut last = traj.sample(0.0);
        for k in 1..=steps {
            let q = traj.sample(k as f64 / 1000.0);
            for j in 0..n {
                assert!((q[j] - last[j]).abs() <= vmax[j] * 1e-3 * (1.0 + 1e-6) + 1e-12);
                assert!((-0.2 - 1e-9..=0.5 + 1e-9).contains(&q[j]));
            }
            last = q;
        }
        let end = traj.sample(traj.duration() + 1.0);
        assert!(end.iter().zip(&path[2]).all(|(a, b)| (a - b).abs() < 1e-12));
        let slow = traj.clone().slowed(4.0);
        assert!((slow.duration() - 4.0 * traj.duration()).abs() < 1e-9);
        let mid = slow.sample(4.0 * waypoint_times[1]);
        assert!(mid.iter().zip(&path[1]).all(|(a, b)| (a - b).abs() < 1e-9));
    }
}

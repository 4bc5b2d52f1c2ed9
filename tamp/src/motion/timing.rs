//! Timed trajectories: samples of positions, velocities and accelerations, read between
//! samples by cubic Hermite interpolation; the stop-and-go parameterisation (each segment a
//! synchronised trapezoid from rest to rest) and the time-optimal one through blended
//! corners ([`time_optimal`]).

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
    /// Joint accelerations just after the sample (at the last, just before it); empty in
    /// files written before they were kept.
    #[serde(default)]
    pub accelerations: Vec<f64>,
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
    /// [`time_parameterize`] makes and for the straight pieces of [`time_optimal`]'s, whose
    /// positions are at most quadratic in time.
    pub fn sample(&self, time: f64) -> Vec<f64> {
        self.state(time).0
    }

    /// Positions, velocities and accelerations at `time` (clamped to the trajectory) of the
    /// cubic Hermite interpolation [`sample`](Self::sample) reads; at rest outside it.
    pub fn state(&self, time: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let pts = &self.points;
        let Some(first) = pts.first() else {
            return (Vec::new(), Vec::new(), Vec::new());
        };
        let n = first.positions.len();
        let rest = |p: &TrajectoryPoint| (p.positions.clone(), vec![0.0; n], vec![0.0; n]);
        if time <= first.time || pts.len() == 1 {
            return rest(first);
        }
        let k = pts.partition_point(|p| p.time <= time);
        if k >= pts.len() {
            return rest(&pts[pts.len() - 1]);
        }
        let (a, b) = (&pts[k - 1], &pts[k]);
        let h = b.time - a.time;
        if h <= 0.0 {
            return rest(b);
        }
        let mut out = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            let c = Cubic::new(
                a.positions[j],
                a.velocities[j],
                b.positions[j],
                b.velocities[j],
                h,
            );
            let tau = time - a.time;
            out.0[j] = c.position(tau);
            out.1[j] = c.velocity(tau);
            out.2[j] = c.acceleration(tau);
        }
        out
    }

    /// The largest velocity and acceleration of each joint over the whole interpolation,
    /// exactly: on each cubic piece the acceleration is linear (largest at an end) and the
    /// velocity quadratic (largest at an end or its vertex).
    pub fn peaks(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.joints.len();
        let (mut v, mut acc) = (vec![0.0f64; n], vec![0.0f64; n]);
        for w in self.points.windows(2) {
            let h = w[1].time - w[0].time;
            if h <= 0.0 {
                continue;
            }
            for j in 0..n {
                let c = Cubic::new(
                    w[0].positions[j],
                    w[0].velocities[j],
                    w[1].positions[j],
                    w[1].velocities[j],
                    h,
                );
                let (a0, a1) = (c.acceleration(0.0), c.acceleration(h));
                acc[j] = acc[j].max(a0.abs()).max(a1.abs());
                let mut vm = c.velocity(0.0).abs().max(c.velocity(h).abs());
                if (a0 - a1).abs() > 0.0 {
                    let vertex = a0 * h / (a0 - a1);
                    if vertex > 0.0 && vertex < h {
                        vm = vm.max(c.velocity(vertex).abs());
                    }
                }
                v[j] = v[j].max(vm);
            }
        }
        (v, acc)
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
            if !p.accelerations.is_empty() && p.accelerations.len() != n {
                return at(format!("expected {n} accelerations (or none)"));
            }
            let finite = |v: &[f64]| v.iter().all(|x| x.is_finite() && x.abs() <= 1e4);
            if !finite(&p.positions) || !finite(&p.velocities) || !finite(&p.accelerations) {
                return at("expected finite positions, velocities and accelerations".into());
            }
            // A day at most: a plan is not longer, and the samples stay countable.
            if !(p.time.is_finite() && p.time >= last && p.time <= 86_400.0) {
                return at(format!("time {} goes back or beyond a day", p.time));
            }
            last = p.time;
        }
        Ok(())
    }

    /// The same motion run backwards in time (from its end to its start).
    pub fn reversed(&self) -> Trajectory {
        let end = self.duration();
        let n = self.joints.len();
        let mut points: Vec<TrajectoryPoint> = self
            .points
            .iter()
            .rev()
            .map(|p| TrajectoryPoint {
                time: end - p.time,
                positions: p.positions.clone(),
                velocities: p.velocities.iter().map(|v| -v).collect(),
                accelerations: Vec::new(),
            })
            .collect();
        // Each sample's acceleration after it is, backwards, the one before it forwards:
        // the previous forward sample's, as the cubic between them ends.
        for k in 0..points.len() {
            let next = k + 1 < points.len();
            let t = if next { points[k].time } else { end };
            let (_, _, a) = if next {
                self.state_before(end - t)
            } else {
                self.state(0.0)
            };
            points[k].accelerations = if a.len() == n { a } else { Vec::new() };
        }
        Trajectory {
            joints: self.joints.clone(),
            points,
        }
    }

    /// [`state`](Self::state) just before `time` (on the cubic that ends there).
    fn state_before(&self, time: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        self.state(time - 1e-12 * time.abs().max(1.0))
    }

    /// The same path `factor` times slower (times multiplied, velocities divided).
    pub fn slowed(mut self, factor: f64) -> Trajectory {
        for p in &mut self.points {
            p.time *= factor;
            for v in &mut p.velocities {
                *v /= factor;
            }
            for a in &mut p.accelerations {
                *a /= factor * factor;
            }
        }
        self
    }
}

/// Times a path of group positions. Acceleration limits are `acceleration_scale` times the
/// velocity limits (URDF gives no acceleration limits).
pub fn time_parameterize(group: &Group, path: &[Vec<f64>], acceleration_scale: f64) -> Trajectory {
    let super::topp::Limits {
        velocity: vmax,
        acceleration: amax,
    } = super::optimal::limits(group, acceleration_scale);
    let joints = group.variables.iter().map(|v| v.name.clone()).collect();
    let n = vmax.len();
    let mut points = Vec::new();
    let mut t = 0.0;
    if let Some(first) = path.first() {
        points.push(TrajectoryPoint {
            time: 0.0,
            positions: first.clone(),
            velocities: vec![0.0; n],
            accelerations: vec![0.0; n],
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
        // The segment's start accelerates; each sample's acceleration is the one after it.
        if let Some(p) = points.last_mut() {
            p.accelerations = d.iter().map(|dd| dd * peak / ta).collect();
        }
        for &tt in &[ta, duration - ta, duration] {
            let s = s_at(tt).clamp(0.0, 1.0);
            let speed = if tt >= duration - 1e-12 { 0.0 } else { peak };
            let after = if tt >= duration - 1e-12 {
                0.0
            } else if tt >= duration - ta - 1e-12 {
                -peak / ta
            } else {
                0.0
            };
            points.push(TrajectoryPoint {
                time: t + tt,
                positions: w[0].iter().zip(&d).map(|(a, dd)| a + dd * s).collect(),
                velocities: d.iter().map(|dd| dd * speed).collect(),
                accelerations: d.iter().map(|dd| dd * after).collect(),
            });
        }
        t += duration;
    }
    points.dedup_by(|b, a| {
        let same = (b.time - a.time).abs() < 1e-12;
        if same {
            // Keep the later sample's acceleration: it is the one after both.
            a.accelerations = std::mem::take(&mut b.accelerations);
        }
        same
    });
    Trajectory { joints, points }
}

/// A cubic on `[0, h]` from a position and velocity at each end.
struct Cubic {
    c: [f64; 4],
}

impl Cubic {
    fn new(p0: f64, v0: f64, p1: f64, v1: f64, h: f64) -> Cubic {
        let d = p1 - p0;
        Cubic {
            c: [
                p0,
                v0,
                (3.0 * d - h * (2.0 * v0 + v1)) / (h * h),
                (-2.0 * d + h * (v0 + v1)) / (h * h * h),
            ],
        }
    }
    fn position(&self, t: f64) -> f64 {
        self.c[0] + t * (self.c[1] + t * (self.c[2] + t * self.c[3]))
    }
    fn velocity(&self, t: f64) -> f64 {
        self.c[1] + t * (2.0 * self.c[2] + 3.0 * t * self.c[3])
    }
    fn acceleration(&self, t: f64) -> f64 {
        2.0 * self.c[2] + 6.0 * t * self.c[3]
    }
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

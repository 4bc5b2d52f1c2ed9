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

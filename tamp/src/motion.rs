//! Motion planning for one group: RRT-Connect to a goal or a goal set, shortcutting, a
//! time-optimal parameterisation through blended corners within velocity and acceleration
//! limits, and an independent re-check of every returned path and trajectory.

pub mod blend;
mod optimal;
mod rrt;
mod sampler;
mod smooth;
mod timing;
pub mod topp;
mod tree;

pub use blend::BlendedPath;
pub use optimal::{
    DEFAULT_DEVIATION, LIMIT_TOLERANCE, blendable, dense, limits, off_path, time_optimal,
    time_optimal_checked, within_limits,
};
pub use rrt::{DynamicDomain, PlanFailure, RrtOptions, rrt_connect};
pub use smooth::shortcut;
pub use timing::{Trajectory, TrajectoryPoint, time_parameterize};
pub use topp::Limits;

use crate::collision::Checker;
use crate::recheck::Rechecker;
use crate::scene::Scene;
use migu_robots::Robot;

/// Statistics of one query.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct MotionStats {
    /// Seconds to the first path.
    pub plan_seconds: f64,
    /// Seconds spent shortcutting.
    pub smooth_seconds: f64,
    /// Tree nodes.
    pub nodes: usize,
    /// Configurations checked.
    pub checks: u64,
    /// Whether the direct segment sufficed.
    pub direct: bool,
}

/// A planned, smoothed, timed and re-checked motion.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Motion {
    /// Waypoints (group positions).
    pub path: Vec<Vec<f64>>,
    /// The timed trajectory.
    pub trajectory: Trajectory,
    /// Statistics.
    pub stats: MotionStats,
}

/// Plans from `start` to any of `goals` for `group` in `scene`, then shortcuts, times and
/// re-checks the path with [`Rechecker`] at `recheck_resolution`. Deterministic for a seed.
pub fn plan_motion(
    robot: &Robot,
    scene: &Scene,
    group: &str,
    start: &[f64],
    goals: &[Vec<f64>],
    opts: &RrtOptions,
) -> Result<Motion, PlanFailure> {
    let mut checker =
        Checker::new(robot, scene, group).map_err(|e| PlanFailure::Query(e.to_string()))?;
    plan_with(&mut checker, robot, scene, start, goals, opts)
}

/// As [`plan_motion`], with a checker the caller keeps between queries.
pub fn plan_with(
    checker: &mut Checker,
    robot: &Robot,
    scene: &Scene,
    start: &[f64],
    goals: &[Vec<f64>],
    opts: &RrtOptions,
) -> Result<Motion, PlanFailure> {
    let t0 = std::time::Instant::now();
    let before = checker.stats.configurations;
    let (path, nodes, direct) = rrt_connect(checker, start, goals, opts)?;
    let plan_seconds = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let path = shortcut(checker, path, opts);
    let smooth_seconds = t1.elapsed().as_secs_f64();
    let checks = checker.stats.configurations - before;
    let mut re = Rechecker::new(robot, scene, &checker.group().name)
        .map_err(|e| PlanFailure::Query(e.to_string()))?;
    if let Some(problem) = re.check_path(&path, opts.recheck_resolution) {
        return Err(PlanFailure::Recheck(problem));
    }
    let trajectory = time_optimal_checked(
        checker.group(),
        &path,
        opts.acceleration_scale,
        opts.blend_deviation,
        opts.recheck_resolution,
        |d| re.check_path(d, opts.recheck_resolution),
    )
    .map_err(|why| PlanFailure::Recheck(format!("the timed trajectory: {why}")))?;
    Ok(Motion {
        path,
        trajectory,
        stats: MotionStats {
            plan_seconds,
            smooth_seconds,
            nodes,
            checks,
            direct,
        },
    })
}

//! The plan's trajectories timed as the robot will run them. The streams time every motion
//! through its waypoints, stopping at each: during the search a motion is checked against
//! each object wherever it may stand, and a cut corner would have to be checked the same
//! way. Once a plan is found, the scene of every step is known, so each arm motion and
//! reach is retimed through blended corners ([`time_optimal_checked`]), its blends kept
//! clear of every scene it runs in (the objects where the plan has put them at that step,
//! the held one attached); the replay then checks the result like any other plan.

use super::replay::{REPLAY_RESOLUTION, corridors};
use super::{DomainSpec, Value};
use crate::motion::{RrtOptions, time_optimal_checked};
use crate::scene::Scene;
use crate::solver::TampSolution;
use migu_robots::Robot;

/// Retimes `plan`'s arm trajectories through corners blended by at most `deviation`
/// (joint-space distance); a trajectory whose blends collide at every size keeps its
/// timing through the waypoints. `Err` is a plan the replay refuses as it stands.
pub(super) fn blend_plan(
    robot: &Robot,
    scene: &Scene,
    spec: DomainSpec,
    start: &[f64],
    plan: &mut TampSolution<Value>,
    deviation: f64,
) -> Result<(), String> {
    let scale = RrtOptions::default().acceleration_scale;
    for (name, mut checkers) in corridors(robot, scene, spec, start, plan)? {
        let Some(Value::Traj {
            group,
            path,
            approach,
            approach_segments,
            timed: Some(timed),
            ..
        }) = plan.values.get_mut(&name)
        else {
            continue;
        };
        let waypoints = if *approach {
            match super::split_approach(path, *approach_segments) {
                Some((reach, _)) => reach,
                None => continue,
            }
        } else {
            path.as_slice()
        };
        // Two waypoints have no corner to cut.
        if waypoints.len() < 3 {
            continue;
        }
        let g = robot.group(group).map_err(|e| e.to_string())?;
        let blended =
            time_optimal_checked(g, waypoints, scale, deviation, REPLAY_RESOLUTION, |d| {
                checkers
                    .iter_mut()
                    .find_map(|re| re.check_path(d, REPLAY_RESOLUTION))
            });
        if let Ok(t) = blended {
            *timed = t;
        }
    }
    Ok(())
}

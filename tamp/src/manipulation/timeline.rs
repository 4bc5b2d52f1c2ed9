//! A plan as it runs: the robot's joints, its base and every object's pose at evenly spaced
//! instants, and when each action starts and ends. What a viewer draws and a controller
//! would be sent; poses come from the robot model's kinematics, nothing else.
//!
//! Motions run on their timed trajectories. A pick or place runs its path to the pre-grasp,
//! the straight approach [`APPROACH_SLOWDOWN`] times slower, closes or opens the hand, and
//! runs both back in reverse. The held object follows the tool frame at the grasp the hand
//! closed on.

use super::{DomainSpec, Value};
use crate::motion::{RrtOptions, Trajectory, time_optimal};
use crate::scene::Scene;
use crate::solver::TampSolution;
use migu_robots::Robot;
use migu_robots::robot::{Group, Variable};
use nalgebra::Isometry3;
use std::collections::BTreeMap;

/// How much slower than a free motion the straight approach to a grasp runs.
pub const APPROACH_SLOWDOWN: f64 = 4.0;

/// The most samples a timeline holds (an hour at 30 Hz is about a third of it): a plan
/// longer than that at the rate asked is refused, not laid out.
pub const MAX_SAMPLES: usize = 300_000;

/// One action of the plan, placed in time.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TimedAction {
    /// The action.
    pub action: String,
    /// Its arguments.
    pub args: Vec<String>,
    /// When it starts (s).
    pub start: f64,
    /// When it ends (s).
    pub end: f64,
}

/// Where everything is at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct TimelineSample {
    /// Seconds from the start of the plan.
    pub time: f64,
    /// The robot's root in the world.
    pub base: Isometry3<f64>,
    /// Every joint of the robot model, mimic joints filled in.
    pub joints: Vec<f64>,
    /// Every object's world pose (the held one in the hand), by lower-case name.
    pub objects: BTreeMap<String, Isometry3<f64>>,
}

/// A plan over time.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// The actions in order, back to back.
    pub actions: Vec<TimedAction>,
    /// Samples at `1 / rate` s and at the end of every trajectory, in time order.
    pub samples: Vec<TimelineSample>,
}

impl Timeline {
    /// The plan's duration (s).
    pub fn duration(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.time)
    }
}

struct Player<'a> {
    robot: &'a Robot,
    root: Isometry3<f64>,
    /// Every joint of the model.
    joints: Vec<f64>,
    base: Option<[f64; 3]>,
    objects: BTreeMap<String, Isometry3<f64>>,
    held: Option<(String, Isometry3<f64>)>,
    time: f64,
    period: f64,
    samples: Vec<TimelineSample>,
}

impl<'a> Player<'a> {
    /// At the scene's start, the robot's joints as the scene configures them.
    fn new(robot: &'a Robot, scene: &Scene, mobile: bool, rate: f64) -> Result<Self, String> {
        let start = super::replay::StartState::of(robot, scene)?;
        Ok(Player {
            robot,
            root: scene.robot.base.isometry(),
            joints: start.joints,
            base: mobile.then(|| super::world::planar_of(&scene.robot.base)),
            objects: start.poses,
            held: start.held,
            time: 0.0,
            period: 1.0 / rate.clamp(1.0, 1000.0),
            samples: Vec::new(),
        })
    }

    fn base_pose(&self) -> Isometry3<f64> {
        match self.base {
            Some([x, y, yaw]) => crate::collision::planar(x, y, yaw, self.root.translation.z),
            None => self.root,
        }
    }

    /// The tool frame in the world, by forward kinematics of every joint.
    fn tool(&self) -> Isometry3<f64> {
        let mut links = Vec::new();
        self.robot
            .model
            .forward_kinematics(&self.joints, &mut links);
        let (link, offset) = &self.robot.tool;
        self.base_pose() * links[*link] * offset
    }

    fn snapshot(&mut self, time: f64) {
        self.robot.model.apply_mimics(&mut self.joints);
        let mut objects = self.objects.clone();
        if let Some((o, g)) = &self.held {
            objects.insert(o.clone(), self.tool() * g);
        }
        self.samples.push(TimelineSample {
            time,
            base: self.base_pose(),
            joints: self.joints.clone(),
            objects,
        });
    }

    /// Runs a trajectory of `group` from now, sampling it on the common grid and at its end.
    fn play(&mut self, group: &Group, trajectory: &Trajectory) -> Result<(), String> {
        let start = self.time;
        let end = start + trajectory.duration();
        if end / self.period > MAX_SAMPLES as f64 {
            return Err(format!(
                "the plan lasts over {end:.0} s: too long to lay out at {:.0} samples a second",
                1.0 / self.period
            ));
        }
        let mut k = (start / self.period).floor() as u64 + 1;
        loop {
            let t = k as f64 * self.period;
            let last = t >= end - 1e-9;
            let at = if last { end } else { t };
            self.set(group, &trajectory.sample(at - start));
            self.snapshot(at);
            if last {
                break;
            }
            k += 1;
        }
        self.time = end;
        Ok(())
    }

    /// Sets a group's positions: joints, and the base's `[x, y, yaw]` where it has them.
    fn set(&mut self, group: &Group, q: &[f64]) {
        let mut b = self.base.unwrap_or([0.0; 3]);
        for (v, x) in group.variables.iter().zip(q) {
            match v.variable {
                Variable::Joint(j) => self.joints[j] = *x,
                Variable::BaseX => b[0] = *x,
                Variable::BaseY => b[1] = *x,
                Variable::BaseYaw => b[2] = *x,
            }
        }
        if group.has_base() {
            self.base = Some(b);
        }
    }

    fn finish(self) -> Vec<TimelineSample> {
        self.samples
    }
}

/// The timeline of one timed trajectory of `group` in `scene` (the robot starting as the
/// scene configures it), sampled `rate` times a second: what `migu motion plan` makes.
pub fn trajectory_timeline(
    robot: &Robot,
    scene: &Scene,
    group: &str,
    trajectory: &Trajectory,
    rate: f64,
) -> Result<Timeline, String> {
    let g = robot.group(group).map_err(|e| e.to_string())?;
    let mut p = Player::new(robot, scene, g.has_base(), rate)?;
    p.snapshot(0.0);
    p.play(g, trajectory)?;
    let end = p.time;
    Ok(Timeline {
        actions: vec![TimedAction {
            action: "move".into(),
            args: vec![group.to_string()],
            start: 0.0,
            end,
        }],
        samples: p.finish(),
    })
}

/// The timeline of `plan` (domain `spec`, the arm group starting at `start`) in `scene`,
/// sampled `rate` times a second. Errors name a step whose last argument is not a path.
pub fn timeline(
    robot: &Robot,
    scene: &Scene,
    spec: DomainSpec,
    start: &[f64],
    plan: &TampSolution<Value>,
    rate: f64,
) -> Result<Timeline, String> {
    let arm = robot.group(spec.arm_group).map_err(|e| e.to_string())?;
    let acceleration = RrtOptions::default().acceleration_scale;
    let mut p = Player::new(robot, scene, spec.mobile, rate)?;
    p.set(arm, start);
    p.snapshot(0.0);
    let mut actions = Vec::new();
    for (k, step) in plan.steps.iter().enumerate() {
        let at = |m: &str| {
            format!(
                "step {} ({} {}): {m}",
                k + 1,
                step.action,
                step.args.join(" ")
            )
        };
        let Some(Value::Traj {
            group,
            base,
            path,
            approach,
            approach_segments,
            timed,
            ..
        }) = step.args.last().and_then(|a| plan.value(a))
        else {
            return Err(at("its last argument is not a trajectory"));
        };
        if path.is_empty() {
            return Err(at("its trajectory has no waypoints"));
        }
        let g = robot.group(group).map_err(|e| at(&e.to_string()))?;
        let begin = p.time;
        if let Some(b) = base {
            p.base = Some(*b);
        }
        // Without a timing of its own, a path is timed through its waypoints (the corridor
        // that was checked); an approach's waypoints lie on one line of the tool.
        let unblended =
            |path: &[Vec<f64>]| time_optimal(g, path, acceleration, &vec![0.0; path.len()]);
        if !approach {
            let t = timed.clone().unwrap_or_else(|| unblended(path));
            p.play(g, &t)?;
        } else {
            let (motion, close) = super::split_approach(path, *approach_segments)
                .ok_or_else(|| at("its approach has more segments than its path"))?;
            let reach = timed.clone().unwrap_or_else(|| unblended(motion));
            p.play(g, &reach)?;
            let deviations = vec![super::APPROACH_DEVIATION; close.len()];
            let closing =
                time_optimal(g, close, acceleration, &deviations).slowed(APPROACH_SLOWDOWN);
            p.play(g, &closing)?;
            let object = step.args.first().map(|o| o.to_lowercase());
            match (step.action.as_str(), object) {
                ("pick", Some(o)) => {
                    if let Some(pose) = p.objects.remove(&o) {
                        p.held = Some((o, p.tool().inverse() * pose));
                    }
                }
                ("place", Some(o)) => {
                    if let Some((h, grasp)) = p.held.take_if(|(h, _)| *h == o) {
                        // The placement the plan names (the hand reaches it within the
                        // replay's 2 mm), else where the hand lets go.
                        let named = step.args.get(1).and_then(|a| plan.value(a));
                        let pose = named
                            .and_then(Value::isometry)
                            .filter(|_| matches!(named, Some(Value::Pose { .. })))
                            .unwrap_or_else(|| p.tool() * grasp);
                        p.objects.insert(h, pose);
                    }
                }
                _ => return Err(at("an approach of an action that is not pick or place")),
            }
            // Out the way it came in.
            p.play(g, &closing.reversed())?;
            p.play(g, &reach.reversed())?;
        }
        actions.push(TimedAction {
            action: step.action.clone(),
            args: step.args.clone(),
            start: begin,
            end: p.time,
        });
    }
    Ok(Timeline {
        actions,
        samples: p.finish(),
    })
}

//! What every stream of a scene shares: the robot (its base bounded to the scene's floor in
//! the mobile domain), the scene, the objects' shapes, IK along the arm group, the straight
//! approach to a grasp, and checkers of the robot among the static obstacles.

use super::DomainSpec;
use super::grasps::{lifted_pre_grasp, pre_grasp};
use crate::collision::{Checker, planar};
use crate::scene::{Held, Movable, Pose, Scene};
use migu_robots::model::Shape;
use migu_robots::robot::Variable;
use migu_robots::{Chain, IkOptions, IkSolver, Robot};
use nalgebra::Isometry3;
use std::collections::BTreeMap;
use std::sync::Mutex;

/// Path checks in the streams (largest joint step, rad): the replay's resolution, so a path
/// the streams accept is not refused later for a graze between samples.
pub(crate) const RESOLUTION: f64 = super::replay::REPLAY_RESOLUTION;

/// IK restarts for a pre-grasp (each from a seeded random configuration).
const APPROACH_IK_ATTEMPTS: usize = 40;

/// The group of the base alone, and of the base with torso and arm.
pub(crate) const BASE_GROUP: &str = "base";
pub(crate) const WHOLE_BODY: &str = "whole_body";

pub(crate) struct World {
    pub robot: Robot,
    pub scene: Scene,
    pub spec: DomainSpec,
    pub chain: Chain,
    /// The arm group's start positions: where the arm is while the base moves.
    pub carry: Vec<f64>,
    /// The robot's start base pose `[x, y, yaw]`.
    pub start_base: [f64; 3],
    pub shapes: BTreeMap<String, Shape>,
    /// The robot among static obstacles only (movables are tested separately): the arm
    /// group at the scene's base (tabletop), or the whole body (mobile).
    pub bare: Mutex<Checker>,
}

/// `[x, y, yaw]` of a pose.
pub(crate) fn planar_of(p: &Pose) -> [f64; 3] {
    let iso = p.isometry();
    [
        iso.translation.x,
        iso.translation.y,
        iso.rotation.euler_angles().2,
    ]
}

/// The robot with its base bounded to the scene's floor (x, y) and a continuous heading
/// over two turns (a turn-drive-turn path may cross ±π).
pub(crate) fn bounded(robot: &Robot, scene: &Scene) -> Robot {
    let (lo, hi) = scene.floor();
    let mut robot = robot.clone();
    for g in robot.groups.values_mut() {
        for v in &mut g.variables {
            let (l, u) = match v.variable {
                Variable::BaseX => (lo[0], hi[0]),
                Variable::BaseY => (lo[1], hi[1]),
                Variable::BaseYaw => (-std::f64::consts::TAU, std::f64::consts::TAU),
                Variable::Joint(_) => continue,
            };
            (v.limits.lower, v.limits.upper) = (l, u);
        }
    }
    robot
}

impl World {
    pub fn new(robot: &Robot, scene: &Scene, spec: DomainSpec) -> crate::Result<World> {
        let robot = if spec.mobile {
            bounded(robot, scene)
        } else {
            robot.clone()
        };
        let group = robot.group(spec.arm_group)?.clone();
        let mut bare_scene = scene.clone();
        bare_scene.objects.clear();
        bare_scene.held = None;
        let bare = Checker::new(
            &robot,
            &bare_scene,
            if spec.mobile {
                WHOLE_BODY
            } else {
                spec.arm_group
            },
        )?;
        let mut template = robot.reference.clone();
        for (name, v) in &scene.robot.configuration {
            template[robot.model.joint(name)?] = *v;
        }
        let carry = Checker::new(&robot, &bare_scene, spec.arm_group)?.start();
        Ok(World {
            chain: Chain::new(&robot, &group, true, &template),
            carry,
            start_base: planar_of(&scene.robot.base),
            shapes: scene
                .objects
                .iter()
                .map(|o| (o.name.to_lowercase(), o.shape.clone()))
                .collect(),
            scene: scene.clone(),
            bare: Mutex::new(bare),
            robot,
            spec,
        })
    }

    /// The robot's root in the world for a base pose (`None`: the scene's base).
    pub fn base_iso(&self, base: Option<[f64; 3]>) -> Isometry3<f64> {
        let root = self.scene.robot.base.isometry();
        match base {
            Some([x, y, yaw]) => planar(x, y, yaw, root.translation.z),
            None => root,
        }
    }

    /// The whole-body positions of an arm configuration at a base pose.
    pub fn whole(base: [f64; 3], q: &[f64]) -> Vec<f64> {
        base.iter().chain(q).copied().collect()
    }

    /// The group and positions a checker of the domain's bare or carried world takes.
    fn checked(&self, base: Option<[f64; 3]>, q: &[f64]) -> (&'static str, Vec<f64>) {
        match base {
            Some(b) if self.spec.mobile => (WHOLE_BODY, Self::whole(b, q)),
            _ => (self.spec.arm_group, q.to_vec()),
        }
    }

    /// IK of the arm group for a tool pose in the world with the base at `base`.
    pub fn ik(
        &self,
        base: Option<[f64; 3]>,
        target: &Isometry3<f64>,
        seed: u64,
        near: Option<&[f64]>,
        attempts: usize,
    ) -> Option<Vec<f64>> {
        let group = self.robot.group(self.spec.arm_group).ok()?;
        let mut solver = IkSolver::new(&self.chain, group);
        let opts = IkOptions {
            seed,
            max_attempts: attempts,
            ..Default::default()
        };
        let local = self.base_iso(base).inverse() * target;
        let sol = solver.solve(&local, near, &opts).ok()?;
        sol.into_iter().next().map(|s| s.q)
    }

    /// A pre-grasp and a grasp configuration for `tool`, joined by a straight approach that
    /// clears the static world, the object `o` carried along it too (up to just short of
    /// contact, as the replay checks it): backed off along the approach, or straight above
    /// the grasp when `lifted`.
    pub fn approach(
        &self,
        base: Option<[f64; 3]>,
        o: &str,
        tool: &Isometry3<f64>,
        grasp: &Pose,
        seed: u64,
        lifted: bool,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let pre = if lifted {
            lifted_pre_grasp(tool)
        } else {
            pre_grasp(tool)
        };
        let q_pre = self.ik(base, &pre, seed, None, APPROACH_IK_ATTEMPTS)?;
        self.approach_from(base, o, tool, grasp, q_pre, seed)
    }

    /// [`approach`](Self::approach) from a pre-grasp configuration already solved.
    pub fn approach_from(
        &self,
        base: Option<[f64; 3]>,
        o: &str,
        tool: &Isometry3<f64>,
        grasp: &Pose,
        q_pre: Vec<f64>,
        seed: u64,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let q_grasp = self.ik(base, tool, seed ^ 1, Some(&q_pre), 4)?;
        let (_, pre) = self.checked(base, &q_pre);
        let (group, grasp_q) = self.checked(base, &q_grasp);
        {
            let mut bare = self.bare.lock().expect("checker lock");
            if !bare.is_valid(&pre) || !bare.segment_valid(&pre, &grasp_q, RESOLUTION) {
                return None;
            }
        }
        let carried = self.scene_with(&BTreeMap::new(), Some((o, grasp)));
        let (_, near) = self.checked(base, &super::short_of_contact(&q_pre, &q_grasp));
        let mut checker = Checker::new(&self.robot, &carried, group).ok()?;
        if !(checker.is_valid(&near) && checker.segment_valid(&near, &pre, RESOLUTION)) {
            return None;
        }
        // The empty hand waits at the pre-grasp beside the object where it stands, before a
        // pick and after a place: clear of it there (straight above a tall object it is not).
        let mut at = BTreeMap::new();
        at.insert(
            o.to_string(),
            Pose::from_isometry(&(tool * grasp.isometry())),
        );
        let standing = self.scene_at(base, &at, None);
        let mut past = Checker::new(&self.robot, &standing, group).ok()?;
        past.is_valid(&pre).then_some((q_pre, q_grasp))
    }

    /// The scene with movables at the given poses and, optionally, an object held.
    pub fn scene_with(&self, poses: &BTreeMap<String, Pose>, held: Option<(&str, &Pose)>) -> Scene {
        let mut scene = self.scene.clone();
        scene.objects = poses
            .iter()
            .filter_map(|(name, pose)| {
                Some(Movable::new(
                    name.clone(),
                    self.shapes.get(name)?.clone(),
                    pose.clone(),
                ))
            })
            .collect();
        scene.held = None;
        if let Some((o, g)) = held
            && let Some(shape) = self.shapes.get(o)
        {
            scene
                .objects
                .push(Movable::new(o, shape.clone(), Pose::default()));
            scene.held = Some(Held {
                object: o.to_string(),
                grasp: g.clone(),
            });
        }
        scene
    }

    /// [`scene_with`](Self::scene_with) with the robot's base at `base`.
    pub fn scene_at(
        &self,
        base: Option<[f64; 3]>,
        poses: &BTreeMap<String, Pose>,
        held: Option<(&str, &Pose)>,
    ) -> Scene {
        let mut scene = self.scene_with(poses, held);
        scene.robot.base = Pose::from_isometry(&self.base_iso(base));
        scene
    }
}

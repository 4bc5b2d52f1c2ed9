//! What every stream of a scene shares: the robot (its base bounded to the scene's floor in
//! the mobile domain), the scene, the objects' shapes, IK along the arm group, the straight
//! approach to a grasp, and checkers of the robot among the static obstacles.

use super::DomainSpec;
use super::grasps::WayIn;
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

/// The largest step of the tool between two waypoints of a straight path (m), and of its
/// turn (rad).
const STRAIGHT_STEP: f64 = 0.01;
const STRAIGHT_TURN: f64 = 0.05;

/// The largest change of a joint between two waypoints of a straight path (rad): more is a
/// jump between IK branches, not a centimetre's motion.
const STRAIGHT_JUMP: f64 = 0.25;

/// Whether every segment of a path is valid (its first waypoint too).
fn path_valid(checker: &mut Checker, path: &[Vec<f64>]) -> bool {
    checker.is_valid(&path[0])
        && path
            .windows(2)
            .all(|w| checker.segment_valid(&w[0], &w[1], RESOLUTION))
}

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
    /// The objects that are solids of revolution ([`crate::scene::turns_alike`]).
    pub alike: std::collections::BTreeSet<String>,
    /// The robot among static obstacles only (movables are tested separately): the arm
    /// group at the scene's base (tabletop), or the whole body (mobile).
    pub bare: Mutex<Checker>,
    /// Approaches already found for a solid of revolution, by object, tool pose, way in and
    /// call: its placements and grasps at turns that add up to the same hand pose are the
    /// same approach, made once.
    pub approaches: Mutex<BTreeMap<ApproachKey, Option<Vec<Vec<f64>>>>>,
}

/// An approach of [`World::approaches`]: the object, the tool pose (0.1 mm and 1e-5 of
/// its quaternion), the way in, and the call.
pub(crate) type ApproachKey = (String, [i64; 7], WayIn, u64);

/// The key of an approach to `tool` for `o`.
pub(crate) fn approach_key(o: &str, tool: &Isometry3<f64>, way: WayIn, call: u64) -> ApproachKey {
    let t = tool.translation.vector;
    let mut q = *tool.rotation.quaternion();
    if q.w < 0.0 {
        q = -q;
    }
    let r = |x: f64, unit: f64| (x / unit).round() as i64;
    (
        o.to_string(),
        [
            r(t.x, 1e-4),
            r(t.y, 1e-4),
            r(t.z, 1e-4),
            r(q.i, 1e-5),
            r(q.j, 1e-5),
            r(q.k, 1e-5),
            r(q.w, 1e-5),
        ],
        way,
        call,
    )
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
            alike: scene
                .objects
                .iter()
                .filter(|o| crate::scene::turns_alike(&o.shape))
                .map(|o| o.name.to_lowercase())
                .collect(),
            scene: scene.clone(),
            bare: Mutex::new(bare),
            approaches: Mutex::new(BTreeMap::new()),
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

    /// A straight approach to `tool`: the pre-grasp configuration, then the configurations
    /// along the tool's straight line to the grasp ([`straight`](Self::straight)), clear of
    /// the static world, the object `o` carried along it too (up to just short of contact,
    /// as the replay checks it), from the pre-grasp of `way`.
    pub fn approach(
        &self,
        base: Option<[f64; 3]>,
        o: &str,
        tool: &Isometry3<f64>,
        grasp: &Pose,
        seed: u64,
        way: WayIn,
    ) -> Option<Vec<Vec<f64>>> {
        let pre = way.pre_grasp(tool);
        let q_pre = self.ik(base, &pre, seed, None, APPROACH_IK_ATTEMPTS)?;
        self.approach_from(base, o, (&pre, q_pre), tool, grasp, seed)
    }

    /// [`approach`](Self::approach) from a pre-grasp (its tool pose and configuration)
    /// already solved.
    pub fn approach_from(
        &self,
        base: Option<[f64; 3]>,
        o: &str,
        (pre_tool, q_pre): (&Isometry3<f64>, Vec<f64>),
        tool: &Isometry3<f64>,
        grasp: &Pose,
        seed: u64,
    ) -> Option<Vec<Vec<f64>>> {
        let approach = self.straight(base, pre_tool, tool, q_pre, seed)?;
        let checked = |path: &[Vec<f64>]| -> (&'static str, Vec<Vec<f64>>) {
            let group = self.checked(base, &path[0]).0;
            (
                group,
                path.iter().map(|q| self.checked(base, q).1).collect(),
            )
        };
        let (group, whole) = checked(&approach);
        {
            let mut bare = self.bare.lock().expect("checker lock");
            if !path_valid(&mut bare, &whole) {
                return None;
            }
        }
        let carried = self.scene_with(&BTreeMap::new(), Some((o, grasp)));
        let (_, near) = checked(&super::short_of_contact(&approach));
        let mut checker = Checker::new(&self.robot, &carried, group).ok()?;
        if !path_valid(&mut checker, &near) {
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
        past.is_valid(&whole[0]).then_some(approach)
    }

    /// The configurations that move the tool on a straight line from `from` to `to`, from
    /// `q_from` (at `from`): IK a centimetre (or 3°) at a time, each solve started from the
    /// waypoint before, so that the path between waypoints stays on the line (a joint-space
    /// segment between the ends bows off it, by more than a peg's clearance in a hole);
    /// `None` when a step fails or jumps between IK branches.
    pub fn straight(
        &self,
        base: Option<[f64; 3]>,
        from: &Isometry3<f64>,
        to: &Isometry3<f64>,
        q_from: Vec<f64>,
        seed: u64,
    ) -> Option<Vec<Vec<f64>>> {
        let distance = (to.translation.vector - from.translation.vector).norm();
        let angle = from.rotation.angle_to(&to.rotation);
        let steps = (distance / STRAIGHT_STEP)
            .max(angle / STRAIGHT_TURN)
            .ceil()
            .max(1.0) as usize;
        let mut path = vec![q_from];
        for k in 1..=steps {
            let target = from.lerp_slerp(to, k as f64 / steps as f64);
            let before = path.last().expect("starts with q_from");
            let q = self.ik(base, &target, seed ^ k as u64, Some(before), 1)?;
            let jump = q
                .iter()
                .zip(before)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if jump > STRAIGHT_JUMP {
                return None;
            }
            path.push(q);
        }
        Some(path)
    }

    /// Whether `path` of `group`, the base at `base`, clears the movables at `poses` (and
    /// `held` in the hand), checked every `resolution` rad: the static world and self
    /// collisions are not checked again (the path was made clear of them).
    pub fn path_clear_among(
        &self,
        base: Option<[f64; 3]>,
        group: &str,
        poses: &BTreeMap<String, Pose>,
        held: Option<(&str, &Pose)>,
        path: &[Vec<f64>],
        resolution: f64,
    ) -> bool {
        let mut scene = self.scene_at(base, poses, held);
        scene.obstacles.clear();
        crate::recheck::Rechecker::new(&self.robot, &scene, group)
            .is_ok_and(|re| re.world_only().check_path(path, resolution).is_none())
    }

    /// Whether an approach clears the movables at `poses`: the hand empty all the way in,
    /// then holding its object (`o` at grasp `g`) out again until just short of contact, as
    /// the replay checks it.
    pub fn approach_clear_among(
        &self,
        base: Option<[f64; 3]>,
        poses: &BTreeMap<String, Pose>,
        (o, g): (&str, &Pose),
        approach: &[Vec<f64>],
        resolution: f64,
    ) -> bool {
        let group = self.spec.arm_group;
        self.path_clear_among(base, group, poses, None, approach, resolution)
            && self.path_clear_among(
                base,
                group,
                poses,
                Some((o, g)),
                &super::short_of_contact(approach),
                resolution,
            )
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

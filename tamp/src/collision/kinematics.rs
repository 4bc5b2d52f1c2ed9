//! Forward kinematics for the checker's hot loop: only the joints whose child the group
//! moves, in f32 (parry's precision), straight into world poses. Links the group cannot
//! move keep the world poses computed once, in f64, from the scene's configuration.

use super::lanes::{Frame, LANES, LaneFrame, sin_cos_within_pi};
use migu_robots::model::{JointKind, RobotModel};
use migu_robots::robot::{Group, Variable};
use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use parry3d::math::{Isometry, Real};
use wide::f32x8;

/// Where a joint's position comes from.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// Fixed at the scene's configuration.
    Constant(Real),
    /// A group variable, by index.
    Variable(usize),
    /// A multiple of a group variable plus an offset (URDF mimic joints).
    Mimic {
        variable: usize,
        multiplier: Real,
        offset: Real,
    },
}

#[derive(Debug, Clone, Copy)]
enum Motion {
    Fixed,
    /// About an axis; `coordinate` names it when it is ±x, ±y or ±z (index, negative).
    Rotation {
        axis: Unit<Vector3<Real>>,
        coordinate: Option<(usize, bool)>,
    },
    Translation(Vector3<Real>),
}

/// One joint to evaluate: the child's world pose from the parent's.
#[derive(Debug, Clone)]
struct Step {
    /// The joint's index in the model.
    joint: usize,
    parent: usize,
    child: usize,
    origin: Isometry<Real>,
    /// The whole local transform, when the joint's position is a constant.
    fixed_local: Option<Isometry<Real>>,
    motion: Motion,
    source: Source,
}

/// One joint of the lane kinematics: only joints that move, each from its parent's anchor
/// (joints of constant position are folded into the origins and into the bodies).
#[derive(Debug, Clone)]
struct LaneStep {
    parent: usize,
    child: usize,
    /// The parent's pose in its anchor's frame, then the joint origin.
    origin: Frame,
    motion: Motion,
    source: Source,
    /// Whether the joint's positions lie within [-π, π], where the cheaper
    /// [`sin_cos_within_pi`] applies.
    within_pi: bool,
}

impl Source {
    /// The joint position for group positions `q`.
    #[inline]
    fn value(&self, q: &[f64]) -> Real {
        match *self {
            Source::Constant(v) => v,
            Source::Variable(k) => q[k] as Real,
            Source::Mimic {
                variable,
                multiplier,
                offset,
            } => multiplier * q[variable] as Real + offset,
        }
    }

    /// The positions it takes while the group stays within its limits (none for
    /// constants, which the lane kinematics fold away).
    fn range(&self, group: &Group) -> Option<(f64, f64)> {
        let limits = |k: usize| &group.variables[k].limits;
        match *self {
            Source::Constant(_) => None,
            Source::Variable(k) => Some((limits(k).lower, limits(k).upper)),
            Source::Mimic {
                variable,
                multiplier,
                offset,
            } => {
                let (m, o) = (f64::from(multiplier), f64::from(offset));
                let (a, b) = (
                    m * limits(variable).lower + o,
                    m * limits(variable).upper + o,
                );
                Some((a.min(b), a.max(b)))
            }
        }
    }

    /// The same per lane, from the group positions transposed (`vars[k]`: variable `k`).
    #[inline]
    fn lane_value(&self, vars: &[f32x8]) -> f32x8 {
        match *self {
            Source::Constant(v) => f32x8::splat(v),
            Source::Variable(k) => vars[k],
            Source::Mimic {
                variable,
                multiplier,
                offset,
            } => vars[variable] * f32x8::splat(multiplier) + f32x8::splat(offset),
        }
    }
}

impl LaneStep {
    /// Sines and cosines of the joint's positions in every lane.
    #[inline(always)]
    fn sin_cos(&self, vars: &[f32x8]) -> (f32x8, f32x8) {
        let angle = self.source.lane_value(vars);
        if self.within_pi {
            sin_cos_within_pi(angle)
        } else {
            angle.sin_cos()
        }
    }
}

/// World poses of a robot's links as functions of one group's positions.
#[derive(Debug, Clone)]
pub(crate) struct GroupKinematics {
    steps: Vec<Step>,
    lane_steps: Vec<LaneStep>,
    /// Per link, its anchor: the nearest link at or above it whose pose a group variable
    /// changes (or the link itself when the group cannot move it), and the link's constant
    /// pose in the anchor's frame. Only anchors get lane poses.
    anchors: Vec<(usize, Isometry3<f64>)>,
    /// Indices of the base variables (x, y, yaw) in the group, when it moves the base.
    base: Option<[Option<usize>; 3]>,
    root_pose: Isometry3<f64>,
    root_link: usize,
    /// World poses of every link; entries the group cannot move never change.
    pub poses: Vec<Isometry<Real>>,
    /// The same per lane for anchors (see [`GroupKinematics::anchor`]), for
    /// [`GroupKinematics::place_lanes`]; other links' entries are not kept up to date.
    pub lane_poses: Vec<LaneFrame>,
    /// Scratch of `place`: half angles, then their sines and cosines.
    halves: Vec<Real>,
    trig: Vec<(Real, Real)>,
}

impl GroupKinematics {
    /// Kinematics of `group` for a robot at `root_pose` with the other joints at `template`
    /// (one value per joint, mimics applied). `moved[l]` says whether the group moves link `l`;
    /// only links in `wanted` and their ancestors are computed (sensor frames are skipped).
    pub fn new(
        model: &RobotModel,
        group: &Group,
        template: &[f64],
        root_pose: Isometry3<f64>,
        moved: &[bool],
        wanted: &[bool],
    ) -> GroupKinematics {
        // Joints come parent first, so one reverse pass marks every ancestor of a wanted link.
        let mut needed = wanted.to_vec();
        for j in model.joints.iter().rev() {
            needed[j.parent] |= needed[j.child];
        }
        let variable_of = |joint: usize| {
            group
                .variables
                .iter()
                .position(|v| v.variable == Variable::Joint(joint))
        };
        let steps: Vec<Step> = model
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| moved[j.child] && needed[j.child])
            .map(|(i, j)| {
                let source = match (variable_of(i), j.mimic) {
                    (Some(k), _) => Source::Variable(k),
                    (None, Some(m)) => match variable_of(m.joint) {
                        Some(k) => Source::Mimic {
                            variable: k,
                            multiplier: m.multiplier as Real,
                            offset: m.offset as Real,
                        },
                        None => Source::Constant(template[i] as Real),
                    },
                    (None, None) => Source::Constant(template[i] as Real),
                };
                let axis = j.axis.cast::<Real>();
                let motion = match j.kind {
                    JointKind::Fixed => Motion::Fixed,
                    JointKind::Revolute | JointKind::Continuous => Motion::Rotation {
                        axis,
                        coordinate: (0..3).find_map(|k| {
                            let others_zero = (0..3).all(|i| i == k || axis[i] == 0.0);
                            (others_zero && axis[k].abs() == 1.0).then_some((k, axis[k] < 0.0))
                        }),
                    },
                    JointKind::Prismatic => Motion::Translation(axis.into_inner()),
                };
                let fixed_local = match (source, motion) {
                    (Source::Constant(_), _) | (_, Motion::Fixed) => {
                        Some(j.transform(template[i]).cast::<Real>())
                    }
                    _ => None,
                };
                Step {
                    joint: i,
                    parent: j.parent,
                    child: j.child,
                    origin: j.origin.cast::<Real>(),
                    fixed_local,
                    motion,
                    source,
                }
            })
            .collect();
        // Joints of constant position fold into their children's anchors, in f64.
        let mut anchors: Vec<(usize, Isometry3<f64>)> = (0..model.links.len())
            .map(|l| (l, Isometry3::identity()))
            .collect();
        let mut lane_steps = Vec::new();
        for s in &steps {
            let (anchor, above) = anchors[s.parent];
            let j = &model.joints[s.joint];
            if s.fixed_local.is_some() {
                anchors[s.child] = (anchor, above * j.transform(template[s.joint]));
            } else {
                lane_steps.push(LaneStep {
                    parent: anchor,
                    child: s.child,
                    origin: Frame::new(&(above * j.origin).cast::<Real>()),
                    motion: s.motion,
                    source: s.source,
                    within_pi: s.source.range(group).is_some_and(|(lo, hi)| {
                        lo >= -std::f64::consts::PI && hi <= std::f64::consts::PI
                    }),
                });
            }
        }
        let base = group.has_base().then(|| {
            let find = |want: Variable| group.variables.iter().position(|v| v.variable == want);
            [
                find(Variable::BaseX),
                find(Variable::BaseY),
                find(Variable::BaseYaw),
            ]
        });
        let mut relative = Vec::new();
        model.forward_kinematics(template, &mut relative);
        let poses: Vec<Isometry<Real>> = relative
            .iter()
            .map(|p| (root_pose * p).cast::<Real>())
            .collect();
        let lane_poses = poses
            .iter()
            .map(|p| LaneFrame::splat(&Frame::new(p)))
            .collect();
        let root_link = model
            .links
            .iter()
            .position(|l| l.parent_joint.is_none())
            .unwrap_or(0);
        GroupKinematics {
            steps,
            lane_steps,
            anchors,
            base,
            root_pose,
            root_link,
            poses,
            lane_poses,
            halves: Vec::new(),
            trig: Vec::new(),
        }
    }

    /// Link `link`'s anchor and its constant pose in the anchor's frame: the lane pose of
    /// the anchor, composed with it, is the link's lane pose.
    pub fn anchor(&self, link: usize) -> (usize, Isometry3<f64>) {
        self.anchors[link]
    }

    /// Updates the world poses of the moving links for group positions `q`.
    pub fn place(&mut self, q: &[f64]) {
        if let Some([x, y, yaw]) = self.base {
            let r = &self.root_pose;
            let value = |k: Option<usize>, default: f64| k.map_or(default, |k| q[k]);
            let pose = super::planar(
                value(x, r.translation.x),
                value(y, r.translation.y),
                value(yaw, r.rotation.euler_angles().2),
                r.translation.z,
            );
            self.poses[self.root_link] = pose.cast::<Real>();
        }
        // The half-angle sines and cosines of every rotation, eight at a time in one SIMD
        // evaluation instead of a libm call each.
        let mut halves = std::mem::take(&mut self.halves);
        halves.clear();
        for s in &self.steps {
            if let (Motion::Rotation { .. }, None) = (s.motion, s.fixed_local) {
                halves.push(0.5 * s.source.value(q));
            }
        }
        let mut trig = std::mem::take(&mut self.trig);
        trig.clear();
        for chunk in halves.chunks(LANES) {
            let mut v = [0.0; LANES];
            v[..chunk.len()].copy_from_slice(chunk);
            let (sin, cos) = f32x8::new(v).sin_cos();
            trig.extend(
                sin.to_array()
                    .into_iter()
                    .zip(cos.to_array())
                    .take(chunk.len()),
            );
        }
        let mut next = 0;
        for s in &self.steps {
            let local = match (s.fixed_local, s.motion) {
                (Some(local), _) => local,
                (None, Motion::Fixed) => s.origin,
                (None, Motion::Rotation { axis, .. }) => {
                    let (sin, cos) = trig[next];
                    next += 1;
                    let a = axis.into_inner() * sin;
                    s.origin * UnitQuaternion::new_unchecked(Quaternion::new(cos, a.x, a.y, a.z))
                }
                (None, Motion::Translation(axis)) => {
                    s.origin * Translation3::from(axis * s.source.value(q))
                }
            };
            self.poses[s.child] = self.poses[s.parent] * local;
        }
        (self.halves, self.trig) = (halves, trig);
    }

    /// Updates `lane_poses` of the moving links for one configuration per lane, given
    /// transposed: `vars[k]` holds group variable `k` in every lane.
    pub fn place_lanes(&mut self, vars: &[f32x8]) {
        if let Some([x, y, yaw]) = self.base {
            let r = self.root_pose;
            let (x0, y0, yaw0) = (
                r.translation.x,
                r.translation.y,
                r.rotation.euler_angles().2,
            );
            let pick = |k: Option<usize>, default: f64| {
                k.map_or(f32x8::splat(default as Real), |k| vars[k])
            };
            let (s, c) = pick(yaw, yaw0).sin_cos();
            self.lane_poses[self.root_link] =
                LaneFrame::planar(pick(x, x0), pick(y, y0), r.translation.z as Real, c, s);
        }
        // The frame of the last step's child stays in registers: along a chain it is the
        // next step's parent, so the chain is not read back from memory.
        let mut last: Option<(usize, LaneFrame)> = None;
        for s in &self.lane_steps {
            let parent = match last {
                Some((link, frame)) if link == s.parent => frame,
                _ => self.lane_poses[s.parent],
            };
            let frame = match s.motion {
                Motion::Rotation {
                    coordinate: Some((axis, flip)),
                    ..
                } => {
                    let (sin, cos) = s.sin_cos(vars);
                    let sin = if flip { -sin } else { sin };
                    // One instance per axis: the columns it mixes are then fixed.
                    match axis {
                        0 => parent.compose_rotated::<0>(&s.origin, cos, sin),
                        1 => parent.compose_rotated::<1>(&s.origin, cos, sin),
                        _ => parent.compose_rotated::<2>(&s.origin, cos, sin),
                    }
                }
                Motion::Rotation { axis, .. } => {
                    let (sin, cos) = s.sin_cos(vars);
                    parent
                        .compose(&s.origin)
                        .then_rotation(&axis.into_inner().into(), cos, sin)
                }
                Motion::Translation(axis) => parent
                    .compose(&s.origin)
                    .translated(&axis.into(), s.source.lane_value(vars)),
                Motion::Fixed => parent.compose(&s.origin),
            };
            self.lane_poses[s.child] = frame;
            last = Some((s.child, frame));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use migu_robots::Robot;
    use rand::SeedableRng;

    /// The lane kinematics place every link where the scalar kinematics do (through its
    /// anchor), for groups with and without the mobile base, from a base pose that is not
    /// the origin.
    #[test]
    fn lanes_match_the_scalar_kinematics() {
        let robot = Robot::fetch().unwrap();
        lanes_match(&robot, &robot.model);
    }

    /// The same for joints Fetch does not have: origins with a rotation, negative and
    /// oblique axes (each has its own lane code).
    #[test]
    fn lanes_match_for_tilted_origins_and_negative_and_oblique_axes() {
        let robot = Robot::fetch().unwrap();
        let mut model = robot.model.clone();
        let tilt = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7);
        // The arm's revolute joints, in turn: each kind twice.
        let arm = robot.group("arm_with_torso").unwrap();
        let revolute = arm.variables.iter().filter_map(|v| match v.variable {
            Variable::Joint(j) if model.joints[j].kind != JointKind::Prismatic => Some(j),
            _ => None,
        });
        for (n, j) in revolute.collect::<Vec<_>>().into_iter().take(6).enumerate() {
            let j = &mut model.joints[j];
            match n % 3 {
                0 => j.origin.rotation = tilt * j.origin.rotation,
                1 => j.axis = -j.axis,
                _ => j.axis = Unit::new_normalize(Vector3::new(0.6, -0.3, 0.74)),
            }
        }
        lanes_match(&robot, &model);
    }

    /// Joints whose positions reach beyond ±π take the general sines and cosines.
    #[test]
    fn lanes_match_for_joints_beyond_pi() {
        let mut robot = Robot::fetch().unwrap();
        for g in robot.groups.values_mut() {
            for v in g.variables.iter_mut().filter(|v| v.name.contains("roll")) {
                (v.limits.lower, v.limits.upper) = (-6.0, 6.0);
            }
        }
        let model = robot.model.clone();
        lanes_match(&robot, &model);
    }

    fn lanes_match(robot: &Robot, model: &RobotModel) {
        let mut template = robot.reference.clone();
        model.apply_mimics(&mut template);
        let root = super::super::planar(0.4, -1.2, 2.5, 0.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for name in ["arm_with_torso", "whole_body", "base"] {
            let group = robot.group(name).unwrap().clone();
            let moved = vec![true; model.links.len()];
            let wanted = vec![true; model.links.len()];
            let mut k = GroupKinematics::new(model, &group, &template, root, &moved, &wanted);
            let qs: Vec<Vec<f64>> = (0..LANES).map(|_| group.sample(&mut rng)).collect();
            let vars: Vec<f32x8> = (0..qs[0].len())
                .map(|v| f32x8::new(std::array::from_fn(|l| qs[l][v] as Real)))
                .collect();
            k.place_lanes(&vars);
            let lanes = k.lane_poses.clone();
            for (l, q) in qs.iter().enumerate() {
                k.place(q);
                for (link, pose) in k.poses.iter().enumerate() {
                    let (anchor, above) = k.anchor(link);
                    let lane = lanes[anchor].lane(l) * above.cast::<Real>();
                    let dt = (lane.translation.vector - pose.translation.vector).norm();
                    let dr = lane.rotation.angle_to(&pose.rotation);
                    assert!(
                        dt < 1e-5 && dr < 1e-4,
                        "{name}, lane {l}, {}: {dt} m, {dr} rad",
                        model.links[link].name
                    );
                }
            }
        }
    }
}

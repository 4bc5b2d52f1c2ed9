//! The tabletop streams: grasps of boxes, cylinders and spheres; placements on surfaces, on
//! other objects and near goal points; inverse kinematics with a straight approach; free
//! and holding motions (RRT-Connect among the objects where they stand); collision tests.

use super::placement::{CLEARANCE, Placements, footprint, yawed};
use super::{GROUP, TableValue};
use crate::collision::Checker;
use crate::geometry::WorldShape;
use crate::motion::RrtOptions;
use crate::motion::plan_with;
use crate::recheck::Rechecker;
use crate::scene::{Held, Movable, Pose, Scene, half_height};
use crate::stream::{Batch, FluentFact, FnGenerator, Generator, Object, Registry};
use migu_robots::model::Shape;
use migu_robots::{Chain, IkOptions, IkSolver, Robot};
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// Widest object the open gripper takes (m).
const MAX_WIDTH: f64 = 0.095;
/// How far the pre-grasp backs off along the approach (m), and how much it rises.
const APPROACH: f64 = 0.08;
const RISE: f64 = 0.03;
/// RRT-Connect samples per motion-stream call.
const MOTION_SAMPLES: usize = 8000;
/// Path checks in the streams (largest joint step, rad): the replay's resolution, so a path
/// the streams accept is not refused later for a graze between samples.
const RESOLUTION: f64 = super::replay::REPLAY_RESOLUTION;

struct World {
    robot: Robot,
    scene: Scene,
    chain: Chain,
    base: Isometry3<f64>,
    shapes: BTreeMap<String, Shape>,
    /// The robot among static obstacles only (movables are tested separately).
    bare: Mutex<Checker>,
}

impl World {
    fn ik(&self, target: &Isometry3<f64>, seed: u64, near: Option<&[f64]>) -> Option<Vec<f64>> {
        let group = self.robot.group(GROUP).ok()?;
        let mut solver = IkSolver::new(&self.chain, group);
        let opts = IkOptions {
            seed,
            max_attempts: if near.is_some() { 4 } else { 40 },
            ..Default::default()
        };
        let local = self.base.inverse() * target;
        let sol = solver.solve(&local, near, &opts).ok()?;
        sol.into_iter().next().map(|s| s.q)
    }

    /// A pre-grasp and a grasp configuration for `tool`, joined by a straight approach that
    /// clears the static world, the object `o` carried along it too (up to just short of
    /// contact, as the replay checks it).
    fn approach(
        &self,
        o: &str,
        tool: &Isometry3<f64>,
        grasp: &Pose,
        seed: u64,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let q_pre = self.ik(&pre_grasp(tool), seed, None)?;
        let q_grasp = self.ik(tool, seed ^ 1, Some(&q_pre))?;
        {
            let mut bare = self.bare.lock().expect("checker lock");
            if !bare.is_valid(&q_pre) || !bare.segment_valid(&q_pre, &q_grasp, RESOLUTION) {
                return None;
            }
        }
        let carried = self.scene_with(&BTreeMap::new(), Some((o, grasp)));
        let near = super::short_of_contact(&q_pre, &q_grasp);
        let mut checker = Checker::new(&self.robot, &carried, GROUP).ok()?;
        (checker.is_valid(&near) && checker.segment_valid(&near, &q_pre, RESOLUTION))
            .then_some((q_pre, q_grasp))
    }

    /// The scene with movables at the given poses and, optionally, an object held.
    fn scene_with(&self, poses: &BTreeMap<String, Pose>, held: Option<(&str, &Pose)>) -> Scene {
        let mut scene = self.scene.clone();
        scene.objects = poses
            .iter()
            .filter_map(|(name, pose)| {
                Some(Movable {
                    name: name.clone(),
                    shape: self.shapes.get(name)?.clone(),
                    pose: pose.clone(),
                    attributes: Default::default(),
                })
            })
            .collect();
        scene.held = None;
        if let Some((o, g)) = held {
            if let Some(shape) = self.shapes.get(o) {
                scene.objects.push(Movable {
                    name: o.to_string(),
                    shape: shape.clone(),
                    pose: Pose::default(),
                    attributes: Default::default(),
                });
                scene.held = Some(Held {
                    object: o.to_string(),
                    grasp: g.clone(),
                });
            }
        }
        scene
    }
}

fn pose_of(o: &Object<TableValue>) -> Option<Isometry3<f64>> {
    o.value().and_then(|v| v.isometry())
}

fn conf_of(o: &Object<TableValue>) -> Option<Vec<f64>> {
    match o.value() {
        Some(TableValue::Conf { q }) => Some(q.clone()),
        _ => None,
    }
}

fn name_of(o: &Object<TableValue>) -> String {
    o.symbol().unwrap_or_default().to_string()
}

/// The tool frame in the object frame for an approach direction `x` (tool x, into the
/// object), a closing direction `y` (tool y) and the grasp point.
fn tool_in_object(x: Vector3<f64>, y: Vector3<f64>, at: Vector3<f64>) -> Isometry3<f64> {
    let z = x.cross(&y);
    let r = Rotation3::from_basis_unchecked(&[x, y, z]);
    Isometry3::from_parts(
        Translation3::from(at),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// Every grasp of a shape: top grasps from above and side grasps from around, each as the
/// object's pose in the tool frame, when the width across the fingers fits.
pub fn grasps(shape: &Shape) -> Vec<(Isometry3<f64>, &'static str)> {
    let mut out = Vec::new();
    let down = -Vector3::z();
    let mut push = |x: Vector3<f64>, y: Vector3<f64>, at: Vector3<f64>, kind| {
        out.push((tool_in_object(x, y, at).inverse(), kind));
    };
    match shape {
        Shape::Box { half_extents: h } => {
            let top = Vector3::new(0.0, 0.0, (h.z - 0.03).max(0.0));
            for (axis, width) in [(Vector3::x(), 2.0 * h.x), (Vector3::y(), 2.0 * h.y)] {
                if width <= MAX_WIDTH {
                    push(down, axis, top, "top");
                    push(down, -axis, top, "top");
                }
            }
            for (approach, across, width) in [
                (Vector3::x(), Vector3::y(), 2.0 * h.y),
                (Vector3::y(), Vector3::x(), 2.0 * h.x),
            ] {
                if width <= MAX_WIDTH {
                    for s in [1.0, -1.0] {
                        push(approach * s, across * s, Vector3::zeros(), "side");
                    }
                }
            }
        }
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
            if 2.0 * radius <= MAX_WIDTH {
                let top = Vector3::new(0.0, 0.0, (length / 2.0 - 0.03).max(0.0));
                for k in 0..8 {
                    let a = k as f64 * std::f64::consts::FRAC_PI_4;
                    let d = Vector3::new(a.cos(), a.sin(), 0.0);
                    push(down, d, top, "top");
                    push(d, Vector3::z().cross(&d), Vector3::zeros(), "side");
                }
            }
        }
        Shape::Sphere { radius } => {
            if 2.0 * radius <= MAX_WIDTH {
                for k in 0..8 {
                    let a = k as f64 * std::f64::consts::FRAC_PI_4;
                    let d = Vector3::new(a.cos(), a.sin(), 0.0);
                    push(down, d, Vector3::zeros(), "top");
                    push(d, Vector3::z().cross(&d), Vector3::zeros(), "side");
                }
            }
        }
        Shape::Mesh { .. } => {}
    }
    out
}

/// Radius of a shape's footprint on its support.
/// The pre-grasp tool pose for a grasp tool pose: backed off along the approach, raised.
pub fn pre_grasp(tool: &Isometry3<f64>) -> Isometry3<f64> {
    let back = tool.rotation * Vector3::new(-APPROACH, 0.0, 0.0) + Vector3::new(0.0, 0.0, RISE);
    Translation3::from(back) * tool
}

/// IK restarts per call of the inverse-kinematics stream.
const IK_RESTARTS: u64 = 4;

/// The streams of the tabletop domain for a scene, with the robot's start for the arm.
pub fn registry(robot: &Robot, scene: &Scene) -> crate::Result<Registry<TableValue>> {
    let group = robot.group(GROUP)?.clone();
    let mut bare_scene = scene.clone();
    bare_scene.objects.clear();
    bare_scene.held = None;
    let bare = Checker::new(robot, &bare_scene, GROUP)?;
    let mut template = robot.reference.clone();
    for (name, v) in &scene.robot.configuration {
        template[robot.model.joint(name)?] = *v;
    }
    let world = Arc::new(World {
        robot: robot.clone(),
        chain: Chain::new(robot, &group, true, &template),
        base: scene.robot.base.isometry(),
        shapes: scene
            .objects
            .iter()
            .map(|o| (o.name.to_lowercase(), o.shape.clone()))
            .collect(),
        scene: scene.clone(),
        bare: Mutex::new(bare),
    });
    let mut reg = Registry::new();

    let w = world.clone();
    reg.stream("sample-grasp", 1, 1, move |call| {
        let shape = w.shapes.get(&name_of(&call.inputs[0])).cloned();
        let mut list = shape.map(|s| grasps(&s)).unwrap_or_default();
        list.shuffle(&mut ChaCha8Rng::seed_from_u64(call.seed));
        let mut it = list.into_iter().peekable();
        Box::new(FnGenerator(move || match it.next() {
            Some((g, kind)) => {
                let v = vec![TableValue::Grasp {
                    grasp: Pose::from_isometry(&g),
                    kind: kind.into(),
                }];
                if it.peek().is_some() {
                    Batch::one(v)
                } else {
                    Batch::last(v)
                }
            }
            None => Batch::done(),
        }))
    });

    let w = world.clone();
    reg.stream("sample-place", 2, 1, move |call| {
        let o = name_of(&call.inputs[0]);
        let s = name_of(&call.inputs[1]);
        let shape = w.shapes.get(&o).cloned();
        let surface = w
            .scene
            .surfaces
            .iter()
            .find(|x| x.name.to_lowercase() == s)
            .and_then(|x| w.scene.surface(&x.name))
            .map(|(x, ob)| (x.clone(), ob.clone()));
        let base = nalgebra::Point3::from(w.base.translation.vector);
        let mut placements = match (&shape, &surface) {
            (Some(shape), Some((surf, ob))) => Placements::new(shape, surf, ob, &base, call.seed),
            _ => None,
        };
        Box::new(FnGenerator(move || match &mut placements {
            Some(p) => Batch::one(vec![TableValue::Pose {
                pose: p.next_pose(),
            }]),
            None => Batch::done(), // the region cannot hold the object
        }))
    });

    let w = world.clone();
    reg.stream("sample-stack", 3, 1, move |call| {
        let shape = w.shapes.get(&name_of(&call.inputs[0])).cloned();
        let below = w.shapes.get(&name_of(&call.inputs[1])).cloned();
        let base = pose_of(&call.inputs[2]);
        let mut k = 0;
        Box::new(FnGenerator(move || {
            let (Some(s), Some(b), Some(p)) = (&shape, &below, &base) else {
                return Batch::done();
            };
            let at = p.translation.vector
                + Vector3::new(0.0, 0.0, half_height(b) + half_height(s) + CLEARANCE);
            let yaw = p.rotation.euler_angles().2 + k as f64 * std::f64::consts::FRAC_PI_2;
            k += 1;
            let v = vec![TableValue::Pose {
                pose: yawed(at, yaw),
            }];
            if k < 4 { Batch::one(v) } else { Batch::last(v) }
        }))
    });

    let w = world.clone();
    reg.stream("sample-near", 2, 1, move |call| {
        let shape = w.shapes.get(&name_of(&call.inputs[0])).cloned();
        let point = match call.inputs[1].value() {
            Some(TableValue::Point { xyz, radius }) => Some((*xyz, *radius)),
            _ => None,
        };
        let surfaces: Vec<(crate::scene::Surface, crate::scene::Obstacle)> = w
            .scene
            .surfaces
            .iter()
            .filter_map(|s| w.scene.surface(&s.name))
            .map(|(s, o)| (s.clone(), o.clone()))
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(call.seed);
        Box::new(FnGenerator(move || {
            let (Some(shape), Some((xyz, radius))) = (&shape, point) else {
                return Batch::done();
            };
            let r = footprint(shape);
            let mut any = false;
            for _ in 0..50 {
                let a = rng.random_range(0.0..std::f64::consts::TAU);
                let d = radius * rng.random::<f64>().sqrt();
                let (x, y) = (xyz[0] + d * a.cos(), xyz[1] + d * a.sin());
                for (surf, ob) in &surfaces {
                    let top = ob.pose.isometry();
                    let l = top.inverse() * nalgebra::Point3::new(x, y, 0.0);
                    let inside_raw = (surf.min[0]..=surf.max[0]).contains(&l.x)
                        && (surf.min[1]..=surf.max[1]).contains(&l.y);
                    any |= inside_raw;
                    if l.x - r >= surf.min[0]
                        && l.x + r <= surf.max[0]
                        && l.y - r >= surf.min[1]
                        && l.y + r <= surf.max[1]
                    {
                        let local = Vector3::new(
                            l.x,
                            l.y,
                            half_height(&ob.shape) + half_height(shape) + CLEARANCE,
                        );
                        let at = top * nalgebra::Point3::from(local);
                        let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                        return Batch::one(vec![TableValue::Pose {
                            pose: yawed(at.coords, yaw),
                        }]);
                    }
                }
            }
            if any { Batch::empty() } else { Batch::done() }
        }))
    });

    let w = world.clone();
    reg.stream("inverse-kinematics", 3, 2, move |call| {
        let o = name_of(&call.inputs[0]);
        let (p, g) = (pose_of(&call.inputs[1]), pose_of(&call.inputs[2]));
        let w = w.clone();
        let mut calls = 0u64;
        let seed = call.seed;
        Box::new(FnGenerator(move || {
            let (Some(p), Some(g)) = (p, g) else {
                return Batch::done();
            };
            calls += 1;
            if calls > 4 {
                return Batch::done();
            }
            let tool = p * g.inverse();
            let grasp_pose = Pose::from_isometry(&g);
            // IK knows nothing of collisions: a call tries a few restarts until the approach
            // clears the static world, so one unlucky solution does not fail the instance.
            let found = (0..IK_RESTARTS).find_map(|r| {
                let s = seed
                    .wrapping_add(calls.wrapping_mul(0x9e37_79b9))
                    .wrapping_add(r.wrapping_mul(0x85eb_ca6b));
                w.approach(&o, &tool, &grasp_pose, s)
            });
            let Some((q_pre, q_grasp)) = found else {
                return Batch::empty();
            };
            Batch::one(vec![
                TableValue::Conf { q: q_pre.clone() },
                TableValue::Traj {
                    path: vec![q_pre, q_grasp],
                    // Carried on the way out after a pick, on the way in before a place.
                    attached: Some((o.clone(), grasp_pose.clone())),
                    target: Some(o.clone()),
                    timed: None,
                    among: BTreeMap::new(),
                },
            ])
        }))
    });

    for (name, holding) in [("plan-free-motion", false), ("plan-holding-motion", true)] {
        let w = world.clone();
        let inputs = if holding { 4 } else { 2 };
        reg.stream(name, inputs, 1, move |call| {
            let poses = fluent_poses(call.fluents);
            let (q1, q2) = (conf_of(&call.inputs[0]), conf_of(&call.inputs[1]));
            let held = if holding {
                let g = call.inputs[3].value().and_then(|v| match v {
                    TableValue::Grasp { grasp, .. } => Some(grasp.clone()),
                    _ => None,
                });
                g.map(|g| (name_of(&call.inputs[2]), g))
            } else {
                None
            };
            let scene = w.scene_with(&poses, held.as_ref().map(|(o, g)| (o.as_str(), g)));
            let w = w.clone();
            let seed = call.seed;
            let mut calls = 0u64;
            Box::new(FnGenerator(move || -> Batch<TableValue> {
                calls += 1;
                let (Some(a), Some(b)) = (&q1, &q2) else {
                    return Batch::done();
                };
                if calls > 2 || (holding && held.is_none()) {
                    return Batch::done();
                }
                let Ok(mut checker) = Checker::new(&w.robot, &scene, GROUP) else {
                    return Batch::done();
                };
                let opts = RrtOptions {
                    seed: seed.wrapping_add(calls),
                    // A sample budget, not the clock: the same seed gives the same path
                    // however loaded the machine is.
                    time_limit: None,
                    max_samples: MOTION_SAMPLES,
                    resolution: RESOLUTION,
                    recheck_resolution: super::replay::REPLAY_RESOLUTION,
                    ..Default::default()
                };
                match plan_with(
                    &mut checker,
                    &w.robot,
                    &scene,
                    a,
                    std::slice::from_ref(b),
                    &opts,
                ) {
                    Ok(m) => Batch::one(vec![TableValue::Traj {
                        path: m.path,
                        attached: held.as_ref().map(|(o, g)| (o.clone(), g.clone())),
                        target: None,
                        timed: Some(m.trajectory),
                        among: poses.clone(),
                    }]),
                    Err(_) => Batch::empty(),
                }
            })) as Box<dyn Generator<TableValue>>
        });
    }

    let w = world.clone();
    reg.test("test-cfree-pose-pose", 4, move |i| {
        let (o1, o2) = (name_of(&i[0]), name_of(&i[2]));
        if o1 == o2 {
            return true;
        }
        let (Some(a), Some(b)) = (pose_of(&i[1]), pose_of(&i[3])) else {
            return false;
        };
        let (Some(s1), Some(s2)) = (w.shapes.get(&o1), w.shapes.get(&o2)) else {
            return false;
        };
        shapes_clear(&WorldShape::new(&o1, s1, &a), &WorldShape::new(&o2, s2, &b))
    });

    let w = world.clone();
    reg.test("test-cfree-traj-pose", 3, move |i| {
        let o2 = name_of(&i[1]);
        let Some(TableValue::Traj {
            path,
            attached,
            target,
            among,
            ..
        }) = i[0].value()
        else {
            return false;
        };
        if target.as_deref() == Some(o2.as_str())
            || attached.as_ref().is_some_and(|(o, _)| *o == o2)
        {
            return true;
        }
        let Some(p2) = i[2].value().and_then(|v| match v {
            TableValue::Pose { pose } => Some(pose.clone()),
            _ => None,
        }) else {
            return false;
        };
        if among.get(&o2) == Some(&p2) {
            return true; // planned and re-checked among it already
        }
        let mut poses = BTreeMap::new();
        poses.insert(o2, p2);
        let check = |held: Option<(&str, &Pose)>, path: &[Vec<f64>]| {
            let mut scene = w.scene_with(&poses, held);
            scene.obstacles.clear();
            // Self collisions were re-checked when the path was made.
            Rechecker::new(&w.robot, &scene, GROUP)
                .is_ok_and(|re| re.world_only().check_path(path, 0.02).is_none())
        };
        let held = attached.as_ref().map(|(o, g)| (o.as_str(), g));
        if target.is_some() && path.len() == 2 {
            // An approach: the robot all the way, the carried object until just short of
            // contact (as the replay checks it).
            let near = super::short_of_contact(&path[0], &path[1]);
            check(None, path) && check(held, &[path[0].clone(), near])
        } else {
            check(held, path)
        }
    });
    Ok(reg)
}

/// Object poses from `AtPose` fluents.
fn fluent_poses(fluents: &[FluentFact<TableValue>]) -> BTreeMap<String, Pose> {
    fluents
        .iter()
        .filter(|f| f.predicate == "atpose" && f.args.len() == 2)
        .filter_map(|f| match f.args[1].1.value() {
            Some(TableValue::Pose { pose }) => Some((f.args[0].0.clone(), pose.clone())),
            _ => None,
        })
        .collect()
}

/// Whether two placed shapes are clear of each other (touching within a millimetre allowed).
pub fn shapes_clear(a: &WorldShape, b: &WorldShape) -> bool {
    match parry3d::query::contact(
        &a.shape_pose,
        a.shape.as_ref(),
        &b.shape_pose,
        b.shape.as_ref(),
        0.0,
    ) {
        Ok(Some(c)) => c.dist > -1e-3,
        Ok(None) => true,
        Err(_) => !parry3d::query::intersection_test(
            &a.shape_pose,
            a.shape.as_ref(),
            &b.shape_pose,
            b.shape.as_ref(),
        )
        .unwrap_or(true),
    }
}

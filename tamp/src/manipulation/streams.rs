//! The streams of the manipulation domains, each a function of the shared [`World`]: grasps;
//! placements on surfaces, on other objects and near goal points; inverse kinematics with a
//! straight approach (tabletop) or a base pose for a grasp with the arm motion to it
//! (mobile); arm, holding and base motions among the objects where they stand; collision
//! tests. A domain registers the ones its stream file declares.

use super::base::{self, BaseSampler};
use super::grasps::WayIn;
use super::placement::{CLEARANCE, FixedAround, Placements, footprint, yawed};
use super::value::{Inputs, Value};
use super::world::{BASE_GROUP, RESOLUTION, World};
use super::{DomainSpec, object_grasps};
use crate::collision::Checker;
use crate::geometry::WorldShape;
use crate::motion::{RrtOptions, plan_with, time_optimal_checked};
use crate::recheck::Rechecker;
use crate::scene::{Pose, Scene, base_of};
use crate::stream::{Batch, Call, FluentFact, FnGenerator, Generator, Instantiated, Registry};
use migu_robots::Robot;
use nalgebra::Vector3;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::sync::Arc;

/// RRT-Connect samples per motion-stream call.
const MOTION_SAMPLES: usize = 8000;
/// IK restarts per call of the inverse-kinematics stream.
pub(super) const IK_RESTARTS: u64 = 4;

/// The streams of `spec` for a scene.
pub fn registry(
    robot: &Robot,
    scene: &Scene,
    spec: DomainSpec,
    sampler: BaseSampler,
) -> crate::Result<Registry<Value>> {
    let world = Arc::new(World::new(robot, scene, spec)?);
    let mut reg = Registry::new();
    let w = world.clone();
    reg.stream("sample-grasp", 1, 1, move |c| sample_grasp(&w, c));
    let w = world.clone();
    reg.stream("sample-place", 2, 1, move |c| sample_place(&w, c));
    let w = world.clone();
    reg.stream("sample-stack", 3, 1, move |c| sample_stack(&w, c));
    let w = world.clone();
    reg.stream("sample-near", 2, 1, move |c| sample_near(&w, c));
    if spec.mobile {
        let irm = Arc::new(migu_robots::shipped_irm(&scene.robot.name).ok());
        let w = world.clone();
        reg.stream("base-pose-for-grasp", 3, 2, move |c| {
            base_pose_for_grasp(&w, irm.clone(), sampler, c)
        });
        for (name, holding) in [
            ("plan-base-motion", false),
            ("plan-base-holding-motion", true),
        ] {
            let w = world.clone();
            reg.stream(name, if holding { 4 } else { 2 }, 1, move |c| {
                motion(&w, c, holding, true)
            });
        }
    } else {
        let w = world.clone();
        // The shoulder's reach in the world: a grasp beyond it has no IK, proved at once.
        let base = scene.robot.base.isometry();
        let reach = robot
            .group(spec.arm_group)
            .ok()
            .and_then(|g| super::arm_reach(robot, g))
            .map(|r| (r, base));
        reg.stream("inverse-kinematics", 3, 2, move |c| {
            inverse_kinematics(&w, reach, c)
        });
        for (name, holding) in [("plan-free-motion", false), ("plan-holding-motion", true)] {
            let w = world.clone();
            reg.stream(name, if holding { 4 } else { 2 }, 1, move |c| {
                motion(&w, c, holding, false)
            });
        }
    }
    let w = world.clone();
    reg.test("test-cfree-pose-pose", 4, move |name, i| {
        cfree_pose_pose(
            &w,
            &Inputs {
                stream: name,
                inputs: i,
            },
        )
    });
    let w = world;
    reg.test("test-cfree-traj-pose", 3, move |name, i| {
        cfree_traj_pose(
            &w,
            &Inputs {
                stream: name,
                inputs: i,
            },
        )
    });
    Ok(reg)
}

fn inputs<'a>(c: &'a Call<'a, Value>) -> Inputs<'a> {
    Inputs {
        stream: c.stream,
        inputs: c.inputs,
    }
}

/// A generator over a finite list, the last item marked as the last.
fn listed(list: Vec<Vec<Value>>) -> Box<dyn Generator<Value>> {
    let mut it = list.into_iter().peekable();
    Box::new(FnGenerator(move || match it.next() {
        Some(v) if it.peek().is_some() => Batch::one(v),
        Some(v) => Batch::last(v),
        None => Batch::done(),
    }))
}

fn shape_of<'w>(
    w: &'w World,
    i: &Inputs<'_>,
    k: usize,
) -> Result<(String, &'w crate::scene::Shape), crate::stream::StreamError> {
    let o = i.symbol(k)?;
    match w.shapes.get(&o) {
        Some(s) => Ok((o, s)),
        None => Err(i.unknown(format!("`{o}` is not a movable object of the scene"))),
    }
}

fn sample_grasp(w: &World, c: &Call<'_, Value>) -> Instantiated<Value> {
    let i = inputs(c);
    let (name, _) = shape_of(w, &i, 0)?;
    let object = w
        .scene
        .objects
        .iter()
        .find(|m| m.name.to_lowercase() == name)
        .ok_or_else(|| i.unknown(format!("`{name}` is not a movable object of the scene")))?;
    let mut list = object_grasps(object);
    list.shuffle(&mut ChaCha8Rng::seed_from_u64(c.seed));
    if !object.grasps.is_empty() {
        // A template turned about its axis gives grasps from every side: those that
        // approach away from the robot's base (from where it stands at the start) first.
        let base = w.base_iso(None).translation.vector;
        let at = object.pose.isometry();
        let toward = (at.translation.vector - base).xy();
        let facing = |g: &nalgebra::Isometry3<f64>| {
            let approach = (at * g.inverse()).rotation * Vector3::x();
            -approach.xy().dot(&toward) / toward.norm().max(1e-9)
        };
        list.sort_by(|a, b| facing(&a.0).total_cmp(&facing(&b.0)));
    }
    Ok(listed(
        list.into_iter()
            .map(|(g, kind)| {
                vec![Value::Grasp {
                    grasp: Pose::from_isometry(&g),
                    kind: kind.into(),
                }]
            })
            .collect(),
    ))
}

fn sample_place(w: &World, c: &Call<'_, Value>) -> Instantiated<Value> {
    let i = inputs(c);
    let (_, shape) = shape_of(w, &i, 0)?;
    let s = i.symbol(1)?;
    let (surf, ob) = w
        .scene
        .surfaces
        .iter()
        .find(|x| x.name.to_lowercase() == s)
        .and_then(|x| w.scene.surface(&x.name))
        .ok_or_else(|| i.unknown(format!("`{s}` is not a surface of the scene")))?;
    // Placements start at the region's corner nearest the robot's start.
    let b = w.base_iso(None).translation.vector;
    let robot = nalgebra::Point3::new(w.start_base[0], w.start_base[1], b.z);
    let mut placements = Placements::new(shape, surf, ob, &robot, c.seed);
    // Template grasps are fixed in the object's frame: keep its turn.
    if let Some(m) =
        w.scene.objects.iter().find(|m| {
            m.name.to_lowercase() == i.symbol(0).unwrap_or_default() && !m.grasps.is_empty()
        })
    {
        let yaw = m.pose.isometry().rotation.euler_angles().2;
        placements = placements.map(|p| p.turned(yaw));
    }
    // The fixed obstacles other than the support: a placement inside one is never used, and
    // a region they cover everywhere holds no placement at all (a proof, not a time-out).
    let name = i.symbol(0)?;
    let fixed = FixedAround::new(&w.scene, &ob.name);
    let shape = shape.clone();
    let free = move |pose: &Pose| fixed.admits(&name, &shape, pose);
    if let Some(p) = &placements
        && !p.grid().any(|pose| free(&pose))
    {
        placements = None;
    }
    Ok(Box::new(FnGenerator(move || match &mut placements {
        Some(p) => {
            for _ in 0..PLACEMENT_TRIES {
                let Some(pose) = p.next_pose() else {
                    return Batch::done(); // a point region's turns, each given once
                };
                if free(&pose) {
                    return Batch::one(vec![Value::Pose { pose }]);
                }
            }
            Batch::empty()
        }
        None => Batch::done(), // the region cannot hold the object
    })))
}

/// Placements drawn per call before the stream reports none this time.
const PLACEMENT_TRIES: usize = 64;

fn sample_stack(w: &World, c: &Call<'_, Value>) -> Instantiated<Value> {
    let i = inputs(c);
    let (_, shape) = shape_of(w, &i, 0)?;
    let (below_name, _) = shape_of(w, &i, 1)?;
    let below = w
        .scene
        .objects
        .iter()
        .find(|m| m.name.to_lowercase() == below_name)
        .ok_or_else(|| {
            i.unknown(format!(
                "`{below_name}` is not a movable object of the scene"
            ))
        })?;
    let p = i.pose(2)?;
    let at = below.stack_point(&p).coords + Vector3::new(0.0, 0.0, base_of(shape) + CLEARANCE);
    // Turned as the one below, or as it stands itself when its grasps are templates (fixed
    // in its frame); quarter turns from there, or sixteenths for a solid of revolution,
    // which stands at any.
    let name = i.symbol(0)?;
    let yaw0 = match w
        .scene
        .objects
        .iter()
        .find(|m| m.name.eq_ignore_ascii_case(&name) && !m.grasps.is_empty())
    {
        Some(m) => m.pose.isometry().rotation.euler_angles().2,
        None => p.rotation.euler_angles().2,
    };
    let turns = if w.alike.contains(&name) {
        super::placement::POINT_TURNS
    } else {
        4
    };
    Ok(listed(
        (0..turns)
            .map(|k| {
                vec![Value::Pose {
                    pose: yawed(at, yaw0 + super::placement::nearest_turn(k, turns)),
                }]
            })
            .collect(),
    ))
}

fn sample_near(w: &World, c: &Call<'_, Value>) -> Instantiated<Value> {
    let i = inputs(c);
    let (name, shape) = shape_of(w, &i, 0)?;
    let shape = shape.clone();
    // The other objects where they stand at the start: a point is tried against them, so a
    // small region beside them yields free spots first instead of one in a hundred.
    let others: Vec<WorldShape> = w
        .scene
        .objects
        .iter()
        .filter(|m| !m.name.eq_ignore_ascii_case(&name))
        .map(|m| WorldShape::new(&m.name, &m.shape, &m.pose.isometry()))
        .collect();
    let (xyz, radius, on) = i.point(1)?;
    let surfaces: Vec<(crate::scene::Surface, crate::scene::Obstacle)> = w
        .scene
        .surfaces
        .iter()
        .filter(|s| on.as_ref().is_none_or(|n| n.eq_ignore_ascii_case(&s.name)))
        .filter_map(|s| w.scene.surface(&s.name))
        .map(|(s, o)| (s.clone(), o.clone()))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(c.seed);
    Ok(Box::new(FnGenerator(move || {
        let r = footprint(&shape);
        let mut any = false;
        // The first spot on the surface, if none of the draws is clear of the others: they
        // may be moved out of the way.
        let mut blocked = None;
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
                    let local =
                        Vector3::new(l.x, l.y, surf.plane(ob) + base_of(&shape) + CLEARANCE);
                    let at = top * nalgebra::Point3::from(local);
                    let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                    let pose = yawed(at.coords, yaw);
                    let placed = WorldShape::new(&name, &shape, &pose.isometry());
                    if others.iter().all(|o| shapes_clear(&placed, o)) {
                        return Batch::one(vec![Value::Pose { pose }]);
                    }
                    blocked.get_or_insert(pose);
                }
            }
        }
        match blocked {
            Some(pose) => Batch::one(vec![Value::Pose { pose }]),
            None if any => Batch::empty(),
            None => Batch::done(),
        }
    })))
}

/// A straight approach (tabletop): the pre-grasp configuration and the path to the grasp.
fn inverse_kinematics(
    w: &Arc<World>,
    reach: Option<(super::ArmReach, nalgebra::Isometry3<f64>)>,
    c: &Call<'_, Value>,
) -> Instantiated<Value> {
    let i = inputs(c);
    let (o, _) = shape_of(w, &i, 0)?;
    let (p, g) = (i.pose(1)?, i.grasp(2)?);
    let w = w.clone();
    let mut calls = 0u64;
    let seed = c.seed;
    let tool = p * g.isometry().inverse();
    let beyond = reach.is_some_and(|(r, base)| r.excess(&base, &tool) > 0.0);
    let alike = w.alike.contains(&o);
    Ok(Box::new(FnGenerator(move || {
        calls += 1;
        if beyond {
            return Batch::done();
        }
        if calls > 4 {
            return Batch::spent();
        }
        // IK knows nothing of collisions: a call tries a few restarts until the approach
        // clears the static world, so one unlucky solution does not fail the instance. A
        // call offers every way out.
        let find = |way: WayIn| {
            (0..IK_RESTARTS).find_map(|r| {
                let s = seed
                    .wrapping_add(calls.wrapping_mul(0x9e37_79b9))
                    .wrapping_add(r.wrapping_mul(0x85eb_ca6b));
                w.approach(None, &o, &tool, &g, s, way)
            })
        };
        let solve = |way: WayIn| {
            if !alike {
                return find(way);
            }
            let key = super::world::approach_key(&o, &tool, way, calls);
            if let Some(found) = w.approaches.lock().expect("approach cache").get(&key) {
                return found.clone();
            }
            let found = find(way);
            w.approaches
                .lock()
                .expect("approach cache")
                .insert(key, found.clone());
            found
        };
        let mut paths: Vec<_> = WayIn::first(&tool).filter_map(solve).collect();
        if paths.is_empty() {
            paths.extend(solve(WayIn::Short));
        }
        let outputs: Vec<Vec<Value>> = paths
            .into_iter()
            .map(|path| {
                vec![
                    Value::Conf { q: path[0].clone() },
                    Value::Traj {
                        group: w.spec.arm_group.into(),
                        base: None,
                        approach_segments: path.len() - 1,
                        path,
                        approach: true,
                        // Carried on the way out after a pick, on the way in before a place.
                        attached: Some((o.clone(), g.clone())),
                        target: Some(o.clone()),
                        timed: None,
                        among: BTreeMap::new(),
                    },
                ]
            })
            .collect();
        Batch {
            outputs,
            exhausted: false,
            spent: false,
            in_any_state: false,
        }
    })))
}

/// A base pose for a grasp (mobile) and the arm's path there: from the carry configuration
/// to the pre-grasp (planned with the object attached, and clear of the object where it
/// stands), then the straight approach. Base poses are ranked once, tried best first.
fn base_pose_for_grasp(
    w: &Arc<World>,
    irm: Arc<Option<migu_robots::irm::InverseReachability>>,
    sampler: BaseSampler,
    c: &Call<'_, Value>,
) -> Instantiated<Value> {
    let i = inputs(c);
    let (o, _) = shape_of(w, &i, 0)?;
    let (p, g) = (i.pose(1)?, i.grasp(2)?);
    // The other objects where the fluents put them: the arm's way to the grasp is planned
    // among them, and its approach checked among them.
    let mut others = fluent_poses(c.fluents);
    others.remove(&o);
    let w = w.clone();
    let seed = c.seed;
    let mut ranked: Option<std::vec::IntoIter<base::BasePoseCandidate>> = None;
    let mut first = true;
    Ok(Box::new(FnGenerator(move || {
        let list = ranked.get_or_insert_with(|| {
            let (ranked, stats) =
                base::base_poses_for_grasp(&w, (*irm).as_ref(), sampler, &o, &p, &g, seed);
            crate::solver::trace(|| format!("   base poses for {o}: {stats:?}"));
            ranked.into_iter()
        });
        let Some(cand) = list.next() else {
            // None clear of the fixed world: so in any state.
            if first {
                return Batch::done_in_any_state();
            }
            return Batch::done(); // every ranked candidate tried: none at the map's resolution
        };
        first = false;
        // The path serves both ways: the empty hand goes past the object where it stands,
        // the hand holding it comes back. Planned among either and checked among the other:
        // the arm may sweep through the object's place while it holds it, never before.
        if !others.is_empty()
            && !w.approach_clear_among(
                Some(cand.base),
                &others,
                (&o, &g),
                &cand.approach,
                RESOLUTION,
            )
        {
            return Batch::empty();
        }
        let carried = w.scene_at(Some(cand.base), &others, Some((&o, &g)));
        let mut at = others.clone();
        at.insert(o.clone(), Pose::from_isometry(&p));
        let past = w.scene_at(Some(cand.base), &at, None);
        let opts = motion_options(seed ^ cand.drawn as u64);
        let both_ways = |plan_in: &crate::scene::Scene, check_in: &crate::scene::Scene| {
            let mut checker = Checker::new(&w.robot, plan_in, w.spec.arm_group).ok()?;
            let m = plan_with(
                &mut checker,
                &w.robot,
                plan_in,
                &w.carry,
                std::slice::from_ref(&cand.pre),
                &opts,
            )
            .ok()?;
            let clear = Rechecker::new(&w.robot, check_in, w.spec.arm_group)
                .is_ok_and(|mut re| re.check_path(&m.path, RESOLUTION).is_none());
            clear.then_some(m)
        };
        let Some(m) = both_ways(&carried, &past).or_else(|| both_ways(&past, &carried)) else {
            return Batch::empty();
        };
        let mut path = m.path;
        path.extend(cand.approach[1..].iter().cloned());
        Batch::one(vec![
            Value::BaseConf { xyyaw: cand.base },
            Value::Traj {
                group: w.spec.arm_group.into(),
                base: Some(cand.base),
                path,
                approach: true,
                approach_segments: cand.approach.len() - 1,
                attached: Some((o.clone(), g.clone())),
                target: Some(o.clone()),
                timed: Some(m.trajectory),
                among: others.clone(),
            },
        ])
    })))
}

fn motion_options(seed: u64) -> RrtOptions {
    RrtOptions {
        seed,
        // A sample budget, not the clock: the same seed gives the same path however
        // loaded the machine is.
        time_limit: None,
        max_samples: MOTION_SAMPLES,
        resolution: RESOLUTION,
        recheck_resolution: super::replay::REPLAY_RESOLUTION,
        // Timed through the waypoints: the search checks a motion against each object
        // where it may stand; the finished plan's corners are cut where the scene of that
        // step allows (`retime`).
        blend_deviation: 0.0,
        ..Default::default()
    }
}

/// A free or holding motion of the arm (tabletop) or of the base (mobile, the arm in its
/// carry configuration), among the objects where the fluents put them.
fn motion(
    w: &Arc<World>,
    c: &Call<'_, Value>,
    holding: bool,
    of_base: bool,
) -> Instantiated<Value> {
    let i = inputs(c);
    let poses = fluent_poses(c.fluents);
    let (q1, q2) = if of_base {
        (i.base(0)?.to_vec(), i.base(1)?.to_vec())
    } else {
        (i.conf(0)?, i.conf(1)?)
    };
    let held = if holding {
        Some((shape_of(w, &i, 2)?.0, i.grasp(3)?))
    } else {
        None
    };
    let held_ref = held.as_ref().map(|(o, g)| (o.as_str(), g));
    let scene = w.scene_with(&poses, held_ref);
    let w = w.clone();
    let seed = c.seed;
    let mut calls = 0u64;
    Ok(Box::new(FnGenerator(move || -> Batch<Value> {
        calls += 1;
        if calls > 2 {
            return Batch::spent();
        }
        let group = if of_base {
            BASE_GROUP
        } else {
            w.spec.arm_group
        };
        let Ok(mut checker) = Checker::new(&w.robot, &scene, group) else {
            return Batch::done();
        };
        let opts = motion_options(seed.wrapping_add(calls));
        let (path, timed) = if of_base {
            let Some(path) = drivable_base_path(&mut checker, &w.robot, &scene, &q1, &q2, &opts)
            else {
                return Batch::empty();
            };
            // Driven turn, drive, turn: timed optimally, stopping at each corner, and
            // re-checked as the replay will read it.
            let timed = Rechecker::new(&w.robot, &scene, checker.group().name.as_str())
                .ok()
                .and_then(|mut re| {
                    if re.check_path(&path, opts.recheck_resolution).is_some() {
                        return None;
                    }
                    time_optimal_checked(
                        checker.group(),
                        &path,
                        opts.acceleration_scale,
                        0.0,
                        opts.recheck_resolution,
                        |d| re.check_path(d, opts.recheck_resolution),
                    )
                    .ok()
                });
            let Some(timed) = timed else {
                return Batch::empty();
            };
            (path, timed)
        } else {
            let Ok(m) = plan_with(
                &mut checker,
                &w.robot,
                &scene,
                &q1,
                std::slice::from_ref(&q2),
                &opts,
            ) else {
                return Batch::empty();
            };
            (m.path, m.trajectory)
        };
        Batch::one(vec![Value::Traj {
            group: checker.group().name.clone(),
            base: None,
            path,
            approach: false,
            approach_segments: 1,
            attached: held.clone(),
            target: None,
            timed: Some(timed),
            among: poses.clone(),
        }])
    })))
}

/// How far the base backs straight out of a start, and stops short of a goal to drive
/// straight in, when turning there would sweep the arm or torso into furniture (m).
const STRAIGHT_OFFSETS: [f64; 3] = [0.0, 0.25, 0.5];

/// A base path from `q1` to `q2` a differential drive can follow (turns in place and
/// straight drives, each segment valid): planned in the plane, then rewritten as turn,
/// drive, turn. When that fails, it is planned again between poses backed out of `q1` and
/// short of `q2` along their headings, reached by straight drives: a base parked against a
/// table cannot turn where it stands.
fn drivable_base_path(
    checker: &mut Checker,
    robot: &Robot,
    scene: &Scene,
    q1: &[f64],
    q2: &[f64],
    opts: &RrtOptions,
) -> Option<Vec<Vec<f64>>> {
    let back = |q: &[f64], d: f64| vec![q[0] - d * q[2].cos(), q[1] - d * q[2].sin(), q[2]];
    for d in STRAIGHT_OFFSETS {
        let (a, b) = (back(q1, d), back(q2, d));
        if d > 0.0
            && !(checker.segment_valid(q1, &a, RESOLUTION)
                && checker.segment_valid(&b, q2, RESOLUTION))
        {
            continue;
        }
        let Ok(m) = plan_with(checker, robot, scene, &a, std::slice::from_ref(&b), opts) else {
            continue;
        };
        let mut waypoints = Vec::with_capacity(m.path.len() + 2);
        if d > 0.0 {
            waypoints.push(q1.to_vec());
        }
        waypoints.extend(m.path);
        if d > 0.0 {
            waypoints.push(q2.to_vec());
        }
        let path = base::turn_drive_turn(&waypoints);
        if path
            .windows(2)
            .all(|s| checker.segment_valid(&s[0], &s[1], RESOLUTION))
        {
            return Some(path);
        }
    }
    None
}

fn cfree_pose_pose(w: &World, i: &Inputs<'_>) -> Result<bool, crate::stream::StreamError> {
    let (o1, s1) = shape_of(w, i, 0)?;
    let (o2, s2) = shape_of(w, i, 2)?;
    if o1 == o2 {
        return Ok(true);
    }
    let (a, b) = (i.pose(1)?, i.pose(3)?);
    Ok(shapes_clear(
        &WorldShape::new(&o1, s1, &a),
        &WorldShape::new(&o2, s2, &b),
    ))
}

fn cfree_traj_pose(w: &World, i: &Inputs<'_>) -> Result<bool, crate::stream::StreamError> {
    let Value::Traj {
        group,
        base,
        path,
        approach,
        approach_segments,
        attached,
        target,
        among,
        ..
    } = i.traj(0)?
    else {
        unreachable!("Inputs::traj returns trajectories only");
    };
    let (o2, _) = shape_of(w, i, 1)?;
    let p2 = Pose::from_isometry(&i.pose(2)?);
    // The target is reached for (its own approach was made clear of it), the held object
    // moves with the hand.
    if target.as_deref() == Some(o2.as_str()) || attached.as_ref().is_some_and(|(o, _)| *o == o2) {
        return Ok(true);
    }
    if among.get(&o2) == Some(&p2) {
        return Ok(true); // planned and re-checked among it already
    }
    let mut poses = BTreeMap::new();
    poses.insert(o2, p2);
    let check = |held: Option<(&str, &Pose)>, path: &[Vec<f64>]| {
        w.path_clear_among(*base, group, &poses, held, path, 0.02)
    };
    let held = attached.as_ref().map(|(o, g)| (o.as_str(), g));
    let split = approach
        .then(|| super::split_approach(path, *approach_segments))
        .flatten();
    Ok(if let Some((reach, approach)) = split {
        // A motion to the pre-grasp (carried both ways), then an approach: the robot all the
        // way, the carried object until just short of contact (as the replay checks it).
        (reach.len() == 1 || check(held, reach))
            && check(None, approach)
            && check(held, &super::short_of_contact(approach))
    } else {
        check(held, path)
    })
}

/// Object poses from `AtPose` fluents.
fn fluent_poses(fluents: &[FluentFact<Value>]) -> BTreeMap<String, Pose> {
    fluents
        .iter()
        .filter(|f| f.predicate == "atpose" && f.args.len() == 2)
        .filter_map(|f| match f.args[1].1.value() {
            Some(Value::Pose { pose }) => Some((f.args[0].0.clone(), pose.clone())),
            _ => None,
        })
        .collect()
}

/// Whether two placed shapes are clear of each other (touching within a millimetre allowed).
pub fn shapes_clear(a: &WorldShape, b: &WorldShape) -> bool {
    crate::recheck::depth(&a.shape_pose, &*a.shape, &b.shape_pose, &*b.shape)
        < super::TOUCH_TOLERANCE
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fetch parked with its tucked arm beside a table top: turning where it stands sweeps
    /// the arm into the table (the TAMP benchmark's blocksworld start).
    const PARKED: &str = r#"{
      "domain": "mobile",
      "robot": {"name": "fetch", "base": {"xyz": [0.1, 0.0, 0.0]},
        "configuration": {"elbow_flex_joint": 1.72, "forearm_roll_joint": 0.0,
          "shoulder_lift_joint": 1.4, "shoulder_pan_joint": 1.32, "torso_lift_joint": 0.2,
          "upperarm_roll_joint": -0.2, "wrist_flex_joint": 1.66, "wrist_roll_joint": 0.0}},
      "obstacles": [{"name": "table_top", "shape": {"type": "box", "half_extents": [0.34, 0.42, 0.015]},
        "pose": {"xyz": [0.6, 0.0, 0.72]}}],
      "floor": {"min": [-2.0, -2.0], "max": [2.0, 2.0]},
      "goal": []
    }"#;

    #[test]
    fn a_base_that_cannot_turn_where_it_stands_backs_out_straight_first() {
        let scene = Scene::from_json("parked.json", PARKED).unwrap();
        let robot = super::super::world::bounded(&Robot::named("fetch").unwrap(), &scene);
        let mut checker = Checker::new(&robot, &scene, BASE_GROUP).unwrap();
        let (start, goal) = (vec![0.1, 0.0, 0.0], vec![-0.6, 0.8, 0.0]);
        let turned = [0.1, 0.0, 30f64.to_radians()];
        assert!(checker.is_valid(&start) && checker.is_valid(&goal));
        assert!(
            !checker.is_valid(&turned),
            "the scene must block a turn at the start"
        );
        let path = drivable_base_path(
            &mut checker,
            &robot,
            &scene,
            &start,
            &goal,
            &motion_options(7),
        )
        .expect("backing out, the base can drive there");
        assert_eq!(path[0], start);
        assert!(base::same_base(path.last().unwrap(), &goal), "{path:?}");
        // The first move drives straight back along the start's heading.
        assert!(path[1][0] < start[0] && path[1][1].abs() < 1e-9 && path[1][2] == start[2]);
        for s in path.windows(2) {
            assert!(checker.segment_valid(&s[0], &s[1], RESOLUTION), "{s:?}");
            // A differential drive's moves: a turn in place or a drive along its heading.
            let (dx, dy) = (s[1][0] - s[0][0], s[1][1] - s[0][1]);
            let turn_only = dx.hypot(dy) < 1e-9;
            let along = (s[1][2] - s[0][2]).abs() < 1e-9
                && (dx * s[0][2].sin() - dy * s[0][2].cos()).abs() < 1e-6;
            assert!(turn_only || along, "{s:?}");
        }
    }
}

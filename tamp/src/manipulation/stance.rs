//! A fixed base pose from which the arm reaches every place a task may need. A scene written
//! for another robot (the TAMP benchmark's files place a PR2) may stand the base where Fetch's
//! arm cannot finish the task: the PR2 reaches the far peg of the Hanoi table from its front
//! edge, Fetch only over the discs on the near pegs. The places are the start pose of each
//! object nothing stands on, and for each object every surface it may be put on: a point
//! surface (a peg, a target) at its point, with every object not standing there in the way; a
//! region at its centre or its point nearest the base, with the fixed world alone (a placement
//! may move away from what stands there). A place is reached when some grasp of the object
//! there has an approach by some way in clear of what is in the way.

use super::disproof::{ArmReach, grasp_excess, graspable_at};
use super::world::World;
use crate::scene::{Floor, Movable, Obstacle, Scene};
use migu_robots::Robot;
use nalgebra::{Isometry3, Point3, Translation3};
use std::collections::BTreeSet;
use std::f64::consts::TAU;

/// IK restarts per grasp and way in when trying a place (each of 40 random starts).
const RESTARTS: u64 = 2;

/// Candidates clear of the fixed world tried at most: the nearest, where a place missed
/// from all of them is most often missed from everywhere.
const MAX_TRIED: usize = 96;

/// Candidate bases: distances from the places' centroid (m) and headings around it.
const RADII: std::ops::RangeInclusive<u32> = 7..=21;
const RADIUS_STEP: f64 = 0.05;
const BEARINGS: u32 = 36;

/// Where the base stands for a task with the base fixed.
#[derive(Debug, Clone, PartialEq)]
pub enum Stance {
    /// The scene's own base reaches every place.
    Given,
    /// The candidate nearest the scene's base that reaches every place.
    Chosen {
        /// `[x, y, yaw]`.
        base: [f64; 3],
        /// The first place the scene's base misses (`` `d2` on `peg2` ``).
        missed: String,
        /// Candidates clear of the fixed world that were tried.
        tried: usize,
    },
    /// The scene's base misses a place, and no candidate reaches every place either.
    Unreached {
        /// The first place the scene's base misses.
        missed: String,
        /// Candidates clear of the fixed world that were tried.
        tried: usize,
    },
}

/// A place the task may need: an object at a pose, or on a region (the pose then depends on
/// where the base stands).
struct Place {
    what: String,
    object: usize,
    at: At,
    /// Index of the world with what is in the way.
    world: usize,
}

enum At {
    Pose(Isometry3<f64>),
    /// A region on a surface: its frame, centre and bounds in that frame, and the height
    /// of the object's origin over it.
    Region {
        top: Isometry3<f64>,
        min: [f64; 2],
        max: [f64; 2],
        z: f64,
        rotation: nalgebra::UnitQuaternion<f64>,
    },
}

impl At {
    fn poses(&self, base: &Isometry3<f64>) -> Vec<Isometry3<f64>> {
        match self {
            At::Pose(p) => vec![*p],
            At::Region {
                top,
                min,
                max,
                z,
                rotation,
            } => {
                let local = top.inverse() * Point3::from(base.translation.vector);
                [
                    Point3::new((min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0, 0.0),
                    Point3::new(
                        local.x.clamp(min[0], max[0]),
                        local.y.clamp(min[1], max[1]),
                        0.0,
                    ),
                ]
                .iter()
                .map(|p| {
                    let w = top * p;
                    Isometry3::from_parts(Translation3::new(w.x, w.y, w.z + z), *rotation)
                })
                .collect()
            }
        }
    }
}

/// The scene's base if it reaches every place the task may need, else the candidate nearest
/// it that does: bases on circles around the places' centroid, facing it, clear of the fixed
/// world, tried nearest first.
pub fn choose_stance(robot: &Robot, scene: &Scene) -> Stance {
    let Some(reach) = robot
        .group(crate::tabletop::DOMAIN.arm_group)
        .ok()
        .and_then(|g| super::arm_reach(robot, g))
    else {
        return Stance::Given;
    };
    let given = super::world::planar_of(&scene.robot.base);
    let (places, ways) = places(scene);
    if places.is_empty() {
        return Stance::Given;
    }
    let centroid = places
        .iter()
        .map(|p| {
            p.at.poses(&scene.robot.base.isometry())[0]
                .translation
                .vector
        })
        .sum::<nalgebra::Vector3<f64>>()
        / places.len() as f64;
    let candidates = candidates(given, [centroid.x, centroid.y]);
    let mut floor_scene = scene.clone();
    floor_scene.floor = Some(around(&candidates, given));
    let worlds: Vec<World> = ways
        .iter()
        .filter_map(|kept| {
            World::new(
                robot,
                &with_obstacles(&floor_scene, kept),
                crate::mobile::DOMAIN,
            )
            .ok()
        })
        .collect();
    if worlds.len() != ways.len() {
        return Stance::Given;
    }
    let mut hardest = 0;
    let missed = match first_missed(scene, &worlds, &places, &reach, given, &mut hardest) {
        None => return Stance::Given,
        Some(i) => places[i].what.clone(),
    };
    let mut tried = 0;
    for base in candidates {
        let free = {
            let mut bare = worlds[0].bare.lock().expect("checker lock");
            bare.is_valid(&World::whole(base, &worlds[0].carry))
        };
        if !free {
            continue;
        }
        if tried == MAX_TRIED {
            break;
        }
        tried += 1;
        if first_missed(scene, &worlds, &places, &reach, base, &mut hardest).is_none() {
            return Stance::Chosen {
                base,
                missed,
                tried,
            };
        }
    }
    Stance::Unreached { missed, tried }
}

/// The first place not reached from `base`, trying first the one that failed last
/// (`hardest`, updated): a candidate is most often refused by the same place.
fn first_missed(
    scene: &Scene,
    worlds: &[World],
    places: &[Place],
    reach: &ArmReach,
    base: [f64; 3],
    hardest: &mut usize,
) -> Option<usize> {
    let iso = worlds[0].base_iso(Some(base));
    let order = std::iter::once(*hardest).chain((0..places.len()).filter(|i| i != hardest));
    for i in order {
        let place = &places[i];
        let o = &scene.objects[place.object];
        let name = o.name.to_lowercase();
        let reached = place.at.poses(&iso).iter().any(|pose| {
            grasp_excess(reach, &iso, o, pose).is_some_and(|e| e <= 0.0)
                && graspable_at(&worlds[place.world], &name, o, pose, RESTARTS, Some(base))
        });
        if !reached {
            *hardest = i;
            return Some(i);
        }
    }
    None
}

/// The places of the scene, and what each world has in the way beyond the fixed world
/// (the first: nothing).
fn places(scene: &Scene) -> (Vec<Place>, Vec<Vec<Obstacle>>) {
    let mut ways: Vec<Vec<Obstacle>> = vec![Vec::new()];
    let mut world_of = |way: Vec<Obstacle>| match ways.iter().position(|w| *w == way) {
        Some(i) => i,
        None => {
            ways.push(way);
            ways.len() - 1
        }
    };
    let boxes: Vec<_> = scene
        .objects
        .iter()
        .map(|o| bounds(o, &o.pose.isometry()))
        .collect();
    let standing = |j: usize, pose: &Isometry3<f64>, name: String| Obstacle {
        name,
        shape: scene.objects[j].shape.clone(),
        pose: crate::scene::Pose::from_isometry(pose),
    };
    let at_start = |j: usize| {
        standing(
            j,
            &scene.objects[j].pose.isometry(),
            scene.objects[j].name.clone(),
        )
    };
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        // Something stands on it: over its footprint, with its bottom higher (the bounds of
        // stacked meshes may interpenetrate: a Hanoi disc's handle rises through the next).
        let covered = boxes
            .iter()
            .enumerate()
            .any(|(j, b)| j != i && overlap_xy(b, &boxes[i]) && b.mins.z > boxes[i].mins.z + 0.005);
        if !covered {
            let others = (0..scene.objects.len())
                .filter(|&j| j != i)
                .map(at_start)
                .collect();
            out.push(Place {
                what: format!("`{}` where it stands", o.name),
                object: i,
                at: At::Pose(o.pose.isometry()),
                world: world_of(others),
            });
        }
    }
    // The points that hold one stack each (pegs, targets), in the world.
    let points: Vec<(String, Point3<f64>)> = scene
        .surfaces
        .iter()
        .filter_map(|s| Some((s.name.clone(), scene.point_of(&s.name)?)))
        .collect();
    let on_a_point = |j: usize| points.iter().any(|(_, p)| contains_xy(&boxes[j], p));
    let on = |j: usize, p: &Point3<f64>| {
        let o = &scene.objects[j];
        Isometry3::from_parts(
            Translation3::new(p.x, p.y, p.z + o.origin_height()),
            o.pose.isometry().rotation,
        )
    };
    // How high over its point the highest object of a start stack stands (its bottom, m).
    let highest = (0..scene.objects.len())
        .filter_map(|j| {
            let b = &boxes[j];
            points
                .iter()
                .filter(|(_, p)| contains_xy(b, p))
                .map(|(_, p)| f64::from(b.mins.z) - p.z)
                .reduce(f64::max)
        })
        .fold(0.0, f64::max);
    // One object of each shape per surface: others of the same shape fare alike.
    let mut seen = BTreeSet::new();
    for s in &scene.surfaces {
        let Some((surface, obstacle)) = scene.surface(&s.name) else {
            continue;
        };
        let point = points.iter().find(|(name, _)| *name == s.name);
        for (i, o) in scene.objects.iter().enumerate() {
            if !scene.may_rest_on(o, &s.name) || !seen.insert((s.name.clone(), shape_key(o))) {
                continue;
            }
            let what = format!("`{}` on `{}`", o.name, s.name);
            let Some((_, p)) = point else {
                let top = obstacle.pose.isometry();
                out.push(Place {
                    what,
                    object: i,
                    at: At::Region {
                        top: top * Translation3::new(0.0, 0.0, surface.plane(obstacle)),
                        min: surface.min,
                        max: surface.max,
                        z: o.origin_height(),
                        rotation: o.pose.isometry().rotation,
                    },
                    world: 0,
                });
                continue;
            };
            // In the way: what stands clear of the points and of this place, and at every
            // other point a stack may stand on, the widest other object (stacks move from
            // point to point, so any may be occupied when this one is used).
            let pose = on(i, p);
            let b = bounds(o, &pose);
            let mut way: Vec<Obstacle> = (0..scene.objects.len())
                .filter(|&j| j != i && !on_a_point(j) && !overlap_xy(&boxes[j], &b))
                .map(at_start)
                .collect();
            let widest = (0..scene.objects.len())
                .filter(|&j| j != i)
                .max_by(|&a, &b| {
                    let w = |j: usize| {
                        let e = boxes[j].maxs - boxes[j].mins;
                        e.x.max(e.y)
                    };
                    w(a).total_cmp(&w(b))
                });
            if let Some(j) = widest {
                let here = crate::geometry::WorldShape::new(&o.name, &o.shape, &pose);
                let neighbours: Vec<Obstacle> = points
                    .iter()
                    .filter(|(name, _)| *name != s.name)
                    .map(|(name, q)| {
                        standing(j, &on(j, q), format!("{}@{name}", scene.objects[j].name))
                    })
                    .collect();
                // Where neighbouring stacks would touch the object itself, the points are
                // never all occupied while it stands here; the rule says nothing then.
                let apart = neighbours.iter().all(|n| {
                    let there =
                        crate::geometry::WorldShape::new(&n.name, &n.shape, &n.pose.isometry());
                    super::streams::shapes_clear(&here, &there)
                });
                if apart {
                    way.extend(neighbours);
                }
            }
            let world = world_of(way);
            if highest > 1e-3 {
                let mut top = pose;
                top.translation.z += highest;
                out.push(Place {
                    what: format!("{what} atop a stack as high as the start's"),
                    object: i,
                    at: At::Pose(top),
                    world,
                });
            }
            out.push(Place {
                what,
                object: i,
                at: At::Pose(pose),
                world,
            });
        }
    }
    (out, ways)
}

/// Bases at each radius and bearing around `centre`, facing it, nearest `given` first.
fn candidates(given: [f64; 3], centre: [f64; 2]) -> Vec<[f64; 3]> {
    let mut out: Vec<[f64; 3]> = RADII
        .flat_map(|r| {
            (0..BEARINGS).map(move |k| {
                let a = TAU * f64::from(k) / f64::from(BEARINGS);
                let d = f64::from(r) * RADIUS_STEP;
                let (x, y) = (centre[0] + d * a.cos(), centre[1] + d * a.sin());
                [x, y, (centre[1] - y).atan2(centre[0] - x)]
            })
        })
        .collect();
    let far = |b: &[f64; 3]| (b[0] - given[0]).hypot(b[1] - given[1]);
    out.sort_by(|a, b| far(a).total_cmp(&far(b)));
    out
}

/// A floor holding every candidate and the scene's base.
fn around(candidates: &[[f64; 3]], given: [f64; 3]) -> Floor {
    let (mut min, mut max) = ([given[0], given[1]], [given[0], given[1]]);
    for b in candidates {
        for k in 0..2 {
            min[k] = min[k].min(b[k] - 0.5);
            max[k] = max[k].max(b[k] + 0.5);
        }
    }
    Floor { min, max }
}

/// The scene with `way` among its fixed obstacles.
fn with_obstacles(scene: &Scene, way: &[Obstacle]) -> Scene {
    let mut out = scene.clone();
    out.held = None;
    out.obstacles.extend(way.iter().cloned());
    out
}

/// What decides how an object fares at a place: its shape's extents as it stands (0.1 mm).
fn shape_key(o: &Movable) -> [i64; 3] {
    let b = bounds(o, &o.pose.isometry());
    let e = b.maxs - b.mins;
    [e.x, e.y, e.z].map(|v| (f64::from(v) * 1e4).round() as i64)
}

fn bounds(o: &Movable, pose: &Isometry3<f64>) -> parry3d::bounding_volume::Aabb {
    crate::geometry::WorldShape::new(&o.name, &o.shape, pose).aabb
}

fn contains_xy(b: &parry3d::bounding_volume::Aabb, p: &Point3<f64>) -> bool {
    let (x, y) = (p.x as f32, p.y as f32);
    b.mins.x <= x && x <= b.maxs.x && b.mins.y <= y && y <= b.maxs.y
}

fn overlap_xy(a: &parry3d::bounding_volume::Aabb, b: &parry3d::bounding_volume::Aabb) -> bool {
    a.mins.x < b.maxs.x && b.mins.x < a.maxs.x && a.mins.y < b.maxs.y && b.mins.y < a.maxs.y
}

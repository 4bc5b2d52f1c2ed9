//! Randomised tabletop tasks for the end-to-end benchmark: a table with three regions,
//! objects of a few categories and colours arranged to be semantically ambiguous (several
//! of the target's category, apart), geometrically ambiguous (other categories close to
//! it) or both, and one of four requests: pick it up, put it in a region, on a tray, or
//! next to a plate.

use super::contract::NEXT_TO_GAP;
use crate::render::RenderRequest;
use migu_tamp::manipulation::footprint;
use migu_tamp::scene::{Movable, Obstacle, Pose, RobotSpec, Scene, Shape, Surface, half_height};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The tabletop start of the arm (tucked beside the torso, as the fixed scenes use).
pub use migu_tamp::tabletop::FETCH_TUCKED as START;

const CATEGORIES: [(&str, Shape); 5] = [
    (
        "bottle",
        Shape::Cylinder {
            radius: 0.03,
            length: 0.2,
        },
    ),
    (
        "cup",
        Shape::Cylinder {
            radius: 0.04,
            length: 0.1,
        },
    ),
    (
        "can",
        Shape::Cylinder {
            radius: 0.033,
            length: 0.12,
        },
    ),
    ("apple", Shape::Sphere { radius: 0.035 }),
    (
        "box",
        Shape::Box {
            half_extents: Vector3::new(0.03, 0.03, 0.04),
        },
    ),
];
const COLOURS: [&str; 5] = ["red", "green", "blue", "yellow", "white"];
const TABLE_X: f64 = 0.95;
const TOP: f64 = 0.74;
/// Where the arm reaches on the table (world x) and how wide the table's front is (y).
const REACH_X: (f64, f64) = (0.58, 0.72);
const HALF_WIDTH: f64 = 0.36;

/// What the person asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Request {
    Pick,
    Region,
    Tray,
    NextTo,
}

fn movable(
    name: &str,
    shape: &Shape,
    xy: [f64; 2],
    attributes: &[(&str, serde_json::Value)],
) -> Movable {
    Movable {
        attributes: attributes
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect(),
        ..Movable::new(
            name,
            shape.clone(),
            Pose {
                xyz: [xy[0], xy[1], TOP + half_height(shape)],
                ..Default::default()
            },
        )
    }
}

/// A free spot for a footprint of radius `r`: near `around` (within `ring`) when given.
fn spot(
    rng: &mut ChaCha8Rng,
    placed: &[(f64, f64, f64)],
    r: f64,
    around: Option<([f64; 2], (f64, f64))>,
) -> Option<[f64; 2]> {
    for _ in 0..200 {
        let [x, y] = match around {
            Some(([cx, cy], (lo, hi))) => {
                let a = rng.random_range(0.0..std::f64::consts::TAU);
                let d = rng.random_range(lo..hi);
                [cx + d * a.cos(), cy + d * a.sin()]
            }
            None => [
                rng.random_range(REACH_X.0..REACH_X.1),
                rng.random_range(-HALF_WIDTH..HALF_WIDTH),
            ],
        };
        let on_table =
            (REACH_X.0 - 0.02..=REACH_X.1 + 0.02).contains(&x) && y.abs() + r <= HALF_WIDTH + 0.03;
        let free = placed
            .iter()
            .all(|&(px, py, pr)| (x - px).hypot(y - py) >= r + pr + 0.025);
        if on_table && free {
            return Some([x, y]);
        }
    }
    None
}

/// Task `index` of the set made with `seed`: the scene and what the person asks for.
/// `None` when the draw leaves no room (the caller takes the next draw).
pub fn tabletop_task(
    seed: u64,
    index: usize,
    attempt: usize,
) -> Option<(Scene, RenderRequest, String)> {
    let mut rng = ChaCha8Rng::seed_from_u64(
        seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ ((index as u64) << 8) ^ attempt as u64,
    );
    let ambiguity = ["semantic", "geometric", "both"][index % 3];
    let request = [
        Request::Pick,
        Request::Region,
        Request::Tray,
        Request::NextTo,
    ][(index / 3) % 4];
    let (cat, shape) = &CATEGORIES[rng.random_range(0..CATEGORIES.len())];
    let mut objects: Vec<Movable> = Vec::new();
    let mut placed: Vec<(f64, f64, f64)> = Vec::new();
    let r = footprint(shape);
    let target_xy = spot(&mut rng, &placed, r, None)?;
    let colour = |rng: &mut ChaCha8Rng| COLOURS[rng.random_range(0..COLOURS.len())];
    let c0 = colour(&mut rng);
    objects.push(movable(
        &format!("{cat}_0"),
        shape,
        target_xy,
        &[("category", (*cat).into()), ("color", c0.into())],
    ));
    placed.push((target_xy[0], target_xy[1], r));
    // The tray or plate first, with room around it, so that the distractors do not crowd it.
    let dish = match request {
        Request::Tray | Request::NextTo => {
            let (name, half, stackable) = if request == Request::Tray {
                ("tray", Vector3::new(0.07, 0.07, 0.01), true)
            } else {
                ("plate", Vector3::new(0.065, 0.065, 0.008), false)
            };
            let s = Shape::Box { half_extents: half };
            let room = footprint(&s) + if stackable { 0.0 } else { 0.05 };
            let xy = spot(&mut rng, &placed, room, None)?;
            placed.push((xy[0], xy[1], room));
            let c = colour(&mut rng);
            Some(movable(
                name,
                &s,
                xy,
                &[
                    ("category", name.into()),
                    ("color", c.into()),
                    ("stackable", stackable.into()),
                ],
            ))
        }
        _ => None,
    };
    // Distractors: the target's category (semantic), others close by (geometric), or the
    // same category close by (both).
    let n = rng.random_range(2..=4);
    let mut counts = std::collections::BTreeMap::new();
    counts.insert(*cat, 1usize);
    for k in 0..n {
        let same = match ambiguity {
            "semantic" => k < 2,
            "geometric" => false,
            _ => k == 0,
        };
        let (dcat, dshape) = if same {
            (cat, shape)
        } else {
            let others: Vec<&(&str, Shape)> = CATEGORIES.iter().filter(|(c, _)| c != cat).collect();
            let (c, s) = others[rng.random_range(0..others.len())];
            (c, s)
        };
        let dr = footprint(dshape);
        let close = ambiguity != "semantic" && k < 2;
        let around = close.then_some((target_xy, (r + dr + 0.03, r + dr + 0.08)));
        let Some(xy) = spot(&mut rng, &placed, dr, around) else {
            continue;
        };
        let i = counts.entry(*dcat).or_insert(0);
        let name = format!("{dcat}_{i}");
        *i += 1;
        // Same-category objects differ in colour, so a question can tell them apart.
        let mut c = colour(&mut rng);
        while same && c == c0 {
            c = colour(&mut rng);
        }
        objects.push(movable(
            &name,
            dshape,
            xy,
            &[("category", (*dcat).into()), ("color", c.into())],
        ));
        placed.push((xy[0], xy[1], dr));
    }
    objects.extend(dish.clone());
    // Names numbered in a random order and the list shuffled: neither tells the target.
    let target_index = {
        use rand::seq::SliceRandom;
        let mut order: Vec<usize> = (0..objects.len()).collect();
        order.shuffle(&mut rng);
        let mut by_cat: std::collections::BTreeMap<String, usize> = Default::default();
        for &i in &order {
            let cat = objects[i].attributes["category"]
                .as_str()
                .unwrap_or("object")
                .to_string();
            let n = by_cat.entry(cat.clone()).or_default();
            objects[i].name = format!("{cat}_{n}");
            *n += 1;
        }
        let target_name = objects[0].name.clone();
        objects.shuffle(&mut rng);
        objects
            .iter()
            .position(|o| o.name == target_name)
            .unwrap_or(0)
    };
    let target = objects[target_index].name.clone();
    let point_moved = rng.random_bool(0.5);
    let (req, goal_text) = match request {
        Request::Pick => (
            RenderRequest {
                target: target.clone(),
                moved: None,
                point_moved: false,
            },
            "pick",
        ),
        Request::Region => {
            let side = if target_xy[1] > 0.0 { "right" } else { "left" };
            (
                RenderRequest {
                    target: side.into(),
                    moved: Some(target.clone()),
                    point_moved,
                },
                "region",
            )
        }
        Request::Tray | Request::NextTo => {
            let stackable = request == Request::Tray;
            let cat = if stackable { "tray" } else { "plate" };
            let name = objects
                .iter()
                .find(|o| o.attributes.get("category").and_then(|v| v.as_str()) == Some(cat))
                .map(|o| o.name.clone())?;
            (
                RenderRequest {
                    target: name,
                    moved: Some(target.clone()),
                    point_moved,
                },
                if stackable { "tray" } else { "next_to" },
            )
        }
    };
    let surface = |name: &str, y: (f64, f64)| Surface {
        name: name.into(),
        on: "table".into(),
        min: [-0.38, y.0],
        max: [-0.17, y.1],
        z: None,
        holds: Default::default(),
    };
    let scene = Scene {
        domain: Default::default(),
        floor: None,
        robot: RobotSpec {
            name: "fetch".into(),
            base: Pose::default(),
            configuration: START.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        },
        obstacles: vec![Obstacle {
            name: "table".into(),
            shape: Shape::Box {
                half_extents: Vector3::new(0.4, 0.6, 0.37),
            },
            pose: Pose {
                xyz: [TABLE_X, 0.0, 0.37],
                ..Default::default()
            },
        }],
        // Regions apart, as "the left side" and "the right side" of a table are.
        surfaces: vec![
            surface("left", (0.2, 0.45)),
            surface("middle", (-0.09, 0.09)),
            surface("right", (-0.45, -0.2)),
        ],
        objects,
        held: None,
        points: Default::default(),
        cameras: Default::default(),
        goal: Vec::new(),
        stages: Vec::new(),
        feasible: true,
    };
    // The true goal must be reachable by some placement: room for the moved object on a
    // surface, next to the dish or on the named side, clear of everything else.
    let room = match (&req.moved, request) {
        (Some(moved), Request::NextTo) => {
            let beside = scene.objects.iter().find(|o| o.name == req.target)?;
            let m = scene.objects.iter().find(|o| &o.name == moved)?;
            let reach = footprint(&beside.shape) + footprint(&m.shape) + NEXT_TO_GAP;
            let [bx, by, _] = beside.pose.xyz;
            has_room(&scene, moved, None, |x, y| (x - bx).hypot(y - by) <= reach)
        }
        (Some(moved), Request::Region) => has_room(&scene, moved, Some(&req.target), |_, _| true),
        _ => true,
    };
    room.then(|| (scene, req, format!("{ambiguity}/{goal_text}/tabletop")))
}

/// Whether `moved` fits somewhere on the scene's surfaces (only `surface`, when given) at a
/// point `wanted` accepts, clear of every other object: a 1 cm grid over the surfaces.
fn has_room(
    scene: &Scene,
    moved: &str,
    surface: Option<&str>,
    wanted: impl Fn(f64, f64) -> bool,
) -> bool {
    let Some(m) = scene.objects.iter().find(|o| o.name == moved) else {
        return false;
    };
    let r = footprint(&m.shape);
    let clear =
        |x: f64, y: f64| {
            scene.objects.iter().filter(|o| o.name != moved).all(|o| {
                (x - o.pose.xyz[0]).hypot(y - o.pose.xyz[1]) >= r + footprint(&o.shape) + 0.01
            })
        };
    scene
        .surfaces
        .iter()
        .filter(|s| surface.is_none_or(|n| n == s.name))
        .any(|s| {
            let Some((_, top)) = scene.surface(&s.name) else {
                return false;
            };
            let iso = top.pose.isometry();
            let steps = |lo: f64, hi: f64| ((hi - lo - 2.0 * r) / 0.01).max(-1.0) as i64 + 1;
            (0..steps(s.min[0], s.max[0])).any(|i| {
                (0..steps(s.min[1], s.max[1])).any(|j| {
                    let local = nalgebra::Point3::new(
                        s.min[0] + r + i as f64 * 0.01,
                        s.min[1] + r + j as f64 * 0.01,
                        0.0,
                    );
                    let w = iso * local;
                    wanted(w.x, w.y) && clear(w.x, w.y)
                })
            })
        })
}

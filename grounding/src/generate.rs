//! A generator of benchmark scenarios in the observation format.
//!
//! The simulated person does not point by the model the method infers with: they align
//! their dominant eye, their fingertip and an aim point (eye-fingertip alignment), where the
//! aim point misses the target by an angular error that grows with distance and carries a
//! systematic upward bias; the observed landmarks get pixel noise, fresh in every frame. The
//! person stands beside the camera or apart from it, turned toward what they point at. A
//! scenario asks to pick an object up ("pick up that cup") or to put down the object in the
//! person's hand on a region of the table ("put it here": the table top is cut into left,
//! middle and right bands, and the aim is a point of one of them). The simulated VLM ranks
//! the named category higher but is sometimes confidently wrong; of "here" it knows nothing.
//! The camera is posed in a world frame (level, anywhere in a room, at any heading), and the
//! eye and the true point are given in that frame.

use crate::errors::{GroundingError, Result};
use crate::images::write_depth_png;
use nalgebra::{Point3, Rotation3, Vector3};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

mod scene;

use scene::{Band, F, Item, Rendered, Seen, project, render};
pub use scene::{HEIGHT, WIDTH};

/// Ground truth of a scenario.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Truth {
    /// Index of the intended candidate.
    pub target: usize,
    /// The intended 3D point: the top centre of an object, the aimed spot of a region.
    pub point: [f64; 3],
    /// What makes the target hard to tell: `semantic` (others of its category apart),
    /// `geometric` (others close by), `both`, or `region` (a spot of the table to put the held
    /// object on, beside other regions).
    pub ambiguity: String,
    /// `tabletop` or `room`.
    pub range: String,
}

const CATEGORIES: [&str; 4] = ["cup", "bottle", "bowl", "box"];
const COLORS: [&str; 4] = ["red", "blue", "green", "yellow"];
const SIDES: [&str; 3] = ["left", "middle", "right"];

/// How the person asks for an object (`{}` is its category), in turn.
const PICK_REQUESTS: [&str; 8] = [
    "pick up that {}",
    "grab that {}",
    "hand me this {}",
    "could you get that {}, please",
    "take this {}",
    "that {} please",
    "fetch me that {}",
    "can you lift this {}",
];

/// How the person asks to put down what they hold (`{}` is its category), in turn.
const PLACE_REQUESTS: [&str; 6] = [
    "put it here",
    "place the {} over there",
    "put this {} there",
    "set it here, please",
    "leave the {} here",
    "drop it over there",
];

/// The request of scenario `s`: to pick up a `category`, or to put one down.
fn instruction(s: usize, category: &str, place: bool) -> String {
    let requests: &[&str] = if place {
        &PLACE_REQUESTS
    } else {
        &PICK_REQUESTS
    };
    requests[s % requests.len()].replace("{}", category)
}

/// Whether scenario `s` asks to put something down (every fifth).
fn is_place(s: usize) -> bool {
    s % 5 == 4
}

/// Frames of a pointing hold (30 Hz).
const HOLD_FRAMES: usize = 12;

fn io(path: &Path, e: impl std::fmt::Display) -> GroundingError {
    GroundingError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// What the person means.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    /// Item 0.
    Item,
    /// Band `k`, at a point of it.
    Band(usize, Point3<f64>),
}

/// Everything sampled for one scenario before files are written.
struct Sampled {
    rendered: Rendered,
    /// Per frame, the 21 landmarks (normalised image coordinates).
    frames: Vec<Vec<Vec<f64>>>,
    /// The items any pixel sees.
    visible: Vec<usize>,
    items: Vec<Item>,
    bands: Vec<Band>,
    target: Target,
    target_cat: &'static str,
    ambiguity: &'static str,
    room: bool,
    eye: Point3<f64>,
    target_point: Point3<f64>,
}

/// Where the person stands (head, camera frame) and their heading about the vertical:
/// beside the camera facing its way, or apart from it, turned toward the scene's middle.
fn placement(rng: &mut ChaCha8Rng) -> (Point3<f64>, Rotation3<f64>) {
    if rng.random_bool(0.5) {
        let head = Point3::new(
            rng.random_range(0.12..0.22),
            -0.3,
            rng.random_range(-0.05..0.05),
        );
        return (head, Rotation3::identity());
    }
    let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let head = Point3::new(
        side * rng.random_range(0.3..0.7),
        rng.random_range(-0.45..-0.2),
        rng.random_range(0.1..0.6),
    );
    // Image y points down: a turn about -y takes +z toward +x. Toward the middle.
    let turn = -side * rng.random_range(0.0f64..40.0).to_radians();
    (head, Rotation3::from_axis_angle(&-Vector3::y_axis(), turn))
}

/// Draws scenario `s`; `None` when the draw has to be repeated (target hidden, finger out of
/// view or foreshortened).
fn sample_scenario(
    rng: &mut ChaCha8Rng,
    n01: &Normal<f64>,
    s: usize,
    dir: &Path,
    person: &Person,
) -> Result<Option<Sampled>> {
    let room = s % 2 == 1;
    let place = is_place(s);
    let ambiguity = ["semantic", "geometric", "both"][s % 3];
    let (head, facing) = placement(rng);
    let eye =
        head + facing * Vector3::new(if rng.random_bool(0.7) { 0.03 } else { -0.03 }, 0.0, 0.0); // dominant eye
    let reach = if room {
        rng.random_range(0.5..3.0)
    } else {
        rng.random_range(0.2..0.5)
    };
    let hand_base = head + facing * Vector3::new(-0.1, 0.35, 0.3);
    // Items: a target at the reach distance from the hand, distractors around it.
    let target_pos =
        hand_base + facing * Vector3::new(rng.random_range(-0.5..0.2), 0.0, reach + 0.3);
    let scale = if room { 2.0 } else { 1.0 };
    let spacing = if ambiguity == "semantic" {
        rng.random_range(0.15..0.3)
    } else {
        rng.random_range(0.06..0.12)
    } * scale;
    let n = if place {
        rng.random_range(1..=3)
    } else {
        rng.random_range(3..=5)
    };
    let target_cat = CATEGORIES[rng.random_range(0..4)];
    let mut items = Vec::new();
    for k in 0..n {
        let angle = k as f64 * std::f64::consts::TAU / n as f64 + rng.random_range(0.0..0.5);
        // Put down on bands, the items stand about them; picked, the target is item 0.
        let offset = if k == 0 && !place {
            Vector3::zeros()
        } else {
            Vector3::new(angle.cos(), 0.0, angle.sin()) * spacing * (1.0 + 0.3 * k as f64)
        };
        let same = ambiguity != "geometric" && (k == 0 || rng.random_bool(0.6));
        let category = if k == 0 || same {
            target_cat
        } else {
            let at = CATEGORIES
                .iter()
                .position(|c| *c == target_cat)
                .unwrap_or(0);
            CATEGORIES[(at + 1 + k % 3) % 4]
        };
        let size = rng.random_range(0.025..0.05);
        items.push(Item {
            centre: Point3::new(
                target_pos.x + offset.x,
                scene::TABLE_Y,
                (target_pos.z + offset.z).max(0.4),
            ),
            half: [size, rng.random_range(0.03..0.08), size],
            category,
            color: COLORS[rng.random_range(0..4)],
        });
    }
    // Three bands side by side about the target spot, each 0.15-0.3 m wide (twice in a room).
    let bands: Vec<Band> = if place {
        let w = rng.random_range(0.15..0.3) * scale;
        let depth = rng.random_range(0.25..0.45) * scale;
        let (x0, z0) = (
            target_pos.x - 1.5 * w,
            (target_pos.z - depth / 2.0).max(0.4),
        );
        (0..3)
            .map(|k| Band {
                x0: x0 + k as f64 * w,
                x1: x0 + (k + 1) as f64 * w,
                z0,
                z1: z0 + depth,
            })
            .collect()
    } else {
        Vec::new()
    };
    let target = if place {
        let k = rng.random_range(0..3);
        let b = bands[k];
        let spot = Point3::new(
            rng.random_range(b.x0..b.x1),
            scene::TABLE_Y,
            rng.random_range(b.z0..b.z1),
        );
        Target::Band(k, spot)
    } else {
        Target::Item
    };
    let rendered = render(&items, &bands);
    let visible: Vec<usize> = (0..items.len())
        .filter(|&k| rendered.shows(Seen::Item(k)))
        .collect();
    let target_point = match target {
        Target::Item => {
            // The target must be visible, with at least one other candidate.
            if !visible.contains(&0) || visible.len() < 2 {
                return Ok(None);
            }
            items[0].top()
        }
        Target::Band(k, spot) => {
            // Every band must show, and the aimed spot must be seen on its band.
            let (u, v) = project(&spot);
            let at =
                (u.floor() as usize).min(WIDTH - 1) + (v.floor() as usize).min(HEIGHT - 1) * WIDTH;
            let inside = (0.0..WIDTH as f64).contains(&u) && (0.0..HEIGHT as f64).contains(&v);
            if !inside
                || rendered.seen[at] != Seen::Band(k)
                || (0..3).any(|j| rendered.count(Seen::Band(j)) < 20)
            {
                return Ok(None);
            }
            spot
        }
    };
    // Eye-fingertip alignment with an aim error that grows with distance and an upward bias.
    let d = (target_point - eye).norm();
    let sigma = (1.5 + 1.0 * d).to_radians();
    let to_target = (target_point - eye).normalize();
    // Up in the world is -y (image y points down); side is horizontal.
    let up = (-Vector3::y() + to_target * to_target.y).normalize();
    let side = to_target.cross(&up).normalize();
    let (yaw, pitch) = (
        n01.sample(rng) * sigma + person.side_bias_deg.to_radians(),
        n01.sample(rng) * sigma + person.vertical_bias_deg.to_radians(),
    );
    let aim_dir = (to_target + up * pitch.tan() + side * yaw.tan()).normalize();
    let fingertip = eye + aim_dir * 0.55;
    // The finger lies along the eye-fingertip line.
    let landmarks3: Vec<Point3<f64>> = (0..4)
        .map(|i| fingertip - aim_dir * (0.045 * (3 - i) as f64))
        .collect();
    let pixels: Vec<(f64, f64)> = landmarks3.iter().map(project).collect();
    let in_view = landmarks3.iter().zip(&pixels).all(|(p, (u, v))| {
        p.z > 0.2 && (3.0..WIDTH as f64 - 3.0).contains(u) && (3.0..HEIGHT as f64 - 3.0).contains(v)
    });
    // A finger pointing along the camera axis is foreshortened: its landmarks' depth
    // patches would overlap. Real pipelines see this too; the benchmark avoids it.
    let spread = pixels
        .windows(2)
        .all(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) >= 6.0);
    if !in_view || !spread {
        return Ok(None);
    }
    let mut rendered = rendered;
    for ((u, v), p) in pixels.iter().zip(&landmarks3) {
        for dv in -2i64..=2 {
            for du in -2i64..=2 {
                let (x, y) = (u.floor() as i64 + du, v.floor() as i64 + dv);
                if x >= 0 && y >= 0 && (x as usize) < WIDTH && (y as usize) < HEIGHT {
                    rendered.depth.metres[y as usize * WIDTH + x as usize] = p.z as f32;
                }
            }
        }
    }
    // The hold, 0.4 s at 30 Hz, each frame with its own detector noise.
    let pix = Normal::new(0.0, 0.7).map_err(|e| io(dir, e))?;
    let frames = (0..HOLD_FRAMES)
        .map(|_| {
            let mut lm = vec![vec![0.5, 0.5]; 21];
            for (k, (u, v)) in pixels.iter().enumerate() {
                let (un, vn) = (u + pix.sample(rng), v + pix.sample(rng));
                let at = vec![un / WIDTH as f64, vn / HEIGHT as f64];
                if k == 0 {
                    // The rest of the hand is not modelled: its landmarks sit at the knuckle.
                    for (j, l) in lm.iter_mut().enumerate() {
                        if !(5..9).contains(&j) {
                            *l = at.clone();
                        }
                    }
                }
                lm[5 + k] = at;
            }
            lm
        })
        .collect();
    Ok(Some(Sampled {
        rendered,
        frames,
        visible,
        items,
        bands,
        target,
        target_cat,
        ambiguity,
        room,
        eye,
        target_point,
    }))
}
/// How the simulated person points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Person {
    /// Systematic upward error of the aim (degrees): people point above distal targets.
    pub vertical_bias_deg: f64,
    /// Systematic error of the aim to the person's right (degrees; negative is left).
    pub side_bias_deg: f64,
    /// Whether the camera sees the person's eye: if not, the observation says `unseen`
    /// and the grounding puts an average eye on the finger's line.
    pub eye_seen: bool,
}

impl Default for Person {
    fn default() -> Self {
        Person {
            vertical_bias_deg: 3.0,
            side_bias_deg: 0.0,
            eye_seen: true,
        }
    }
}

/// The world pose of scenario `s`'s camera: level (image up is the world's `+z`), 1.0-1.6 m
/// high, anywhere in a 4 m room at any heading.
fn camera_pose(seed: u64, s: usize) -> nalgebra::Isometry3<f64> {
    use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (s as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    // Camera axes (x right, y down, z ahead) in a world whose z is up, looking along +x.
    let level = Rotation3::from_matrix_unchecked(Matrix3::new(
        0.0, 0.0, 1.0, //
        -1.0, 0.0, 0.0, //
        0.0, -1.0, 0.0,
    ));
    let heading = Rotation3::from_axis_angle(
        &Vector3::z_axis(),
        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
    );
    Isometry3::from_parts(
        Translation3::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(1.0..1.6),
        ),
        UnitQuaternion::from_rotation_matrix(&(heading * level)),
    )
}

/// The simulated VLM's candidates, in random order (the target's place in the list must
/// tell nothing), and the target's index among them. The named category scores higher, but
/// sometimes the VLM is confidently wrong; the bands of "here" score alike.
fn candidates(rng: &mut ChaCha8Rng, sc: &Sampled) -> (Vec<serde_json::Value>, usize) {
    let mut order: Vec<Seen> = sc.visible.iter().map(|&k| Seen::Item(k)).collect();
    order.extend((0..sc.bands.len()).map(Seen::Band));
    order.shuffle(rng);
    let picked = sc.target == Target::Item;
    let wrong = picked && rng.random_bool(0.15) && sc.visible.len() > 1;
    let wrong_pick = if wrong {
        let others: Vec<usize> = sc.visible.iter().copied().filter(|&k| k != 0).collect();
        others[rng.random_range(0..others.len())]
    } else {
        usize::MAX
    };
    let mut out = Vec::new();
    let mut target = 0;
    for (ci, &what) in order.iter().enumerate() {
        let seen = &sc.rendered.seen;
        let (rle, bbox) =
            crate::images::encode_rle(&|u, v| seen[v * WIDTH + u] == what, WIDTH, HEIGHT);
        let [x0, y0, x1, y1] = bbox.unwrap_or([0, 0, 1, 1]); // every candidate is visible
        let mask = serde_json::json!({"rle": {"size": [HEIGHT, WIDTH], "counts": rle}});
        match what {
            Seen::Item(k) => {
                let it = &sc.items[k];
                let named = picked && it.category == sc.target_cat;
                let base = if named {
                    rng.random_range(0.55..0.9)
                } else {
                    rng.random_range(0.05..0.35)
                };
                let conf: f64 = if k == wrong_pick {
                    rng.random_range(0.85..0.97)
                } else if wrong && k == 0 {
                    rng.random_range(0.2..0.4)
                } else {
                    base
                };
                if picked && k == 0 {
                    target = ci;
                }
                let size = if it.half[1] > 0.055 { "tall" } else { "short" };
                out.push(serde_json::json!({
                    "label": it.category, "confidence": conf, "kind": "object",
                    "box": [x0, y0, x1, y1], "mask": mask,
                    "attributes": {"color": it.color, "size": size},
                    // Of these only a box can have something put on it.
                    "carries": it.category == "box",
                }));
            }
            Seen::Band(k) => {
                if matches!(sc.target, Target::Band(j, _) if j == k) {
                    target = ci;
                }
                out.push(serde_json::json!({
                    "label": format!("{} region", SIDES[k]),
                    "confidence": rng.random_range(0.3..0.7), "kind": "region",
                    "box": [x0, y0, x1, y1], "mask": mask,
                    "attributes": {"relative_position": SIDES[k]},
                }));
            }
            Seen::Nothing => {}
        }
    }
    (out, target)
}

/// Writes `count` scenarios into `dir/NNNN/` (observation.json, depth.png, truth.json), the
/// person pointing as `person` says.
pub fn generate(dir: &Path, count: usize, seed: u64, person: &Person) -> Result<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n01 = Normal::new(0.0, 1.0).map_err(|e| io(dir, e))?;
    for s in 0..count {
        let sdir = dir.join(format!("{s:04}"));
        std::fs::create_dir_all(&sdir).map_err(|e| io(&sdir, e))?;
        let sampled = loop {
            if let Some(sampled) = sample_scenario(&mut rng, &n01, s, dir, person)? {
                break sampled;
            }
        };
        write_depth_png(&sdir.join("depth.png"), &sampled.rendered.depth)?;
        let (cands, target_index) = candidates(&mut rng, &sampled);
        let frames: Vec<serde_json::Value> = sampled
            .frames
            .iter()
            .enumerate()
            .map(|(i, lm)| serde_json::json!({"timestamp": i as f64 / 30.0, "hands": [{"handedness": "Right", "score": 0.95, "landmarks": lm}]}))
            .collect();
        let Sampled {
            target,
            target_cat,
            ambiguity,
            room,
            eye,
            target_point,
            ..
        } = sampled;
        let place = matches!(target, Target::Band(..));
        let eye_noisy = eye
            + Vector3::new(
                n01.sample(&mut rng),
                n01.sample(&mut rng),
                n01.sample(&mut rng),
            ) * 0.02;
        // The camera stands level somewhere in a room, at any heading: every position is
        // given in that world. Drawn apart, so the scenario is the same one in any frame.
        let pose = camera_pose(seed, s);
        let world = |p: Point3<f64>| {
            let q = pose * p;
            [q.x, q.y, q.z]
        };
        let eye_noisy = world(eye_noisy);
        let target_point = Point3::from(world(target_point));
        let (t, r) = (pose.translation.vector, pose.rotation.coords);
        let obs = serde_json::json!({
            "camera": {"fx": F, "fy": F, "cx": WIDTH as f64 / 2.0, "cy": HEIGHT as f64 / 2.0, "width": WIDTH, "height": HEIGHT,
                       "xyz": [t.x, t.y, t.z], "quaternion": [r.x, r.y, r.z, r.w]},
            "depth": {"png_mm": "depth.png"},
            "hands": frames,
            "eye": if person.eye_seen { serde_json::json!({"position": eye_noisy}) } else { serde_json::json!("unseen") },
            "instruction": instruction(s, target_cat, place),
            "moved_object": if place { serde_json::json!(target_cat) } else { serde_json::Value::Null },
            "vlm": {"convention": "xyxy_pixels", "candidates": cands},
        });
        let truth = Truth {
            target: target_index,
            point: target_point.coords.into(),
            ambiguity: if place { "region" } else { ambiguity }.into(),
            range: if room { "room" } else { "tabletop" }.into(),
        };
        let write = |name: &str, v: &serde_json::Value| {
            std::fs::write(sdir.join(name), v.to_string()).map_err(|e| io(&sdir, e))
        };
        write("observation.json", &obs)?;
        write(
            "truth.json",
            &serde_json::to_value(&truth).map_err(|e| io(&sdir, e))?,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::instruction::{Relation, Role, parse};

    #[test]
    fn every_request_asks_to_hold_the_pointed_category() {
        for s in 0..super::PICK_REQUESTS.len() {
            let text = super::instruction(s, "bowl", false);
            let i = parse(&text);
            assert_eq!(i.relation, Relation::Holding, "{text}");
            let [r] = i.references.as_slice() else {
                panic!("{text}: {:?}", i.references);
            };
            assert!(r.pointed && r.noun == "bowl", "{text}: {r:?}");
        }
    }

    #[test]
    fn every_place_request_points_at_a_destination_for_the_held_object() {
        for s in 0..super::PLACE_REQUESTS.len() {
            let text = super::instruction(s, "cup", true);
            let i = parse(&text);
            assert_eq!(i.relation, Relation::On, "{text}");
            assert!(
                !i.relation_stated,
                "{text}: the place word leaves it to the region"
            );
            let [o, d] = i.references.as_slice() else {
                panic!("{text}: {:?}", i.references);
            };
            assert_eq!(o.role, Role::Object, "{text}");
            assert!(o.noun.is_empty() || o.noun == "cup", "{text}: {o:?}");
            assert!(
                d.role == Role::Destination && d.pointed && d.noun.is_empty(),
                "{text}: {d:?}"
            );
        }
    }
}

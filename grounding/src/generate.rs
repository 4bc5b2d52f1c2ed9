//! A generator of benchmark scenarios in the observation format.
//!
//! The simulated person does not point by the model the method infers with: they align
//! their dominant eye, their fingertip and an aim point (eye-fingertip alignment), where the
//! aim point misses the target by an angular error that grows with distance and carries a
//! systematic upward bias; the observed landmarks get pixel noise. The simulated VLM ranks
//! the named category higher but is sometimes confidently wrong. The camera is posed in a
//! world frame (level, anywhere in a room, at any heading), and the eye and the true point
//! are given in that frame.

use crate::errors::{GroundingError, Result};
use crate::images::{Depth, write_depth_png};
use nalgebra::{Point3, Vector3};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

/// Image size of generated scenarios.
pub const WIDTH: usize = 160;
/// Image height.
pub const HEIGHT: usize = 120;
const F: f64 = 110.0;
const TABLE_Y: f64 = 0.6; // the support plane, below the camera (image y points down)

/// Ground truth of a scenario.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Truth {
    /// Index of the intended candidate.
    pub target: usize,
    /// The intended 3D point (top centre of the target).
    pub point: [f64; 3],
    /// `semantic`, `geometric` or `both`.
    pub ambiguity: String,
    /// `tabletop` or `room`.
    pub range: String,
}

struct Item {
    centre: Point3<f64>, // bottom centre on the table
    half: [f64; 3],
    category: &'static str,
    color: &'static str,
}

const CATEGORIES: [&str; 4] = ["cup", "bottle", "bowl", "box"];

/// How the person asks for the target (`{}` is its category), in turn.
const REQUESTS: [&str; 6] = [
    "pick up that {}",
    "grab that {}",
    "hand me this {}",
    "could you get that {}, please",
    "take this {}",
    "that {} please",
];

/// The request of scenario `s` for a target of `category`.
fn instruction(s: usize, category: &str) -> String {
    REQUESTS[s % REQUESTS.len()].replace("{}", category)
}
const COLORS: [&str; 4] = ["red", "blue", "green", "yellow"];

fn io(path: &Path, e: impl std::fmt::Display) -> GroundingError {
    GroundingError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn render(items: &[Item]) -> (Depth, Vec<i32>) {
    let mut metres = vec![f32::NAN; WIDTH * HEIGHT];
    let mut ids = vec![-1i32; WIDTH * HEIGHT];
    for v in 0..HEIGHT {
        for u in 0..WIDTH {
            let d = Vector3::new(
                (u as f64 + 0.5 - WIDTH as f64 / 2.0) / F,
                (v as f64 + 0.5 - HEIGHT as f64 / 2.0) / F,
                1.0,
            );
            let mut best = (if d.y > 0.0 {
                TABLE_Y / d.y
            } else {
                f64::INFINITY
            })
            .min(5.0);
            let mut id = -1;
            for (k, it) in items.iter().enumerate() {
                // Slab test against the item's box.
                let lo = Vector3::new(
                    it.centre.x - it.half[0],
                    TABLE_Y - 2.0 * it.half[1],
                    it.centre.z - it.half[2],
                );
                let hi = Vector3::new(it.centre.x + it.half[0], TABLE_Y, it.centre.z + it.half[2]);
                let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
                for a in 0..3 {
                    let (p, q) = ((lo[a]) / d[a], (hi[a]) / d[a]);
                    t0 = t0.max(p.min(q));
                    t1 = t1.min(p.max(q));
                }
                if t0 <= t1 && t0 > 0.0 && t0 < best {
                    best = t0;
                    id = k as i32;
                }
            }
            metres[v * WIDTH + u] = best as f32; // depth along z: d.z = 1
            ids[v * WIDTH + u] = id;
        }
    }
    (
        Depth {
            width: WIDTH,
            height: HEIGHT,
            metres,
        },
        ids,
    )
}

/// Everything sampled for one scenario before files are written.
struct Sampled {
    depth: Depth,
    ids: Vec<i32>,
    landmarks: Vec<Vec<f64>>,
    keep: Vec<usize>,
    items: Vec<Item>,
    target_cat: &'static str,
    ambiguity: &'static str,
    room: bool,
    eye: Point3<f64>,
    target_point: Point3<f64>,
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
    let ambiguity = ["semantic", "geometric", "both"][s % 3];
    // The person stands beside the camera.
    let head = Point3::new(
        rng.random_range(0.12..0.22),
        -0.3,
        rng.random_range(-0.05..0.05),
    );
    let eye = head + Vector3::new(if rng.random_bool(0.7) { 0.03 } else { -0.03 }, 0.0, 0.0); // dominant eye
    let reach = if room {
        rng.random_range(0.5..3.0)
    } else {
        rng.random_range(0.2..0.5)
    };
    let hand_base = head + Vector3::new(-0.1, 0.35, 0.3);
    // Items: a target at the reach distance from the hand, distractors around it.
    let target_pos = hand_base + Vector3::new(rng.random_range(-0.5..0.2), 0.0, reach + 0.3);
    let spacing = if ambiguity == "semantic" {
        rng.random_range(0.15..0.3)
    } else {
        rng.random_range(0.06..0.12)
    } * if room { 2.0 } else { 1.0 };
    let n = rng.random_range(3..=5);
    let target_cat = CATEGORIES[rng.random_range(0..4)];
    let mut items = Vec::new();
    for k in 0..n {
        let angle = k as f64 * std::f64::consts::TAU / n as f64 + rng.random_range(0.0..0.5);
        let offset = if k == 0 {
            Vector3::zeros()
        } else {
            Vector3::new(angle.cos(), 0.0, angle.sin()) * spacing * (1.0 + 0.3 * k as f64)
        };
        let same = ambiguity != "geometric" && (k == 0 || rng.random_bool(0.6));
        let category = if k == 0 || same {
            target_cat
        } else {
            CATEGORIES[(CATEGORIES
                .iter()
                .position(|c| *c == target_cat)
                .unwrap_or(0)
                + 1
                + k % 3)
                % 4]
        };
        let size = rng.random_range(0.025..0.05);
        items.push(Item {
            centre: Point3::new(
                target_pos.x + offset.x,
                TABLE_Y,
                (target_pos.z + offset.z).max(0.4),
            ),
            half: [size, rng.random_range(0.03..0.08), size],
            category,
            color: COLORS[rng.random_range(0..4)],
        });
    }
    let (depth, ids) = render(&items);
    // The target must be visible, with at least one other candidate.
    if !ids.contains(&0) || !(1..items.len() as i32).any(|k| ids.contains(&k)) {
        return Ok(None);
    }
    let keep: Vec<usize> = (0..items.len())
        .filter(|k| ids.contains(&(*k as i32)))
        .collect();
    let t = &items[0];
    let target_point = Point3::new(t.centre.x, TABLE_Y - 2.0 * t.half[1], t.centre.z);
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
    let finger = aim_dir; // the finger lies along the eye-fingertip line
    let landmarks3: Vec<Point3<f64>> = (0..4)
        .map(|i| fingertip - finger * (0.045 * (3 - i) as f64))
        .collect();
    let mut depth = depth;
    let mut lm = vec![vec![0.5, 0.5]; 21];
    let pix = Normal::new(0.0, 0.7).map_err(|e| io(dir, e))?;
    let in_view = landmarks3.iter().all(|p| {
        let (u, v) = (
            p.x / p.z * F + WIDTH as f64 / 2.0,
            p.y / p.z * F + HEIGHT as f64 / 2.0,
        );
        p.z > 0.2
            && (3.0..WIDTH as f64 - 3.0).contains(&u)
            && (3.0..HEIGHT as f64 - 3.0).contains(&v)
    });
    // A finger pointing along the camera axis is foreshortened: its landmarks' depth
    // patches would overlap. Real pipelines see this too; the benchmark avoids it.
    let px: Vec<(f64, f64)> = landmarks3
        .iter()
        .map(|p| (p.x / p.z * F, p.y / p.z * F))
        .collect();
    let spread = px
        .windows(2)
        .all(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) >= 6.0);
    if !in_view || !spread {
        return Ok(None);
    }
    for (k, p) in landmarks3.iter().enumerate() {
        let (u, v) = (
            p.x / p.z * F + WIDTH as f64 / 2.0,
            p.y / p.z * F + HEIGHT as f64 / 2.0,
        );
        let (un, vn) = (u + pix.sample(rng), v + pix.sample(rng));
        lm[5 + k] = vec![un / WIDTH as f64, vn / HEIGHT as f64];
        if k == 0 {
            // The rest of the hand is not modelled: its landmarks sit at the knuckle.
            for (j, l) in lm.iter_mut().enumerate() {
                if !(5..9).contains(&j) {
                    *l = vec![un / WIDTH as f64, vn / HEIGHT as f64];
                }
            }
        }
        for dv in -2i64..=2 {
            for du in -2i64..=2 {
                let (x, y) = (u.floor() as i64 + du, v.floor() as i64 + dv);
                if x >= 0 && y >= 0 && (x as usize) < WIDTH && (y as usize) < HEIGHT {
                    depth.metres[y as usize * WIDTH + x as usize] = p.z as f32;
                }
            }
        }
    }
    Ok(Some(Sampled {
        depth,
        ids,
        landmarks: lm,
        keep,
        items,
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

/// Writes `count` scenarios into `dir/NNNN/` (observation.json, depth.png, truth.json), the
/// person pointing as `person` says.
pub fn generate(dir: &Path, count: usize, seed: u64, person: &Person) -> Result<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n01 = Normal::new(0.0, 1.0).map_err(|e| io(dir, e))?;
    for s in 0..count {
        let sdir = dir.join(format!("{s:04}"));
        std::fs::create_dir_all(&sdir).map_err(|e| io(&sdir, e))?;
        let Sampled {
            depth,
            ids,
            landmarks: lm,
            mut keep,
            items,
            target_cat,
            ambiguity,
            room,
            eye,
            target_point,
        } = loop {
            if let Some(sampled) = sample_scenario(&mut rng, &n01, s, dir, person)? {
                break sampled;
            }
        };
        write_depth_png(&sdir.join("depth.png"), &depth)?;
        // Candidates in random order: the target's place in the list must tell nothing.
        keep.shuffle(&mut rng);
        // The VLM: the named category scores higher, but sometimes it is confidently wrong.
        let wrong = rng.random_bool(0.15) && keep.len() > 1;
        let wrong_pick = if wrong {
            let others: Vec<usize> = keep.iter().copied().filter(|&k| k != 0).collect();
            others[rng.random_range(0..others.len())]
        } else {
            usize::MAX
        };
        let mut cands = Vec::new();
        let mut target_index = 0;
        for (ci, &k) in keep.iter().enumerate() {
            let it = &items[k];
            let (rle, bbox) =
                crate::images::encode_rle(&|u, v| ids[v * WIDTH + u] == k as i32, WIDTH, HEIGHT);
            let [x0, y0, x1, y1] = bbox.unwrap_or([0, 0, 1, 1]); // kept candidates are visible
            let base = if it.category == target_cat {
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
            if k == 0 {
                target_index = ci;
            }
            let size = if it.half[1] > 0.055 { "tall" } else { "short" };
            cands.push(serde_json::json!({
                "label": it.category, "confidence": conf, "kind": "object",
                "box": [x0, y0, x1, y1],
                "attributes": {"color": it.color, "size": size},
                "mask": {"rle": {"size": [HEIGHT, WIDTH], "counts": rle}},
            }));
        }
        let frames: Vec<serde_json::Value> =
            (0..5).map(|i| serde_json::json!({"timestamp": i as f64 / 30.0, "hands": [{"handedness": "Right", "score": 0.95, "landmarks": lm}]})).collect();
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
            "instruction": instruction(s, target_cat),
            "vlm": {"convention": "xyxy_pixels", "candidates": cands},
        });
        let truth = Truth {
            target: target_index,
            point: target_point.coords.into(),
            ambiguity: ambiguity.into(),
            range: if room {
                "room".into()
            } else {
                "tabletop".into()
            },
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
    #[test]
    fn every_request_asks_to_hold_the_pointed_category() {
        for s in 0..super::REQUESTS.len() {
            let text = super::instruction(s, "bowl");
            let i = crate::instruction::parse(&text);
            assert_eq!(i.relation, crate::Relation::Holding, "{text}");
            let [r] = i.references.as_slice() else {
                panic!("{text}: {:?}", i.references);
            };
            assert!(r.pointed && r.noun == "bowl", "{text}: {r:?}");
        }
    }
}

//! An observation of a planning scene, rendered: a camera looking at the target, a depth
//! image ray-cast from the scene's shapes, a simulated person pointing at what they mean
//! (MediaPipe hand landmarks over approach, hold and retraction, a depth image per hold),
//! the VLM's boxes, masks and confidences, the instruction, and the true goal. Any scene
//! becomes a source of end-to-end tasks.

mod person;
mod raycast;
mod request;
mod vlm;

pub use person::Pointer;
pub use raycast::Pinhole;

use crate::e2e::truth::{TrueGesture, Truth};
use crate::e2e::{E2eError, Result};
use migu_grounding::images::{Depth, write_depth_png};
use migu_tamp::geometry::WorldShape;
use migu_tamp::scene::Scene;
use nalgebra::{Point3, Vector3};
use person::{Finger, Phase};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use request::bad;
use serde_json::json;
use std::path::Path;

/// What the person asks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RenderRequest {
    /// The object to pick, or the destination (a surface, or an object to put things on or
    /// next to).
    pub target: String,
    /// The object to move to `target`; without it, `target` is picked up.
    pub moved: Option<String>,
    /// Point at the moved object too ("put this there"), else name it ("put the apple
    /// here").
    pub point_moved: bool,
}

/// How the observation is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Seed of every draw.
    pub seed: u64,
    /// Image width (px).
    pub width: usize,
    /// Image height (px).
    pub height: usize,
    /// Focal length (px).
    pub focal: f64,
    /// How informative the VLM's confidences are, 0 (all 0.5) to 1.
    pub informativeness: f64,
    /// How the person points.
    pub pointer: Pointer,
    /// Frames per hold.
    pub hold_frames: usize,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            seed: 0,
            width: 640,
            height: 480,
            focal: 525.0,
            informativeness: 0.8,
            pointer: Pointer::default(),
            hold_frames: 20,
        }
    }
}

/// What was rendered.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// The instruction spoken.
    pub instruction: String,
    /// The true goal.
    pub truth: Truth,
    /// Candidates in the observation.
    pub candidates: usize,
    /// The person's true dominant eye.
    pub eye: [f64; 3],
    /// Each pointing finger as it truly was: index base (MCP) and tip, in hold order.
    pub fingers: Vec<([f64; 3], [f64; 3])>,
}

/// Where the camera stands: `distance` from the targets toward the robot, head high.
fn camera_for(scene: &Scene, at: &Point3<f64>, distance: f64, o: &RenderOptions) -> Pinhole {
    let r = scene.robot.base.xyz;
    let mut away = Vector3::new(r[0] - at.x, r[1] - at.y, 0.0);
    if away.norm() < 1e-3 {
        away = -Vector3::x();
    }
    let eye = Point3::new(at.x, at.y, 0.0)
        + away.normalize() * distance
        + Vector3::z() * (at.z + 0.75).max(1.3);
    Pinhole::looking_at(eye, *at, o.focal, o.width, o.height)
}

/// Whether a point is inside an obstacle's bounding box.
fn inside_any(targets: &[(WorldShape, raycast::Hit)], p: &Point3<f64>) -> bool {
    targets.iter().any(|(w, hit)| {
        matches!(hit, raycast::Hit::Obstacle(..)) && w.aabb.contains_local_point(&p.cast::<f32>())
    })
}

/// Whether the camera sees the hand at the finger's base and tip (not a shelf or a wall).
fn unhidden(
    scene: &Scene,
    cam: &Pinhole,
    targets: &[(WorldShape, raycast::Hit)],
    f: &Finger,
) -> bool {
    let r = raycast::render_pixels(scene, cam, targets, &f.shapes(), &[f.base, f.tip]);
    r.iter().all(|h| *h == raycast::Hit::Hand)
}

fn written(path: &Path, e: impl std::fmt::Display) -> E2eError {
    E2eError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> E2eError {
    E2eError::Task {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The path of `to` relative to folder `from` (both made absolute).
fn relative(from: &Path, to: &Path) -> Result<std::path::PathBuf> {
    let a = std::fs::canonicalize(from).map_err(|e| io(from, e))?;
    let b = std::fs::canonicalize(to).map_err(|e| io(to, e))?;
    let common = a
        .components()
        .zip(b.components())
        .take_while(|(x, y)| x == y)
        .count();
    let mut out = std::path::PathBuf::new();
    for _ in a.components().skip(common) {
        out.push("..");
    }
    for c in b.components().skip(common) {
        out.push(c);
    }
    Ok(out)
}

fn depth_of(r: &raycast::Raster, o: &RenderOptions) -> Depth {
    Depth {
        width: o.width,
        height: o.height,
        metres: r.depth.clone(),
    }
}

/// Renders an observation of `scene` (read from `scene_path`) for `req` into `out`:
/// `observation.json`, `depth.png`, one `hold_K.png` per pointing hold, and `truth.json`.
pub fn render(
    scene: &Scene,
    scene_path: &Path,
    req: &RenderRequest,
    o: &RenderOptions,
    out: &Path,
) -> Result<Rendered> {
    if !(o.width >= 32 && o.height >= 32 && o.focal > 0.0 && o.focal.is_finite()) {
        return Err(bad(
            "the image must be at least 32x32 px with a positive focal length",
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let request::Said {
        instruction,
        meant,
        goal,
        points,
    } = request::plan_request(scene, req, &mut rng)?;
    let pointed: Vec<&request::Meant> = meant.iter().filter(|m| m.pointed).collect();
    // The scene's shapes, made once for every ray and test below.
    let targets = raycast::targets(scene);
    let centre = pointed
        .iter()
        .fold(Vector3::zeros(), |a, m| a + m.point.coords)
        / pointed.len() as f64;
    let look = Point3::from(centre);
    // The camera: the first of a few distances that is not inside an obstacle and sees
    // every reference pointed at.
    let mut found = None;
    for distance in [1.8, 1.5, 1.2, 0.9] {
        let cam = camera_for(scene, &look, distance, o);
        if inside_any(&targets, &Point3::from(cam.pose.translation.vector)) {
            continue;
        }
        let raster = raycast::render(scene, &cam, &targets, &[]);
        let cands = vlm::seen(scene, &raster, o.width);
        if pointed.iter().all(|m| cands.iter().any(|c| c.id == m.id)) {
            found = Some((cam, raster, cands));
            break;
        }
    }
    let (cam, raster, mut cands) = found.ok_or_else(|| {
        bad("no camera place sees every object and surface the instruction refers to")
    })?;
    // Candidates in random order: their place in the list must tell nothing.
    rand::seq::SliceRandom::shuffle(cands.as_mut_slice(), &mut rng);
    // The person: a place from which every pointing finger is seen well.
    // Where they stand is chosen by the finger as they mean it (no aim error): choosing by
    // the finger as drawn would keep the aims that happen to turn it toward the camera.
    let mut stance_found = None;
    for draw in 0..600 {
        let Some(stance) = person::stance(scene, &targets, &look, draw < 400, &mut rng) else {
            continue;
        };
        let meant: Vec<Finger> = pointed
            .iter()
            .map(|m| person::aim(&stance, &m.point, &Pointer::exact(), &mut rng))
            .collect();
        let seen = meant.iter().all(|f| {
            person::finger_visible(&cam, f, 4.0, 5.0)
                && !inside_any(&targets, &f.tip)
                && unhidden(scene, &cam, &targets, f)
        });
        if seen {
            stance_found = Some(stance);
            break;
        }
    }
    let stance = stance_found.ok_or_else(|| {
        bad("no place for the person from which the camera sees the pointing finger")
    })?;
    let fingers: Vec<Finger> = pointed
        .iter()
        .map(|m| person::aim(&stance, &m.point, &o.pointer, &mut rng))
        .collect();
    let holds: Vec<raycast::Raster> = fingers
        .iter()
        .map(|f| raycast::render(scene, &cam, &targets, &f.shapes()))
        .collect();
    std::fs::create_dir_all(out).map_err(|e| written(out, e))?;
    write_depth_png(&out.join("depth.png"), &depth_of(&raster, o))?;
    for (k, r) in holds.iter().enumerate() {
        write_depth_png(&out.join(format!("hold_{k}.png")), &depth_of(r, o))?;
    }
    let frames = person::frames(&cam, &stance, &fingers, &o.pointer, o.hold_frames, &mut rng);
    let hands: Vec<serde_json::Value> = frames
        .iter()
        .map(|f| {
            let mut frame = json!({"timestamp": f.time, "hands": match &f.landmarks {
                Some(l) => json!([{"handedness": "Right", "score": 0.95, "landmarks": l}]),
                None => json!([]),
            }});
            if let Phase::Hold(k) = f.phase {
                frame["depth"] = json!({"png_mm": format!("hold_{k}.png")});
            }
            frame
        })
        .collect();
    let references = migu_grounding::instruction::parse(&instruction).references;
    let mut per_candidate: Vec<Vec<f64>> = vec![Vec::new(); cands.len()];
    for (k, m) in meant.iter().enumerate() {
        let r = references.get(k);
        let noun = r.map_or("", |r| r.noun.as_str());
        let place = r.is_some_and(|r| {
            r.phrase
                .split_whitespace()
                .any(|w| w == "here" || w == "there")
        });
        let target = cands.iter().position(|c| c.id == m.id).unwrap_or(0);
        let c = vlm::confidences(
            &cands,
            noun,
            m.object_role,
            place,
            target,
            o.informativeness,
            &mut rng,
        );
        for (i, x) in c.into_iter().enumerate() {
            per_candidate[i].push(x);
        }
    }
    let n01 = rand_distr::Normal::new(0.0, o.pointer.eye_noise_m.max(0.0))
        .map_err(|e| bad(e.to_string()))?;
    let eye =
        stance.eye + Vector3::from_fn(|_, _| rand_distr::Distribution::sample(&n01, &mut rng));
    let q = cam.pose.rotation.coords;
    let observation = json!({
        "camera": {
            "fx": o.focal, "fy": o.focal, "cx": o.width as f64 / 2.0, "cy": o.height as f64 / 2.0,
            "width": o.width, "height": o.height,
            "xyz": [cam.pose.translation.x, cam.pose.translation.y, cam.pose.translation.z],
            "quaternion": [q.x, q.y, q.z, q.w],
        },
        "depth": {"png_mm": "depth.png"},
        "hands": hands,
        "eye": {"position": [eye.x, eye.y, eye.z]},
        "instruction": instruction,
        // A named object the camera does not see is known by its name alone.
        "moved_object": meant.iter().find(|m| !m.pointed && !cands.iter().any(|c| c.id == m.id)).map(|m| m.id.clone()),
        "vlm": {"convention": "xyxy_pixels", "candidates": cands.iter().zip(&per_candidate)
            .map(|(c, conf)| vlm::candidate_json(c, conf, o.width, o.height)).collect::<Vec<_>>()},
    });
    let truth = Truth {
        scene: relative(out, scene_path)?,
        goal,
        points,
        references: meant.iter().map(|m| m.id.clone()).collect(),
        kind: None,
        gestures: fingers
            .iter()
            .map(|f| TrueGesture {
                eye: stance.eye.coords.into(),
                finger_base: f.base.coords.into(),
                fingertip: f.tip.coords.into(),
            })
            .collect(),
    };
    let write = |name: &str, v: &serde_json::Value| {
        let path = out.join(name);
        let text = serde_json::to_string(v).map_err(|e| written(&path, e))?;
        let tmp = out.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, text).map_err(|e| written(&path, e))?;
        std::fs::rename(&tmp, &path).map_err(|e| written(&path, e))
    };
    write("observation.json", &observation)?;
    write(
        "truth.json",
        &serde_json::to_value(&truth).map_err(|e| bad(e.to_string()))?,
    )?;
    Ok(Rendered {
        instruction,
        truth,
        candidates: cands.len(),
        eye: stance.eye.coords.into(),
        fingers: fingers
            .iter()
            .map(|f| (f.base.coords.into(), f.tip.coords.into()))
            .collect(),
    })
}

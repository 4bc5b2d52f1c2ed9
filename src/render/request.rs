//! What the person says for a request and what they mean: the instruction's words, the
//! scene id and aim point of each reference, and the true goal.

use super::vlm;
use crate::e2e::contract::{NEXT_TO_GAP, SceneRef, resolve};
use crate::e2e::{E2eError, Result};
use migu_tamp::manipulation::footprint;
use migu_tamp::scene::{GoalPoint, Scene, Shape, half_height};
use nalgebra::Point3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

use super::RenderRequest;

/// A reference the person makes: the scene id, the point aimed at, and whether it is
/// pointed at.
pub struct Meant {
    /// The scene id.
    pub id: String,
    /// The point aimed at.
    pub point: Point3<f64>,
    /// Pointed at (else named).
    pub pointed: bool,
    /// Only an object can be it.
    pub object_role: bool,
}

pub(super) fn bad(m: impl Into<String>) -> E2eError {
    E2eError::Render(m.into())
}

/// The top centre of an object.
fn top_of(scene: &Scene, id: &str) -> Option<Point3<f64>> {
    let o = scene.objects.iter().find(|o| o.name == id)?;
    let [x, y, z] = o.pose.xyz;
    Some(Point3::new(x, y, z + half_height(&o.shape)))
}

/// A point of a surface, inset from its edges, on the top of its obstacle.
fn point_on_surface(scene: &Scene, id: &str, rng: &mut ChaCha8Rng) -> Option<Point3<f64>> {
    let (s, ob) = scene.surface(id)?;
    let mut inset = |lo: f64, hi: f64| {
        let m = ((hi - lo) / 2.0).min(0.06);
        rng.random_range(lo + m..=hi - m)
    };
    let (x, y) = (inset(s.min[0], s.max[0]), inset(s.min[1], s.max[1]));
    Some(ob.pose.isometry() * Point3::new(x, y, half_height(&ob.shape)))
}

fn is_stackable(scene: &Scene, id: &str) -> bool {
    scene.objects.iter().any(|o| {
        o.name == id
            && matches!(o.shape, Shape::Box { .. })
            && o.attributes.get("stackable").and_then(|v| v.as_bool()) == Some(true)
    })
}

fn pick(rng: &mut ChaCha8Rng, options: &[&str]) -> String {
    options[rng.random_range(0..options.len())].to_string()
}

/// What a request comes to: what the person says, what they mean, and the true goal.
pub struct Said {
    /// The instruction.
    pub instruction: String,
    /// The references meant, in the instruction's order.
    pub meant: Vec<Meant>,
    /// The true goal literals.
    pub goal: Vec<String>,
    /// The points they name.
    pub points: BTreeMap<String, GoalPoint>,
}

/// The instruction, the references meant and the true goal of a request.
pub fn plan_request(scene: &Scene, req: &RenderRequest, rng: &mut ChaCha8Rng) -> Result<Said> {
    let target = resolve(scene, &req.target)
        .ok_or_else(|| bad(format!("--target `{}` is not in the scene", req.target)))?;
    let Some(moved) = &req.moved else {
        let SceneRef::Object(t) = target else {
            return Err(bad(format!(
                "--target `{}` is not a movable object; give --moved to put something there",
                req.target
            )));
        };
        let cat = vlm::category(scene, &t);
        let text =
            pick(rng, &["pick up that {t}", "grab that {t}", "take that {t}"]).replace("{t}", &cat);
        let point = top_of(scene, &t).ok_or_else(|| bad("no target"))?;
        return Ok(Said {
            instruction: text,
            meant: vec![Meant {
                id: t.clone(),
                point,
                pointed: true,
                object_role: true,
            }],
            goal: vec![format!("(holding {})", t.to_lowercase())],
            points: BTreeMap::new(),
        });
    };
    let Some(SceneRef::Object(m)) = resolve(scene, moved) else {
        return Err(bad(format!(
            "--moved `{moved}` is not a movable object of the scene"
        )));
    };
    // Named, not pointed at, it is told apart the way a person would: by its colour when
    // others of its category are in the scene.
    let mcat = if req.point_moved {
        vlm::category(scene, &m)
    } else {
        vlm::describe(scene, &m)
    };
    let moved_meant = Meant {
        id: m.clone(),
        point: top_of(scene, &m).ok_or_else(|| bad("no moved object"))?,
        pointed: req.point_moved,
        object_role: true,
    };
    let mut points = BTreeMap::new();
    let (text, dest, goal) = match target {
        SceneRef::Surface(s) => {
            let text = if req.point_moved {
                pick(
                    rng,
                    &["put this there", "put this here", "put that over there"],
                )
            } else {
                pick(
                    rng,
                    &[
                        "put the {m} here",
                        "put the {m} near here",
                        "place the {m} over there",
                    ],
                )
                .replace("{m}", &mcat)
            };
            let point = point_on_surface(scene, &s, rng).ok_or_else(|| bad("no surface"))?;
            (
                text,
                Meant {
                    id: s.clone(),
                    point,
                    pointed: true,
                    object_role: false,
                },
                format!("(on {} {})", m.to_lowercase(), s.to_lowercase()),
            )
        }
        SceneRef::Object(t) if t == m => {
            return Err(bad("--moved and --target are the same object"));
        }
        SceneRef::Object(t) => {
            let tcat = vlm::category(scene, &t);
            let point = top_of(scene, &t).ok_or_else(|| bad("no target"))?;
            let this = if req.point_moved {
                "that {m}"
            } else {
                "the {m}"
            };
            let dest = Meant {
                id: t.clone(),
                point,
                pointed: true,
                object_role: false,
            };
            if is_stackable(scene, &t) {
                let text = format!("put {this} on that {{t}}")
                    .replace("{m}", &mcat)
                    .replace("{t}", &tcat);
                (
                    text,
                    dest,
                    format!("(on {} {})", m.to_lowercase(), t.to_lowercase()),
                )
            } else {
                let text = format!("move {this} next to this {{t}}")
                    .replace("{m}", &mcat)
                    .replace("{t}", &tcat);
                let (mo, to) = (
                    scene
                        .objects
                        .iter()
                        .find(|o| o.name == m)
                        .ok_or_else(|| bad("moved"))?,
                    scene
                        .objects
                        .iter()
                        .find(|o| o.name == t)
                        .ok_or_else(|| bad("target"))?,
                );
                points.insert(
                    "r_true".to_string(),
                    GoalPoint {
                        xyz: to.pose.xyz,
                        radius: footprint(&to.shape) + footprint(&mo.shape) + NEXT_TO_GAP,
                        on: None,
                    },
                );
                (text, dest, format!("(near {} r_true)", m.to_lowercase()))
            }
        }
        SceneRef::Obstacle(o) => {
            return Err(bad(format!(
                "--target `{o}` is an obstacle; name one of its surfaces"
            )));
        }
    };
    Ok(Said {
        instruction: text,
        meant: vec![moved_meant, dest],
        goal: vec![goal],
        points,
    })
}

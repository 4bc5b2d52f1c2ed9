//! The grounding–scene contract: an observation's camera is posed in the scene's world
//! frame (or names one of the scene's cameras), its candidates name scene objects, surfaces
//! and obstacles by id, and a grounded goal becomes goal literals and points of the scene's
//! domain — or is refused with the reason.

use super::errors::{E2eError, Result};
use migu_grounding::goal::GroundedGoal;
use migu_grounding::instruction::Relation;
use migu_grounding::observation::{Kind, Observation};
use migu_tamp::manipulation::{footprint, object_grasps};
use migu_tamp::scene::{GoalPoint, Scene, Shape};
use std::collections::BTreeMap;

/// The smallest radius of a `near` goal point (m): room for an object to be placed.
pub const NEAR_MIN_RADIUS: f64 = 0.05;
/// The largest radius of a `near` goal point (m): the object stays where it was pointed.
pub const NEAR_MAX_RADIUS: f64 = 0.15;
/// Clearance added between an object and the one it is put next to (m).
pub const NEXT_TO_GAP: f64 = 0.05;

/// What a scene id names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SceneRef {
    /// A movable object.
    Object(String),
    /// A support surface.
    Surface(String),
    /// A static obstacle (a table, a shelf).
    Obstacle(String),
}

/// What `id` names in `scene` (names compare without case).
pub fn resolve(scene: &Scene, id: &str) -> Option<SceneRef> {
    let same = |n: &str| n.eq_ignore_ascii_case(id);
    if let Some(o) = scene.objects.iter().find(|o| same(&o.name)) {
        return Some(SceneRef::Object(o.name.clone()));
    }
    if let Some(s) = scene.surfaces.iter().find(|s| same(&s.name)) {
        return Some(SceneRef::Surface(s.name.clone()));
    }
    scene
        .obstacles
        .iter()
        .find(|o| same(&o.name))
        .map(|o| SceneRef::Obstacle(o.name.clone()))
}

/// Puts the observation in the scene: the camera pose from a scene camera it names, and a
/// check that every candidate names a scene id of a kind it can be (an object candidate
/// an object or an obstacle, a region a surface) and that a named moved object exists.
pub fn bind(obs: &mut Observation, scene: &Scene, file: &str) -> Result<()> {
    let bad = |path: String, message: String| E2eError::Contract {
        file: file.to_string(),
        path,
        message,
    };
    let posed = obs.camera.xyz.is_some() || obs.camera.quaternion.is_some();
    match (&obs.camera.scene_camera, posed) {
        (None, false) => {
            return Err(bad(
                "camera".into(),
                "the camera has no pose in the scene's world frame: give camera.xyz and \
                 camera.quaternion, or name a scene camera in camera.scene_camera"
                    .into(),
            ));
        }
        (Some(_), true) => {
            return Err(bad(
                "camera.scene_camera".into(),
                "give either a scene camera or camera.xyz and camera.quaternion, not both".into(),
            ));
        }
        _ => {}
    }
    if let Some(name) = obs.camera.scene_camera.clone() {
        let pose = scene.cameras.get(&name).ok_or_else(|| {
            let known: Vec<&String> = scene.cameras.keys().collect();
            bad(
                "camera.scene_camera".into(),
                format!("the scene has no camera `{name}` (it has {known:?})"),
            )
        })?;
        let iso = pose.isometry();
        let q = iso.rotation.coords;
        obs.camera.xyz = Some(iso.translation.vector.into());
        obs.camera.quaternion = Some([q.x, q.y, q.z, q.w]);
    }
    for (i, c) in obs.vlm.candidates.iter().enumerate() {
        let path = format!("vlm.candidates[{i}].id");
        let Some(id) = &c.id else {
            return Err(bad(
                path,
                format!(
                    "`{}` has no id: every candidate must name the scene object, surface or \
                     obstacle it is",
                    c.label
                ),
            ));
        };
        match (c.kind, resolve(scene, id)) {
            (_, None) => {
                return Err(bad(
                    path,
                    format!("`{id}` is not an object, surface or obstacle of the scene"),
                ));
            }
            (Kind::Region, Some(SceneRef::Object(_))) => {
                return Err(bad(
                    path,
                    format!("`{id}` is a movable object, but the candidate is a region"),
                ));
            }
            _ => {}
        }
    }
    // What the robot cannot move is never the object of an instruction: fixtures, and
    // objects no grasp fits (the planner would refuse them for the same reason).
    // And only what things can stand on is where "put ... on" puts them.
    for c in &mut obs.vlm.candidates {
        let what = c.id.as_deref().and_then(|id| resolve(scene, id));
        c.fixed = match &what {
            Some(SceneRef::Object(name)) => {
                object_named(scene, name).is_none_or(|o| object_grasps(o).is_empty())
            }
            _ => true,
        };
        c.carries = match &what {
            Some(SceneRef::Object(name)) => object_named(scene, name).is_some_and(carries),
            Some(SceneRef::Obstacle(ob)) => scene.surfaces.iter().any(|s| &s.on == ob),
            _ => true,
        };
    }
    if let Some(m) = &obs.moved_object
        && !matches!(resolve(scene, m), Some(SceneRef::Object(_)))
    {
        return Err(bad(
            "moved_object".into(),
            format!("`{m}` is not a movable object of the scene"),
        ));
    }
    Ok(())
}

/// A grounded goal as the scene's goal: its literals and the points they name.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SceneGoal {
    /// Goal literals, such as `(near apple r_g)`.
    pub literals: Vec<String>,
    /// The points they name, with radii.
    pub points: BTreeMap<String, GoalPoint>,
}

impl SceneGoal {
    /// `scene` with this goal in place of its own.
    pub fn apply(&self, scene: &Scene) -> Scene {
        let mut s = scene.clone();
        s.goal = self.literals.clone();
        s.points = self.points.clone();
        s
    }
}

fn object_named<'a>(scene: &'a Scene, id: &str) -> Option<&'a migu_tamp::scene::Movable> {
    scene
        .objects
        .iter()
        .find(|o| o.name.eq_ignore_ascii_case(id))
}

/// Whether objects can be stacked on `o`: a box marked stackable.
fn carries(o: &migu_tamp::scene::Movable) -> bool {
    o.attributes.get("stackable").and_then(|v| v.as_bool()) == Some(true)
        && matches!(o.shape, Shape::Box { .. })
}

/// The surface of obstacle `ob` under a point (or its only surface).
fn surface_of(scene: &Scene, ob: &str, point: Option<[f64; 3]>) -> Option<String> {
    let on: Vec<_> = scene.surfaces.iter().filter(|s| s.on == ob).collect();
    if let [only] = on.as_slice() {
        return Some(only.name.clone());
    }
    let p = point?;
    on.iter()
        .filter_map(|s| {
            let (surf, obstacle) = scene.surface(&s.name)?;
            let l = obstacle.pose.isometry().inverse() * nalgebra::Point3::from(p);
            let dx = (surf.min[0] - l.x).max(l.x - surf.max[0]).max(0.0);
            let dy = (surf.min[1] - l.y).max(l.y - surf.max[1]).max(0.0);
            Some((dx.hypot(dy), s.name.clone()))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, n)| n)
}

/// The radius of a `near` goal from the belief's spread about `r_g`: the RMS distance of
/// the destination's points from `r_g`, weighted by the pointing likelihood, clamped to
/// [`NEAR_MIN_RADIUS`]..[`NEAR_MAX_RADIUS`]. A sharp gesture gives a tight region, a vague
/// one a looser region; without a spread, the largest.
pub fn near_radius(spread: Option<f64>) -> f64 {
    spread
        .filter(|s| s.is_finite())
        .unwrap_or(NEAR_MAX_RADIUS)
        .clamp(NEAR_MIN_RADIUS, NEAR_MAX_RADIUS)
}

/// Grid step (m) of the search for a free spot near a pointed one.
const SPOT_STEP: f64 = 0.01;

/// The point nearest `p` (within [`NEAR_MAX_RADIUS`], on surface `on` when given) where
/// `object` can stand clear of every other object by [`NEXT_TO_GAP`], for the gripper; `p`
/// itself when it is such a point, `None` when there is none. A person pointing at a spot
/// another object covers means beside it: a disc centred on the covered spot may hold no
/// placement at all, and one centred beside it always holds this one.
pub fn free_spot(
    scene: &Scene,
    object: &migu_tamp::scene::Movable,
    p: [f64; 3],
    on: Option<&str>,
) -> Option<[f64; 3]> {
    let r = footprint(&object.shape);
    let others: Vec<([f64; 3], f64)> = scene
        .objects
        .iter()
        .filter(|o| o.name != object.name)
        .map(|o| (o.pose.xyz, footprint(&o.shape)))
        .collect();
    let surface = on.and_then(|n| scene.surface(n));
    let clear = |x: f64, y: f64| {
        let on_surface = surface.is_none_or(|(s, ob)| {
            let l = ob.pose.isometry().inverse() * nalgebra::Point3::new(x, y, p[2]);
            let (lo, hi) = s.origin_region(r);
            (lo[0]..=hi[0]).contains(&l.x) && (lo[1]..=hi[1]).contains(&l.y)
        });
        on_surface
            && others
                .iter()
                .all(|(c, rc)| (x - c[0]).hypot(y - c[1]) >= r + rc + NEXT_TO_GAP)
    };
    if clear(p[0], p[1]) {
        return Some(p);
    }
    let n = (NEAR_MAX_RADIUS / SPOT_STEP).ceil() as i64;
    (-n..=n)
        .flat_map(|i| (-n..=n).map(move |j| (i as f64 * SPOT_STEP, j as f64 * SPOT_STEP)))
        .filter(|(dx, dy)| dx.hypot(*dy) <= NEAR_MAX_RADIUS)
        .filter(|(dx, dy)| clear(p[0] + dx, p[1] + dy))
        .min_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))
        .map(|(dx, dy)| [p[0] + dx, p[1] + dy, p[2]])
}

/// The scene goal of a grounded goal, or why the scene's domain cannot express it.
pub fn scene_goal(scene: &Scene, goal: &GroundedGoal) -> Result<SceneGoal> {
    let refuse = |why: String| E2eError::Refused(why);
    let id = goal.object.name();
    let object = object_named(scene, id).ok_or_else(|| {
        refuse(format!(
            "`{id}` is not a movable object of the scene: it cannot be moved"
        ))
    })?;
    let o = object.name.to_lowercase();
    let mut points = BTreeMap::new();
    let literal = match (goal.relation, &goal.destination) {
        (Relation::Holding, _) => format!("(holding {o})"),
        (_, None) => return Err(refuse("the goal has no destination".into())),
        (Relation::Near, Some(d)) => {
            let (xyz, radius, on) = match resolve(scene, d.name()) {
                Some(SceneRef::Object(n)) => {
                    // Next to an object: a ring around where it stands.
                    let other = object_named(scene, &n).ok_or_else(|| refuse(n.clone()))?;
                    if other.name == object.name {
                        return Err(refuse(format!("`{o}` cannot be put next to itself")));
                    }
                    (
                        other.pose.xyz,
                        footprint(&other.shape) + footprint(&object.shape) + NEXT_TO_GAP,
                        None,
                    )
                }
                region => {
                    let p = goal.point.ok_or_else(|| {
                        refuse(format!("the region `{}` has no grounded point", d.label))
                    })?;
                    // A region that is a surface (or an obstacle's) keeps the object on it.
                    let on = match region {
                        Some(SceneRef::Surface(s)) => Some(s),
                        Some(SceneRef::Obstacle(ob)) => surface_of(scene, &ob, Some(p)),
                        _ => None,
                    };
                    let p = free_spot(scene, object, p, on.as_deref()).unwrap_or(p);
                    (p, near_radius(goal.spread), on)
                }
            };
            points.insert("r_g".to_string(), GoalPoint { xyz, radius, on });
            format!("(near {o} r_g)")
        }
        (Relation::On, Some(d)) => {
            let s = match resolve(scene, d.name()) {
                Some(SceneRef::Surface(s)) => s,
                Some(SceneRef::Obstacle(ob)) => surface_of(scene, &ob, goal.point)
                    .ok_or_else(|| refuse(format!("`{ob}` has no surface to put things on")))?,
                Some(SceneRef::Object(n)) => {
                    let below = object_named(scene, &n).ok_or_else(|| refuse(n.clone()))?;
                    if below.name == object.name {
                        return Err(refuse(format!("`{o}` cannot be put on itself")));
                    }
                    if !carries(below) {
                        return Err(refuse(format!(
                            "`{n}` cannot carry objects (only boxes marked stackable can)"
                        )));
                    }
                    n
                }
                None => {
                    return Err(refuse(format!(
                        "`{}` is not a surface, obstacle or object of the scene",
                        d.name()
                    )));
                }
            };
            format!("(on {o} {})", s.to_lowercase())
        }
    };
    Ok(SceneGoal {
        literals: vec![literal],
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use migu_grounding::goal::GoalRef;

    fn scene() -> Scene {
        let text = include_str!("../../domains/tabletop/scenes/03_near.json");
        Scene::from_json("03_near", text).unwrap()
    }

    fn goal(relation: Relation, dest: Option<(&str, Kind)>, spread: Option<f64>) -> GroundedGoal {
        let r = |id: &str, kind| GoalRef {
            id: Some(id.into()),
            label: id.into(),
            kind,
            candidate: Some(0),
            belief: Some(1.0),
        };
        GroundedGoal {
            relation,
            object: r("apple", Kind::Object),
            destination: dest.map(|(d, k)| r(d, k)),
            point: Some([0.66, 0.25, 0.74]),
            spread,
            literal: String::new(),
        }
    }

    #[test]
    fn the_near_radius_follows_the_spread_within_its_bounds() {
        assert_eq!(near_radius(Some(0.08)), 0.08);
        assert_eq!(near_radius(Some(0.001)), NEAR_MIN_RADIUS);
        assert_eq!(near_radius(Some(2.0)), NEAR_MAX_RADIUS);
        assert_eq!(near_radius(None), NEAR_MAX_RADIUS);
        assert_eq!(near_radius(Some(f64::NAN)), NEAR_MAX_RADIUS);
    }

    #[test]
    fn a_region_goal_keeps_the_point_on_its_surface() {
        let g = scene_goal(
            &scene(),
            &goal(Relation::Near, Some(("left", Kind::Region)), Some(0.07)),
        )
        .unwrap();
        assert_eq!(g.literals, vec!["(near apple r_g)"]);
        let p = &g.points["r_g"];
        assert_eq!((p.radius, p.on.as_deref()), (0.07, Some("left")));
        // On the obstacle, the surface under the point.
        let g = scene_goal(
            &scene(),
            &goal(Relation::On, Some(("table", Kind::Object)), None),
        )
        .unwrap();
        assert_eq!(g.literals, vec!["(on apple left)"]);
    }

    #[test]
    fn a_pointed_spot_another_object_covers_moves_beside_it() {
        let free = scene_goal(
            &scene(),
            &goal(Relation::Near, Some(("left", Kind::Region)), Some(0.07)),
        )
        .unwrap();
        assert_eq!(free.points["r_g"].xyz, [0.66, 0.25, 0.74]);
        let mut s = scene();
        let mut cup = s.objects[0].clone();
        cup.name = "cup".into();
        cup.shape = Shape::Cylinder {
            radius: 0.04,
            length: 0.1,
        };
        cup.pose.xyz = [0.66, 0.25, 0.79];
        s.objects.push(cup);
        let g = scene_goal(
            &s,
            &goal(Relation::Near, Some(("left", Kind::Region)), Some(0.07)),
        )
        .unwrap();
        let [x, y, z] = g.points["r_g"].xyz;
        assert_eq!(z, 0.74);
        // The cup stands where the person pointed: the spot moves clear of it, not far.
        let moved = (x - 0.66).hypot(y - 0.25);
        assert!(moved >= 0.035 + 0.04 + NEXT_TO_GAP - 1e-9, "{x} {y}");
        assert!(moved <= NEAR_MAX_RADIUS);
        // On the left region (table x 0.57..0.76, y 0.1..0.4) with the apple's footprint.
        assert!((0.605 - 1e-9..=0.725 + 1e-9).contains(&x), "{x}");
        assert!((0.135 - 1e-9..=0.365 + 1e-9).contains(&y), "{y}");
    }

    #[test]
    fn goals_the_scene_cannot_have_are_refused() {
        let s = scene();
        let refused = |g: GroundedGoal| match scene_goal(&s, &g) {
            Err(E2eError::Refused(why)) => why,
            other => panic!("{other:?}"),
        };
        let mut ghost = goal(Relation::Holding, None, None);
        ghost.object.id = Some("ghost".into());
        assert!(refused(ghost).contains("not a movable object"));
        assert!(
            refused(goal(Relation::On, Some(("apple", Kind::Object)), None)).contains("itself")
        );
        assert!(
            refused(goal(Relation::On, Some(("nowhere", Kind::Object)), None))
                .contains("not a surface")
        );
    }
}

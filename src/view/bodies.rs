//! The bodies of a view: the scene's obstacles, surfaces, goal points and objects, and the
//! robot's links as their collision primitives; and, per time sample, the world pose of each
//! body that moves, from migu's own forward kinematics.

use migu_robots::Robot;
use migu_robots::fk::pose_array;
use migu_tamp::manipulation::TimelineSample;
use migu_tamp::scene::{Scene, Shape};
use nalgebra::{Isometry3, Translation3, Vector3};
use serde::Serialize;

/// What a body is, which sets how it is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// A link of the robot.
    Robot,
    /// A fixed obstacle.
    Obstacle,
    /// A placement region on an obstacle.
    Surface,
    /// A goal point and its radius.
    Goal,
    /// A movable object.
    Object,
}

/// One shape of a body, placed in the body's frame.
#[derive(Debug, Clone, Serialize)]
pub struct Part {
    /// The shape (cylinders and capsules along local z, as in scene files).
    pub shape: Shape,
    /// Its pose in the body's frame: `[x, y, z, qx, qy, qz, qw]`.
    pub origin: [f64; 7],
}

/// A rigid body of the view.
#[derive(Debug, Clone, Serialize)]
pub struct Body {
    /// Its name (the link, obstacle, surface, point or object).
    pub name: String,
    /// What it is.
    pub role: Role,
    /// Its colour, `#rrggbb`.
    pub color: String,
    /// Its opacity, 0–1.
    pub opacity: f64,
    /// Its world pose at the start.
    pub pose: [f64; 7],
    /// Its shapes.
    pub parts: Vec<Part>,
}

/// The bodies of a scene and robot, and which of them move.
#[derive(Debug, Clone)]
pub struct Bodies {
    /// Every body, robot links first.
    pub list: Vec<Body>,
    /// Robot bodies: (body, link index).
    links: Vec<(usize, usize)>,
    /// Object bodies: (body, lower-case name).
    objects: Vec<(usize, String)>,
}

/// Colours of the attribute values scenes use, and a palette for objects without one.
fn object_color(name: Option<&str>, k: usize) -> String {
    let named = match name.map(str::to_lowercase).as_deref() {
        Some("red") => "#d64541",
        Some("green") => "#3fa34d",
        Some("blue") => "#3a6fd8",
        Some("yellow") => "#e8c547",
        Some("white") => "#f2f2ee",
        Some("grey" | "gray") => "#8d939a",
        Some("brown") => "#8a5a3b",
        Some("black") => "#2b2b2b",
        Some("orange") => "#ee8a2d",
        Some("purple") => "#8e5bc7",
        _ => "",
    };
    if !named.is_empty() {
        return named.into();
    }
    const PALETTE: [&str; 6] = [
        "#e07a5f", "#3d85c6", "#81b29a", "#f2cc8f", "#9c6ade", "#5fb3b3",
    ];
    PALETTE[k % PALETTE.len()].into()
}

/// A pose rounded to 0.1 mm and 1e-4 in the quaternion (0.2 mrad): finer than a screen
/// shows, at half the digits.
pub fn rounded(p: &Isometry3<f64>) -> [f64; 7] {
    pose_array(p).map(|x| (x * 1e4).round() / 1e4)
}

impl Bodies {
    /// The bodies of `scene` (its goal points included) with `robot`'s links.
    pub fn new(scene: &Scene, robot: &Robot) -> Bodies {
        let mut list = Vec::new();
        let mut links = Vec::new();
        let identity = rounded(&Isometry3::identity());
        for (k, link) in robot.model.links.iter().enumerate() {
            if link.collisions.is_empty() {
                continue;
            }
            let finger = link.name.contains("finger") || link.name.contains("gripper");
            links.push((list.len(), k));
            list.push(Body {
                name: link.name.clone(),
                role: Role::Robot,
                color: if finger { "#4a4f57" } else { "#d5d9df" }.into(),
                opacity: 1.0,
                pose: identity,
                parts: link
                    .collisions
                    .iter()
                    .map(|c| Part {
                        shape: c.shape.clone(),
                        origin: rounded(&c.origin),
                    })
                    .collect(),
            });
        }
        for o in &scene.obstacles {
            let holds = scene.surfaces.iter().any(|s| s.on == o.name);
            list.push(Body {
                name: o.name.clone(),
                role: Role::Obstacle,
                color: if holds { "#b08d68" } else { "#9aa3ad" }.into(),
                opacity: 1.0,
                pose: rounded(&o.pose.isometry()),
                parts: vec![Part {
                    shape: o.shape.clone(),
                    origin: identity,
                }],
            });
        }
        for s in &scene.surfaces {
            let Some((_, o)) = scene.surface(&s.name) else {
                continue;
            };
            // A sheet just above the placement plane; a point region as a small disc.
            let half = [(s.max[0] - s.min[0]) / 2.0, (s.max[1] - s.min[1]) / 2.0];
            let centre = Translation3::new(
                (s.min[0] + s.max[0]) / 2.0,
                (s.min[1] + s.max[1]) / 2.0,
                s.plane(o) + 0.002,
            );
            let shape = if half[0] < 0.005 && half[1] < 0.005 {
                Shape::Cylinder {
                    radius: 0.01,
                    length: 0.002,
                }
            } else {
                Shape::Box {
                    half_extents: Vector3::new(half[0].max(0.002), half[1].max(0.002), 0.001),
                }
            };
            list.push(Body {
                name: s.name.clone(),
                role: Role::Surface,
                color: "#43a047".into(),
                opacity: 0.45,
                pose: rounded(&(o.pose.isometry() * centre)),
                parts: vec![Part {
                    shape,
                    origin: identity,
                }],
            });
        }
        for (name, p) in &scene.points {
            list.push(Body {
                name: name.clone(),
                role: Role::Goal,
                color: "#e53935".into(),
                opacity: 0.3,
                pose: rounded(&Isometry3::translation(p.xyz[0], p.xyz[1], p.xyz[2])),
                parts: vec![Part {
                    shape: Shape::Sphere {
                        radius: p.radius.max(0.01),
                    },
                    origin: identity,
                }],
            });
        }
        let mut objects = Vec::new();
        for (k, o) in scene.objects.iter().enumerate() {
            objects.push((list.len(), o.name.to_lowercase()));
            list.push(Body {
                name: o.name.clone(),
                role: Role::Object,
                color: object_color(o.attributes.get("color").and_then(|c| c.as_str()), k),
                opacity: 1.0,
                pose: rounded(&o.pose.isometry()),
                parts: vec![Part {
                    shape: o.shape.clone(),
                    origin: identity,
                }],
            });
        }
        Bodies {
            list,
            links,
            objects,
        }
    }

    /// The bodies that move, in the order [`Bodies::poses`] gives their poses.
    pub fn moving(&self) -> Vec<usize> {
        self.links
            .iter()
            .map(|(b, _)| *b)
            .chain(self.objects.iter().map(|(b, _)| *b))
            .collect()
    }

    /// The world poses of the moving bodies at `sample`, seven numbers each, flattened.
    pub fn poses(
        &self,
        robot: &Robot,
        sample: &TimelineSample,
        fk: &mut Vec<Isometry3<f64>>,
    ) -> Vec<f64> {
        robot.model.forward_kinematics(&sample.joints, fk);
        let mut out = Vec::with_capacity(7 * (self.links.len() + self.objects.len()));
        for (_, link) in &self.links {
            out.extend(rounded(&(sample.base * fk[*link])));
        }
        for (b, name) in &self.objects {
            let pose = sample.objects.get(name).map_or(self.list[*b].pose, rounded);
            out.extend(pose);
        }
        out
    }
}

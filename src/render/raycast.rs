//! A pinhole camera and a depth image ray-cast from a scene's shapes, with what each pixel
//! sees: an object, an obstacle (and which support surface on it), the floor, or the hand.

use migu_tamp::geometry::WorldShape;
use migu_tamp::scene::{Scene, Shape, half_height};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use parry3d::query::Ray;

/// A pinhole camera posed in the world (optical frame: z forward, x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pinhole {
    /// Camera-to-world.
    pub pose: Isometry3<f64>,
    /// Focal length (px).
    pub focal: f64,
    /// Width (px).
    pub width: usize,
    /// Height (px).
    pub height: usize,
}

impl Pinhole {
    /// A camera at `eye` looking at `at`, the world's z up in the image.
    pub fn looking_at(
        eye: Point3<f64>,
        at: Point3<f64>,
        focal: f64,
        width: usize,
        height: usize,
    ) -> Pinhole {
        let z = (at - eye).normalize();
        let up = if z.cross(&Vector3::z()).norm() < 1e-6 {
            Vector3::x()
        } else {
            Vector3::z()
        };
        let x = z.cross(&up).normalize();
        let y = z.cross(&x);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        Pinhole {
            pose: Isometry3::from_parts(
                eye.coords.into(),
                UnitQuaternion::from_rotation_matrix(&r),
            ),
            focal,
            width,
            height,
        }
    }

    /// The pixel `(u, v)` and optical depth of a world point (depth ≤ 0: behind).
    pub fn project(&self, p: &Point3<f64>) -> (f64, f64, f64) {
        let c = self.pose.inverse() * p;
        (
            c.x / c.z * self.focal + self.width as f64 / 2.0,
            c.y / c.z * self.focal + self.height as f64 / 2.0,
            c.z,
        )
    }

    /// Whether a world point projects at least `margin` pixels inside the image.
    pub fn sees(&self, p: &Point3<f64>, margin: f64) -> bool {
        let (u, v, z) = self.project(p);
        z > 0.2
            && (margin..self.width as f64 - margin).contains(&u)
            && (margin..self.height as f64 - margin).contains(&v)
    }
}

/// What a pixel sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hit {
    /// Nothing within range.
    Nothing,
    /// The floor.
    Floor,
    /// Movable object `i` of the scene.
    Object(usize),
    /// Obstacle `i`, and support surface `j` of the scene when the pixel is on it.
    Obstacle(usize, Option<usize>),
    /// The person's hand.
    Hand,
}

/// A rendered frame: optical depth per pixel (NaN: nothing) and what it sees.
#[derive(Debug, Clone)]
pub struct Raster {
    /// Row-major depth (m).
    pub depth: Vec<f32>,
    /// Row-major hits.
    pub hits: Vec<Hit>,
}

/// Farthest depth rendered (m).
const MAX_DEPTH: f32 = 8.0;

/// The scene's shapes as ray targets, tagged with what they are (made once per scene).
pub fn targets(scene: &Scene) -> Vec<(WorldShape, Hit)> {
    let mut shapes: Vec<(WorldShape, Hit)> = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        shapes.push((
            WorldShape::new(&o.name, &o.shape, &o.pose.isometry()),
            Hit::Object(i),
        ));
    }
    for (i, o) in scene.obstacles.iter().enumerate() {
        shapes.push((
            WorldShape::new(&o.name, &o.shape, &o.pose.isometry()),
            Hit::Obstacle(i, None),
        ));
    }
    shapes
}

/// The scene's targets (see [`targets`]) with the hand's shapes added.
fn with_hand(
    base: &[(WorldShape, Hit)],
    hand: &[(Shape, Isometry3<f64>)],
) -> Vec<(WorldShape, Hit)> {
    let mut shapes = base.to_vec();
    shapes.extend(
        hand.iter()
            .map(|(s, p)| (WorldShape::new("hand", s, p), Hit::Hand)),
    );
    shapes
}

/// The first thing the ray through pixel position `(u, v)` meets: its optical depth and
/// what it is.
fn cast(scene: &Scene, cam: &Pinhole, shapes: &[(WorldShape, Hit)], u: f64, v: f64) -> (f32, Hit) {
    let origin = cam.pose.translation.vector.cast::<f32>();
    let d_cam = Vector3::new(
        (u - cam.width as f64 / 2.0) / cam.focal,
        (v - cam.height as f64 / 2.0) / cam.focal,
        1.0,
    );
    let d = (cam.pose.rotation * d_cam).cast::<f32>();
    let ray = Ray::new(Point3::from(origin), d);
    // The direction has unit optical z, so the time of impact is the optical depth.
    let mut best = (MAX_DEPTH, Hit::Nothing);
    if d.z < 0.0 {
        let t = -origin.z / d.z;
        if t > 0.0 && t < best.0 {
            best = (t, Hit::Floor);
        }
    }
    for (s, tag) in shapes {
        if let Some(t) = s.shape.cast_ray(&s.shape_pose, &ray, best.0, true)
            && t > 0.0
            && t < best.0
        {
            best = (t, *tag);
        }
    }
    if let Hit::Obstacle(i, _) = best.1 {
        let p = (origin + d * best.0).cast::<f64>();
        best.1 = Hit::Obstacle(i, surface_at(scene, i, &Point3::from(p)));
    }
    best
}

/// Renders `scene` (and `hand`, shapes at world poses) as `cam` sees it.
pub fn render(
    scene: &Scene,
    cam: &Pinhole,
    base: &[(WorldShape, Hit)],
    hand: &[(Shape, Isometry3<f64>)],
) -> Raster {
    let shapes = with_hand(base, hand);
    let (w, h) = (cam.width, cam.height);
    let mut depth = vec![f32::NAN; w * h];
    let mut hits = vec![Hit::Nothing; w * h];
    for v in 0..h {
        for u in 0..w {
            let (t, hit) = cast(scene, cam, &shapes, u as f64 + 0.5, v as f64 + 0.5);
            let k = v * w + u;
            if hit != Hit::Nothing {
                depth[k] = t;
            }
            hits[k] = hit;
        }
    }
    Raster { depth, hits }
}

/// What the camera sees at the pixels where `points` project (with `hand` in the scene).
pub fn render_pixels(
    scene: &Scene,
    cam: &Pinhole,
    base: &[(WorldShape, Hit)],
    hand: &[(Shape, Isometry3<f64>)],
    points: &[Point3<f64>],
) -> Vec<Hit> {
    let shapes = with_hand(base, hand);
    points
        .iter()
        .map(|p| {
            let (u, v, _) = cam.project(p);
            cast(scene, cam, &shapes, u.floor() + 0.5, v.floor() + 0.5).1
        })
        .collect()
}

/// The support surface of obstacle `i` a world point lies on (on its top, inside the
/// surface's rectangle).
fn surface_at(scene: &Scene, i: usize, p: &Point3<f64>) -> Option<usize> {
    let ob = &scene.obstacles[i];
    let local = ob.pose.isometry().inverse() * p;
    let top = half_height(&ob.shape);
    if (local.z - top).abs() > 2e-3 {
        return None;
    }
    scene.surfaces.iter().position(|s| {
        s.on == ob.name
            && (s.min[0]..=s.max[0]).contains(&local.x)
            && (s.min[1]..=s.max[1]).contains(&local.y)
    })
}

//! A sphere model generated from each link's collision primitives, for fast conservative
//! collision checks: every point of every primitive's surface lies inside some sphere.
//!
//! Spheres stay spheres; capsules and slim cylinders become a row of spheres along their
//! axis; boxes, wide cylinders and meshes are covered cell by cell on a grid, keeping the
//! cells the surface passes through.

use crate::model::{Collision, RobotModel, Shape};
use nalgebra::{Isometry3, Point3, Vector3};

/// A sphere in its link's frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sphere {
    /// Centre in the link frame.
    pub center: Point3<f64>,
    /// Radius.
    pub radius: f64,
}

/// Largest grid cell used to cover boxes, wide cylinders and meshes (m).
pub const MAX_CELL: f64 = 0.07;

/// Spheres of every link, indexed like `model.links`.
pub fn sphere_model(model: &RobotModel) -> Vec<Vec<Sphere>> {
    model
        .links
        .iter()
        .map(|l| l.collisions.iter().flat_map(cover).collect())
        .collect()
}

/// Most spheres [`inscribed`] puts in one shape.
const MAX_INSCRIBED: usize = 32;

/// Spheres inside one placed shape, in the link frame: a sphere of these that touches an
/// obstacle proves the shape does, without an exact query. Empty for meshes.
pub fn inscribed(c: &Collision) -> Vec<Sphere> {
    // Centres on a grid over the box [-e, e] shrunk by r, at most r apart on each axis.
    let grid = |e: [f64; 3], r: f64| -> Vec<Point3<f64>> {
        let axis = |h: f64| -> Vec<f64> {
            let span = (h - r).max(0.0);
            let n = (2.0 * span / r).ceil().max(0.0) as usize;
            (0..=n)
                .map(|i| {
                    if n == 0 {
                        0.0
                    } else {
                        -span + 2.0 * span * i as f64 / n as f64
                    }
                })
                .collect()
        };
        let (xs, ys, zs) = (axis(e[0]), axis(e[1]), axis(e[2]));
        let mut out = Vec::new();
        for x in &xs {
            for y in &ys {
                for z in &zs {
                    out.push(Point3::new(*x, *y, *z));
                }
            }
        }
        out
    };
    let (centres, radius) = match &c.shape {
        Shape::Sphere { radius } => (vec![Point3::origin()], *radius),
        Shape::Capsule { radius, length } => {
            (grid([0.0, 0.0, length / 2.0 + radius], *radius), *radius)
        }
        Shape::Cylinder { radius, length } => {
            let r = radius.min(length / 2.0);
            (grid([r, r, length / 2.0], r), r)
        }
        Shape::Box { half_extents: h } => {
            let r = h.x.min(h.y).min(h.z);
            (grid([h.x, h.y, h.z], r), r)
        }
        Shape::Mesh { .. } => (Vec::new(), 0.0),
    };
    if centres.len() > MAX_INSCRIBED || radius <= 0.0 {
        return Vec::new();
    }
    centres
        .into_iter()
        .map(|p| Sphere {
            center: c.origin * p,
            radius,
        })
        .collect()
}

/// Spheres covering one placed shape, in the link frame.
pub fn cover(c: &Collision) -> Vec<Sphere> {
    let place = |p: Point3<f64>, r: f64| Sphere {
        center: c.origin * p,
        radius: r,
    };
    match &c.shape {
        Shape::Sphere { radius } => vec![place(Point3::origin(), *radius)],
        Shape::Capsule { radius, length } => along_axis(*radius, *length)
            .into_iter()
            .map(|(p, r)| place(p, r))
            .collect(),
        Shape::Cylinder { radius, length }
            if *radius <= 0.6 * length.max(*radius * 0.1) || *radius <= MAX_CELL =>
        {
            along_axis(*radius, *length)
                .into_iter()
                .map(|(p, r)| place(p, r))
                .collect()
        }
        shape => {
            let (lo, hi) = bounds(shape);
            let sdf = |p: &Point3<f64>| signed_distance(shape, p);
            grid_cover(lo, hi, &sdf)
                .into_iter()
                .map(|(p, r)| place(p, r))
                .collect()
        }
    }
}

/// A row of spheres on the z axis from `-length/2` to `length/2`, spaced at most `radius/2`,
/// each enlarged so the rim between two centres is covered too.
fn along_axis(radius: f64, length: f64) -> Vec<(Point3<f64>, f64)> {
    let spacing = (radius * 0.5).max(1e-6);
    let n = (length / spacing).ceil().max(1.0) as usize;
    let step = length / n as f64;
    let r = (radius * radius + (step * 0.5) * (step * 0.5)).sqrt();
    (0..=n)
        .map(|i| (Point3::new(0.0, 0.0, -length / 2.0 + step * i as f64), r))
        .collect()
}

fn bounds(shape: &Shape) -> (Point3<f64>, Point3<f64>) {
    match shape {
        Shape::Box { half_extents } => (Point3::from(-half_extents), Point3::from(*half_extents)),
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
            let h = length / 2.0
                + if matches!(shape, Shape::Capsule { .. }) {
                    *radius
                } else {
                    0.0
                };
            (
                Point3::new(-radius, -radius, -h),
                Point3::new(*radius, *radius, h),
            )
        }
        Shape::Sphere { radius } => (
            Point3::new(-radius, -radius, -radius),
            Point3::new(*radius, *radius, *radius),
        ),
        Shape::Mesh { vertices, .. } => {
            let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
            let mut hi = -lo;
            for v in vertices {
                lo = lo.inf(v);
                hi = hi.sup(v);
            }
            if vertices.is_empty() {
                (Point3::origin(), Point3::origin())
            } else {
                (lo, hi)
            }
        }
    }
}

/// Signed distance to the shape's surface (negative inside). A mesh is treated as its box.
pub fn signed_distance(shape: &Shape, p: &Point3<f64>) -> f64 {
    match shape {
        Shape::Box { half_extents } => box_sdf(half_extents, p),
        Shape::Sphere { radius } => p.coords.norm() - radius,
        Shape::Capsule { radius, length } => {
            let z = p.z.clamp(-length / 2.0, length / 2.0);
            (p - Point3::new(0.0, 0.0, z)).norm() - radius
        }
        Shape::Cylinder { radius, length } => {
            let d = Vector3::new(p.xy().coords.norm() - radius, p.z.abs() - length / 2.0, 0.0);
            let outside = Vector3::new(d.x.max(0.0), d.y.max(0.0), 0.0).norm();
            outside + d.x.max(d.y).min(0.0)
        }
        Shape::Mesh { .. } => {
            let (lo, hi) = bounds(shape);
            let c = nalgebra::center(&lo, &hi);
            box_sdf(&((hi - lo) / 2.0), &Point3::from(p - c))
        }
    }
}

fn box_sdf(h: &Vector3<f64>, p: &Point3<f64>) -> f64 {
    let q = p.coords.abs() - h;
    q.sup(&Vector3::zeros()).norm() + q.max().min(0.0)
}

/// Cells of a grid over `[lo, hi]` that the surface passes through, each as its covering sphere.
fn grid_cover(
    lo: Point3<f64>,
    hi: Point3<f64>,
    sdf: &dyn Fn(&Point3<f64>) -> f64,
) -> Vec<(Point3<f64>, f64)> {
    let size = hi - lo;
    let smallest = size.min().max(1e-4);
    let cell = MAX_CELL.min(smallest);
    let n = size.map(|s| (s / cell).ceil().max(1.0) as usize);
    let step = Vector3::new(
        size.x / n.x as f64,
        size.y / n.y as f64,
        size.z / n.z as f64,
    );
    let r = step.norm() / 2.0;
    let mut out = Vec::new();
    for i in 0..n.x {
        for j in 0..n.y {
            for k in 0..n.z {
                let c = lo
                    + Vector3::new(
                        (i as f64 + 0.5) * step.x,
                        (j as f64 + 0.5) * step.y,
                        (k as f64 + 0.5) * step.z,
                    );
                if sdf(&c).abs() <= r {
                    out.push((c, r));
                }
            }
        }
    }
    out
}

/// World-frame centres of a link's spheres, for link pose `pose`.
pub fn place<'a>(
    spheres: &'a [Sphere],
    pose: &Isometry3<f64>,
) -> impl Iterator<Item = (Point3<f64>, f64)> + 'a {
    let pose = *pose;
    spheres.iter().map(move |s| (pose * s.center, s.radius))
}

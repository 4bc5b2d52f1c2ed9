//! The generator's scene: boxes standing on a table plane and bands of the table top (the
//! regions a person can mean by "here"), ray-cast into a depth image and a label image.

use crate::images::Depth;
use nalgebra::{Point3, Vector3};

/// Image size of generated scenarios.
pub const WIDTH: usize = 160;
/// Image height.
pub const HEIGHT: usize = 120;
/// Focal length (px).
pub const F: f64 = 110.0;
/// The support plane, below the camera (image y points down).
pub const TABLE_Y: f64 = 0.6;
/// Rays that meet nothing nearer end here (m).
const FAR: f64 = 5.0;

/// An upright box standing on the table.
pub struct Item {
    /// Bottom centre on the table (camera frame).
    pub centre: Point3<f64>,
    /// Half extents along x, y (half the height) and z.
    pub half: [f64; 3],
    /// Its category ("cup", ...).
    pub category: &'static str,
    /// Its colour.
    pub color: &'static str,
}

impl Item {
    /// The centre of its top face: where a person aims at it.
    pub fn top(&self) -> Point3<f64> {
        Point3::new(self.centre.x, TABLE_Y - 2.0 * self.half[1], self.centre.z)
    }
}

/// A rectangle of the table top, `x0..x1` by `z0..z1` (camera frame).
#[derive(Debug, Clone, Copy)]
pub struct Band {
    /// Left edge (x).
    pub x0: f64,
    /// Right edge.
    pub x1: f64,
    /// Near edge (z).
    pub z0: f64,
    /// Far edge.
    pub z1: f64,
}

impl Band {
    /// Whether the table point `p` is on the band.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        (self.x0..self.x1).contains(&p.x) && (self.z0..self.z1).contains(&p.z)
    }
}

/// What a pixel sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seen {
    /// Nothing of interest (bare table or background).
    Nothing,
    /// Item `k`.
    Item(usize),
    /// Band `k` of the table top.
    Band(usize),
}

/// The rendered scene: depth (along the optical axis) and what each pixel sees.
pub struct Rendered {
    /// Depth image.
    pub depth: Depth,
    /// Per pixel, row-major.
    pub seen: Vec<Seen>,
}

impl Rendered {
    /// Whether any pixel sees `what`.
    pub fn shows(&self, what: Seen) -> bool {
        self.seen.contains(&what)
    }

    /// How many pixels see `what`.
    pub fn count(&self, what: Seen) -> usize {
        self.seen.iter().filter(|&&s| s == what).count()
    }
}

/// The pixel (u, v) a camera-frame point projects to.
pub fn project(p: &Point3<f64>) -> (f64, f64) {
    (
        p.x / p.z * F + WIDTH as f64 / 2.0,
        p.y / p.z * F + HEIGHT as f64 / 2.0,
    )
}

/// Ray-casts the items over the table plane; table pixels on a band see the band.
pub fn render(items: &[Item], bands: &[Band]) -> Rendered {
    let mut metres = vec![f32::NAN; WIDTH * HEIGHT];
    let mut seen = vec![Seen::Nothing; WIDTH * HEIGHT];
    for v in 0..HEIGHT {
        for u in 0..WIDTH {
            // Depth along z: d.z = 1.
            let d = Vector3::new(
                (u as f64 + 0.5 - WIDTH as f64 / 2.0) / F,
                (v as f64 + 0.5 - HEIGHT as f64 / 2.0) / F,
                1.0,
            );
            let table = if d.y > 0.0 { TABLE_Y / d.y } else { FAR };
            let mut best = table.min(FAR);
            let mut what = match bands
                .iter()
                .position(|b| b.contains(&Point3::from(d * best)))
            {
                Some(k) if best == table => Seen::Band(k),
                _ => Seen::Nothing,
            };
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
                    let (p, q) = (lo[a] / d[a], hi[a] / d[a]);
                    t0 = t0.max(p.min(q));
                    t1 = t1.min(p.max(q));
                }
                if t0 <= t1 && t0 > 0.0 && t0 < best {
                    best = t0;
                    what = Seen::Item(k);
                }
            }
            metres[v * WIDTH + u] = best as f32;
            seen[v * WIDTH + u] = what;
        }
    }
    Rendered {
        depth: Depth {
            width: WIDTH,
            height: HEIGHT,
            metres,
        },
        seen,
    }
}

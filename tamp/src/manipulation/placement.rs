//! Where an object may stand on a support region. A packed lattice comes first: spots
//! aligned with the region, a finger's width apart along one axis, in a seeded order; then
//! lattice spots alternate with uniform samples at any yaw. Uniform samples alone almost never fit five blocks on a plate that holds six (each
//! block rules out a square twice its width), whereas two independent draws from a lattice
//! collide only when they pick the same spot, which re-asking the later one repairs.

use super::streams::shapes_clear;
use crate::geometry::WorldShape;
use crate::scene::{Holds, Obstacle, Pose, Scene, Surface, base_of};
use migu_robots::model::Shape;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Gap between lattice spots along the axis a top grasp closes on: a gripper finger (14 mm)
/// with room for the approach.
pub const FINGER_GAP: f64 = 0.05;

/// Gap between lattice spots along the other axis: the palm (13 x 10 cm) reaches below the
/// top of a neighbour as tall as the object and overhangs it by 15 mm on that axis.
pub const SIDE_GAP: f64 = 0.025;

/// Lifted by this much above the support, so a placed object is not in contact.
pub const CLEARANCE: f64 = 0.001;

/// The grid (m) and the turns over which a region is searched for one free placement.
pub const PROOF_GRID: f64 = 0.01;
/// See [`PROOF_GRID`].
pub const PROOF_YAWS: usize = 8;

/// The fixed obstacles a placement on one support must stay clear of: all but the support.
pub struct FixedAround {
    fixed: Vec<WorldShape>,
}

impl FixedAround {
    /// The scene's obstacles other than `support`.
    pub fn new(scene: &Scene, support: &str) -> FixedAround {
        FixedAround {
            fixed: scene
                .obstacles
                .iter()
                .filter(|o| o.name != support)
                .map(|o| WorldShape::new(&o.name, &o.shape, &o.pose.isometry()))
                .collect(),
        }
    }

    /// Whether `shape` (named `name`) at `pose` is clear of every one.
    pub fn admits(&self, name: &str, shape: &Shape, pose: &Pose) -> bool {
        let placed = WorldShape::new(name, shape, &pose.isometry());
        self.fixed.iter().all(|f| shapes_clear(&placed, f))
    }
}

/// A seeded sequence of placements of one shape on one region.
pub struct Placements {
    top: Isometry3<f64>,
    z: f64,
    cells: Vec<(f64, f64, f64)>,
    next: usize,
    calls: usize,
    lo: [f64; 2],
    hi: [f64; 2],
    rng: ChaCha8Rng,
    /// The turn (relative to the region) to keep, when the object's own turn matters.
    keep_turn: Option<f64>,
}

/// The turns of an object on a point region: sixteenths of a turn, as template grasps are
/// turned about their axis. A held object's turn is its grasp's: the turns of a placement
/// are the directions the hand may come from.
pub const POINT_TURNS: usize = 16;

impl Placements {
    /// The placements of `shape` on `surface` (lying on `support`), or `None` when the region
    /// cannot hold the shape at any yaw. The lattice starts at the region's corner nearest
    /// `robot` (the base, in the world), where spots are easiest to reach.
    pub fn new(
        shape: &Shape,
        surface: &Surface,
        support: &Obstacle,
        robot: &Point3<f64>,
        seed: u64,
    ) -> Option<Self> {
        let (lo, hi) = surface.origin_region(footprint(shape));
        let (hx, hy) = aligned_half_extents(shape);
        let top = support.pose.isometry();
        let near = top.inverse() * robot;
        let centre = [
            0.5 * (surface.min[0] + surface.max[0]),
            0.5 * (surface.min[1] + surface.max[1]),
        ];
        // Spots along one axis, `gap` apart, from the end nearest the robot: footprints
        // within the region, or origins within it (one spot for a point).
        let spots = |axis: usize, h: f64, gap: f64| -> Vec<f64> {
            let pitch = 2.0 * h + gap;
            let (min, max, first, n) = match surface.holds {
                Holds::Footprint => {
                    let (min, max) = (surface.min[axis], surface.max[axis]);
                    (
                        min,
                        max,
                        h,
                        ((max - min + gap) / pitch + 1e-9).floor() as usize,
                    )
                }
                Holds::Origin => {
                    let (min, max) = (lo[axis], hi[axis]);
                    (
                        min,
                        max,
                        0.0,
                        ((max - min) / pitch + 1e-9).floor() as usize + 1,
                    )
                }
            };
            (0..n)
                .map(|i| {
                    let d = first + i as f64 * pitch;
                    if near[axis] <= centre[axis] {
                        min + d
                    } else {
                        max - d
                    }
                })
                .collect()
        };
        // The fingers need the wide gap along one axis only: take the one that fits more.
        let lattice = |wide: usize| -> Vec<(f64, f64)> {
            let gap = |axis| if axis == wide { FINGER_GAP } else { SIDE_GAP };
            let ys = spots(1, hy, gap(1));
            spots(0, hx, gap(0))
                .into_iter()
                .flat_map(|x| ys.iter().map(move |&y| (x, y)))
                .collect()
        };
        let (along_x, along_y) = (lattice(0), lattice(1));
        let spots = if along_y.len() > along_x.len() {
            along_y
        } else {
            along_x
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut cells: Vec<(f64, f64, f64)> = spots
            .into_iter()
            // Half turns keep the footprint aligned with the lattice.
            .map(|(x, y)| (x, y, if rng.random::<bool>() { 0.0 } else { PI }))
            .collect();
        cells.shuffle(&mut rng);
        if cells.is_empty() && (lo[0] > hi[0] || lo[1] > hi[1]) {
            return None;
        }
        Some(Placements {
            top,
            z: surface.plane(support) + base_of(shape) + CLEARANCE,
            cells,
            next: 0,
            calls: 0,
            lo,
            hi,
            rng,
            keep_turn: None,
        })
    }

    /// The placements turned as the object stands at world heading `yaw`, and on a point
    /// region turns near it, nearest first: grasps from templates are fixed in the object's
    /// frame, so its own turn keeps the grasp it was picked with facing the robot.
    pub fn turned(mut self, yaw: f64) -> Self {
        let turn = yaw - self.top.rotation.euler_angles().2;
        for c in &mut self.cells {
            c.2 = turn;
        }
        self.keep_turn = Some(turn);
        self
    }

    /// Every placement on a grid of [`PROOF_GRID`] over the region at [`PROOF_YAWS`] turns,
    /// in the world frame, made as it is asked for: for proving that no placement exists
    /// (when none of them is free), which a free region answers at its first.
    pub fn grid(&self) -> impl Iterator<Item = Pose> + '_ {
        let n = |lo: f64, hi: f64| ((hi - lo) / PROOF_GRID).floor().max(0.0) as usize + 1;
        let fits = self.lo[0] <= self.hi[0] && self.lo[1] <= self.hi[1];
        let (nx, ny) = if fits {
            (n(self.lo[0], self.hi[0]), n(self.lo[1], self.hi[1]))
        } else {
            (0, 0)
        };
        let base_yaw = self.top.rotation.euler_angles().2;
        (0..nx * ny * PROOF_YAWS).map(move |k| {
            let (cell, turn) = (k / PROOF_YAWS, k % PROOF_YAWS);
            let (i, j) = (cell / ny, cell % ny);
            let at = self.top
                * Point3::new(
                    (self.lo[0] + i as f64 * PROOF_GRID).min(self.hi[0]),
                    (self.lo[1] + j as f64 * PROOF_GRID).min(self.hi[1]),
                    self.z,
                );
            yawed(at.coords, base_yaw + turn as f64 * PI / PROOF_YAWS as f64)
        })
    }

    /// The next placement, in the world frame, or `None` when there is none left: on a point
    /// region each of its turns once, nearest the kept one first. Elsewhere, after the first
    /// pass over the lattice, lattice spots (in a new order each pass) alternate with uniform
    /// samples: a spot taken by a neighbour in one plan may be free in the next.
    pub fn next_pose(&mut self) -> Option<Pose> {
        let fits = self.lo[0] <= self.hi[0] && self.lo[1] <= self.hi[1];
        let first_pass = self.next < self.cells.len();
        let uniform = self.cells.is_empty() || (!first_pass && fits && self.calls % 2 == 1);
        let k = self.calls;
        self.calls += 1;
        let (x, y, yaw) = if self.lo == self.hi {
            if k >= POINT_TURNS {
                return None;
            }
            let turn = self
                .keep_turn
                .or(self.cells.first().map(|c| c.2))
                .unwrap_or(0.0);
            (self.lo[0], self.lo[1], turn + nearest_turn(k, POINT_TURNS))
        } else if uniform {
            (
                self.rng.random_range(self.lo[0]..=self.hi[0]),
                self.rng.random_range(self.lo[1]..=self.hi[1]),
                self.rng.random_range(-PI..PI),
            )
        } else {
            if self.next > 0 && self.next % self.cells.len() == 0 {
                self.cells.shuffle(&mut self.rng);
            }
            let c = self.cells[self.next % self.cells.len()];
            self.next += 1;
            c
        };
        let at = self.top * Point3::new(x, y, self.z);
        let yaw = yaw + self.top.rotation.euler_angles().2;
        Some(yawed(at.coords, yaw))
    }
}

/// The `k`-th of `n` turns (rad) nearest none first: 0, +1, -1, +2, ... `n`-ths of a turn.
pub fn nearest_turn(k: usize, n: usize) -> f64 {
    let step = k.div_ceil(2) as f64 * if k % 2 == 1 { 1.0 } else { -1.0 };
    step * 2.0 * PI / n as f64
}

/// The radius of the shape's footprint about its vertical axis (any yaw fits within it).
pub fn footprint(shape: &Shape) -> f64 {
    match shape {
        Shape::Box { half_extents: h } => h.x.hypot(h.y),
        Shape::Cylinder { radius, .. }
        | Shape::Capsule { radius, .. }
        | Shape::Sphere { radius } => *radius,
        Shape::Mesh { vertices, .. } => vertices.iter().map(|v| v.x.hypot(v.y)).fold(0.0, f64::max),
    }
}

/// Half extents of the footprint at zero yaw, along x and y.
fn aligned_half_extents(shape: &Shape) -> (f64, f64) {
    match shape {
        Shape::Box { half_extents: h } => (h.x, h.y),
        Shape::Mesh { vertices, .. } => vertices.iter().fold((0.0, 0.0), |(x, y), v| {
            (f64::max(x, v.x.abs()), f64::max(y, v.y.abs()))
        }),
        _ => {
            let r = footprint(shape);
            (r, r)
        }
    }
}

/// A pose at `at` turned by `yaw` about the vertical.
pub fn yawed(at: Vector3<f64>, yaw: f64) -> Pose {
    Pose::from_isometry(&Isometry3::from_parts(
        Translation3::from(at),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn plate(half: f64) -> (Surface, Obstacle) {
        let ob = Obstacle {
            name: "plate_board".into(),
            shape: Shape::Box {
                half_extents: Vector3::new(half, half, 0.005),
            },
            pose: Pose::from_isometry(&Isometry3::translation(0.7, 0.2, 0.745)),
        };
        let s = Surface {
            name: "plate".into(),
            on: "plate_board".into(),
            min: [-half, -half],
            max: [half, half],
            z: None,
            holds: Default::default(),
        };
        (s, ob)
    }

    #[test]
    fn a_lattice_packs_six_blocks_on_a_plate_and_keeps_the_gaps() {
        let block = Shape::Box {
            half_extents: Vector3::new(0.035, 0.035, 0.05),
        };
        let (s, ob) = plate(0.135);
        let mut p = Placements::new(&block, &s, &ob, &Point3::origin(), 3).unwrap();
        let spots: Vec<Vector3<f64>> = (0..6)
            .map(|_| p.next_pose().unwrap().isometry().translation.vector)
            .collect();
        for (i, a) in spots.iter().enumerate() {
            assert!(
                (a.x - 0.7).abs() <= 0.1 + 1e-9 && (a.y - 0.2).abs() <= 0.1 + 1e-9,
                "{a:?}"
            );
            for b in &spots[i + 1..] {
                let (dx, dy) = ((a.x - b.x).abs(), (a.y - b.y).abs());
                assert!(
                    dx >= 0.07 + SIDE_GAP - 1e-9 || dy >= 0.07 + SIDE_GAP - 1e-9,
                    "{a:?} {b:?}"
                );
            }
        }
        // The lattice starts at the corner nearest the robot, at the origin.
        assert!(
            spots
                .iter()
                .any(|a| (a.x - 0.6).abs() < 1e-9 && (a.y - 0.1).abs() < 1e-9)
        );
    }

    #[test]
    fn a_region_smaller_than_the_object_holds_nothing() {
        let block = Shape::Box {
            half_extents: Vector3::new(0.045, 0.045, 0.06),
        };
        let (s, ob) = plate(0.02);
        assert!(Placements::new(&block, &s, &ob, &Point3::origin(), 0).is_none());
    }

    #[test]
    fn a_point_region_offers_each_sixteenth_of_a_turn_once_nearest_the_kept_one_first() {
        let block = Shape::Box {
            half_extents: Vector3::new(0.02, 0.02, 0.02),
        };
        let (mut s, ob) = plate(0.1);
        (s.min, s.max, s.holds) = ([0.05, -0.02], [0.05, -0.02], Holds::Origin);
        let mut p = Placements::new(&block, &s, &ob, &Point3::origin(), 7)
            .unwrap()
            .turned(0.3);
        let poses: Vec<Pose> = std::iter::from_fn(|| p.next_pose()).collect();
        assert_eq!(poses.len(), POINT_TURNS, "then none: the stream is done");
        let yaws: Vec<f64> = poses
            .iter()
            .map(|q| {
                let iso = q.isometry();
                let at = iso.translation.vector;
                assert!(
                    (at.x - 0.75).abs() < 1e-9 && (at.y - 0.18).abs() < 1e-9,
                    "{at:?}"
                );
                iso.rotation.euler_angles().2
            })
            .collect();
        assert!((yaws[0] - 0.3).abs() < 1e-9);
        let sixteenth = 2.0 * PI / POINT_TURNS as f64;
        assert!((yaws[1] - (0.3 + sixteenth)).abs() < 1e-9);
        assert!((yaws[2] - (0.3 - sixteenth)).abs() < 1e-9);
        // Every turn once: no two alike modulo a full turn.
        for (i, a) in yaws.iter().enumerate() {
            for b in &yaws[i + 1..] {
                let d = (a - b).rem_euclid(2.0 * PI);
                assert!(d > 1e-6 && d < 2.0 * PI - 1e-6, "{a} {b}");
            }
        }
    }
}

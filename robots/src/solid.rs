//! Closed triangle meshes as solids. parry's queries on a triangle mesh see only its
//! surface, so a shape wholly inside a mesh (two identical objects at one spot, a block
//! sunk in a table) would pass as free. A convex mesh becomes a convex polyhedron, solid
//! for every query; any other becomes a triangle mesh, wound outward, whose inside is
//! found by its winding number ([`winding_number`]), and [`inside_either`] completes a
//! surface query with it.

use nalgebra::Point3;
use parry3d::math::{Isometry, Real};
use parry3d::shape::{ConvexPolyhedron, Shape, SharedShape, TriMeshFlags};
use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::{Mutex, OnceLock};

/// How much of its convex hull a mesh may leave empty and still be taken as convex
/// (relative volume): rounding in exported files, not a concavity.
const CONVEX_TOLERANCE: f64 = 1e-3;

/// The signed volume of a triangle mesh (positive when its triangles wind outward).
pub fn signed_volume(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| vertices.get(i as usize));
            Some(a?.coords.dot(&b?.coords.cross(&c?.coords)) / 6.0)
        })
        .sum()
}

fn build(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Option<SharedShape> {
    let points: Vec<Point3<Real>> = vertices.iter().map(|p| p.cast::<Real>()).collect();
    let volume = signed_volume(vertices, triangles);
    if let Some(hull) = ConvexPolyhedron::from_convex_hull(&points) {
        let hull_volume = f64::from(hull.mass_properties(1.0).mass());
        if hull_volume > 0.0 && (hull_volume - volume.abs()).abs() <= CONVEX_TOLERANCE * hull_volume
        {
            return Some(SharedShape::new(hull));
        }
    }
    // Outward winding, for a positive winding number inside. Doubled or opposed triangles
    // are kept: they cancel or count as the file has them, which the winding number needs.
    let oriented: Vec<[u32; 3]> = if volume < 0.0 {
        triangles.iter().map(|&[a, b, c]| [a, c, b]).collect()
    } else {
        triangles.to_vec()
    };
    let flags = TriMeshFlags::MERGE_DUPLICATE_VERTICES | TriMeshFlags::DELETE_DEGENERATE_TRIANGLES;
    SharedShape::trimesh_with_flags(points.clone(), oriented.clone(), flags)
        .or_else(|_| SharedShape::trimesh(points, oriented))
        .ok()
}

/// The parry shape of a closed mesh, made once per distinct mesh: a convex polyhedron when
/// the mesh is convex, else a triangle mesh wound outward. `None` for a mesh parry refuses
/// (no triangle left).
pub fn mesh_shape(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Option<SharedShape> {
    static CACHE: OnceLock<Mutex<HashMap<u64, Option<SharedShape>>>> = OnceLock::new();
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for v in vertices {
        v.coords.iter().for_each(|c| c.to_bits().hash(&mut h));
    }
    triangles.hash(&mut h);
    let key = h.finish();
    let cache = CACHE.get_or_init(Default::default);
    if let Some(s) = cache.lock().expect("mesh cache").get(&key) {
        return s.clone();
    }
    let shape = build(vertices, triangles);
    cache.lock().expect("mesh cache").insert(key, shape.clone());
    shape
}

/// A point of a shape in its own frame: a vertex of a triangle mesh (on its surface), else a
/// point inside (the centre of its bounding box for convex shapes).
pub fn reference_point(shape: &dyn Shape) -> Point3<Real> {
    match shape.as_trimesh() {
        Some(m) => m.vertices().first().copied().unwrap_or_else(Point3::origin),
        None => shape.compute_local_aabb().center(),
    }
}

/// The generalised winding number of a triangle mesh about a point (Jacobson, Kavan and
/// Sorkine-Hornung 2013): the signed solid angle its triangles subtend, in full turns. ±1
/// inside a closed mesh, 0 outside, and close to those for a mesh with small holes, doubled
/// faces or seams, where a closest-feature (pseudo-normal) test can flip far from the mesh.
pub fn winding_number(mesh: &parry3d::shape::TriMesh, p: &Point3<Real>) -> f64 {
    let v = mesh.vertices();
    let solid_angle: f64 = mesh
        .indices()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| (v[i as usize] - p).cast::<f64>());
            let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
            let det = a.dot(&b.cross(&c));
            let div = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
            2.0 * det.atan2(div)
        })
        .sum();
    solid_angle / (4.0 * std::f64::consts::PI)
}

/// Whether the world point `p` is inside `shape` at `pose`; a triangle mesh is solid where
/// its winding number is at least a half turn.
pub fn contains(pose: &Isometry<Real>, shape: &dyn Shape, p: &Point3<Real>) -> bool {
    let local = pose.inverse_transform_point(p);
    match shape.as_trimesh() {
        Some(m) => {
            m.local_aabb().contains_local_point(&local) && winding_number(m, &local).abs() >= 0.5
        }
        None => shape.contains_local_point(&local),
    }
}

/// Whether one of two shapes lies wholly inside the other when one is a triangle mesh: the
/// case a surface query misses. Exact given that their surfaces do not cross.
pub fn inside_either(
    pa: &Isometry<Real>,
    a: &dyn Shape,
    pb: &Isometry<Real>,
    b: &dyn Shape,
) -> bool {
    if a.as_trimesh().is_none() && b.as_trimesh().is_none() {
        return false;
    }
    contains(pa, a, &(pb * reference_point(b))) || contains(pb, b, &(pa * reference_point(a)))
}

/// How deep a point of either shape's surface lies inside the other (m; 0 when none does),
/// where one is a triangle mesh: its vertices and the centres of its triangles (a convex
/// polyhedron's vertices). Two crossing surfaces have a shallow contact wherever they cross
/// (two triangles part with a small shift), however deep the solids overlap; a surface point
/// inside the other solid is at least as deep as its distance to that solid's surface.
/// Centres count because two objects of one height have their vertices on each other's top
/// and bottom planes, at no depth.
pub fn surface_depth(
    pa: &Isometry<Real>,
    a: &dyn Shape,
    pb: &Isometry<Real>,
    b: &dyn Shape,
) -> f64 {
    if a.as_trimesh().is_none() && b.as_trimesh().is_none() {
        return 0.0;
    }
    let into = |pv: &Isometry<Real>, v: &dyn Shape, ps: &Isometry<Real>, s: &dyn Shape| {
        let points: Vec<Point3<Real>> = match (v.as_trimesh(), v.as_convex_polyhedron()) {
            (Some(m), _) => {
                let vs = m.vertices();
                let centres = m.indices().iter().map(|t| {
                    let [a, b, c] = t.map(|i| vs[i as usize].coords);
                    Point3::from((a + b + c) / 3.0)
                });
                vs.iter().copied().chain(centres).collect()
            }
            (None, Some(c)) => c.points().to_vec(),
            _ => return 0.0,
        };
        let bounds = s.compute_aabb(ps);
        points
            .iter()
            .map(|p| pv * p)
            .filter(|p| bounds.contains_local_point(p) && contains(ps, s, p))
            .map(|p| {
                let local = ps.inverse_transform_point(&p);
                f64::from((s.project_local_point(&local, false).point - local).norm())
            })
            .fold(0.0, f64::max)
    };
    into(pa, a, pb, b).max(into(pb, b, pa, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ring: a square tube with a square hole, 8 outer and 8 inner vertices.
    fn ring() -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        for z in [0.0, 0.1] {
            for r in [0.2, 0.1] {
                for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    v.push(Point3::new(x * r, y * r, z));
                }
            }
        }
        // index: z-level * 8 + (outer 0 / inner 4) + corner
        let idx = |z: u32, inner: u32, c: u32| z * 8 + inner * 4 + (c % 4);
        let mut t = Vec::new();
        for c in 0..4 {
            // outer wall (outward), inner wall (toward the hole)
            t.push([idx(0, 0, c), idx(0, 0, c + 1), idx(1, 0, c + 1)]);
            t.push([idx(0, 0, c), idx(1, 0, c + 1), idx(1, 0, c)]);
            t.push([idx(0, 1, c), idx(1, 1, c + 1), idx(0, 1, c + 1)]);
            t.push([idx(0, 1, c), idx(1, 1, c), idx(1, 1, c + 1)]);
            // top (up) and bottom (down)
            t.push([idx(1, 0, c), idx(1, 0, c + 1), idx(1, 1, c + 1)]);
            t.push([idx(1, 0, c), idx(1, 1, c + 1), idx(1, 1, c)]);
            t.push([idx(0, 0, c), idx(0, 1, c + 1), idx(0, 0, c + 1)]);
            t.push([idx(0, 0, c), idx(0, 1, c), idx(0, 1, c + 1)]);
        }
        (v, t)
    }

    #[test]
    fn a_ring_is_solid_in_its_wall_and_empty_in_its_hole() {
        let (v, t) = ring();
        let volume = signed_volume(&v, &t);
        assert!((volume - 0.1 * (0.16 - 0.04)).abs() < 1e-9, "{volume}");
        let s = mesh_shape(&v, &t).unwrap();
        assert!(s.as_trimesh().is_some(), "a ring is not convex");
        let id = Isometry::identity();
        assert!(contains(&id, &*s, &Point3::new(0.15, 0.0, 0.05)));
        assert!(!contains(&id, &*s, &Point3::new(0.0, 0.0, 0.05)));
        assert!(!contains(&id, &*s, &Point3::new(0.3, 0.0, 0.05)));
        // A small cube inside the wall touches no triangle but is inside the ring.
        let cube = SharedShape::cuboid(0.01, 0.01, 0.01);
        let at = Isometry::translation(0.15, 0.0, 0.05);
        assert!(!parry3d::query::intersection_test(&at, &*cube, &id, &*s).unwrap());
        assert!(inside_either(&at, &*cube, &id, &*s));
        let hole = Isometry::translation(0.0, 0.0, 0.05);
        assert!(!inside_either(&hole, &*cube, &id, &*s));
        // The same ring twice at one spot.
        assert!(
            inside_either(&id, &*s, &id, &*s) || {
                parry3d::query::intersection_test(&id, &*s, &id, &*s).unwrap()
            }
        );
    }

    #[test]
    fn two_rings_of_one_height_overlapping_through_their_walls_are_deep_in_each_other() {
        // The walls overlap 5 cm along x; the rings' tops and bottoms lie in one plane, so
        // no vertex is deeper than it is on the other's surface. The wall triangles' centres
        // stand a third of the 10 cm height from the top or bottom: a lower bound, never
        // deeper than the overlap.
        let (v, t) = ring();
        let s = mesh_shape(&v, &t).unwrap();
        let id = Isometry::identity();
        let beside = Isometry::translation(0.35, 0.0, 0.0);
        let depth = surface_depth(&id, &*s, &beside, &*s);
        assert!((0.03..=0.05).contains(&depth), "{depth}");
        let apart = Isometry::translation(0.45, 0.0, 0.0);
        assert_eq!(surface_depth(&id, &*s, &apart, &*s), 0.0);
    }

    #[test]
    fn a_ring_with_a_face_missing_still_tells_inside_from_outside() {
        // Exported meshes are often not watertight: the winding number degrades gracefully
        // (a missing face costs its solid angle, less than a half turn from afar).
        let (v, mut t) = ring();
        t.remove(0);
        let s = mesh_shape(&v, &t).unwrap();
        let id = Isometry::identity();
        assert!(contains(&id, &*s, &Point3::new(-0.15, 0.0, 0.05)));
        assert!(contains(&id, &*s, &Point3::new(0.0, -0.15, 0.05)));
        for p in [
            [0.0, 0.0, 0.05],
            [0.3, 0.0, 0.05],
            [0.0, -0.25, 0.05],
            [0.15, 0.0, 0.2],
        ] {
            let p = Point3::new(p[0], p[1], p[2]);
            assert!(!contains(&id, &*s, &p), "{p} is outside");
        }
        let m = s.as_trimesh().unwrap();
        assert!((winding_number(m, &Point3::new(-0.15, 0.0, 0.05)) - 1.0).abs() < 0.2);
        assert!(winding_number(m, &Point3::new(2.0, 2.0, 2.0)).abs() < 0.01);
    }

    #[test]
    fn a_box_mesh_is_convex_and_its_winding_does_not_matter() {
        let (v, mut t) = ring();
        // The outer box alone: 8 vertices, 12 triangles, wound inward.
        let v: Vec<Point3<f64>> = v
            .iter()
            .map(|p| Point3::new(p.x * 3.0, p.y * 3.0, p.z))
            .collect();
        t.clear();
        let faces = [
            [0u32, 1, 2, 3],
            [8, 11, 10, 9],
            [0, 8, 9, 1],
            [1, 9, 10, 2],
            [2, 10, 11, 3],
            [3, 11, 8, 0],
        ];
        for [a, b, c, d] in faces {
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
        let s = mesh_shape(&v, &t).unwrap();
        assert!(s.as_convex_polyhedron().is_some());
        assert!(s.contains_point(&Isometry::identity(), &Point3::new(0.0, 0.0, 0.05)));
    }
}

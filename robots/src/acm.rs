//! Allowed-collision pairs, found as a robot-setup tool finds them: link pairs joined by a
//! joint, pairs in collision in every sampled configuration, and pairs in collision in none.

use crate::config::{AllowedCollisions, AllowedPair, AllowedReason};
use crate::model::{RobotModel, Shape};
use nalgebra::Isometry3;
use parry3d::math::{Isometry, Real};
use parry3d::shape::SharedShape;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A link's geometry as parry shapes (f32) with their poses in the link frame.
pub type LinkShapes = Vec<(parry3d::math::Isometry<f32>, SharedShape)>;

/// Converts a pose to parry's f32 isometry.
pub fn to_parry(p: &Isometry3<f64>) -> parry3d::math::Isometry<f32> {
    p.cast::<f32>()
}

/// parry shapes of one link's collision geometry.
pub fn link_shapes(model: &RobotModel, link: usize) -> LinkShapes {
    model.links[link]
        .collisions
        .iter()
        .filter_map(|c| {
            let s = match &c.shape {
                Shape::Box { half_extents } => SharedShape::cuboid(
                    half_extents.x as f32,
                    half_extents.y as f32,
                    half_extents.z as f32,
                ),
                Shape::Cylinder { radius, length } => {
                    SharedShape::cylinder(*length as f32 / 2.0, *radius as f32)
                }
                Shape::Sphere { radius } => SharedShape::ball(*radius as f32),
                Shape::Capsule { radius, length } => {
                    SharedShape::capsule_z(*length as f32 / 2.0, *radius as f32)
                }
                Shape::Mesh {
                    vertices,
                    triangles,
                    ..
                } => crate::solid::mesh_shape(vertices, triangles)?,
            };
            // parry's cylinders and capsules are along y; URDF's along z.
            let fix = match &c.shape {
                Shape::Cylinder { .. } => {
                    Isometry3::rotation(nalgebra::Vector3::x() * std::f64::consts::FRAC_PI_2)
                }
                _ => Isometry3::identity(),
            };
            Some((to_parry(&(c.origin * fix)), s))
        })
        .collect()
}

/// Whether two placed shapes touch. parry's GJK intersection test can answer yes for
/// shapes a fraction of a millimetre apart (seen with Fetch's wrist capsule against a table
/// box), so a yes is confirmed by the distance query and the answer is the one the distance
/// gives. Callers filter by bounding boxes first, with boxes they may already hold.
pub fn shapes_touch(
    pa: &Isometry<Real>,
    a: &dyn parry3d::shape::Shape,
    pb: &Isometry<Real>,
    b: &dyn parry3d::shape::Shape,
) -> bool {
    shapes_within(pa, a, pb, b, 0.0)
}

/// Whether two placed shapes are at most `margin` apart (touching counts). Without a
/// margin the answer is exact, as in [`shapes_touch`]; with one it is the distance query
/// alone (zero for shapes that overlap), one query whatever the answer.
pub fn shapes_within(
    pa: &Isometry<Real>,
    a: &dyn parry3d::shape::Shape,
    pb: &Isometry<Real>,
    b: &dyn parry3d::shape::Shape,
    margin: Real,
) -> bool {
    let close = || parry3d::query::distance(pa, a, pb, b).map_or(true, |d| d <= margin);
    let surfaces = if margin > 0.0 {
        close()
    } else {
        parry3d::query::intersection_test(pa, a, pb, b).unwrap_or(true) && close()
    };
    surfaces || crate::solid::inside_either(pa, a, pb, b)
}

/// Whether two placed links' geometries intersect.
pub fn links_collide(
    a: &LinkShapes,
    pa: &Isometry3<f64>,
    b: &LinkShapes,
    pb: &Isometry3<f64>,
) -> bool {
    use parry3d::bounding_volume::BoundingVolume;
    let (pa, pb) = (to_parry(pa), to_parry(pb));
    a.iter().any(|(oa, sa)| {
        let qa = pa * oa;
        let box_a = sa.compute_aabb(&qa);
        b.iter().any(|(ob, sb)| {
            let qb = pb * ob;
            box_a.intersects(&sb.compute_aabb(&qb)) && shapes_touch(&qa, &**sa, &qb, &**sb)
        })
    })
}

/// Samples `samples` random configurations (every variable joint uniform in its limits) and
/// classifies link pairs. Deterministic for a given seed.
pub fn generate(model: &RobotModel, samples: usize, seed: u64) -> AllowedCollisions {
    let shapes: Vec<LinkShapes> = (0..model.links.len())
        .map(|l| link_shapes(model, l))
        .collect();
    let with_geometry: Vec<usize> = (0..model.links.len())
        .filter(|&l| !shapes[l].is_empty())
        .collect();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for (i, &a) in with_geometry.iter().enumerate() {
        for &b in &with_geometry[i + 1..] {
            pairs.push((a, b));
        }
    }
    let adjacent = |a: usize, b: usize| {
        model
            .joints
            .iter()
            .any(|j| (j.parent == a && j.child == b) || (j.parent == b && j.child == a))
    };
    let mut hits = vec![0usize; pairs.len()];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut q = model.zero_configuration();
    let mut poses = Vec::new();
    for _ in 0..samples {
        for (i, j) in model.joints.iter().enumerate() {
            if j.is_variable() {
                q[i] = rng.random_range(j.limits.lower..=j.limits.upper);
            }
        }
        model.apply_mimics(&mut q);
        model.forward_kinematics(&q, &mut poses);
        for (k, &(a, b)) in pairs.iter().enumerate() {
            if !adjacent(a, b) && links_collide(&shapes[a], &poses[a], &shapes[b], &poses[b]) {
                hits[k] += 1;
            }
        }
    }
    let mut out = Vec::new();
    for (k, &(a, b)) in pairs.iter().enumerate() {
        let reason = if adjacent(a, b) {
            Some(AllowedReason::Adjacent)
        } else if hits[k] == samples && samples > 0 {
            Some(AllowedReason::Always)
        } else if hits[k] == 0 {
            Some(AllowedReason::Never)
        } else {
            None
        };
        if let Some(reason) = reason {
            let (na, nb) = (&model.links[a].name, &model.links[b].name);
            let (x, y) = if na <= nb { (na, nb) } else { (nb, na) };
            out.push(AllowedPair {
                a: x.clone(),
                b: y.clone(),
                reason,
            });
        }
    }
    out.sort_by(|p, q| (&p.a, &p.b).cmp(&(&q.a, &q.b)));
    AllowedCollisions {
        samples,
        seed,
        pairs: out,
    }
}

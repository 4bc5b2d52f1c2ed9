//! A quick proof that two convex shapes are apart: the separating-axis test of two boxes,
//! as a lower bound on their distance. The exact queries ask whether two shapes are within
//! a small margin; for shapes that one of the 15 axes separates by more, the answer is no
//! without a distance query (GJK). Each shape is taken as a box (a capsule's segment and a
//! ball's centre are boxes of zero width) grown by a radius, or by the box holding it (a
//! cylinder): the bound stays a bound. Anything else goes to the distance query.

use nalgebra::Vector3;
use parry3d::math::{Isometry, Real};
use parry3d::shape::Shape;

/// Slack for the f32 arithmetic (coordinates of a few metres): a separation must exceed
/// the margin by this much to count.
const SLACK: Real = 1e-5;

/// A box that, grown by the radius, holds the shape: half extents and radius, in the
/// shape's frame. None for shapes without one here (meshes, and others).
fn core_box(shape: &dyn Shape) -> Option<(Vector3<Real>, Real)> {
    if let Some(c) = shape.as_cuboid() {
        Some((c.half_extents, 0.0))
    } else if let Some(b) = shape.as_ball() {
        Some((Vector3::zeros(), b.radius))
    } else if let Some(c) = shape.as_capsule() {
        // A segment centred on the frame's origin along one axis (as parry builds them).
        let (a, b) = (c.segment.a.coords, c.segment.b.coords);
        (a == -b && (0..3).filter(|&k| a[k] != 0.0).count() <= 1).then(|| (a.abs(), c.radius))
    } else {
        shape
            .as_cylinder()
            .map(|c| (Vector3::new(c.radius, c.half_height, c.radius), 0.0))
    }
}

/// Whether `a` and `b` are certainly farther apart than `margin`: their core boxes
/// (see [`core_box`]) are separated along some axis by more than the margin and both
/// radii. False when no axis shows it, or for a shape without a core box.
pub fn shapes_apart(
    pa: &Isometry<Real>,
    a: &dyn Shape,
    pb: &Isometry<Real>,
    b: &dyn Shape,
    margin: Real,
) -> bool {
    let (Some((ha, ra)), Some((hb, rb))) = (core_box(a), core_box(b)) else {
        return false;
    };
    // `b`'s axes (columns) and centre in `a`'s frame.
    let to_a = pa.rotation.inverse();
    let r = (to_a * pb.rotation).to_rotation_matrix().into_inner();
    let t = to_a * (pb.translation.vector - pa.translation.vector);
    let gap = margin + ra + rb + SLACK;
    // Along an axis `l` (not necessarily unit), the boxes are `|t . l|` apart at the
    // centres and reach `ha . |l|` and the sum over `b`'s axes of `hb_k |l . b_k|`.
    let apart = |l: Vector3<Real>| {
        let reach_a = ha.dot(&l.abs());
        let reach_b = (0..3)
            .map(|k| hb[k] * l.dot(&r.column(k)).abs())
            .sum::<Real>();
        t.dot(&l).abs() - reach_a - reach_b > gap * l.norm()
    };
    (0..3).any(|i| apart(Vector3::ith(i, 1.0)))
        || (0..3).any(|j| apart(r.column(j).into_owned()))
        || (0..3).any(|i| {
            (0..3).any(|j| {
                let l = Vector3::<Real>::ith(i, 1.0).cross(&r.column(j));
                // Near-parallel edges give no axis; the face axes cover them.
                l.norm_squared() > 1e-6 && apart(l)
            })
        })
}

#[cfg(test)]
mod tests {
    use super::shapes_apart;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};
    use parry3d::math::Isometry;
    use parry3d::shape::SharedShape;
    use rand::{Rng, SeedableRng};

    type Rng8 = rand_chacha::ChaCha8Rng;

    fn random_shape(rng: &mut Rng8) -> SharedShape {
        let kind = rng.random_range(0..5);
        let mut size = || 0.01 + 0.2 * rng.random::<f32>();
        match kind {
            0 => SharedShape::cuboid(size(), size(), size()),
            1 => SharedShape::capsule_z(size(), size()),
            2 => SharedShape::ball(size()),
            3 => SharedShape::cylinder(size(), size()),
            // A shape without a core box: never decided here.
            _ => SharedShape::cone(size(), size()),
        }
    }

    fn random_pose(rng: &mut Rng8) -> Isometry<f32> {
        let c = Vector3::new(rng.random(), rng.random(), rng.random::<f32>()) * 0.6;
        let axis =
            Vector3::new(rng.random(), rng.random(), rng.random::<f32>()) - Vector3::repeat(0.5);
        Isometry::from_parts(
            Translation3::from(c),
            UnitQuaternion::from_scaled_axis(axis * 4.0),
        )
    }

    /// An arm capsule 0.8 mm from a shelf (met in a bookshelf_small problem): parry's
    /// distance query reports 0 there, its contact query 0.78 mm, and the axes show it
    /// apart.
    #[test]
    fn a_capsule_just_above_a_shelf_is_apart() {
        use nalgebra::{Quaternion, Unit};
        let pose = |q: [f32; 4], t: [f32; 3]| {
            Isometry::from_parts(
                Translation3::new(t[0], t[1], t[2]),
                Unit::new_normalize(Quaternion::new(q[3], q[0], q[1], q[2])),
            )
        };
        let pa = pose(
            [0.110_348_15, -0.353_556_42, -0.234_033_78, 0.898_915_65],
            [0.060_815_573, -0.264_457_1, 1.431_911_5],
        );
        let pb = pose(
            [0.0, 0.0, -0.546_934, 0.837_175_7],
            [0.302_452_7, -0.893_320_56, 1.358_971_7],
        );
        let (capsule, shelf) = (
            SharedShape::capsule_z(0.07, 0.055),
            SharedShape::cuboid(0.6, 0.5, 0.02),
        );
        let contact = parry3d::query::contact(&pa, &*capsule, &pb, &*shelf, 1.0)
            .unwrap()
            .unwrap();
        assert!(contact.dist > 5e-4, "{contact:?}");
        assert!(shapes_apart(&pa, &*capsule, &pb, &*shelf, 1e-4));
    }

    /// Sound against parry's distance on random pairs of boxes, capsules, balls and
    /// cylinders, and it decides most pairs of them that are apart.
    #[test]
    fn shapes_apart_only_when_parry_measures_them_apart() {
        let mut rng = Rng8::seed_from_u64(3);
        let margin = 1e-4;
        let (mut apart, mut decided) = (0, 0);
        for _ in 0..40_000 {
            let (a, b) = (random_shape(&mut rng), random_shape(&mut rng));
            let (pa, pb) = (random_pose(&mut rng), random_pose(&mut rng));
            let d = parry3d::query::distance(&pa, &*a, &pb, &*b).unwrap();
            let says = shapes_apart(&pa, &*a, &pb, &*b, margin);
            assert!(!says || d > margin, "apart, but parry measures {d}");
            let cones = a.as_cone().is_some() || b.as_cone().is_some();
            assert!(!(says && cones), "a cone has no core box");
            if d > 0.01 && !cones {
                apart += 1;
                decided += usize::from(says);
            }
        }
        assert!(
            decided * 10 > apart * 8,
            "{decided} of {apart} pairs more than 1 cm apart decided"
        );
    }
}

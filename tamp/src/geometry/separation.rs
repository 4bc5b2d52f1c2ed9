//! A quick proof that two boxes are apart: the separating-axis test, as a lower bound on
//! their distance. The exact queries ask whether two shapes are within a small margin;
//! for two boxes that one of the 15 axes separates by more, the answer is no without a
//! distance query (GJK). Anything else goes to the distance query.

use nalgebra::Vector3;
use parry3d::math::{Isometry, Real};
use parry3d::shape::Shape;

/// Slack for the f32 arithmetic (coordinates of a few metres): a separation must exceed
/// the margin by this much to count.
const SLACK: Real = 1e-5;

/// Whether `a` and `b`, when both are boxes, are farther apart than `margin` along some
/// separating axis (so certainly not within it). False for other shapes, or when no axis
/// shows it.
pub fn boxes_apart(
    pa: &Isometry<Real>,
    a: &dyn Shape,
    pb: &Isometry<Real>,
    b: &dyn Shape,
    margin: Real,
) -> bool {
    let (Some(ca), Some(cb)) = (a.as_cuboid(), b.as_cuboid()) else {
        return false;
    };
    let (ha, hb) = (ca.half_extents, cb.half_extents);
    // `b`'s axes (columns) and centre in `a`'s frame.
    let to_a = pa.rotation.inverse();
    let r = (to_a * pb.rotation).to_rotation_matrix().into_inner();
    let t = to_a * (pb.translation.vector - pa.translation.vector);
    let gap = margin + SLACK;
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
    use super::boxes_apart;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};
    use parry3d::math::Isometry;
    use parry3d::shape::{Ball, Cuboid};
    use rand::{Rng, SeedableRng};

    /// Sound against parry's distance on random box pairs, and it decides most of the
    /// pairs that are apart.
    #[test]
    fn boxes_apart_only_when_parry_measures_them_apart() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let margin = 1e-4;
        let (mut apart, mut decided) = (0, 0);
        for _ in 0..20_000 {
            let mut pose = |rng: &mut rand_chacha::ChaCha8Rng| {
                let c = Vector3::new(rng.random(), rng.random(), rng.random()) * 0.6;
                let axis = Vector3::new(rng.random(), rng.random(), rng.random::<f32>())
                    - Vector3::repeat(0.5);
                Isometry::from_parts(
                    Translation3::from(c),
                    UnitQuaternion::from_scaled_axis(axis * 4.0),
                )
            };
            let size = |rng: &mut rand_chacha::ChaCha8Rng| {
                Cuboid::new(Vector3::new(rng.random(), rng.random(), rng.random::<f32>()) * 0.2)
            };
            let (pa, pb) = (pose(&mut rng), pose(&mut rng));
            let (a, b) = (size(&mut rng), size(&mut rng));
            let d = parry3d::query::distance(&pa, &a, &pb, &b).unwrap();
            let says = boxes_apart(&pa, &a, &pb, &b, margin);
            assert!(!says || d > margin, "apart, but parry measures {d}");
            if d > 0.01 {
                apart += 1;
                decided += usize::from(says);
            }
        }
        assert!(
            decided * 10 > apart * 9,
            "{decided} of {apart} pairs more than 1 cm apart decided"
        );
        // Other shapes are never decided here.
        let (p, ball) = (Isometry::translation(5.0, 0.0, 0.0), Ball::new(0.1));
        let cube = Cuboid::new(Vector3::repeat(0.1));
        assert!(!boxes_apart(&Isometry::identity(), &cube, &p, &ball, 1e-4));
    }
}

//! World geometry: scene shapes as parry shapes, and fast sphere-overlap tests against
//! the analytic primitives (the conservative pass before an exact parry query).

use crate::collision::lanes::{LaneFrame, LanePoint};
use migu_robots::Shape;
use migu_robots::acm::{LinkShapes, shapes_within};
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Isometry, Real};
use parry3d::shape::SharedShape;
use wide::{CmpLe, f32x8};

mod separation;
use separation::shapes_apart;

/// The analytic form of a primitive, in its own frame (cylinders and capsules along z).
#[derive(Debug, Clone, Copy)]
enum Primitive {
    Cuboid(Vector3<f32>),
    Ball(f32),
    Cylinder { radius: f32, half_length: f32 },
    Capsule { radius: f32, half_length: f32 },
    Mesh,
}

/// A shape placed in the world.
#[derive(Clone)]
pub struct WorldShape {
    /// Name of the obstacle or object.
    pub name: String,
    /// The parry shape.
    pub shape: SharedShape,
    /// Pose of the parry shape (parry's cylinders are along y).
    pub shape_pose: Isometry<Real>,
    /// Inverse of the scene pose (z-axis convention) as a matrix and offset: a point moves
    /// into the shape's frame with 9 multiplies, cheaper than a quaternion rotation.
    inverse_rotation: nalgebra::Matrix3<f32>,
    inverse_translation: Vector3<f32>,
    /// World bounding box.
    pub aabb: Aabb,
    primitive: Primitive,
}

/// The rotation taking a z-axis primitive onto parry's y-axis convention.
pub fn z_to_y() -> Isometry3<f64> {
    Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
}

impl WorldShape {
    /// A scene shape at a world pose.
    pub fn new(name: &str, spec: &Shape, pose: &Isometry3<f64>) -> WorldShape {
        let (shape, primitive, fix) = match spec {
            Shape::Box { half_extents: h } => (
                SharedShape::cuboid(h.x as f32, h.y as f32, h.z as f32),
                Primitive::Cuboid(h.cast::<f32>()),
                Isometry3::identity(),
            ),
            Shape::Sphere { radius } => (
                SharedShape::ball(*radius as f32),
                Primitive::Ball(*radius as f32),
                Isometry3::identity(),
            ),
            Shape::Cylinder { radius, length } => (
                SharedShape::cylinder(*length as f32 / 2.0, *radius as f32),
                Primitive::Cylinder {
                    radius: *radius as f32,
                    half_length: *length as f32 / 2.0,
                },
                z_to_y(),
            ),
            Shape::Capsule { radius, length } => (
                SharedShape::capsule_z(*length as f32 / 2.0, *radius as f32),
                Primitive::Capsule {
                    radius: *radius as f32,
                    half_length: *length as f32 / 2.0,
                },
                Isometry3::identity(),
            ),
            Shape::Mesh {
                vertices,
                triangles,
                ..
            } => {
                let shape = migu_robots::solid::mesh_shape(vertices, triangles)
                    .unwrap_or_else(|| SharedShape::ball(0.0));
                (shape, Primitive::Mesh, Isometry3::identity())
            }
        };
        let shape_pose = (pose * fix).cast::<f32>();
        let aabb = shape.compute_aabb(&shape_pose);
        let inverse = pose.cast::<f32>().inverse();
        WorldShape {
            name: name.to_string(),
            shape,
            shape_pose,
            inverse_rotation: inverse.rotation.to_rotation_matrix().into_inner(),
            inverse_translation: inverse.translation.vector,
            aabb,
            primitive,
        }
    }

    /// Whether a ball at `c` of radius `r` overlaps this shape (exact for primitives).
    #[inline]
    pub fn ball_overlaps(&self, c: &Point3<f32>, r: f32) -> bool {
        // Distance from the point to the box, squared.
        let d = (self.aabb.mins - c).sup(&Vector3::zeros())
            + (c - self.aabb.maxs).sup(&Vector3::zeros());
        if d.norm_squared() > r * r {
            return false;
        }
        let p = Point3::from(self.inverse_rotation * c.coords + self.inverse_translation);
        match self.primitive {
            Primitive::Cuboid(h) => {
                (p.coords.abs() - h).sup(&Vector3::zeros()).norm_squared() <= r * r
            }
            Primitive::Ball(ro) => p.coords.norm_squared() <= (r + ro) * (r + ro),
            Primitive::Cylinder {
                radius,
                half_length,
            } => {
                let radial = (p.x * p.x + p.y * p.y).sqrt() - radius;
                let axial = p.z.abs() - half_length;
                let (a, b) = (radial.max(0.0), axial.max(0.0));
                a * a + b * b <= r * r
            }
            Primitive::Capsule {
                radius,
                half_length,
            } => {
                let z = p.z.clamp(-half_length, half_length);
                (p - Point3::new(0.0, 0.0, z)).norm_squared() <= (r + radius) * (r + radius)
            }
            Primitive::Mesh => {
                let ball = parry3d::shape::Ball::new(r);
                parry3d::query::intersection_test(
                    &Isometry::translation(c.x, c.y, c.z),
                    &ball,
                    &self.shape_pose,
                    &*self.shape,
                )
                .unwrap_or(true)
                    || migu_robots::solid::contains(&self.shape_pose, &*self.shape, c)
            }
        }
    }
}

/// A world shape with its data broadcast to every lane, for testing one ball per lane.
#[derive(Debug, Clone)]
pub(crate) struct LaneShape {
    mins: [f32x8; 3],
    maxs: [f32x8; 3],
    /// Rows of the inverse rotation, and the inverse translation.
    rows: [[f32x8; 3]; 3],
    offset: [f32x8; 3],
    primitive: Primitive,
}

impl LaneShape {
    /// The lane form of `w`.
    pub fn new(w: &WorldShape) -> LaneShape {
        let m = &w.inverse_rotation;
        let v = |a: [f32; 3]| a.map(f32x8::splat);
        LaneShape {
            mins: v(w.aabb.mins.into()),
            maxs: v(w.aabb.maxs.into()),
            rows: [0, 1, 2].map(|r| v([m[(r, 0)], m[(r, 1)], m[(r, 2)]])),
            offset: v(w.inverse_translation.into()),
            primitive: w.primitive,
        }
    }

    /// Lanes where a ball of radius `r` at `c` reaches the shape's bounding box.
    #[inline]
    pub fn near(&self, c: &LanePoint, r: f32x8) -> f32x8 {
        let zero = f32x8::ZERO;
        let outside =
            |k: usize| (self.mins[k] - c[k]).fast_max(zero) + (c[k] - self.maxs[k]).fast_max(zero);
        let (dx, dy, dz) = (outside(0), outside(1), outside(2));
        (dx * dx + dy * dy + dz * dz).cmp_le(r * r)
    }

    /// Lanes where a ball of radius `r` at `c` may overlap the shape: exact for primitives,
    /// every lane for meshes.
    #[inline]
    pub fn touches(&self, c: &LanePoint, r: f32x8) -> f32x8 {
        let [x, y, z] = self.local(c);
        match self.primitive {
            Primitive::Cuboid(h) => cuboid_touches(h, x, y, z, r),
            Primitive::Ball(radius) => ball_touches(radius, x, y, z, r),
            Primitive::Cylinder {
                radius,
                half_length,
            } => cylinder_touches(radius, half_length, x, y, z, r),
            Primitive::Capsule {
                radius,
                half_length,
            } => capsule_touches(radius, half_length, x, y, z, r),
            Primitive::Mesh => f32x8::splat(f32::from_bits(u32::MAX)),
        }
    }

    /// `frame` (a body's pose per lane) expressed in the shape's frame: with it each ball
    /// centre reaches the shape's frame in one transform instead of two.
    #[inline]
    pub fn frame_local(&self, frame: &LaneFrame) -> LaneFrame {
        frame.premultiplied(&self.rows, &self.offset)
    }

    /// Lanes of `want` where some ball (centre placed by `local`, a body's pose per lane
    /// from [`LaneShape::frame_local`], radius `radius + pad`) may overlap the shape, as
    /// [`LaneShape::touches`]. Stops once every lane of `want` is hit. With `surely`, lanes
    /// where a ball certainly overlaps (never for meshes), and it stops at the first ball
    /// that proves any: one proof ends a batch.
    #[inline]
    pub fn balls_touch(
        &self,
        local: &LaneFrame,
        balls: &[(Point3<f32>, f32)],
        pad: f32,
        want: f32x8,
        surely: bool,
    ) -> f32x8 {
        match self.primitive {
            Primitive::Cuboid(h) => {
                self.any_ball(local, balls, pad, (want, surely), |x, y, z, r| {
                    cuboid_touches(h, x, y, z, r)
                })
            }
            Primitive::Ball(radius) => {
                self.any_ball(local, balls, pad, (want, surely), |x, y, z, r| {
                    ball_touches(radius, x, y, z, r)
                })
            }
            Primitive::Cylinder {
                radius,
                half_length,
            } => self.any_ball(local, balls, pad, (want, surely), |x, y, z, r| {
                cylinder_touches(radius, half_length, x, y, z, r)
            }),
            Primitive::Capsule {
                radius,
                half_length,
            } => self.any_ball(local, balls, pad, (want, surely), |x, y, z, r| {
                capsule_touches(radius, half_length, x, y, z, r)
            }),
            Primitive::Mesh if surely => f32x8::ZERO,
            Primitive::Mesh => want,
        }
    }

    /// The primitive's test over balls, the primitive chosen once for all of them; each
    /// ball placed only when reached.
    #[inline(always)]
    fn any_ball(
        &self,
        local: &LaneFrame,
        balls: &[(Point3<f32>, f32)],
        pad: f32,
        (want, first): (f32x8, bool),
        test: impl Fn(f32x8, f32x8, f32x8, f32x8) -> f32x8,
    ) -> f32x8 {
        let mut hit = f32x8::ZERO;
        for (c, r) in balls {
            let [x, y, z] = local.point_const(&c.coords.into());
            hit |= test(x, y, z, f32x8::splat(r + pad)) & want;
            if first && hit.any() || hit.move_mask() == want.move_mask() {
                break;
            }
        }
        hit
    }

    /// A world point per lane in the shape's frame.
    #[inline(always)]
    fn local(&self, c: &LanePoint) -> [f32x8; 3] {
        let row = |k: usize| {
            let m = &self.rows[k];
            m[2].mul_add(c[2], m[1].mul_add(c[1], m[0].mul_add(c[0], self.offset[k])))
        };
        [row(0), row(1), row(2)]
    }
}

/// Lanes where a ball of radius `r` at local (x, y, z) overlaps a box of half extents `h`.
#[inline(always)]
fn cuboid_touches(h: Vector3<f32>, x: f32x8, y: f32x8, z: f32x8, r: f32x8) -> f32x8 {
    let e = |v: f32x8, h: f32| (v.abs() - f32x8::splat(h)).fast_max(f32x8::ZERO);
    let (ex, ey, ez) = (e(x, h.x), e(y, h.y), e(z, h.z));
    (ex * ex + ey * ey + ez * ez).cmp_le(r * r)
}

/// The same for a ball of radius `radius` at the origin.
#[inline(always)]
fn ball_touches(radius: f32, x: f32x8, y: f32x8, z: f32x8, r: f32x8) -> f32x8 {
    let rr = r + f32x8::splat(radius);
    (x * x + y * y + z * z).cmp_le(rr * rr)
}

/// The same for a cylinder along z.
#[inline(always)]
fn cylinder_touches(
    radius: f32,
    half_length: f32,
    x: f32x8,
    y: f32x8,
    z: f32x8,
    r: f32x8,
) -> f32x8 {
    let zero = f32x8::ZERO;
    let radial = ((x * x + y * y).sqrt() - f32x8::splat(radius)).fast_max(zero);
    let axial = (z.abs() - f32x8::splat(half_length)).fast_max(zero);
    (radial * radial + axial * axial).cmp_le(r * r)
}

/// The same for a capsule along z.
#[inline(always)]
fn capsule_touches(radius: f32, half_length: f32, x: f32x8, y: f32x8, z: f32x8, r: f32x8) -> f32x8 {
    let h = f32x8::splat(half_length);
    let dz = z - z.fast_max(-h).fast_min(h);
    let rr = r + f32x8::splat(radius);
    (x * x + y * y + dz * dz).cmp_le(rr * rr)
}

/// Distance under which the checker counts two shapes as touching. Its answers are then
/// conservative by far more than the f32 rounding of its kinematics, so an independent
/// evaluation of a configuration it accepts (other kinematics, other rounding) finds no
/// contact there.
pub const CLEARANCE: f32 = 1e-4;

/// Whether any shape of a placed link is within [`CLEARANCE`] of a world shape (exact).
pub fn link_hits(shapes: &LinkShapes, pose: &Isometry<Real>, w: &WorldShape) -> bool {
    shapes.iter().any(|(o, s)| {
        let p = pose * o;
        s.compute_aabb(&p).loosened(CLEARANCE).intersects(&w.aabb)
            && !shapes_apart(&p, &**s, &w.shape_pose, &*w.shape, CLEARANCE)
            && shapes_within(&p, &**s, &w.shape_pose, &*w.shape, CLEARANCE)
    })
}

/// Whether two placed links' shapes are within [`CLEARANCE`] (exact).
pub fn links_hit(a: &LinkShapes, pa: &Isometry<Real>, b: &LinkShapes, pb: &Isometry<Real>) -> bool {
    a.iter().any(|(oa, sa)| {
        let qa = pa * oa;
        b.iter().any(|(ob, sb)| {
            let qb = pb * ob;
            !shapes_apart(&qa, &**sa, &qb, &**sb, CLEARANCE)
                && shapes_within(&qa, &**sa, &qb, &**sb, CLEARANCE)
        })
    })
}

/// Smallest distance between a placed link's shapes and a world shape.
pub fn link_distance(shapes: &LinkShapes, pose: &Isometry<Real>, w: &WorldShape) -> f32 {
    shapes
        .iter()
        .map(|(o, s)| {
            parry3d::query::distance(&(pose * o), &**s, &w.shape_pose, &*w.shape).unwrap_or(0.0)
        })
        .fold(f32::INFINITY, f32::min)
}

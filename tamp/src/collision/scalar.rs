//! The sphere pass and exact queries for one configuration: each moving body against the
//! world shapes, then the checked pairs of bodies. A body's bounding sphere first, then its
//! spheres; a hit of an inscribed sphere proves a contact, and only what remains goes to
//! parry's exact queries.

use super::{Body, Checker, Contact, Hit, MAX_SPHERES, lanes};
use crate::geometry::{link_hits, links_hit};
use nalgebra::Point3;
use parry3d::math::{Isometry, Real};

impl Checker {
    /// The world pose of the frame body `bi`'s spheres are given in.
    #[inline]
    fn sphere_pose(&self, bi: usize) -> Isometry<Real> {
        self.kinematics.poses[self.bodies[bi].sphere_link]
    }

    /// World centres of body `bi`'s spheres at the current configuration.
    pub(super) fn spheres_of(&mut self, bi: usize) {
        if self.sphere_stamp[bi] != self.stamp {
            let pose = self.sphere_pose(bi);
            let out = &mut self.world_spheres[bi];
            out.clear();
            out.extend(self.bodies[bi].spheres.iter().map(|(c, _)| pose * c));
            self.sphere_stamp[bi] = self.stamp;
        }
    }

    fn body_hits_world(&mut self, bi: usize, wi: usize) -> bool {
        self.place_body(bi);
        self.stats.sphere_tests += 1;
        if !self.world[wi].ball_overlaps(&self.bound_centres[bi], self.bodies[bi].bound.1) {
            return false;
        }
        if self.bodies[bi].spheres.len() <= MAX_SPHERES {
            self.spheres_of(bi);
            let (b, w) = (&self.bodies[bi], &self.world[wi]);
            let hit = self.world_spheres[bi]
                .iter()
                .zip(&b.spheres)
                .any(|(c, (_, r))| w.ball_overlaps(c, *r));
            self.stats.sphere_tests += b.spheres.len() as u64;
            if !hit {
                return false;
            }
        }
        let (b, w) = (&self.bodies[bi], &self.world[wi]);
        let pose = self.sphere_pose(bi);
        if b.inner
            .iter()
            .any(|(c, r)| w.ball_overlaps(&(pose * c), *r))
        {
            self.stats.inner_contacts += 1;
            return true;
        }
        self.stats.exact_tests += 1;
        link_hits(
            &self.bodies[bi].shapes,
            &self.body_poses[bi],
            &self.world[wi],
        )
    }

    fn bodies_hit(&mut self, a: usize, b: usize) -> bool {
        self.place_body(a);
        self.place_body(b);
        let (ra, rb) = (self.bodies[a].bound.1, self.bodies[b].bound.1);
        self.stats.sphere_tests += 1;
        if (self.bound_centres[a] - self.bound_centres[b]).norm_squared() > (ra + rb) * (ra + rb) {
            return false;
        }
        let (small_a, small_b) = (
            self.bodies[a].spheres.len() <= MAX_SPHERES,
            self.bodies[b].spheres.len() <= MAX_SPHERES,
        );
        if small_a != small_b {
            // One big body with analytic primitives: the small one's spheres in its frame.
            let (s, big) = if small_a { (a, b) } else { (b, a) };
            if !self.bodies[big].prims.is_empty() {
                self.spheres_of(s);
                let inv = self.sphere_pose(big).inverse();
                let (bs, bb) = (&self.bodies[s], &self.bodies[big]);
                self.stats.sphere_tests += (bs.spheres.len() * bb.prims.len()) as u64;
                let hit = self.world_spheres[s]
                    .iter()
                    .zip(&bs.spheres)
                    .any(|(c, (_, r))| {
                        let local = inv * c;
                        bb.prims.iter().any(|p| p.ball_overlaps(&local, *r))
                    });
                if !hit {
                    return false;
                }
            }
        }
        if small_a && small_b {
            self.spheres_of(a);
            self.spheres_of(b);
            let (ba, bb) = (&self.bodies[a], &self.bodies[b]);
            let (wa, wb) = (&self.world_spheres[a], &self.world_spheres[b]);
            self.stats.sphere_tests += (wa.len() * wb.len()) as u64;
            let hit = wa.iter().zip(&ba.spheres).any(|(c1, (_, r1))| {
                wb.iter()
                    .zip(&bb.spheres)
                    .any(|(c2, (_, r2))| (c1 - c2).norm_squared() <= (r1 + r2) * (r1 + r2))
            });
            if !hit {
                return false;
            }
        }
        if self.inner_bodies_hit(a, b) {
            self.stats.inner_contacts += 1;
            return true;
        }
        self.stats.exact_tests += 1;
        let (ba, bb) = (&self.bodies[a], &self.bodies[b]);
        links_hit(
            &ba.shapes,
            &self.body_poses[a],
            &bb.shapes,
            &self.body_poses[b],
        )
    }

    /// Whether inscribed spheres of two bodies (or of one, against the other's primitives)
    /// touch, which proves the bodies do.
    fn inner_bodies_hit(&self, a: usize, b: usize) -> bool {
        let (ba, bb) = (&self.bodies[a], &self.bodies[b]);
        let (pa, pb) = (&self.sphere_pose(a), &self.sphere_pose(b));
        let world = |body: &Body, pose: &Isometry<Real>| -> Vec<(Point3<f32>, f32)> {
            body.inner.iter().map(|(c, r)| (pose * c, *r)).collect()
        };
        let against_prims = |s: &Body, ps: &Isometry<Real>, big: &Body, pbig: &Isometry<Real>| {
            let to_big = pbig.inverse() * ps;
            s.inner
                .iter()
                .any(|(c, r)| big.prims.iter().any(|p| p.ball_overlaps(&(to_big * c), *r)))
        };
        match (ba.prims.is_empty(), bb.prims.is_empty()) {
            (true, true) => {
                let (wa, wb) = (world(ba, pa), world(bb, pb));
                wa.iter().any(|(c1, r1)| {
                    wb.iter()
                        .any(|(c2, r2)| (c1 - c2).norm_squared() <= (r1 + r2) * (r1 + r2))
                })
            }
            (true, false) => against_prims(ba, pa, bb, pb),
            (false, true) => against_prims(bb, pb, ba, pa),
            (false, false) => false,
        }
    }

    /// The first contact among bodies that move (or, with `statics`, among those that do not).
    pub(super) fn find_contact(&mut self, statics: bool) -> Option<Contact> {
        let hit = if statics {
            let bodies: Vec<usize> = (0..self.bodies.len())
                .filter(|&k| !self.bodies[k].moving)
                .collect();
            let pairs: Vec<(usize, usize)> = self
                .self_pairs
                .iter()
                .copied()
                .filter(|&(a, b)| !self.bodies[a].moving && !self.bodies[b].moving)
                .collect();
            self.first_hit(&bodies, &pairs)
        } else {
            self.moving_hit()
        };
        hit.map(|h| self.describe(h))
    }

    /// Whether any of `suspects` whose lanes include `lane` collides at the current
    /// configuration: a batch that ran to the end proved the rest free.
    pub(super) fn suspects_hit(&mut self, suspects: &[(u32, Hit)], lane: usize) -> bool {
        suspects
            .iter()
            .filter(|(lanes, _)| lanes & (1 << lane) != 0)
            .any(|&(_, hit)| match hit {
                Hit::World(bi, wi) => self.body_hits_world(bi, wi),
                Hit::Pair(a, b) => self.bodies_hit(a, b),
            })
    }

    /// The first contact of the moving bodies.
    pub(super) fn moving_hit(&mut self) -> Option<Hit> {
        let (bodies, pairs) = (
            std::mem::take(&mut self.moving_bodies),
            std::mem::take(&mut self.moving_pairs),
        );
        let hit = self.first_hit(&bodies, &pairs);
        (self.moving_bodies, self.moving_pairs) = (bodies, pairs);
        hit
    }

    fn first_hit(&mut self, bodies: &[usize], pairs: &[(usize, usize)]) -> Option<Hit> {
        for &bi in bodies {
            self.place_body(bi);
            // The world shapes whose boxes meet the bound's box, eight per test; the margin
            // keeps every shape the bound's own test (in f32) could keep.
            let (c, r) = (self.bound_centres[bi], self.bodies[bi].bound.1);
            let r = r * (1.0 + 1e-6) + 1e-6;
            let (lo, hi) = ([c.x - r, c.y - r, c.z - r], [c.x + r, c.y + r, c.z + r]);
            for block in 0..self.lanes.world_blocks() {
                let mut shapes = self.lanes.shapes_meeting(bi, block, lo, hi);
                while shapes != 0 {
                    let wi = block * lanes::LANES + shapes.trailing_zeros() as usize;
                    shapes &= shapes - 1;
                    if self.body_hits_world(bi, wi) {
                        return Some(Hit::World(bi, wi));
                    }
                }
            }
        }
        pairs
            .iter()
            .find(|&&(a, b)| self.bodies_hit(a, b))
            .map(|&(a, b)| Hit::Pair(a, b))
    }

    pub(super) fn describe(&self, hit: Hit) -> Contact {
        let (body, other) = match hit {
            Hit::World(b, w) => (&self.bodies[b].name, &self.world[w].name),
            Hit::Pair(a, b) => (&self.bodies[a].name, &self.bodies[b].name),
        };
        Contact {
            body: body.clone(),
            other: other.clone(),
        }
    }
}

//! The conservative sphere pass for eight configurations at once. It proves lanes free, or
//! in contact where an inscribed sphere touches; the lanes it cannot decide go through the
//! scalar check, which decides them with the exact queries, against only the suspects the
//! pass recorded for them when it ran to the end. So the batch changes how fast an answer
//! comes, never the answer.

use super::lanes::{LANES, LaneFrame, LanePoint, distance_squared, lane_max, lane_min};
use super::{Checker, Hit, MAX_SPHERES};
use crate::geometry::LaneShape;
use wide::{CmpGe, CmpLe, f32x8};

/// Added to every radius in the lane pass, so that its f32 arithmetic cannot prove free
/// what is not: configurations a few units in the last place off the f64 grid points, sines
/// and cosines within 4e-7 (`lanes::sin_cos_within_pi`), and an evaluation order unlike the
/// scalar pass's move Fetch's bodies by a few micrometres at most; this is ten times that.
const PAD: f32 = 5e-5;

/// Per-lane state of the bodies, reused between batches.
#[derive(Default)]
pub(super) struct LaneState {
    bounds: Vec<LanePoint>,
    spheres: Vec<Vec<LanePoint>>,
    /// Batch whose sphere centres `spheres[k]` holds (`u64::MAX`: constant, a static body).
    sphere_batch: Vec<u64>,
    batch: u64,
    world: Vec<LaneShape>,
    /// The world shapes' bounding boxes, eight shapes to a block (minima x, y, z, then
    /// maxima), for culling them eight at a time. Unused lanes hold empty boxes.
    world_boxes: Vec<[f32x8; 6]>,
    /// Per body and block (`body * blocks + block`), the block's shapes the body is tested
    /// against: every scene shape; a static body's shape only by the moving bodies that
    /// form a checked pair with it.
    checked: Vec<u32>,
    /// Per moving pair, the squared distance within which their bounds may touch.
    pair_reach: Vec<f32>,
    /// Per body, its primitives (bodies with many spheres).
    prims: Vec<Vec<LaneShape>>,
    /// Index in `moving_bodies` of the body whose contact ended the last batch.
    last_contact: usize,
    /// The last batch's suspects: each body and shape, or pair of bodies, whose spheres
    /// touch in some lanes (bits). When the batch ran to the end, a lane's suspects are
    /// all it can collide with: the pass proved every other pair free in that lane.
    pub(super) suspects: Vec<(u32, Hit)>,
}

/// What a batch has found so far: lanes with suspects, lanes proved in contact, and the
/// sphere tests done.
struct BatchPass {
    suspect: f32x8,
    proved: f32x8,
    tests: u64,
}

impl BatchPass {
    /// The batch's answer: the lanes with suspects and those proved in contact.
    fn finish(self, c: &mut Checker) -> (u32, u32) {
        c.stats.sphere_tests += self.tests * LANES as u64;
        (
            self.suspect.move_mask() as u32,
            self.proved.move_mask() as u32,
        )
    }
}

impl LaneState {
    /// Blocks of eight world shapes in the packed boxes.
    pub(super) fn world_blocks(&self) -> usize {
        self.world_boxes.len()
    }

    /// The shapes of world block `block` (bits) that body `k` is tested against and whose
    /// boxes meet the box from `lo` to `hi`.
    #[inline]
    pub(super) fn shapes_meeting(&self, k: usize, block: usize, lo: [f32; 3], hi: [f32; 3]) -> u32 {
        boxes_meeting(&self.world_boxes[block], lo, hi)
            & self.checked[k * self.world_boxes.len() + block]
    }
}

impl Checker {
    /// Lane state for the bodies as placed now (static bodies stay as they are).
    pub(super) fn init_lanes(&mut self) {
        let n = self.bodies.len();
        let blocks = self.world.len().div_ceil(LANES);
        let mut checked = vec![0u32; n * blocks];
        for (k, body) in self.bodies.iter().enumerate() {
            for (wi, owner) in self.world_owner.iter().enumerate() {
                let tested = owner
                    .is_none_or(|o| body.moving && self.self_pairs.contains(&(k.min(o), k.max(o))));
                if tested {
                    checked[k * blocks + wi / LANES] |= 1 << (wi % LANES);
                }
            }
        }
        let mut s = LaneState {
            bounds: Vec::with_capacity(n),
            spheres: vec![Vec::new(); n],
            sphere_batch: vec![0; n],
            batch: 1,
            world: self.world.iter().map(LaneShape::new).collect(),
            world_boxes: self
                .world
                .chunks(LANES)
                .map(|block| {
                    std::array::from_fn(|c| {
                        let (axis, max) = (c % 3, c >= 3);
                        f32x8::new(std::array::from_fn(|l| match (block.get(l), max) {
                            (Some(w), false) => w.aabb.mins[axis],
                            (Some(w), true) => w.aabb.maxs[axis],
                            (None, false) => f32::INFINITY,
                            (None, true) => f32::NEG_INFINITY,
                        }))
                    })
                })
                .collect(),
            checked,
            pair_reach: self
                .moving_pairs
                .iter()
                .map(|&(a, b)| {
                    let reach = self.bodies[a].bound.1 + self.bodies[b].bound.1 + 2.0 * PAD;
                    reach * reach
                })
                .collect(),
            prims: self
                .bodies
                .iter()
                .map(|b| b.prims.iter().map(LaneShape::new).collect())
                .collect(),
            last_contact: 0,
            suspects: Vec::new(),
        };
        for (k, b) in self.bodies.iter().enumerate() {
            // A static body's anchor is its own link, whose lane pose never changes.
            let frame = &self.kinematics.lane_poses[b.sphere_link];
            s.bounds.push(frame.point_const(&b.bound.0.coords.into()));
            if !b.moving {
                s.spheres[k] = b
                    .spheres
                    .iter()
                    .map(|(c, _)| frame.point_const(&c.coords.into()))
                    .collect();
                s.sphere_batch[k] = u64::MAX;
            }
        }
        self.lanes = s;
    }

    /// The frame of body `k`'s spheres in every lane: its anchor's lane pose.
    #[inline]
    fn body_frame(&self, k: usize) -> &LaneFrame {
        &self.kinematics.lane_poses[self.bodies[k].sphere_link]
    }

    /// Body `k`'s sphere centres in every lane, placed once per batch, on first use.
    fn lane_spheres_of(&mut self, k: usize) {
        let s = &mut self.lanes;
        if s.sphere_batch[k] == s.batch || s.sphere_batch[k] == u64::MAX {
            return;
        }
        s.sphere_batch[k] = s.batch;
        // Borrowed field by field, so the frame is not copied.
        let b = &self.bodies[k];
        let frame = &self.kinematics.lane_poses[b.sphere_link];
        let out = &mut s.spheres[k];
        out.clear();
        out.extend(
            b.spheres
                .iter()
                .map(|(c, _)| frame.point_const(&c.coords.into())),
        );
    }

    /// For one configuration per lane, given transposed (`vars[k]`: variable `k` in every
    /// lane), within limits, the static bodies known free: the lanes (bits) the sphere pass
    /// cannot prove free, and among them those whose contact inscribed spheres prove. A
    /// batch with no proof is tested to the end, every lane against every body and pair,
    /// so that the suspects it leaves in the lane state are complete.
    pub(super) fn lanes_to_check(&mut self, vars: &[f32x8]) -> (u32, u32) {
        self.kinematics.place_lanes(vars);
        self.lanes.batch += 1;
        self.lanes.suspects.clear();
        let mut pass = BatchPass {
            suspect: f32x8::ZERO,
            proved: f32x8::ZERO,
            tests: 0,
        };
        // The body whose contact ended the last batch first (consecutive batches of a
        // planner tend to hit the same obstacle with the same link), then distal first.
        let first = self.lanes.last_contact;
        let order =
            std::iter::once(first).chain((0..self.moving_bodies.len()).filter(|&i| i != first));
        for i in order {
            let k = self.moving_bodies[i];
            // Placed here, not for every body up front: most batches end at the first
            // body tested. The pair pass below runs only after every body was tested.
            self.lanes.bounds[k] = self
                .body_frame(k)
                .point_const(&self.bodies[k].bound.0.coords.into());
            // The box around the body's bound in every lane: shapes it misses are skipped
            // for all lanes, eight shapes per test.
            let (lo, hi) = lane_box(&self.lanes.bounds[k], self.bodies[k].bound.1 + PAD);
            for block in 0..self.lanes.world_blocks() {
                let mut shapes = self.lanes.shapes_meeting(k, block, lo, hi);
                while shapes != 0 {
                    let wi = block * LANES + shapes.trailing_zeros() as usize;
                    shapes &= shapes - 1;
                    if self.body_against_shape(i, wi, &mut pass) {
                        return pass.finish(self);
                    }
                }
            }
        }
        for i in 0..self.moving_pairs.len() {
            let (a, b) = self.moving_pairs[i];
            pass.tests += 1;
            let near = distance_squared(&self.lanes.bounds[a], &self.lanes.bounds[b])
                .cmp_le(f32x8::splat(self.lanes.pair_reach[i]));
            if !near.any() {
                continue;
            }
            let hit = self.pair_hits_lanes(a, b, &mut pass.tests) & near;
            pass.suspect |= hit;
            let bits = hit.move_mask() as u32;
            if bits != 0 {
                self.lanes.suspects.push((bits, Hit::Pair(a, b)));
            }
        }
        pass.finish(self)
    }

    /// Tests moving body `i` (an index in `moving_bodies`) against world shape `wi` in
    /// every lane, recording its suspect lanes in `pass`. True when it proves a contact,
    /// which ends the batch. The body that ended the last batch tries its inscribed spheres
    /// first: it most likely ends this one too, and then its outer spheres are moot.
    #[inline(always)]
    fn body_against_shape(&mut self, i: usize, wi: usize, pass: &mut BatchPass) -> bool {
        let k = self.moving_bodies[i];
        let radius = f32x8::splat(self.bodies[k].bound.1 + PAD);
        let (w, b, bound) = (
            &self.lanes.world[wi],
            &self.bodies[k],
            &self.lanes.bounds[k],
        );
        pass.tests += 1;
        let mut near = w.near(bound, radius);
        if !near.any() {
            return false;
        }
        near &= w.touches(bound, radius);
        if !near.any() {
            return false;
        }
        let hit = if b.spheres.len() > MAX_SPHERES {
            near
        } else {
            let local = w.frame_local(self.body_frame(k));
            let first = i == self.lanes.last_contact;
            if first {
                pass.proved |= w.balls_touch(&local, &b.inner, -PAD, near, true);
            }
            let hit = if pass.proved.any() {
                near
            } else {
                w.balls_touch(&local, &b.spheres, PAD, near, false)
            };
            pass.tests += b.spheres.len() as u64;
            if !first && hit.any() {
                pass.proved |= w.balls_touch(&local, &b.inner, -PAD, hit, true);
            }
            hit
        };
        pass.suspect |= hit;
        if pass.proved.any() {
            self.lanes.last_contact = i;
            return true;
        }
        let bits = hit.move_mask() as u32;
        if bits != 0 {
            self.lanes.suspects.push((bits, Hit::World(k, wi)));
        }
        false
    }

    /// Lanes where a ball (world centre `c` per lane, radius `r` plus the padding) may
    /// touch a primitive of body `big`.
    #[inline(always)]
    fn ball_reaches_prims(&self, big: usize, c: &LanePoint, r: f32) -> f32x8 {
        let local = self.body_frame(big).inverse_point(c);
        let r = f32x8::splat(r + PAD);
        self.lanes.prims[big].iter().fold(f32x8::ZERO, |m, p| {
            m | (p.near(&local, r) & p.touches(&local, r))
        })
    }

    /// Lanes where two bodies' spheres may touch (all lanes where neither test applies).
    fn pair_hits_lanes(&mut self, a: usize, b: usize, tests: &mut u64) -> f32x8 {
        let small = |k: usize| self.bodies[k].spheres.len() <= MAX_SPHERES;
        let mut hit = f32x8::ZERO;
        match (small(a), small(b)) {
            (true, true) => {
                self.lane_spheres_of(a);
                self.lane_spheres_of(b);
                let (sa, sb) = (&self.lanes.spheres[a], &self.lanes.spheres[b]);
                for (ca, (_, ra)) in sa.iter().zip(&self.bodies[a].spheres) {
                    for (cb, (_, rb)) in sb.iter().zip(&self.bodies[b].spheres) {
                        let reach = ra + rb + 2.0 * PAD;
                        hit |= distance_squared(ca, cb).cmp_le(f32x8::splat(reach * reach));
                    }
                }
                *tests += (sa.len() * sb.len()) as u64;
                hit
            }
            (small_a, small_b) if small_a != small_b => {
                let (s, big) = if small_a { (a, b) } else { (b, a) };
                if self.lanes.prims[big].is_empty() {
                    return f32x8::splat(f32::from_bits(u32::MAX));
                }
                // The small body's bound against the primitives first: it usually misses
                // them all, and then so does every sphere inside it.
                *tests += self.bodies[big].prims.len() as u64;
                let (bound, radius) = (&self.lanes.bounds[s], self.bodies[s].bound.1);
                if !self.ball_reaches_prims(big, bound, radius).any() {
                    return f32x8::ZERO;
                }
                self.lane_spheres_of(s);
                for (c, (_, r)) in self.lanes.spheres[s].iter().zip(&self.bodies[s].spheres) {
                    hit |= self.ball_reaches_prims(big, c, *r);
                }
                *tests += (self.bodies[s].spheres.len() * self.bodies[big].prims.len()) as u64;
                hit
            }
            _ => f32x8::splat(f32::from_bits(u32::MAX)),
        }
    }
}

/// The shapes of a block of packed boxes (bits) that meet the box from `lo` to `hi`.
#[inline]
fn boxes_meeting(block: &[f32x8; 6], lo: [f32; 3], hi: [f32; 3]) -> u32 {
    let (lo, hi) = (lo.map(f32x8::splat), hi.map(f32x8::splat));
    let meets = (0..3).fold(f32x8::splat(f32::from_bits(u32::MAX)), |m, a| {
        m & hi[a].cmp_ge(block[a]) & lo[a].cmp_le(block[a + 3])
    });
    meets.move_mask() as u32
}

/// The box holding a ball of radius `r` around the point of every lane.
#[inline]
fn lane_box(c: &LanePoint, r: f32) -> ([f32; 3], [f32; 3]) {
    let lo = |a: usize| lane_min(c[a]) - r;
    let hi = |a: usize| lane_max(c[a]) + r;
    ([lo(0), lo(1), lo(2)], [hi(0), hi(1), hi(2)])
}

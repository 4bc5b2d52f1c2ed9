//! The mobile base: base poses for a grasp and base motions.
//!
//! **Base poses** (after Vahrenkamp et al. 2013, as the paper's mobile pipeline uses them):
//! candidates from the inverse-reachability map for the grasp's tool pose (keyed by its
//! height, roll and pitch; the torso was sampled when the map was built, so every bin holds
//! poses some torso height reaches), or from the naive annulus (uniform in 0.25–1.0 m around
//! the object, uniform heading: PDDLStream's PR2 fallback). Every candidate is then solved in
//! one batch: the robot there in its carry configuration must clear the static world, torso
//! and arm IK with the base fixed must reach the pre-grasp and the grasp, and the approach
//! must clear the world with and without the object. Survivors are ranked by the
//! manipulability (Yoshikawa's `sqrt(det(J Jᵀ))`) of the grasp configuration: the arm is
//! then far from its singular, outstretched limits, which leaves the most room for the
//! approach and for the arm motion planned next.
//!
//! **Base motions**: RRT-Connect over (x, y, yaw) with the arm in its carry configuration,
//! then every segment rewritten as turn in place, drive straight, turn in place: the path a
//! differential drive such as Fetch's executes exactly. The rewritten path is checked again;
//! the holonomic path never leaves the stream.

use super::grasps::WayIn;
use super::world::World;
use migu_robots::Robot;
use migu_robots::irm::InverseReachability;
use nalgebra::{Isometry3, Matrix6xX};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

/// How base-pose candidates are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseSampler {
    /// From the robot's inverse-reachability map, most-sampled bins first.
    #[default]
    Irm,
    /// Uniform in an annulus of 0.25–1.0 m around the object, uniform heading.
    Annulus,
}

impl std::str::FromStr for BaseSampler {
    type Err = crate::errors::UnknownChoice;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "irm" => Ok(BaseSampler::Irm),
            "annulus" => Ok(BaseSampler::Annulus),
            other => Err(crate::errors::UnknownChoice {
                kind: "base sampler",
                given: other.to_string(),
                expected: "`irm` or `annulus`",
            }),
        }
    }
}

/// Candidates drawn per grasp.
pub const CANDIDATES: usize = 48;

/// A base pose that admits a collision-free grasp, with its arm configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct BasePoseCandidate {
    /// `[x, y, yaw]`.
    pub base: [f64; 3],
    /// Pre-grasp configuration of the arm group.
    pub pre: Vec<f64>,
    /// The straight approach from the pre-grasp to the grasp configuration (both included).
    pub approach: Vec<Vec<f64>>,
    /// Manipulability at the grasp configuration (the rank).
    pub manipulability: f64,
    /// Where it stood among the drawn candidates (0: drawn first).
    pub drawn: usize,
}

/// What ranking the candidates of one grasp did.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct RankingStats {
    /// Candidates drawn.
    pub drawn: usize,
    /// Candidates whose base (arm in carry) cleared the static world.
    pub base_free: usize,
    /// IK calls (pre-grasp and grasp solves).
    pub ik_calls: usize,
    /// Candidates IK reached.
    pub reached: usize,
    /// Candidates that also passed the collision filter.
    pub usable: usize,
}

/// The candidate base poses for a tool pose, in the order drawn.
fn draw(
    world: &World,
    irm: Option<&InverseReachability>,
    sampler: BaseSampler,
    tool: &Isometry3<f64>,
    object: &Isometry3<f64>,
    seed: u64,
) -> Vec<[f64; 3]> {
    match (sampler, irm) {
        (BaseSampler::Irm, Some(map)) => {
            // The map is in the base frame, whose height is the root's.
            let mut local = *tool;
            local.translation.z -= world.base_iso(None).translation.z;
            map.base_poses(&local, CANDIDATES)
                .into_iter()
                .map(|b| [b.x, b.y, b.yaw])
                .collect()
        }
        _ => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..CANDIDATES)
                .map(|_| {
                    let a = rng.random_range(-PI..PI);
                    // Uniform in area: the radius from the square root.
                    let r = (rng.random_range(0.25f64 * 0.25..=1.0)).sqrt();
                    [
                        object.translation.x + r * a.cos(),
                        object.translation.y + r * a.sin(),
                        rng.random_range(-PI..PI),
                    ]
                })
                .collect()
        }
    }
}

/// Yoshikawa's manipulability of the arm group at `q`.
fn manipulability(world: &World, q: &[f64]) -> f64 {
    let mut jac = Matrix6xX::zeros(world.chain.dof);
    world.chain.jacobian(q, &mut jac);
    (&jac * jac.transpose()).determinant().max(0.0).sqrt()
}

/// Solves every candidate base pose for grasping `o` (at `object`, tool pose `tool`, grasp
/// `grasp`) and returns the usable ones, best first, with what the batch did.
fn rank_base_poses_in(
    world: &World,
    candidates: &[[f64; 3]],
    o: &str,
    tool: &Isometry3<f64>,
    grasp: &crate::scene::Pose,
    seed: u64,
) -> (Vec<BasePoseCandidate>, RankingStats) {
    let mut stats = RankingStats {
        drawn: candidates.len(),
        ..Default::default()
    };
    let mut out = Vec::new();
    for (k, &base) in candidates.iter().enumerate() {
        {
            let mut bare = world.bare.lock().expect("checker lock");
            if !bare.is_valid(&World::whole(base, &world.carry)) {
                continue;
            }
        }
        stats.base_free += 1;
        // Two IK solves (pre-grasp, then grasp near it) when the first succeeds; the short
        // way in when the default one has none (a ceiling close over the object).
        let s = seed.wrapping_add((k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let mut reached = false;
        let found = [WayIn::Back, WayIn::Short].into_iter().find_map(|way| {
            stats.ik_calls += 1;
            let pre_tool = way.pre_grasp(tool);
            let q_pre = world.ik(Some(base), &pre_tool, s, None, 6)?;
            stats.ik_calls += 1;
            reached = true;
            world.approach_from(Some(base), o, (&pre_tool, q_pre), tool, grasp, s)
        });
        stats.reached += usize::from(reached);
        let Some(approach) = found else {
            continue;
        };
        stats.usable += 1;
        out.push(BasePoseCandidate {
            base,
            manipulability: manipulability(world, approach.last().expect("ends at the grasp")),
            pre: approach[0].clone(),
            approach,
            drawn: k,
        });
    }
    out.sort_by(|a, b| {
        b.manipulability
            .total_cmp(&a.manipulability)
            .then(a.drawn.cmp(&b.drawn))
    });
    (out, stats)
}

/// Base poses for grasping `o` (at `object`, the object at `grasp` in the tool frame):
/// drawn by `sampler`, solved, filtered and ranked, with what the batch did.
#[allow(clippy::too_many_arguments)]
pub(crate) fn base_poses_for_grasp(
    world: &World,
    irm: Option<&InverseReachability>,
    sampler: BaseSampler,
    o: &str,
    object: &Isometry3<f64>,
    grasp: &crate::scene::Pose,
    seed: u64,
) -> (Vec<BasePoseCandidate>, RankingStats) {
    let tool = object * grasp.isometry().inverse();
    let candidates = draw(world, irm, sampler, &tool, object, seed);
    rank_base_poses_in(world, &candidates, o, &tool, grasp, seed)
}

/// The base-pose step of a scene on its own, set up once (the robot in the room, the
/// robot's map): for benchmarks and users who want base poses without a plan.
pub struct BasePoses {
    world: World,
    irm: Option<InverseReachability>,
}

impl BasePoses {
    /// The step for `scene` (planned as a mobile scene whatever domain it names).
    pub fn new(robot: &Robot, scene: &crate::Scene) -> crate::Result<BasePoses> {
        Ok(BasePoses {
            world: World::new(robot, scene, crate::mobile::DOMAIN)?,
            irm: migu_robots::shipped_irm(&scene.robot.name).ok(),
        })
    }

    /// Base poses for grasping object `o` at `object` with `grasp` (the object in the tool
    /// frame), best first, and what ranking them did.
    pub fn rank(
        &self,
        sampler: BaseSampler,
        o: &str,
        object: &Isometry3<f64>,
        grasp: &Isometry3<f64>,
        seed: u64,
    ) -> (Vec<BasePoseCandidate>, RankingStats) {
        base_poses_for_grasp(
            &self.world,
            self.irm.as_ref(),
            sampler,
            &o.to_lowercase(),
            object,
            &crate::scene::Pose::from_isometry(grasp),
            seed,
        )
    }
}

/// The angle `a` moved by a multiple of a turn to within half a turn of `near`.
fn unwrap_near(a: f64, near: f64) -> f64 {
    near + (a - near + PI).rem_euclid(TAU) - PI
}

/// A base path rewritten as turn, drive, turn per segment (driving backwards when that
/// turns less). Headings stay continuous, so the last heading may differ from the goal's by
/// whole turns.
pub(crate) fn turn_drive_turn(path: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut out = vec![path[0].clone()];
    let mut yaw = path[0][2];
    for w in path.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        if dx.hypot(dy) > 1e-6 {
            let forward = unwrap_near(dy.atan2(dx), yaw);
            let backward = unwrap_near(forward + PI, yaw);
            let heading = if (forward - yaw).abs() <= (backward - yaw).abs() {
                forward
            } else {
                backward
            };
            if (heading - yaw).abs() > 1e-9 {
                out.push(vec![a[0], a[1], heading]);
            }
            out.push(vec![b[0], b[1], heading]);
            yaw = heading;
        }
        // The segment ends exactly at the waypoint (a drive shorter than a micrometre is
        // not made, but its end is still where the path goes).
        let end = vec![b[0], b[1], unwrap_near(b[2], yaw)];
        if out.last() != Some(&end) {
            out.push(end);
        }
        yaw = out.last().expect("the path has its start")[2];
    }
    out
}

/// Whether two base poses are the same, headings compared modulo a turn.
pub fn same_base(a: &[f64], b: &[f64]) -> bool {
    a.len() == 3
        && b.len() == 3
        && (a[0] - b[0]).abs() < 1e-9
        && (a[1] - b[1]).abs() < 1e-9
        && (unwrap_near(a[2], b[2]) - b[2]).abs() < 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_rewritten_segment_turns_in_place_or_drives_along_its_heading() {
        let path = vec![
            vec![0.0, 0.0, 0.0],
            vec![1.0, 1.0, 3.0],
            vec![-1.0, 1.5, -3.0],
            vec![-1.0, 1.5, 1.0],
        ];
        let out = turn_drive_turn(&path);
        for w in out.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let moved = (b[0] - a[0]).hypot(b[1] - a[1]);
            let turned = (b[2] - a[2]).abs();
            assert!(
                moved < 1e-9 || turned < 1e-9,
                "{a:?} -> {b:?} both moves and turns"
            );
            if moved > 1e-9 {
                let along = (b[1] - a[1]).atan2(b[0] - a[0]);
                let off = (unwrap_near(along, a[2]) - a[2]).abs();
                assert!(
                    off < 1e-9 || (off - PI).abs() < 1e-9,
                    "drives sideways: {a:?} -> {b:?}"
                );
            }
        }
        for p in &path {
            assert!(
                out.iter().any(|q| same_base(q, p)),
                "{p:?} is not on the rewritten path"
            );
        }
        assert!(same_base(out.last().unwrap(), path.last().unwrap()));
        // A drive shorter than a micrometre still ends exactly at its waypoint.
        let tiny = vec![vec![0.0, 0.0, 0.5], vec![1e-7, 0.0, 0.5]];
        assert_eq!(turn_drive_turn(&tiny).last().unwrap(), &tiny[1]);
    }
}

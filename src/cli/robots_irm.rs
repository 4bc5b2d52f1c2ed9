//! `migu robots bench-irm`: the quality of the inverse-reachability map, measured.

use super::CliError;
use super::output::ReportArgs;
use migu_robots::irm::InverseReachability;
use migu_robots::{Chain, IkOptions, IkSolver, Robot};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::ExitCode;

/// For random reachable tool targets in the world (the forward kinematics of a random
/// configuration, with the base at a random pose), draws the first base pose the map
/// proposes and asks IK of the arm with torso from there.
pub fn bench_irm(
    robot: &Robot,
    map: Option<&Path>,
    targets: usize,
    seed: u64,
) -> Result<IrmBench, CliError> {
    let map = match map {
        Some(p) => InverseReachability::read(p)?,
        None => migu_robots::shipped_irm(&robot.model.name)?,
    };
    let group = robot.group(&map.header.group)?;
    let chain = Chain::new(robot, group, true, &robot.reference);
    let mut solver = IkSolver::new(&chain, group);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (mut first_ok, mut any_ok, mut proposed) = (0usize, 0usize, 0usize);
    for i in 0..targets {
        let q: Vec<f64> = group.sample(&mut rng);
        let base = Isometry3::from_parts(
            Translation3::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                0.0,
            ),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rng.random_range(-3.1..3.1)),
        );
        let target = base * chain.forward(&q);
        let poses = map.base_poses(&target, 5);
        if poses.is_empty() {
            continue;
        }
        proposed += 1;
        for (k, p) in poses.iter().enumerate() {
            let b = Isometry3::from_parts(
                Translation3::new(p.x, p.y, 0.0),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), p.yaw),
            );
            let local = b.inverse() * target;
            if solver
                .solve(
                    &local,
                    None,
                    &IkOptions {
                        seed: i as u64,
                        max_attempts: 50,
                        ..IkOptions::default()
                    },
                )
                .is_ok()
            {
                first_ok += usize::from(k == 0);
                any_ok += 1;
                break;
            }
        }
    }
    let rate = |n: usize| n as f64 / targets.max(1) as f64;
    Ok(IrmBench(serde_json::json!({
        "targets": targets, "with_proposal": proposed, "first_pose_ik_ok": first_ok, "first_pose_rate": rate(first_ok),
        "within_five_rate": rate(any_ok), "map": { "samples": map.header.samples, "seed": map.header.seed },
    })))
}

/// The measurement of [`bench_irm`], as JSON.
pub struct IrmBench(serde_json::Value);

impl IrmBench {
    /// Reports the measurement as `--out` and `--json` ask.
    pub fn report(&self, report: &ReportArgs) -> Result<ExitCode, CliError> {
        let v = &self.0;
        report.report(v, || {
            format!(
                "{} targets, {} with a proposal: the first base pose admits IK for {:.1}%, one of the first five for {:.1}% (map of {} samples)\n",
                v["targets"],
                v["with_proposal"],
                100.0 * v["first_pose_rate"].as_f64().unwrap_or(0.0),
                100.0 * v["within_five_rate"].as_f64().unwrap_or(0.0),
                v["map"]["samples"]
            )
        })?;
        Ok(ExitCode::SUCCESS)
    }
}

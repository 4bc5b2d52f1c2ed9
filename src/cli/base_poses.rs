//! `migu bench base-poses`: the base-pose step alone, the inverse-reachability map against
//! the naive annulus on the same grasps of the same scenes.

use super::CliError;
use super::output::ReportArgs;
use clap::Args;
use migu_tamp::manipulation::{BasePoses, BaseSampler, object_grasps};
use migu_tamp::scene::Scene;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `migu bench base-poses`.
#[derive(Debug, Args)]
pub struct BasePosesArgs {
    /// Folder of mobile scenes (`*.json`); every object that stands at its start is grasped.
    dir: PathBuf,
    /// Seed of the annulus sampler and the IK restarts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    report: ReportArgs,
}

#[derive(Debug, Default, Serialize)]
struct SamplerRow {
    /// Object-grasp pairs ranked.
    grasps: usize,
    /// Pairs whose first drawn candidate admits a collision-free IK.
    first_usable: usize,
    /// Pairs with at least one usable base pose.
    any_usable: usize,
    /// Base-grasp pairs solved (candidates drawn).
    pairs: usize,
    /// Candidates IK reached.
    reached: usize,
    /// Candidates that also passed the collision filter.
    usable: usize,
    /// IK calls.
    ik_calls: usize,
    /// Seconds spent ranking.
    seconds: f64,
}

/// Runs `migu bench base-poses`.
pub fn run(a: &BasePosesArgs) -> Result<ExitCode, CliError> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&a.dir)
        .map_err(|e| CliError::read(&a.dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Err(CliError::invalid(
            a.dir.display(),
            "no scene files (*.json) in this folder",
        ));
    }
    let samplers = [BaseSampler::Irm, BaseSampler::Annulus];
    let mut rows: Vec<SamplerRow> = samplers.iter().map(|_| SamplerRow::default()).collect();
    let mut pair = 0u64;
    for path in &paths {
        let scene = Scene::load(path)?;
        let robot =
            migu_robots::Robot::named(&scene.robot.name).map_err(migu_tamp::TampError::from)?;
        let step = BasePoses::new(&robot, &scene)?;
        for o in &scene.objects {
            for (g, _) in object_grasps(o) {
                // Each object-grasp pair its own draw (the same for both samplers).
                pair += 1;
                let seed = a.seed ^ pair.wrapping_mul(0x9e37_79b9_7f4a_7c15);
                for (row, &sampler) in rows.iter_mut().zip(&samplers) {
                    let t = Instant::now();
                    let (ranked, stats) = step.rank(sampler, &o.name, &o.pose.isometry(), &g, seed);
                    row.seconds += t.elapsed().as_secs_f64();
                    row.grasps += 1;
                    row.first_usable += usize::from(ranked.iter().any(|c| c.drawn == 0));
                    row.any_usable += usize::from(!ranked.is_empty());
                    row.pairs += stats.drawn;
                    row.reached += stats.reached;
                    row.usable += stats.usable;
                    row.ik_calls += stats.ik_calls;
                }
            }
        }
    }
    let mut table = format!(
        "{:<8} {:>7} {:>12} {:>10} {:>13} {:>10} {:>13}\n",
        "sampler",
        "grasps",
        "first usable",
        "any usable",
        "IK per usable",
        "pairs/s",
        "filter pass"
    );
    for (row, s) in rows.iter().zip(&samplers) {
        let share = |n: usize, d: usize| n as f64 / d.max(1) as f64;
        table.push_str(&format!(
            "{:<8} {:>7} {:>11.1}% {:>9.1}% {:>13.1} {:>10.0} {:>12.1}%\n",
            format!("{s:?}").to_lowercase(),
            row.grasps,
            100.0 * share(row.first_usable, row.grasps),
            100.0 * share(row.any_usable, row.grasps),
            row.ik_calls as f64 / row.usable.max(1) as f64,
            row.pairs as f64 / row.seconds.max(1e-9),
            100.0 * share(row.usable, row.reached),
        ));
    }
    let report = serde_json::json!({
        "scenes": paths.len(), "seed": a.seed, "irm": rows[0], "annulus": rows[1],
    });
    a.report.report(&report, || table)?;
    Ok(ExitCode::SUCCESS)
}

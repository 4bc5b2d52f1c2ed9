//! `migu bench timing`: the time-optimal parameterisation through blended corners against the
//! stop-and-go one, on geometric paths the planner makes (the tabletop plans' motions and
//! reaches, and MotionBenchMaker solutions when a problem file is given): total duration,
//! and computation per path (median over repeats). `--export` writes each blended path,
//! densely sampled, with its limits and our figures, for `bench/toppra/compare.py`.

use super::errors::CliError;
use super::output::{emit, emit_json, to_json, write_atomic};
use clap::Args;
use migu_robots::Robot;
use migu_tamp::manipulation::{PlanningOptions, SceneOutcome, Value, plan_scene, split_approach};
use migu_tamp::motion::{
    BlendedPath, DEFAULT_DEVIATION, RrtOptions, limits, rrt_connect, shortcut, time_optimal,
    time_parameterize,
};
use migu_tamp::solver::SolverConfig;
use migu_tamp::{Checker, Scene, mbm};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Arguments of `migu bench timing`.
#[derive(Debug, Args)]
pub struct TimingArgs {
    /// Tabletop scenes whose plans' paths are timed.
    #[arg(long, default_value = "domains/tabletop/scenes")]
    scenes: PathBuf,
    /// A MotionBenchMaker problem file: its valid problems' solutions are timed too.
    #[arg(long)]
    mbm: Option<PathBuf>,
    /// At most this many MotionBenchMaker problems (in file order).
    #[arg(long, default_value_t = 100)]
    problems: usize,
    /// How far a blend may cut a corner (joint-space distance).
    #[arg(long, default_value_t = DEFAULT_DEVIATION)]
    deviation: f64,
    /// Timings per path; the median is reported.
    #[arg(long, default_value_t = 5,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    repeats: usize,
    /// Write the blended paths, sampled along their length, with limits and our figures.
    #[arg(long, value_name = "FILE")]
    export: Option<PathBuf>,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
}

/// One timed path.
#[derive(Debug, Serialize)]
struct PathRow {
    source: String,
    waypoints: usize,
    stop_and_go_s: f64,
    optimal_s: f64,
    optimal_ms: f64,
}

/// A blended path as toppra reads it: arc length and positions, and the limits.
#[derive(Debug, Serialize)]
struct Exported {
    source: String,
    ss: Vec<f64>,
    qs: Vec<Vec<f64>>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    optimal_s: f64,
    optimal_ms: f64,
}

/// A geometric path and where it comes from.
type NamedPath = (String, Vec<Vec<f64>>);

/// The spacing of exported samples along a path (joint-space distance).
const EXPORT_STEP: f64 = 0.005;

/// Runs `migu bench timing`.
pub fn run(a: &TimingArgs) -> Result<ExitCode, CliError> {
    if !(a.deviation >= 0.0 && a.deviation.is_finite()) {
        return Err(CliError::Invalid {
            path: "--deviation".into(),
            message: format!("expected a finite distance >= 0, not {}", a.deviation),
        });
    }
    let robot = Robot::fetch()?;
    let mut paths = plan_paths(&a.scenes)?;
    if let Some(file) = &a.mbm {
        paths.extend(mbm_paths(&robot, file, a.problems)?);
    }
    let group = robot.group("arm_with_torso")?;
    let scale = RrtOptions::default().acceleration_scale;
    let lim = limits(group, scale);
    let mut rows = Vec::new();
    let mut exported = Vec::new();
    for (source, w) in &paths {
        let deviations = vec![a.deviation; w.len()];
        let mut times = Vec::with_capacity(a.repeats);
        let mut traj = None;
        for _ in 0..a.repeats {
            let t0 = Instant::now();
            let t = time_optimal(group, w, scale, &deviations);
            times.push(t0.elapsed().as_secs_f64() * 1e3);
            traj = Some(t);
        }
        let traj = traj.expect("at least one repeat");
        let row = PathRow {
            source: source.clone(),
            waypoints: w.len(),
            stop_and_go_s: time_parameterize(group, w, scale).duration(),
            optimal_s: traj.duration(),
            optimal_ms: median(&mut times),
        };
        if a.export.is_some() {
            exported.push(export(source, w, &deviations, &lim, &row));
        }
        rows.push(row);
    }
    if let Some(path) = &a.export {
        write_atomic(path, to_json(&exported)?.as_bytes())?;
    }
    let total = |f: fn(&PathRow) -> f64| rows.iter().map(f).sum::<f64>();
    let mut ms: Vec<f64> = rows.iter().map(|r| r.optimal_ms).collect();
    let summary = serde_json::json!({
        "paths": rows.len(),
        "deviation": a.deviation,
        "stop_and_go_s": total(|r| r.stop_and_go_s),
        "optimal_s": total(|r| r.optimal_s),
        "median_optimal_ms": median(&mut ms),
        "rows": rows,
    });
    if a.json {
        emit_json(&summary)?;
    } else {
        emit(&format!(
            "{} paths: stop-and-go {:.2} s, time-optimal through blends {:.2} s ({:.2}×); {:.3} ms per path (median)",
            rows.len(),
            summary["stop_and_go_s"].as_f64().unwrap_or(0.0),
            summary["optimal_s"].as_f64().unwrap_or(0.0),
            summary["stop_and_go_s"].as_f64().unwrap_or(0.0)
                / summary["optimal_s"].as_f64().unwrap_or(1.0),
            summary["median_optimal_ms"].as_f64().unwrap_or(0.0),
        ));
    }
    Ok(ExitCode::SUCCESS)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// The blended path of `w` sampled every [`EXPORT_STEP`] along its length (and at every
/// piece boundary, where the curvature jumps).
fn export(
    source: &str,
    w: &[Vec<f64>],
    deviations: &[f64],
    lim: &migu_tamp::motion::Limits,
    row: &PathRow,
) -> Exported {
    let path = BlendedPath::with_deviations(w, deviations);
    let mut ss: Vec<f64> = Vec::new();
    for (p, &start) in path.pieces.iter().zip(&path.starts) {
        let n = (p.length() / EXPORT_STEP).ceil().max(1.0) as usize;
        for k in 0..n {
            ss.push(start + p.length() * k as f64 / n as f64);
        }
    }
    ss.push(path.length());
    let qs = ss
        .iter()
        .map(|&s| path.eval(s, false).0.as_slice().to_vec())
        .collect();
    Exported {
        source: source.to_string(),
        ss,
        qs,
        velocity: lim.velocity.clone(),
        acceleration: lim.acceleration.clone(),
        optimal_s: row.optimal_s,
        optimal_ms: row.optimal_ms,
    }
}

/// The arm paths of every scene's seed-0 plan in `dir` (motions and reaches), timed through
/// their waypoints as the search leaves them.
fn plan_paths(dir: &Path) -> Result<Vec<NamedPath>, CliError> {
    let read = |e: std::io::Error| CliError::Read {
        path: dir.display().to_string(),
        message: e.to_string(),
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(read)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    let options = PlanningOptions {
        stop_at_waypoints: true,
        ..Default::default()
    };
    let config = SolverConfig {
        time_limit: Duration::from_secs(60),
        ..Default::default()
    };
    let mut out = Vec::new();
    for f in files {
        let scene = Scene::load(&f)?;
        if !scene.feasible || scene.robot.name != "fetch" {
            continue;
        }
        let name = f
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let Ok(SceneOutcome::Plan(plan)) = plan_scene(&scene, &config, &options) else {
            continue;
        };
        for (k, step) in plan.steps.iter().enumerate() {
            for v in step.values.values() {
                if let Value::Traj {
                    group,
                    path,
                    approach,
                    approach_segments,
                    ..
                } = v
                    && group == "arm_with_torso"
                {
                    let w = if *approach {
                        split_approach(path, *approach_segments).map(|(r, _)| r.to_vec())
                    } else {
                        Some(path.clone())
                    };
                    if let Some(w) = w.filter(|w| w.len() >= 2) {
                        out.push((format!("{name} step {}", k + 1), w));
                    }
                }
            }
        }
    }
    Ok(out)
}

/// The shortcut RRT-Connect solutions of the first `limit` valid problems of `file` (seed 0).
fn mbm_paths(robot: &Robot, file: &Path, limit: usize) -> Result<Vec<NamedPath>, CliError> {
    let problems = mbm::load(file)?;
    let opts = RrtOptions {
        time_limit: Some(Duration::from_secs(5)),
        ..RrtOptions::default()
    };
    let mut out = Vec::new();
    for p in problems.problems.iter().filter(|p| p.valid).take(limit) {
        let mut checker = Checker::new(robot, &p.scene, "arm_with_torso")?;
        if let Ok((path, _, _)) = rrt_connect(&mut checker, &p.start, &p.goals, &opts) {
            let path = shortcut(&mut checker, path, &opts);
            out.push((format!("{} {}", p.set, p.index), path));
        }
    }
    Ok(out)
}

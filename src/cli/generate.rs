//! `migu generate`: randomised planning scenes.

use super::CliError;
use super::contract;
use super::output::{write_atomic, write_json};
use clap::{Args, Subcommand};
use migu_tamp::mobile::{ShelfPickOptions, shelf_pick};
use std::path::PathBuf;
use std::process::ExitCode;

/// What `migu generate` makes.
#[derive(Debug, Subcommand)]
pub enum GenerateCommand {
    /// Mobile scenes of the shelf-across-the-room task: a room, a bookcase with boards at
    /// random heights, the target and clutter on them, boxes on the floor, the robot free.
    ShelfPick(ShelfPickArgs),
    /// End-to-end tabletop tasks: a scene with ambiguous objects and a request, rendered
    /// with `migu render` into an observation and its true goal (one folder per task).
    E2e(E2eArgs),
}

/// Arguments of `migu generate e2e`.
#[derive(Debug, Args)]
pub struct E2eArgs {
    /// Tasks to write.
    #[arg(long, default_value_t = 100, value_parser = contract::count)]
    count: usize,
    /// Seed of the set (the same seed, the same tasks).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// How informative the simulated VLM is, 0 to 1.
    #[arg(long, default_value_t = migu::render::RenderOptions::default().informativeness)]
    informativeness: f64,
    /// The simulated person's systematic upward pointing error (degrees).
    #[arg(long, default_value_t = migu::render::Pointer::default().vertical_bias_deg, allow_negative_numbers = true)]
    vertical_bias_deg: f64,
    /// The simulated hand detector's landmark noise (px).
    #[arg(long, default_value_t = migu::render::Pointer::default().landmark_noise_px, allow_negative_numbers = true)]
    landmark_noise_px: f64,
    /// Folder the tasks are written to (made if missing).
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `migu generate shelf-pick`.
#[derive(Debug, Args)]
pub struct ShelfPickArgs {
    /// Instances to write.
    #[arg(long, default_value_t = 100, value_parser = contract::count)]
    count: usize,
    /// Seed of the set (the same seed, the same scenes).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder the scenes are written to (made if missing).
    #[arg(long)]
    out: PathBuf,
}

/// Runs `migu generate`.
pub fn run(cmd: GenerateCommand) -> Result<ExitCode, CliError> {
    let a = match cmd {
        GenerateCommand::ShelfPick(a) => a,
        GenerateCommand::E2e(a) => return e2e(&a),
    };
    std::fs::create_dir_all(&a.out).map_err(|e| CliError::Output {
        path: a.out.display().to_string(),
        message: e.to_string(),
    })?;
    for k in 0..a.count {
        let scene = shelf_pick(a.seed, k, &ShelfPickOptions::default())?;
        write_json(&a.out.join(format!("shelf_pick_{k:03}.json")), &scene)?;
    }
    eprintln!(
        "{}: {} shelf-pick scenes (seed {})",
        a.out.display(),
        a.count,
        a.seed
    );
    Ok(ExitCode::SUCCESS)
}

/// Draws a scene per task until one renders (a person and a camera that see the pointing),
/// then writes the scene with its true goal beside the observation.
fn e2e(a: &E2eArgs) -> Result<ExitCode, CliError> {
    use migu::render::{RenderOptions, render};
    super::e2e::check_person(a.informativeness, a.vertical_bias_deg, a.landmark_noise_px)?;
    let mut kinds = std::collections::BTreeMap::<String, usize>::new();
    for k in 0..a.count {
        let dir = a.out.join(format!("task_{k:04}"));
        std::fs::create_dir_all(&dir).map_err(|e| CliError::Output {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
        let scene_path = dir.join("scene.json");
        let mut done = false;
        for attempt in 0..50 {
            let Some((mut scene, req, kind)) =
                migu::e2e::generate::tabletop_task(a.seed, k, attempt)
            else {
                continue;
            };
            write_json(&scene_path, &scene)?;
            let mut options = RenderOptions {
                seed: a
                    .seed
                    .wrapping_mul(1_000_003)
                    .wrapping_add((k * 64 + attempt) as u64),
                informativeness: a.informativeness,
                ..RenderOptions::default()
            };
            options.pointer.vertical_bias_deg = a.vertical_bias_deg;
            options.pointer.landmark_noise_px = a.landmark_noise_px;
            let Ok(r) = render(&scene, &scene_path, &req, &options, &dir) else {
                continue;
            };
            scene.goal = r.truth.goal.clone();
            scene.points = r.truth.points.clone();
            write_json(&scene_path, &scene)?;
            let truth = migu::e2e::truth::Truth {
                kind: Some(kind.clone()),
                ..r.truth
            };
            write_atomic(
                &dir.join("truth.json"),
                serde_json::to_string(&truth)?.as_bytes(),
            )?;
            *kinds.entry(kind).or_default() += 1;
            done = true;
            break;
        }
        if !done {
            return Err(CliError::invalid(
                dir.display(),
                format!("task {k}: no draw of 50 could be rendered"),
            ));
        }
    }
    let summary: Vec<String> = kinds.iter().map(|(k, n)| format!("{k} {n}")).collect();
    eprintln!(
        "{}: {} tasks (seed {}): {}",
        a.out.display(),
        a.count,
        a.seed,
        summary.join(", ")
    );
    Ok(ExitCode::SUCCESS)
}

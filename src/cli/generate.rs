//! `migu generate`: randomised planning scenes.

use super::CliError;
use super::output::write_atomic;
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
}

/// Arguments of `migu generate shelf-pick`.
#[derive(Debug, Args)]
pub struct ShelfPickArgs {
    /// Instances to write.
    #[arg(long, default_value_t = 100)]
    count: usize,
    /// Seed of the set (the same seed, the same scenes).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Folder the scenes are written to (made if missing).
    #[arg(long)]
    out: PathBuf,
}

/// Runs `migu generate`.
pub fn run(cmd: GenerateCommand) -> Result<ExitCode, CliError> {
    let GenerateCommand::ShelfPick(a) = cmd;
    std::fs::create_dir_all(&a.out).map_err(|e| CliError::Output {
        path: a.out.display().to_string(),
        message: e.to_string(),
    })?;
    for k in 0..a.count {
        let scene = shelf_pick(a.seed, k, &ShelfPickOptions::default())?;
        let json =
            serde_json::to_string_pretty(&scene).map_err(|e| CliError::Input(e.to_string()))?;
        write_atomic(
            &a.out.join(format!("shelf_pick_{k:03}.json")),
            format!("{json}\n").as_bytes(),
        )?;
    }
    eprintln!(
        "{}: {} shelf-pick scenes (seed {})",
        a.out.display(),
        a.count,
        a.seed
    );
    Ok(ExitCode::SUCCESS)
}

//! Argument definitions and dispatch.

mod bench;
mod errors;
mod output;
mod pddl;
mod robots;
mod robots_irm;

pub use errors::CliError;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// migu: task-and-motion planning with multimodal grounding.
#[derive(Debug, Parser)]
#[command(name = "migu", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Classical planning: parse, plan, validate and benchmark PDDL.
    #[command(subcommand)]
    Pddl(pddl::PddlCommand),
    /// Robot models: info, forward and inverse kinematics, inverse reachability.
    #[command(subcommand)]
    Robots(robots::RobotsCommand),
}

/// Runs a parsed command line; the exit code follows the command's contract.
pub fn run(cli: Cli) -> Result<ExitCode, CliError> {
    match cli.command {
        Command::Pddl(cmd) => pddl::run(cmd),
        Command::Robots(cmd) => robots::run(cmd),
    }
}

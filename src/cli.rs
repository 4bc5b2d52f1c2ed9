//! Argument definitions and dispatch.

mod base_poses;
mod bench;
mod check;
pub mod contract;
mod e2e;
mod errors;
mod generate;
mod ground;
mod motion;
mod output;
mod pddl;
mod plan;
mod robots;
mod robots_irm;
mod shards;
mod suite;
mod timing;
mod view;

pub use errors::CliError;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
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
    /// Motion planning on scene files.
    #[command(subcommand)]
    Motion(MotionCommand),
    /// Benchmarks on published problem sets.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Ground a pointing instruction: belief, execute-or-clarify, and the goal.
    Ground(ground::GroundArgs),
    /// Randomised planning scenes.
    #[command(subcommand)]
    Generate(generate::GenerateCommand),
    /// Task-and-motion planning of a scene, tabletop or mobile (a built-in demo without one).
    Plan(plan::PlanArgs),
    /// Runs every scene below a folder several times and tabulates the results.
    Suite(suite::SuiteCli),
    /// Re-checks a written plan against its scene by the independent replay.
    Check(check::CheckArgs),
    /// From an instruction and a pointing gesture to a validated plan: ground, clarify,
    /// plan and replay.
    Run(e2e::RunArgs),
    /// Renders an observation of a scene: a person pointing at a target, depth, hand
    /// landmarks, VLM candidates and the true goal.
    Render(e2e::RenderArgs),
    /// Robot models: info, forward and inverse kinematics, inverse reachability.
    #[command(subcommand)]
    Robots(robots::RobotsCommand),
    /// A plan, an end-to-end run or a motion as one offline HTML page that replays it in 3D.
    View(view::ViewArgs),
}

#[derive(Debug, Subcommand)]
enum MotionCommand {
    /// Plans one motion of a group on a scene file and writes the trajectory as JSON.
    Plan(motion::MotionPlanArgs),
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// The MotionBenchMaker problems for Fetch.
    Mbm(motion::MbmArgs),
    /// Base poses for grasps: the inverse-reachability map against the naive annulus.
    BasePoses(base_poses::BasePosesArgs),
    /// End-to-end tasks: planning success of four grounding variants (the paper's table).
    E2e(e2e::BenchE2eArgs),
    /// Trajectory timing: time-optimal through blended corners against stop-and-go.
    Timing(timing::TimingArgs),
}

impl Cli {
    /// Parses the process's arguments; `--help` of every subcommand ends with the exit codes.
    pub fn parse_with_contract() -> Cli {
        let matches = contract::with_exit_codes(Cli::command()).get_matches();
        Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
    }
}

/// Runs a parsed command line; the exit code follows the command's contract.
pub fn run(cli: Cli) -> Result<ExitCode, CliError> {
    match cli.command {
        Command::Pddl(cmd) => pddl::run(cmd),
        Command::Robots(cmd) => robots::run(cmd),
        Command::Ground(a) => ground::run(&a),
        Command::Plan(a) => plan::plan(&a),
        Command::Generate(cmd) => generate::run(cmd),
        Command::Suite(a) => suite::run(&a),
        Command::Check(a) => check::run(&a),
        Command::Motion(MotionCommand::Plan(a)) => motion::motion_plan(&a),
        Command::Bench(BenchCommand::Mbm(a)) => motion::bench_mbm(&a),
        Command::Bench(BenchCommand::BasePoses(a)) => base_poses::run(&a),
        Command::Bench(BenchCommand::E2e(a)) => e2e::bench_e2e(&a),
        Command::Bench(BenchCommand::Timing(a)) => timing::run(&a),
        Command::Run(a) => e2e::run_command(&a),
        Command::Render(a) => e2e::render_command(&a),
        Command::View(a) => view::run(&a),
    }
}

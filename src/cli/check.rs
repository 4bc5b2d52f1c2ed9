//! `migu check SCENE PLAN`: a written plan re-checked against its scene by the independent
//! replay, as `migu plan` checks every plan before it writes it.

use super::CliError;
use super::contract::NO_RESULT;
use super::output::ReportArgs;
use clap::Args;
use migu_tamp::manipulation::{WrittenPlan, check_written};
use migu_tamp::scene::Scene;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `migu check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The scene the plan is for.
    scene: PathBuf,
    /// The plan, as `migu plan --out` writes it.
    plan: PathBuf,
    /// The verdict (and the final state) as JSON.
    #[command(flatten)]
    report: ReportArgs,
}

/// Runs `migu check`: exit 0 when the replay passes, 1 when it rejects the plan.
pub fn run(a: &CheckArgs) -> Result<ExitCode, CliError> {
    let scene = Scene::load(&a.scene)?;
    let name = a.plan.display().to_string();
    let text = std::fs::read_to_string(&a.plan).map_err(|e| CliError::read(&a.plan, e))?;
    let plan = WrittenPlan::from_json(&name, &text)?;
    let verdict = check_written(&scene, &plan, &name)?;
    let report = match &verdict {
        Ok(last) => serde_json::json!({
            "plan": name, "scene": a.scene.display().to_string(), "status": "passed",
            "steps": plan.steps.len(), "final_state": last,
        }),
        Err(why) => serde_json::json!({
            "plan": name, "scene": a.scene.display().to_string(), "status": "failed",
            "steps": plan.steps.len(), "reason": why.to_string(),
        }),
    };
    a.report.report(&report, || match &verdict {
        Ok(_) => format!(
            "{name}: {} steps replayed in {}: passed, the goal holds\n",
            plan.steps.len(),
            a.scene.display()
        ),
        Err(why) => format!("{name}: the replay rejects the plan: {why}\n"),
    })?;
    Ok(match verdict {
        Ok(_) => ExitCode::SUCCESS,
        Err(_) => ExitCode::from(NO_RESULT),
    })
}

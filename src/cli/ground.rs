//! `migu ground OBSERVATION.json`: belief, decision and the question, or the goal.

use super::CliError;
use super::output::emit;
use clap::{Args, ValueEnum};
use migu_grounding::decision::Decision;
use migu_grounding::generate::Person;
use migu_grounding::likelihood::GestureNoise;
use migu_grounding::observation::Observation;
use migu_grounding::pipeline::{Settings, ground};
use std::io::{BufRead, IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// A yes/no answer.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Answer {
    /// Yes.
    Yes,
    /// No.
    No,
}

/// Arguments of `migu ground`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct GroundArgs {
    #[command(subcommand)]
    command: Option<GroundCommand>,
    /// The observation file (depth and masks are resolved beside it).
    #[arg(required = true)]
    observation: Option<PathBuf>,
    /// The answer to the clarification question, if one is asked.
    #[arg(long)]
    answer: Option<Answer>,
    /// Print everything as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    noise: NoiseArgs,
}

/// The gesture model's noise (the method's literature values by default).
#[derive(Debug, Clone, Copy, Args)]
pub struct NoiseArgs {
    /// Angular standard deviation of the person's viewing direction, σ_u (rad).
    #[arg(long, default_value_t = GestureNoise::default().sigma_u, value_parser = positive)]
    sigma_u: f64,
    /// Relative depth noise of the person's distance judgement, α_d (σ_d = α_d · d).
    #[arg(long, default_value_t = GestureNoise::default().alpha_d, value_parser = positive)]
    alpha_d: f64,
}

impl NoiseArgs {
    fn noise(&self) -> GestureNoise {
        GestureNoise {
            sigma_u: self.sigma_u,
            alpha_d: self.alpha_d,
        }
    }
}

fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        Ok(x) => Err(format!("expected a positive number, got {x}")),
        Err(e) => Err(format!("expected a positive number: {e}")),
    }
}

impl From<migu_grounding::GroundingError> for CliError {
    fn from(e: migu_grounding::GroundingError) -> Self {
        CliError::Input(e.to_string())
    }
}

/// The benchmark subcommands of `migu ground`.
#[derive(Debug, clap::Subcommand)]
pub enum GroundCommand {
    /// Writes a benchmark set of generated scenarios.
    Generate {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Number of scenarios.
        #[arg(long, default_value_t = 100)]
        count: usize,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The simulated person's systematic upward pointing error (degrees).
        #[arg(long, default_value_t = Person::default().vertical_bias_deg, allow_negative_numbers = true)]
        vertical_bias_deg: f64,
    },
    /// Runs MIGU and every ablation variant on a benchmark set and prints the table.
    Bench {
        /// The benchmark folder.
        dir: PathBuf,
        /// Write the results as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        #[command(flatten)]
        noise: NoiseArgs,
    },
}

/// Runs `migu ground`.
pub fn run(a: &GroundArgs) -> Result<ExitCode, CliError> {
    match &a.command {
        Some(GroundCommand::Generate {
            out,
            count,
            seed,
            vertical_bias_deg,
        }) => {
            if !vertical_bias_deg.is_finite() || vertical_bias_deg.abs() > 45.0 {
                return Err(CliError::Input(format!(
                    "--vertical-bias-deg: expected degrees within ±45, got {vertical_bias_deg}"
                )));
            }
            let person = Person {
                vertical_bias_deg: *vertical_bias_deg,
            };
            migu_grounding::generate::generate(out, *count, *seed, &person)?;
            eprintln!("wrote {count} scenarios to {}", out.display());
            return Ok(ExitCode::SUCCESS);
        }
        Some(GroundCommand::Bench { dir, json, noise }) => {
            let r = migu_grounding::bench::evaluate(dir, &noise.noise())?;
            emit(&format!(
                "{} scenarios\n{}\n{}",
                r.scenarios,
                migu_grounding::bench::table(&r.variants),
                migu_grounding::bench::kind_table(&r)
            ));
            if let Some(path) = json {
                let v = serde_json::to_value(&r).map_err(|e| CliError::Input(e.to_string()))?;
                super::output::write_atomic(
                    path,
                    serde_json::to_string_pretty(&v)
                        .map_err(|e| CliError::Input(e.to_string()))?
                        .as_bytes(),
                )?;
            }
            return Ok(ExitCode::SUCCESS);
        }
        None => {}
    }
    let Some(path) = &a.observation else {
        return Err(CliError::Input("expected an observation file".into()));
    };
    let obs = Observation::load(path)?;
    let settings = Settings {
        noise: a.noise.noise(),
        ..Settings::default()
    };
    let mut answer = a.answer.map(|x| matches!(x, Answer::Yes));
    let mut g = ground(&obs, &settings, answer)?;
    if let Some(why) = &g.gesture_unread {
        eprintln!(
            "warning: no pointing gesture used ({why}); the instruction alone grounds the goal"
        );
    }
    // On a terminal without --answer, ask the question and read y/n.
    if let (Decision::Ask { query, .. }, None, false) = (&g.decision, answer, a.json) {
        if std::io::stdin().is_terminal() {
            eprint!("{} [y/n] ", query.question);
            let _ = std::io::stderr().flush();
            let mut line = String::new();
            let _ = std::io::stdin().lock().read_line(&mut line);
            answer = match line.trim().to_lowercase().as_str() {
                "y" | "yes" => Some(true),
                "n" | "no" => Some(false),
                other => return Err(CliError::Input(format!("expected y or n, got `{other}`"))),
            };
            g = ground(&obs, &settings, answer)?;
        }
    }
    if a.json {
        let text = serde_json::to_string_pretty(&g).map_err(|e| CliError::Input(e.to_string()))?;
        emit(&format!("{text}\n"));
        return Ok(ExitCode::SUCCESS);
    }
    let mut out = String::from("belief:\n");
    for (i, (l, b)) in g.labels.iter().zip(&g.belief.hypotheses).enumerate() {
        out += &format!("  {i:2} {l:<24} {b:.4}\n");
    }
    match &g.decision {
        Decision::Execute { hypothesis, value } => {
            out += &format!(
                "decision: execute {} (value {value:.3})\n",
                g.labels[*hypothesis]
            )
        }
        Decision::Ask {
            query,
            value,
            execute_value,
        } => {
            out += &format!(
                "decision: ask \"{}\" (value {value:.3} > execute {execute_value:.3})\n",
                query.question
            );
        }
    }
    match &g.goal {
        Some(goal) => {
            out += &format!("goal: {}", goal.literal);
            if let Some(p) = goal.point {
                out += &format!("  with r_g = [{:.3}, {:.3}, {:.3}]", p[0], p[1], p[2]);
            }
            out += "\n";
        }
        None => out += "goal: waiting for the answer (--answer yes|no)\n",
    }
    emit(&out);
    Ok(ExitCode::SUCCESS)
}

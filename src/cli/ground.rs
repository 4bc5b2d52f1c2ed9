//! `migu ground OBSERVATION.json`: belief, decision and the question, or the goal.

use super::CliError;
use super::contract::{self, NO_RESULT, QUESTION_UNANSWERED, positive};
use super::output::{ReportArgs, write_json};
use clap::{Args, ValueEnum};
use migu_grounding::PointingBias;
use migu_grounding::decision::{Decision, Query};
use migu_grounding::generate::Person;
use migu_grounding::likelihood::GestureNoise;
use migu_grounding::observation::Observation;
use migu_grounding::pipeline::{Answerer, Grounding, ScriptedAnswers};
use migu_grounding::pipeline::{Settings, ground};
use migu_grounding::summary::GroundingSummary;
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
    /// Answers to clarification questions, in the order they are asked (repeatable).
    #[arg(long)]
    answer: Vec<Answer>,
    /// The belief per candidate, the decision and the goal as JSON.
    #[command(flatten)]
    report: ReportArgs,
    /// In the JSON report, also the spatial belief over every masked pixel.
    #[arg(long)]
    spatial: bool,
    #[command(flatten)]
    noise: NoiseArgs,
    /// Take this person's pointing bias out of the gesture (a file written by `migu ground
    /// bench --stream --save-bias`); off by default, as in the method.
    #[arg(long)]
    bias: Option<PathBuf>,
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
    pub fn noise(&self) -> GestureNoise {
        GestureNoise {
            sigma_u: self.sigma_u,
            alpha_d: self.alpha_d,
        }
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
        #[arg(long, default_value_t = 100, value_parser = contract::count)]
        count: usize,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The simulated person's systematic upward pointing error (degrees).
        #[arg(long, default_value_t = Person::default().vertical_bias_deg, allow_negative_numbers = true)]
        vertical_bias_deg: f64,
        /// The simulated person's systematic pointing error to their right (degrees;
        /// negative is to the left).
        #[arg(long, default_value_t = Person::default().side_bias_deg, allow_negative_numbers = true)]
        side_bias_deg: f64,
        /// The camera does not see the person's eye: the observations say `"eye":
        /// "unseen"`, and the grounding puts an average eye on the finger's line.
        #[arg(long)]
        eye_unseen: bool,
    },
    /// Runs MIGU and every ablation variant on a benchmark set and prints the table.
    Bench {
        /// The benchmark folder.
        dir: PathBuf,
        #[command(flatten)]
        report: ReportArgs,
        #[command(flatten)]
        noise: NoiseArgs,
        /// Instead of the variant table: the scenarios as one person's stream of tasks,
        /// MIGU's accuracy without and with their pointing bias learned online, and the
        /// learning curve.
        #[arg(long)]
        stream: bool,
        /// With `--stream`: write the bias learned by the end here (JSON), for `--bias`.
        #[arg(long, requires = "stream")]
        save_bias: Option<PathBuf>,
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
            side_bias_deg,
            eye_unseen,
        }) => {
            for (flag, v) in [
                ("--vertical-bias-deg", vertical_bias_deg),
                ("--side-bias-deg", side_bias_deg),
            ] {
                if !v.is_finite() || v.abs() > 45.0 {
                    return Err(CliError::invalid(
                        flag,
                        format!("expected degrees within ±45, got {v}"),
                    ));
                }
            }
            let person = Person {
                vertical_bias_deg: *vertical_bias_deg,
                side_bias_deg: *side_bias_deg,
                eye_seen: !eye_unseen,
            };
            migu_grounding::generate::generate(out, *count, *seed, &person)?;
            eprintln!("wrote {count} scenarios to {}", out.display());
            return Ok(ExitCode::SUCCESS);
        }
        Some(GroundCommand::Bench {
            dir,
            report,
            noise,
            stream: true,
            save_bias,
        }) => {
            let r = migu_grounding::bench::stream::stream(
                dir,
                &noise.noise(),
                PointingBias::default(),
            )?;
            if let Some(path) = save_bias {
                write_json(path, &r.bias)?;
            }
            report.report(&r, || migu_grounding::bench::stream::stream_table(&r))?;
            return Ok(ExitCode::SUCCESS);
        }
        Some(GroundCommand::Bench {
            dir, report, noise, ..
        }) => {
            let r = migu_grounding::bench::evaluate(dir, &noise.noise())?;
            report.report(&r, || {
                let unread: Vec<String> =
                    r.unread.iter().map(|(k, n)| format!("{k} {n}")).collect();
                format!(
                    "{} scenarios; gestures unread: {}{}; flagged by the self-check: {}\n{}\n{}",
                    r.scenarios,
                    r.unread.values().sum::<usize>(),
                    if unread.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", unread.join(", "))
                    },
                    r.flagged,
                    migu_grounding::bench::table(&r.variants),
                    migu_grounding::bench::kind_table(&r)
                )
            })?;
            return Ok(ExitCode::SUCCESS);
        }
        None => {}
    }
    let Some(path) = &a.observation else {
        return Err(CliError::invalid(
            "OBSERVATION",
            "expected an observation file",
        ));
    };
    let obs = Observation::load(path)?;
    if let Some(name) = &obs.camera.scene_camera {
        eprintln!(
            "warning: the camera is the scene's `{name}`; without the scene (`migu run`) points are in the camera's own frame"
        );
    }
    let settings = Settings {
        noise: a.noise.noise(),
        bias: a.bias.as_deref().map(PointingBias::load).transpose()?,
        ..Settings::default()
    };
    let mut answers = CliAnswers::new(&a.answer);
    let g = ground(&obs, &settings, &mut answers)?;
    warn_unread(&g);
    answers.warn_left();
    a.report
        .report(&GroundingSummary::new(&obs, &g, a.spatial), || describe(&g))?;
    Ok(match &g.pending {
        Some(q) => {
            eprintln!(
                "question unanswered: {} (answer with --answer yes|no)",
                q.question
            );
            ExitCode::from(QUESTION_UNANSWERED)
        }
        None if g.refused.is_some() => ExitCode::from(NO_RESULT),
        None => ExitCode::SUCCESS,
    })
}

/// Answers from `--answer` in order, then, on a terminal, from the person at it.
pub struct CliAnswers {
    scripted: ScriptedAnswers,
    interactive: bool,
    /// Every question asked and its answer, in order.
    pub asked: Vec<(String, Option<bool>)>,
}

impl CliAnswers {
    /// Answers `given` first; then the terminal, if stdin is one.
    pub fn new(given: &[Answer]) -> Self {
        CliAnswers {
            scripted: ScriptedAnswers::new(given.iter().map(|x| matches!(x, Answer::Yes))),
            interactive: std::io::stdin().is_terminal(),
            asked: Vec::new(),
        }
    }
}

impl Answerer for CliAnswers {
    fn answer(&mut self, reference: usize, q: &Query) -> Option<bool> {
        let mut got = self.scripted.answer(reference, q);
        if got.is_none() && self.interactive {
            for _ in 0..3 {
                eprint!("{} [y/n] ", q.question);
                let _ = std::io::stderr().flush();
                let mut line = String::new();
                if std::io::stdin().lock().read_line(&mut line).unwrap_or(0) == 0 {
                    break;
                }
                match line.trim().to_lowercase().as_str() {
                    "y" | "yes" => got = Some(true),
                    "n" | "no" => got = Some(false),
                    _ => {
                        eprintln!("please answer y or n");
                        continue;
                    }
                }
                break;
            }
        }
        self.asked.push((q.question.clone(), got));
        got
    }
}

impl CliAnswers {
    /// Warns on stderr when `--answer` gave more answers than questions were asked.
    pub fn warn_left(&self) {
        match self.scripted.left() {
            0 => {}
            n => eprintln!(
                "warning: {n} of the --answer values were not used: fewer questions were asked"
            ),
        }
    }
}

/// Warns on stderr of every reference no gesture informed although it was pointed at.
pub fn warn_unread(g: &Grounding) {
    for f in &g.gesture_flags {
        eprintln!("warning: pointing: {f}");
    }
    for r in &g.references {
        if let (true, Some(why)) = (r.reference.pointed, &r.gesture_unread) {
            eprintln!(
                "warning: no pointing gesture used for `{}` ({why}); the instruction alone grounds it",
                r.reference.phrase
            );
        }
    }
}

/// The grounding as text: per reference, the belief and the decision; then the goal.
pub fn describe(g: &Grounding) -> String {
    let mut out = String::new();
    for r in &g.references {
        if let Some(name) = &r.named {
            out += &format!("`{}`: named, {name}\n", r.reference.phrase);
            continue;
        }
        out += &format!(
            "`{}` ({:?}) belief:\n",
            r.reference.phrase, r.reference.role
        )
        .to_lowercase();
        for (i, (l, b)) in g.labels.iter().zip(&r.belief.hypotheses).enumerate() {
            if r.belief.best_point[i].is_some() {
                out += &format!("  {i:2} {l:<24} {b:.4}\n");
            }
        }
        match &r.decision {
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
                match (r.answer, r.chosen) {
                    (Some(yes), Some(h)) => {
                        out += &format!(
                            "answer: {}; chosen {}\n",
                            if yes { "yes" } else { "no" },
                            g.labels[h]
                        )
                    }
                    _ => out += "answer: none yet (--answer yes|no)\n",
                }
            }
        }
    }
    match (&g.goal, &g.refused) {
        (Some(goal), _) => {
            out += &format!("goal: {}", goal.literal);
            if let Some(p) = goal.point.filter(|_| goal.literal.contains("r_g")) {
                out += &format!("  with r_g = [{:.3}, {:.3}, {:.3}]", p[0], p[1], p[2]);
            }
            out += "\n";
        }
        (None, Some(why)) => out += &format!("goal: none ({why})\n"),
        (None, None) => out += "goal: waiting for the answer (--answer yes|no)\n",
    }
    out
}

//! `migu pddl ...`: parse, plan, validate and benchmark classical planning tasks.

use super::CliError;
use super::bench::{BenchArgs, run_bench};
use super::contract::{self, NO_RESULT};
use super::output::{emit_json, write_atomic};
use clap::{Args, Subcommand};
use migu_pddl::plan::{format_plan, parse_plan};
use migu_pddl::{Algorithm, PddlFile, SearchConfig, SearchOutcome, check, read_file, solve};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

/// The `pddl` subcommands.
#[derive(Debug, Subcommand)]
pub enum PddlCommand {
    /// Parse and check files (domains, problems, stream declarations); one line per file.
    Parse {
        /// Files to read. A problem is checked against a domain given here or beside it.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Find a plan; prints it in IPC format (statistics on stderr), or JSON with `--json`.
    Plan(PlanArgs),
    /// Check a plan against a domain and problem by re-simulating the lifted model.
    Validate {
        /// The domain file.
        domain: PathBuf,
        /// The problem file.
        problem: PathBuf,
        /// The plan file (IPC format).
        plan: PathBuf,
    },
    /// Run and validate every problem under a folder laid out like the IPC suites.
    Bench(BenchArgs),
}

/// Arguments of `migu pddl plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The domain file (default: the built-in porters demo).
    #[arg(requires = "problem")]
    domain: Option<PathBuf>,
    /// The problem file.
    problem: Option<PathBuf>,
    /// Search algorithm: lama (default), lazy-ff, or astar (optimal).
    #[arg(long, default_value = "lama")]
    search: Algorithm,
    /// Time limit (s), positive and finite.
    #[arg(long, value_name = "SECONDS", default_value_t = contract::DEFAULT_TIME_LIMIT, value_parser = contract::seconds)]
    time_limit: f64,
    /// Expansion limit.
    #[arg(long, value_name = "N")]
    max_expansions: Option<u64>,
    /// Keep improving the plan's cost (or length) until the time limit, as Fast Downward's
    /// `lama` does (lama search only). The plan then depends on the machine's speed.
    #[arg(long)]
    anytime: bool,
    /// Write the plan (IPC format) here.
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
    /// Print the outcome, the plan and the statistics as JSON instead of the plan text.
    #[arg(long)]
    json: bool,
}

/// Runs a `pddl` subcommand.
pub fn run(cmd: PddlCommand) -> Result<ExitCode, CliError> {
    match cmd {
        PddlCommand::Parse { files } => parse(&files),
        PddlCommand::Plan(args) => plan(&args),
        PddlCommand::Validate {
            domain,
            problem,
            plan,
        } => validate(&domain, &problem, &plan),
        PddlCommand::Bench(args) => run_bench(&args),
    }
}

/// Reads a PDDL file of any kind, printing what was repaired while reading on stderr.
fn read(path: &Path) -> Result<PddlFile, CliError> {
    let file = read_file(path)?;
    for w in file.warnings() {
        eprintln!("warning: {w}");
    }
    Ok(file)
}

/// Reads a domain file (and refuses other kinds).
pub fn load_domain(path: &Path) -> Result<migu_pddl::ast::Domain, CliError> {
    match read(path)? {
        PddlFile::Domain(d) => Ok(d),
        _ => Err(CliError::invalid(
            path.display(),
            "expected a domain file `(define (domain ...))`",
        )),
    }
}

/// Reads a problem file (and refuses other kinds).
pub fn load_problem(path: &Path) -> Result<migu_pddl::ast::Problem, CliError> {
    match read(path)? {
        PddlFile::Problem(p) => Ok(p),
        _ => Err(CliError::invalid(
            path.display(),
            "expected a problem file `(define (problem ...))`",
        )),
    }
}

/// A domain and a problem.
pub fn load_pair(
    domain: &Path,
    problem: &Path,
) -> Result<(migu_pddl::ast::Domain, migu_pddl::ast::Problem), CliError> {
    Ok((load_domain(domain)?, load_problem(problem)?))
}

/// The domain file of a problem laid out as in the IPC suites: `domain.pddl` beside it,
/// or `PREFIX-domain.pddl` / `domain_STEM.pddl` / `STEM-domain.pddl` per problem.
pub fn domain_for(problem: &Path) -> Option<PathBuf> {
    let dir = problem.parent().unwrap_or(Path::new("."));
    let stem = problem.file_stem()?.to_string_lossy().into_owned();
    let prefix = stem.split('-').next().unwrap_or(&stem).to_string();
    [
        "domain.pddl".to_string(),
        format!("{prefix}-domain.pddl"),
        format!("domain_{stem}.pddl"),
        format!("{stem}-domain.pddl"),
    ]
    .into_iter()
    .map(|n| dir.join(n))
    .find(|p| p.is_file() && p != problem)
}

fn parse(files: &[PathBuf]) -> Result<ExitCode, CliError> {
    let mut parsed = Vec::new();
    for f in files {
        parsed.push((f, read(f)?));
    }
    let given_domain = parsed.iter().rev().find_map(|(_, p)| match p {
        PddlFile::Domain(d) => Some(d.clone()),
        _ => None,
    });
    for (path, file) in &parsed {
        let line = match file {
            PddlFile::Domain(d) => {
                check::check_domain(d)?;
                format!(
                    "domain {}: {} types, {} constants, {} predicates, {} functions, {} actions, {} derived",
                    d.name,
                    d.types.len(),
                    d.constants.len(),
                    d.predicates.len(),
                    d.functions.len(),
                    d.actions.len(),
                    d.derived.len()
                )
            }
            PddlFile::Problem(p) => {
                let domain = match &given_domain {
                    Some(d) => Some(d.clone()),
                    None => domain_for(path).map(|d| load_domain(&d)).transpose()?,
                };
                let checked = match &domain {
                    Some(d) => {
                        check::check_problem(d, p)?;
                        format!(", checked against domain {}", d.name)
                    }
                    None => ", syntax only (no domain given)".to_string(),
                };
                format!(
                    "problem {} for domain {}: {} objects, {} initial facts{checked}",
                    p.name,
                    p.domain,
                    p.objects.len(),
                    p.init.len()
                )
            }
            PddlFile::Stream(s) => {
                if let Some(d) = &given_domain {
                    check::check_streams(d, s)?;
                }
                let tests = s.streams.iter().filter(|s| s.is_test()).count();
                format!(
                    "stream {}: {} streams ({} tests), {} functions, {} predicates, {} rules",
                    s.name,
                    s.streams.len(),
                    tests,
                    s.functions.len(),
                    s.predicates.len(),
                    s.rules.len()
                )
            }
        };
        super::output::emit(&format!("{}: {line}\n", path.display()));
    }
    Ok(ExitCode::SUCCESS)
}

/// The demo task `migu pddl plan` solves when no files are given; it ships in `domains/`.
const DEMO_DOMAIN: (&str, &str) = (
    "domains/classical/porters/domain.pddl",
    include_str!("../../domains/classical/porters/domain.pddl"),
);
const DEMO_PROBLEM: (&str, &str) = (
    "domains/classical/porters/p02.pddl",
    include_str!("../../domains/classical/porters/p02.pddl"),
);

fn plan(args: &PlanArgs) -> Result<ExitCode, CliError> {
    if args.anytime && args.search != Algorithm::Lama {
        return Err(CliError::Invalid {
            path: "--anytime".into(),
            message: "applies to the lama search only (it improves a first plan)".into(),
        });
    }
    let parse_start = std::time::Instant::now();
    let (domain, problem) = match (&args.domain, &args.problem) {
        (Some(d), Some(p)) => load_pair(d, p)?,
        _ => {
            eprintln!(
                "no files given: solving the built-in demo {} with {}",
                DEMO_PROBLEM.0, DEMO_DOMAIN.0
            );
            (
                migu_pddl::parse_domain(DEMO_DOMAIN.0, DEMO_DOMAIN.1)?,
                migu_pddl::parse_problem(DEMO_PROBLEM.0, DEMO_PROBLEM.1)?,
            )
        }
    };
    let cfg = SearchConfig {
        algorithm: args.search,
        time_limit: Some(Duration::from_secs_f64(args.time_limit)),
        max_expansions: args.max_expansions,
        anytime: args.anytime,
    };
    let parse_seconds = parse_start.elapsed().as_secs_f64();
    let solution = solve(&domain, &problem, &cfg)?;
    let s = &solution.statistics;
    if args.json {
        let mut value = serde_json::to_value(&solution)?;
        value["statistics"]["parse_seconds"] = serde_json::json!(parse_seconds);
        emit_json(&value)?;
    }
    let stats_line = format!(
        "facts {} (+{} derived), operators {}, axioms {}, expansions {}, evaluations {}, generated {}, parse {:.3}s, ground {:.3}s, search {:.3}s",
        s.facts,
        s.derived_facts,
        s.operators,
        s.axioms,
        s.search.expansions,
        s.search.evaluations,
        s.search.generated,
        parse_seconds,
        s.ground_seconds,
        s.search.search_seconds
    );
    match (&solution.outcome, &solution.plan) {
        (SearchOutcome::Plan { cost, .. }, Some(steps)) => {
            let unit = !steps.is_empty()
                && solution.cost() == Some(steps.len() as u64)
                && !uses_costs(&domain, &problem);
            let text = format_plan(steps, *cost, unit);
            if let Some(out) = &args.out {
                write_atomic(out, text.as_bytes())?;
            }
            if !args.json {
                super::output::emit(&text);
            }
            eprintln!("plan length {}, cost {cost}", steps.len());
            eprintln!("{stats_line}");
            Ok(ExitCode::SUCCESS)
        }
        (outcome, _) => {
            let why = match outcome {
                SearchOutcome::Unsolvable => {
                    "no plan exists: the reachable state space was searched completely"
                }
                SearchOutcome::TimeLimit => "no plan found: the time limit was reached",
                SearchOutcome::ExpansionLimit => "no plan found: the expansion limit was reached",
                SearchOutcome::Plan { .. } => "no plan",
            };
            eprintln!("{why}");
            eprintln!("{stats_line}");
            Ok(ExitCode::from(NO_RESULT))
        }
    }
}

fn uses_costs(domain: &migu_pddl::ast::Domain, problem: &migu_pddl::ast::Problem) -> bool {
    problem.metric.is_some() && domain.uses_total_cost()
}

fn validate(domain: &Path, problem: &Path, plan: &Path) -> Result<ExitCode, CliError> {
    let (d, p) = load_pair(domain, problem)?;
    let text = std::fs::read_to_string(plan).map_err(|e| CliError::read(plan, e))?;
    let steps = parse_plan(&plan.display().to_string(), &text)?;
    match migu_pddl::validate::validate(&d, &p, &steps)? {
        Ok(v) => {
            super::output::emit(&format!("valid: {} steps, cost {}\n", v.steps, v.cost));
            Ok(ExitCode::SUCCESS)
        }
        Err(why) => {
            super::output::emit(&format!("invalid: {why}\n"));
            Ok(ExitCode::from(NO_RESULT))
        }
    }
}

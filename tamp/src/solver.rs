//! The stream-based TAMP solver, after PDDLStream: a PDDL domain whose static facts come from
//! streams, solved by planning over optimistic stream outputs (adaptive) or over real ones
//! only (incremental).
//!
//! Test streams whose certified atom names all their inputs are *oracles*: the planner
//! assumes them true until they are evaluated (the planning domain reads them as "not known
//! to have failed"), which keeps the optimistic task small. Every other stream is
//! instantiated optimistically, one unique placeholder object per output, up to a growing
//! stream depth.

mod adaptive;
mod facts;
mod incremental;
mod logic;
mod optimistic;
mod session;
mod staged;

pub use facts::{Obj, Objects, Origin};
pub use logic::PredKind;

use crate::stream::{Object, Registry};
use migu_pddl::ast::{Domain, Problem};
use migu_pddl::stream::StreamFile;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Duration;

/// Which algorithm solves the task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverAlgorithm {
    /// Optimistic planning, stream plans, a queue of skeletons, learning from failures.
    #[default]
    Adaptive,
    /// Evaluate every stream instance up to a growing depth, plan on real facts.
    Incremental,
}

impl std::str::FromStr for SolverAlgorithm {
    type Err = crate::errors::UnknownChoice;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "adaptive" => Ok(SolverAlgorithm::Adaptive),
            "incremental" => Ok(SolverAlgorithm::Incremental),
            _ => Err(crate::errors::UnknownChoice {
                kind: "algorithm",
                given: s.to_string(),
                expected: "`adaptive` or `incremental`",
            }),
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub struct SolverConfig {
    /// Which algorithm.
    pub algorithm: SolverAlgorithm,
    /// Seed of every sampler.
    pub seed: u64,
    /// Wall-clock limit of the whole solve.
    pub time_limit: Duration,
    /// Deepest chain of streams the optimistic or incremental instantiation builds.
    pub max_depth: u32,
    /// Most optimistic stream instances per iteration.
    pub max_optimistic: usize,
    /// Skeleton attempts (stream-plan evaluations) after each search (adaptive). A count, not
    /// a time share, so the split between searching and sampling is the same on any machine.
    /// More suits expensive streams whose attempts often fail by chance (motion planning);
    /// fewer suits cheap streams, where extra attempts mostly retry skeletons anchored on bad
    /// values.
    pub attempts_per_search: usize,
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            algorithm: SolverAlgorithm::Adaptive,
            seed: 0,
            time_limit: Duration::from_secs(60),
            max_depth: 6,
            max_optimistic: 200_000,
            attempts_per_search: 8,
        }
    }
}

/// A TAMP task: a domain, its streams, a problem, and the values of the problem's objects
/// that have continuous values (initial poses and configurations, goal points).
pub struct TampProblem<V> {
    /// The domain.
    pub domain: Domain,
    /// The stream declarations.
    pub streams: StreamFile,
    /// The problem; its objects may be named in `values`.
    pub problem: Problem,
    /// Continuous values of problem objects, by object name (lower case).
    pub values: BTreeMap<String, V>,
    /// Subgoals to pass through in order before the problem's goal (solved one after the
    /// other by the adaptive algorithm; empty: the goal directly).
    pub stages: Vec<migu_pddl::ast::Condition>,
}

/// Counters of one solve.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SolverStatistics {
    /// Outer iterations.
    pub iterations: usize,
    /// Symbolic searches run.
    pub searches: usize,
    /// Skeletons (action plans with their stream plans) queued.
    pub skeletons: usize,
    /// Skeleton attempts (stream plan evaluations).
    pub attempts: usize,
    /// Calls per stream: (calls, calls that produced output or passed).
    pub evaluations: BTreeMap<String, (usize, usize)>,
    /// Seconds in symbolic search (grounding included).
    pub search_seconds: f64,
    /// Seconds in stream evaluation.
    pub sampling_seconds: f64,
    /// Real objects made by streams.
    pub values: usize,
}

/// A grounded action of the plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TampStep {
    /// The action.
    pub action: String,
    /// Its arguments, by object name.
    pub args: Vec<String>,
}

/// A solution: the plan, the value of every argument that has one, and statistics.
#[derive(Debug, Clone)]
pub struct TampSolution<V> {
    /// The actions in order.
    pub steps: Vec<TampStep>,
    /// Values of the plan's arguments, by name.
    pub values: BTreeMap<String, V>,
    /// The plan's cost by the problem's metric (or its length).
    pub cost: f64,
    /// Statistics.
    pub statistics: SolverStatistics,
}

impl<V> TampSolution<V> {
    /// The value of an argument.
    pub fn value(&self, name: &str) -> Option<&V> {
        self.values.get(name)
    }
}

/// Why no plan was found.
#[derive(Debug, Clone, Serialize)]
pub struct TampFailure {
    /// The reason, for a person.
    pub reason: String,
    /// Statistics until then.
    pub statistics: SolverStatistics,
}

/// A task that cannot be solved as given (bad domain, problem or streams).
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    /// The domain, problem or stream file is inconsistent.
    #[error(transparent)]
    Pddl(#[from] migu_pddl::PddlError),
    /// Streams and implementations do not match.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Bind(Vec<crate::stream::BindError>),
    /// Something the solver does not support.
    #[error("{0}")]
    Unsupported(String),
    /// A stream implementation was given an input it cannot use.
    #[error(transparent)]
    Stream(#[from] crate::stream::StreamError),
}

/// Prints a line of the solver's trace on stderr when `MIGU_TAMP_DEBUG` is set: each search
/// (task size, time, plan length) and each skeleton attempt with the item that failed.
pub(crate) fn trace(line: impl FnOnce() -> String) {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    if *ON.get_or_init(|| std::env::var_os("MIGU_TAMP_DEBUG").is_some()) {
        eprintln!("{}", line());
    }
}

/// How solving a well-formed task ended.
#[derive(Debug, Clone)]
pub enum Solved<V> {
    /// A plan.
    Plan(TampSolution<V>),
    /// No plan (proved, or none within the limits), with the reason.
    NoPlan(TampFailure),
}

impl<V> Solved<V> {
    /// The plan, or the failure.
    pub fn into_result(self) -> Result<TampSolution<V>, TampFailure> {
        match self {
            Solved::Plan(p) => Ok(p),
            Solved::NoPlan(f) => Err(f),
        }
    }
}

/// Solves a TAMP task. `Err` is a task that cannot be solved as given (bad domain, problem
/// or streams); a plan, or why there is none, is [`Solved`].
pub fn solve<V: Clone + 'static>(
    task: &TampProblem<V>,
    registry: &Registry<V>,
    config: &SolverConfig,
) -> Result<Solved<V>, SolverError> {
    let started = std::time::Instant::now();
    let mut direct = *config;
    let mut stage_failure = None;
    if config.algorithm == SolverAlgorithm::Adaptive && !task.stages.is_empty() {
        match staged::run(task, registry, config)? {
            Ok(plan) => return Ok(Solved::Plan(plan)),
            Err(failure) => {
                trace(|| format!("{}; solving the task directly", failure.reason));
                direct.time_limit = config.time_limit.saturating_sub(started.elapsed());
                stage_failure = Some(failure.reason);
            }
        }
    }
    let mut session = session::Session::new(task, registry, &direct)?;
    let outcome = match config.algorithm {
        SolverAlgorithm::Adaptive => adaptive::run(&mut session),
        SolverAlgorithm::Incremental => incremental::run(&mut session),
    };
    match session.stream_error.take() {
        Some(e) => Err(SolverError::Stream(e)),
        None => Ok(match outcome {
            Ok(p) => Solved::Plan(p),
            Err(mut f) => {
                if let Some(stage) = stage_failure {
                    f.reason = format!("{stage}; then, planned directly: {}", f.reason);
                }
                Solved::NoPlan(f)
            }
        }),
    }
}

/// The objects of a solution value map as streams see them.
pub fn object_of<V: Clone + 'static>(values: &BTreeMap<String, V>, name: &str) -> Object<V> {
    match values.get(name) {
        Some(v) => Object::Value(v.clone()),
        None => Object::Symbol(name.to_string()),
    }
}

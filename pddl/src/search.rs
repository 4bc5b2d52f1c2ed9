//! Heuristic search over ground tasks: lazy greedy best-first (FF with preferred
//! operators, or LAMA's FF + landmark-count alternation) and A* with h_max.

mod astar;
mod lazy;
mod registry;
mod successors;

pub use registry::StateRegistry;
pub use successors::SuccessorGenerator;

use crate::task::GroundTask;
use serde::Serialize;
use std::time::{Duration, Instant};

/// Which search to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Lazy greedy search alternating FF and landmark-count, both with preferred-operator
    /// queues, costs plus one in the heuristics (LAMA's first iteration). The default.
    #[default]
    Lama,
    /// Lazy greedy search with FF and preferred operators.
    LazyFf,
    /// A* with h_max: optimal plans.
    Astar,
}

/// A search name that is none of [`Algorithm`]'s.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown search `{0}`: expected `lama`, `lazy-ff` or `astar`")]
pub struct UnknownSearch(pub String);

impl std::str::FromStr for Algorithm {
    type Err = UnknownSearch;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "lama" => Ok(Algorithm::Lama),
            "lazy-ff" => Ok(Algorithm::LazyFf),
            "astar" => Ok(Algorithm::Astar),
            _ => Err(UnknownSearch(s.to_string())),
        }
    }
}

/// Search settings.
#[derive(Debug, Clone, Copy, Default)]
pub struct SearchConfig {
    /// Which algorithm.
    pub algorithm: Algorithm,
    /// Stop after this long.
    pub time_limit: Option<Duration>,
    /// Stop after this many expansions.
    pub max_expansions: Option<u64>,
    /// LAMA's anytime phase runs until the time limit (as Fast Downward's `lama` does),
    /// improving plan cost, or length when actions have no costs, instead of within an
    /// expansion budget of twice the first plan's. The plan then depends on the machine's
    /// speed; without it the same task always gives the same plan.
    pub anytime: bool,
}

/// How a search ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "kebab-case")]
pub enum SearchOutcome {
    /// A plan: operator indices into the task, in order.
    Plan {
        /// The operators.
        operators: Vec<u32>,
        /// Their total cost.
        cost: u64,
    },
    /// The whole reachable space was searched: no plan exists.
    Unsolvable,
    /// The time limit was hit.
    TimeLimit,
    /// The expansion limit was hit.
    ExpansionLimit,
}

/// Counters of one search.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SearchStatistics {
    /// States expanded.
    pub expansions: u64,
    /// Heuristic evaluations.
    pub evaluations: u64,
    /// Successors generated.
    pub generated: u64,
    /// States found to be dead ends.
    pub dead_ends: u64,
    /// Landmarks found (LAMA).
    pub landmarks: usize,
    /// Seconds spent searching.
    pub search_seconds: f64,
}

/// The clock and counters shared by the searches.
struct Limits {
    start: Instant,
    time_limit: Option<Duration>,
    max_expansions: Option<u64>,
}

impl Limits {
    fn new(cfg: &SearchConfig) -> Self {
        Limits {
            start: Instant::now(),
            time_limit: cfg.time_limit,
            max_expansions: cfg.max_expansions,
        }
    }

    /// A limit outcome, checked every 256 expansions for time.
    fn exceeded(&self, expansions: u64) -> Option<SearchOutcome> {
        if self.max_expansions.is_some_and(|m| expansions >= m) {
            return Some(SearchOutcome::ExpansionLimit);
        }
        if expansions % 256 == 0 && self.time_limit.is_some_and(|t| self.start.elapsed() >= t) {
            return Some(SearchOutcome::TimeLimit);
        }
        None
    }
}

/// Searches `task` for a plan.
pub fn search(task: &GroundTask, cfg: &SearchConfig) -> (SearchOutcome, SearchStatistics) {
    let limits = Limits::new(cfg);
    let (outcome, mut stats) = match cfg.algorithm {
        Algorithm::Lama => lama(task, &limits, cfg.anytime),
        Algorithm::LazyFf => lazy::search(task, lazy::LazyConfig::ff(), &limits),
        Algorithm::Astar => astar::search(task, &limits),
    };
    stats.search_seconds = limits.start.elapsed().as_secs_f64();
    (outcome, stats)
}

/// LAMA: a greedy first iteration for coverage; then, when actions have costs, lazy
/// weighted A* with w = 5, 3, 2, 1 on cost-aware heuristics, each pruned below the best
/// plan so far. The improving iterations share an expansion budget equal to the first
/// search's (so the call costs at most about twice the first plan), not the clock, so
/// the same task always gives the same plan. With `anytime` they run until the time limit,
/// improve plan length too when actions have no costs, and repeat w = 1 below each new
/// plan until none is cheaper.
fn lama(task: &GroundTask, limits: &Limits, anytime: bool) -> (SearchOutcome, SearchStatistics) {
    let (mut best, mut stats) = lazy::search(task, lazy::LazyConfig::lama(), limits);
    let SearchOutcome::Plan { cost, .. } = best else {
        return (best, stats);
    };
    if (!task.uses_costs && !anytime) || cost == 0 {
        return (best, stats);
    }
    let mut bound = cost;
    let first = stats.expansions;
    for w in [5, 3, 2].into_iter().chain(std::iter::repeat(1)) {
        let used = stats.expansions;
        let budget = if anytime {
            u64::MAX
        } else {
            (2 * first.max(500)).saturating_sub(used)
        };
        if budget == 0 {
            break;
        }
        let sub = Limits {
            start: limits.start,
            time_limit: limits.time_limit,
            max_expansions: Some(
                limits
                    .max_expansions
                    .map_or(budget, |m| m.saturating_sub(used).min(budget)),
            ),
        };
        let (outcome, s) = lazy::search(task, lazy::LazyConfig::lama_weighted(w, bound), &sub);
        stats.expansions += s.expansions;
        stats.evaluations += s.evaluations;
        stats.generated += s.generated;
        stats.dead_ends += s.dead_ends;
        match outcome {
            SearchOutcome::Plan { cost, .. } => {
                bound = cost;
                best = outcome;
                // Without the clock, one search at w = 1 ends the phase.
                if w == 1 && !anytime {
                    break;
                }
            }
            // The search below the bound is complete: the incumbent is optimal.
            SearchOutcome::Unsolvable => break,
            SearchOutcome::TimeLimit => break,
            // The shared budget is spent (checked above), or the caller's limit.
            SearchOutcome::ExpansionLimit => {
                if anytime || w == 1 {
                    break;
                }
            }
        }
    }
    (best, stats)
}

/// On closing `state`: the outcome when a limit is hit or the state is a goal (filling
/// `full` with its expansion either way); `None` to go on expanding it.
fn stop_at(
    task: &GroundTask,
    limits: &Limits,
    stats: &SearchStatistics,
    registry: &StateRegistry,
    parents: &[(u32, u32)],
    state: u32,
    full: &mut Vec<u64>,
) -> Option<SearchOutcome> {
    if let Some(o) = limits.exceeded(stats.expansions) {
        return Some(o);
    }
    task.expand(registry.get(state), full);
    if task.is_goal(full) {
        let operators = trace(parents, state);
        let cost = plan_cost(task, &operators);
        return Some(SearchOutcome::Plan { operators, cost });
    }
    None
}

/// Follows parent links from `state` back to the root, returning the operators in order.
fn trace(parents: &[(u32, u32)], mut state: u32) -> Vec<u32> {
    let mut ops = Vec::new();
    while parents[state as usize].1 != u32::MAX {
        let (p, op) = parents[state as usize];
        ops.push(op);
        state = p;
    }
    ops.reverse();
    ops
}

/// The total model cost of a sequence of operators.
pub fn plan_cost(task: &GroundTask, ops: &[u32]) -> u64 {
    ops.iter()
        .map(|&o| {
            u64::from(if task.uses_costs {
                task.operators[o as usize].cost
            } else {
                1
            })
        })
        .sum()
}

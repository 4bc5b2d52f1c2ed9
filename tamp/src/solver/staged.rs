//! Solving through stages: subgoals the plan passes through in order (a classical plan's
//! states, for a long task such as Hanoi's). Each stage is an adaptive solve of its own, from
//! the state the stage before ended in: a fresh session whose start holds the values that
//! state uses (where each object rests, the arm's configuration) with what streams certified
//! of them. A long task then costs a sequence of short searches instead of one over the whole
//! horizon, and one stage's failed tests and detours do not weigh on the next (a session
//! carried over proposes its old values again, and each failure sends it on a longer detour).
//!
//! A stage that fails sends the solve back, since what one stage leaves, an object parked
//! where no grasp reaches it again, may be what stops a later one: to the stage that last
//! moved an object the failed stage moves (that put it where it stands), solved again with
//! another seed; failing again, one stage further back each time, six times in all. Once
//! stages have been reached, one may take at most three times the slowest of them (and 5 s).
//!
//! Each stage's steps are validated from that stage's start by its session; the joined plan
//! is replayed against the scene by the caller, as any plan is.

use super::session::Session;
use super::{
    SolverConfig, SolverError, SolverStatistics, TampFailure, TampProblem, TampSolution, adaptive,
    trace,
};
use crate::stream::Registry;
use migu_pddl::ast::{Condition, InitItem};
use std::collections::BTreeSet;
use std::time::Instant;

/// Stages solved again, in all, when the one after them fails.
const MAX_BACKTRACKS: u64 = 6;

/// A stage's time once others were reached: this many times the slowest of them...
const SLOWEST_MULTIPLE: u32 = 3;

/// ...but never less than this.
const STAGE_FLOOR: std::time::Duration = std::time::Duration::from_secs(5);

/// Solves the stages and then the goal, each from where the last ended, each within half of
/// the time left (the other half kept for solving the task directly when a stage fails).
/// `Ok(Err)` says which stage failed and why.
pub fn run<V: Clone + 'static>(
    task: &TampProblem<V>,
    registry: &Registry<V>,
    config: &SolverConfig,
) -> Result<Result<TampSolution<V>, TampFailure>, SolverError> {
    let started = Instant::now();
    let goals: Vec<&Condition> = task
        .stages
        .iter()
        .chain(std::iter::once(&task.problem.goal))
        .collect();
    let mut problem = task.problem.clone();
    let mut values = task.values.clone();
    let mut joined = TampSolution {
        steps: Vec::new(),
        values: Default::default(),
        cost: 0.0,
        statistics: SolverStatistics::default(),
    };
    let mut counter = 0;
    // Where each stage started (its problem, values, names made, steps joined before it), to
    // go back to: a stage may leave things where the next cannot go on from (an object
    // parked where no grasp reaches it again), and solved again with another seed it
    // leaves them elsewhere.
    let mut starts: Vec<(migu_pddl::ast::Problem, _, usize, usize, f64)> = Vec::new();
    let moved = moved_per_stage(&task.problem.init, &goals);
    let mut slowest: Option<std::time::Duration> = None;
    let mut backtracks = 0;
    let mut fails_at: std::collections::BTreeMap<usize, usize> = Default::default();
    let mut k = 0;
    while k < goals.len() {
        let goal = goals[k];
        if starts.len() == k {
            starts.push((
                problem.clone(),
                values.clone(),
                counter,
                joined.steps.len(),
                joined.cost,
            ));
        }
        let left = config.time_limit.saturating_sub(started.elapsed());
        // Half the time left, not an equal share of it: most stages take a fraction of their
        // share and a hard one may need many (the direct solve after a failed stage, which
        // keeps the other half, seldom finds a long plan the stages did not). Once stages
        // have been reached, at most a multiple of the slowest: one that takes far longer
        // is stuck on what an earlier stage left, which going back repairs sooner.
        let stage_limit = match slowest {
            Some(t) => (left / 2).min((t * SLOWEST_MULTIPLE).max(STAGE_FLOOR)),
            None => left / 2,
        };
        let stage_started = Instant::now();
        let stage_config = SolverConfig {
            time_limit: stage_limit,
            seed: config.seed.wrapping_add(backtracks),
            ..*config
        };
        problem.goal = goal.clone();
        let stage = TampProblem {
            domain: task.domain.clone(),
            streams: task.streams.clone(),
            problem: problem.clone(),
            values: values.clone(),
            stages: Vec::new(),
        };
        let mut s = Session::new(&stage, registry, &stage_config)?;
        s.continue_names_after(counter);
        let outcome = adaptive::run(&mut s);
        if let Some(e) = s.stream_error.take() {
            return Err(SolverError::Stream(e));
        }
        let solution = match outcome {
            Ok(solution) => solution,
            Err(mut failure) => {
                trace(|| format!("stage {} of {}: failed", k + 1, goals.len()));
                if k > 0 && backtracks < MAX_BACKTRACKS {
                    // Solve again, with another seed, from where it began, the stage that
                    // put an object this one moves where it stands (or the stage before);
                    // failing again, one stage further back each time.
                    backtracks += 1;
                    let failed = fails_at.entry(k).or_insert(0);
                    *failed += 1;
                    let first = last_moved_before(&moved, k).unwrap_or(k - 1);
                    let to = first.saturating_sub(*failed - 1);
                    starts.truncate(to + 1);
                    k = to;
                    let (p, v, c, steps, cost) = starts[k].clone();
                    (problem, values, counter) = (p, v, c);
                    joined.steps.truncate(steps);
                    joined.cost = cost;
                    trace(|| format!("stage {}: solved again (seed + {backtracks})", k + 1));
                    continue;
                }
                failure.reason = format!(
                    "stage {} of {} failed: {}",
                    k + 1,
                    goals.len(),
                    failure.reason
                );
                return Ok(Err(failure));
            }
        };
        let took = stage_started.elapsed();
        slowest = Some(slowest.map_or(took, |t| t.max(took)));
        trace(|| {
            format!(
                "stage {} of {}: reached at {:.2} s in {} steps",
                k + 1,
                goals.len(),
                started.elapsed().as_secs_f64(),
                solution.steps.len()
            )
        });
        let Some(plan) = s.id_plan(&solution.steps) else {
            return Ok(Err(
                s.failure("a stage's plan names an object its session lacks")
            ));
        };
        s.advance(&plan);
        (problem, values) = s.state_problem();
        counter = s.names_made();
        add_statistics(&mut joined.statistics, &solution.statistics);
        joined.steps.extend(solution.steps);
        joined.values.extend(solution.values);
        joined.cost += solution.cost;
        k += 1;
    }
    Ok(Ok(joined))
}

/// A ground atom: predicate and arguments.
type GroundAtom = (String, Vec<String>);

/// The positive ground atoms a conjunctive condition requires.
fn required(c: &Condition) -> BTreeSet<GroundAtom> {
    match c {
        Condition::And(cs) => cs.iter().flat_map(required).collect(),
        Condition::Atom(a) => [(
            a.predicate.text.clone(),
            a.args.iter().map(|t| t.name().text.clone()).collect(),
        )]
        .into(),
        _ => BTreeSet::new(),
    }
}

/// The objects each stage moves: the first arguments of the atoms its goal requires that
/// the stage before did not, or for the first stage that the start does not hold (of the
/// predicates the start lists: a derived one, such as the domains' `On`, is not known there).
fn moved_per_stage(init: &[InitItem], goals: &[&Condition]) -> Vec<BTreeSet<String>> {
    let mut before: BTreeSet<GroundAtom> = init
        .iter()
        .filter_map(|i| match i {
            InitItem::Fact(a) => Some((
                a.predicate.text.clone(),
                a.args.iter().map(|t| t.name().text.clone()).collect(),
            )),
            _ => None,
        })
        .collect();
    let mut listed: Option<BTreeSet<String>> = Some(before.iter().map(|a| a.0.clone()).collect());
    goals
        .iter()
        .map(|g| {
            let now = required(g);
            let moved = now
                .difference(&before)
                .filter(|(p, _)| listed.as_ref().is_none_or(|l| l.contains(p)))
                .filter_map(|(_, args)| args.first().cloned())
                .collect();
            before = now;
            listed = None;
            moved
        })
        .collect()
}

/// The earliest of the stages before `k` that last moved each object stage `k` moves.
fn last_moved_before(moved: &[BTreeSet<String>], k: usize) -> Option<usize> {
    moved[k]
        .iter()
        .filter_map(|o| (0..k).rev().find(|&j| moved[j].contains(o)))
        .min()
}

/// Adds one stage's counters to the whole solve's.
fn add_statistics(total: &mut SolverStatistics, part: &SolverStatistics) {
    total.iterations += part.iterations;
    total.searches += part.searches;
    total.skeletons += part.skeletons;
    total.attempts += part.attempts;
    total.search_seconds += part.search_seconds;
    total.sampling_seconds += part.sampling_seconds;
    total.values += part.values;
    for (stream, (calls, produced)) in &part.evaluations {
        let e = total.evaluations.entry(stream.clone()).or_default();
        e.0 += calls;
        e.1 += produced;
    }
}

//! Solving through stages: subgoals the plan passes through in order (a classical plan's
//! states, for a long task such as Hanoi's). Each stage is an adaptive solve of its own, from
//! the state the stage before ended in: a fresh session whose start holds the values that
//! state uses (where each object rests, the arm's configuration) with what streams certified
//! of them. A long task then costs a sequence of short searches instead of one over the whole
//! horizon, and one stage's failed tests and detours do not weigh on the next (a session
//! carried over proposes its old values again, and each failure sends it on a longer detour).
//!
//! A stage that fails sends the solve back: the stage before is solved again with another
//! seed (failing again, the two before, and so on, three times in all), since what one stage
//! leaves, an object parked where no grasp reaches it again, may be what stops the next.
//!
//! Each stage's steps are validated from that stage's start by its session; the joined plan
//! is replayed against the scene by the caller, as any plan is.

use super::session::Session;
use super::{
    SolverConfig, SolverError, SolverStatistics, TampFailure, TampProblem, TampSolution, adaptive,
    trace,
};
use crate::stream::Registry;
use migu_pddl::ast::Condition;
use std::time::Instant;

/// Stages solved again, in all, when the one after them fails.
const MAX_BACKTRACKS: u64 = 3;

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
        // keeps the other half, seldom finds a long plan the stages did not).
        let stage_config = SolverConfig {
            time_limit: left / 2,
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
                    // Solve the stage before again, with another seed, from where it began;
                    // failing again, the two before, and so on (what is in the way may have
                    // been put there earlier).
                    backtracks += 1;
                    let failed = fails_at.entry(k).or_insert(0);
                    *failed += 1;
                    let back = (*failed).min(k);
                    starts.truncate(k + 1 - back);
                    k -= back;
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

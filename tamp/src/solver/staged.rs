//! Solving through stages: subgoals the plan passes through in order (a classical plan's
//! states, for a long task such as Hanoi's). Each stage is an adaptive solve of its own, from
//! the state the stage before ended in: a fresh session whose start holds the values that
//! state uses (where each object rests, the arm's configuration) with what streams certified
//! of them. A long task then costs a sequence of short searches instead of one over the whole
//! horizon, and one stage's failed tests and detours do not weigh on the next (a session
//! carried over proposes its old values again, and each failure sends it on a longer detour).
//!
//! A stage that fails sends the solve back, since what one stage leaves, an object parked
//! where no grasp reaches it again, or a tower's foot where the arm cannot reach its top, may
//! be what stops a later one: to the earliest stage that last moved an object the failed
//! stage moves or puts something on (that put it where it stands: what a reached stage
//! moved is read from the facts its actions change), solved again with another seed; failing again, one stage further back each time, six times in all. Once
//! stages have been reached, one may take at most three times their median (and 5 s).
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

/// A stage's time once others were reached: this many times their median...
const MEDIAN_MULTIPLE: u32 = 3;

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
    let (_, under) = moved_per_stage(&task.problem.init, &goals);
    // The objects each reached stage moved: those whose fluent facts (what actions change,
    // such as where an object stands) differ between its start and its end.
    let mut moved_by: Vec<BTreeSet<String>> = Vec::new();
    let mut fluents = BTreeSet::new();
    for a in &task.domain.actions {
        a.effect.for_each_literal(&mut |_, atom| {
            fluents.insert(atom.predicate.text.clone());
        });
    }
    let movable: BTreeSet<String> = goals
        .iter()
        .flat_map(|g| newly_required(g, &BTreeSet::new()))
        .filter_map(|(_, args)| (args.len() == 2).then(|| args[0].clone()))
        .collect();
    let mut took_each: Vec<std::time::Duration> = Vec::new();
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
        // have been reached, at most a multiple of their median (the first pays for caches
        // the others share, so not of the slowest): one that takes far longer
        // is stuck on what an earlier stage left, which going back repairs sooner.
        let stage_limit = match median(&took_each) {
            Some(t) => (left / 2).min((t * MEDIAN_MULTIPLE).max(STAGE_FLOOR)),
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
                    // put an object this one moves, or one it builds on, where it stands (or
                    // the stage before); failing again, one stage further back each time.
                    backtracks += 1;
                    let failed = fails_at.entry(k).or_insert(0);
                    *failed += 1;
                    let first =
                        last_moved_before(&moved_by, &movable, &under[k], k).unwrap_or(k - 1);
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
        took_each.push(took);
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
        let (before, after) = (
            fluent_facts(&starts[k].0.init, &fluents),
            fluent_facts(&problem.init, &fluents),
        );
        moved_by.truncate(k);
        moved_by.push(
            before
                .symmetric_difference(&after)
                .filter_map(|(_, args)| args.first().filter(|o| movable.contains(*o)).cloned())
                .collect(),
        );
        counter = s.names_made();
        add_statistics(&mut joined.statistics, &solution.statistics);
        joined.steps.extend(solution.steps);
        joined.values.extend(solution.values);
        joined.cost += solution.cost;
        k += 1;
    }
    Ok(Ok(joined))
}

/// The median of some durations (the upper of the middle two), `None` for none.
fn median(of: &[std::time::Duration]) -> Option<std::time::Duration> {
    let mut sorted = of.to_vec();
    sorted.sort();
    sorted.get(sorted.len() / 2).copied()
}

/// A ground atom: predicate and arguments.
type GroundAtom = (String, Vec<String>);

/// The positive ground atoms a condition requires that `before` does not hold: of a
/// disjunction, the disjunct that needs the fewest (the one a plan from `before` makes true).
fn newly_required(c: &Condition, before: &BTreeSet<GroundAtom>) -> BTreeSet<GroundAtom> {
    match c {
        Condition::And(cs) => cs.iter().flat_map(|c| newly_required(c, before)).collect(),
        Condition::Or(cs) => cs
            .iter()
            .map(|c| newly_required(c, before))
            .min_by_key(|atoms| atoms.len())
            .unwrap_or_default(),
        Condition::Atom(a) => {
            let atom = a.fact();
            if before.contains(&atom) {
                BTreeSet::new()
            } else {
                [atom].into()
            }
        }
        _ => BTreeSet::new(),
    }
}

/// What each stage moves and stands on: the objects it moves (the first arguments of the
/// atoms its goal requires that the stage before left otherwise, or for the first stage that
/// the start does not hold, of the predicates the start lists: a derived one, such as the
/// domains' `On`, is not known there), and those with the objects below them (the second
/// arguments of the atoms that hold where it ends, followed down).
fn moved_per_stage(
    init: &[InitItem],
    goals: &[&Condition],
) -> (Vec<BTreeSet<String>>, Vec<BTreeSet<String>>) {
    let mut before: BTreeSet<GroundAtom> = init
        .iter()
        .filter_map(|i| match i {
            InitItem::Fact(a) => Some(a.fact()),
            _ => None,
        })
        .collect();
    let listed: BTreeSet<String> = before.iter().map(|a| a.0.clone()).collect();
    let mut moved_in = Vec::new();
    let mut under = Vec::new();
    for (k, g) in goals.iter().enumerate() {
        let new: BTreeSet<GroundAtom> = newly_required(g, &before)
            .into_iter()
            .filter(|(p, _)| k > 0 || listed.contains(p))
            .collect();
        let moved: BTreeSet<String> = new
            .iter()
            .filter_map(|(_, args)| args.first().cloned())
            .collect();
        // What the moved objects stood on before no longer holds.
        before.retain(|(_, args)| args.first().is_none_or(|o| !moved.contains(o)));
        before.extend(newly_required(g, &before));
        let mut below = moved.clone();
        let mut frontier: Vec<String> = moved.iter().cloned().collect();
        while let Some(o) = frontier.pop() {
            for (_, args) in &before {
                if let [x, y] = args.as_slice()
                    && x == &o
                    && below.insert(y.clone())
                {
                    frontier.push(y.clone());
                }
            }
        }
        moved_in.push(moved);
        under.push(below);
    }
    (moved_in, under)
}

/// The earliest of the stages before `k` that last moved each of `objects` that rests on
/// something (`movable`) and was moved at all.
fn last_moved_before(
    moved: &[BTreeSet<String>],
    movable: &BTreeSet<String>,
    objects: &BTreeSet<String>,
    k: usize,
) -> Option<usize> {
    objects
        .iter()
        .filter(|o| movable.contains(*o))
        .filter_map(|o| {
            (0..k.min(moved.len()))
                .rev()
                .find(|&j| moved[j].contains(o))
        })
        .min()
}

/// The facts of an `:init` of the given predicates.
fn fluent_facts(init: &[InitItem], fluents: &BTreeSet<String>) -> BTreeSet<GroundAtom> {
    init.iter()
        .filter_map(|i| match i {
            InitItem::Fact(a) if fluents.contains(&a.predicate.text) => Some(a.fact()),
            _ => None,
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    fn goals(texts: &[&str]) -> (Vec<InitItem>, Vec<Condition>) {
        let problem = |goal: &str| {
            migu_pddl::parse_problem(
                "p.pddl",
                &format!(
                    "(define (problem p) (:domain d) (:objects b g r bt gt table tray)
                       (:init (on b bt) (on g table) (on r tray)) (:goal {goal}))"
                ),
            )
            .unwrap()
        };
        let init = problem("(and)").init;
        (init, texts.iter().map(|g| problem(g).goal).collect())
    }

    fn set(names: &[&str]) -> BTreeSet<String> {
        names.iter().map(|n| n.to_string()).collect()
    }

    #[test]
    fn a_failed_put_back_goes_back_to_the_stage_that_parked_the_object() {
        // b is parked, g goes where b stood, r is moved, then b is put on g.
        let (init, gs) = goals(&[
            "(and (on b table) (on g table) (on r tray))",
            "(and (on b table) (on g bt) (on r tray))",
            "(and (on b table) (on g bt) (on r table))",
            "(or (and (on b g) (on g bt) (on r tray)) (and (on b g) (on g bt) (on r table)))",
        ]);
        let refs: Vec<&Condition> = gs.iter().collect();
        let (moved, under) = moved_per_stage(&init, &refs);
        assert_eq!(moved, [set(&["b"]), set(&["g"]), set(&["r"]), set(&["b"])]);
        // The last stage builds on g, which stands on bt.
        assert_eq!(under[3], set(&["b", "g", "bt"]));
        let movable = set(&["b", "g", "r"]);
        // b was parked by the first stage and g moved by the second: back to the first.
        assert_eq!(last_moved_before(&moved, &movable, &under[3], 3), Some(0));
        // r alone was last moved by the stage before.
        assert_eq!(
            last_moved_before(&moved, &movable, &set(&["r"]), 3),
            Some(2)
        );
        assert_eq!(last_moved_before(&moved, &movable, &set(&["bt"]), 3), None);
    }
}

//! The incremental algorithm, the simple baseline: evaluate every stream instance whose
//! inputs are real up to a growing depth, plan on real facts, repeat. Tests are evaluated
//! for the atoms a candidate plan relies on, then the plan is re-planned if one failed.

use super::facts::{FactBase, Obj, join};
use super::logic::Need;
use super::session::Session;
use super::{TampFailure, TampSolution};

/// Runs the incremental algorithm until a plan, exhaustion, or the time limit.
pub fn run<V: Clone + 'static>(s: &mut Session<'_, V>) -> Result<TampSolution<V>, TampFailure> {
    let mut depth = 1;
    let empty = FactBase::default();
    loop {
        if s.out_of_time() {
            return Err(s.failure("no plan within the time limit"));
        }
        s.stats.iterations += 1;
        if let Some(plan) = s.search(None, None) {
            let Some(needs) = s.replay(&plan, Some(&empty)) else {
                return Err(s.failure("internal: a symbolic plan does not replay"));
            };
            let mut all_pass = true;
            for placed in needs {
                if let Need::Test(f) = placed.need
                    && !s.test(&f)
                {
                    all_pass = false;
                    break;
                }
            }
            if !all_pass {
                continue; // re-plan with the failed test known
            }
            if let Ok(sol) = s.finish(&plan) {
                return Ok(sol);
            }
        }
        let produced = evaluate_all(s, depth);
        if !produced {
            let exhausted = s.instances.iter().all(|i| i.exhausted);
            if depth >= s.config.max_depth && exhausted {
                return Err(s.failure("no plan: every stream instance is exhausted"));
            }
        }
        depth = (depth + 1).min(s.config.max_depth);
    }
}

/// Calls every non-exhausted instance with real inputs at most `depth` deep once; true when
/// anything new was produced.
fn evaluate_all<V: Clone + 'static>(s: &mut Session<'_, V>, depth: u32) -> bool {
    for st in 0..s.streams.len() {
        let bindings = join(&s.streams[st].domain, &[&s.real], s.streams[st].inputs);
        // Incremental has no plan state: fluent streams read the initial state.
        let fluents = s.fluents_for(st, &s.init_state);
        for b in bindings {
            let Some(inputs) = b.into_iter().collect::<Option<Vec<Obj>>>() else {
                continue;
            };
            let level = 1 + inputs
                .iter()
                .map(|&o| s.objects.level(o).depth)
                .max()
                .unwrap_or(0);
            if level <= depth {
                s.instance(st, inputs, fluents.clone());
            }
        }
    }
    let mut produced = false;
    for i in 0..s.instances.len() {
        if s.out_of_time() {
            break;
        }
        if !s.instances[i].exhausted {
            produced |= !s.call(i).is_empty();
        }
    }
    produced
}

//! The adaptive algorithm: plan with optimistic stream outputs, read off the stream plan the
//! action plan relies on, queue it as a skeleton, and share the iterations between searching
//! for new skeletons and re-evaluating queued ones. Instances evaluated in an attempt are
//! disabled for optimistic use until the search fails without them, so the planner looks for
//! another way (a different region, moving a blocker) before it resamples the same one.

use super::facts::{FactBase, Obj, Origin};
use super::logic::Need;
use super::session::{IdPlan, Optimistic, PlacedNeed, Session};
use super::{TampFailure, TampSolution};
use rustc_hash::{FxHashMap, FxHashSet};

/// An object of a skeleton: real, or a placeholder bound when its stream is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Term {
    Real(Obj),
    Local(usize),
}

#[derive(Debug, Clone)]
enum Item {
    Generate {
        stream: usize,
        inputs: Vec<Term>,
        outputs: Vec<usize>,
        fluents: Vec<(u32, Vec<Term>)>,
    },
    Test {
        pred: u32,
        args: Vec<Term>,
    },
}

#[derive(Debug, Clone)]
struct Skeleton {
    id: usize,
    plan: Vec<(usize, Vec<Term>)>,
    items: Vec<Item>,
    locals: usize,
    attempts: u32,
    key: String,
}

enum Attempt<V> {
    Solved(TampSolution<V>),
    Failed { dead: bool },
}

/// Runs the adaptive algorithm until a plan, a proof that none exists, or the time limit.
pub fn run<V: Clone + 'static>(s: &mut Session<'_, V>) -> Result<TampSolution<V>, TampFailure> {
    let mut depth = 1;
    let mut queue: Vec<Skeleton> = Vec::new();
    let mut live: FxHashSet<String> = FxHashSet::default();
    loop {
        if s.out_of_time() {
            return Err(s.failure("no plan within the time limit"));
        }
        s.stats.iterations += 1;
        let mut progressed = false;
        let opt = s.optimistic(depth);
        match s.search(Some(&opt.facts)) {
            Some(plan) => match s.replay(&plan, Some(&opt.facts)) {
                Some(needs) if needs.is_empty() => {
                    if let Ok(sol) = s.finish(&plan) {
                        return Ok(sol);
                    }
                }
                Some(needs) => {
                    let sk = skeleton(s, &plan, &needs, &opt, s.stats.skeletons);
                    if live.insert(sk.key.clone()) {
                        s.stats.skeletons += 1;
                        queue.push(sk);
                        progressed = true;
                    }
                }
                None => {}
            },
            None => {
                if s.instances.iter().any(|i| i.disabled) {
                    s.reset();
                    progressed = true;
                } else if depth < s.config.max_depth {
                    depth += 1;
                    progressed = true;
                } else if queue.is_empty() {
                    s.objects.clear_optimistic();
                    return Err(s.failure(
                        "no symbolic plan exists, even with optimistic values for every stream",
                    ));
                }
            }
        }
        s.objects.clear_optimistic();
        // Sample: the skeleton tried least often (oldest first among equals), a fixed number
        // of attempts per search so the split does not depend on the clock.
        for _ in 0..s.config.attempts_per_search {
            let Some(ix) = (0..queue.len()).min_by_key(|&i| (queue[i].attempts, queue[i].id))
            else {
                break;
            };
            let mut sk = queue.remove(ix);
            live.remove(&sk.key);
            s.stats.attempts += 1;
            super::trace(|| {
                let plan: Vec<String> = sk
                    .plan
                    .iter()
                    .map(|(a, args)| format!("{}{:?}", s.task.domain.actions[*a].name, args))
                    .collect();
                format!(
                    "attempt #{} (tried {}): {}",
                    sk.id,
                    sk.attempts,
                    plan.join(" ")
                )
            });
            match attempt(s, &sk) {
                Attempt::Solved(sol) => return Ok(sol),
                Attempt::Failed { dead } => {
                    if !dead {
                        sk.attempts += 1;
                        live.insert(sk.key.clone());
                        queue.push(sk);
                    }
                }
            }
            progressed = true;
        }
        if !progressed {
            return Err(s.failure("no plan: every skeleton failed and no new one exists"));
        }
    }
}

/// The skeleton of an optimistic plan: its actions over placeholders and the stream
/// instances and tests that certify what it uses, ordered so inputs come first and cheap
/// tests on known values come early.
fn skeleton<V: Clone + 'static>(
    s: &Session<'_, V>,
    plan: &IdPlan,
    needs: &[PlacedNeed],
    opt: &Optimistic,
    id: usize,
) -> Skeleton {
    let mut locals: FxHashMap<Obj, usize> = FxHashMap::default();
    let mut term = |o: Obj| -> Term {
        if s.objects.is_optimistic(o) {
            let n = locals.len();
            Term::Local(*locals.entry(o).or_insert(n))
        } else {
            Term::Real(o)
        }
    };
    // (sort key, insertion order, item)
    let mut items: Vec<(u32, usize, Item)> = Vec::new();
    let mut added: FxHashSet<usize> = FxHashSet::default();
    let mut tests: FxHashSet<(u32, Vec<Obj>)> = FxHashSet::default();
    let level = |args: &[Obj]| args.iter().map(|&o| s.objects.level(o)).max().unwrap_or(0);

    fn add<V: Clone + 'static>(
        s: &Session<'_, V>,
        opt: &Optimistic,
        k: usize,
        state: &FactBase,
        added: &mut FxHashSet<usize>,
        order: &mut Vec<(usize, FactBase)>,
    ) {
        if !added.insert(k) {
            return;
        }
        for &i in &opt.instances[k].inputs {
            if let Origin::Optimistic { instance, .. } = s.objects.origin(i) {
                add(s, opt, *instance, state, added, order);
            }
        }
        order.push((k, state.clone()));
    }

    let mut order: Vec<(usize, FactBase)> = Vec::new();
    let mut test_items: Vec<(u32, Vec<Obj>)> = Vec::new();
    for placed in needs {
        match &placed.need {
            Need::Fact(f) => {
                if let Some(&k) = opt.producer.get(f) {
                    add(s, opt, k, &placed.state, &mut added, &mut order);
                }
            }
            Need::Test(f) => {
                for &a in &f.1 {
                    if let Origin::Optimistic { instance, .. } = s.objects.origin(a) {
                        add(s, opt, *instance, &placed.state, &mut added, &mut order);
                    }
                }
                if tests.insert(f.clone()) {
                    test_items.push(f.clone());
                }
            }
        }
    }
    for (k, state) in order {
        let inst = &opt.instances[k];
        let fluents = s
            .fluents_for(inst.stream, &state)
            .into_iter()
            .map(|(p, a)| (p, a.into_iter().map(&mut term).collect()))
            .collect();
        let item = Item::Generate {
            stream: inst.stream,
            inputs: inst.inputs.iter().map(|&o| term(o)).collect(),
            outputs: inst
                .outputs
                .iter()
                .map(|&o| match term(o) {
                    Term::Local(l) => l,
                    Term::Real(_) => usize::MAX,
                })
                .collect(),
            fluents,
        };
        let n = items.len();
        items.push((2 * level(&inst.inputs) + 2, n, item));
    }
    for (pred, args) in test_items {
        let n = items.len();
        let key = 2 * level(&args) + 1;
        items.push((
            key,
            n,
            Item::Test {
                pred,
                args: args.iter().map(|&o| term(o)).collect(),
            },
        ));
    }
    items.sort_by_key(|(k, n, _)| (*k, *n));
    let plan: Vec<(usize, Vec<Term>)> = plan
        .iter()
        .map(|(a, args)| (*a, args.iter().map(|&o| term(o)).collect()))
        .collect();
    let key = format!("{plan:?}");
    Skeleton {
        id,
        plan,
        items: items.into_iter().map(|(_, _, i)| i).collect(),
        locals: locals.len(),
        attempts: 0,
        key,
    }
}

/// Evaluates a skeleton's stream plan once, binding each placeholder to a fresh output.
/// When a test fails on a value sampled in this attempt, the generator that made it is asked
/// again (up to [`RESAMPLES`] times) before the attempt gives up: cheap local backtracking that
/// keeps good values already bound (a tight placement next to a placed block).
fn attempt<V: Clone + 'static>(s: &mut Session<'_, V>, sk: &Skeleton) -> Attempt<V> {
    let mut bound: Vec<Option<Obj>> = vec![None; sk.locals];
    let map = |t: &Term, bound: &[Option<Obj>]| match *t {
        Term::Real(o) => Some(o),
        Term::Local(l) => bound[l],
    };
    let fixed = |ts: &[Term]| ts.iter().all(|t| matches!(t, Term::Real(_)));
    // Which item bound each local, and how often each item was re-asked in this attempt.
    let mut producer: Vec<usize> = vec![usize::MAX; sk.locals];
    let mut retries = vec![0usize; sk.items.len()];
    let mut k = 0;
    while k < sk.items.len() {
        let failed_locals: Vec<usize> = match &sk.items[k] {
            Item::Generate {
                stream,
                inputs,
                outputs,
                fluents,
            } => {
                let real_inputs = inputs
                    .iter()
                    .map(|t| map(t, &bound))
                    .collect::<Option<Vec<_>>>();
                let real_fluents = fluents
                    .iter()
                    .map(|(p, a)| {
                        a.iter()
                            .map(|t| map(t, &bound))
                            .collect::<Option<Vec<_>>>()
                            .map(|a| (*p, a))
                    })
                    .collect::<Option<Vec<_>>>();
                let (Some(real_inputs), Some(mut real_fluents)) = (real_inputs, real_fluents)
                else {
                    return Attempt::Failed { dead: false };
                };
                real_fluents.sort();
                let i = s.instance(*stream, real_inputs, real_fluents);
                s.instances[i].disabled = true;
                let fresh = s.call(i).into_iter().next();
                let inst = &s.instances[i];
                let tuple = fresh.or_else(|| {
                    (inst.exhausted && !inst.produced.is_empty()).then(|| {
                        inst.produced[(sk.attempts as usize + retries[k]) % inst.produced.len()]
                            .clone()
                    })
                });
                match tuple {
                    Some(tuple) => {
                        for (&l, o) in outputs.iter().zip(tuple) {
                            if l != usize::MAX {
                                bound[l] = Some(o);
                                producer[l] = k;
                            }
                        }
                        Vec::new()
                    }
                    None if inst.exhausted && fixed(inputs) && fluents.is_empty() => {
                        super::trace(|| format!("   item {k} failed for good"));
                        return Attempt::Failed { dead: true };
                    }
                    None => local_terms(inputs),
                }
            }
            Item::Test { pred, args } => {
                let Some(real) = args
                    .iter()
                    .map(|t| map(t, &bound))
                    .collect::<Option<Vec<_>>>()
                else {
                    return Attempt::Failed { dead: false };
                };
                if s.test(&(*pred, real)) {
                    Vec::new()
                } else if fixed(args) {
                    super::trace(|| format!("   test {k} failed for good"));
                    return Attempt::Failed { dead: true };
                } else {
                    local_terms(args)
                }
            }
        };
        if failed_locals.is_empty() {
            k += 1;
            continue;
        }
        super::trace(|| {
            let what = match &sk.items[k] {
                Item::Generate { stream, .. } => s.streams[*stream].name.clone(),
                Item::Test { pred, .. } => s.preds.name(*pred).to_string(),
            };
            format!("   item {k} ({what}) failed")
        });
        // Backtrack to the latest item that bound one of the failing values and may be re-asked.
        let back = failed_locals
            .iter()
            .map(|&l| producer[l])
            .filter(|&j| j != usize::MAX && retries[j] < RESAMPLES)
            .max();
        let Some(j) = back else {
            return Attempt::Failed { dead: false };
        };
        retries[j] += 1;
        for l in 0..sk.locals {
            if producer[l] != usize::MAX && producer[l] >= j {
                bound[l] = None;
                producer[l] = usize::MAX;
            }
        }
        k = j;
    }
    let plan: Option<IdPlan> = sk
        .plan
        .iter()
        .map(|(a, args)| {
            args.iter()
                .map(|t| map(t, &bound))
                .collect::<Option<Vec<_>>>()
                .map(|b| (*a, b))
        })
        .collect();
    match plan.map(|p| s.finish(&p)) {
        Some(Ok(sol)) => Attempt::Solved(sol),
        Some(Err(why)) => {
            super::trace(|| format!("   bound plan rejected: {why}"));
            Attempt::Failed { dead: false }
        }
        None => Attempt::Failed { dead: false },
    }
}

/// Times a generator is re-asked within one attempt when a value it made fails a test.
const RESAMPLES: usize = 2;

fn local_terms(ts: &[Term]) -> Vec<usize> {
    ts.iter()
        .filter_map(|t| match t {
            Term::Local(l) => Some(*l),
            Term::Real(_) => None,
        })
        .collect()
}

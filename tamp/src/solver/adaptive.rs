//! The adaptive algorithm: plan with optimistic stream outputs, read off the stream plan the
//! action plan relies on, queue it as a skeleton, and share the iterations between searching
//! for new skeletons and re-evaluating queued ones. Instances evaluated in an attempt are
//! disabled for optimistic use until the search fails without them, so the planner looks for
//! another way (a different region, moving a blocker) before it resamples the same one.

use super::facts::{FactBase, Obj, Origin};
use super::logic::Need;
use super::optimistic::Optimistic;
use super::session::{IdPlan, PlacedNeed, Session};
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
    binding: Binding,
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
    // Searches in a row that queued no new skeleton.
    let mut futile: u32 = 0;
    loop {
        if s.out_of_time() {
            return Err(s.failure("no plan within the time limit"));
        }
        s.stats.iterations += 1;
        let mut progressed = false;
        let mut queued = false;
        let mut opt = s.optimistic(depth);
        // With instances disabled, the search only probes for another way; failing to find
        // one leads to a reset, not to a verdict, so it need not be exhaustive.
        let probing = s.instances.iter().any(|i| i.disabled);
        // Below the deepest level, a search that finds nothing leads one level deeper, where
        // every plan of this level still is: it need not be exhaustive either. Proving a
        // shallow level empty can take longer than the whole time limit (a blocks tower the
        // level cannot build, over thousands of optimistic poses).
        let shallow =
            (depth < s.config.max_depth).then(|| SHALLOW_EXPANSIONS << (2 * (depth - 1)).min(16));
        let budget = if probing {
            Some(PROBE_EXPANSIONS)
        } else {
            shallow
        };
        match s.search(Some(&mut opt), budget) {
            Some(plan) => match s.replay(&plan, Some(&opt.facts)) {
                Some(needs) if needs.is_empty() => {
                    if let Ok(sol) = s.finish(&plan) {
                        return Ok(sol);
                    }
                }
                Some(needs) => {
                    let sk = skeleton(s, &plan, &needs, &opt, s.stats.skeletons);
                    let new = live.insert(sk.key.clone());
                    super::trace(|| {
                        let steps: Vec<String> = plan
                            .iter()
                            .map(|(a, args)| {
                                let args: Vec<&str> =
                                    args.iter().map(|&o| s.objects.name(o)).collect();
                                format!("({} {})", s.task.domain.actions[*a].name, args.join(" "))
                            })
                            .collect();
                        let what = if new { "queued" } else { "already queued" };
                        format!("   {what}: {}", steps.join(" "))
                    });
                    if new {
                        futile = 0;
                        queued = true;
                        s.stats.skeletons += 1;
                        queue.push(sk);
                        progressed = true;
                    }
                }
                None => {}
            },
            None => {
                if s.instances.iter().any(|i| i.disabled) {
                    // The probe found no other way: search again with every instance, before
                    // attempts disable some and make the next search a probe again.
                    s.reset();
                    s.objects.clear_optimistic();
                    continue;
                } else if depth < s.config.max_depth || opt.deferred {
                    // Past the deepest chain, the depth bounds complexity alone: instances
                    // called often wait until nothing simpler is left.
                    depth += 1;
                    progressed = true;
                } else if queue.is_empty() {
                    s.objects.clear_optimistic();
                    if opt.truncated {
                        return Err(s.failure(
                            "no plan among the optimistic instances the budget holds \
                             (max_optimistic reached; not a proof that none exists)",
                        ));
                    }
                    let spent = s.instances.iter().filter(|i| i.spent).count();
                    if spent > 0 {
                        return Err(s.failure(&format!(
                            "no symbolic plan with the values the streams gave before {spent} \
                             stream instances used their budgets (IK calls, motion attempts): \
                             not a proof that none exists"
                        )));
                    }
                    return Err(s.failure(
                        "no symbolic plan exists, even with optimistic values for every stream",
                    ));
                }
            }
        }
        s.objects.clear_optimistic();
        if !queued {
            futile += 1;
        }
        // Sample: the skeleton tried least often (oldest first among equals), a number of
        // attempts per search that doubles while searches bring nothing new (up to 16 times).
        let attempts = s.config.attempts_per_search << futile.min(4);
        for _ in 0..attempts {
            if s.out_of_time() {
                break;
            }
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
                    .map(|(a, args)| {
                        let args: Vec<String> = args
                            .iter()
                            .map(|t| match t {
                                Term::Real(o) => s.objects.name(*o).to_string(),
                                Term::Local(l) => format!("#{l}"),
                            })
                            .collect();
                        format!("({} {})", s.task.domain.actions[*a].name, args.join(" "))
                    })
                    .collect();
                format!(
                    "attempt #{} (tried {}): {}",
                    sk.id,
                    sk.attempts,
                    plan.join(" ")
                )
            });
            match attempt(s, &mut sk) {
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
/// instances and tests that certify what it uses, in plan order, depth first (see
/// [`dependency_order`]).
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
    let mut items: Vec<Item> = Vec::new();
    let mut added: FxHashSet<usize> = FxHashSet::default();
    let mut tests: FxHashSet<(u32, Vec<Obj>)> = FxHashSet::default();

    // Which instance makes each placeholder. Shared placeholders have several makers; a
    // needed fact with a single maker pins its outputs, so the skeleton binds the pose that
    // rests on the pose the plan uses, not another one.
    let mut maker: FxHashMap<Obj, usize> = FxHashMap::default();
    for placed in needs {
        if let Need::Fact(f) = &placed.need
            && let Some([k]) = opt.producers.get(f).map(Vec::as_slice)
        {
            for &o in &opt.instances[*k].outputs {
                maker.entry(o).or_insert(*k);
            }
        }
    }

    fn add<V: Clone + 'static>(
        s: &Session<'_, V>,
        opt: &Optimistic,
        k: usize,
        state: &FactBase,
        maker: &mut FxHashMap<Obj, usize>,
        added: &mut FxHashSet<usize>,
        order: &mut Vec<(usize, FactBase)>,
    ) {
        if !added.insert(k) {
            return;
        }
        for &o in &opt.instances[k].outputs {
            maker.entry(o).or_insert(k);
        }
        for &i in &opt.instances[k].inputs {
            if let Some(j) = made_by(s, maker, i) {
                add(s, opt, j, state, maker, added, order);
            }
        }
        order.push((k, state.clone()));
    }

    fn made_by<V>(s: &Session<'_, V>, maker: &FxHashMap<Obj, usize>, o: Obj) -> Option<usize> {
        match s.objects.origin(o) {
            Origin::Optimistic { instance, .. } => Some(*maker.get(&o).unwrap_or(instance)),
            Origin::Real(_) => None,
        }
    }

    let mut order: Vec<(usize, FactBase)> = Vec::new();
    let mut test_items: Vec<(u32, Vec<Obj>)> = Vec::new();
    for placed in needs {
        match &placed.need {
            Need::Fact(f) => {
                if let Some(ks) = opt.producers.get(f) {
                    // The maker already chosen for the fact's placeholders, else the first.
                    let k = ks
                        .iter()
                        .copied()
                        .find(|&k| {
                            opt.instances[k]
                                .outputs
                                .iter()
                                .all(|o| maker.get(o).is_none_or(|&m| m == k))
                        })
                        .unwrap_or(ks[0]);
                    add(s, opt, k, &placed.state, &mut maker, &mut added, &mut order);
                }
            }
            Need::Test(f) => {
                for &a in &f.1 {
                    if let Some(j) = made_by(s, &maker, a) {
                        add(s, opt, j, &placed.state, &mut maker, &mut added, &mut order);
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
        items.push(item);
    }
    for (pred, args) in test_items {
        items.push(Item::Test {
            pred,
            args: args.iter().map(|&o| term(o)).collect(),
        });
    }
    let plan: Vec<(usize, Vec<Term>)> = plan
        .iter()
        .map(|(a, args)| (*a, args.iter().map(|&o| term(o)).collect()))
        .collect();
    let key = format!("{plan:?}");
    let items = dependency_order(items, locals.len());
    super::trace(|| {
        let names: Vec<String> = items
            .iter()
            .map(|i| match i {
                Item::Generate { stream, inputs, .. } => {
                    format!("{}{inputs:?}", s.streams[*stream].name)
                }
                Item::Test { pred, args } => format!("{}{args:?}", s.preds.name(*pred)),
            })
            .collect();
        format!("   stream plan: {}", names.join(" "))
    });
    Skeleton {
        id,
        plan,
        items,
        locals: locals.len(),
        attempts: 0,
        key,
        binding: Binding::default(),
    }
}

/// Where the evaluation of a skeleton stands between attempts: the values bound so far,
/// the item that bound each, how often each item was re-asked in the current context, and
/// the next item. Kept with the skeleton so the next attempt resumes instead of resampling
/// values that passed their tests.
#[derive(Debug, Clone, Default)]
struct Binding {
    bound: Vec<Option<Obj>>,
    producer: Vec<usize>,
    retries: Vec<usize>,
    next: usize,
}

impl Binding {
    fn fresh(sk: &Skeleton) -> Self {
        Binding {
            bound: vec![None; sk.locals],
            producer: vec![usize::MAX; sk.locals],
            retries: vec![0; sk.items.len()],
            next: 0,
        }
    }
}

/// Evaluates a skeleton's stream plan for a bounded number of item evaluations, binding each
/// placeholder to a fresh output and resuming where the last attempt stopped. When a test or
/// generator fails, the evaluation goes back to the latest item that bound one of the values
/// to blame and may be re-asked (up to [`RESAMPLES`] times in its context); when none may, the
/// blame widens to the values those items read (a trajectory that hits a neighbour blames
/// its IK, then the grasp). With nothing left to re-ask, the binding starts over.
fn attempt<V: Clone + 'static>(s: &mut Session<'_, V>, sk: &mut Skeleton) -> Attempt<V> {
    let mut b = std::mem::take(&mut sk.binding);
    if b.bound.len() != sk.locals || b.retries.len() != sk.items.len() {
        b = Binding::fresh(sk);
    }
    let fixed = |ts: &[Term]| ts.iter().all(|t| matches!(t, Term::Real(_)));
    let mut budget = 2 * sk.items.len() + 8;
    while b.next < sk.items.len() {
        if budget == 0 || s.out_of_time() {
            sk.binding = b;
            return Attempt::Failed { dead: false };
        }
        budget -= 1;
        let k = b.next;
        let failed_locals: Vec<usize> = match &sk.items[k] {
            Item::Generate {
                stream,
                inputs,
                outputs,
                fluents,
            } => {
                let real_inputs = bind(inputs, &b.bound);
                let real_fluents = fluents
                    .iter()
                    .map(|(p, a)| bind(a, &b.bound).map(|a| (*p, a)))
                    .collect::<Option<Vec<_>>>();
                let (Some(real_inputs), Some(mut real_fluents)) = (real_inputs, real_fluents)
                else {
                    super::trace(|| format!("   item {k}: a placeholder it reads is unbound"));
                    return Attempt::Failed { dead: false };
                };
                real_fluents.sort();
                let i = s.instance(*stream, real_inputs, real_fluents);
                s.instances[i].disabled = true;
                let fresh = s.next_fresh(i);
                let inst = &s.instances[i];
                let tuple = fresh.or_else(|| {
                    (inst.exhausted && !inst.produced.is_empty()).then(|| {
                        inst.produced[(sk.attempts as usize + b.retries[k]) % inst.produced.len()]
                            .clone()
                    })
                });
                match tuple {
                    Some(tuple) => {
                        for (&l, o) in outputs.iter().zip(tuple) {
                            if l != usize::MAX {
                                b.bound[l] = Some(o);
                                b.producer[l] = k;
                            }
                        }
                        Vec::new()
                    }
                    // Exhausted over inputs and fluents the skeleton fixes: it never yields.
                    None if inst.exhausted
                        && fixed(inputs)
                        && (fluents.iter().all(|(_, a)| fixed(a))
                            || s.dead_in_any_state
                                .contains(&(inst.stream, inst.inputs.clone()))) =>
                    {
                        super::trace(|| format!("   item {k} failed for good"));
                        return Attempt::Failed { dead: true };
                    }
                    None if inst.exhausted
                        && (fluents.is_empty()
                            || s.dead_in_any_state
                                .contains(&(inst.stream, inst.inputs.clone())))
                        && exhausted_for_every_input(s, sk, *stream, inputs) =>
                    {
                        super::trace(|| format!("   item {k} failed for every input it can get"));
                        return Attempt::Failed { dead: true };
                    }
                    // Nothing of this binding to blame: the next attempt asks it again.
                    None if local_terms(inputs).is_empty() => {
                        super::trace(|| format!("   item {k} produced nothing this time"));
                        sk.binding = b;
                        return Attempt::Failed { dead: false };
                    }
                    None => local_terms(inputs),
                }
            }
            Item::Test { pred, args } => {
                let Some(real) = bind(args, &b.bound) else {
                    super::trace(|| format!("   item {k}: a placeholder it reads is unbound"));
                    return Attempt::Failed { dead: false };
                };
                if s.test(&(*pred, real.clone())) {
                    Vec::new()
                } else if fixed(args) {
                    s.generalize(&(*pred, real.clone()));
                    super::trace(|| {
                        let names: Vec<&str> = real.iter().map(|&o| s.objects.name(o)).collect();
                        format!(
                            "   test {k} ({} {}) failed for good",
                            s.preds.name(*pred),
                            names.join(" ")
                        )
                    });
                    return Attempt::Failed { dead: true };
                } else {
                    local_terms(args)
                }
            }
        };
        if failed_locals.is_empty() {
            b.next += 1;
            continue;
        }
        super::trace(|| {
            let (what, args) = match &sk.items[k] {
                Item::Generate { stream, inputs, .. } => (s.streams[*stream].name.clone(), inputs),
                Item::Test { pred, args } => (s.preds.name(*pred).to_string(), args),
            };
            let args: Vec<String> = args
                .iter()
                .map(|t| match bound_term(t, &b.bound) {
                    Some(o) => s.objects.name(o).to_string(),
                    None => "?".into(),
                })
                .collect();
            format!("   item {k} ({what} {}) failed", args.join(" "))
        });
        match backtrack_target(sk, &b, failed_locals) {
            Some(j) => {
                b.retries[j] += 1;
                for r in &mut b.retries[j + 1..] {
                    *r = 0;
                }
                for l in 0..sk.locals {
                    if b.producer[l] != usize::MAX && b.producer[l] >= j {
                        b.bound[l] = None;
                        b.producer[l] = usize::MAX;
                    }
                }
                b.next = j;
            }
            None => {
                // Nothing left to re-ask in this binding: the next attempt starts over.
                sk.binding = Binding::fresh(sk);
                return Attempt::Failed { dead: false };
            }
        }
    }
    let plan: Option<IdPlan> = sk
        .plan
        .iter()
        .map(|(a, args)| bind(args, &b.bound).map(|bound| (*a, bound)))
        .collect();
    sk.binding = Binding::fresh(sk);
    match plan.map(|p| s.finish(&p)) {
        Some(Ok(sol)) => Attempt::Solved(sol),
        Some(Err(why)) => {
            super::trace(|| format!("   bound plan rejected: {why}"));
            Attempt::Failed { dead: false }
        }
        None => Attempt::Failed { dead: false },
    }
}

/// The item to re-ask after a failure blamed on `blame`: the latest item that bound a blamed
/// value and has re-asks left; failing that, the blame widens to the values those items read.
fn backtrack_target(sk: &Skeleton, b: &Binding, mut blame: Vec<usize>) -> Option<usize> {
    let mut seen: FxHashSet<usize> = blame.iter().copied().collect();
    loop {
        let makers: Vec<usize> = blame
            .iter()
            .map(|&l| b.producer[l])
            .filter(|&j| j != usize::MAX)
            .collect();
        if let Some(j) = makers
            .iter()
            .copied()
            .filter(|&j| b.retries[j] < RESAMPLES)
            .max()
        {
            return Some(j);
        }
        let wider: Vec<usize> = makers
            .iter()
            .flat_map(|&j| match &sk.items[j] {
                Item::Generate { inputs, .. } => local_terms(inputs),
                Item::Test { .. } => Vec::new(),
            })
            .filter(|l| seen.insert(*l))
            .collect();
        if wider.is_empty() {
            return None;
        }
        blame = wider;
    }
}

/// Orders `items` depth first: a test as soon as the values it reads are bound, else the
/// earliest listed generator whose inputs are bound. A value is then checked by everything
/// that can check it before the next one is sampled, so a failure sends the evaluation back
/// a short way (a placement IK cannot reach is dropped before the next block is placed on
/// it, not after every block has been).
fn dependency_order(items: Vec<Item>, locals: usize) -> Vec<Item> {
    let reads = |item: &Item| -> Vec<usize> {
        match item {
            Item::Generate {
                inputs, fluents, ..
            } => local_terms(inputs)
                .into_iter()
                .chain(fluents.iter().flat_map(|(_, a)| local_terms(a)))
                .collect(),
            Item::Test { args, .. } => local_terms(args),
        }
    };
    // A placeholder no item binds is left to fail the attempt where it is read.
    let mut bound_by_some = vec![false; locals];
    for item in &items {
        if let Item::Generate { outputs, .. } = item {
            for &l in outputs.iter().filter(|&&l| l != usize::MAX) {
                bound_by_some[l] = true;
            }
        }
    }
    let mut bound = vec![false; locals];
    let mut pending: Vec<Option<Item>> = items.into_iter().map(Some).collect();
    let mut out = Vec::with_capacity(pending.len());
    while out.len() < pending.len() {
        let ready = |p: &Option<Item>, tests: bool| {
            p.as_ref().is_some_and(|i| {
                matches!(i, Item::Test { .. }) == tests
                    && reads(i).iter().all(|&l| bound[l] || !bound_by_some[l])
            })
        };
        let next = pending
            .iter()
            .position(|p| ready(p, true))
            .or_else(|| pending.iter().position(|p| ready(p, false)));
        // A cycle cannot be ordered: keep the rest as given; the attempt fails where a
        // placeholder is read unbound.
        let k = next.unwrap_or_else(|| pending.iter().position(Option::is_some).unwrap_or(0));
        let item = pending[k].take().expect("pending item");
        if let Item::Generate { outputs, .. } = &item {
            for &l in outputs.iter().filter(|&&l| l != usize::MAX) {
                bound[l] = true;
            }
        }
        out.push(item);
    }
    out
}

/// Expansions allowed to a search made while instances are disabled.
const PROBE_EXPANSIONS: u64 = 2_000;

/// Expansions allowed to a search at depth 1 below the deepest; four times more at each
/// level deeper.
const SHALLOW_EXPANSIONS: u64 = 20_000;

/// Times an item is re-asked, in one context of the values before it, when a value it made
/// is blamed for a failure.
const RESAMPLES: usize = 3;

/// The object of `t` under `bound`, or `None` for an unbound placeholder.
fn bound_term(t: &Term, bound: &[Option<Obj>]) -> Option<Obj> {
    match *t {
        Term::Real(o) => Some(o),
        Term::Local(l) => bound.get(l).copied().flatten(),
    }
}

/// The objects of `ts` under `bound`, or `None` if one is an unbound placeholder.
/// Whether a generator item can never produce: each placeholder it reads comes from an item
/// over real inputs whose instance is exhausted, and the item's instance for every
/// combination of their outputs is exhausted without output (an object no grasp of which
/// admits a base pose, say). Deeper chains are left to the time limit.
fn exhausted_for_every_input<V: Clone + 'static>(
    s: &Session<'_, V>,
    sk: &Skeleton,
    stream: usize,
    inputs: &[Term],
) -> bool {
    // For each input: the values it may take.
    let mut choices: Vec<Vec<Obj>> = Vec::with_capacity(inputs.len());
    for t in inputs {
        match t {
            Term::Real(o) => choices.push(vec![*o]),
            Term::Local(l) => {
                let Some((producer, slot)) = sk.items.iter().find_map(|it| match it {
                    Item::Generate {
                        stream,
                        inputs,
                        outputs,
                        fluents,
                    } if fluents.is_empty() => outputs
                        .iter()
                        .position(|o| o == l)
                        .map(|slot| ((*stream, inputs), slot)),
                    _ => None,
                }) else {
                    return false;
                };
                let Some(real) = bind(producer.1, &[]) else {
                    return false; // its producer reads placeholders too
                };
                let Some(i) = s.existing(producer.0, &real) else {
                    return false;
                };
                let inst = &s.instances[i];
                if !inst.exhausted {
                    return false;
                }
                choices.push(inst.produced.iter().map(|t| t[slot]).collect());
            }
        }
    }
    let combinations: usize = choices.iter().map(Vec::len).product();
    if combinations > 4096 {
        return false;
    }
    let mut pick = vec![0usize; choices.len()];
    for _ in 0..combinations {
        let real: Vec<Obj> = pick.iter().zip(&choices).map(|(&k, c)| c[k]).collect();
        let dead = s
            .existing(stream, &real)
            .is_some_and(|i| s.instances[i].exhausted && s.instances[i].produced.is_empty())
            || s.dead_in_any_state.contains(&(stream, real.clone()));
        if !dead {
            return false;
        }
        for (k, c) in pick.iter_mut().zip(&choices) {
            *k += 1;
            if *k < c.len() {
                break;
            }
            *k = 0;
        }
    }
    true
}

fn bind(ts: &[Term], bound: &[Option<Obj>]) -> Option<Vec<Obj>> {
    ts.iter().map(|t| bound_term(t, bound)).collect()
}

fn local_terms(ts: &[Term]) -> Vec<usize> {
    ts.iter()
        .filter_map(|t| match t {
            Term::Local(l) => Some(*l),
            Term::Real(_) => None,
        })
        .collect()
}

//! The benchmark's PDDL model beside the geometry: which of its predicates the geometry
//! decides, where each object may rest (from the static preconditions of the actions that
//! make it rest), the symbolic state of a geometric state, and a plan's steps in the
//! benchmark's own actions, re-checked by the PDDL validator from the geometric start.

use crate::manipulation::{ScenePlan, Value, rests_on, support_of};
use crate::scene::Scene;
use migu_pddl::ast::{Atom, Condition, Domain, Effect, InitItem, Name, Problem, Term, Typed};
use migu_pddl::plan::PlanStep;
use nalgebra::Isometry3;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

/// A ground fact: predicate and arguments, lower-case.
pub type Fact = (String, Vec<String>);

/// The predicates of a benchmark domain that the geometry decides.
#[derive(Debug, Clone, Default)]
pub struct RestingVocabulary {
    /// Binary predicates "x rests on y" (`on`, `on-surface`).
    pub resting: Vec<String>,
    /// "x is held" (`holding`).
    pub holding: Option<String>,
    /// "the hand is empty" (`arm-empty`, `handempty`).
    pub empty_hand: Option<String>,
    /// "nothing rests on x and x is not held" (`clear`).
    pub clear: Option<String>,
}

impl RestingVocabulary {
    /// The vocabulary of a domain, by its predicates' names and arities.
    pub fn of(domain: &Domain) -> RestingVocabulary {
        let find = |names: &[&str], arity: usize| {
            domain
                .predicates
                .iter()
                .find(|p| p.params.len() == arity && names.contains(&p.name.text.as_str()))
                .map(|p| p.name.text.clone())
        };
        RestingVocabulary {
            resting: domain
                .predicates
                .iter()
                .filter(|p| {
                    p.params.len() == 2
                        && ["on", "on-surface", "on_surface", "onsurface"]
                            .contains(&p.name.text.as_str())
                })
                .map(|p| p.name.text.clone())
                .collect(),
            holding: find(&["holding", "held"], 1),
            empty_hand: find(
                &[
                    "arm-empty",
                    "handempty",
                    "hand-empty",
                    "arm_empty",
                    "empty-hand",
                ],
                0,
            ),
            clear: find(&["clear"], 1),
        }
    }

    /// Whether a predicate is one the geometry decides.
    pub fn decides(&self, predicate: &str) -> bool {
        self.resting.iter().any(|r| r == predicate)
            || [&self.holding, &self.empty_hand, &self.clear]
                .iter()
                .any(|p| p.as_deref() == Some(predicate))
    }
}

/// Object types and the type hierarchy of a problem.
pub(super) struct Types {
    of: BTreeMap<String, Vec<String>>,
    parents: BTreeMap<String, Vec<String>>,
}

impl Types {
    pub fn new(domain: &Domain, problem: &Problem) -> Types {
        let list = |typed: &[Typed]| -> Vec<(String, Vec<String>)> {
            typed
                .iter()
                .map(|t| {
                    (
                        t.name.text.clone(),
                        t.types.iter().map(|n| n.text.clone()).collect(),
                    )
                })
                .collect()
        };
        Types {
            of: list(&domain.constants)
                .into_iter()
                .chain(list(&problem.objects))
                .collect(),
            parents: list(&domain.types).into_iter().collect(),
        }
    }

    fn is_a(&self, ty: &str, target: &str, depth: usize) -> bool {
        ty == target
            || target == "object"
            || (depth < 32
                && self
                    .parents
                    .get(ty)
                    .is_some_and(|ps| ps.iter().any(|p| self.is_a(p, target, depth + 1))))
    }

    /// Whether `object` may bind a parameter of the given types.
    pub fn accepts(&self, param: &Typed, object: &str) -> bool {
        let Some(tys) = self.of.get(object) else {
            return false;
        };
        param
            .types
            .iter()
            .any(|target| tys.iter().any(|t| self.is_a(t, &target.text, 0)))
    }

    /// Every object and constant.
    pub fn objects(&self) -> impl Iterator<Item = &String> {
        self.of.keys()
    }
}

/// The predicates no action changes.
fn statics(domain: &Domain) -> BTreeSet<String> {
    let mut dynamic = BTreeSet::new();
    for a in &domain.actions {
        a.effect.for_each_literal(&mut |_, atom| {
            dynamic.insert(atom.predicate.text.clone());
        });
    }
    domain
        .predicates
        .iter()
        .map(|p| p.name.text.clone())
        .filter(|p| !dynamic.contains(p))
        .collect()
}

fn adds(e: &Effect, out: &mut Vec<Atom>) {
    match e {
        Effect::And(es) => es.iter().for_each(|e| adds(e, out)),
        Effect::Add(a) => out.push(a.clone()),
        _ => {}
    }
}

/// The literals of a conjunctive condition (what the benchmark's preconditions are).
fn literals(c: &Condition) -> Vec<(bool, &Condition)> {
    match c {
        Condition::And(cs) => cs.iter().flat_map(literals).collect(),
        Condition::Not(inner) => vec![(false, inner.as_ref())],
        other => vec![(true, other)],
    }
}

fn var(t: &Term) -> Option<&str> {
    match t {
        Term::Var(v) => Some(&v.text),
        Term::Const(_) => None,
    }
}

/// The static facts of a problem's `:init`.
pub(super) fn static_facts(domain: &Domain, problem: &Problem) -> BTreeSet<Fact> {
    let statics = statics(domain);
    problem
        .init
        .iter()
        .filter_map(|i| match i {
            InitItem::Fact(a) if statics.contains(&a.predicate.text) => Some(a.fact()),
            _ => None,
        })
        .collect()
}

/// The supports among `candidates` that `x` may rest on: some action adds a resting fact of
/// `x` on it, its parameters' types admit both, and its static preconditions on the two hold
/// in the `:init`.
pub(super) fn allowed_supports(
    domain: &Domain,
    problem: &Problem,
    vocabulary: &RestingVocabulary,
    x: &str,
    candidates: &[String],
) -> Vec<String> {
    let statics = statics(domain);
    let facts = static_facts(domain, problem);
    let types = Types::new(domain, problem);
    let mut out = Vec::new();
    for y in candidates.iter().filter(|y| y.as_str() != x) {
        let allowed = domain.actions.iter().any(|a| {
            let mut added = Vec::new();
            adds(&a.effect, &mut added);
            added.iter().any(|atom| {
                if !vocabulary.resting.contains(&atom.predicate.text) || atom.args.len() != 2 {
                    return false;
                }
                let (Some(vx), Some(vy)) = (var(&atom.args[0]), var(&atom.args[1])) else {
                    return false;
                };
                let param = |v: &str| a.params.iter().find(|p| p.name.text == v);
                if !param(vx).is_some_and(|p| types.accepts(p, x))
                    || !param(vy).is_some_and(|p| types.accepts(p, y))
                {
                    return false;
                }
                let bind = |t: &Term| match var(t) {
                    Some(v) if v == vx => Some(x.to_string()),
                    Some(v) if v == vy => Some(y.clone()),
                    Some(_) => None,
                    None => Some(t.name().text.clone()),
                };
                literals(&a.precondition)
                    .into_iter()
                    .all(|(positive, c)| match c {
                        Condition::Atom(p) if statics.contains(&p.predicate.text) => {
                            match p.args.iter().map(bind).collect::<Option<Vec<String>>>() {
                                Some(args) => {
                                    facts.contains(&(p.predicate.text.clone(), args)) == positive
                                }
                                None => true, // involves another parameter: not decided here
                            }
                        }
                        Condition::Equals(l, r, _) => match (bind(l), bind(r)) {
                            (Some(l), Some(r)) => (l == r) == positive,
                            _ => true,
                        },
                        _ => true,
                    })
            })
        });
        if allowed {
            out.push(y.clone());
        }
    }
    out
}

/// The benchmark's symbolic state of a geometric state: what rests on what, what is held,
/// whether the hand is empty, what is clear (only for objects the PDDL names).
pub(super) fn symbolic_state(
    scene: &Scene,
    vocabulary: &RestingVocabulary,
    types: &Types,
    domain: &Domain,
    poses: &BTreeMap<String, Isometry3<f64>>,
    held: Option<&str>,
) -> BTreeSet<Fact> {
    let mut out = BTreeSet::new();
    let signature = |p: &str| domain.predicates.iter().find(|s| s.name.text == p);
    let known = |n: &str| types.objects().any(|o| o == n);
    let mut covered: BTreeSet<String> = BTreeSet::new();
    for o in &scene.objects {
        let x = o.name.to_lowercase();
        let Some(pose) = poses.get(&x) else { continue };
        let mut support: Option<(String, bool)> =
            support_of(scene, &o.shape, pose).map(|s| (s.to_lowercase(), true));
        if support.is_none() {
            support = scene
                .objects
                .iter()
                .filter(|b| b.name != o.name)
                .find(|b| {
                    poses
                        .get(&b.name.to_lowercase())
                        .is_some_and(|bp| rests_on(&o.shape, pose, b, bp))
                })
                .map(|b| (b.name.to_lowercase(), false));
        }
        let Some((y, fixed)) = support else { continue };
        covered.insert(y.clone());
        if !known(&x) || !known(&y) {
            continue;
        }
        let fits = |p: &&String| {
            signature(p)
                .is_some_and(|s| types.accepts(&s.params[0], &x) && types.accepts(&s.params[1], &y))
        };
        let mut fitting: Vec<&String> = vocabulary.resting.iter().filter(fits).collect();
        // A surface takes the predicate named for surfaces, an object the other.
        fitting.sort_by_key(|p| p.contains("surface") != fixed);
        if let Some(p) = fitting.first() {
            out.insert(((*p).clone(), vec![x, y]));
        }
    }
    if let Some(h) = held {
        if let Some(p) = &vocabulary.holding {
            out.insert((p.clone(), vec![h.to_lowercase()]));
        }
    } else if let Some(p) = &vocabulary.empty_hand {
        out.insert((p.clone(), vec![]));
    }
    if let Some(c) = &vocabulary.clear
        && let Some(sig) = signature(c)
    {
        let candidates = scene
            .objects
            .iter()
            .map(|o| o.name.to_lowercase())
            .chain(scene.surfaces.iter().map(|s| s.name.to_lowercase()));
        for y in candidates {
            if known(&y)
                && types.accepts(&sig.params[0], &y)
                && !covered.contains(&y)
                && held.is_none_or(|h| !h.eq_ignore_ascii_case(&y))
            {
                out.insert((c.clone(), vec![y]));
            }
        }
    }
    out
}

fn atom(f: &Fact) -> Atom {
    Atom {
        predicate: Name::new(&f.0),
        args: f.1.iter().map(|a| Term::Const(Name::new(a))).collect(),
        span: Default::default(),
    }
}

/// The problem with `init` (decided facts) and the published static facts as its start,
/// and `goal` when given.
pub(super) fn problem_from(
    problem: &Problem,
    statics: &BTreeSet<Fact>,
    init: &BTreeSet<Fact>,
    goal: Option<Condition>,
) -> Problem {
    let mut p = problem.clone();
    p.init = statics
        .iter()
        .chain(init)
        .map(|f| InitItem::Fact(atom(f)))
        .collect();
    if let Some(g) = goal {
        p.goal = g;
    }
    p
}

/// The outcome of re-checking a plan against the benchmark's PDDL model.
#[derive(Debug, Clone, Serialize)]
pub struct PlanCheck {
    /// The plan in the benchmark's own actions.
    pub steps: Vec<String>,
    /// Whether the PDDL validator accepts it from the geometric start to the published goal.
    pub valid: bool,
    /// Why not, when it does not.
    pub reason: Option<String>,
}

/// The geometric states a plan passes through: after each step that picks or places, when
/// it changes the symbolic state.
pub(super) fn states_of(
    start: &BTreeMap<String, Isometry3<f64>>,
    plan: &ScenePlan,
    state: impl Fn(&BTreeMap<String, Isometry3<f64>>, Option<&str>) -> BTreeSet<Fact>,
) -> Vec<BTreeSet<Fact>> {
    let mut poses = start.clone();
    let mut held: Option<String>;
    let mut out = vec![state(&poses, None)];
    for step in &plan.steps {
        let Some(o) = step.args.first().map(|o| o.to_lowercase()) else {
            continue;
        };
        match step.action.as_str() {
            "pick" => {
                poses.remove(&o);
                held = Some(o);
            }
            "place" => {
                let at = step.values.values().find_map(|v| match v {
                    Value::Pose { pose } => Some(pose.isometry()),
                    _ => None,
                });
                if let Some(p) = at {
                    poses.insert(o, p);
                }
                held = None;
            }
            _ => continue,
        }
        let s = state(&poses, held.as_deref());
        if out.last() != Some(&s) {
            out.push(s);
        }
    }
    out
}

/// The benchmark actions that lead from `from` to exactly `to` (on the decided predicates),
/// found by the classical planner; `None` when no sequence does.
pub(super) fn bridge(
    domain: &Domain,
    problem: &Problem,
    statics: &BTreeSet<Fact>,
    from: &BTreeSet<Fact>,
    to: &BTreeSet<Fact>,
) -> Option<Vec<PlanStep>> {
    let goal = Condition::And(
        to.iter()
            .map(|f| Condition::Atom(atom(f)))
            .chain(
                from.difference(to)
                    .map(|f| Condition::Not(Box::new(Condition::Atom(atom(f))))),
            )
            .collect(),
    );
    let p = problem_from(problem, statics, from, Some(goal));
    let config = migu_pddl::SearchConfig {
        time_limit: Some(std::time::Duration::from_secs(10)),
        ..Default::default()
    };
    migu_pddl::solve(domain, &p, &config).ok()?.plan
}

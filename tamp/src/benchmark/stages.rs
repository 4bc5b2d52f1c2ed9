//! The stages of a long benchmark task: the hand-empty states of a classical plan of the
//! benchmark's own PDDL, made within the stack heights the arm can finish
//! ([`stack_capacities`](crate::manipulation::stack_capacities)) and never putting two
//! objects on points where they overlap ([`point_clashes`](crate::manipulation::point_clashes)).

use super::symbolic::{Fact, RestingVocabulary, problem_from};
use crate::manipulation::PointClash;
use migu_pddl::SearchOutcome;
use migu_pddl::ast::{
    Atom, Condition, Derived, Domain, Effect, InitItem, Name, Problem, Signature, Term, Typed,
};
use migu_pddl::plan::PlanStep;
use std::collections::{BTreeMap, BTreeSet};

/// How many times the first search's expansions the search for a shorter plan may use.
const IMPROVE: u64 = 10;

/// What the classical planner made of the benchmark's task.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Staging {
    /// The stages, each the resting facts of a hand-empty state before the goal; none when
    /// the task needs none or no plan was found within the planner's limit.
    Planned(Vec<Vec<String>>),
    /// The whole reachable space was searched: the task's model has no plan that keeps the
    /// clashing pairs apart (none at all, when there are none), so no geometric plan exists.
    Unsolvable,
}

/// The stages of a classical plan of the benchmark's task from the geometric start `init`:
/// the resting facts of each state it passes through with the hand empty, as the domain's
/// `(on x y)`, up to the last (the goal stands for it). The plan never has both objects of
/// a clash on their points at once, and keeps every stack within `capacities` (surface:
/// most objects), or, when no such plan is found, is made without the capacities.
pub(super) fn plan_stages(
    domain: &Domain,
    problem: &Problem,
    statics: &BTreeSet<Fact>,
    init: &BTreeSet<Fact>,
    vocabulary: &RestingVocabulary,
    capacities: &BTreeMap<String, usize>,
    clashes: &[PointClash],
) -> Staging {
    let p = problem_from(problem, statics, init, None);
    let (domain, p) = apart(domain, &p, vocabulary, clashes);
    let config = migu_pddl::SearchConfig {
        time_limit: Some(std::time::Duration::from_secs(5)),
        ..Default::default()
    };
    // The first plan, then a shorter one within a multiple of the first search's
    // expansions (not the clock, so the same task gives the same stages): every move of the
    // plan is a stage's pick and place to plan geometrically. `Err` when the search proved
    // there is none.
    let solve = |d: &Domain, p: &Problem| -> Result<Option<Vec<PlanStep>>, ()> {
        let Ok(first) = migu_pddl::solve(d, p, &config) else {
            return Ok(None);
        };
        if first.outcome == SearchOutcome::Unsolvable {
            return Err(());
        }
        let Some(plan) = first.plan else {
            return Ok(None);
        };
        let budget = IMPROVE * first.statistics.search.expansions.max(10_000);
        let shorter = migu_pddl::SearchConfig {
            anytime: true,
            max_expansions: Some(budget),
            ..config
        };
        let improved = migu_pddl::solve(d, p, &shorter).ok().and_then(|r| r.plan);
        Ok(Some(
            improved.filter(|i| i.len() < plan.len()).unwrap_or(plan),
        ))
    };
    let bounded = (!capacities.is_empty())
        .then(|| within(&domain, &p, vocabulary, capacities))
        .and_then(|(d, p)| solve(&d, &p).ok().flatten());
    let plan = match bounded
        .map(|b| Ok(Some(b)))
        .unwrap_or_else(|| solve(&domain, &p))
    {
        Ok(Some(plan)) => plan,
        Ok(None) => return Staging::Planned(Vec::new()),
        Err(()) => return Staging::Unsolvable,
    };
    let Ok(Ok(states)) = migu_pddl::validate::states(&domain, &p, &plan) else {
        return Staging::Planned(Vec::new());
    };
    let mut out: Vec<Vec<String>> = Vec::new();
    for state in states.iter().skip(1) {
        if state
            .iter()
            .any(|f| vocabulary.holding.as_ref() == Some(&f.0))
        {
            continue;
        }
        let resting: Vec<String> = state
            .iter()
            .filter(|f| vocabulary.resting.contains(&f.0) && f.1.len() == 2)
            .map(|f| format!("(on {} {})", f.1[0], f.1[1]))
            .collect();
        if out.last() != Some(&resting) {
            out.push(resting);
        }
    }
    out.pop();
    Staging::Planned(out)
}

fn var(n: &str) -> Term {
    Term::Var(Name::new(n))
}

fn typed(n: &str) -> Typed {
    Typed {
        name: Name::new(n),
        types: vec![Name::new("object")],
    }
}

fn atom(predicate: &str, args: Vec<Term>) -> Condition {
    Condition::Atom(Atom {
        predicate: Name::new(predicate),
        args,
        span: Default::default(),
    })
}

fn signature(name: &str, params: &[&str]) -> Signature {
    Signature {
        name: Name::new(name),
        params: params.iter().map(|n| typed(n)).collect(),
    }
}

/// `x` rests on `on` by any of the domain's resting predicates.
fn rests(vocabulary: &RestingVocabulary, x: Term, on: Term) -> Condition {
    Condition::Or(
        vocabulary
            .resting
            .iter()
            .map(|r| atom(r, vec![x.clone(), on.clone()]))
            .collect(),
    )
}

/// Every action that makes something rest on `y` also needs `guard(y)`: the precondition
/// gains the conjunct for each support the effect adds (supports and objects as terms).
fn guard_resting(
    domain: &mut Domain,
    vocabulary: &RestingVocabulary,
    guard: impl Fn(Term, Term) -> Condition,
) {
    for action in &mut domain.actions {
        let mut added = Vec::new();
        added_resting(&action.effect, vocabulary, &mut added);
        if added.is_empty() {
            continue;
        }
        let mut guards = vec![action.precondition.clone()];
        guards.extend(added.into_iter().map(|(x, y)| guard(x, y)));
        action.precondition = Condition::And(guards);
    }
}

/// The domain and problem with every action that puts `x` on `y` also needing that no
/// object clashing with `x` on `y` stands on its point, `(migu-clear-of x y)`: derived from
/// the static facts `(migu-clash x y a b)` of each clash, both ways round.
fn apart(
    domain: &Domain,
    problem: &Problem,
    vocabulary: &RestingVocabulary,
    clashes: &[PointClash],
) -> (Domain, Problem) {
    let (mut d, mut p) = (domain.clone(), problem.clone());
    if clashes.is_empty() {
        return (d, p);
    }
    d.predicates
        .push(signature("migu-clash", &["?x", "?y", "?a", "?b"]));
    d.predicates.push(signature("migu-clashes", &["?x", "?y"]));
    d.derived.push(Derived {
        head: signature("migu-clashes", &["?x", "?y"]),
        body: Condition::Exists(
            vec![typed("?a"), typed("?b")],
            Box::new(Condition::And(vec![
                atom(
                    "migu-clash",
                    vec![var("?x"), var("?y"), var("?a"), var("?b")],
                ),
                rests(vocabulary, var("?a"), var("?b")),
            ])),
        ),
    });
    let constant = |n: &str| Term::Const(Name::new(n.to_lowercase()));
    for c in clashes {
        for [x, y, a, b] in [
            [&c.object, &c.point, &c.other, &c.other_point],
            [&c.other, &c.other_point, &c.object, &c.point],
        ] {
            p.init.push(InitItem::Fact(Atom {
                predicate: Name::new("migu-clash"),
                args: vec![constant(x), constant(y), constant(a), constant(b)],
                span: Default::default(),
            }));
        }
    }
    guard_resting(&mut d, vocabulary, |x, y| {
        Condition::Not(Box::new(atom("migu-clashes", vec![x, y])))
    });
    (d, p)
}

/// The domain and problem with every action that makes something rest on `y` also needing
/// that `y` is not the top of a full stack, `(migu-full y)`: derived from `y` standing `k`
/// levels above a surface `s` (`s` itself at level 0) that holds at most `k`, the static
/// fact `(migu-holds-at-most-k s)`. Levels are derived one from the next, so the grounding
/// stays one existential deep.
fn within(
    domain: &Domain,
    problem: &Problem,
    vocabulary: &RestingVocabulary,
    capacities: &BTreeMap<String, usize>,
) -> (Domain, Problem) {
    let (mut d, mut p) = (domain.clone(), problem.clone());
    let bound = |k: usize| format!("migu-holds-at-most-{k}");
    let level = |k: usize| format!("migu-level-{k}");
    let bounds: BTreeSet<usize> = capacities.values().copied().collect();
    let deepest = bounds.iter().copied().max().unwrap_or(0);
    for k in 1..=deepest {
        d.predicates.push(signature(&level(k), &["?y", "?s"]));
        let body = if k == 1 {
            rests(vocabulary, var("?y"), var("?s"))
        } else {
            Condition::Exists(
                vec![typed("?z")],
                Box::new(Condition::And(vec![
                    rests(vocabulary, var("?y"), var("?z")),
                    atom(&level(k - 1), vec![var("?z"), var("?s")]),
                ])),
            )
        };
        d.derived.push(Derived {
            head: signature(&level(k), &["?y", "?s"]),
            body,
        });
    }
    for &k in &bounds {
        d.predicates.push(signature(&bound(k), &["?s"]));
    }
    d.predicates.push(signature("migu-full", &["?y"]));
    let full = bounds
        .iter()
        .map(|&k| {
            let at = if k == 0 {
                Condition::Equals(var("?y"), var("?s"), Default::default())
            } else {
                atom(&level(k), vec![var("?y"), var("?s")])
            };
            Condition::And(vec![atom(&bound(k), vec![var("?s")]), at])
        })
        .collect();
    d.derived.push(Derived {
        head: signature("migu-full", &["?y"]),
        body: Condition::Exists(vec![typed("?s")], Box::new(Condition::Or(full))),
    });
    for (s, &k) in capacities {
        p.init.push(InitItem::Fact(Atom {
            predicate: Name::new(bound(k)),
            args: vec![Term::Const(Name::new(s))],
            span: Default::default(),
        }));
    }
    guard_resting(&mut d, vocabulary, |_, y| {
        Condition::Not(Box::new(atom("migu-full", vec![y])))
    });
    (d, p)
}

/// The objects and supports `(x, y)` of the resting atoms `(r x y)` an effect adds.
fn added_resting(effect: &Effect, vocabulary: &RestingVocabulary, out: &mut Vec<(Term, Term)>) {
    effect.for_each_literal(&mut |added, a| {
        if added && a.args.len() == 2 && vocabulary.resting.contains(&a.predicate.text) {
            out.push((a.args[0].clone(), a.args[1].clone()));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOMAIN: &str = "(define (domain blocks) (:requirements :strips :typing)
      (:types block surface)
      (:predicates (on ?x - block ?y - block) (on-surface ?x - block ?s - surface)
                   (clear ?x - block) (holding ?x - block) (arm-empty))
      (:action pickup :parameters (?x - block ?s - surface)
        :precondition (and (on-surface ?x ?s) (clear ?x) (arm-empty))
        :effect (and (holding ?x) (not (on-surface ?x ?s)) (not (clear ?x)) (not (arm-empty))))
      (:action putdown :parameters (?x - block ?s - surface)
        :precondition (holding ?x)
        :effect (and (on-surface ?x ?s) (clear ?x) (arm-empty) (not (holding ?x))))
      (:action stack :parameters (?x - block ?y - block)
        :precondition (and (holding ?x) (clear ?y))
        :effect (and (on ?x ?y) (clear ?x) (arm-empty) (not (holding ?x)) (not (clear ?y))))
      (:action unstack :parameters (?x - block ?y - block)
        :precondition (and (on ?x ?y) (clear ?x) (arm-empty))
        :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (clear ?x)) (not (arm-empty)))))";
    const PROBLEM: &str = "(define (problem p) (:domain blocks)
      (:objects a b - block low high - surface)
      (:init (on-surface a low) (on-surface b high) (clear a) (clear b) (arm-empty))
      (:goal (on b a)))";

    #[test]
    fn a_stack_is_built_where_the_arm_can_finish_it() {
        let domain = migu_pddl::parse_domain("d.pddl", DOMAIN).unwrap();
        let problem = migu_pddl::parse_problem("p.pddl", PROBLEM).unwrap();
        let vocabulary = RestingVocabulary::of(&domain);
        let fact =
            |p: &str, args: &[&str]| (p.to_string(), args.iter().map(|a| a.to_string()).collect());
        let start: BTreeSet<Fact> = [
            fact("on-surface", &["a", "low"]),
            fact("on-surface", &["b", "high"]),
            fact("clear", &["a"]),
            fact("clear", &["b"]),
            fact("arm-empty", &[]),
        ]
        .into();
        let stages = |capacities: &[(&str, usize)]| {
            let capacities = capacities
                .iter()
                .map(|(s, k)| (s.to_string(), *k))
                .collect();
            plan_stages(
                &domain,
                &problem,
                &BTreeSet::new(),
                &start,
                &vocabulary,
                &capacities,
                &[],
            )
        };
        // Unbounded, b goes straight onto a where it stands: no stage before the goal.
        assert_eq!(stages(&[]), Staging::Planned(Vec::new()));
        // Under a low ceiling one block is all `low` holds: a goes to `high` first.
        let bounded = stages(&[("low", 1)]);
        assert!(
            matches!(&bounded, Staging::Planned(s)
                if s.first().is_some_and(|s| s.contains(&"(on a high)".to_string()))),
            "{bounded:?}"
        );
    }
}

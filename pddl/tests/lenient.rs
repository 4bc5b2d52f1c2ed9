//! What PDDLStream and Fast Downward run although the grammar does not is read with a
//! located warning: a predicate declared twice alike, a function used without `:functions`,
//! a derived rule's unbound variable, a stream `:function` of no arguments without a domain.
//! What they refuse stays refused.

use migu_pddl::ast::Condition;
use migu_pddl::{SearchConfig, parse_domain, parse_problem, parse_stream_file, solve};

const DOMAIN: &str = "(define (domain carry)
  (:requirements :strips :derived-predicates :action-costs)
  (:predicates
    (at ?o ?l) (robot-at ?l) (holding ?o)
    (free)
    (holding ?o)
    (blocked ?l))
  (:derived (blocked ?l)
    (exists (?o) (and (at ?o ?l) (at ?o ?elsewhere))))
  (:action pick
    :parameters (?o ?l)
    :precondition (and (at ?o ?l) (robot-at ?l) (free))
    :effect (and (holding ?o) (not (at ?o ?l)) (not (free))
                 (increase (total-cost) (Effort ?o ?l))))
  (:action drop
    :parameters (?o ?l)
    :precondition (and (holding ?o) (robot-at ?l))
    :effect (and (at ?o ?l) (free) (not (holding ?o)))))";

const PROBLEM: &str = "(define (problem one) (:domain carry)
  (:objects cup table)
  (:init (at cup table) (robot-at table) (free) (= (effort cup table) 2))
  (:goal (holding cup)) (:metric minimize (total-cost)))";

#[test]
fn repeats_undeclared_functions_and_unbound_variables_are_warnings() {
    let d = parse_domain("carry.pddl", DOMAIN).unwrap();
    let w = d.warnings.join("\n");
    assert_eq!(d.warnings.len(), 3, "{w}");
    assert!(
        w.contains("carry.pddl:6:6: predicate `holding` declared again"),
        "{w}"
    );
    assert!(
        w.contains("function `effort` is used without a `:functions` declaration"),
        "{w}"
    );
    assert!(
        w.contains("`?elsewhere` not bound in the rule for `blocked`"),
        "{w}"
    );
    assert_eq!(
        d.predicates
            .iter()
            .filter(|p| p.name.text == "holding")
            .count(),
        1
    );
    assert!(
        d.functions
            .iter()
            .any(|f| f.name.text == "effort" && f.params.len() == 2)
    );
    assert!(matches!(d.derived[0].body, Condition::Exists(..)));
    // The repaired domain plans, with the cost of the undeclared function.
    let p = parse_problem("one.pddl", PROBLEM).unwrap();
    let sol = solve(&d, &p, &SearchConfig::default()).unwrap();
    assert_eq!(sol.plan.as_ref().map(Vec::len), Some(1));
    assert_eq!(sol.cost(), Some(2));
}

#[test]
fn a_repeat_that_differs_is_still_refused() {
    let text = DOMAIN.replacen(
        "(holding ?o)\n    (blocked",
        "(holding ?o ?hand)\n    (blocked",
        1,
    );
    let e = parse_domain("carry.pddl", &text)
        .and_then(|d| migu_pddl::check::check_domain(&d).map(|_| d))
        .unwrap_err()
        .to_string();
    assert!(e.contains("duplicate predicate `holding`"), "{e}");
}

#[test]
fn a_stream_function_without_arguments_needs_no_domain() {
    let s = parse_stream_file(
        "s.pddl",
        "(define (stream costs) (:function (TravelCost)) (:function (Dist ?a ?b) (and (Loc ?a) (Loc ?b))))",
    )
    .unwrap();
    assert_eq!(s.functions.len(), 2);
    assert_eq!(s.warnings.len(), 1);
    assert!(
        s.warnings[0].starts_with("s.pddl:1:24: `:function (travelcost)` has no domain"),
        "{}",
        s.warnings[0]
    );
    let e = parse_stream_file("s.pddl", "(define (stream costs) (:function (Dist ?a ?b)))")
        .unwrap_err()
        .to_string();
    assert!(e.contains("expected a domain"), "{e}");
}

/// The published TAMP benchmark's files: types used undeclared, a problem cut short of its
/// last `)`, an init fact naming an object that does not exist.
const STACKING: &str = "(define (domain stacking)
  (:requirements :strips)
  (:predicates (on-surface ?x - objs ?s - surface) (holding ?x - objs) (clear ?x - objs))
  (:action pickup
    :parameters (?ob - objs ?s - surface)
    :precondition (and (clear ?ob) (on-surface ?ob ?s))
    :effect (and (holding ?ob) (not (on-surface ?ob ?s)))))";

const CUT_SHORT: &str = "(define (problem two) (:domain stacking)
  (:objects table - surface a b - objs)
  (:init (on-surface a table) (on-surface b table) (clear a) (clear d))
  (:goal (holding a))
";

#[test]
fn undeclared_types_open_parentheses_and_unknown_init_objects_are_repaired_with_warnings() {
    let d = parse_domain("stacking.pddl", STACKING).unwrap();
    let w = d.warnings.join("\n");
    assert_eq!(d.warnings.len(), 2, "{w}");
    assert!(
        w.contains("stacking.pddl:3:33: type `objs` is used without a `:types` declaration"),
        "{w}"
    );
    assert!(w.contains("type `surface`"), "{w}");
    let mut p = parse_problem("two.pddl", CUT_SHORT).unwrap();
    assert_eq!(p.warnings.len(), 1, "{:?}", p.warnings);
    assert!(
        p.warnings[0].contains("two.pddl:1:1: the file ends with 1 `(` not closed"),
        "{:?}",
        p.warnings
    );
    assert!(migu_pddl::check::check_problem(&d, &p).is_err());
    let dropped = migu_pddl::check::repair_problem(&d, &mut p);
    assert_eq!(dropped.len(), 1, "{dropped:?}");
    assert!(
        dropped[0].contains(
            "two.pddl:3:69: `d` is not an object of the problem; the fact `(clear d)` is dropped"
        ),
        "{dropped:?}"
    );
    migu_pddl::check::check_problem(&d, &p).unwrap();
    let plan = solve(&d, &p, &SearchConfig::default()).unwrap();
    assert!(
        matches!(plan.outcome, migu_pddl::SearchOutcome::Plan { ref operators, .. } if operators.len() == 1)
    );
}

#[test]
fn a_stray_closing_parenthesis_is_still_refused() {
    let e = parse_problem("bad.pddl", "(define (problem x) (:domain d)))").unwrap_err();
    assert!(e.to_string().contains("unexpected `)`"), "{e}");
    let e = parse_problem("bad.pddl", "(define (problem x) (:domain d) (:init (on a").unwrap_err();
    assert!(!e.to_string().is_empty());
}

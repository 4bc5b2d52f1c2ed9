//! Bad input is refused with file, line, column and what was expected or is inconsistent.

use migu_pddl::{PddlError, parse_domain, parse_problem, parse_stream_file, solve};

const DOMAIN: &str = "(define (domain d)
  (:requirements :strips :typing)
  (:types box place)
  (:constants home - place)
  (:predicates (at ?b - box ?p - place) (free))
  (:action move
    :parameters (?b - box ?from ?to - place)
    :precondition (and (at ?b ?from) (free))
    :effect (and (at ?b ?to) (not (at ?b ?from)))))";

/// The error message of a domain text, after parsing and checking.
fn domain_error(text: &str) -> String {
    match parse_domain("d.pddl", text) {
        Err(e) => e.to_string(),
        Ok(d) => migu_pddl::check::check_domain(&d)
            .expect_err("expected an error")
            .to_string(),
    }
}

fn problem_error(text: &str) -> String {
    let d = parse_domain("d.pddl", DOMAIN).unwrap();
    match parse_problem("p.pddl", text) {
        Err(e) => e.to_string(),
        Ok(p) => migu_pddl::check::check_problem(&d, &p)
            .expect_err("expected an error")
            .to_string(),
    }
}

fn replace(from: &str, to: &str) -> String {
    assert!(DOMAIN.contains(from));
    DOMAIN.replacen(from, to, 1)
}

#[test]
fn unclosed_parenthesis_points_at_end_of_file() {
    // Two `)` short: more than the `(define` open, a mistake to report.
    let cut = DOMAIN.trim_end();
    let e = domain_error(&cut[..cut.len() - 2]);
    assert!(e.starts_with("d.pddl:9:"), "{e}");
    assert!(e.contains("not closed"), "{e}");
    // Only the `(define` left open (as published TAMP-benchmark files are): closed, with a
    // warning at the `(define`.
    let d = parse_domain("d.pddl", &cut[..cut.len() - 1]).unwrap();
    assert!(
        d.warnings
            .iter()
            .any(|w| w.starts_with("d.pddl:1:1: the file ends with 1 `(` not closed")),
        "{:?}",
        d.warnings
    );
}

#[test]
fn stray_closing_parenthesis() {
    let e = domain_error(&format!("{DOMAIN})"));
    assert!(e.starts_with("d.pddl:9:"), "{e}");
    assert!(e.contains("`)`"), "{e}");
}

#[test]
fn undeclared_predicate() {
    let e = domain_error(&replace("(free))\n    :effect", "(fre))\n    :effect"));
    assert_eq!(e, "d.pddl:8:39: undeclared predicate `fre`");
}

#[test]
fn wrong_arity() {
    let e = domain_error(&replace("(at ?b ?to)", "(at ?b)"));
    assert_eq!(
        e,
        "d.pddl:9:19: wrong arity: predicate `at` takes 2 argument(s), given 1"
    );
}

#[test]
fn unknown_type() {
    let e = domain_error(&replace("?to - place)", "?to - plaec)"));
    assert_eq!(e, "d.pddl:7:39: unknown type `plaec`");
}

#[test]
fn unbound_variable() {
    let e = domain_error(&replace("(not (at ?b ?from))", "(not (at ?c ?from))"));
    assert_eq!(e, "d.pddl:9:39: variable `?c` is not bound here");
}

#[test]
fn duplicate_action() {
    let text = DOMAIN.replacen(
        "(:action move",
        "(:action move :parameters () :effect (free))\n  (:action move",
        1,
    );
    let e = domain_error(&text);
    assert!(
        e.starts_with("d.pddl:7:12: duplicate action `move` (first declared at 6:12)"),
        "{e}"
    );
}

#[test]
fn unknown_section_says_what_is_expected() {
    let e = domain_error(&replace("(:types box place)", "(:typse box place)"));
    assert!(
        e.starts_with("d.pddl:3:3: unknown domain section `:typse`: expected"),
        "{e}"
    );
}

#[test]
fn missing_keyword_value() {
    let e = domain_error("(define (domain d) (:action a :parameters))");
    assert_eq!(e, "d.pddl:1:31: expected a value after `:parameters`");
}

#[test]
fn not_a_define_form() {
    let e = domain_error("(domain d)");
    assert_eq!(
        e,
        "d.pddl:1:1: expected `(define ...)`, found a list starting with `domain`"
    );
}

#[test]
fn undefined_object_in_problem() {
    let e = problem_error(
        "(define (problem p) (:domain d)\n (:objects b1 - box)\n (:init (at b1 garage))\n (:goal (free)))",
    );
    assert_eq!(e, "p.pddl:3:16: undefined object `garage`");
}

#[test]
fn unknown_type_of_object() {
    let e = problem_error(
        "(define (problem p) (:domain d)\n (:objects b1 - crate)\n (:init)\n (:goal (free)))",
    );
    assert_eq!(e, "p.pddl:2:17: unknown type `crate`");
}

#[test]
fn duplicate_object() {
    let e = problem_error(
        "(define (problem p) (:domain d)\n (:objects b1 b1 - box)\n (:init)\n (:goal (free)))",
    );
    assert_eq!(
        e,
        "p.pddl:2:15: duplicate object `b1` (first declared at 2:12)"
    );
}

#[test]
fn missing_goal() {
    let e = problem_error("(define (problem p) (:domain d) (:objects b1 - box) (:init))");
    assert!(e.contains("expected a `(:goal ...)` section"), "{e}");
}

#[test]
fn variable_in_init() {
    let e =
        problem_error("(define (problem p) (:domain d)\n (:init (at ?x home))\n (:goal (free)))");
    assert_eq!(
        e,
        "p.pddl:2:13: expected an object name, found variable `?x`"
    );
}

#[test]
fn non_utf8_file_is_refused() {
    let dir = std::env::temp_dir().join(format!("migu-pddl-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.pddl");
    std::fs::write(&path, b"(define (domain d)\n  (:predicates (p\xff)))").unwrap();
    let e = migu_pddl::read_file(&path).unwrap_err().to_string();
    assert!(
        e.ends_with("bad.pddl:2:18: the file is not valid UTF-8 text"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn numeric_conditions_are_refused_as_unsupported() {
    let text = "(define (domain n) (:functions (fuel))
      (:action a :parameters () :precondition (> (fuel) 1) :effect (decrease (fuel) 1)))";
    let d = parse_domain("n.pddl", text).unwrap();
    let p = parse_problem(
        "p.pddl",
        "(define (problem p) (:domain n) (:init (= (fuel) 3)) (:goal (and)))",
    )
    .unwrap();
    let err = solve(&d, &p, &Default::default()).unwrap_err();
    assert!(
        matches!(err, PddlError::Unsupported { line: 2, .. }),
        "{err}"
    );
}

#[test]
fn stream_file_errors() {
    let e = parse_stream_file("s.pddl", "(define (stream s)\n (:stream g :inputs (?a) :domain (P ?a) :outputs (?b) :certified (Q ?a ?c)))")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "s.pddl:2:72: variable `?c` is neither an input nor an output of stream `g`"
    );
    let e = parse_stream_file(
        "s.pddl",
        "(define (stream s) (:stream g :inputs (?a) :domian (P ?a)))",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("s.pddl:1:44: expected one of `:inputs`"),
        "{e}"
    );
    let e = parse_stream_file("s.pddl", "(define (stream s) (:stream g :inputs (?a ?a)))")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "s.pddl:1:43: variable `?a` is listed twice");
}

#[test]
fn problem_file_given_as_domain_is_refused() {
    let e = parse_domain("p.pddl", "(define (problem p) (:domain d) (:goal (and)))")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "p.pddl:1:1: expected a domain file, found a problem definition"
    );
}

#[test]
fn an_empty_list_as_a_number_is_refused_not_a_panic() {
    // Found by the mutation suite: `()` where a numeric expression belongs.
    let e = problem_error(
        "(define (problem p) (:domain d) (:objects b - box)
  (:init (at b home) (free)) (:goal (at b home)) (:metric minimize ()))",
    );
    assert!(e.starts_with("p.pddl:2:"), "{e}");
}

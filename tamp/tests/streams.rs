//! Binding stream declarations to implementations: every mismatch is an error with its place.

use migu_tamp::stream::{Batch, FnGenerator, Registry};

const STREAMS: &str = "(define (stream s)
  (:stream sample-pose :inputs (?o) :domain (Block ?o) :outputs (?p) :certified (Pose ?o ?p))
  (:stream test-free :inputs (?a ?p ?b ?q) :domain (and (Pose ?a ?p) (Pose ?b ?q))
    :certified (Free ?a ?p ?b ?q))
  (:function (Dist ?p ?q) (and (Conf ?p) (Conf ?q))))";

fn file() -> migu_pddl::stream::StreamFile {
    migu_pddl::parse_stream_file("s.pddl", STREAMS).unwrap()
}

#[test]
fn a_complete_registry_binds() {
    let mut r: Registry<f64> = Registry::new();
    r.stream("sample-pose", 1, 1, |_| {
        Ok(Box::new(FnGenerator(|| Batch::one(vec![1.0]))))
    });
    r.test("test-free", 4, |_, _| Ok(true));
    r.function("dist", 2, |_| 1.0);
    assert!(r.check(&file()).is_ok());
}

#[test]
fn missing_and_mismatched_implementations_are_reported_with_their_line() {
    let mut r: Registry<f64> = Registry::new();
    r.stream("sample-pose", 1, 2, |_| {
        Ok(Box::new(FnGenerator(Batch::done)))
    });
    r.function("dist", 2, |_| 1.0);
    let errors = r.check(&file()).unwrap_err();
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(errors[0].location.starts_with("s.pddl:2:"));
    assert!(
        errors[0].message.contains("1 input(s) and 1 output(s)"),
        "{}",
        errors[0].message
    );
    assert!(
        errors[1].location.starts_with("s.pddl:3:"),
        "{}",
        errors[1].location
    );
    assert!(errors[1].message.contains("has no implementation"));
}

/// A task whose goal needs one value of `make`, with `make` implemented by `next`.
fn verdict_of(next: fn() -> Batch<f64>) -> String {
    use migu_tamp::solver::{Solved, SolverConfig, TampProblem, solve};
    let domain = migu_pddl::parse_domain(
        "d.pddl",
        "(define (domain d) (:requirements :strips)
           (:predicates (Thing ?o) (Val ?o ?x) (Done))
           (:action finish :parameters (?o ?x) :precondition (Val ?o ?x) :effect (Done)))",
    )
    .unwrap();
    let problem = migu_pddl::parse_problem(
        "p.pddl",
        "(define (problem p) (:domain d) (:objects a) (:init (Thing a)) (:goal (Done)))",
    )
    .unwrap();
    let streams = migu_pddl::parse_stream_file(
        "s.pddl",
        "(define (stream s)
           (:stream make :inputs (?o) :domain (Thing ?o) :outputs (?x) :certified (Val ?o ?x)))",
    )
    .unwrap();
    let task = TampProblem {
        domain,
        streams,
        problem,
        values: Default::default(),
    };
    let mut r: Registry<f64> = Registry::new();
    r.stream("make", 1, 1, move |_| Ok(Box::new(FnGenerator(next))));
    let config = SolverConfig {
        time_limit: std::time::Duration::from_secs(20),
        ..Default::default()
    };
    match solve(&task, &r, &config).unwrap() {
        Solved::NoPlan(f) => f.reason,
        Solved::Plan(p) => panic!("no value is ever made, yet a plan: {:?}", p.steps),
    }
}

#[test]
fn a_stream_out_of_budget_is_not_a_proof_that_no_plan_exists_and_one_that_is_done_is() {
    let done = verdict_of(Batch::done);
    assert!(done.contains("no symbolic plan exists"), "{done}");
    let spent = verdict_of(Batch::spent);
    assert!(spent.contains("not a proof that none exists"), "{spent}");
    assert!(!spent.contains("no symbolic plan exists"), "{spent}");
}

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
        stages: Vec::new(),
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

/// A walk a → b → c → d along roads, each leg on a ticket a stream issues, with `stages` to
/// pass through on the way; asserts it took the roads in order.
fn walk(stages: &[&str]) -> migu_tamp::solver::TampSolution<f64> {
    use migu_tamp::solver::{Solved, SolverConfig, TampProblem, solve};
    let domain = migu_pddl::parse_domain(
        "d.pddl",
        "(define (domain walk) (:requirements :strips)
           (:predicates (At ?x) (Road ?x ?y) (Ticket ?x ?y ?t))
           (:action go :parameters (?x ?y ?t)
             :precondition (and (At ?x) (Ticket ?x ?y ?t))
             :effect (and (At ?y) (not (At ?x)))))",
    )
    .unwrap();
    let problem = migu_pddl::parse_problem(
        "p.pddl",
        "(define (problem p) (:domain walk) (:objects a b c d z)
           (:init (At a) (Road a b) (Road b c) (Road c d)) (:goal (At d)))",
    )
    .unwrap();
    let streams = migu_pddl::parse_stream_file(
        "s.pddl",
        "(define (stream s) (:stream issue :inputs (?x ?y) :domain (Road ?x ?y)
           :outputs (?t) :certified (Ticket ?x ?y ?t)))",
    )
    .unwrap();
    let stages = stages
        .iter()
        .map(|g| {
            let text = format!(
                "(define (problem s) (:domain walk) (:objects a b c d z) (:init) (:goal {g}))"
            );
            migu_pddl::parse_problem("stage.pddl", &text).unwrap().goal
        })
        .collect();
    let task = TampProblem {
        domain,
        streams,
        problem,
        values: Default::default(),
        stages,
    };
    let mut r: Registry<f64> = Registry::new();
    r.stream("issue", 2, 1, |_| {
        Ok(Box::new(FnGenerator(|| Batch::one(vec![1.0]))))
    });
    let config = SolverConfig {
        time_limit: std::time::Duration::from_secs(20),
        ..Default::default()
    };
    let plan = match solve(&task, &r, &config).unwrap() {
        Solved::Plan(p) => p,
        Solved::NoPlan(f) => panic!("the walk has a plan: {}", f.reason),
    };
    let legs: Vec<(&str, &str)> = plan
        .steps
        .iter()
        .map(|s| (s.args[0].as_str(), s.args[1].as_str()))
        .collect();
    assert_eq!(
        legs,
        [("a", "b"), ("b", "c"), ("c", "d")],
        "{:?}",
        plan.steps
    );
    plan
}

#[test]
fn a_staged_solve_passes_through_its_stages_and_names_each_stages_values_apart() {
    let plan = walk(&["(At b)", "(At c)"]);
    // Each leg's ticket is a value of its own, under a name no other stage used.
    let tickets: std::collections::BTreeSet<&str> =
        plan.steps.iter().map(|s| s.args[2].as_str()).collect();
    assert_eq!(tickets.len(), 3, "{:?}", plan.steps);
    assert!(
        tickets.iter().all(|t| plan.value(t).is_some()),
        "{:?}",
        plan.values
    );
}

#[test]
fn a_stage_that_cannot_be_reached_leaves_the_task_to_the_direct_solve() {
    // `walk` asserts the direct solve's plan: the roads in order.
    assert_eq!(walk(&["(At b)", "(At z)"]).steps.len(), 3);
}

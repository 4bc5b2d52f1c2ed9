//! Per-call cost of planning small tasks, as the TAMP solver calls the planner.

use criterion::{Criterion, criterion_group, criterion_main};
use migu_pddl::{Algorithm, SearchConfig, parse_domain, parse_problem, solve, solve_ground};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let task = migu_pddl::examples::line_task(6);
    for (name, algorithm) in [
        ("lama", Algorithm::Lama),
        ("lazy-ff", Algorithm::LazyFf),
        ("astar", Algorithm::Astar),
    ] {
        let cfg = SearchConfig {
            algorithm,
            ..SearchConfig::default()
        };
        c.bench_function(
            &format!("ground task, 10 actions, plan length 5 / {name}"),
            |b| b.iter(|| solve_ground(black_box(&task), &cfg)),
        );
    }
    // The same size of task from lifted PDDL, grounding included.
    let domain = parse_domain(
        "line",
        "(define (domain line) (:predicates (at ?x) (link ?x ?y))
           (:action go :parameters (?x ?y) :precondition (and (at ?x) (link ?x ?y))
                       :effect (and (at ?y) (not (at ?x)))))",
    )
    .unwrap();
    let problem = parse_problem(
        "line-6",
        "(define (problem line-6) (:domain line) (:objects s0 s1 s2 s3 s4 s5)
           (:init (at s0) (link s0 s1) (link s1 s0) (link s1 s2) (link s2 s1) (link s2 s3)
                  (link s3 s2) (link s3 s4) (link s4 s3) (link s4 s5) (link s5 s4))
           (:goal (at s5)))",
    )
    .unwrap();
    c.bench_function(
        "lifted task, 10 actions, plan length 5 / lama, grounding included",
        |b| {
            b.iter(|| {
                solve(
                    black_box(&domain),
                    black_box(&problem),
                    &SearchConfig::default(),
                )
                .unwrap()
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);

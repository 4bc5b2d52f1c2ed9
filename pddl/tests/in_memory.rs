//! Tasks built in code, as the TAMP solver builds them: no files, many small calls.

use migu_pddl::ast::{Atom, Condition, InitItem, Name, Problem, Term, Typed};
use migu_pddl::source::Source;
use migu_pddl::{SearchConfig, SearchOutcome, parse_domain, solve, solve_ground};

fn atom(pred: &str, args: &[&str]) -> Atom {
    Atom {
        predicate: Name::new(pred),
        args: args.iter().map(|a| Term::Const(Name::new(*a))).collect(),
        span: Default::default(),
    }
}

#[test]
fn problem_built_in_code_is_solved() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../domains/classical/stacks/domain.pddl"
    ))
    .unwrap();
    let domain = parse_domain("stacks", &text).unwrap();
    let blocks = ["a", "b", "c", "d"];
    let mut init = vec![InitItem::Fact(atom("handempty", &[]))];
    for b in blocks {
        init.push(InitItem::Fact(atom("ontable", &[b])));
        init.push(InitItem::Fact(atom("clear", &[b])));
    }
    let goal = Condition::And(vec![
        Condition::Atom(atom("on", &["a", "b"])),
        Condition::Atom(atom("on", &["b", "c"])),
        Condition::Atom(atom("on", &["c", "d"])),
    ]);
    let problem = Problem {
        name: Name::new("tower"),
        domain: Name::new("stacks"),
        requirements: vec![],
        objects: blocks.iter().map(|b| Typed::of(*b, "block")).collect(),
        init,
        goal,
        metric: None,
        source: Source::memory(),
        warnings: Vec::new(),
    };
    let plan = solve(&domain, &problem, &SearchConfig::default())
        .unwrap()
        .plan
        .expect("a plan");
    assert!(
        migu_pddl::validate::validate(&domain, &problem, &plan)
            .unwrap()
            .is_ok()
    );
    let optimal = SearchConfig {
        algorithm: migu_pddl::Algorithm::Astar,
        ..SearchConfig::default()
    };
    assert_eq!(
        solve(&domain, &problem, &optimal)
            .unwrap()
            .plan
            .map(|p| p.len()),
        Some(6)
    );
}

#[test]
fn undefined_object_in_code_is_an_error_not_a_panic() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../domains/classical/stacks/domain.pddl"
    ))
    .unwrap();
    let domain = parse_domain("stacks", &text).unwrap();
    let problem = Problem {
        name: Name::new("bad"),
        domain: Name::new("stacks"),
        requirements: vec![],
        objects: vec![Typed::of("a", "block")],
        init: vec![InitItem::Fact(atom("clear", &["zz"]))],
        goal: Condition::truth(),
        metric: None,
        source: Source::memory(),
        warnings: Vec::new(),
    };
    let err = solve(&domain, &problem, &SearchConfig::default()).unwrap_err();
    assert!(err.to_string().contains("undefined object `zz`"), "{err}");
}

#[test]
fn ground_task_built_in_code_is_solved_by_every_search() {
    let t = migu_pddl::examples::line_task(6);
    assert_eq!(t.operators.len(), 10);
    for algorithm in [
        migu_pddl::Algorithm::Lama,
        migu_pddl::Algorithm::LazyFf,
        migu_pddl::Algorithm::Astar,
    ] {
        let sol = solve_ground(
            &t,
            &SearchConfig {
                algorithm,
                ..SearchConfig::default()
            },
        );
        assert!(
            matches!(sol.outcome, SearchOutcome::Plan { cost: 5, .. }),
            "{algorithm:?}: {:?}",
            sol.outcome
        );
    }
}

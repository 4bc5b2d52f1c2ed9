//! Every example problem solved by every search, every plan re-checked by the validator.

use migu_pddl::ast::{Domain, Problem};
use migu_pddl::plan::{format_plan, parse_plan};
use migu_pddl::validate::validate;
use migu_pddl::{Algorithm, SearchConfig, SearchOutcome, parse_domain, parse_problem, solve};
use std::path::PathBuf;

fn classical(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../domains/classical")
        .join(rel)
}

fn load(dir: &str, problem: &str) -> (Domain, Problem) {
    let d = classical(&format!("{dir}/domain.pddl"));
    let p = classical(&format!("{dir}/{problem}.pddl"));
    let domain = parse_domain(
        &d.display().to_string(),
        &std::fs::read_to_string(&d).unwrap(),
    )
    .unwrap();
    let problem = parse_problem(
        &p.display().to_string(),
        &std::fs::read_to_string(&p).unwrap(),
    )
    .unwrap();
    (domain, problem)
}

const ALL: [Algorithm; 3] = [Algorithm::Lama, Algorithm::LazyFf, Algorithm::Astar];

/// Solves, then validates the plan through its IPC text (as a user's tool would read it).
fn solve_and_validate(dir: &str, problem: &str, algorithm: Algorithm) -> f64 {
    let (d, p) = load(dir, problem);
    let cfg = SearchConfig {
        algorithm,
        ..SearchConfig::default()
    };
    let sol = solve(&d, &p, &cfg).unwrap();
    let steps = sol
        .plan
        .clone()
        .unwrap_or_else(|| panic!("{dir}/{problem} with {algorithm:?}: {:?}", sol.outcome));
    let text = format_plan(&steps, sol.cost().unwrap(), false);
    let reread = parse_plan("plan", &text).unwrap();
    let valid = validate(&d, &p, &reread)
        .unwrap()
        .unwrap_or_else(|e| panic!("{dir}/{problem} {algorithm:?}: invalid plan: {e}"));
    assert_eq!(
        valid.cost,
        sol.cost().unwrap() as f64,
        "search and validator disagree on the cost"
    );
    valid.cost
}

#[test]
fn every_example_is_solved_and_valid_with_every_search() {
    for (dir, problem) in [
        ("porters", "p01"),
        ("porters", "p02"),
        ("stacks", "p01"),
        ("stacks", "p02"),
        ("switchboard", "p01"),
        ("irrigation", "p01"),
        ("courier", "p01"),
    ] {
        for a in ALL {
            solve_and_validate(dir, problem, a);
        }
    }
}

#[test]
fn astar_finds_optimal_costs() {
    // Optima worked out by hand (see the problem files' comments).
    assert_eq!(solve_and_validate("courier", "p01", Algorithm::Astar), 8.0);
    assert_eq!(solve_and_validate("stacks", "p01", Algorithm::Astar), 6.0);
    assert_eq!(solve_and_validate("porters", "p01", Algorithm::Astar), 9.0);
    assert_eq!(
        solve_and_validate("switchboard", "p01", Algorithm::Astar),
        3.0
    );
    assert_eq!(
        solve_and_validate("irrigation", "p01", Algorithm::Astar),
        5.0
    );
}

#[test]
fn lama_is_cost_aware() {
    // Plain FF with unit costs takes the direct 10-unit road; LAMA's cost-plus-one heuristics do not.
    assert!(solve_and_validate("courier", "p01", Algorithm::Lama) < 12.0);
}

#[test]
fn unsolvable_task_is_reported_as_such() {
    let (d, p) = load("vault", "p01");
    for a in ALL {
        let sol = solve(
            &d,
            &p,
            &SearchConfig {
                algorithm: a,
                ..SearchConfig::default()
            },
        )
        .unwrap();
        assert_eq!(sol.outcome, SearchOutcome::Unsolvable, "{a:?}");
        assert!(sol.plan.is_none());
    }
}

#[test]
fn expansion_limit_is_honoured() {
    let (d, p) = load("stacks", "p02");
    let sol = solve(
        &d,
        &p,
        &SearchConfig {
            algorithm: Algorithm::Astar,
            max_expansions: Some(3),
            ..SearchConfig::default()
        },
    )
    .unwrap();
    assert_eq!(sol.outcome, SearchOutcome::ExpansionLimit);
}

#[test]
fn same_input_gives_the_same_plan() {
    for a in ALL {
        let (d, p) = load("porters", "p02");
        let first = solve(
            &d,
            &p,
            &SearchConfig {
                algorithm: a,
                ..SearchConfig::default()
            },
        )
        .unwrap()
        .plan;
        for _ in 0..3 {
            let again = solve(
                &d,
                &p,
                &SearchConfig {
                    algorithm: a,
                    ..SearchConfig::default()
                },
            )
            .unwrap()
            .plan;
            assert_eq!(first, again, "{a:?}");
        }
    }
}

#[test]
fn statistics_describe_the_task() {
    let (d, p) = load("irrigation", "p01");
    let sol = solve(&d, &p, &SearchConfig::default()).unwrap();
    let s = &sol.statistics;
    assert!(s.derived_facts >= 5, "wet(n) for five nodes is derived");
    assert!(s.axioms > 0 && s.operators > 0 && s.search.expansions > 0 && s.search.landmarks > 0);
}

#[test]
fn the_anytime_phase_ends_at_the_optimum_on_small_tasks() {
    // With the clock as its only budget, LAMA improves until the search below its best plan
    // comes back empty, so it ends with A*'s optimal cost, with and without action costs.
    for (dir, problem, optimum) in [
        ("courier", "p01", 8),
        ("stacks", "p01", 6),
        ("porters", "p01", 9),
        ("irrigation", "p01", 5),
    ] {
        let (d, p) = load(dir, problem);
        let sol = solve(
            &d,
            &p,
            &SearchConfig {
                algorithm: Algorithm::Lama,
                time_limit: Some(std::time::Duration::from_secs(120)),
                anytime: true,
                ..SearchConfig::default()
            },
        )
        .unwrap();
        assert_eq!(sol.cost(), Some(optimum), "{dir}/{problem}");
        let steps = sol.plan.unwrap();
        let valid = validate(&d, &p, &steps).unwrap().unwrap();
        assert_eq!(valid.cost, optimum as f64, "{dir}/{problem}");
    }
}

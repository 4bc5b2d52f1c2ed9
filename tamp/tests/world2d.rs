//! PDDLStream's 2D `continuous_tamp` domain and streams, unchanged, on our `tight` and
//! `blocked` problems: every seed solved by both algorithms, plans replayed geometrically.

use migu_tamp::solver::{SolverAlgorithm, SolverConfig, solve};
use migu_tamp::world2d::World2d;
use std::time::Duration;

fn world(name: &str) -> World2d {
    let path = format!(
        "{}/../domains/continuous_tamp/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    World2d::from_json(&path, &std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn config(algorithm: SolverAlgorithm, seed: u64) -> SolverConfig {
    SolverConfig {
        time_limit: Duration::from_secs(60),
        ..World2d::config(seed, algorithm)
    }
}

#[test]
fn tight_and_blocked_are_solved_by_both_algorithms_for_every_seed() {
    for name in ["tight", "blocked"] {
        let w = world(name);
        let task = w.task().unwrap();
        let reg = w.registry();
        for alg in [SolverAlgorithm::Adaptive, SolverAlgorithm::Incremental] {
            for seed in 0..5 {
                let plan = solve(&task, &reg, &config(alg, seed))
                    .unwrap()
                    .into_result()
                    .unwrap_or_else(|f| panic!("{name} {alg:?} seed {seed}: {}", f.reason));
                w.replay(&plan)
                    .unwrap_or_else(|e| panic!("{name} {alg:?} seed {seed}: replay: {e}"));
                assert!(plan.cost > 0.0);
            }
        }
    }
}

#[test]
fn blocked_moves_b_out_of_the_goal_before_placing_a() {
    let w = world("blocked");
    let plan = solve(
        &w.task().unwrap(),
        &w.registry(),
        &config(SolverAlgorithm::Adaptive, 0),
    )
    .unwrap()
    .into_result()
    .unwrap();
    // B stands in the goal region: it must be picked before A's final placement there.
    let pick_b = plan
        .steps
        .iter()
        .position(|s| s.action == "pick" && s.args[1] == "b")
        .expect("B is moved");
    let last_place_a = plan
        .steps
        .iter()
        .rposition(|s| s.action == "place" && s.args[1] == "a")
        .expect("A is placed");
    assert!(pick_b < last_place_a, "{:?}", plan.steps);
}

#[test]
fn the_same_seed_gives_the_same_plan() {
    let w = world("tight");
    let (task, reg) = (w.task().unwrap(), w.registry());
    for alg in [SolverAlgorithm::Adaptive, SolverAlgorithm::Incremental] {
        let a = solve(&task, &reg, &config(alg, 3))
            .unwrap()
            .into_result()
            .unwrap();
        let b = solve(&task, &reg, &config(alg, 3))
            .unwrap()
            .into_result()
            .unwrap();
        assert_eq!(a.steps, b.steps);
        assert_eq!(a.values, b.values);
    }
}

#[test]
fn an_unreachable_goal_ends_within_its_limit_with_the_failing_stream() {
    // A goal region narrower than a block. Containment is also a test of poses sampled in
    // other regions, so optimism never runs out: the solver stops at its limit and names
    // the stream that kept failing.
    let text = r#"{"blocks": {"A": 0.0}, "regions": {"ground": [-10, 10], "slot": [5, 6.5]},
                   "robot": [-5, 6], "goal": {"A": "slot"}, "feasible": false}"#;
    let w = World2d::from_json("slot.json", text).unwrap();
    let cfg = SolverConfig {
        time_limit: Duration::from_secs(2),
        ..config(SolverAlgorithm::Adaptive, 0)
    };
    let failure = solve(&w.task().unwrap(), &w.registry(), &cfg)
        .unwrap()
        .into_result()
        .unwrap_err();
    assert!(failure.reason.contains("t-region"), "{}", failure.reason);
}

#[test]
fn bad_world_files_name_the_field() {
    let e = World2d::from_json("w.json", r#"{"blocks": {"A": "x"}}"#)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("w.json: blocks.A:") && e.contains("line 1 column"),
        "{e}"
    );
    let e = World2d::from_json(
        "w.json",
        r#"{"blocks": {"A": 0}, "regions": {"g": [0, 4]}, "robot": [0, 6], "goal": {"A": "h"}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("goal.A: no region named `h`"), "{e}");
}

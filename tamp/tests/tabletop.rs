//! The fixed tabletop scenes: plans that pass the independent replay (symbolic and
//! geometric, goal included), determinism under a seed, and a clear "no plan".

use migu_tamp::manipulation::{PlanningOptions, SceneOutcome, plan_scene};
use migu_tamp::scene::Scene;

mod support;

use support::config;

fn scene(name: &str) -> Scene {
    support::scene("tabletop", name)
}

fn solved(name: &str, seed: u64) -> migu_tamp::manipulation::ScenePlan {
    match plan_scene(&scene(name), &config(seed), &PlanningOptions::default()).unwrap() {
        SceneOutcome::Plan(p) => p,
        SceneOutcome::NoPlan(f) => panic!("{name}: no plan: {}", f.reason),
        SceneOutcome::ReplayFailed(why) => panic!("{name}: replay failed: {why}"),
    }
}

#[test]
fn the_solved_scenes_give_replayed_plans() {
    for (name, min_steps) in [
        ("01_pick_place", 4),
        ("02_blocked", 6),
        ("03_near", 4),
        ("04_stack", 12),
        ("05_sort", 16),
        ("06_clutter", 8),
        ("07_blocksworld", 16),
        ("08_packed", 20),
    ] {
        let p = solved(name, 0);
        assert!(
            p.steps.len() >= min_steps,
            "{name}: {} steps",
            p.steps.len()
        );
        // Every motion carries a timed trajectory.
        for s in p.steps.iter().filter(|s| s.action.starts_with("move")) {
            let t = s.args.last().unwrap();
            let v = serde_json::to_value(&s.values[t]).unwrap();
            assert!(
                v["timed"]["points"]
                    .as_array()
                    .is_some_and(|a| a.len() >= 2),
                "{name}"
            );
        }
    }
}

#[test]
fn blocked_retrieval_moves_the_blocker_before_taking_the_bottle() {
    let p = solved("02_blocked", 0);
    let picks: Vec<&str> = p
        .steps
        .iter()
        .filter(|s| s.action == "pick")
        .map(|s| s.args[0].as_str())
        .collect();
    assert_eq!(picks.first(), Some(&"blocker"), "{picks:?}");
    assert_eq!(picks.last(), Some(&"bottle"), "{picks:?}");
}

#[test]
fn blocksworld_clears_a_block_before_picking_it() {
    // `d` starts on `b`, and `b` must go onto `a`: `d` has to come off first.
    let p = solved("07_blocksworld", 0);
    let first = |o: &str| {
        p.steps
            .iter()
            .position(|s| s.action == "pick" && s.args[0] == o)
            .unwrap_or_else(|| panic!("{o} is never picked"))
    };
    assert!(first("d") < first("b"));
}

#[test]
fn the_same_seed_gives_the_same_plan() {
    for name in ["01_pick_place", "03_near"] {
        let a = serde_json::to_string(&solved(name, 7).steps).unwrap();
        let b = serde_json::to_string(&solved(name, 7).steps).unwrap();
        assert_eq!(a, b, "{name}");
    }
}

#[test]
fn the_infeasible_scene_ends_with_no_plan_and_its_reason() {
    let s = scene("09_infeasible");
    assert!(!s.feasible);
    match plan_scene(&s, &config(0), &PlanningOptions::default()).unwrap() {
        SceneOutcome::NoPlan(f) => {
            assert!(f.reason.contains("no symbolic plan"), "{}", f.reason);
            assert!(f.reason.contains("sample-place"), "{}", f.reason);
        }
        other => panic!("expected no plan, got {other:?}"),
    }
}

#[test]
fn a_goal_on_an_unknown_object_is_refused() {
    let mut s = scene("01_pick_place");
    s.goal = vec!["(on teapot left)".into()];
    let e = plan_scene(&s, &config(0), &PlanningOptions::default()).unwrap_err();
    assert!(e.to_string().contains("teapot"), "{e}");
}

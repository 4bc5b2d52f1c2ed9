//! A plan over time: what a viewer draws must be the plan the replay passed.

mod support;

use migu_tamp::manipulation::{
    PlanningOptions, SceneOutcome, ScenePlan, Timeline, WrittenPlan, plan_scene, timeline_written,
};
use migu_tamp::scene::Scene;
use nalgebra::Isometry3;
use support::{config, scene};

fn planned(s: &Scene) -> ScenePlan {
    match plan_scene(s, &config(0), &PlanningOptions::default()).unwrap() {
        SceneOutcome::Plan(p) => p,
        _ => panic!("no plan"),
    }
}

/// The plan written as `migu plan --out` writes it, read back and laid out in time.
fn timeline_of(s: &Scene, p: &ScenePlan) -> Timeline {
    let text = serde_json::to_string(p).unwrap();
    let written = WrittenPlan::from_json("plan.json", &text).unwrap();
    timeline_written(s, &written, "plan.json", 30.0).unwrap()
}

fn near(a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
    (a.translation.vector - b.translation.vector).norm() < 1e-6
        && a.rotation.angle_to(&b.rotation) < 1e-6
}

fn check_common(s: &Scene, p: &ScenePlan, t: &Timeline) {
    assert_eq!(t.actions.len(), p.steps.len());
    assert!(t.samples.windows(2).all(|w| w[0].time <= w[1].time));
    assert!(
        t.samples
            .windows(2)
            .all(|w| w[1].time - w[0].time <= 1.0 / 30.0 + 1e-9)
    );
    for (a, b) in t.actions.iter().zip(t.actions.iter().skip(1)) {
        assert_eq!(a.end, b.start, "actions run back to back");
        assert!(a.end > a.start, "`{}` takes time", a.action);
    }
    assert!((t.duration() - t.actions.last().unwrap().end).abs() < 1e-9);
    // Where the objects end is where the replay found them.
    let end = t.samples.last().unwrap();
    for (name, pose) in &p.final_state.poses {
        assert!(
            near(&end.objects[name], &pose.isometry()),
            "`{name}` ends where the replay put it"
        );
    }
    // At the start, the scene as given.
    for o in &s.objects {
        assert!(near(
            &t.samples[0].objects[&o.name.to_lowercase()],
            &o.pose.isometry()
        ));
    }
}

#[test]
fn a_tabletop_plan_moves_the_object_with_the_hand_and_leaves_it_where_it_was_placed() {
    let s = scene("tabletop", "01_pick_place");
    let p = planned(&s);
    let t = timeline_of(&s, &p);
    check_common(&s, &p, &t);
    let pick = t.actions.iter().find(|a| a.action == "pick").unwrap();
    let place = t.actions.iter().find(|a| a.action == "place").unwrap();
    let object = pick.args[0].to_lowercase();
    let during = |from: f64, to: f64| {
        t.samples
            .iter()
            .filter(move |x| x.time > from && x.time < to)
    };
    // Before the pick's grasp the object stands still; between the pick and the place it
    // moves (carried), and after the place it stands still again.
    let start = t.samples[0].objects[&object];
    assert!(during(0.0, pick.start).all(|x| near(&x.objects[&object], &start)));
    let carried: Vec<_> = during(pick.end, place.start)
        .map(|x| x.objects[&object])
        .collect();
    assert!(
        carried.iter().any(|o| !near(o, &start)),
        "the object is carried"
    );
    let placed = t.samples.last().unwrap().objects[&object];
    assert!(during(place.end, f64::INFINITY).all(|x| near(&x.objects[&object], &placed)));
    // The arm moves: joints differ across the plan.
    assert!(t.samples.iter().any(|x| x.joints != t.samples[0].joints));
}

#[test]
fn a_mobile_plan_drives_the_base_where_the_plan_puts_it() {
    let s = scene("mobile", "02_table_to_table");
    let p = planned(&s);
    let t = timeline_of(&s, &p);
    check_common(&s, &p, &t);
    let drive = t
        .actions
        .iter()
        .find(|a| a.action.contains("base"))
        .expect("a base motion");
    let before = t.samples.iter().rfind(|x| x.time <= drive.start).unwrap();
    let after = t.samples.iter().find(|x| x.time >= drive.end).unwrap();
    let moved = (after.base.translation.vector - before.base.translation.vector).norm();
    assert!(moved > 0.05, "the base moves {moved} m");
    // The root stays at its height.
    let z = s.robot.base.isometry().translation.z;
    assert!(
        t.samples
            .iter()
            .all(|x| (x.base.translation.z - z).abs() < 1e-9)
    );
}

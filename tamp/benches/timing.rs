//! Timing one planned path of Fetch's arm and torso on the shipped table scene: the
//! stop-and-go trapezoids (the baseline) against blends and TOPP-RA, in one invocation.

use criterion::{Criterion, criterion_group, criterion_main};
use migu_robots::Robot;
use migu_tamp::motion::{
    DEFAULT_DEVIATION, RrtOptions, plan_motion, time_optimal, time_parameterize,
};
use migu_tamp::{Checker, Scene};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::fetch().unwrap();
    let scene = Scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../domains/scenes/table_box.json"
    )))
    .unwrap();
    let start = Checker::new(&robot, &scene, "arm_with_torso")
        .unwrap()
        .start();
    let goal = vec![0.3, 0.2, 0.3, 0.0, 1.2, 0.0, 1.2, 0.0];
    let m = plan_motion(
        &robot,
        &scene,
        "arm_with_torso",
        &start,
        std::slice::from_ref(&goal),
        &RrtOptions::default(),
    )
    .unwrap();
    let g = robot.group("arm_with_torso").unwrap();
    let path = m.path;
    let deviations = vec![DEFAULT_DEVIATION; path.len()];
    c.bench_function("timing, table scene path, stop-and-go", |b| {
        b.iter(|| black_box(time_parameterize(g, black_box(&path), 2.0)))
    });
    c.bench_function("timing, table scene path, blended time-optimal", |b| {
        b.iter(|| black_box(time_optimal(g, black_box(&path), 2.0, &deviations)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

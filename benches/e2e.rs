//! The latency of `migu run` on a shipped tabletop task, by stage: grounding (depth,
//! keyframes, fusion, decision, the scene goal) and planning (the TAMP solver and the
//! replay), as `migu run` does them.

use criterion::{Criterion, criterion_group, criterion_main};
use migu::e2e::contract::bind;
use migu::e2e::run::{RunOptions, ground_in_scene};
use migu::e2e::truth::{Task, TruthfulAnswers};
use migu_grounding::observation::Observation;
use migu_tamp::manipulation::plan_scene;
use migu_tamp::scene::Scene;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("domains/e2e/tabletop_bottles/r1");
    let task = Task::load(&dir).unwrap();
    let scene = Scene::load(&task.scene).unwrap();
    let mut obs = Observation::load(&task.observation).unwrap();
    bind(&mut obs, &scene, "observation").unwrap();
    let options = RunOptions::default();
    let goal = || {
        let mut answers = TruthfulAnswers::new(&obs, &task.truth);
        ground_in_scene(&scene, &obs, &options.grounding, None, &mut answers).unwrap()
    };
    let mut group = c.benchmark_group("migu run, tabletop_bottles/r1");
    group.sample_size(20);
    group.bench_function("grounding (observation to scene goal)", |b| {
        b.iter(|| black_box(goal()))
    });
    let planned = goal().2.unwrap().apply(&scene);
    group.bench_function("planning (goal to replayed plan)", |b| {
        b.iter(|| black_box(plan_scene(&planned, &options.solver, &options.planning).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

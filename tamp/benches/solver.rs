//! The TAMP solver, whole solves in-process: PDDLStream's 2D `tight` and `blocked` problems
//! with both algorithms (seed 0), and the demo tabletop scene (pick a bottle, place it left).
//! Compare with PDDLStream's whole-process times in the issue (0.37 s and 0.60 s).

use criterion::{Criterion, criterion_group, criterion_main};
use migu_tamp::manipulation::{PlanningOptions, SceneOutcome, plan_scene};
use migu_tamp::scene::Scene;
use migu_tamp::solver::{Solved, SolverAlgorithm, solve};
use migu_tamp::world2d::World2d;
use std::hint::black_box;

fn root(rel: &str) -> String {
    format!("{}/../{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("tamp");
    group.sample_size(20);
    for name in ["tight", "blocked"] {
        let path = root(&format!("domains/continuous_tamp/{name}.json"));
        let world = World2d::from_json(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
        let task = world.task().unwrap();
        let registry = world.registry();
        for algorithm in [SolverAlgorithm::Adaptive, SolverAlgorithm::Incremental] {
            let config = World2d::config(0, algorithm);
            group.bench_function(format!("2d {name} {algorithm:?}"), |b| {
                b.iter(|| {
                    black_box(matches!(
                        solve(&task, &registry, &config).unwrap(),
                        Solved::Plan(_)
                    ))
                })
            });
        }
    }
    let scene = Scene::load(std::path::Path::new(&root(
        "domains/tabletop/scenes/01_pick_place.json",
    )))
    .unwrap();
    let config = migu_tamp::solver::SolverConfig::default();
    group.bench_function("tabletop pick and place, adaptive", |b| {
        b.iter(|| {
            black_box(matches!(
                plan_scene(&scene, &config, &PlanningOptions::default()).unwrap(),
                SceneOutcome::Plan(_)
            ))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

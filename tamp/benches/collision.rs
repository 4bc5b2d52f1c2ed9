//! Validity check, segment check and one RRT-Connect query for Fetch on the shipped
//! table scene (`domains/scenes/table_box.json`, MotionBenchMaker-like: a table, a post
//! and a bottle in front of the robot).

use criterion::{Criterion, criterion_group, criterion_main};
use migu_robots::Robot;
use migu_tamp::motion::{RrtOptions, rrt_connect};
use migu_tamp::{Checker, Scene};
use rand::SeedableRng;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::fetch().unwrap();
    let scene = Scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../domains/scenes/table_box.json"
    )))
    .unwrap();
    let mut checker = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
    let g = checker.group().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let qs: Vec<Vec<f64>> = (0..1024).map(|_| g.sample(&mut rng)).collect();
    let mut i = 0;
    c.bench_function(
        "fetch validity check, table scene, random configurations",
        |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                black_box(checker.is_valid(black_box(&qs[i])))
            })
        },
    );
    let valid: Vec<&Vec<f64>> = qs.iter().filter(|q| checker.is_valid(q)).collect();
    c.bench_function(
        "fetch validity check, table scene, valid configurations",
        |b| {
            b.iter(|| {
                i = (i + 1) % valid.len();
                black_box(checker.is_valid(black_box(valid[i])))
            })
        },
    );
    let start = checker.start();
    c.bench_function("fetch segment check, 0.5 rad at 0.01 resolution", |b| {
        b.iter(|| {
            i = (i + 1) % valid.len();
            let mut to = start.clone();
            to[1] += 0.5 * if i % 2 == 0 { 1.0 } else { -1.0 };
            black_box(checker.segment_valid(&start, &to, 0.01))
        })
    });
    let goal = vec![0.3, 0.2, 0.3, 0.0, 1.2, 0.0, 1.2, 0.0];
    let mut seed = 0;
    c.bench_function("fetch rrt-connect query, tuck to table", |b| {
        b.iter(|| {
            seed += 1;
            let o = RrtOptions {
                seed,
                ..RrtOptions::default()
            };
            black_box(rrt_connect(&mut checker, &start, std::slice::from_ref(&goal), &o).is_ok())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

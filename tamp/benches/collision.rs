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
    // Free segments 0.5 long in joint space (about 50 configurations each at 0.01).
    let free: Vec<(Vec<f64>, Vec<f64>)> = valid
        .windows(2)
        .filter_map(|w| {
            let d = w[0]
                .iter()
                .zip(w[1])
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            let b: Vec<f64> = w[0]
                .iter()
                .zip(w[1])
                .map(|(x, y)| x + (y - x) * (0.5 / d).min(1.0))
                .collect();
            checker
                .segment_valid(w[0], &b, 0.01)
                .then(|| (w[0].clone(), b))
        })
        .collect();
    c.bench_function("fetch segment check, free 0.5 segments at 0.01", |b| {
        b.iter(|| {
            i = (i + 1) % free.len();
            black_box(checker.segment_valid(&free[i].0, &free[i].1, 0.01))
        })
    });
    let start = checker.start();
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

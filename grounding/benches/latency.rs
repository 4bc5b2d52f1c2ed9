//! One 640x480 depth frame with 10 candidates to belief and decision: back-projection of
//! the masked pixels, the geometric likelihood of every such point, fusion and the decision.

use criterion::{Criterion, criterion_group, criterion_main};
use migu_grounding::decision::{DecisionParams, decide};
use migu_grounding::observation::Camera;
use migu_grounding::{Candidate, GestureModel, GestureNoise, Pointing, Semantics, fuse};
use nalgebra::{Matrix3, Point3, Unit, Vector3};
use std::collections::BTreeMap;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let (w, h) = (640usize, 480usize);
    let cam = Camera {
        fx: 525.0,
        fy: 525.0,
        cx: 319.5,
        cy: 239.5,
        width: w,
        height: h,
        xyz: None,
        quaternion: None,
        scene_camera: None,
    };
    // A tilted plane 1-3 m away.
    let depth: Vec<f64> = (0..w * h)
        .map(|i| 1.0 + 2.0 * (i / w) as f64 / h as f64)
        .collect();
    // Ten 100 x 90 boxes: 90,000 masked pixels in all.
    let boxes: Vec<(usize, usize)> = (0..10)
        .map(|k| (20 + (k % 5) * 120, 60 + (k / 5) * 200))
        .collect();
    let pointing = Pointing {
        eye: Point3::new(0.3, -0.4, 0.0),
        fingertip: Point3::new(0.25, -0.1, 0.5),
        direction: Unit::new_normalize(Vector3::new(-0.2, 0.3, 1.0)),
        fit_covariance: Matrix3::identity() * 1e-3,
    };
    let attrs: Vec<BTreeMap<String, String>> = (0..10)
        .map(|k| {
            [(
                "color".to_string(),
                ["red", "blue", "green"][k % 3].to_string(),
            )]
            .into_iter()
            .collect()
        })
        .collect();
    c.bench_function(
        "640x480 frame, 10 candidates: points, belief and decision",
        |b| {
            b.iter(|| {
                let pose = cam.pose();
                let mut points = Vec::new();
                let mut cands = Vec::new();
                for (k, &(x0, y0)) in boxes.iter().enumerate() {
                    let mut idx = Vec::new();
                    for v in y0..y0 + 90 {
                        for u in x0..x0 + 100 {
                            idx.push(points.len());
                            points.push(cam.back_project_from(
                                &pose,
                                u as f64 + 0.5,
                                v as f64 + 0.5,
                                depth[v * w + u],
                            ));
                        }
                    }
                    cands.push(Candidate {
                        label: format!("c{k}"),
                        confidence: 0.5,
                        points: idx,
                    });
                }
                let belief = fuse(
                    &points,
                    &cands,
                    Some(&pointing),
                    &GestureModel::Geometric,
                    &GestureNoise::default(),
                    Semantics::Confidence,
                );
                black_box(decide(
                    &belief.hypotheses,
                    &attrs,
                    "put it there",
                    &DecisionParams::default(),
                ))
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);

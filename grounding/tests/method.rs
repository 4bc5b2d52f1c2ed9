//! The method's equations against independent computations and hand-worked cases.

use migu_grounding::decision::{Decision, DecisionParams, decide, prune, queries, query_value};
use migu_grounding::likelihood::{log_map, tangent_basis};
use migu_grounding::{Candidate, GestureModel, GestureNoise, Pointing, Semantics, fuse};
use nalgebra::{Matrix2, Matrix3, Point3, Unit, Vector2, Vector3};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use std::collections::BTreeMap;

fn pointing_at(target: Point3<f64>) -> Pointing {
    let eye = Point3::new(0.0, 0.0, 1.6);
    let fingertip = Point3::new(0.35, 0.12, 1.3);
    Pointing {
        eye,
        fingertip,
        direction: Unit::new_normalize(target - fingertip),
        fit_covariance: Matrix3::zeros(),
    }
}

/// Samples the generative model of equations (2)-(3) and compares the spread of the
/// resulting directions, in tangent coordinates, with the closed-form C_geo.
#[test]
fn tangent_covariance_matches_monte_carlo() {
    let noise = GestureNoise::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let targets = [
        Point3::new(0.7, 0.3, 1.1),
        Point3::new(1.5, -0.4, 0.8),
        Point3::new(2.8, 1.0, 0.2),
        Point3::new(0.5, 0.45, 1.0),
    ];
    for x in targets {
        let p = pointing_at(x);
        assert!((x - p.fingertip).norm() > 0.3);
        let t = p.tangent(&x, &noise).unwrap();
        let e = p.eye;
        let d = (x - e).norm();
        let u = (x - e) / d;
        let proj = Matrix3::identity() - u * u.transpose();
        let n = 200_000;
        let mut sum = Matrix2::zeros();
        for _ in 0..n {
            let g: Vector3<f64> = Vector3::from_fn(|_, _| StandardNormal.sample(&mut rng));
            let du = proj * g * noise.sigma_u;
            let dd: f64 = StandardNormal.sample(&mut rng);
            let y = e + (u + du) * (d + dd * noise.alpha_d * d) - p.fingertip;
            let z: Vector2<f64> = t.basis.transpose() * log_map(&t.mu, &y.normalize());
            sum += z * z.transpose();
        }
        let sample = sum / n as f64;
        let rel = (sample - t.geometric).norm() / t.geometric.norm();
        assert!(
            rel < 0.05,
            "target {x:?}: closed form {} vs sampled {} ({rel:.3})",
            t.geometric,
            sample
        );
    }
}

#[test]
fn log_map_matches_a_direct_computation() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for k in 0..1000 {
        let mu: Vector3<f64> = Vector3::from_fn(|_, _| StandardNormal.sample(&mut rng)).normalize();
        let mut tiny = || -> Vector3<f64> {
            Vector3::from_fn(|_, _| {
                let s: f64 = StandardNormal.sample(&mut rng);
                1e-9 * s
            })
        };
        // Nearly along mu, nearly opposite it (where acos of the cosine loses digits), or any.
        let g: Vector3<f64> = if k % 10 == 0 {
            (mu + tiny()).normalize()
        } else if k % 10 == 5 {
            (-mu + tiny()).normalize()
        } else {
            Vector3::from_fn(|_, _| StandardNormal.sample(&mut rng)).normalize()
        };
        let v = log_map(&mu, &g);
        // Tangent, with length the angle, and the exponential map takes it back to g.
        assert!(v.dot(&mu).abs() < 1e-9);
        let angle = mu.dot(&g).clamp(-1.0, 1.0).acos();
        assert!((v.norm() - angle).abs() < 1e-7, "{} vs {angle}", v.norm());
        let back = if v.norm() > 1e-12 {
            mu * v.norm().cos() + v / v.norm() * v.norm().sin()
        } else {
            mu
        };
        assert!((back - g).norm() < 1e-7);
    }
    let mu = Vector3::z();
    assert_eq!(log_map(&mu, &mu), Vector3::zeros());
    assert!(
        (log_map(&mu, &-mu).norm() - std::f64::consts::PI).abs() < 1e-12,
        "antipodal points are π apart"
    );
    let b = tangent_basis(&mu);
    assert!(
        (b.transpose() * b - Matrix2::identity()).norm() < 1e-12
            && (b.transpose() * mu).norm() < 1e-12
    );
}

/// Equation (9) from the tangent-plane quantities with nalgebra's matrices: what the
/// scalar form of `log_likelihood` must equal.
fn likelihood_from_tangent(p: &Pointing, x: &Point3<f64>, noise: &GestureNoise) -> f64 {
    let Some(t) = p.tangent(x, noise) else {
        return f64::NEG_INFINITY;
    };
    let det = t.total.determinant();
    let inv = t.total.try_inverse().unwrap();
    let m = (t.residual.transpose() * inv * t.residual)[0];
    -0.5 * m - (2.0 * std::f64::consts::PI).ln() - 0.5 * det.ln()
}

#[test]
fn the_scalar_likelihood_is_equation_9_from_the_tangent_plane() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let mut normal = |s: f64| -> f64 {
        let v: f64 = StandardNormal.sample(&mut rng);
        v * s
    };
    let noise = GestureNoise::default();
    for k in 0..2000 {
        let eye = Point3::new(normal(1.0), normal(1.0), 1.5 + normal(0.2));
        let fingertip = eye + Vector3::new(normal(0.3), normal(0.3), normal(0.3));
        let a = Matrix3::from_fn(|_, _| normal(0.03));
        let p = Pointing {
            eye,
            fingertip,
            direction: Unit::new_normalize(Vector3::new(normal(1.0), normal(1.0), normal(1.0))),
            // Every other one without fit noise; the rest positive definite.
            fit_covariance: if k % 2 == 0 {
                Matrix3::zeros()
            } else {
                a * a.transpose()
            },
        };
        // Points anywhere, some along the observed direction and one straight behind it.
        let x = match k % 4 {
            0 => fingertip + p.direction.into_inner() * (0.5 + normal(1.0).abs()),
            1 => fingertip - p.direction.into_inner() * 0.8,
            _ => fingertip + Vector3::new(normal(2.0), normal(2.0), normal(2.0)),
        };
        let (fast, reference) = (
            p.log_likelihood(&x, &noise),
            likelihood_from_tangent(&p, &x, &noise),
        );
        assert!(
            (fast - reference).abs() <= 1e-7 * reference.abs().max(1.0),
            "case {k}: {fast} against {reference}"
        );
    }
}

#[test]
fn likelihood_peaks_at_the_pointed_target_and_is_safe_at_the_fingertip() {
    let target = Point3::new(1.2, 0.4, 0.75);
    let p = pointing_at(target);
    let noise = GestureNoise::default();
    let at = p.log_likelihood(&target, &noise);
    for off in [
        Vector3::new(0.1, 0.0, 0.0),
        Vector3::new(0.0, 0.1, 0.0),
        Vector3::new(0.0, 0.0, -0.1),
    ] {
        let side = off - off.dot(&p.direction) * p.direction.into_inner();
        assert!(p.log_likelihood(&(target + side), &noise) < at);
    }
    assert_eq!(p.log_likelihood(&p.fingertip, &noise), f64::NEG_INFINITY);
    assert!(
        p.log_likelihood(&(p.fingertip + Vector3::new(1e-4, 0.0, 0.0)), &noise)
            .is_finite()
    );
}

fn attrs(list: &[&[(&str, &str)]]) -> Vec<BTreeMap<String, String>> {
    list.iter()
        .map(|a| {
            a.iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

#[test]
fn pruning_keeps_the_smallest_set_with_ninety_percent() {
    let b = prune(&[0.5, 0.3, 0.15, 0.05], 0.9);
    let expected = [0.5 / 0.95, 0.3 / 0.95, 0.15 / 0.95, 0.0];
    for (x, y) in b.iter().zip(expected) {
        assert!((x - y).abs() < 1e-12, "{b:?}");
    }
    assert_eq!(prune(&[0.05, 0.95], 0.9), vec![0.0, 1.0]);
}

#[test]
fn query_values_match_hand_computation() {
    let a = attrs(&[
        &[("color", "red")],
        &[("color", "blue")],
        &[("color", "red")],
    ]);
    let b = [0.5, 0.3, 0.2];
    let p = DecisionParams {
        keep: 0.9,
        reward: 1.0,
        query_cost: 0.1,
    };
    // yes (0.7): [5/7, 0, 2/7] -> 5/7; no (0.3): [0, 1, 0] -> 1; so 0.7 * 5/7 + 0.3 - 0.1 = 0.7.
    assert!((query_value(&b, &a, "color", "red", &p) - 0.7).abs() < 1e-12);
    match decide(&b, &a, "put it there", &p).0 {
        Decision::Ask {
            query,
            value,
            execute_value,
        } => {
            assert!((value - 0.7).abs() < 1e-12 && (execute_value - 0.5).abs() < 1e-12);
            assert_eq!(query.question, "Do you mean the blue one?");
        }
        other => panic!("{other:?}"),
    }
    // Asking costs 0.3: 0.5 is not more than V_exec = 0.5, so execute.
    let costly = DecisionParams {
        query_cost: 0.3,
        ..p
    };
    assert!(matches!(
        decide(&b, &a, "put it there", &costly).0,
        Decision::Execute { hypothesis: 0, .. }
    ));
    // An attribute the instruction already names is not asked about.
    assert!(queries(&b, &a, "the red cup").is_empty());
}

#[test]
fn fusion_combines_gesture_and_semantics() {
    // Two mugs 40 cm apart; the gesture points at the second.
    let points: Vec<Point3<f64>> = vec![
        Point3::new(1.2, -0.2, 0.75),
        Point3::new(1.2, 0.2, 0.75),
        Point3::new(1.2, 0.32, 0.75),
    ];
    let p = pointing_at(points[1]);
    let cands = vec![
        Candidate {
            label: "mug".into(),
            confidence: 0.6,
            points: vec![0],
        },
        Candidate {
            label: "mug".into(),
            confidence: 0.4,
            points: vec![1, 2],
        },
    ];
    let noise = GestureNoise::default();
    let b = fuse(
        &points,
        &cands,
        Some(&p),
        &GestureModel::Geometric,
        &noise,
        Semantics::Confidence,
    );
    assert!(b.hypotheses[1] > 0.9, "{:?}", b.hypotheses);
    assert!((b.hypotheses.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert_eq!(b.best_point[1], Some(1));
    // Without geometry, only the confidences speak.
    let flat = fuse(
        &points,
        &cands,
        Some(&p),
        &GestureModel::Uniform,
        &noise,
        Semantics::Confidence,
    );
    assert!((flat.hypotheses[0] - 0.6).abs() < 1e-12);
    // Ties in the best point go to the lowest index.
    assert_eq!(
        fuse(
            &[points[0], points[0]],
            &[Candidate {
                label: "r".into(),
                confidence: 1.0,
                points: vec![1, 0]
            }],
            Some(&p),
            &GestureModel::Uniform,
            &noise,
            Semantics::Uniform
        )
        .best_point[0],
        Some(0)
    );
    let total: f64 = b.points.iter().map(|(_, q)| q).sum();
    assert!((total - 1.0).abs() < 1e-12);
}

//! Learning a person's pointing bias over a stream of their tasks.

use migu_grounding::PointingBias;
use migu_grounding::bench::stream::stream;
use migu_grounding::generate::{Person, generate};

fn stream_of(person: Person, seed: u64) -> migu_grounding::bench::stream::StreamResult {
    let dir = tempfile::tempdir().unwrap();
    generate(dir.path(), 40, seed, &person).unwrap();
    stream(dir.path(), &Default::default(), PointingBias::default()).unwrap()
}

#[test]
fn a_biased_person_is_understood_better_once_their_bias_is_learned() {
    let r = stream_of(
        Person {
            vertical_bias_deg: 5.0,
            side_bias_deg: -5.0,
            ..Default::default()
        },
        3,
    );
    assert_eq!(r.tasks, 40);
    let [side, up] = r.bias.mean_deg();
    assert!(
        (side + 5.0).abs() < 2.0 && (up - 5.0).abs() < 2.0,
        "{side}° {up}°"
    );
    assert!(
        r.accuracy_with >= r.accuracy_without + 0.1,
        "{} against {}",
        r.accuracy_with,
        r.accuracy_without
    );
    // The belief is better calibrated too.
    assert!(
        r.nll[1] < r.nll[0] && r.brier[1] < r.brier[0],
        "{:?} {:?}",
        r.nll,
        r.brier
    );
    // Only accepted goals teach, one per task at most, and the curve records each step.
    assert!(r.bias.updates as usize <= r.tasks);
    assert_eq!(
        r.curve.iter().filter(|t| t.learned).count(),
        r.bias.updates as usize
    );
    assert_eq!(r.curve.last().unwrap().bias_deg, r.bias.mean_deg());
}

#[test]
fn an_unbiased_person_is_learned_as_unbiased() {
    let r = stream_of(
        Person {
            vertical_bias_deg: 0.0,
            side_bias_deg: 0.0,
            ..Default::default()
        },
        5,
    );
    let [side, up] = r.bias.mean_deg();
    assert!(side.abs() < 1.5 && up.abs() < 1.5, "{side}° {up}°");
    assert!(r.accuracy_with >= r.accuracy_without - 0.05);
}

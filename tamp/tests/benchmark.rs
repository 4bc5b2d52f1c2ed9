//! The TAMP benchmark's files read as a scene: where the base may go when it must move.

use migu_tamp::benchmark::{self, BenchmarkFiles, LoadOptions};
use migu_tamp::scene::DomainName;
use std::path::Path;

#[test]
fn a_base_that_must_move_may_drive_round_the_furniture() {
    let xml = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../domains/tmp_benchmark/stack/stack_xml/stack2.xml");
    let files = BenchmarkFiles::discover(&xml, None, None).unwrap();
    // Two metres back from the table: beyond the arm's reach, so the base moves.
    let options = LoadOptions {
        base: Some([-2.0, 0.0, 0.0]),
        ..Default::default()
    };
    let p = benchmark::load(&files, &options).unwrap();
    assert_eq!(p.scene.domain, DomainName::Mobile);
    let (lo, hi) = p.scene.floor();
    // The files have no floor or walls: a base may stand an arm's length (Fetch's is over
    // 0.9 m from the base's centre) past the table's far edge (x 1.05) or its sides (y ±0.4),
    // as a base pose for a grasp from there would.
    let reach = 0.9;
    assert!(
        hi[0] >= 1.05 + reach && lo[1] <= -0.4 - reach && hi[1] >= 0.4 + reach,
        "{lo:?} {hi:?}"
    );
    assert!(lo[0] <= -2.0, "{lo:?}");
}

//! What the scene tests share: the shipped scenes by domain and name, a solver setting.

use migu_tamp::scene::Scene;
use migu_tamp::solver::SolverConfig;
use std::time::Duration;

/// The shipped scene `domains/<domain>/scenes/<name>.json`.
pub fn scene(domain: &str, name: &str) -> Scene {
    let path = format!(
        "{}/../domains/{domain}/scenes/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    Scene::load(std::path::Path::new(&path)).unwrap()
}

/// The default solver with a seed and a generous limit (tests never depend on the clock).
pub fn config(seed: u64) -> SolverConfig {
    SolverConfig {
        seed,
        time_limit: Duration::from_secs(120),
        ..Default::default()
    }
}

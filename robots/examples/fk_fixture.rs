//! Computes link poses of a URDF at the fixture configurations with migu's own loader and
//! prints them as JSON. The project's Fetch FK test compares against the output of this
//! run on the official Fetch URDF (meshes absent, kinematics only):
//!
//!     cargo run --release -p migu-robots --example fk_fixture -- ../shared/reference/fetch/fetch.urdf \
//!         > robots/tests/data/fetch_fk_fixture.json

use migu_robots::{MissingMesh, UrdfOptions, fk_configurations, load_urdf, poses_by_link};

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: fk_fixture URDF");
        std::process::exit(2);
    };
    let options = UrdfOptions {
        missing_mesh: MissingMesh::Warn,
        ..UrdfOptions::default()
    };
    let model = match load_urdf(std::path::Path::new(&path), &options) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    let configs = fk_configurations();
    let poses: Vec<_> = configs
        .iter()
        .map(|c| poses_by_link(&model, c).expect("fixture joints exist"))
        .collect();
    let out = serde_json::json!({ "urdf": path, "configurations": configs, "poses": poses });
    println!("{}", serde_json::to_string_pretty(&out).expect("JSON"));
}

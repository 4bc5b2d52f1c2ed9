//! The viewer and a report in a real browser: Debian's Chromium, driven headless by
//! playwright-core (`viewer/tests/browser.mjs`), the network off. Every page loads from its
//! file and requests nothing else; a plan's canvas is drawn, and moving the time slider
//! changes the picture and the action label.
//!
//! Needs `chromium` (`apt-get install chromium`; `.ci/run` installs it) and Node.js; the
//! test installs playwright-core into `viewer/node_modules` from the lock file when it is
//! missing. `MIGU_SCREENSHOTS=docs/screenshots` keeps the pictures it takes (the README's).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn migu(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(root())
        .env_remove("MIGU_LLM_URL")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "migu {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// playwright-core under `viewer/node_modules`, installed from the lock file if missing.
fn playwright() {
    let viewer = root().join("viewer");
    if viewer.join("node_modules/playwright-core").exists() {
        return;
    }
    let o = Command::new("npm")
        .args(["ci", "--no-audit", "--no-fund", "--silent"])
        .current_dir(&viewer)
        .output()
        .expect("npm (Node.js) runs the browser test: install nodejs and npm");
    assert!(
        o.status.success(),
        "npm ci in viewer/: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn pages_load_offline_draw_and_answer_the_slider_in_headless_chromium() {
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    assert!(
        Path::new(&chromium).exists(),
        "the browser test needs Chromium at {chromium}: `apt-get install chromium` (or set CHROMIUM)"
    );
    playwright();
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name);
    migu(&[
        "plan",
        "domains/tabletop/scenes/08_packed.json",
        "--view",
        s(&at("packed.html")),
    ]);
    migu(&[
        "plan",
        "domains/tabletop/scenes/04_stack.json",
        "--view",
        s(&at("tabletop.html")),
    ]);
    migu(&[
        "plan",
        "domains/mobile/scenes/02_table_to_table.json",
        "--view",
        s(&at("mobile.html")),
    ]);
    migu(&[
        "run",
        "domains/e2e/scenes/tabletop_bottles.json",
        "domains/e2e/tabletop_bottles/r1/observation.json",
        "--answer",
        "yes",
        "--view",
        s(&at("run.html")),
    ]);
    let scenes = at("scenes");
    std::fs::create_dir(&scenes).unwrap();
    for name in [
        "01_pick_place",
        "02_blocked",
        "03_near",
        "04_stack",
        "09_infeasible",
    ] {
        std::fs::copy(
            root().join(format!("domains/tabletop/scenes/{name}.json")),
            scenes.join(format!("{name}.json")),
        )
        .unwrap();
    }
    migu(&[
        "suite",
        s(&scenes),
        "--seeds",
        "3",
        "--report",
        s(&at("suite.html")),
    ]);
    let shots = std::env::var("MIGU_SCREENSHOTS").map_or_else(|_| at("shots"), PathBuf::from);
    let pages: Vec<PathBuf> = ["tabletop", "mobile", "run", "packed", "suite"]
        .iter()
        .map(|n| at(&format!("{n}.html")))
        .collect();
    let o = Command::new("node")
        .arg(root().join("viewer/tests/browser.mjs"))
        .arg("--shots")
        .arg(&shots)
        .args(&pages)
        .env("CHROMIUM", &chromium)
        .output()
        .expect("node runs the browser test");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let results: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(results.len(), pages.len(), "{out}");
    // Sizes and load times are reported, not asserted (a test never depends on the clock).
    for r in &results {
        eprintln!(
            "{} {} bytes, ready in {} ms",
            r["page"], r["bytes"], r["load_ms"]
        );
    }
    for n in [
        "tabletop-20",
        "tabletop-50",
        "tabletop-80",
        "mobile-50",
        "suite",
    ] {
        assert!(shots.join(format!("{n}.png")).exists(), "{n}.png");
    }
}

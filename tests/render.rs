//! `migu::render`: a rendered observation is read back by the grounding pipeline as the
//! scene it was made from: the camera, the person's finger, the candidates' ids.

use migu::e2e::contract::bind;
use migu::render::{Pointer, RenderOptions, RenderRequest, render};
use migu_grounding::observation::Observation;
use migu_grounding::pipeline::{ScriptedAnswers, Settings, ground};
use migu_tamp::scene::Scene;
use std::path::Path;

fn scene(name: &str) -> (std::path::PathBuf, Scene) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    let s = Scene::load(&p).unwrap();
    (p, s)
}

#[test]
fn an_exact_pointer_is_read_back_as_rendered() {
    let (path, s) = scene("domains/tabletop/scenes/05_sort.json");
    for (seed, target) in [(1, "red1"), (2, "blue2"), (3, "blue1")] {
        let dir = tempfile::tempdir().unwrap();
        let o = RenderOptions {
            seed,
            pointer: Pointer::exact(),
            ..RenderOptions::default()
        };
        let req = RenderRequest {
            target: target.into(),
            moved: None,
            point_moved: false,
        };
        let r = render(&s, &path, &req, &o, dir.path()).unwrap();
        assert_eq!(r.truth.goal, vec![format!("(holding {target})")]);
        assert_eq!(r.truth.references, vec![target.to_string()]);
        let file = dir.path().join("observation.json");
        let mut obs = Observation::load(&file).unwrap();
        bind(&mut obs, &s, "observation").unwrap();
        let g = ground(&obs, &Settings::default(), &mut ScriptedAnswers::default()).unwrap();
        let t = g.target();
        assert!(t.gesture_unread.is_none(), "{:?}", t.gesture_unread);
        // The finger as the pipeline reads it from depth and landmarks is the finger drawn.
        let (base, tip) = r.fingers[0];
        let read = nalgebra::Point3::from(t.fingertip.unwrap());
        let truth = nalgebra::Point3::from(tip);
        assert!(
            (read - truth).norm() < 0.015,
            "seed {seed}: tip {read} against {truth}"
        );
        let drawn = (truth - nalgebra::Point3::from(base)).normalize();
        let dir = nalgebra::Vector3::from(t.direction.unwrap());
        let off = drawn.angle(&dir).to_degrees();
        assert!(off < 4.0, "seed {seed}: the direction is {off:.2}° off");
        // Every object and region the camera sees is a candidate naming its scene id.
        assert!(
            obs.vlm
                .candidates
                .iter()
                .any(|c| c.id.as_deref() == Some(target))
        );
        assert!(obs.vlm.candidates.iter().all(|c| c.id.is_some()));
    }
}

#[test]
fn the_same_seed_renders_the_same_files() {
    let (path, s) = scene("domains/tabletop/scenes/03_near.json");
    let req = RenderRequest {
        target: "left".into(),
        moved: Some("apple".into()),
        point_moved: false,
    };
    let o = RenderOptions {
        seed: 4,
        ..RenderOptions::default()
    };
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    render(&s, &path, &req, &o, a.path()).unwrap();
    render(&s, &path, &req, &o, b.path()).unwrap();
    for f in ["observation.json", "truth.json", "depth.png", "hold_0.png"] {
        let (x, y) = (
            std::fs::read(a.path().join(f)).unwrap(),
            std::fs::read(b.path().join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs between two renders of one seed");
    }
}

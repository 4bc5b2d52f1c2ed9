//! Keyframe rules, box conventions, masks, and an end-to-end synthetic observation.

use migu_grounding::boxes::{BoxConvention, to_pixels};
use migu_grounding::decision::Decision;
use migu_grounding::images::decode_rle;
use migu_grounding::keyframes::{
    FingerFrame, KeyframeRules, finger_straight, fit_direction, keyframes, why_no_keyframe,
};
use migu_grounding::observation::Observation;
use migu_grounding::pipeline::{ScriptedAnswers, Settings, ground};
use nalgebra::{Point3, Vector3};

fn straight(x: f64, y: f64) -> [[f64; 2]; 4] {
    [
        [x, y],
        [x + 10.0, y],
        [x + 20.0, y + 1.0],
        [x + 30.0, y + 1.0],
    ]
}

#[test]
fn a_steady_finger_under_detector_jitter_is_read_with_the_noise_the_stream_shows() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    // A still, straight finger 24 px long seen through 2.5 px of landmark noise at 30 Hz.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let noise = Normal::new(0.0, 2.5).unwrap();
    let frames: Vec<FingerFrame> = (0..30)
        .map(|i| FingerFrame {
            time: i as f64 / 30.0,
            index: Some([0, 1, 2, 3].map(|k| {
                [
                    100.0 + 8.0 * k as f64 + noise.sample(&mut rng),
                    100.0 + noise.sample(&mut rng),
                ]
            })),
        })
        .collect();
    let r = KeyframeRules::default();
    let measured = r.for_stream(&frames);
    assert!(
        (measured.stream_noise_px - 2.5).abs() < 0.6,
        "{}",
        measured.stream_noise_px
    );
    assert_eq!(measured.landmark_noise_px, measured.stream_noise_px);
    // The rules as written read jitter as bends and speed; with the noise allowed for, most
    // frames of the hold are keyframes.
    let assumed = keyframes(&frames, &r).len();
    let allowed = keyframes(&frames, &measured).len();
    assert!(
        assumed < 5 && allowed >= 15,
        "{assumed} and {allowed} of 30"
    );
    // A clean stream keeps the rules as they are.
    let still: Vec<FingerFrame> = (0..30).map(|i| frame(i as f64 / 30.0, 100.0)).collect();
    assert_eq!(r.for_stream(&still), r);
}

#[test]
fn finger_must_be_long_and_straight() {
    let r = KeyframeRules::default();
    assert!(finger_straight(&straight(100.0, 100.0), &r));
    let short = [[0.0, 0.0], [1.5, 0.0], [12.0, 0.0], [22.0, 0.0]];
    assert!(!finger_straight(&short, &r), "a segment under 2 px");
    let bent = [[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [20.0, 10.0]];
    assert!(
        !finger_straight(&bent, &r),
        "cosine 0 between the last segments"
    );
    let slight = [[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [28.0, 6.0]]; // cos = 0.8
    assert!(finger_straight(&slight, &r));
}

fn frame(t: f64, x: f64) -> FingerFrame {
    FingerFrame {
        time: t,
        index: Some(straight(x, 100.0)),
    }
}

#[test]
fn keyframes_need_three_slow_observations_and_reset_on_gaps_and_misses() {
    let r = KeyframeRules::default();
    // 30 fps, still: frames 0-2 build up three speed observations; frame 3 is the first keyframe.
    let still: Vec<FingerFrame> = (0..6).map(|i| frame(i as f64 / 30.0, 100.0)).collect();
    assert_eq!(keyframes(&still, &r), vec![3, 4, 5]);
    // 2 px per frame at 30 fps = 60 px/s: slow enough. 4 px = 120 px/s: too fast for this
    // 30 px finger (80 px/s for 25 px, so 96 px/s).
    let slow: Vec<FingerFrame> = (0..5)
        .map(|i| frame(i as f64 / 30.0, 100.0 + 2.0 * i as f64))
        .collect();
    assert_eq!(keyframes(&slow, &r), vec![3, 4]);
    let fast: Vec<FingerFrame> = (0..5)
        .map(|i| frame(i as f64 / 30.0, 100.0 + 4.0 * i as f64))
        .collect();
    assert!(keyframes(&fast, &r).is_empty());
    // A hand twice as near the camera shows a finger twice as long, and its tremor twice as
    // fast: the same 120 px/s is slow for it.
    let near: Vec<FingerFrame> = fast
        .iter()
        .map(|f| FingerFrame {
            time: f.time,
            index: f
                .index
                .map(|ix| ix.map(|[u, v]| [ix[0][0] + 2.0 * (u - ix[0][0]), v])),
        })
        .collect();
    assert_eq!(keyframes(&near, &r), vec![3, 4]);
    // The reason names the rule: the first frame has no speed yet, the other four are fast.
    let why = why_no_keyframe(&fast, &r);
    assert!(
        why.contains("4 with the fingertip faster than 80 px/s"),
        "{why}"
    );
    assert!(
        why.contains("1 in slow runs shorter than 4 frames"),
        "{why}"
    );
    // A gap over 0.5 s resets continuity.
    let mut gap = still.clone();
    for f in &mut gap[2..] {
        f.time += 0.6;
    }
    assert_eq!(keyframes(&gap, &r), vec![5]);
    // So does a frame without a detection.
    let mut miss = still.clone();
    miss[2].index = None;
    assert!(keyframes(&miss, &r).is_empty());
    let why = why_no_keyframe(&miss, &r);
    assert!(
        why.contains("none of 6 frames") && why.contains("1 without a hand"),
        "{why}"
    );
}

#[test]
fn box_conventions_map_to_the_same_pixels() {
    let (w, h) = (640, 480);
    let px = to_pixels([64.0, 48.0, 320.0, 240.0], BoxConvention::XyxyPixels, w, h).unwrap();
    let qwen = to_pixels([100.0, 100.0, 500.0, 500.0], BoxConvention::Xyxy1000, w, h).unwrap();
    let gemini = to_pixels([100.0, 100.0, 500.0, 500.0], BoxConvention::Yxyx1000, w, h).unwrap();
    assert_eq!(px, qwen);
    assert_eq!(px, gemini);
    let g2 = to_pixels([50.0, 100.0, 250.0, 500.0], BoxConvention::Yxyx1000, w, h).unwrap();
    assert_eq!((g2.x0, g2.y0, g2.x1, g2.y1), (64.0, 24.0, 320.0, 120.0));
    assert!(
        to_pixels([10.0, 10.0, 5.0, 20.0], BoxConvention::XyxyPixels, w, h)
            .unwrap_err()
            .to_string()
            .contains("inverted")
    );
}

#[test]
fn rle_masks_decode_column_major() {
    // 3 x 2 image (h = 2, w = 3): counts zeros-first, column-major.
    let m = decode_rle([2, 3], &[1, 2, 3], 3, 2).unwrap();
    // Column-major order: (r0,c0)=0, (r1,c0)=1, (r0,c1)=1, (r1,c1)=0, (r0,c2)=0, (r1,c2)=0.
    assert_eq!(m, vec![false, true, false, true, false, false]);
    assert!(
        decode_rle([2, 3], &[1, 2], 3, 2)
            .unwrap_err()
            .to_string()
            .contains("add up")
    );
}

#[test]
fn direction_fit_recovers_a_line() {
    let d = Vector3::new(1.0, 2.0, -0.5).normalize();
    let pts: Vec<Point3<f64>> = (0..4)
        .map(|i| Point3::new(0.1, 0.2, 1.0) + d * (0.03 * i as f64))
        .collect();
    let (g, cov) = fit_direction(&pts).unwrap();
    assert!((g.into_inner() - d).norm() < 1e-9);
    assert!(cov.norm() < 1e-12, "no scatter, no uncertainty");
}

#[test]
fn synthetic_observation_is_grounded_to_the_pointed_region() {
    let dir = std::env::temp_dir().join(format!("migu-ground-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = migu_grounding::synthetic::two_regions(&dir).unwrap();
    let o = Observation::load(&path).unwrap();
    let g = ground(&o, &Settings::default(), &mut ScriptedAnswers::default()).unwrap();
    let t = g.target();
    assert!(t.belief.hypotheses[0] > 0.95, "{:?}", t.belief.hypotheses);
    assert!(
        matches!(t.decision, Decision::Execute { hypothesis: 0, .. }),
        "{:?}",
        t.decision
    );
    let goal = g.goal.unwrap();
    assert_eq!(goal.literal, "(near apple r_g)");
    let r = goal.point.unwrap();
    assert!(
        (r[2] - 1.8).abs() < 1e-3,
        "the grounded point lies on the box: {r:?}"
    );
    // A bad field is named.
    let text = std::fs::read_to_string(&path).unwrap().replacen(
        "\"confidence\": 0.5",
        "\"confidence\": 1.5",
        1,
    );
    std::fs::write(dir.join("bad.json"), text).unwrap();
    let e = Observation::load(&dir.join("bad.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("vlm.candidates[0].confidence: expected a number in [0, 1]"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn generated_benchmark_is_deterministic_and_evaluates() {
    let base = std::env::temp_dir().join(format!("migu-gen-{}", std::process::id()));
    let (a, b) = (base.join("a"), base.join("b"));
    migu_grounding::generate::generate(&a, 6, 3, &Default::default()).unwrap();
    migu_grounding::generate::generate(&b, 6, 3, &Default::default()).unwrap();
    for s in 0..6 {
        for f in ["observation.json", "truth.json", "depth.png"] {
            let p = format!("{s:04}/{f}");
            assert_eq!(
                std::fs::read(a.join(&p)).unwrap(),
                std::fs::read(b.join(&p)).unwrap(),
                "{p}"
            );
        }
    }
    let r = migu_grounding::bench::evaluate(&a, &Default::default()).unwrap();
    assert_eq!(r.scenarios, 6);
    let results = &r.variants;
    assert_eq!(results.len(), 7, "MIGU and six variants");
    // Every scenario has one ambiguity and one range; the kinds' counts add up.
    let count = |ks: &[&str]| {
        ks.iter()
            .map(|k| r.counts.get(*k).copied().unwrap_or(0))
            .sum::<usize>()
    };
    assert_eq!(count(&["semantic", "geometric", "both", "region"]), 6);
    assert_eq!(count(&["tabletop", "room"]), 6);
    for m in results
        .values()
        .chain(r.by_kind.values().flat_map(|v| v.values()))
    {
        assert!(
            (0.0..=1.0).contains(&m.accuracy)
                && m.top2 >= m.accuracy
                && m.nll >= 0.0
                && m.brier >= 0.0
        );
    }
    assert!(migu_grounding::bench::table(results).contains("MIGU (full)"));
    assert!(migu_grounding::bench::kind_table(&r).contains("semantic"));
    // A scenario whose hand is never seen is counted as unread, not scored silently.
    let path = a.join("0002/observation.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for f in v["hands"].as_array_mut().unwrap() {
        f["hands"] = serde_json::json!([]);
    }
    std::fs::write(&path, v.to_string()).unwrap();
    let before: usize = r.unread.values().sum();
    let r = migu_grounding::bench::evaluate(&a, &Default::default()).unwrap();
    assert_eq!(
        r.unread.values().sum::<usize>(),
        before + 1,
        "{:?}",
        r.unread
    );
    assert!(r.unread.get("no keyframe").copied().unwrap_or(0) >= 1);
    std::fs::remove_dir_all(base).unwrap();
}

/// A scratch folder holding the synthetic two-region observation.
fn synthetic(tag: &str) -> (std::path::PathBuf, Observation) {
    let dir = std::env::temp_dir().join(format!("migu-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = migu_grounding::synthetic::two_regions(&dir).unwrap();
    let o = Observation::load(&path).unwrap();
    (dir, o)
}

#[test]
fn a_tip_seen_past_the_finger_edge_is_put_back_on_the_finger() {
    use migu_grounding::images::{read_depth_png, write_depth_png};
    use migu_grounding::pipeline::pointing;
    let (dir, o) = synthetic("edge");
    let (w, h) = (o.camera.width, o.camera.height);
    let mut depth = read_depth_png(&dir.join("depth.png"), w, h).unwrap();
    let clean = pointing(&o, &depth, &Default::default()).unwrap();
    // The landmarks lie on a line, so the residuals are nil; a pixel of detector noise at
    // about 1.1 m over a 15 cm finger still leaves the direction uncertain by degrees.
    let sigma = (clean.fit_covariance.trace() / 2.0).sqrt();
    assert!(sigma > 0.02 && sigma < 0.2, "{sigma} rad");
    // The wall shows through most of the tip's 5x5 window: its median is the wall's depth.
    let tip = o.hands[0].hands[0].landmarks[8].clone();
    let (u, v) = ((tip[0] * w as f64) as i64, (tip[1] * h as f64) as i64);
    for dv in -2..=2 {
        for du in -2..=0 {
            depth.metres[((v + dv) as usize) * w + (u + du) as usize] = 2.0;
        }
    }
    write_depth_png(&dir.join("depth.png"), &depth).unwrap();
    let depth = read_depth_png(&dir.join("depth.png"), w, h).unwrap();
    let p = pointing(&o, &depth, &Default::default()).unwrap();
    let angle = clean.direction.dot(&p.direction).clamp(-1.0, 1.0).acos();
    assert!(
        angle < 0.5f64.to_radians(),
        "{} degrees off",
        angle.to_degrees()
    );
    assert!(
        (p.fingertip - clean.fingertip).norm() < 0.01,
        "{:?}",
        p.fingertip
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn without_a_readable_gesture_the_instruction_alone_grounds() {
    let (dir, mut o) = synthetic("nogesture");
    // A bent finger in every frame: no keyframe.
    for f in &mut o.hands {
        for hand in &mut f.hands {
            hand.landmarks[7][0] += 0.1;
        }
    }
    let g = ground(&o, &Settings::default(), &mut ScriptedAnswers::default()).unwrap();
    let t = g.target();
    assert!(t.gesture_unread.is_some() && t.fingertip.is_none());
    let why = t.gesture_unread.as_deref().unwrap();
    let bent = format!("{} with the finger bent", o.hands.len());
    assert!(why.contains(&bent), "{why}");
    assert_eq!(migu_grounding::pointing::unread_kind(why), "no keyframe");
    let b = &t.belief.hypotheses;
    assert!(
        (b[0] - 0.5).abs() < 1e-9 && (b[1] - 0.5).abs() < 1e-9,
        "{b:?}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_detector_ablation_reads_every_point_of_a_box_its_mask_leaves_out() {
    use migu_grounding::observation::MaskSource;
    let (dir, mut o) = synthetic("detector");
    // The pointed candidate's mask covers nothing: under the method it has no point to be,
    // under the VLM+detector ablation its box still holds the points it covers.
    let (w, h) = (o.camera.width, o.camera.height);
    o.vlm.candidates[0].mask = Some(MaskSource::Rle {
        size: [h, w],
        counts: vec![w * h],
    });
    let method = ground(&o, &Settings::default(), &mut ScriptedAnswers::default()).unwrap();
    assert_eq!(method.target().belief.hypotheses[0], 0.0);
    let detector = Settings {
        boxes_only: true,
        ..Settings::default()
    };
    let boxes = ground(&o, &detector, &mut ScriptedAnswers::default()).unwrap();
    assert!(
        boxes.target().belief.hypotheses[0] > 0.9,
        "{:?}",
        boxes.target().belief.hypotheses
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_finger_read_on_the_wall_is_dropped_and_a_fit_off_the_sight_falls_back_with_a_flag() {
    use migu_grounding::images::{read_depth_png, write_depth_png};
    use migu_grounding::observation::Eye;
    let (dir, o) = synthetic("wall");
    let (w, h) = (o.camera.width, o.camera.height);
    let clean = ground(&o, &Settings::default(), &mut ScriptedAnswers::default()).unwrap();
    assert!(clean.gesture_flags.is_empty(), "{:?}", clean.gesture_flags);
    let tip: [f64; 3] = clean.target().fingertip.unwrap();
    let dir_clean: [f64; 3] = clean.target().direction.unwrap();
    // Every index landmark's window sees the wall 4 m away: the finger is too thin there.
    let mut depth = read_depth_png(&dir.join("depth.png"), w, h).unwrap();
    for f in &o.hands {
        for k in 5..9 {
            let l = &f.hands[0].landmarks[k];
            let (u, v) = ((l[0] * w as f64) as i64, (l[1] * h as f64) as i64);
            for dv in -3..=3 {
                for du in -3..=3 {
                    let (x, y) = ((u + du) as usize, (v + dv) as usize);
                    if x < w && y < h {
                        depth.metres[y * w + x] = 4.0;
                    }
                }
            }
        }
    }
    let saved = read_depth_png(&dir.join("depth.png"), w, h).unwrap();
    write_depth_png(&dir.join("depth.png"), &depth).unwrap();
    let g = ground(&o, &Settings::default(), &mut ScriptedAnswers::default()).unwrap();
    let why = g.target().gesture_unread.clone().unwrap_or_default();
    assert_eq!(
        migu_grounding::pointing::unread_kind(&why),
        "implausible fingertip",
        "{why}"
    );
    assert!(why.contains("from the eye, beyond an arm's reach"), "{why}");
    write_depth_png(&dir.join("depth.png"), &saved).unwrap();
    // An eye a little ahead of the fingertip: the fitted finger points back past it, which
    // no eye-aligned pointing does; the eye's line through the fingertip stands in for it.
    let mut ahead = o.clone();
    let e = [
        tip[0] + 0.3 * dir_clean[0] + 0.05,
        tip[1] + 0.3 * dir_clean[1],
        tip[2] + 0.3 * dir_clean[2],
    ];
    ahead.eye = Eye::Position(e);
    let g = ground(
        &ahead,
        &Settings::default(),
        &mut ScriptedAnswers::default(),
    )
    .unwrap();
    assert!(
        g.gesture_flags
            .iter()
            .any(|f| f.contains("off the eye's line") && f.contains("is used")),
        "{:?}",
        g.gesture_flags
    );
    let d = g.target().direction.unwrap();
    let sight = nalgebra::Vector3::from(tip) - nalgebra::Vector3::from(e);
    let cos = nalgebra::Vector3::from(d).dot(&sight.normalize());
    assert!(cos > 0.99, "{d:?} against {sight:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_posed_camera_grounds_as_the_same_scene_seen_in_its_own_frame() {
    let dir = tempfile::tempdir().unwrap();
    migu_grounding::generate::generate(dir.path(), 4, 9, &Default::default()).unwrap();
    for s in 0..4 {
        let path = dir.path().join(format!("{s:04}/observation.json"));
        let posed = Observation::load(&path).unwrap();
        assert!(posed.camera.xyz.is_some() && posed.camera.quaternion.is_some());
        // The same observation in the camera's own frame: the eye taken back, no pose.
        let mut own: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let back = posed.camera.pose().inverse();
        let e = &own["eye"]["position"];
        let eye = back
            * Point3::new(
                e[0].as_f64().unwrap(),
                e[1].as_f64().unwrap(),
                e[2].as_f64().unwrap(),
            );
        own["eye"]["position"] = serde_json::json!([eye.x, eye.y, eye.z]);
        let cam = own["camera"].as_object_mut().unwrap();
        cam.remove("xyz");
        cam.remove("quaternion");
        let own_path = dir.path().join(format!("{s:04}/own.json"));
        std::fs::write(&own_path, own.to_string()).unwrap();
        let own = Observation::load(&own_path).unwrap();
        let a = ground(
            &posed,
            &Settings::default(),
            &mut ScriptedAnswers::default(),
        )
        .unwrap();
        let b = ground(&own, &Settings::default(), &mut ScriptedAnswers::default()).unwrap();
        let (ba, bb) = (&a.target().belief.hypotheses, &b.target().belief.hypotheses);
        for (x, y) in ba.iter().zip(bb) {
            assert!((x - y).abs() < 1e-9, "scenario {s}: {ba:?} against {bb:?}");
        }
    }
}

#[test]
fn a_scenario_refused_before_grounding_is_an_error_of_the_bench_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    migu_grounding::generate::generate(dir.path(), 2, 4, &Default::default()).unwrap();
    // Everything the instruction can name is a fixture: the robot cannot pick any of it.
    let path = dir.path().join("0001/observation.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for c in v["vlm"]["candidates"].as_array_mut().unwrap() {
        c["fixed"] = serde_json::json!(true);
    }
    std::fs::write(&path, v.to_string()).unwrap();
    for e in [
        migu_grounding::bench::evaluate(dir.path(), &Default::default()).unwrap_err(),
        migu_grounding::bench::stream::stream(dir.path(), &Default::default(), Default::default())
            .unwrap_err(),
    ] {
        let e = e.to_string();
        assert!(
            e.contains("0001") && e.contains("refused") && e.contains("cannot move"),
            "{e}"
        );
    }
}

#[test]
fn an_unseen_eye_is_put_on_the_finger_line_and_grounds_about_as_well() {
    use migu_grounding::generate::{Person, generate};
    use migu_grounding::observation::Eye;
    let (seen, unseen) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    generate(seen.path(), 30, 5, &Person::default()).unwrap();
    let hidden = Person {
        eye_seen: false,
        ..Person::default()
    };
    generate(unseen.path(), 30, 5, &hidden).unwrap();
    for s in 0..30 {
        let o = Observation::load(&unseen.path().join(format!("{s:04}/observation.json")));
        assert_eq!(o.unwrap().eye, Eye::Unseen, "scenario {s}");
    }
    let migu = |dir: &std::path::Path| {
        let r = migu_grounding::bench::evaluate(dir, &Default::default()).unwrap();
        assert!(r.unread.values().sum::<usize>() <= 1);
        r.variants["migu"].accuracy
    };
    let (a, b) = (migu(seen.path()), migu(unseen.path()));
    // The person puts the fingertip on their line of sight: the eye behind it on the
    // finger's line is nearly where it is.
    assert!(b >= a - 0.1 && b > 0.5, "eye seen {a}, unseen {b}");
}

#[test]
fn a_generated_place_request_points_at_a_spot_of_a_table_region() {
    use migu_grounding::generate::{Person, Truth, generate};
    use migu_grounding::observation::Kind;
    let dir = tempfile::tempdir().unwrap();
    generate(dir.path(), 40, 7, &Person::default()).unwrap();
    let (mut places, mut right) = (0, 0);
    for s in 0..40 {
        let f = dir.path().join(format!("{s:04}"));
        let truth: Truth =
            serde_json::from_str(&std::fs::read_to_string(f.join("truth.json")).unwrap()).unwrap();
        if truth.ambiguity != "region" {
            continue;
        }
        places += 1;
        let o = Observation::load(&f.join("observation.json")).unwrap();
        assert_eq!(o.vlm.candidates[truth.target].kind, Kind::Region, "{s}");
        assert!(o.moved_object.is_some(), "{s}: the held object is named");
        let g = ground(&o, &Settings::default(), &mut ScriptedAnswers::default()).unwrap();
        // The held object is named, so the gesture grounds the destination.
        assert!(g.references[0].named.is_some(), "{s}");
        let t = g.target();
        assert!(t.gesture_unread.is_none(), "{s}: {:?}", t.gesture_unread);
        let b = &t.belief.hypotheses;
        // Only what can carry the object may be where it goes: regions, and boxes.
        for (c, p) in o.vlm.candidates.iter().zip(b) {
            assert!(
                *p == 0.0 || c.kind == Kind::Region || c.label == "box",
                "{s}: {}",
                c.label
            );
        }
        let best = (0..b.len()).max_by(|&x, &y| b[x].total_cmp(&b[y])).unwrap();
        if best == truth.target {
            right += 1;
            // Its grounded point is on the table top, where the true spot is.
            let p = g.points[t.belief.best_point[best].unwrap()];
            assert!(
                (p.z - truth.point[2]).abs() < 0.02,
                "{s}: {p} against {:?}",
                truth.point
            );
        }
    }
    assert_eq!(places, 8, "every fifth scenario puts something down");
    assert!(right >= 5, "{right} of {places} regions right");
}

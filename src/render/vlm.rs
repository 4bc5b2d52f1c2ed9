//! The simulated vision-language model: a candidate for every object and support surface
//! the camera sees (box and mask from the rendered image, attributes from the scene), and
//! confidences for each phrase of the instruction that are informative to a degree: the
//! named category scores higher, but sometimes the model is confidently wrong.

use super::raycast::{Hit, Raster};
use migu_grounding::images::encode_rle;
use migu_tamp::scene::{Scene, Shape, half_height};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use std::collections::BTreeMap;

/// Fewest pixels a thing must show to be a candidate.
const MIN_PIXELS: usize = 10;

/// What a candidate is in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Seen {
    /// The scene id.
    pub id: String,
    /// The label the VLM gives.
    pub label: String,
    /// `object` or `region`.
    pub kind: &'static str,
    /// Its pixels (row-major indices).
    pub pixels: Vec<usize>,
    /// Attributes for questions.
    pub attributes: BTreeMap<String, String>,
}

/// The category of an object: its `category` attribute, else its name without a trailing
/// number (`bottle_2` is a bottle).
pub fn category(scene: &Scene, id: &str) -> String {
    if let Some(o) = scene.objects.iter().find(|o| o.name == id)
        && let Some(c) = o.attributes.get("category").and_then(|v| v.as_str())
    {
        return c.to_string();
    }
    id.trim_end_matches(|c: char| c.is_ascii_digit() || c == '_')
        .replace('_', " ")
}

/// How a person names an object without pointing: its category, with its colour when
/// another object of the scene shares the category (`red bottle`).
pub fn describe(scene: &Scene, id: &str) -> String {
    let cat = category(scene, id);
    let shared = scene
        .objects
        .iter()
        .any(|o| o.name != id && category(scene, &o.name) == cat);
    let colour = scene
        .objects
        .iter()
        .find(|o| o.name == id)
        .and_then(|o| o.attributes.get("color"))
        .and_then(|v| v.as_str());
    match (shared, colour) {
        (true, Some(c)) => format!("{c} {cat}"),
        _ => cat,
    }
}

/// Every object and surface with at least a few pixels in `r`, in scene order.
pub fn seen(scene: &Scene, r: &Raster, width: usize) -> Vec<Seen> {
    let mut objects: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    let mut surfaces: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (k, h) in r.hits.iter().enumerate() {
        match h {
            Hit::Object(i) => objects.entry(*i).or_default().push(k),
            Hit::Obstacle(_, Some(j)) => surfaces.entry(*j).or_default().push(k),
            _ => {}
        }
    }
    let mut out = Vec::new();
    for (i, pixels) in objects.into_iter().filter(|(_, p)| p.len() >= MIN_PIXELS) {
        let o = &scene.objects[i];
        let mut attributes: BTreeMap<String, String> = o
            .attributes
            .iter()
            .filter(|(k, _)| k.as_str() != "category")
            .filter_map(|(k, v)| v.as_str().map(|s| (k.clone(), s.to_string())))
            .collect();
        let tall = match &o.shape {
            Shape::Sphere { .. } => false,
            s => half_height(s) > 0.055,
        };
        attributes.insert("size".into(), if tall { "tall" } else { "short" }.into());
        out.push(Seen {
            id: o.name.clone(),
            label: category(scene, &o.name),
            kind: "object",
            pixels,
            attributes,
        });
    }
    for (j, pixels) in surfaces.into_iter().filter(|(_, p)| p.len() >= MIN_PIXELS) {
        let s = &scene.surfaces[j];
        out.push(Seen {
            id: s.name.clone(),
            label: format!("{} region", s.name.replace('_', " ")),
            kind: "region",
            pixels,
            attributes: BTreeMap::new(),
        });
    }
    // Left, middle or right among objects of the same label, and among regions, as the
    // camera sees them.
    let centre =
        |s: &Seen| s.pixels.iter().map(|k| (k % width) as f64).sum::<f64>() / s.pixels.len() as f64;
    let group = |s: &Seen| {
        if s.kind == "region" {
            "region".to_string()
        } else {
            s.label.clone()
        }
    };
    let groups: std::collections::BTreeSet<String> = out.iter().map(group).collect();
    for label in &groups {
        let mut same: Vec<(f64, usize)> = out
            .iter()
            .enumerate()
            .filter(|(_, s)| &group(s) == label)
            .map(|(i, s)| (centre(s), i))
            .collect();
        if same.len() < 2 {
            continue;
        }
        same.sort_by(|a, b| a.0.total_cmp(&b.0));
        let n = same.len();
        for (rank, (_, i)) in same.into_iter().enumerate() {
            let at = if rank == 0 {
                "left"
            } else if rank + 1 == n {
                "right"
            } else {
                "middle"
            };
            out[i]
                .attributes
                .insert("relative_position".into(), at.into());
        }
    }
    out
}

/// Confidences of every candidate for one phrase: `noun` names a category (empty for a bare
/// "this" or "here"), `object_role` says whether only objects can be meant, `place` whether
/// the phrase asks for a place ("here", "there": regions score higher), `target` is the
/// candidate meant. `informativeness` in [0, 1] scales how far the scores stand from 0.5.
pub fn confidences(
    cands: &[Seen],
    noun: &str,
    object_role: bool,
    place: bool,
    target: usize,
    informativeness: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    let words: Vec<&str> = noun.split_whitespace().collect();
    // A word describes a candidate when it is a word of its label or of an attribute value.
    let describes = |s: &Seen, w: &str| {
        s.label.split_whitespace().any(|l| l == w)
            || s.attributes
                .values()
                .any(|v| v.split_whitespace().any(|x| x == w))
    };
    let category = |s: &Seen| s.label.split_whitespace().any(|l| words.contains(&l));
    let fits = |s: &Seen| !object_role || s.kind == "object";
    let mut c: Vec<f64> = cands
        .iter()
        .map(|s| {
            if !fits(s) {
                rng.random_range(0.02..0.1)
            } else if words.is_empty() && place {
                if s.kind == "region" {
                    rng.random_range(0.5..0.85)
                } else {
                    rng.random_range(0.1..0.4)
                }
            } else if words.is_empty() {
                rng.random_range(0.3..0.7)
            } else if words.iter().all(|w| describes(s, w)) {
                rng.random_range(0.6..0.92)
            } else if category(s) {
                rng.random_range(0.3..0.55) // the category, not the colour said
            } else if s.kind == "region" {
                rng.random_range(0.02..0.12) // a region is not a named thing
            } else {
                rng.random_range(0.05..0.3)
            }
        })
        .collect();
    // Now and then the VLM commits to the wrong instance: another candidate the phrase's
    // category fits (another bottle for "that bottle", an apple of another colour for "the
    // yellow apple"), as the method's biased prior shows. It does not call a can a cup.
    if !words.is_empty() && rng.random_bool(0.15) {
        let others: Vec<usize> = (0..cands.len())
            .filter(|&i| {
                i != target
                    && fits(&cands[i])
                    && cands[i].kind == cands[target].kind
                    && category(&cands[i]) == category(&cands[target])
            })
            .collect();
        if !others.is_empty() {
            let wrong = others[rng.random_range(0..others.len())];
            c[wrong] = rng.random_range(0.85..0.97);
            c[target] = rng.random_range(0.2..0.4);
        }
    }
    let k = informativeness.clamp(0.0, 1.0);
    c.iter().map(|x| 0.5 + k * (x - 0.5)).collect()
}

/// The candidate as the observation file writes it: box, column-major run-length mask.
pub fn candidate_json(s: &Seen, confidences: &[f64], width: usize, height: usize) -> Value {
    let mut inside = vec![false; width * height];
    for &k in &s.pixels {
        inside[k] = true;
    }
    let (counts, bbox) = encode_rle(&|u, v| inside[v * width + u], width, height);
    let [x0, y0, x1, y1] = bbox.unwrap_or([0, 0, 1, 1]); // a candidate has pixels
    let mut c = json!({
        "id": s.id,
        "label": s.label,
        "kind": s.kind,
        "confidence": confidences.last().copied().unwrap_or(0.5),
        "box": [x0, y0, x1, y1],
        "attributes": s.attributes,
        "mask": {"rle": {"size": [height, width], "counts": counts}},
    });
    if confidences.len() > 1 {
        c["confidences"] = json!(confidences);
    }
    c
}

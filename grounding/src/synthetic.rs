//! Synthetic observations, for tests, examples and benchmarks.

use crate::images::{Depth, write_depth_png};
use nalgebra::Point3;

/// Writes `observation.json` and `depth.png` into `dir`: a camera at the origin looking along +z, a wall at 2 m, two boxes at 1.8 m, and a hand at
/// about 1.2 m whose index finger points at the left box, eye behind the fingertip on that line.
pub fn two_regions(dir: &std::path::Path) -> crate::Result<std::path::PathBuf> {
    pointing_between(dir, 35.0)
}

/// The same scene with the finger pointing at image column `target_u` on the boxes' row
/// (35 is the left box's centre, 115 the right one's, 75 between them).
pub fn pointing_between(dir: &std::path::Path, target_u: f64) -> crate::Result<std::path::PathBuf> {
    let (w, h, f, cx, cy) = (160usize, 120usize, 120.0, 80.0, 60.0);
    let project = |p: Point3<f64>| (p.x / p.z * f + cx, p.y / p.z * f + cy);
    let mut depth = Depth {
        width: w,
        height: h,
        metres: vec![2.0; w * h],
    };
    let boxes = [(20usize, 50usize, 50usize, 80usize), (100, 50, 130, 80)];
    for &(x0, y0, x1, y1) in &boxes {
        for v in y0..y1 {
            for u in x0..x1 {
                depth.metres[v * w + u] = 1.8;
            }
        }
    }
    let target = Point3::new((target_u - cx) / f * 1.8, (65.0 - cy) / f * 1.8, 1.8);
    // The hand is to the lower right, so the finger stays visible (not foreshortened) whichever
    // box it points at.
    let tip = Point3::new(0.3, 0.3, 1.2);
    let g = (target - tip).normalize();
    let landmarks: Vec<Point3<f64>> = (0..4).map(|i| tip - g * (0.05 * (3 - i) as f64)).collect();
    let mut lm = vec![[0.5, 0.5]; 21];
    for (k, p) in landmarks.iter().enumerate() {
        let (u, v) = project(*p);
        lm[5 + k] = [u / w as f64, v / h as f64];
        for dv in -2i64..=2 {
            for du in -2i64..=2 {
                let (x, y) = (
                    (u.floor() as i64 + du) as usize,
                    (v.floor() as i64 + dv) as usize,
                );
                depth.metres[y * w + x] = p.z as f32;
            }
        }
    }
    write_depth_png(&dir.join("depth.png"), &depth)?;
    let eye = tip - g * 0.5;
    let frames: Vec<serde_json::Value> =
        (0..6).map(|i| serde_json::json!({"timestamp": i as f64 / 30.0, "hands": [{"handedness": "Right", "score": 0.9, "landmarks": lm}]})).collect();
    let obs = serde_json::json!({
        "camera": {"fx": f, "fy": f, "cx": cx, "cy": cy, "width": w, "height": h},
        "depth": {"png_mm": "depth.png"},
        "hands": frames,
        "eye": {"position": [eye.x, eye.y, eye.z]},
        "instruction": "put the apple near here",
        "moved_object": "apple",
        "vlm": {"convention": "xyxy_pixels", "candidates": [
            {"label": "left spot", "confidence": 0.5, "kind": "region", "box": [20, 50, 50, 80], "attributes": {"relative_position": "left"}},
            {"label": "right spot", "confidence": 0.5, "kind": "region", "box": [100, 50, 130, 80], "attributes": {"relative_position": "right"}}
        ]}
    });
    let path = dir.join("observation.json");
    let text = serde_json::to_string_pretty(&obs).map_err(|e| crate::GroundingError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    std::fs::write(&path, text).map_err(|e| crate::GroundingError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(path)
}

//! Candidate boxes in the conventions VLMs emit, mapped to pixel `[x_min, y_min, x_max, y_max]`.

use serde::{Deserialize, Serialize};

/// How a box's four numbers are to be read: `xyxy_pixels`, `xyxy_1000` or `yxyx_1000`
/// (`xyxy1000` and `yxyx1000`, the spellings of earlier versions, are read too).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BoxConvention {
    /// `[x_min, y_min, x_max, y_max]` in pixels.
    #[serde(rename = "xyxy_pixels")]
    XyxyPixels,
    /// `[x_min, y_min, x_max, y_max]` normalised to 0-1000 (as Qwen emits).
    #[serde(rename = "xyxy_1000", alias = "xyxy1000")]
    Xyxy1000,
    /// `[y_min, x_min, y_max, x_max]` normalised to 0-1000 (as Gemini emits).
    #[serde(rename = "yxyx_1000", alias = "yxyx1000")]
    Yxyx1000,
}

/// Why a box's numbers make no box.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoxError {
    /// A coordinate is NaN or infinite.
    #[error("box coordinates must be finite")]
    NotFinite,
    /// The box has no area once read in its convention.
    #[error("the box is empty or inverted: [{0}, {1}, {2}, {3}] in pixels")]
    Empty(f64, f64, f64, f64),
}

/// A box in pixels, half-open: pixel `(u, v)` is inside when `x0 <= u < x1` and `y0 <= v < y1`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PixelBox {
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y1: f64,
}

impl PixelBox {
    /// Whether the centre of pixel `(u, v)` lies in the box.
    pub fn contains(&self, u: usize, v: usize) -> bool {
        let (x, y) = (u as f64 + 0.5, v as f64 + 0.5);
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }
}

/// Reads a box given in `convention` for an image of `width` x `height` pixels, clipped to
/// the image. Errors say what is wrong with the numbers.
pub fn to_pixels(
    b: [f64; 4],
    convention: BoxConvention,
    width: usize,
    height: usize,
) -> Result<PixelBox, BoxError> {
    if b.iter().any(|v| !v.is_finite()) {
        return Err(BoxError::NotFinite);
    }
    let (w, h) = (width as f64, height as f64);
    let (x0, y0, x1, y1) = match convention {
        BoxConvention::XyxyPixels => (b[0], b[1], b[2], b[3]),
        BoxConvention::Xyxy1000 => (
            b[0] * w / 1000.0,
            b[1] * h / 1000.0,
            b[2] * w / 1000.0,
            b[3] * h / 1000.0,
        ),
        BoxConvention::Yxyx1000 => (
            b[1] * w / 1000.0,
            b[0] * h / 1000.0,
            b[3] * w / 1000.0,
            b[2] * h / 1000.0,
        ),
    };
    if x1 <= x0 || y1 <= y0 {
        return Err(BoxError::Empty(x0, y0, x1, y1));
    }
    Ok(PixelBox {
        x0: x0.clamp(0.0, w),
        y0: y0.clamp(0.0, h),
        x1: x1.clamp(0.0, w),
        y1: y1.clamp(0.0, h),
    })
}

//! Depth images and masks.

use crate::errors::{GroundingError, Result};
use std::path::Path;

/// A depth image in metres (NaN where invalid).
#[derive(Debug, Clone, PartialEq)]
pub struct Depth {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Row-major metres.
    pub metres: Vec<f32>,
}

impl Depth {
    /// Depth at pixel `(u, v)`.
    pub fn at(&self, u: usize, v: usize) -> f64 {
        f64::from(self.metres[v * self.width + u])
    }
}

fn written(path: &Path, e: impl std::fmt::Display) -> GroundingError {
    GroundingError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> GroundingError {
    GroundingError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Reads a 16-bit greyscale PNG in millimetres; 0 is invalid.
pub fn read_depth_png(path: &Path, width: usize, height: usize) -> Result<Depth> {
    let file = std::fs::File::open(path).map_err(|e| io(path, e))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder
        .read_info()
        .map_err(|e| io(path, format!("not a readable PNG: {e}")))?;
    let info = reader.info().clone();
    if info.bit_depth != png::BitDepth::Sixteen || info.color_type != png::ColorType::Grayscale {
        return Err(io(
            path,
            format!(
                "expected a 16-bit greyscale PNG in millimetres, found {:?} {:?}",
                info.bit_depth, info.color_type
            ),
        ));
    }
    if (info.width as usize, info.height as usize) != (width, height) {
        return Err(io(
            path,
            format!(
                "the image is {}x{}, the camera says {width}x{height}",
                info.width, info.height
            ),
        ));
    }
    let mut buf = vec![
        0u8;
        reader
            .output_buffer_size()
            .ok_or_else(|| io(path, "image too large"))?
    ];
    reader
        .next_frame(&mut buf)
        .map_err(|e| io(path, format!("corrupt PNG data: {e}")))?;
    let metres = buf
        .chunks_exact(2)
        .map(|c| u16::from_be_bytes([c[0], c[1]]))
        .map(|mm| {
            if mm == 0 {
                f32::NAN
            } else {
                f32::from(mm) / 1000.0
            }
        })
        .collect();
    Ok(Depth {
        width,
        height,
        metres,
    })
}

/// Reads little-endian float32 metres; non-positive or non-finite values are invalid.
pub fn read_depth_raw(path: &Path, width: usize, height: usize) -> Result<Depth> {
    let bytes = std::fs::read(path).map_err(|e| io(path, e))?;
    if bytes.len() != width * height * 4 {
        return Err(io(
            path,
            format!(
                "expected {} bytes ({width}x{height} float32), found {}",
                width * height * 4,
                bytes.len()
            ),
        ));
    }
    let metres = bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .map(|m| {
            if m.is_finite() && m > 0.0 {
                m
            } else {
                f32::NAN
            }
        })
        .collect();
    Ok(Depth {
        width,
        height,
        metres,
    })
}

/// Writes a depth image as a 16-bit PNG in millimetres (for generated benchmarks).
pub fn write_depth_png(path: &Path, d: &Depth) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|e| written(path, e))?;
    let mut enc = png::Encoder::new(
        std::io::BufWriter::new(file),
        d.width as u32,
        d.height as u32,
    );
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let mut w = enc.write_header().map_err(|e| written(path, e))?;
    let data: Vec<u8> = d
        .metres
        .iter()
        .flat_map(|m| {
            if m.is_finite() {
                ((m * 1000.0).round().clamp(0.0, 65535.0) as u16).to_be_bytes()
            } else {
                [0, 0]
            }
        })
        .collect();
    w.write_image_data(&data).map_err(|e| written(path, e))
}

/// Reads an 8-bit mask PNG: non-zero inside.
pub fn read_mask_png(path: &Path, width: usize, height: usize) -> Result<Vec<bool>> {
    let file = std::fs::File::open(path).map_err(|e| written(path, e))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder
        .read_info()
        .map_err(|e| io(path, format!("not a readable PNG: {e}")))?;
    let (w, h) = (reader.info().width as usize, reader.info().height as usize);
    if (w, h) != (width, height) {
        return Err(io(
            path,
            format!("the mask is {w}x{h}, the camera says {width}x{height}"),
        ));
    }
    let mut buf = vec![
        0u8;
        reader
            .output_buffer_size()
            .ok_or_else(|| io(path, "image too large"))?
    ];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| io(path, format!("corrupt PNG data: {e}")))?;
    let channels = frame.line_size / width.max(1);
    Ok((0..width * height)
        .map(|i| buf[i * channels] != 0)
        .collect())
}

/// A row-major mask as COCO-style uncompressed RLE (column-major, zeros first) and its box
/// `[x_min, y_min, x_max, y_max]` in pixels (`None` for an empty mask).
pub fn encode_rle(
    inside: &dyn Fn(usize, usize) -> bool,
    width: usize,
    height: usize,
) -> (Vec<usize>, Option<[usize; 4]>) {
    let (mut x0, mut y0, mut x1, mut y1) = (width, height, 0, 0);
    let mut counts = Vec::new();
    let (mut run, mut on) = (0usize, false);
    for u in 0..width {
        for v in 0..height {
            let here = inside(u, v);
            if here {
                x0 = x0.min(u);
                y0 = y0.min(v);
                x1 = x1.max(u + 1);
                y1 = y1.max(v + 1);
            }
            if here != on {
                counts.push(run);
                run = 0;
                on = here;
            }
            run += 1;
        }
    }
    counts.push(run);
    (counts, (x1 > x0).then_some([x0, y0, x1, y1]))
}

/// Why run-length mask data cannot be decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RleError {
    /// The mask's size is not the camera's.
    #[error("the mask is {}x{}, the camera says {}x{}", .mask[0], .mask[1], .camera[0], .camera[1])]
    Size {
        /// The mask's width and height.
        mask: [usize; 2],
        /// The camera's.
        camera: [usize; 2],
    },
    /// The run lengths do not cover the image exactly (`None`: they overflow).
    #[error("the run lengths add up to {}, expected {expected}", .total.map_or("more than can be counted".to_string(), |t| t.to_string()))]
    Length {
        /// Their sum.
        total: Option<usize>,
        /// Width times height.
        expected: usize,
    },
}

/// Decodes COCO-style uncompressed RLE (column-major, zeros first) into a row-major mask.
pub fn decode_rle(
    size: [usize; 2],
    counts: &[usize],
    width: usize,
    height: usize,
) -> std::result::Result<Vec<bool>, RleError> {
    let [h, w] = size;
    if (w, h) != (width, height) {
        return Err(RleError::Size {
            mask: [w, h],
            camera: [width, height],
        });
    }
    // Checked: absurd run lengths must not wrap around to the right total.
    let total = counts.iter().try_fold(0usize, |s, &n| s.checked_add(n));
    if total != w.checked_mul(h) {
        return Err(RleError::Length {
            total,
            expected: w.saturating_mul(h),
        });
    }
    let mut mask = vec![false; w * h];
    let mut k = 0usize;
    for (run, &n) in counts.iter().enumerate() {
        for _ in 0..n {
            if run % 2 == 1 {
                let (col, row) = (k / h, k % h);
                mask[row * w + col] = true;
            }
            k += 1;
        }
    }
    Ok(mask)
}

//! A GIF encoder for the animation's RGB frames with one fixed palette: a 6×6×6 colour cube, 24 greys and the
//! report's own colours exactly. Mapping through a 32×32×32 lookup table costs one load per pixel, where
//! plotters' encoder quantises every frame anew (NeuQuant), which dominated `solve`'s run time.

use super::draw;
use crate::error::{Error, Result};
use plotters::style::RGBColor;
use std::path::Path;

/// The palette, RGB triples (256 entries).
fn palette() -> Vec<[u8; 3]> {
    let mut p: Vec<[u8; 3]> = Vec::with_capacity(256);
    for r in 0..6u8 {
        for g in 0..6u8 {
            for b in 0..6u8 {
                p.push([r * 51, g * 51, b * 51]);
            }
        }
    }
    for k in 1..=24u32 {
        let v = (k * 255 / 25) as u8;
        p.push([v, v, v]);
    }
    let own: Vec<RGBColor> = [
        draw::ELLIPSE,
        draw::BODY_LEFT,
        draw::BODY_RIGHT,
        draw::GROUND,
        draw::GROUND_EDGE,
        draw::FROZEN,
    ]
    .into_iter()
    .chain(draw::PALETTE)
    .collect();
    for c in own {
        p.push([c.0, c.1, c.2]);
    }
    // Terrain as drawn: 60 % ground over white.
    let mix = |c: u8| (0.6 * c as f64 + 0.4 * 255.0).round() as u8;
    p.push([mix(draw::GROUND.0), mix(draw::GROUND.1), mix(draw::GROUND.2)]);
    p.truncate(256);
    while p.len() < 256 {
        p.push([255, 255, 255]);
    }
    p
}

/// Palette index of every 5-bit-per-channel colour.
fn lookup(p: &[[u8; 3]]) -> Vec<u8> {
    let mut lut = vec![0u8; 32 * 32 * 32];
    for (k, e) in lut.iter_mut().enumerate() {
        let c = [(k >> 10) as i32, ((k >> 5) & 31) as i32, (k & 31) as i32].map(|v| v * 255 / 31);
        let d = |q: &[u8; 3]| (0..3).map(|i| (c[i] - q[i] as i32).pow(2)).sum::<i32>();
        *e = (0..p.len()).min_by_key(|&i| d(&p[i])).unwrap_or(0) as u8;
    }
    lut
}

/// Writes RGB frames (`w`×`h`, 3 bytes a pixel) as a looping GIF with `delay_cs` hundredths of a second each.
pub struct GifWriter {
    enc: gif::Encoder<std::io::BufWriter<std::fs::File>>,
    lut: Vec<u8>,
    size: (u16, u16),
    delay_cs: u16,
    file: String,
    /// The previous frame's indices: unchanged pixels are written transparent (smaller file).
    prev: Option<Vec<u8>>,
}

/// Palette slot used as "unchanged" (a padding entry the lookup never picks: white is found first in the cube).
const KEEP: u8 = 255;

fn gerr(file: &str, e: impl std::fmt::Display) -> Error {
    Error::Io {
        file: file.to_string(),
        err: std::io::Error::other(super::draw::os_message(&e.to_string())),
    }
}

impl GifWriter {
    /// Creates `path` for a looping GIF of `w × h` px frames shown `delay_cs` hundredths of a second each.
    pub fn create(path: &Path, (w, h): (u32, u32), delay_cs: u16) -> Result<GifWriter> {
        let file = path.display().to_string();
        let f = std::fs::File::create(path).map_err(|e| gerr(&file, e))?;
        let p = palette();
        let flat: Vec<u8> = p.iter().flatten().copied().collect();
        let mut enc =
            gif::Encoder::new(std::io::BufWriter::new(f), w as u16, h as u16, &flat).map_err(|e| gerr(&file, e))?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(|e| gerr(&file, e))?;
        Ok(GifWriter {
            enc,
            lut: lookup(&p),
            size: (w as u16, h as u16),
            delay_cs,
            file,
            prev: None,
        })
    }

    /// Appends one frame of packed RGB bytes (`w × h × 3`), mapped to the fixed palette.
    pub fn frame(&mut self, rgb: &[u8]) -> Result<()> {
        let idx: Vec<u8> = rgb
            .chunks_exact(3)
            .map(|c| self.lut[((c[0] as usize >> 3) << 10) | ((c[1] as usize >> 3) << 5) | (c[2] as usize >> 3)])
            .collect();
        let (pixels, transparent) = match &self.prev {
            Some(p) => (
                idx.iter().zip(p).map(|(a, b)| if a == b { KEEP } else { *a }).collect(),
                Some(KEEP),
            ),
            None => (idx.clone(), None),
        };
        let mut f = gif::Frame::from_indexed_pixels(self.size.0, self.size.1, &pixels, transparent);
        f.delay = self.delay_cs;
        f.dispose = gif::DisposalMethod::Keep;
        self.prev = Some(idx);
        self.enc.write_frame(&f).map_err(|e| gerr(&self.file, e))
    }
}

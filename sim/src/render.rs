//! Frames: a small rasteriser (walls in grey, particles coloured by a value) writing indexed PNGs,
//! and an animated GIF preview of the same frames.

use std::fs::File;
use std::io::{self, BufWriter};
use std::path::Path;

use crate::geometry::P2;

/// Palette index of the background.
const BACKGROUND: u8 = 0;
/// Palette index of the walls.
const WALL: u8 = 1;
/// First palette index of the colour map (254 entries).
const MAP0: u8 = 2;

/// The 256-colour palette: white, grey, then a viridis-like colour map.
pub fn palette() -> Vec<u8> {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let mut p = vec![255, 255, 255, 150, 150, 150];
    for k in 0..254 {
        let t = k as f64 / 253.0 * (STOPS.len() - 1) as f64;
        let i = (t.floor() as usize).min(STOPS.len() - 2);
        let f = t - i as f64;
        for (a, b) in STOPS[i].iter().zip(&STOPS[i + 1]) {
            p.push((a * (1.0 - f) + b * f).round() as u8);
        }
    }
    p
}

/// An indexed-colour image of the domain.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Palette indices, row-major from the top.
    pub pixels: Vec<u8>,
    origin: P2,
    scale: f64,
}

impl Frame {
    /// A blank frame of the domain `[lo, hi]`, `width` pixels wide (height by aspect, at most
    /// twice the width).
    pub fn new(lo: P2, hi: P2, width: usize) -> Frame {
        let scale = width as f64 / (hi.x - lo.x);
        let height = (((hi.y - lo.y) * scale).ceil() as usize).clamp(1, 2 * width);
        Frame {
            width,
            height,
            pixels: vec![BACKGROUND; width * height],
            origin: P2::new(lo.x, hi.y),
            scale,
        }
    }

    fn to_px(&self, p: P2) -> (f64, f64) {
        (
            (p.x - self.origin.x) * self.scale,
            (self.origin.y - p.y) * self.scale,
        )
    }

    /// Fills the triangles in the wall colour.
    pub fn draw_triangles(&mut self, tris: &[[P2; 3]]) {
        for t in tris {
            let px = t.map(|p| self.to_px(p));
            let x0 = px
                .iter()
                .map(|p| p.0)
                .fold(f64::INFINITY, f64::min)
                .floor()
                .max(0.0) as usize;
            let x1 = (px
                .iter()
                .map(|p| p.0)
                .fold(f64::NEG_INFINITY, f64::max)
                .ceil()
                .max(0.0) as usize)
                .min(self.width);
            let y0 = px
                .iter()
                .map(|p| p.1)
                .fold(f64::INFINITY, f64::min)
                .floor()
                .max(0.0) as usize;
            let y1 = (px
                .iter()
                .map(|p| p.1)
                .fold(f64::NEG_INFINITY, f64::max)
                .ceil()
                .max(0.0) as usize)
                .min(self.height);
            let tp = px.map(|(x, y)| P2::new(x, y));
            for y in y0..y1 {
                for x in x0..x1 {
                    let c = P2::new(x as f64 + 0.5, y as f64 + 0.5);
                    if crate::geometry::point_in_triangle(c, &tp) {
                        self.pixels[y * self.width + x] = WALL;
                    }
                }
            }
        }
    }

    /// Draws discs of diameter `diameter` (domain units, at least one pixel) coloured by
    /// `values` mapped linearly from `[lo, hi]` onto the colour map.
    pub fn draw_particles(&mut self, pos: &[P2], values: &[f64], lo: f64, hi: f64, diameter: f64) {
        let r = (0.5 * diameter * self.scale).max(0.5);
        let span = if hi > lo { hi - lo } else { 1.0 };
        for (p, v) in pos.iter().zip(values) {
            let (cx, cy) = self.to_px(*p);
            if !(cx.is_finite() && cy.is_finite()) {
                continue;
            }
            let t = ((v - lo) / span).clamp(0.0, 1.0);
            let t = if t.is_finite() { t } else { 0.0 };
            let colour = MAP0 + (t * 253.0).round() as u8;
            let x0 = (cx - r).floor().max(0.0) as usize;
            let x1 = ((cx + r).ceil().max(0.0) as usize).min(self.width);
            let y0 = (cy - r).floor().max(0.0) as usize;
            let y1 = ((cy + r).ceil().max(0.0) as usize).min(self.height);
            for y in y0..y1 {
                for x in x0..x1 {
                    let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                    if dx * dx + dy * dy <= r * r {
                        self.pixels[y * self.width + x] = colour;
                    }
                }
            }
        }
    }

    /// Writes the frame as an indexed PNG.
    pub fn write_png(&self, path: &Path) -> io::Result<()> {
        let w = BufWriter::new(File::create(path)?);
        let mut enc = png::Encoder::new(w, self.width as u32, self.height as u32);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_palette(palette());
        let mut writer = enc.write_header().map_err(io::Error::other)?;
        writer
            .write_image_data(&self.pixels)
            .map_err(io::Error::other)?;
        writer.finish().map_err(io::Error::other)
    }
}

/// An animated GIF preview, frames appended one by one.
pub struct Preview {
    enc: gif::Encoder<BufWriter<File>>,
    width: u16,
    height: u16,
    step: usize,
}

impl std::fmt::Debug for Preview {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Preview")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

impl Preview {
    /// Starts a preview of frames of `width × height`, downsampled by `step` (≥ 1).
    pub fn create(path: &Path, width: usize, height: usize, step: usize) -> io::Result<Preview> {
        let step = step.max(1);
        let (w, h) = ((width / step).max(1), (height / step).max(1));
        let (w, h) = (
            w.min(u16::MAX as usize) as u16,
            h.min(u16::MAX as usize) as u16,
        );
        let file = BufWriter::new(File::create(path)?);
        let mut enc = gif::Encoder::new(file, w, h, &palette()).map_err(io::Error::other)?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(io::Error::other)?;
        Ok(Preview {
            enc,
            width: w,
            height: h,
            step,
        })
    }

    /// Appends a frame (shown for `delay_cs` hundredths of a second).
    pub fn push(&mut self, frame: &Frame, delay_cs: u16) -> io::Result<()> {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut px = vec![BACKGROUND; w * h];
        for y in 0..h {
            for x in 0..w {
                // Keep the most "interesting" pixel of each block: particles over walls over
                // background.
                let mut best = BACKGROUND;
                for sy in 0..self.step {
                    for sx in 0..self.step {
                        let (fx, fy) = (x * self.step + sx, y * self.step + sy);
                        if fx < frame.width && fy < frame.height {
                            let v = frame.pixels[fy * frame.width + fx];
                            if v >= MAP0 || (v == WALL && best < MAP0) {
                                best = best.max(v);
                            }
                        }
                    }
                }
                px[y * w + x] = best;
            }
        }
        let mut f = gif::Frame::from_indexed_pixels(self.width, self.height, px, None);
        f.delay = delay_cs;
        self.enc.write_frame(&f).map_err(io::Error::other)
    }
}

//! Small line charts drawn straight into an RGB image (the `image` crate plus
//! an 8x8 bitmap font), for the sweep report. Deterministic: the same data
//! gives the same PNG bytes.

use image::{ImageEncoder, Rgb, RgbImage};
use std::path::Path;

pub type Color = [u8; 3];

pub const BLACK: Color = [0, 0, 0];
pub const GREY: Color = [200, 200, 200];
pub const WHITE: Color = [255, 255, 255];
/// Colour-blind-safe series colours (Okabe-Ito).
pub const PALETTE: [Color; 7] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
    [120, 120, 120],
];

/// A drawing surface.
pub struct Canvas {
    pub img: RgbImage,
}

impl Canvas {
    pub fn new(w: u32, h: u32) -> Self {
        Canvas {
            img: RgbImage::from_pixel(w, h, Rgb(WHITE)),
        }
    }

    fn put(&mut self, x: i64, y: i64, c: Color) {
        if x >= 0 && y >= 0 && (x as u32) < self.img.width() && (y as u32) < self.img.height() {
            self.img.put_pixel(x as u32, y as u32, Rgb(c));
        }
    }

    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Color) {
        for y in y0.min(y1)..=y0.max(y1) {
            for x in x0.min(x1)..=x0.max(x1) {
                self.put(x, y, c);
            }
        }
    }

    /// A line `width` pixels wide; `dash` > 0 draws dash-pixel dashes.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), width: i64, c: Color, dash: u32) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let n = dx.abs().max(dy.abs()).ceil().max(1.0) as u32;
        let r = width / 2;
        for i in 0..=n {
            if dash > 0 && (i / dash) % 2 == 1 {
                continue;
            }
            let t = f64::from(i) / f64::from(n);
            let (x, y) = ((a.0 + t * dx).round() as i64, (a.1 + t * dy).round() as i64);
            self.fill_rect(x - r, y - r, x - r + width - 1, y - r + width - 1, c);
        }
    }

    pub fn marker(&mut self, p: (f64, f64), size: i64, c: Color) {
        let (x, y) = (p.0.round() as i64, p.1.round() as i64);
        for yy in -size..=size {
            for xx in -size..=size {
                if xx * xx + yy * yy <= size * size {
                    self.put(x + xx, y + yy, c);
                }
            }
        }
    }

    /// Text in the 8x8 font at `scale`; (x, y) is the top left corner.
    pub fn text(&mut self, x: i64, y: i64, s: &str, scale: i64, c: Color) {
        for (k, ch) in s.chars().enumerate() {
            let code = if ch.is_ascii() {
                ch as usize
            } else {
                b'?' as usize
            };
            let glyph = font8x8::legacy::BASIC_LEGACY[code];
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        let px = x + (k as i64 * 8 + col) * scale;
                        let py = y + row as i64 * scale;
                        self.fill_rect(px, py, px + scale - 1, py + scale - 1, c);
                    }
                }
            }
        }
    }

    pub fn text_width(s: &str, scale: i64) -> i64 {
        s.chars().count() as i64 * 8 * scale
    }

    /// PNG bytes of the image.
    pub fn png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(
                self.img.as_raw(),
                self.img.width(),
                self.img.height(),
                image::ExtendedColorType::Rgb8,
            )
            .expect("encoding a PNG into memory cannot fail");
        out
    }

    pub fn save(&self, path: &Path) -> Result<(), crate::atomic::WriteError> {
        crate::atomic::write_file(path, &self.png())
    }
}

/// One data series of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: Color,
    /// Dashed line (e.g. computed rather than measured values).
    pub dashed: bool,
    /// Draw the line between the points (else markers only).
    pub line: bool,
}

/// A line chart with a y axis from 0.
#[derive(Clone, Debug, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Fixed x tick positions and labels (else automatic).
    pub x_ticks: Vec<(f64, String)>,
}

/// A "nice" tick step (1, 2 or 5 times a power of ten) for `range`.
fn nice_step(range: f64, ticks: f64) -> f64 {
    let raw = (range / ticks).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let k = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    k * p
}

fn fmt_tick(v: f64, step: f64) -> String {
    if v.abs() >= 1e6 && step >= 1e5 {
        format!("{}M", trim(v / 1e6))
    } else if v.abs() >= 1e3 && step >= 100.0 {
        format!("{}k", trim(v / 1e3))
    } else {
        trim(v)
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

impl Chart {
    /// Draws the chart into the rectangle (x, y, w, h) of `c`.
    pub fn draw(&self, c: &mut Canvas, x: i64, y: i64, w: i64, h: i64) {
        let (left, right, top, bottom) = (x + 70, x + w - 10, y + 46, y + h - 40);
        c.text(x + 8, y + 6, &self.title, 2, BLACK);
        c.text(x + 8, y + 28, &self.y_label, 1, BLACK);
        let pts = self.series.iter().flat_map(|s| s.points.iter());
        let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0f64);
        for &(px, py) in pts {
            x0 = x0.min(px);
            x1 = x1.max(px);
            y1 = y1.max(py);
        }
        for (t, _) in &self.x_ticks {
            x0 = x0.min(*t);
            x1 = x1.max(*t);
        }
        if !x0.is_finite() {
            (x0, x1) = (0.0, 1.0);
        }
        let pad = ((x1 - x0) * 0.06).max(1e-9);
        let (x0, x1) = (x0 - pad, x1 + pad);
        let ystep = nice_step(y1.max(1e-9), 5.0);
        let y1 = ((y1 / ystep).ceil() * ystep).max(ystep);
        let sx = |v: f64| left as f64 + (v - x0) / (x1 - x0) * (right - left) as f64;
        let sy = |v: f64| bottom as f64 - v / y1 * (bottom - top) as f64;
        // Grid and y ticks.
        let mut v = 0.0;
        while v <= y1 + ystep * 0.01 {
            let py = sy(v);
            c.line((left as f64, py), (right as f64, py), 1, GREY, 0);
            let l = fmt_tick(v, ystep);
            c.text(
                left - 6 - Canvas::text_width(&l, 1),
                py as i64 - 4,
                &l,
                1,
                BLACK,
            );
            v += ystep;
        }
        // x ticks.
        let ticks: Vec<(f64, String)> = if self.x_ticks.is_empty() {
            let step = nice_step(x1 - x0, 6.0);
            let mut t = (x0 / step).ceil() * step;
            let mut out = Vec::new();
            while t <= x1 {
                out.push((t, fmt_tick(t, step)));
                t += step;
            }
            out
        } else {
            self.x_ticks.clone()
        };
        for (t, l) in &ticks {
            let px = sx(*t);
            c.line((px, bottom as f64), (px, bottom as f64 + 4.0), 1, BLACK, 0);
            c.text(
                px as i64 - Canvas::text_width(l, 1) / 2,
                bottom + 8,
                l,
                1,
                BLACK,
            );
        }
        c.text(
            (left + right) / 2 - Canvas::text_width(&self.x_label, 1) / 2,
            bottom + 22,
            &self.x_label,
            1,
            BLACK,
        );
        // Axes.
        c.line(
            (left as f64, top as f64),
            (left as f64, bottom as f64),
            1,
            BLACK,
            0,
        );
        c.line(
            (left as f64, bottom as f64),
            (right as f64, bottom as f64),
            1,
            BLACK,
            0,
        );
        // Series.
        for s in &self.series {
            let p: Vec<(f64, f64)> = s.points.iter().map(|&(a, b)| (sx(a), sy(b))).collect();
            if s.line {
                for w in p.windows(2) {
                    c.line(w[0], w[1], 2, s.color, if s.dashed { 6 } else { 0 });
                }
            }
            for &q in &p {
                c.marker(q, 3, s.color);
            }
        }
        // Legend, top left inside the plot.
        let mut ly = top + 6;
        for s in &self.series {
            let lx = left + 10;
            c.line(
                (lx as f64, ly as f64 + 4.0),
                (lx as f64 + 18.0, ly as f64 + 4.0),
                2,
                s.color,
                if s.dashed { 4 } else { 0 },
            );
            c.marker((lx as f64 + 9.0, ly as f64 + 4.0), 2, s.color);
            c.text(lx + 24, ly, &s.label, 1, BLACK);
            ly += 12;
        }
    }
}

/// Several charts side by side in a grid of `cols` columns, each `w` x `h`.
pub fn grid(charts: &[Chart], cols: usize, w: i64, h: i64) -> Canvas {
    let cols = cols.max(1);
    let rows = charts.len().div_ceil(cols).max(1);
    let mut c = Canvas::new((w * cols as i64) as u32, (h * rows as i64) as u32);
    for (k, ch) in charts.iter().enumerate() {
        let (col, row) = ((k % cols) as i64, (k / cols) as i64);
        ch.draw(&mut c, col * w, row * h, w, h);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice() {
        assert_eq!(nice_step(100.0, 5.0), 20.0);
        assert_eq!(nice_step(7.0, 5.0), 2.0);
        assert_eq!(nice_step(2500.0, 5.0), 500.0);
        assert_eq!(fmt_tick(2_000_000.0, 500_000.0), "2M");
        assert_eq!(fmt_tick(1500.0, 500.0), "1.5k");
        assert_eq!(fmt_tick(0.0, 5.0), "0");
    }

    #[test]
    fn chart_draws_deterministically() {
        let ch = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series {
                label: "a".into(),
                points: vec![(1.0, 2.0), (2.0, 5.0)],
                color: PALETTE[0],
                dashed: true,
                line: true,
            }],
            x_ticks: vec![],
        };
        let a = grid(&[ch.clone(), ch.clone()], 2, 300, 200).png();
        let b = grid(&[ch.clone(), ch], 2, 300, 200).png();
        assert_eq!(a, b);
        let img = image::load_from_memory(&a).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (600, 200));
        // Something of the series colour was drawn.
        assert!(img.pixels().any(|p| p.0 == PALETTE[0]));
    }
}

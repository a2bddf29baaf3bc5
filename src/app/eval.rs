//! The Middlebury v2 scorecard (paper Table II): bad pixels |d - gt| > 1 over
//! the nonocc / all / disc masks (mask value 255), gt = stored value / scale.

use crate::app::imageio::{load_grey, load_rgb, ImageError};
use crate::model::{Frame, Rgb};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A Middlebury scene: its name, gt scale and the ndisp its protocol searches.
#[derive(Clone, Copy, Debug)]
pub struct SceneInfo {
    pub name: &'static str,
    pub scale: u32,
    pub ndisp: usize,
}

pub const SCENES: [SceneInfo; 4] = [
    SceneInfo {
        name: "tsukuba",
        scale: 16,
        ndisp: 16,
    },
    SceneInfo {
        name: "venus",
        scale: 8,
        ndisp: 20,
    },
    SceneInfo {
        name: "teddy",
        scale: 4,
        ndisp: 60,
    },
    SceneInfo {
        name: "cones",
        scale: 4,
        ndisp: 60,
    },
];

pub struct Scene {
    pub info: SceneInfo,
    pub left: Frame<Rgb>,
    pub right: Frame<Rgb>,
    pub gt: Frame<u8>,
    pub nonocc: Frame<u8>,
    pub all: Frame<u8>,
    pub disc: Frame<u8>,
}

impl Scene {
    pub fn load(dir: &Path, info: SceneInfo) -> Result<Scene, ImageError> {
        let d = dir.join(info.name);
        Ok(Scene {
            info,
            left: load_rgb(&d.join("left.png"))?,
            right: load_rgb(&d.join("right.png"))?,
            gt: load_grey(&d.join("gt.png"))?,
            nonocc: load_grey(&d.join("nonocc.png"))?,
            all: load_grey(&d.join("all.png"))?,
            disc: load_grey(&d.join("disc.png"))?,
        })
    }
}

/// Percent of bad pixels in the three masks.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct SceneScore {
    pub nonocc: f64,
    pub all: f64,
    pub disc: f64,
}

/// Is estimate `d` (pixels) bad against stored gt value `g` at `scale`?
/// |d - g/scale| > 1  <=>  |d*scale - g| > scale (exact in integers for integer d).
#[inline]
pub fn is_bad(d: f64, g: u8, scale: u32) -> bool {
    (d * scale as f64 - g as f64).abs() > scale as f64
}

/// Score a disparity map (any numeric type, in pixels).
pub fn score(d: &Frame<f32>, gt: &Frame<u8>, scale: u32, masks: [&Frame<u8>; 3]) -> SceneScore {
    let pct = |mask: &Frame<u8>| {
        let mut n = 0usize;
        let mut bad = 0usize;
        for k in 0..d.data.len() {
            if mask.data[k] == 255 {
                n += 1;
                if is_bad(d.data[k] as f64, gt.data[k], scale) {
                    bad += 1;
                }
            }
        }
        if n == 0 {
            0.0
        } else {
            100.0 * bad as f64 / n as f64
        }
    };
    SceneScore {
        nonocc: pct(masks[0]),
        all: pct(masks[1]),
        disc: pct(masks[2]),
    }
}

/// Bad-pixel map for viewing: grey = image brightness / 3, bad pixels in the
/// `all` mask red (in nonocc) or orange (occluded), masked-out pixels black.
pub fn bad_pixel_map(d: &Frame<f32>, s: &Scene) -> Frame<Rgb> {
    Frame::from_fn(d.w, d.h, |x, y| {
        let k = y * d.w + x;
        if s.all.data[k] != 255 {
            return [0, 0, 0];
        }
        if is_bad(d.data[k] as f64, s.gt.data[k], s.info.scale) {
            if s.nonocc.data[k] == 255 {
                [255, 0, 0]
            } else {
                [255, 160, 0]
            }
        } else {
            let g = crate::model::grey::grey(s.left.data[k]) / 3 + 40;
            [g, g, g]
        }
    })
}

#[derive(Clone, Debug, Serialize)]
pub struct Scorecard {
    pub engine: String,
    pub preset: String,
    pub scenes: Vec<(String, SceneScore)>,
    /// Average of the 12 numbers (the paper's "average percent bad pixel").
    pub average: f64,
}

impl Scorecard {
    pub fn new(engine: &str, preset: &str, scenes: Vec<(String, SceneScore)>) -> Self {
        let sum: f64 = scenes.iter().map(|(_, s)| s.nonocc + s.all + s.disc).sum();
        let average = sum / (3 * scenes.len().max(1)) as f64;
        Scorecard {
            engine: engine.into(),
            preset: preset.into(),
            scenes,
            average,
        }
    }

    /// Table II layout as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("| engine |");
        for (n, _) in &self.scenes {
            s += &format!(" {n} nonocc | {n} all | {n} disc |");
        }
        s += " average |\n|---|";
        for _ in &self.scenes {
            s += "---|---|---|";
        }
        s += "---|\n";
        s += &format!("| {} ({}) |", self.engine, self.preset);
        for (_, v) in &self.scenes {
            s += &format!(" {:.2} | {:.2} | {:.2} |", v.nonocc, v.all, v.disc);
        }
        s += &format!(" **{:.2}** |\n", self.average);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_score() {
        // 4 pixels, scale 4: gt = 8, 8, 8, 0 (2 px, 2 px, 2 px, unknown)
        let gt = Frame {
            w: 4,
            h: 1,
            data: vec![8u8, 8, 8, 0],
        };
        let d = Frame {
            w: 4,
            h: 1,
            data: vec![2.0f32, 3.0, 3.5, 9.0],
        };
        let all = Frame {
            w: 4,
            h: 1,
            data: vec![255u8, 255, 255, 0],
        };
        let nonocc = Frame {
            w: 4,
            h: 1,
            data: vec![255u8, 255, 0, 0],
        };
        let disc = Frame {
            w: 4,
            h: 1,
            data: vec![128u8, 255, 0, 0],
        };
        // |2-2|=0 ok; |3-2|=1 ok (not > 1); |3.5-2|=1.5 bad
        let s = score(&d, &gt, 4, [&nonocc, &all, &disc]);
        assert_eq!(s.nonocc, 0.0);
        assert!((s.all - 100.0 / 3.0).abs() < 1e-9);
        assert_eq!(s.disc, 0.0);
        let sc = Scorecard::new("model", "paper", vec![("a".into(), s)]);
        assert!((sc.average - 100.0 / 9.0).abs() < 1e-9);
        assert!(is_bad(4.0, 8, 4));
    }
}

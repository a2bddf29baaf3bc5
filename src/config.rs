//! `CoreConfig`: every parameter of a generated core, its presets and its
//! validation. The same struct drives the golden model, the float reference
//! and (later) the RTL generator, so a core and its model cannot disagree.

use crate::model::boxfilter::Window;
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// Which vertical/horizontal wavelet front end runs before the cost volume.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DwtMode {
    /// No DWT: the whole pipeline runs at full resolution.
    None,
    /// The paper's flow: vertical Haar approximation, H/2 x W samples.
    Vertical,
    /// Model only: vertical and horizontal Haar (H/2 x W/2), disparities halved.
    #[serde(rename = "2d")]
    TwoD,
    /// Model only: two vertical levels (H/4 x W).
    TwoLevel,
}

/// How the half-resolution disparity rows are brought back to full height.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UpsampleMode {
    /// Paper eq. 9: even rows copy, odd rows average the two neighbours (floor).
    Average,
    /// Odd rows take the neighbour whose guidance grey is closest to the
    /// full-resolution grey of the pixel.
    EdgeAware,
}

/// Where the right disparity map (for the LR check) comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RightMapMode {
    /// The paper's: dR(x) = argmin_d q(x + d, d) from the left-guided volume.
    ShiftedLeft,
    /// A second volume filtered with the right grey image as guidance.
    RightGuided,
}

/// All parameters of one core. Unknown TOML keys are rejected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoreConfig {
    /// Core name, used for generated module and file names.
    #[serde(default = "default_name")]
    pub name: String,
    /// Number of disparities searched: d in 0..dmax.
    pub dmax: usize,
    /// Vertical box-filter radius of the guided filter, in volume rows (after
    /// the DWT); also the horizontal radius unless `radius_x` is given.
    pub radius: usize,
    /// Horizontal box-filter radius, in volume columns. Absent: `radius`
    /// (square window). The window is (2 radius_x + 1) x (2 radius + 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_x: Option<usize>,
    /// Guided-filter regulariser, in grey-level^2 units (8-bit grey). Must be >= 1
    /// (the paper's eps = 0 would divide by zero on flat windows).
    pub eps: u32,
    /// Colour truncation threshold Tc, on the per-channel mean absolute difference.
    pub tc: u32,
    /// Gradient truncation threshold Tg, on the central-difference x-gradient.
    pub tg: u32,
    /// log2 of the weight of the truncated colour term (the alpha balance).
    pub alpha_color_shift: u32,
    /// log2 of the weight of the truncated gradient term.
    pub alpha_grad_shift: u32,
    /// Frame width in pixels.
    pub width: usize,
    /// Frame height in pixels.
    pub height: usize,
    /// Median window: 1 (off), 3 (the paper's) or 5 (model only).
    pub median: usize,
    pub dwt: DwtMode,
    pub upsample: UpsampleMode,
    pub right_map: RightMapMode,
    /// Fixed-point: fractional bits of the guided-filter coefficient `a`.
    #[serde(default = "default_a_frac_bits")]
    pub a_frac_bits: u32,
    /// Fixed-point: stored width of `a` (signed, saturating): the second
    /// box pass keeps 2 radius rows of it per disparity.
    #[serde(default = "default_a_bits")]
    pub a_bits: u32,
    /// Fixed-point: LSBs of `2 N b` dropped before it is stored.
    #[serde(default = "default_b_shift")]
    pub b_shift: u32,
    /// Fixed-point: stored width of `2 N b >> b_shift` (signed, saturating).
    #[serde(default = "default_b_bits")]
    pub b_bits: u32,
    /// Fixed-point: clock frequency the core is constrained for (MHz).
    #[serde(default = "default_clock_mhz")]
    pub clock_mhz: f64,
    /// FPGA part the constraints and scripts target: a Xilinx 7-series part
    /// (XDC, Vivado) or a Lattice ECP5 (LPF, yosys + nextpnr; `route`).
    #[serde(default = "default_part")]
    pub part: String,
    /// ECP5 package (default CABGA381); a Xilinx part name includes its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub package: Option<String>,
}

fn default_name() -> String {
    "stereo_core".into()
}
fn default_a_frac_bits() -> u32 {
    6
}
fn default_a_bits() -> u32 {
    10
}
fn default_b_shift() -> u32 {
    6
}
fn default_b_bits() -> u32 {
    13
}
fn default_clock_mhz() -> f64 {
    150.0
}
fn default_part() -> String {
    "xc7vx485tffg1761-2".into()
}

/// Keys a serialised config may leave out (`None`).
const OPTIONAL_KEYS: &[&str] = &["radius_x", "package"];

/// Names accepted by `--preset`.
pub const PRESETS: &[&str] = &["paper", "best", "core16", "core32", "core64", "ecp5"];

#[derive(Debug, Error)]
pub enum ConfigError {
    #[error("cannot read config {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("config {path}: {msg}")]
    Parse { path: String, msg: String },
    #[error("unknown preset '{0}' (known: paper, best, core16, core32, core64, ecp5)")]
    UnknownPreset(String),
    #[error("invalid config: {0}")]
    Invalid(String),
}

impl CoreConfig {
    /// The paper's flow: {r, eps, Tc, Tg} = {3, 0 -> 1, 7, 2}, 3x3 median, vertical
    /// DWT, averaging IDWT, right map from the shifted left volume. Frame size and
    /// dmax are those of core-64 at 1280x720; `eval` overrides them per scene.
    pub fn paper() -> Self {
        CoreConfig {
            name: "paper".into(),
            dmax: 64,
            radius: 3,
            radius_x: None,
            eps: 1,
            tc: 7,
            tg: 2,
            alpha_color_shift: 0,
            alpha_grad_shift: 4,
            width: 1280,
            height: 720,
            median: 3,
            dwt: DwtMode::Vertical,
            upsample: UpsampleMode::Average,
            right_map: RightMapMode::ShiftedLeft,
            a_frac_bits: default_a_frac_bits(),
            a_bits: default_a_bits(),
            b_shift: default_b_shift(),
            b_bits: default_b_bits(),
            clock_mhz: default_clock_mhz(),
            part: default_part(),
            package: None,
        }
    }

    /// core-N: the paper's algorithm at dmax = N, 1280x720.
    pub fn core(dmax: usize) -> Self {
        CoreConfig {
            name: format!("core{dmax}"),
            dmax,
            ..Self::paper()
        }
    }

    /// Beyond the paper: the same DWT front end and core-64 frame,
    /// with three changes, each explainable on its own:
    /// - a right-guided volume for the right map, filtered by the same GIFUs in
    ///   the cycles the DWT leaves idle (the paper derives the right map from
    ///   the left-guided volume);
    /// - edge-aware up-sampling: an odd row takes the neighbouring row's
    ///   disparity whose grey is closer to its own (the paper averages);
    /// - a window of 15 x 5 volume samples (radius_x 7, radius 2): after the
    ///   vertical DWT this is 15 x 10 full-resolution pixels, about square,
    ///   where the paper's 7 x 7 is twice as tall as wide. With the wider
    ///   window, a stronger gradient term (Tg 1 at weight 32: nearly a sign
    ///   test of the gradient difference), Tc 12 and eps 16 balance it.
    ///
    /// The constants were chosen on the four Middlebury pairs as a whole
    /// (no per-scene constants); their neighbours score within 0.1.
    pub fn best() -> Self {
        CoreConfig {
            name: "best".into(),
            radius: 2,
            radius_x: Some(7),
            eps: 16,
            tc: 12,
            tg: 1,
            alpha_color_shift: 0,
            alpha_grad_shift: 5,
            upsample: UpsampleMode::EdgeAware,
            right_map: RightMapMode::RightGuided,
            ..Self::paper()
        }
    }

    /// core-16 on a Lattice ECP5-85F (LFE5UM-85F, CABGA381, speed grade 6) at
    /// 100 MHz: the largest frame of the paper's 4:3 sizes whose block RAM
    /// fits the part's 208 DP16KD, placed and routed by `route` (nextpnr).
    pub fn ecp5() -> Self {
        CoreConfig {
            name: "ecp5".into(),
            width: 512,
            height: 384,
            clock_mhz: 100.0,
            part: "LFE5UM-85F".into(),
            package: Some("CABGA381".into()),
            ..Self::core(16)
        }
    }

    /// The FPGA family of `part` (and `package`).
    pub fn family(&self) -> Result<crate::vendor::part::Family, crate::vendor::part::VendorError> {
        crate::vendor::part::Family::of(&self.part, self.package.as_deref())
    }

    pub fn preset(name: &str) -> Result<Self, ConfigError> {
        match name {
            "paper" => Ok(Self::paper()),
            "best" => Ok(Self::best()),
            "core16" => Ok(Self::core(16)),
            "core32" => Ok(Self::core(32)),
            "core64" => Ok(Self::core(64)),
            "ecp5" => Ok(Self::ecp5()),
            other => Err(ConfigError::UnknownPreset(other.into())),
        }
    }

    /// A config from TOML. With `preset = "<name>"` the file lists only the
    /// keys it changes; every other key comes from that preset. Without it,
    /// every key must be given. Unknown keys are an error either way.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        // One line: "<file>:<line>: <message>" rather than toml's ASCII art.
        let parse_err = |e: toml::de::Error| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            ConfigError::Parse {
                path: match line {
                    Some(l) => format!("{origin}:{l}"),
                    None => origin.into(),
                },
                msg: e.message().trim().replace('\n', " "),
            }
        };
        let mut table: toml::Table = toml::from_str(text).map_err(parse_err)?;
        if let Some(p) = table.remove("preset") {
            let line_of = |key: &str| {
                text.lines()
                    .position(|l| {
                        l.trim_start()
                            .strip_prefix(key)
                            .is_some_and(|r| r.trim_start().starts_with('='))
                    })
                    .map_or(origin.to_string(), |i| format!("{origin}:{}", i + 1))
            };
            let name = p.as_str().ok_or_else(|| ConfigError::Parse {
                path: line_of("preset"),
                msg: format!("preset must be a string, one of {}", PRESETS.join(", ")),
            })?;
            let base = Self::preset(name)?;
            let mut merged = toml::Table::try_from(&base).expect("CoreConfig always serialises");
            let base_table = merged.clone();
            let typed = |t: toml::Table| -> Result<CoreConfig, String> {
                toml::Value::Table(t)
                    .try_into()
                    .map_err(|e: toml::de::Error| e.message().trim().replace('\n', " "))
            };
            for (k, v) in table {
                if !merged.contains_key(&k) && !OPTIONAL_KEYS.contains(&k.as_str()) {
                    return Err(ConfigError::Parse {
                        path: line_of(&k),
                        msg: format!("unknown field `{k}`"),
                    });
                }
                // Each key on its own over the preset, so that a wrong type
                // is reported at its line.
                let mut one = base_table.clone();
                one.insert(k.clone(), v.clone());
                if let Err(msg) = typed(one) {
                    return Err(ConfigError::Parse {
                        path: line_of(&k),
                        msg: format!("`{k}`: {msg}"),
                    });
                }
                merged.insert(k, v);
            }
            let cfg = typed(merged).map_err(|msg| ConfigError::Parse {
                path: origin.into(),
                msg,
            })?;
            cfg.validate()?;
            return Ok(cfg);
        }
        let cfg: CoreConfig = toml::from_str(text).map_err(parse_err)?;
        cfg.validate()?;
        Ok(cfg)
    }

    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Read {
            path: path.display().to_string(),
            source: e,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The whole config as TOML, each key with what it means
    /// (`dwt-stereo config`).
    pub fn to_commented_toml(&self, origin: &str) -> String {
        const COMMENTS: &[(&str, &str)] = &[
            ("name", "module and file prefix of the generated core"),
            ("dmax", "disparities searched: 0..dmax"),
            (
                "radius",
                "guided-filter radius: vertical, in volume rows (after the DWT)",
            ),
            (
                "radius_x",
                "horizontal radius (absent: radius); window (2 radius_x + 1) x (2 radius + 1)",
            ),
            ("eps", "guided-filter regulariser, grey-level^2, >= 1"),
            ("tc", "colour truncation, per-channel mean |dRGB|"),
            ("tg", "gradient truncation, central difference"),
            ("alpha_color_shift", "colour weight 2^shift"),
            ("alpha_grad_shift", "gradient weight 2^shift"),
            ("width", "frame width in pixels"),
            ("height", "frame height in pixels"),
            ("median", "1 (off), 3, or 5 (model only)"),
            (
                "dwt",
                "none | vertical | 2d | two-level (last two: model only)",
            ),
            ("upsample", "average | edge-aware"),
            ("right_map", "shifted-left | right-guided"),
            ("a_frac_bits", "fractional bits of the guided filter's a"),
            (
                "a_bits",
                "stored width of a (saturating): the second box pass's row buffers",
            ),
            ("b_shift", "LSBs of 2N b dropped before it is stored"),
            ("b_bits", "stored width of 2N b >> b_shift (saturating)"),
            ("clock_mhz", "clock the XDC constrains"),
            (
                "part",
                "FPGA part: Xilinx 7-series (XDC, build.tcl) or Lattice ECP5 (LPF, build.sh, route)",
            ),
            ("package", "ECP5 package (default CABGA381)"),
        ];
        let mut out = format!(
            "# dwt-stereo core config: {origin}. Use it with --config FILE, or keep only the\n\
             # keys you change under `preset = \"<name>\"` (paper, best, core16, core32, core64, ecp5).\n"
        );
        for line in self.to_toml().lines() {
            let key = line.split_once('=').map(|(k, _)| k.trim()).unwrap_or("");
            match COMMENTS.iter().find(|(k, _)| *k == key) {
                Some((_, c)) => out.push_str(&format!("{line:<23} # {c}\n")),
                None => out.push_str(&format!("{line}\n")),
            }
        }
        out
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("CoreConfig always serialises")
    }

    /// Same config for another frame size (used per scene and per image pair).
    pub fn with_size(&self, width: usize, height: usize) -> Self {
        CoreConfig {
            width,
            height,
            ..self.clone()
        }
    }

    /// Horizontal radius of the box window.
    pub fn rx(&self) -> usize {
        self.radius_x.unwrap_or(self.radius)
    }

    /// Vertical radius of the box window (`radius`).
    pub fn ry(&self) -> usize {
        self.radius
    }

    /// The guided filter's box window.
    pub fn window(&self) -> Window {
        Window::new(self.rx(), self.ry())
    }

    /// The radius for headers and messages: `3` for a square window,
    /// `2, radius_x 7` otherwise.
    pub fn radius_text(&self) -> String {
        if self.rx() == self.ry() {
            self.radius.to_string()
        } else {
            format!("{}, radius_x {}", self.radius, self.rx())
        }
    }

    /// Box-filter window area N = (2 rx + 1)(2 ry + 1).
    pub fn window_area(&self) -> u64 {
        self.window().area() as u64
    }

    /// Largest cost value: both truncated terms at their thresholds. Also the
    /// cost of a pixel whose match x - d lies left of the image.
    pub fn cost_max(&self) -> u32 {
        ((3 * self.tc) << self.alpha_color_shift) + ((2 * self.tg) << self.alpha_grad_shift)
    }

    /// (width, height) of the cost volume after the DWT front end.
    pub fn volume_size(&self) -> (usize, usize) {
        match self.dwt {
            DwtMode::None => (self.width, self.height),
            DwtMode::Vertical => (self.width, self.height.div_ceil(2)),
            DwtMode::TwoD => (self.width.div_ceil(2), self.height.div_ceil(2)),
            DwtMode::TwoLevel => (self.width, self.height.div_ceil(2).div_ceil(2)),
        }
    }

    /// Disparities searched in the (possibly horizontally halved) volume.
    pub fn volume_dmax(&self) -> usize {
        match self.dwt {
            DwtMode::TwoD => self.dmax.div_ceil(2),
            _ => self.dmax,
        }
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |m: String| Err(ConfigError::Invalid(m));
        if !(1..=256).contains(&self.dmax) {
            return bad(format!("dmax = {} is outside 1..=256", self.dmax));
        }
        if self.width < self.dmax {
            return bad(format!(
                "frame width {} is smaller than dmax {}",
                self.width, self.dmax
            ));
        }
        if self.radius == 0 || self.radius > 15 {
            return bad(format!("radius r = {} is outside 1..=15", self.radius));
        }
        if let Some(rx) = self.radius_x {
            if rx == 0 || rx > 15 {
                return bad(format!("radius_x = {rx} is outside 1..=15"));
            }
        }
        if self.eps == 0 {
            return bad(
                "eps = 0 divides by zero on flat windows; use eps >= 1 (grey-level^2 units)".into(),
            );
        }
        if self.eps > 1 << 20 {
            return bad(format!("eps = {} is larger than 2^20", self.eps));
        }
        if self.tc == 0 || self.tg == 0 {
            return bad("tc and tg must be >= 1".into());
        }
        if self.cost_max() > 255 {
            return bad(format!(
                "cost range (3*tc << alpha_color_shift) + (2*tg << alpha_grad_shift) = {} exceeds the 8-bit cost path",
                self.cost_max()
            ));
        }
        if !matches!(self.median, 1 | 3 | 5) {
            return bad(format!("median = {} must be 1 (off), 3 or 5", self.median));
        }
        if !(6..=14).contains(&self.a_frac_bits) {
            return bad(format!(
                "a_frac_bits = {} is outside 6..=14",
                self.a_frac_bits
            ));
        }
        if !(2..=32).contains(&self.a_bits) {
            return bad(format!("a_bits = {} is outside 2..=32", self.a_bits));
        }
        if !(2..=48).contains(&self.b_bits) {
            return bad(format!("b_bits = {} is outside 2..=48", self.b_bits));
        }
        if self.b_shift > 16 {
            return bad(format!("b_shift = {} is larger than 16", self.b_shift));
        }
        if self.width < 2 || self.height < 2 {
            return bad(format!("frame {}x{} is too small", self.width, self.height));
        }
        let (vw, vh) = self.volume_size();
        let win = self.window();
        if vw < win.cols() || vh < win.rows() {
            return bad(format!(
                "radius_x = {}, radius = {} need a {}x{} window, but the frame {}x{} gives a {vw}x{vh} volume after the DWT",
                win.rx,
                win.ry,
                win.cols(),
                win.rows(),
                self.width,
                self.height
            ));
        }
        if self.width > 8192 || self.height > 8192 {
            return bad(format!(
                "frame {}x{} exceeds 8192 in a dimension",
                self.width, self.height
            ));
        }
        if !(self.clock_mhz > 0.0 && self.clock_mhz <= 800.0) {
            return bad(format!(
                "clock_mhz = {} is outside (0, 800]",
                self.clock_mhz
            ));
        }
        self.family()
            .map_err(|e| ConfigError::Invalid(e.to_string()))?;
        if crate::hdl::is_reserved_word(&self.name) {
            return bad(format!(
                "name '{}' is a reserved word of Verilog/SystemVerilog; choose another name (the core's modules are named after it)",
                self.name
            ));
        }
        if !crate::hdl::is_valid_module_name(&self.name) {
            return bad(format!(
                "name '{}' must be a Verilog identifier of letters, digits and single underscores, starting with a letter and not ending with _",
                self.name
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_partial_config_takes_the_rest_from_its_preset() {
        let c = CoreConfig::from_toml_str(
            "preset = \"best\"\nname = \"mine\"\n# a comment\ndmax = 32\n",
            "t.toml",
        )
        .unwrap();
        assert_eq!(
            c,
            CoreConfig {
                name: "mine".into(),
                dmax: 32,
                ..CoreConfig::best()
            }
        );
        let e = CoreConfig::from_toml_str("preset = \"paper\"\n\ndmaks = 32\n", "t.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.toml:3") && e.contains("unknown field `dmaks`"),
            "{e}"
        );
        let e = CoreConfig::from_toml_str("preset = \"fast\"\n", "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown preset 'fast'"), "{e}");
        let e = CoreConfig::from_toml_str("preset = \"paper\"\ndmax = \"many\"\n", "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.toml:2") && e.contains("`dmax`"), "{e}");
        // Validation still applies to the merged config.
        let e = CoreConfig::from_toml_str("preset = \"paper\"\ndmax = 0\n", "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("dmax"), "{e}");
        // Without a preset every key is still required.
        assert!(CoreConfig::from_toml_str("dmax = 32\n", "t.toml").is_err());
    }

    #[test]
    fn the_commented_toml_reads_back_as_the_same_config() {
        for p in PRESETS {
            let c = CoreConfig::preset(p).unwrap();
            let t = c.to_commented_toml(p);
            assert!(t.contains("# guided-filter radius"), "{t}");
            // every key has its comment
            for l in t.lines().filter(|l| !l.starts_with('#')) {
                assert!(l.contains(" # "), "no comment: {l}");
            }
            assert_eq!(CoreConfig::from_toml_str(&t, p).unwrap(), c);
        }
    }

    #[test]
    fn presets_validate() {
        for p in PRESETS {
            CoreConfig::preset(p).unwrap().validate().unwrap();
        }
        assert!(matches!(
            CoreConfig::preset("core128"),
            Err(ConfigError::UnknownPreset(_))
        ));
    }

    #[test]
    fn toml_round_trip() {
        let c = CoreConfig::core(32);
        let back = CoreConfig::from_toml_str(&c.to_toml(), "test").unwrap();
        assert_eq!(c, back);
    }

    #[test]
    fn best_is_a_generatable_core64_with_a_15x5_window() {
        let b = CoreConfig::preset("best").unwrap();
        b.validate_for_rtl().unwrap();
        assert_eq!((b.dmax, b.width, b.height), (64, 1280, 720));
        assert_eq!(b.window(), Window::new(7, 2));
        assert_eq!(b.right_map, RightMapMode::RightGuided);
        assert_eq!(b.upsample, UpsampleMode::EdgeAware);
        // The RTL builds edge-aware up-sampling only with the right-guided volume.
        let bad = CoreConfig {
            right_map: RightMapMode::ShiftedLeft,
            ..b
        };
        assert!(bad
            .validate_for_rtl()
            .unwrap_err()
            .to_string()
            .contains("edge-aware"));
    }

    #[test]
    fn radius_x_round_trips_and_defaults_to_radius() {
        // The paper's presets stay square and do not mention radius_x.
        for p in PRESETS.iter().filter(|p| **p != "best") {
            let c = CoreConfig::preset(p).unwrap();
            assert_eq!(c.radius_x, None);
            assert_eq!(c.window(), Window::square(c.radius));
            assert!(!c.to_toml().contains("radius_x"));
        }
        let c = CoreConfig {
            radius: 2,
            radius_x: Some(7),
            ..CoreConfig::paper()
        };
        let t = c.to_toml();
        assert!(t.contains("radius_x = 7"), "{t}");
        assert_eq!(CoreConfig::from_toml_str(&t, "test").unwrap(), c);
        assert_eq!((c.rx(), c.ry()), (7, 2));
        assert_eq!(c.window_area(), 75);
        assert_eq!(c.radius_text(), "2, radius_x 7");
        assert_eq!(CoreConfig::paper().radius_text(), "3");
        assert_eq!(CoreConfig::paper().window_area(), 49);
        // The key on its own line in hand-written TOML.
        let t = CoreConfig::paper()
            .to_toml()
            .replace("radius = 3\n", "radius = 1\nradius_x = 4\n");
        let c = CoreConfig::from_toml_str(&t, "x.toml").unwrap();
        assert_eq!(c.window(), Window::new(4, 1));
    }

    #[test]
    fn unknown_key_rejected() {
        let mut t = CoreConfig::paper().to_toml();
        t.push_str("\ncolour_depth = 10\n");
        let e = CoreConfig::from_toml_str(&t, "x.toml").unwrap_err();
        assert!(e.to_string().contains("colour_depth"), "{e}");
    }

    fn invalid(f: impl Fn(&mut CoreConfig)) -> String {
        let mut c = CoreConfig::paper();
        f(&mut c);
        match c.validate() {
            Err(ConfigError::Invalid(m)) => m,
            other => panic!("expected Invalid, got {other:?}"),
        }
    }

    #[test]
    fn every_validation_error() {
        assert!(invalid(|c| c.dmax = 0).contains("dmax"));
        assert!(invalid(|c| c.dmax = 257).contains("dmax"));
        assert!(invalid(|c| {
            c.width = 40;
            c.dmax = 64
        })
        .contains("smaller than dmax"));
        assert!(invalid(|c| c.radius = 0).contains("radius"));
        assert!(invalid(|c| c.radius_x = Some(0)).contains("radius_x"));
        assert!(invalid(|c| c.radius_x = Some(16)).contains("radius_x"));
        // Each direction must fit the volume: 15 columns in 14, 5 rows in 4.
        assert!(invalid(|c| {
            c.radius = 1;
            c.radius_x = Some(7);
            c.width = 14;
            c.dmax = 8;
        })
        .contains("15x3 window"));
        assert!(invalid(|c| {
            c.radius = 2;
            c.radius_x = Some(1);
            c.height = 8;
        })
        .contains("3x5 window"));
        assert!(invalid(|c| c.eps = 0).contains("eps"));
        assert!(invalid(|c| c.tc = 0).contains("tc"));
        assert!(invalid(|c| c.alpha_grad_shift = 7).contains("cost range"));
        assert!(invalid(|c| c.median = 4).contains("median"));
        assert!(invalid(|c| c.a_frac_bits = 3).contains("a_frac_bits"));
        assert!(invalid(|c| c.a_bits = 1).contains("a_bits"));
        assert!(invalid(|c| c.b_bits = 49).contains("b_bits"));
        assert!(invalid(|c| c.b_shift = 17).contains("b_shift"));
        assert!(invalid(|c| {
            c.height = 10;
        })
        .contains("window"));
        assert!(invalid(|c| c.name = "9core".into()).contains("identifier"));
        let e = invalid(|c| c.name = "small".into());
        assert!(e.contains("reserved word"), "{e}");
        assert!(invalid(|c| c.name = "wire".into()).contains("reserved word"));
        assert!(invalid(|c| c.clock_mhz = 0.0).contains("clock"));
    }

    #[test]
    fn rtl_limits() {
        CoreConfig::core(64).validate_for_rtl().unwrap();
        let mut c = CoreConfig::paper();
        c.radius = 5;
        assert!(c
            .validate_for_rtl()
            .unwrap_err()
            .to_string()
            .contains("N = (2 radius_x + 1)(2 radius + 1) <= 81"));
        // The limit is on the area: 15x5 (75) and 9x9 (81) pass, 15x7 (105) does not.
        c.radius = 2;
        c.radius_x = Some(7);
        c.validate_for_rtl().unwrap();
        c.radius = 4;
        c.radius_x = None;
        c.validate_for_rtl().unwrap();
        c.radius = 3;
        c.radius_x = Some(7);
        assert!(c
            .validate_for_rtl()
            .unwrap_err()
            .to_string()
            .contains("N = 105"));
        let mut c = CoreConfig::paper();
        c.dwt = DwtMode::TwoD;
        assert!(c
            .validate_for_rtl()
            .unwrap_err()
            .to_string()
            .contains("model-only"));
        let mut c = CoreConfig::paper();
        c.median = 5;
        assert!(c
            .validate_for_rtl()
            .unwrap_err()
            .to_string()
            .contains("3x3"));
    }
}

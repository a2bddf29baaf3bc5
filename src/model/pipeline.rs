//! The whole core, stage by stage in the order of the hardware.

use super::cost::ViewSamples;
use super::dwt::{dwt_horizontal, dwt_vertical};
use super::frame::{Frame, Rgb};
use super::grey::{gradient_x, grey_frame};
use super::guidance::guidance_stats;
use super::lrcheck::lr_check_fill;
use super::median::median;
use super::upsample::{upsample_cols_double, upsample_rows};
use super::volume;
use super::wta::Wta;
use crate::config::{ConfigError, CoreConfig, DwtMode, RightMapMode};

/// Every intermediate map of one frame (the RTL block tests compare these).
#[derive(Clone, Debug)]
pub struct CoreOutput {
    /// WTA maps in the volume domain.
    pub half_left: Frame<u8>,
    pub half_right: Frame<u8>,
    /// After up-sampling to full resolution.
    pub full_left: Frame<u8>,
    pub full_right: Frame<u8>,
    /// After the LR check and fill.
    pub filled: Frame<u8>,
    /// Final disparity (after the median).
    pub disparity: Frame<u8>,
}

/// Check a pair against a config and return the config at the pair's size.
pub fn config_for_pair(
    cfg: &CoreConfig,
    left: &Frame<Rgb>,
    right: &Frame<Rgb>,
) -> Result<CoreConfig, ConfigError> {
    if (left.w, left.h) != (right.w, right.h) {
        return Err(ConfigError::Invalid(format!(
            "left image is {}x{} but right image is {}x{}",
            left.w, left.h, right.w, right.h
        )));
    }
    let c = cfg.with_size(left.w, left.h);
    c.validate()?;
    Ok(c)
}

/// The DWT front end for one view: the samples the cost volume sees.
pub fn front_end(cfg: &CoreConfig, img: &Frame<Rgb>) -> Vec<Frame<Rgb>> {
    // Returns every level, full resolution first; the last is the volume input.
    let mut levels = vec![img.clone()];
    match cfg.dwt {
        DwtMode::None => {}
        DwtMode::Vertical => levels.push(dwt_vertical(img)),
        DwtMode::TwoD => levels.push(dwt_horizontal(&dwt_vertical(img))),
        DwtMode::TwoLevel => {
            let l1 = dwt_vertical(img);
            let l2 = dwt_vertical(&l1);
            levels.push(l1);
            levels.push(l2);
        }
    }
    levels
}

/// Filter the cost volume and run the WTA on it: the CVC -> GIFU -> WTA
/// chain for d in 0..dmax, guided by `guide` (see [`super::volume`]).
/// Returns the winners at the same position and, if `diagonal`, also along
/// the diagonal q(x + d, d) (the shifted right map).
pub fn filter_and_select(
    cfg: &CoreConfig,
    refv: &ViewSamples,
    other: &ViewSamples,
    guide: &Frame<u8>,
    right_referenced: bool,
    dmax: usize,
    diagonal: bool,
) -> (Wta, Option<Wta>) {
    let stats = guidance_stats(guide, cfg.window(), cfg.eps);
    volume::filter_and_select(cfg, refv, other, &stats, right_referenced, dmax, diagonal)
}

/// Run the golden model on one pair. `cfg` gives the algorithm; the frame
/// size is taken from the images (and validated against dmax and the window).
pub fn run_model(
    cfg: &CoreConfig,
    left: &Frame<Rgb>,
    right: &Frame<Rgb>,
) -> Result<CoreOutput, ConfigError> {
    let cfg = config_for_pair(cfg, left, right)?;
    let view = |img: &Frame<Rgb>| {
        let levels = front_end(&cfg, img);
        let greys: Vec<Frame<u8>> = levels.iter().map(grey_frame).collect();
        (levels, greys)
    };
    let ((lv, lgrey), (rv, rgrey)) = rayon::join(|| view(left), || view(right));
    let (l, r) = (lv.last().unwrap(), rv.last().unwrap());
    let (lg, rg) = (lgrey.last().unwrap(), rgrey.last().unwrap());
    let (lgx, rgx) = (gradient_x(lg), gradient_x(rg));
    let lsamp = ViewSamples { rgb: l, grad: &lgx };
    let rsamp = ViewSamples { rgb: r, grad: &rgx };
    let vd = cfg.volume_dmax();

    let shifted = cfg.right_map == RightMapMode::ShiftedLeft;
    let (wl, diag) = filter_and_select(&cfg, &lsamp, &rsamp, lg, false, vd, shifted);
    let wr = match diag {
        Some(wr) => wr,
        None => filter_and_select(&cfg, &rsamp, &lsamp, rg, true, vd, false).0,
    };
    let half_left = Frame {
        w: l.w,
        h: l.h,
        data: wl.best_d,
    };
    let half_right = Frame {
        w: l.w,
        h: l.h,
        data: wr.best_d,
    };
    let (full_left, full_right) = rayon::join(
        || upsample(&cfg, &half_left, &lgrey),
        || upsample(&cfg, &half_right, &rgrey),
    );
    let filled = lr_check_fill(&full_left, &full_right);
    let disparity = median(&filled, cfg.median);
    Ok(CoreOutput {
        half_left,
        half_right,
        full_left,
        full_right,
        filled,
        disparity,
    })
}

/// Undo the front end: rows level by level (each with its own guidance greys),
/// then columns for the 2-D mode.
fn upsample(cfg: &CoreConfig, half: &Frame<u8>, greys: &[Frame<u8>]) -> Frame<u8> {
    match cfg.dwt {
        DwtMode::None => half.clone(),
        DwtMode::Vertical => upsample_rows(half, greys[0].h, cfg.upsample, &greys[1], &greys[0]),
        DwtMode::TwoLevel => {
            let mid = upsample_rows(half, greys[1].h, cfg.upsample, &greys[2], &greys[1]);
            upsample_rows(&mid, greys[0].h, cfg.upsample, &greys[1], &greys[0])
        }
        DwtMode::TwoD => {
            // Rows first on the half-width greys (vertical-only DWT of the full frame).
            let vg = grey_frame(&dwt_horizontal(&crate::model::frame::Frame {
                w: greys[0].w,
                h: greys[0].h,
                data: greys[0].data.iter().map(|&g| [g, g, g]).collect(),
            }));
            let rows = upsample_rows(half, greys[0].h, cfg.upsample, &greys[1], &vg);
            upsample_cols_double(&rows, greys[0].w, cfg.dmax)
        }
    }
}

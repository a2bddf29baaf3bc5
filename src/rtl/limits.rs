//! The generated RTL's own limits on a config (its fixed widths), beyond
//! what [`CoreConfig::validate`] checks for the model: the config layer
//! knows nothing of the hardware, the hardware checks its own part.

use crate::config::{ConfigError, CoreConfig, DwtMode, RightMapMode, UpsampleMode};

impl CoreConfig {
    /// The extra limits of the generated RTL (its fixed widths): checked by
    /// `generate`, `simulate` and the rtl engine, not by the model.
    pub fn validate_for_rtl(&self) -> Result<(), ConfigError> {
        self.validate()?;
        let bad = |m: String| Err(ConfigError::Invalid(m));
        if self.dwt != DwtMode::Vertical {
            return bad(format!(
                "the RTL implements dwt = \"vertical\" only (got {:?}); the other modes are model-only",
                self.dwt
            ));
        }
        // The radii are within the box filter's 1..=15 by `validate`; the
        // GIF's fixed widths bound the window area.
        if self.window_area() > crate::rtl::gif::GIF_MAX_WINDOW_AREA as u64 {
            return bad(format!(
                "the RTL guided filter supports a window area N = (2 radius_x + 1)(2 radius + 1) <= {} (got {}, N = {})",
                crate::rtl::gif::GIF_MAX_WINDOW_AREA,
                self.window(),
                self.window_area()
            ));
        }
        if self.a_frac_bits > crate::rtl::gif::GIF_MAX_FA {
            return bad(format!(
                "the RTL supports a_frac_bits <= {} (got {})",
                crate::rtl::gif::GIF_MAX_FA,
                self.a_frac_bits
            ));
        }
        if self.eps > crate::rtl::gif::GIF_MAX_EPS {
            return bad(format!(
                "the RTL supports eps <= {} (got {})",
                crate::rtl::gif::GIF_MAX_EPS,
                self.eps
            ));
        }
        // The guided filter's own limits (widths of its packed sums and
        // stored coefficients, the span of its normalisation shifts).
        let (views, t) = crate::rtl::gif::volume_shape(self.right_map == RightMapMode::RightGuided);
        let (vw, vh) = self.volume_size();
        crate::rtl::gif::check(
            vw,
            vh,
            self.dmax,
            self.window(),
            self.eps,
            crate::model::gifu::GifFormat::from_config(self),
            self.cost_max() as u64,
            views,
            t,
        )
        .map_err(|e| ConfigError::Invalid(format!("the RTL guided filter: {e}")))?;
        if self.upsample == UpsampleMode::EdgeAware && self.right_map != RightMapMode::RightGuided {
            // The greys' side channel lives in the view demultiplexer.
            return bad(
                "the RTL implements upsample = \"edge-aware\" together with right_map = \"right-guided\" only (the model runs it either way)"
                    .into(),
            );
        }
        if self.median != 3 {
            return bad(format!(
                "the RTL median is 3x3 (got median = {})",
                self.median
            ));
        }
        if self.width > 4096 || self.height > 4096 {
            return bad(format!(
                "the RTL supports frames up to 4096x4096 (got {}x{})",
                self.width, self.height
            ));
        }
        Ok(())
    }
}

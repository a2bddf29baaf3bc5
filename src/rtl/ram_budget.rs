//! Where the guided filter's block RAM goes: bits per volume column, per
//! disparity and shared by all disparities, for the filter as built (read
//! from the memories [`CostVolumeFilter`] builds) and for the ways of
//! storing less that trade memory for recomputation. Block RAM is what
//! bounds the core (one filter per disparity), so a change of structure is
//! counted here before it is built.
//!
//! A RAMB36 tile holds 36,864 bits; the lane memories fill their banks to
//! the last word, so `bits x W / 36,864` is within yosys's packing of the
//! tiles it reports.

use super::column_sums::bits_for;
use super::gif::{volume_shape, CostVolumeFilter, GifParamError, RowStore};
use crate::config::CoreConfig;

/// Bits of a RAMB36 tile (32 kbit of data and 4 kbit of parity).
pub const TILE_BITS: f64 = 36_864.0;

/// Bits per position of the cost's inputs, both views (RGB and x-gradient
/// each): what a shared buffer keeps so that a cost can be recomputed.
pub const COST_INPUT_BITS: usize = 2 * (24 + 9);

/// DSP48E1s of one lane's first pass (the packed column sums).
pub const FIRST_PASS_DSPS: usize = 2;

/// DSP48E1s of one lane's coefficient unit (covN, c, a, bs).
pub const COEFFICIENT_DSPS: usize = 5;

/// One store's bits per volume column.
#[derive(Clone, Debug, PartialEq)]
pub struct StoreBits {
    pub name: String,
    /// Per disparity (the store of one disparity's filter).
    pub per_disparity: f64,
    /// Shared by every disparity (guidance, centre greys, input rows).
    pub shared: f64,
}

/// A way of storing the filter's rows, with what it adds elsewhere.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub name: &'static str,
    pub stores: Vec<StoreBits>,
    /// DSP48E1s it adds per disparity.
    pub added_dsps_per_disparity: f64,
    /// What it recomputes instead of storing.
    pub recomputes: &'static str,
}

impl Layout {
    pub fn per_disparity_bits(&self) -> f64 {
        self.stores.iter().map(|s| s.per_disparity).sum()
    }
    pub fn shared_bits(&self) -> f64 {
        self.stores.iter().map(|s| s.shared).sum()
    }
    /// RAMB36 tiles per added disparity at a volume `w` wide.
    pub fn tiles_per_disparity(&self, w: usize) -> f64 {
        self.per_disparity_bits() * w as f64 / TILE_BITS
    }
    /// RAMB36 tiles of the whole filter at `dmax` disparities.
    pub fn filter_tiles(&self, w: usize, dmax: usize) -> f64 {
        (self.per_disparity_bits() * dmax as f64 + self.shared_bits()) * w as f64 / TILE_BITS
    }
    fn store_mut(&mut self, name: &str) -> &mut StoreBits {
        self.stores
            .iter_mut()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("no store {name}"))
    }
}

/// The stores of `cfg`'s filter as built, per volume column.
pub fn as_built(cfg: &CoreConfig) -> Result<Vec<StoreBits>, GifParamError> {
    let f = CostVolumeFilter::from_config(cfg)?;
    let per_column = |s: &RowStore| {
        let lanes: usize = s.lane_bits.iter().sum();
        StoreBits {
            name: s.name.to_string(),
            per_disparity: (lanes * s.words) as f64 / (cfg.width * cfg.dmax) as f64,
            shared: (s.shared_bits * s.words) as f64 / cfg.width as f64,
        }
    };
    Ok(f.row_stores().iter().map(per_column).collect())
}

/// The filter as built and the layouts that store less, each alone and
/// combined. Every figure follows from the config's window, formats and
/// volume shape.
pub fn layouts(cfg: &CoreConfig) -> Result<Vec<Layout>, GifParamError> {
    let built = Layout {
        name: "as built",
        stores: as_built(cfg)?,
        added_dsps_per_disparity: 0.0,
        recomputes: "nothing",
    };
    let w = cfg.window();
    let (ry, rows) = (w.ry as u64, w.rows() as u64);
    // A lane's depth is views x t x W: one word per column, view and
    // disparity of the lane.
    let (views, t) = volume_shape(cfg.right_map == crate::config::RightMapMode::RightGuided);
    let (views, t) = (views as f64, t as f64);
    let sp_col = bits_for(rows * cfg.cost_max() as u64) as f64;
    let (a, b) = (cfg.a_bits as f64, cfg.b_bits as f64);

    // The leaving row's p is recomputed from one shared buffer of the
    // cost's inputs (2 ry + 1 rows), by a second cost volume.
    let mut recompute_p = built.clone();
    recompute_p.name = "p recomputed";
    recompute_p.recomputes = "the leaving row's costs (a second cost unit per disparity, LUTs)";
    recompute_p.store_mut("p history").per_disparity = 0.0;
    recompute_p.stores.push(StoreBits {
        name: "cost inputs".into(),
        per_disparity: 0.0,
        shared: (rows as f64) * views * COST_INPUT_BITS as f64,
    });

    // The column's Sp is the sum of the p history's rows: only SIp's
    // running sum is stored.
    let mut sp_direct = built.clone();
    sp_direct.name = "Sp summed from the p history";
    sp_direct.recomputes = "Sp's column sum (2 ry adders per lane)";
    sp_direct.store_mut("first-pass column sums").per_disparity -= sp_col * views;

    // One bit less of a (measured equal: FIXED_POINT.md, 6, 9, 6, 13).
    let mut narrow_a = built.clone();
    narrow_a.name = "a in one bit less";
    narrow_a.recomputes = "nothing (a saturates one bit earlier)";
    narrow_a.store_mut("a, bs rows").per_disparity -= 2.0 * ry as f64 * views;

    // The second pass by running column sums of a and bs: one row of sums,
    // and the leaving row's a, bs recomputed by a first pass and
    // coefficients lagged 2 ry + 1 rows (their costs recomputed too).
    let running_ab = |base: &Layout, name| {
        let mut l = base.clone();
        l.name = name;
        l.recomputes =
            "the leaving row's a and bs (a lagged first pass and coefficient unit per lane)";
        let growth = bits_for(rows) as f64;
        let colsums = l.store_mut("first-pass column sums").per_disparity;
        let ab = l.store_mut("a, bs rows");
        ab.name = "a, bs column sums".into();
        ab.per_disparity = (a + growth + b + growth) * views;
        l.stores.push(StoreBits {
            name: "lagged first-pass column sums".into(),
            per_disparity: colsums,
            shared: 0.0,
        });
        let inputs = l.store_mut("cost inputs");
        inputs.shared *= 2.0;
        l.added_dsps_per_disparity = (FIRST_PASS_DSPS + COEFFICIENT_DSPS) as f64 / t;
        l
    };
    let both = running_ab(&recompute_p, "p recomputed, a and bs by running sums");
    let mut all = running_ab(
        &recompute_p,
        "p recomputed, a and bs by running sums, a one bit less",
    );
    all.store_mut("a, bs column sums").per_disparity -= views;
    Ok(vec![built, recompute_p, sp_direct, narrow_a, both, all])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The count as built is the filter's own memories: the p history is
    /// 2 ry + 1 rows of p per disparity, the a, bs rows 2 ry of a + bs.
    #[test]
    fn as_built_counts_the_memories_the_filter_builds() {
        let cfg = CoreConfig::preset("core64").unwrap();
        let s = as_built(&cfg).unwrap();
        let get = |n: &str| s.iter().find(|x| x.name == n).unwrap().clone();
        let ry = cfg.window().ry as f64;
        let p_bits = bits_for(cfg.cost_max() as u64) as f64;
        assert_eq!(get("p history").per_disparity, (2.0 * ry + 1.0) * p_bits);
        assert_eq!(
            get("a, bs rows").per_disparity,
            2.0 * ry * (cfg.a_bits + cfg.b_bits) as f64
        );
        // The guidance lane's p is 8 bits in every word: a lane's words are
        // t beats per column (t = 2 here).
        assert_eq!(get("p history").shared, (2.0 * ry + 1.0) * 8.0 * 2.0);
        assert!(get("first-pass column sums").per_disparity > 20.0);
    }

    #[test]
    fn layouts_store_less_than_the_filter_as_built() {
        for preset in ["core64", "best"] {
            let cfg = CoreConfig::preset(preset).unwrap();
            let l = layouts(&cfg).unwrap();
            let built = l[0].per_disparity_bits();
            for x in &l[1..] {
                assert!(x.per_disparity_bits() < built, "{preset} {}", x.name);
            }
            // Recomputing p moves its rows from every disparity to one
            // shared buffer.
            assert!(l[1].shared_bits() > l[0].shared_bits());
        }
    }
}

//! yosys estimate of the cost-volume filter alone, hierarchical (each lane
//! unit synthesised once): `cargo run --release --example synth_cvf --
//! [paper|best] [DMAX]`.
use dwt_stereo::config::CoreConfig;
use dwt_stereo::flows::synth::{synth_design, SynthMode};

fn main() -> anyhow::Result<()> {
    let preset = std::env::args().nth(1).unwrap_or_else(|| "paper".into());
    let mut cfg = CoreConfig::preset(&preset)?;
    if let Some(d) = std::env::args().nth(2) {
        cfg.dmax = d.parse()?;
    }
    let mut b = dwt_stereo::rtl::CostVolumeFilter::from_config(&cfg)?;
    let d = dwt_stereo::hdl::emit(&mut b, "cvf", "synth example")?;
    let t0 = std::time::Instant::now();
    let (total, per, path) = synth_design(&d, SynthMode::Hierarchical, None)?;
    println!(
        "{preset} dmax {}: LUT {} (logic {}, SRL {}, LUTRAM {}), FF {}, DSP {}, BRAM tiles {:.1} (RAMB18 {}, RAMB36 {}), CARRY4 {}, MUXF {}; {:.0} s; {} LUT levels",
        cfg.dmax,
        total.slice_luts(),
        total.lut,
        total.srl,
        total.lutram,
        total.ff,
        total.dsp,
        total.bram_tiles(),
        total.ramb18,
        total.ramb36,
        total.carry,
        total.muxf,
        t0.elapsed().as_secs_f64(),
        path.lut_levels
    );
    for (name, n, r) in per {
        println!(
            "  {name} x{n}: LUT {} SRL {} FF {} DSP {} RAMB18 {} RAMB36 {}",
            r.lut, r.srl, r.ff, r.dsp, r.ramb18, r.ramb36
        );
    }
    Ok(())
}

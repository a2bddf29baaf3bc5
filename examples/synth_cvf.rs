//! yosys estimate of the cost-volume filter at 1280x360:
//! `cargo run --release --example synth_cvf -- DMAX`.
fn main() -> anyhow::Result<()> {
    let dmax: usize = std::env::args().nth(1).map_or(Ok(4), |s| s.parse())?;
    let mut b = dwt_stereo::rtl::CostVolumeFilter::new(1280, 360, dmax, 3, 1, 10)?;
    let d = dwt_stereo::hdl::emit(&mut b, "cost_volume_filter", "synth example")?;
    let t = std::time::Instant::now();
    let r = dwt_stereo::sim::yosys_synth_xc7(&d)?;
    println!(
        "dmax {dmax}: {} LUT, {} FF, {:.0} s",
        r.luts(),
        r.ffs(),
        t.elapsed().as_secs_f64()
    );
    for (k, v) in &r.cells {
        println!("  {k}: {v}");
    }
    Ok(())
}

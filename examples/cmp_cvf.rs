fn main() -> anyhow::Result<()> {
    use dwt_stereo::rtl::{CostVolumeFilter, Window};
    for (name, win, views) in [
        ("paper", Window::square(3), 1usize),
        ("best", Window::new(7, 2), 2),
    ] {
        let mut b = CostVolumeFilter::interleaved(1280, 360, 2, win, 16, 10, views)?;
        let d = dwt_stereo::hdl::emit(&mut b, "cvf", "cmp")?;
        let t = std::time::Instant::now();
        let r = dwt_stereo::sim::yosys_synth_xc7(&d)?;
        println!(
            "{name}: {} LUT, {} FF, {:.0} s {:?}",
            r.luts(),
            r.ffs(),
            t.elapsed().as_secs_f64(),
            r.cells
        );
    }
    Ok(())
}

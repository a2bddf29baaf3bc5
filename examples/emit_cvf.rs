//! Emits the cost-volume filter and lists its modules (a quick look at the
//! deduplicated hierarchy): `cargo run --release --example emit_cvf -- 64`.
fn main() -> anyhow::Result<()> {
    let dmax: usize = std::env::args().nth(1).map_or(Ok(16), |s| s.parse())?;
    let mut b = dwt_stereo::rtl::CostVolumeFilter::new(1280, 360, dmax, 3, 1, 10)?;
    let t = std::time::Instant::now();
    let d = dwt_stereo::hdl::emit(&mut b, "cost_volume_filter", "example")?;
    let bytes: usize = d.modules().iter().map(|m| m.text.len()).sum();
    println!(
        "{} modules, {} bytes, {:.2} s",
        d.modules().len(),
        bytes,
        t.elapsed().as_secs_f64()
    );
    for m in d.modules() {
        println!("{:6} x {}", m.instances, m.name);
    }
    Ok(())
}

//! Writes the cost-volume filter's Verilog for a preset (and optional dmax)
//! into a directory: `cargo run --release --example emit_cvf -- best 4 DIR`.
use dwt_stereo::config::CoreConfig;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let preset = args.next().unwrap_or_else(|| "paper".into());
    let mut cfg = CoreConfig::preset(&preset)?;
    if let Some(d) = args.next() {
        cfg.dmax = d.parse()?;
    }
    let dir = args.next().unwrap_or_else(|| "cvf_out".into());
    let mut b = dwt_stereo::rtl::CostVolumeFilter::from_config(&cfg)?;
    let d = dwt_stereo::hdl::emit(&mut b, "cvf", "emit example")?;
    d.write_to(std::path::Path::new(&dir))?;
    println!("{} modules in {dir}", d.modules().len());
    Ok(())
}

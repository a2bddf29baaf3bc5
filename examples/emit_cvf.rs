//! Writes the cost-volume filter's Verilog for a preset (and optional dmax)
//! into a directory: `cargo run --release --example emit_cvf -- best 4 DIR`.
use dwt_stereo::config::CoreConfig;
use dwt_stereo::model::gifu::GifFormat;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let preset = args.next().unwrap_or_else(|| "paper".into());
    let mut cfg = CoreConfig::preset(&preset)?;
    if let Some(d) = args.next() {
        cfg.dmax = d.parse()?;
    }
    let dir = args.next().unwrap_or_else(|| "cvf_out".into());
    let rg = cfg.right_map == dwt_stereo::config::RightMapMode::RightGuided;
    let (views, t) = if rg { (2, 1) } else { (1, 2) };
    let mut b = dwt_stereo::rtl::CostVolumeFilter::new(
        cfg.width,
        cfg.height.div_ceil(2),
        cfg.dmax,
        cfg.window(),
        cfg.eps,
        GifFormat::from_config(&cfg),
        cfg.cost_max() as u64,
        views,
        t,
    )?;
    let d = dwt_stereo::hdl::emit(&mut b, "cvf", "emit example")?;
    d.write_to(std::path::Path::new(&dir))?;
    println!("{} modules in {dir}", d.modules().len());
    Ok(())
}

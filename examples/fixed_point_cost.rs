//! What the fixed-point choices cost against the f64 reference on the four
//! Middlebury pairs (the table in src/model/FIXED_POINT.md):
//! `cargo run --release --example fixed_point_cost -- ../shared/data/middlebury`
use dwt_stereo::app::eval::{score, Scene, Scorecard, SCENES};
use dwt_stereo::config::CoreConfig;
use dwt_stereo::float_ref::{run_float_with, FloatOptions};
use dwt_stereo::model::{run_model, Frame};

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .ok_or_else(|| anyhow::anyhow!("usage: fixed_point_cost DATA_DIR"))?;
    let scenes: Vec<Scene> = SCENES
        .iter()
        .map(|&i| Scene::load(std::path::Path::new(&dir), i))
        .collect::<Result<_, _>>()?;
    let base = CoreConfig::paper();
    let float: Vec<Frame<f32>> = scenes
        .iter()
        .map(|s| {
            let c = CoreConfig {
                dmax: s.info.ndisp,
                ..base.clone()
            };
            run_float_with(&c, &s.left, &s.right, FloatOptions::default()).map(|o| o.disparity)
        })
        .collect::<Result<_, _>>()?;
    println!("| engine | tsukuba all | venus all | teddy all | cones all | average of 12 | px with \\|d - d_float\\| > 1 |");
    println!("|---|---|---|---|---|---|---|");
    let row = |name: &str, maps: Vec<Frame<f32>>| {
        let mut rows = Vec::new();
        let (mut diff, mut total) = (0usize, 0usize);
        for ((s, m), f) in scenes.iter().zip(&maps).zip(&float) {
            rows.push((
                s.info.name.to_string(),
                score(m, &s.gt, s.info.scale, [&s.nonocc, &s.all, &s.disc]),
            ));
            diff += m
                .data
                .iter()
                .zip(&f.data)
                .filter(|(a, b)| (**a - **b).abs() > 1.0)
                .count();
            total += m.data.len();
        }
        let card = Scorecard::new(name, "paper", rows);
        let alls: Vec<String> = card
            .scenes
            .iter()
            .map(|(_, s)| format!("{:.2}", s.all))
            .collect();
        println!(
            "| {name} | {} | {:.2} | {:.2}% |",
            alls.join(" | "),
            card.average,
            100.0 * diff as f64 / total as f64
        );
    };
    row("float (f64 throughout)", float.clone());
    let fe: Vec<Frame<f32>> = scenes
        .iter()
        .map(|s| {
            let c = CoreConfig {
                dmax: s.info.ndisp,
                ..base.clone()
            };
            let o = FloatOptions {
                integer_front_end: true,
                ..FloatOptions::default()
            };
            run_float_with(&c, &s.left, &s.right, o).map(|o| o.disparity)
        })
        .collect::<Result<_, _>>()?;
    row("integer DWT/grey/cost, f64 GIF and after", fe);
    // The stored formats: unsaturated at several FA, then the shipped one
    // (FA 6, a in 10 bits, 2Nb >> 6 in 13 bits) and its neighbours.
    let formats: [(u32, u32, u32, u32); 8] = [
        (14, 32, 0, 48),
        (10, 32, 0, 48),
        (8, 32, 0, 48),
        (6, 32, 0, 48),
        (6, 10, 4, 15),
        (6, 10, 5, 14),
        (6, 10, 6, 13),
        (6, 10, 7, 12),
    ];
    for (fa, a_bits, b_shift, b_bits) in formats {
        let maps: Vec<Frame<f32>> = scenes
            .iter()
            .map(|s| {
                let c = CoreConfig {
                    dmax: s.info.ndisp,
                    a_frac_bits: fa,
                    a_bits,
                    b_shift,
                    b_bits,
                    ..base.clone()
                };
                run_model(&c, &s.left, &s.right).map(|o| o.disparity.map(|v| v as f32))
            })
            .collect::<Result<_, _>>()?;
        let shipped = (fa, a_bits, b_shift, b_bits)
            == (base.a_frac_bits, base.a_bits, base.b_shift, base.b_bits);
        let name = if a_bits == 32 {
            format!("golden model, FA {fa}, a and b unsaturated and exact")
        } else {
            format!(
                "golden model, FA {fa}, a in {a_bits} bits, 2Nb >> {b_shift} in {b_bits} bits{}",
                if shipped { " (the default)" } else { "" }
            )
        };
        row(&name, maps);
    }
    Ok(())
}

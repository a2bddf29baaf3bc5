use dwt_stereo::formal::*;
fn main() {
    let only = std::env::args().nth(1).unwrap_or_default();
    let depth: usize = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(16);
    for mut p in proofs(depth).unwrap() {
        if !p.name.contains(&only) {
            continue;
        }
        p.timeout = std::time::Duration::from_secs(90);
        let dir = std::path::PathBuf::from("/tmp/fx")
            .join(p.name.replace(|c: char| !c.is_alphanumeric(), "_"));
        match p.run(&dir, Solver::Yices) {
            Ok(o) => eprintln!(
                "{:40} {} {:.1}s {}",
                o.name,
                o.passed,
                o.seconds,
                if o.passed {
                    String::new()
                } else {
                    o.log
                        .lines()
                        .rev()
                        .take(3)
                        .collect::<Vec<_>>()
                        .join(" | ")
                        .chars()
                        .rev()
                        .take(300)
                        .collect::<String>()
                        .chars()
                        .rev()
                        .collect()
                }
            ),
            Err(e) => eprintln!("{:40} ERROR {e}", p.name),
        }
    }
}

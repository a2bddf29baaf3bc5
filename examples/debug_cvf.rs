use dwt_stereo::regress::blocks::gif;
fn main() -> anyhow::Result<()> {
    gif::debug_trace(std::path::Path::new("/tmp/dbg"))
}

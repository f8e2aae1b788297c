//! Round trip of BVH files through the reader, the writer and the motion model, timed, as a table.
//!
//! `cargo run --release -p mosum-bvh --example bvh_roundtrip -- [--write-to DIR] FILE.bvh ...`
//!
//! With `--write-to`, each FILE is also written three ways into DIR (for checking them in other
//! tools, such as Blender): `NAME` (read -> write), `NAME.motion.bvh` (to_motion -> with_motion)
//! and `NAME.default.bvh` (to_motion -> from_motion, the default layout).

use std::time::Instant;

use mosum_bvh::{ReadOptions, parse, write};

fn main() -> anyhow::Result<()> {
    println!(
        "{:<40} {:>8} {:>7} {:>9} {:>9} {:>10} {:>12}",
        "file", "MB", "frames", "parse ms", "write ms", "to_motion", "with_motion"
    );
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut out_dir = None;
    if let Some(at) = args.iter().position(|arg| arg == "--write-to") {
        anyhow::ensure!(at + 1 < args.len(), "--write-to needs a folder");
        out_dir = Some(std::path::PathBuf::from(args.remove(at + 1)));
        args.remove(at);
    }
    for path in args {
        let bytes = std::fs::read(&path)?;
        let start = Instant::now();
        let parsed = parse(&bytes, &ReadOptions::default())?;
        let parse_ms = start.elapsed().as_secs_f64() * 1e3;
        let start = Instant::now();
        let text = write(&parsed.file);
        let write_ms = start.elapsed().as_secs_f64() * 1e3;
        let start = Instant::now();
        let motion = parsed.file.to_motion()?;
        let to_motion_ms = start.elapsed().as_secs_f64() * 1e3;
        let start = Instant::now();
        let back = parsed.file.with_motion(&motion)?;
        let with_motion_ms = start.elapsed().as_secs_f64() * 1e3;
        assert_eq!(back.num_frames(), parsed.file.num_frames());
        assert!(!text.is_empty());
        let name = std::path::Path::new(&path).file_name().unwrap_or_default().to_string_lossy();
        if let Some(dir) = &out_dir {
            std::fs::write(dir.join(&*name), &text)?;
            std::fs::write(dir.join(format!("{name}.motion.bvh")), write(&back))?;
            let default = mosum_bvh::BvhFile::from_motion(&motion);
            std::fs::write(dir.join(format!("{name}.default.bvh")), write(&default))?;
        }
        println!(
            "{:<40} {:>8.2} {:>7} {:>9.1} {:>9.1} {:>10.1} {:>12.1}",
            name,
            bytes.len() as f64 / 1e6,
            parsed.file.num_frames(),
            parse_ms,
            write_ms,
            to_motion_ms,
            with_motion_ms
        );
    }
    Ok(())
}

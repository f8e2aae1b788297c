//! Writes the pictures of the demo (a GIF, its first frame as PNG, a contact sheet and the
//! timeline plot) and of any BVH files given (a GIF, its first frame and a sheet each) into a
//! folder, for looking at them and for the README:
//! `cargo run --release -p mosum-render --example pictures -- OUT_DIR [FILE.bvh ...]`.
#![allow(clippy::print_stdout)]

use std::error::Error;
use std::path::{Path, PathBuf};

use mosum_motion::Motion;
use mosum_render::{PlotConfig, RenderConfig, plot_timeline, render_gif, render_sheet};

/// The first frame of a GIF as a PNG.
fn first_frame_png(gif_bytes: &[u8]) -> Result<Vec<u8>, Box<dyn Error>> {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(gif_bytes)?;
    let frame = decoder.read_next_frame()?.ok_or("GIF has no frames")?;
    let size =
        tiny_skia::IntSize::from_wh(frame.width.into(), frame.height.into()).ok_or("size")?;
    let pixmap = tiny_skia::Pixmap::from_vec(frame.buffer.to_vec(), size).ok_or("pixmap")?;
    Ok(pixmap.encode_png()?)
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), Box<dyn Error>> {
    let path = dir.join(name);
    std::fs::write(&path, bytes)?;
    println!("{} ({} KiB)", path.display(), bytes.len() / 1024);
    Ok(())
}

fn pictures(dir: &Path, stem: &str, motions: &[(&str, &Motion)]) -> Result<(), Box<dyn Error>> {
    let config = RenderConfig::default();
    let gif_bytes = render_gif(motions, &config)?;
    write(dir, &format!("{stem}.gif"), &gif_bytes)?;
    write(dir, &format!("{stem}_frame0.png"), &first_frame_png(&gif_bytes)?)?;
    let sheet_config = RenderConfig { width: 200, height: 220, ..config };
    write(dir, &format!("{stem}_sheet.png"), &render_sheet(motions, 6, &sheet_config)?)?;
    Ok(())
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or("usage: pictures OUT_DIR [FILE.bvh ...]")?);
    std::fs::create_dir_all(&dir)?;
    let demo = mosum_motion::demo::demo(&Default::default()).motion;
    pictures(&dir, "demo", &[("demo", &demo)])?;
    let timeline = mosum_analysis::analyze(&demo, &Default::default(), None)?;
    write(&dir, "demo_timeline.png", &plot_timeline(&timeline, &PlotConfig::default())?)?;
    for file in args {
        let path = PathBuf::from(&file);
        let bytes = std::fs::read(&path)?;
        let motion = mosum_bvh::parse(&bytes, &Default::default())?.file.to_motion()?;
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("clip").to_string();
        pictures(&dir, &stem, &[(stem.as_str(), &motion)])?;
        // Side by side with the demo, to see two clips in sync.
        let pair = format!("{stem}_and_demo");
        let gif_bytes =
            render_gif(&[(stem.as_str(), &motion), ("demo", &demo)], &RenderConfig::default())?;
        write(&dir, &format!("{pair}_frame0.png"), &first_frame_png(&gif_bytes)?)?;
    }
    Ok(())
}

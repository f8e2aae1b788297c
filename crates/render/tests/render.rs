//! End-to-end tests of the stick-figure GIF and the contact sheet: decode what was written and
//! check sizes, frame counts and that something moving was drawn.

use mosum_motion::Motion;
use mosum_motion::demo::{DemoConfig, demo};
use mosum_render::{RenderConfig, RenderError, render_gif, render_sheet};

/// The first `num_frames` frames of the demo (30 fps).
fn demo_clip(num_frames: usize) -> Motion {
    let motion = demo(&DemoConfig::default()).motion;
    let frames: Vec<usize> = (0..num_frames).collect();
    motion.select_frames(&frames)
}

fn small() -> RenderConfig {
    RenderConfig { width: 160, height: 140, ..RenderConfig::default() }
}

/// Decodes a GIF into full RGBA frames (compositing sub-rectangles with transparency over the
/// previous frame, as players do for "keep" disposal): (width, height, frames, delays).
fn decode_gif(bytes: &[u8]) -> (usize, usize, Vec<Vec<u8>>, Vec<u16>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(bytes).unwrap();
    let (width, height) = (decoder.width() as usize, decoder.height() as usize);
    let mut canvas = vec![0u8; width * height * 4];
    let (mut frames, mut delays) = (Vec::new(), Vec::new());
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        let (left, top) = (frame.left as usize, frame.top as usize);
        for y in 0..frame.height as usize {
            for x in 0..frame.width as usize {
                let source = &frame.buffer[4 * (y * frame.width as usize + x)..][..4];
                if source[3] > 0 {
                    let at = 4 * ((top + y) * width + left + x);
                    canvas[at..at + 4].copy_from_slice(source);
                }
            }
        }
        frames.push(canvas.clone());
        delays.push(frame.delay);
    }
    (width, height, frames, delays)
}

/// Pixels of `rgba` that differ from the background colour by more than a little.
fn ink(rgba: &[u8], background: [u8; 3]) -> usize {
    rgba.chunks(4)
        .filter(|p| {
            (0..3).map(|i| (i32::from(p[i]) - i32::from(background[i])).abs()).sum::<i32>() > 30
        })
        .count()
}

#[test]
fn gif_has_one_frame_per_source_frame_at_30_fps_and_the_figure_moves() {
    let motion = demo_clip(45);
    let config = small();
    let bytes = render_gif(&[("demo", &motion)], &config).unwrap();
    let (width, height, frames, delays) = decode_gif(&bytes);
    assert_eq!((width, height), (160, 140));
    assert_eq!(frames.len(), 45);
    // 30 fps in whole centiseconds: 3, 3, 4, ... summing to the clip's length.
    assert_eq!(delays.iter().map(|&d| u32::from(d)).sum::<u32>(), 150);
    let background = config.colors.background.to_array();
    let first = ink(&frames[0], background);
    assert!(first > 600, "first frame has only {first} drawn pixels");
    let changed = frames[0].chunks(4).zip(frames[44].chunks(4)).filter(|(a, b)| a != b).count();
    assert!(changed > 200, "only {changed} pixels changed between the first and last frame");
}

#[test]
fn side_by_side_panels_and_the_shorter_clip_holds_its_last_frame() {
    let long = demo_clip(40);
    let short = demo_clip(10);
    let config = small();
    let bytes = render_gif(&[("long", &long), ("short", &short)], &config).unwrap();
    let (width, height, frames, _) = decode_gif(&bytes);
    assert_eq!((width, height), (2 * 160, 140));
    assert_eq!(frames.len(), 40);
    // The short clip holds its last frame (and its counter stays at "frame 9/10"), so the right
    // panel does not change after frame 9.
    let right_half = |frame: &[u8]| -> Vec<u8> {
        frame.chunks(4 * width).flat_map(|row| row[4 * 160..].to_vec()).collect()
    };
    assert_eq!(right_half(&frames[20]), right_half(&frames[39]));
    assert_ne!(right_half(&frames[0]), right_half(&frames[9]));
    let background = config.colors.background.to_array();
    assert!(ink(&right_half(&frames[39]), background) > 300);
}

#[test]
fn long_or_fast_clips_are_subsampled_to_max_frames() {
    let motion = demo(&DemoConfig { fps: 120.0, ..DemoConfig::default() }).motion;
    let config = RenderConfig { max_frames: 25, ..small() };
    let (_, _, frames, delays) = decode_gif(&render_gif(&[("fast", &motion)], &config).unwrap());
    assert_eq!(frames.len(), 25);
    // The whole clip still plays, faster than real time: 25 frames a 24th of it apart.
    let last_secs = (motion.num_frames() - 1) as f64 / 120.0;
    let total: u32 = delays.iter().map(|&d| u32::from(d)).sum();
    let expect = (last_secs * 100.0 * 25.0 / 24.0).round() as u32;
    assert!(total.abs_diff(expect) <= 1, "{total} cs, expected {expect}");
}

#[test]
fn sheet_has_one_row_per_clip_and_one_cell_per_column() {
    let motion = demo(&DemoConfig::default()).motion;
    let config = small();
    let png = render_sheet(&[("a", &motion), ("b", &motion)], 5, &config).unwrap();
    let pixmap = tiny_skia_decode(&png);
    assert_eq!((pixmap.0, pixmap.1), (5 * 160, 2 * 140));
    let background = config.colors.background.to_array();
    // Every cell has a figure.
    for row in 0..2 {
        for column in 0..5 {
            let cell: Vec<u8> = (0..140)
                .flat_map(|y| {
                    let at = 4 * ((row * 140 + y) * pixmap.0 + column * 160);
                    pixmap.2[at..at + 4 * 160].to_vec()
                })
                .collect();
            assert!(ink(&cell, background) > 400, "cell ({row}, {column}) is nearly blank");
        }
    }
}

/// (width, height, RGBA) of a PNG (every pixel is opaque, so premultiplied is plain RGBA).
fn tiny_skia_decode(png: &[u8]) -> (usize, usize, Vec<u8>) {
    let pixmap = tiny_skia::Pixmap::decode_png(png).unwrap();
    (pixmap.width() as usize, pixmap.height() as usize, pixmap.data().to_vec())
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let config = small();
    assert!(matches!(render_gif(&[], &config), Err(RenderError::NoMotions)));
    assert!(matches!(render_sheet(&[], 4, &config), Err(RenderError::NoMotions)));
    let motion = demo_clip(5);
    let empty = motion.select_frames(&[]);
    assert!(matches!(
        render_gif(&[("ok", &motion), ("empty", &empty)], &config),
        Err(RenderError::EmptyMotion { label }) if label == "empty"
    ));
    assert!(matches!(
        render_sheet(&[("ok", &motion)], 0, &config),
        Err(RenderError::Config { .. })
    ));
    let bad = RenderConfig { fps: 0.0, ..config.clone() };
    assert!(matches!(render_gif(&[("ok", &motion)], &bad), Err(RenderError::Config { .. })));
    // Too wide for a GIF.
    let many: Vec<(&str, &Motion)> = (0..40).map(|_| ("x", &motion)).collect();
    let wide = RenderConfig { width: 2048, ..config.clone() };
    assert!(matches!(render_gif(&many, &wide), Err(RenderError::TooLarge { .. })));
    // A single-frame clip renders.
    let one = motion.select_frames(&[0]);
    let (_, _, frames, _) = decode_gif(&render_gif(&[("one", &one)], &config).unwrap());
    assert_eq!(frames.len(), 1);
}

#[test]
fn positions_that_overflow_are_skipped_or_reported() {
    use std::sync::Arc;

    use mosum_motion::{DQuat, DVec3, Joint, Skeleton};
    let joint = |name: &str, parent, offset| Joint {
        name: name.into(),
        parent,
        offset,
        end_site: None,
        has_translation: false,
    };
    let huge = DVec3::splat(f64::MAX);
    let skeleton = Arc::new(
        Skeleton::new(vec![joint("Hips", None, DVec3::ZERO), joint("Head", Some(0), huge)])
            .unwrap(),
    );
    // Root at f64::MAX: the child's position overflows to infinity.
    let motion =
        Motion::new(skeleton, 1.0 / 30.0, vec![DQuat::IDENTITY; 4], vec![huge; 2]).unwrap();
    let config = small();
    match render_gif(&[("overflow", &motion)], &config) {
        Ok(bytes) => assert_eq!(decode_gif(&bytes).2.len(), 2),
        Err(error) => assert!(matches!(
            error,
            RenderError::NoFinitePositions { .. } | RenderError::Body { .. }
        )),
    }
    if let Err(error) = render_sheet(&[("overflow", &motion)], 2, &config) {
        assert!(matches!(error, RenderError::NoFinitePositions { .. } | RenderError::Body { .. }));
    }
}

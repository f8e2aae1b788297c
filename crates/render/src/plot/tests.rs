//! Tests of the timeline plot on the demo's analysis.

use mosum_analysis::{AnalysisConfig, SegmentLabel, Timeline, analyze};
use mosum_motion::demo::{DemoConfig, Figure, demo};

use super::*;

fn demo_timeline() -> (Timeline, mosum_motion::demo::DemoLabels) {
    let demo = demo(&DemoConfig::default());
    let timeline = analyze(&demo.motion, &AnalysisConfig::default(), None).unwrap();
    (timeline, demo.labels)
}

fn decode(png: &[u8]) -> Pixmap {
    Pixmap::decode_png(png).unwrap()
}

fn rgb_at(pixmap: &Pixmap, x: i32, y: i32) -> Rgb {
    let pixel = pixmap.pixel(x as u32, y as u32).unwrap();
    Rgb::new(pixel.red(), pixel.green(), pixel.blue())
}

#[test]
fn plot_has_the_configured_size_and_unique_band_at_the_spin() {
    let (timeline, labels) = demo_timeline();
    let config = PlotConfig::default();
    let pixmap = decode(&plot_timeline(&timeline, &config).unwrap());
    assert_eq!((pixmap.width(), pixmap.height()), (config.width, config.height));
    let layout = Layout::new(&config, &timeline);
    let spin = labels.segments.iter().find(|s| s.figure == Figure::Spin).unwrap();
    let middle = (spin.start_frame + spin.end_frame) / 2;
    // The analysis finds the spin unique (its own tests check that); the band must show it.
    assert_eq!(timeline.label_at(middle), Some(SegmentLabel::Unique));
    let x = layout.x_of_frame(middle as f64 + 0.5).round() as i32;
    let column: Vec<Rgb> = (layout.top..layout.bottom).map(|y| rgb_at(&pixmap, x, y)).collect();
    let warm = column.iter().filter(|&&c| c == config.colors.unique).count();
    assert!(warm > column.len() / 2, "{warm} of {} pixels warm", column.len());
    // And a common move early on is cool.
    let common = timeline.segments_of(SegmentLabel::Common).next().unwrap();
    let x = layout.x_of_frame((common.start_frame + common.end_frame) as f64 / 2.0).round() as i32;
    let cool = (layout.top..layout.bottom)
        .filter(|&y| rgb_at(&pixmap, x, y) == config.colors.common)
        .count();
    assert!(cool as i32 > (layout.bottom - layout.top) / 2, "{cool} cool pixels");
}

#[test]
fn title_legend_score_and_strip_put_ink_where_they_belong() {
    let (timeline, _) = demo_timeline();
    let config = PlotConfig::default();
    let pixmap = decode(&plot_timeline(&timeline, &config).unwrap());
    let layout = Layout::new(&config, &timeline);
    let ink = |x0: i32, x1: i32, y0: i32, y1: i32, color: Rgb| {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| rgb_at(&pixmap, x, y) == color)
            .count()
    };
    let title_width = text_width(&config.title, 2) as i32;
    let title = ink(16, 16 + title_width, 10, 26, config.colors.text);
    assert!(title > 200, "{title} title pixels");
    // The score line is drawn in the plot area.
    let score = ink(layout.left, layout.right, layout.top, layout.bottom, config.colors.score);
    assert!(score > timeline.num_frames / 4, "{score} score pixels");
    // The strip holds at least three motif colours.
    let y = (layout.strip_top + layout.strip_bottom) / 2;
    let mut colours: Vec<Rgb> =
        (layout.left..layout.right).map(|x| rgb_at(&pixmap, x, y)).collect();
    colours.sort_by_key(|c| c.to_array());
    colours.dedup();
    assert!(colours.len() >= 3, "{colours:?}");
}

#[test]
fn rejects_empty_and_inconsistent_timelines_without_panicking() {
    let (mut timeline, _) = demo_timeline();
    timeline.scores[3] = f32::NAN;
    timeline.scores[4] = f32::INFINITY;
    assert!(plot_timeline(&timeline, &PlotConfig::default()).is_ok());
    let mut short = timeline.clone();
    short.scores.pop();
    assert!(matches!(plot_timeline(&short, &PlotConfig::default()), Err(RenderError::Timeline(_))));
    let empty = analyze(
        &mosum_motion::Motion::rest(
            std::sync::Arc::new(demo(&DemoConfig::default()).motion.skeleton().clone()),
            1.0 / 30.0,
            0,
        ),
        &AnalysisConfig::default(),
        None,
    )
    .unwrap();
    assert!(matches!(plot_timeline(&empty, &PlotConfig::default()), Err(RenderError::Timeline(_))));
    let bad = PlotConfig { width: 10, ..PlotConfig::default() };
    assert!(matches!(plot_timeline(&timeline, &bad), Err(RenderError::Config { .. })));
}

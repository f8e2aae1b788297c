//! Stick figures: which limb side a joint is on (from its name), and drawing one frame of a
//! clip (bones as lines, joints as dots, far side first) over a floor grid.

use mosum_motion::Skeleton;
use tiny_skia::{FillRule, LineCap, LineJoin, PathBuilder, Pixmap, Stroke, Transform};

use crate::camera::{Screen, View};
use crate::color::Rgb;
use crate::config::RenderConfig;
use crate::scene::Scene;

/// The side of the body a joint belongs to, for colouring.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LimbSide {
    /// A left limb.
    Left,
    /// A right limb.
    Right,
    /// The spine, the head, or a joint whose name gives no side.
    Center,
}

/// The side a joint name states, if any: the foot finder's rule (`mosum_features::feet::side_of`:
/// a `left`/`right` word or an `l`/`r` token such as `lShldr`, `R_Knee`, `thigh_R`, after any
/// `namespace:` prefix), so limbs and feet are told apart the same way.
///
/// ```
/// use mosum_render::figure::{LimbSide, limb_side};
/// assert_eq!(limb_side("mixamorig:LeftForeArm"), Some(LimbSide::Left));
/// assert_eq!(limb_side("rShldr"), Some(LimbSide::Right));
/// assert_eq!(limb_side("LowerBack"), None);
/// ```
pub fn limb_side(name: &str) -> Option<LimbSide> {
    mosum_features::feet::side_of(name).map(|side| match side {
        mosum_features::Side::Left => LimbSide::Left,
        mosum_features::Side::Right => LimbSide::Right,
    })
}

/// The side of every joint: its own name's side, else its parent's; (num_joints,).
pub fn limb_sides(skeleton: &Skeleton) -> Vec<LimbSide> {
    let mut sides: Vec<LimbSide> = Vec::with_capacity(skeleton.num_joints());
    for (index, joint) in skeleton.joints().iter().enumerate() {
        let inherited = skeleton.parent(index).map_or(LimbSide::Center, |p| sides[p]);
        sides.push(limb_side(&joint.name).unwrap_or(inherited));
    }
    sides
}

/// Draws the floor grid of `scene`: lines every `spacing` body heights in the floor plane over
/// the area the clip covers plus half a body height, clipped to the pixmap.
pub(crate) fn draw_grid(
    pixmap: &mut Pixmap,
    scene: &Scene,
    view: &View,
    screen: &Screen,
    config: &RenderConfig,
) {
    let body = &scene.body;
    let (low, high) = scene.floor_bounds();
    if !(low[0].is_finite() && low[1].is_finite() && high[0].is_finite() && high[1].is_finite()) {
        return;
    }
    let pad = 0.5 * body.body_height;
    let span = (high[0] - low[0]).max(high[1] - low[1]) + 2.0 * pad;
    let mut spacing = config.grid_spacing_body_heights * body.body_height;
    // At most ~60 lines a direction: coarser spacing for clips that travel far; none at all
    // for absurd extents (overflowing positions).
    let lines = span / spacing;
    if !(lines.is_finite() && lines < 1e6) {
        return;
    }
    if lines > 60.0 {
        spacing *= 2f64.powf((lines / 60.0).log2().ceil());
    }
    let start = |v: f64| ((v - pad) / spacing).floor();
    let end = |v: f64| ((v + pad) / spacing).ceil();
    let bounds = [start(low[0]), end(high[0]), start(low[1]), end(high[1])];
    let sane = bounds.iter().all(|b| b.abs() < 1e15)
        && bounds[1] - bounds[0] <= 1000.0
        && bounds[3] - bounds[2] <= 1000.0;
    if !sane {
        return;
    }
    let [a0, a1, b0, b1] = bounds.map(|b| b as i64);
    let mut path = PathBuilder::new();
    let mut line = |p: [f64; 2], q: [f64; 2]| {
        let project = |plane: [f64; 2]| {
            view.project(body.point(plane, body.floor_height)).map(|[x, y, _]| screen.pixel(x, y))
        };
        if let (Some(p), Some(q)) = (project(p), project(q)) {
            path.move_to(p.0, p.1);
            path.line_to(q.0, q.1);
        }
    };
    let to_world = |i: i64| i as f64 * spacing;
    for i in a0..=a1 {
        line([to_world(i), to_world(b0)], [to_world(i), to_world(b1)]);
    }
    for i in b0..=b1 {
        line([to_world(a0), to_world(i)], [to_world(a1), to_world(i)]);
    }
    if let Some(path) = path.finish() {
        let stroke = Stroke { width: 1.0, ..Stroke::default() };
        pixmap.stroke_path(
            &path,
            &config.colors.grid.paint(),
            &stroke,
            Transform::identity(),
            None,
        );
    }
}

/// Draws sampled frame `k` of `scene`: the side farther from the camera first (its colour mixed
/// a quarter towards the background), then the centre, then the nearer side.
pub(crate) fn draw_figure(
    pixmap: &mut Pixmap,
    scene: &Scene,
    k: usize,
    view: &View,
    screen: &Screen,
    config: &RenderConfig,
) {
    let projected: Vec<Option<[f64; 3]>> =
        scene.frame_points(k).iter().map(|&p| view.project(p)).collect();
    let mean_depth = |side: LimbSide| {
        let depths: Vec<f64> = projected
            .iter()
            .zip(&scene.sides)
            .filter_map(|(p, s)| (*s == side).then_some((*p)?[2]))
            .collect();
        depths.iter().sum::<f64>() / depths.len().max(1) as f64
    };
    let colors = &config.colors;
    let (far, near) = if mean_depth(LimbSide::Left) < mean_depth(LimbSide::Right) {
        ((LimbSide::Left, colors.left), (LimbSide::Right, colors.right))
    } else {
        ((LimbSide::Right, colors.right), (LimbSide::Left, colors.left))
    };
    let far = (far.0, far.1.mix(colors.background, 0.25));
    for (side, color) in [far, (LimbSide::Center, colors.center), near] {
        draw_side(pixmap, scene, &projected, side, color, screen, config);
    }
}

/// Bones and joint dots of one side.
fn draw_side(
    pixmap: &mut Pixmap,
    scene: &Scene,
    projected: &[Option<[f64; 3]>],
    side: LimbSide,
    color: Rgb,
    screen: &Screen,
    config: &RenderConfig,
) {
    let pixel = |index: usize| projected[index].map(|[x, y, _]| screen.pixel(x, y));
    let mut bones = PathBuilder::new();
    let mut dots = PathBuilder::new();
    let radius = config.joint_radius_px;
    for bone in scene.bones.iter().filter(|b| scene.sides[b.to] == side) {
        if let (Some(p), Some(q)) = (pixel(bone.from), pixel(bone.to)) {
            bones.move_to(p.0, p.1);
            bones.line_to(q.0, q.1);
        }
    }
    if radius > 0.0 {
        for (index, _) in scene.sides.iter().enumerate().filter(|(_, s)| **s == side) {
            if let Some(p) = pixel(index) {
                dots.push_circle(p.0, p.1, radius);
            }
        }
    }
    let paint = color.paint();
    if let Some(path) = bones.finish() {
        let stroke = Stroke {
            width: config.line_width_px,
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
    if let Some(path) = dots.finish() {
        pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_common_rigs_get_their_side() {
        let cases = [
            ("LeftUpLeg", Some(LimbSide::Left)),
            ("RightHand", Some(LimbSide::Right)),
            ("leftEye", Some(LimbSide::Left)),
            ("lShldr", Some(LimbSide::Left)),
            ("rButtock", Some(LimbSide::Right)),
            ("LHipJoint", Some(LimbSide::Left)),
            ("R_Knee", Some(LimbSide::Right)),
            ("upperarm.l", Some(LimbSide::Left)),
            ("thigh_R", Some(LimbSide::Right)),
            ("mixamorig:RightFoot", Some(LimbSide::Right)),
            ("Hips", None),
            ("LowerBack", None),
            ("Root", None),
            // A bare `l` is an `l` token under the foot finder's rule, which sides share.
            ("l", Some(LimbSide::Left)),
        ];
        for (name, want) in cases {
            assert_eq!(limb_side(name), want, "{name}");
        }
    }
}

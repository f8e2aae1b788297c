//! Transition cost between two frames (Kovar, Gleicher, Pighin, Motion Graphs, SIGGRAPH 2002):
//! the mean squared distance between the joint point clouds of the k-frame windows around the
//! two frames, after the best rotation about up and translation along the floor (closed form),
//! in body heights squared; and the good cut points, its local minima below a percentile.
//!
//! All pairs at once: with a point cloud's floor coordinates (u, v), heights y and n points,
//! the optimal alignment of window q onto window p leaves
//! `sum |y_p - y_q|^2 + sum |p~|^2 + sum |q~|^2 - 2 sqrt(A^2 + B^2)`, where `~` centres the
//! floor coordinates, `A = sum p~ . q~` and `B = sum p~ x q~`. The sums over pairs of windows
//! are three matrix products: per frame, then summed over k frames along the diagonals (about
//! `5 S^2 J` multiply-adds: 1100 frames of 21 joints, 0.13 G). Clips longer than
//! `max_cost_frames` use a grid of every `stride`-th frame, and the products are taken of the
//! stacked windows (G x 5kJ), so memory stays at `G^2` with `G <= max_cost_frames`.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use mosum_features::BodyFrame;
use mosum_motion::DVec3;

/// A good cut: frames `from < to` whose windows look alike (a local minimum of the cost).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// The earlier frame.
    pub from: usize,
    /// The later frame.
    pub to: usize,
    /// Transition cost, body heights squared.
    pub cost: f32,
}

/// Transition costs of a clip on a frame grid, with the threshold and the good cut points.
#[derive(Clone, Debug)]
pub struct TransitionCosts {
    num_frames: usize,
    stride: usize,
    grid: usize,
    /// (grid, grid) row-major, body heights squared; symmetric, zero on the diagonal. Shared
    /// by the plans of one input through a [`CostTables`].
    cost: std::sync::Arc<[f32]>,
    threshold: f32,
    candidates: Vec<Candidate>,
}

/// The all-pairs transition cost tables of one clip (motion and body), by (frames, transition
/// window, grid stride), for the plans of that clip to share, with the thresholds and good cut
/// points found on them (by cut percentile and gap): the content method plans one clip up to
/// 25 times at a few cut settings, and the table is most of a plan's cost (a 1,057-frame clip:
/// 30 ms of each 60 ms plan), its threshold and cut points (a selection and a scan of its half)
/// most of the rest. Given to plans of another clip, it would hand them this clip's costs:
/// [`crate::plan::PlanInput::costs`] says so.
#[derive(Default)]
pub struct CostTables {
    tables: std::sync::Mutex<Vec<(TableKey, std::sync::Arc<[f32]>)>>,
    found: std::sync::Mutex<Vec<(FoundKey, TransitionCosts)>>,
}

/// A table's clip length (frames), transition window (frames) and grid stride.
type TableKey = (usize, usize, usize);

/// A table's key, the cut percentile (its bits) and the least gap between a cut's frames on
/// the grid.
type FoundKey = (TableKey, u64, usize);

impl std::fmt::Debug for CostTables {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let tables = self.tables.lock().map_or(0, |t| t.len());
        let found = self.found.lock().map_or(0, |t| t.len());
        f.debug_struct("CostTables").field("tables", &tables).field("found", &found).finish()
    }
}

impl CostTables {
    fn get_or_insert(
        &self,
        key: TableKey,
        make: impl FnOnce() -> std::sync::Arc<[f32]>,
    ) -> std::sync::Arc<[f32]> {
        let found = self.tables.lock().ok().and_then(|t| {
            t.iter().find(|(k, _)| *k == key).map(|(_, table)| std::sync::Arc::clone(table))
        });
        found.unwrap_or_else(|| {
            let table = make();
            if let Ok(mut tables) = self.tables.lock() {
                tables.push((key, std::sync::Arc::clone(&table)));
            }
            table
        })
    }

    fn found(&self, key: FoundKey) -> Option<TransitionCosts> {
        let found = self.found.lock().ok()?;
        found.iter().find(|(k, _)| *k == key).map(|(_, costs)| costs.clone())
    }

    fn keep_found(&self, key: FoundKey, costs: &TransitionCosts) {
        if let Ok(mut found) = self.found.lock() {
            found.push((key, costs.clone()));
        }
    }
}

/// Floor coordinates and heights of every joint of every frame, in body heights.
pub(crate) struct PointClouds {
    num_frames: usize,
    num_joints: usize,
    /// (num_frames, num_joints, 3) as (u, v, y).
    points: Vec<[f32; 3]>,
}

impl PointClouds {
    /// From world positions (num_frames, num_joints) row-major, file units.
    pub(crate) fn new(world: &[DVec3], num_joints: usize, body: &BodyFrame) -> PointClouds {
        let scale = 1.0 / body.body_height;
        let points = world
            .iter()
            .map(|&p| {
                let [u, v] = body.plane(p);
                [(u * scale) as f32, (v * scale) as f32, (body.height(p) * scale) as f32]
            })
            .collect();
        PointClouds { num_frames: world.len() / num_joints.max(1), num_joints, points }
    }

    fn frame(&self, frame: usize) -> &[[f32; 3]] {
        &self.points[frame * self.num_joints..(frame + 1) * self.num_joints]
    }

    /// Number of frames.
    pub(crate) fn num_frames(&self) -> usize {
        self.num_frames
    }

    /// A copy of frames `range` (clamped to the clip).
    pub(crate) fn slice(&self, range: std::ops::Range<usize>) -> PointClouds {
        let end = range.end.min(self.num_frames);
        let start = range.start.min(end);
        let points = self.points[start * self.num_joints..end * self.num_joints].to_vec();
        PointClouds { num_frames: end - start, num_joints: self.num_joints, points }
    }

    /// The transition cost between frames `a` and `b` computed directly (the windows of
    /// `window` frames around each, aligned as in [`aligned_distance`]), body heights squared;
    /// what [`TransitionCosts::cost`] gives at stride 1, for any pair of any clip.
    pub(crate) fn window_distance(&self, a: usize, b: usize, window: usize) -> f64 {
        if self.num_frames == 0 {
            return 0.0;
        }
        // Streamed from the frames, not copied into two clouds first: the summary of a long
        // clip looks up millions of these (perf, 18 copies of cmu_05_20_daz concatenated to
        // 20,000 frames at 0.5x: a fifth of the run went to allocating the clouds).
        let last = self.num_frames - 1;
        let cloud = |frame: usize| {
            window_frames(frame.min(last), window, self.num_frames)
                .flat_map(|f| self.frame(f).iter().map(|p| p.map(f64::from)))
        };
        let n = window * self.num_joints;
        aligned_distance_of(n, || cloud(a), || cloud(b))
    }
}

/// The frames of the k-frame window around `frame` (clamped to the clip).
fn window_frames(frame: usize, window: usize, num_frames: usize) -> impl Iterator<Item = usize> {
    let half = window / 2;
    (0..window).map(move |o| (frame + o).saturating_sub(half).min(num_frames - 1))
}

/// Mean squared distance between two point clouds (same length, floor coordinates and heights
/// as `[u, v, y]`) after the best rotation about up and floor translation of `b` onto `a`.
pub fn aligned_distance(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let n = a.len().min(b.len());
    aligned_distance_of(n, || a[..n].iter().copied(), || b[..n].iter().copied())
}

/// [`aligned_distance`] of the first `n` points that `a()` and `b()` yield (each is called
/// twice: once for the means, once for the sums).
fn aligned_distance_of<A, B>(n: usize, a: impl Fn() -> A, b: impl Fn() -> B) -> f64
where
    A: Iterator<Item = [f64; 3]>,
    B: Iterator<Item = [f64; 3]>,
{
    if n == 0 {
        return 0.0;
    }
    let inv = 1.0 / n as f64;
    let means = |points: &mut dyn Iterator<Item = [f64; 3]>| {
        let (u, v) = points.take(n).fold((0.0, 0.0), |(u, v), p| (u + p[0], v + p[1]));
        (u * inv, v * inv)
    };
    let ((au, av), (bu, bv)) = (means(&mut a()), means(&mut b()));
    let (mut dot, mut cross, mut squares) = (0.0, 0.0, 0.0);
    for (p, q) in a().zip(b()).take(n) {
        let (pu, pv, qu, qv) = (p[0] - au, p[1] - av, q[0] - bu, q[1] - bv);
        dot += pu * qu + pv * qv;
        cross += pu * qv - pv * qu;
        squares += pu * pu + pv * pv + qu * qu + qv * qv + (p[2] - q[2]).powi(2);
    }
    ((squares - 2.0 * dot.hypot(cross)) * inv).max(0.0)
}

impl TransitionCosts {
    /// Costs of every pair of grid frames, with `window` frames per window; the threshold is the
    /// `percentile` of the costs of pairs at least `min_gap` frames apart, and the candidates
    /// are the local minima (over the 8 grid neighbours) below it, at least `min_gap` apart.
    pub(crate) fn compute(
        clouds: &PointClouds,
        window: usize,
        max_grid: usize,
        percentile: f64,
        min_gap: usize,
    ) -> TransitionCosts {
        TransitionCosts::compute_shared(clouds, window, max_grid, percentile, min_gap, None)
    }

    /// [`TransitionCosts::compute`], taking the all-pairs table from `tables` when it holds
    /// one of this clip at this window and grid (and leaving it there otherwise).
    pub(crate) fn compute_shared(
        clouds: &PointClouds,
        window: usize,
        max_grid: usize,
        percentile: f64,
        min_gap: usize,
        tables: Option<&CostTables>,
    ) -> TransitionCosts {
        let num_frames = clouds.num_frames;
        let stride = num_frames.div_ceil(max_grid.max(1)).max(1);
        let grid = num_frames.div_ceil(stride);
        let gap = min_gap.div_ceil(stride).max(1);
        let key = (num_frames, window, stride);
        let found_key = (key, percentile.to_bits(), gap);
        if let Some(found) = tables.and_then(|t| t.found(found_key)) {
            return found;
        }
        let make = || std::sync::Arc::from(all_pairs(clouds, window, stride, grid));
        let cost = match tables {
            Some(tables) => tables.get_or_insert(key, make),
            None => make(),
        };
        let mut upper: Vec<f32> = (0..grid)
            .flat_map(|i| ((i + gap).min(grid)..grid).map(move |j| (i, j)))
            .map(|(i, j)| cost[i * grid + j])
            .collect();
        let threshold = if upper.is_empty() {
            0.0
        } else {
            let rank = ((percentile / 100.0) * (upper.len() - 1) as f64).round() as usize;
            *upper.select_nth_unstable_by(rank, f32::total_cmp).1
        };
        let mut costs =
            TransitionCosts { num_frames, stride, grid, cost, threshold, candidates: Vec::new() };
        costs.candidates = costs.local_minima(gap);
        if let Some(tables) = tables {
            tables.keep_found(found_key, &costs);
        }
        costs
    }

    fn local_minima(&self, gap: usize) -> Vec<Candidate> {
        let g = self.grid;
        let mut out = Vec::new();
        for i in 0..g {
            for j in (i + gap).min(g)..g {
                let c = self.cost[i * g + j];
                if c > self.threshold {
                    continue;
                }
                let neighbours = (i.saturating_sub(1)..(i + 2).min(g))
                    .flat_map(|a| (j.saturating_sub(1)..(j + 2).min(g)).map(move |b| (a, b)));
                let is_minimum = neighbours
                    .filter(|&(a, b)| (a, b) != (i, j))
                    .all(|(a, b)| self.cost[a * g + b] >= c);
                if is_minimum {
                    out.push(Candidate { from: i * self.stride, to: j * self.stride, cost: c });
                }
            }
        }
        out
    }

    /// Cost between frames `a` and `b` (at the nearest grid frames), body heights squared.
    pub fn cost(&self, a: usize, b: usize) -> f32 {
        let cell = |f: usize| ((f + self.stride / 2) / self.stride).min(self.grid - 1);
        self.cost[cell(a) * self.grid + cell(b)]
    }

    /// The cut threshold (the configured percentile), body heights squared.
    pub fn threshold(&self) -> f32 {
        self.threshold
    }

    /// `cost / threshold`: 1 for a cut as good as the threshold.
    pub fn normalized(&self, cost: f32) -> f64 {
        f64::from(cost) / f64::from(self.threshold).max(1e-12)
    }

    /// The good cut points, `from < to`, ordered by `from`.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }

    /// Grid stride in frames (1 unless the clip is longer than the grid allows).
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// Number of frames of the clip.
    pub fn num_frames(&self) -> usize {
        self.num_frames
    }
}

/// Stacked windows of the grid frames: heights (grid, kJ), floor (u, v) and (v, -u) as
/// (grid, 2kJ); per row the sum of u, of v, and of the squares.
struct Windows {
    heights: Vec<f32>,
    floor: Vec<f32>,
    turned: Vec<f32>,
    sums: Vec<[f64; 3]>,
}

fn stack_windows(clouds: &PointClouds, window: usize, stride: usize, grid: usize) -> Windows {
    let points = window * clouds.num_joints;
    let mut w = Windows {
        heights: Vec::with_capacity(grid * points),
        floor: Vec::with_capacity(grid * points * 2),
        turned: Vec::with_capacity(grid * points * 2),
        sums: Vec::with_capacity(grid),
    };
    for i in 0..grid {
        let mut sum = [0.0f64; 3];
        for frame in window_frames(i * stride, window, clouds.num_frames) {
            for &[u, v, y] in clouds.frame(frame) {
                w.heights.push(y);
                w.floor.extend([u, v]);
                w.turned.extend([v, -u]);
                let (u, v, y) = (f64::from(u), f64::from(v), f64::from(y));
                sum[0] += u;
                sum[1] += v;
                sum[2] += u * u + v * v + y * y;
            }
        }
        w.sums.push(sum);
    }
    w
}

/// `lhs (rows, cols) * rhs (rows, cols)^T`, row-major (rows, rows).
fn gram(lhs: &[f32], rhs: &[f32], rows: usize, cols: usize) -> Vec<f32> {
    let mut out = vec![0.0f32; rows * rows];
    matmul(
        MatMut::from_row_major_slice_mut(&mut out, rows, rows),
        Accum::Replace,
        MatRef::from_row_major_slice(lhs, rows, cols),
        MatRef::from_row_major_slice(rhs, rows, cols).transpose(),
        1.0f32,
        Par::rayon(0),
    );
    out
}

/// The (grid, grid) cost matrix.
fn all_pairs(clouds: &PointClouds, window: usize, stride: usize, grid: usize) -> Vec<f32> {
    let points = window * clouds.num_joints;
    if grid == 0 || points == 0 {
        return vec![0.0; grid * grid];
    }
    let grams = if stride == 1 {
        diagonal_grams(clouds, window)
    } else {
        let w = stack_windows(clouds, window, stride, grid);
        WindowGrams {
            heights: gram(&w.heights, &w.heights, grid, points),
            dot: gram(&w.floor, &w.floor, grid, 2 * points),
            cross: gram(&w.floor, &w.turned, grid, 2 * points),
            sums: w.sums,
        }
    };
    combine(grams, grid, points as f64)
}

/// Sums over pairs of windows, (grid, grid) row-major, and per-window sums (u, v, squares).
struct WindowGrams {
    heights: Vec<f32>,
    dot: Vec<f32>,
    cross: Vec<f32>,
    sums: Vec<[f64; 3]>,
}

/// Stride 1: per-frame products of the clip padded by its end frames (frame p of the padded
/// clip is frame `p - k/2`, clamped), summed along diagonals over k frames in f64. About
/// `5 S^2 J` multiply-adds instead of `5 S^2 k J`.
fn diagonal_grams(clouds: &PointClouds, window: usize) -> WindowGrams {
    let (frames, joints) = (clouds.num_frames, clouds.num_joints);
    let padded = frames + window - 1;
    let source = |p: usize| p.saturating_sub(window / 2).min(frames - 1);
    let mut heights = Vec::with_capacity(padded * joints);
    let mut floor = Vec::with_capacity(padded * joints * 2);
    let mut turned = Vec::with_capacity(padded * joints * 2);
    let mut frame_sums = Vec::with_capacity(padded);
    for p in 0..padded {
        let mut sum = [0.0f64; 3];
        for &[u, v, y] in clouds.frame(source(p)) {
            heights.push(y);
            floor.extend([u, v]);
            turned.extend([v, -u]);
            let (u, v, y) = (f64::from(u), f64::from(v), f64::from(y));
            sum = [sum[0] + u, sum[1] + v, sum[2] + u * u + v * v + y * y];
        }
        frame_sums.push(sum);
    }
    let windowed = |g: Vec<f32>| diagonal_windows(&g, padded, frames, window);
    let sums = (0..frames)
        .map(|a| {
            frame_sums[a..a + window]
                .iter()
                .fold([0.0; 3], |t, s| [t[0] + s[0], t[1] + s[1], t[2] + s[2]])
        })
        .collect();
    WindowGrams {
        heights: windowed(gram(&heights, &heights, padded, joints)),
        dot: windowed(gram(&floor, &floor, padded, 2 * joints)),
        cross: windowed(gram(&floor, &turned, padded, 2 * joints)),
        sums,
    }
}

/// `out[a][b] = sum over o < window of g[a + o][b + o]`, for a, b < frames; g is (padded,
/// padded). Row by row along the diagonals, `out[a][b] = out[a-1][b-1] + g[a+k-1][b+k-1] -
/// g[a-1][b-1]`, accumulated in f64.
fn diagonal_windows(g: &[f32], padded: usize, frames: usize, window: usize) -> Vec<f32> {
    let direct = |a: usize, b: usize| -> f64 {
        (0..window).map(|o| f64::from(g[(a + o) * padded + b + o])).sum()
    };
    let mut out = vec![0.0f32; frames * frames];
    let mut previous: Vec<f64> = (0..frames).map(|b| direct(0, b)).collect();
    let mut row = vec![0.0f64; frames];
    for (b, value) in previous.iter().enumerate() {
        out[b] = *value as f32;
    }
    for a in 1..frames {
        row[0] = direct(a, 0);
        let add = &g[(a + window - 1) * padded + window..][..frames - 1];
        let sub = &g[(a - 1) * padded..][..frames - 1];
        for (((r, p), x), y) in row[1..].iter_mut().zip(&previous).zip(add).zip(sub) {
            *r = p + f64::from(*x) - f64::from(*y);
        }
        for (o, r) in out[a * frames..(a + 1) * frames].iter_mut().zip(&row) {
            *o = *r as f32;
        }
        std::mem::swap(&mut previous, &mut row);
    }
    out
}

/// The aligned distance of every pair from the window sums; `n` points per window.
fn combine(grams: WindowGrams, grid: usize, n: f64) -> Vec<f32> {
    let w = &grams.sums;
    let centred = |s: &[f64; 3]| s[2] - (s[0] * s[0] + s[1] * s[1]) / n;
    let mut cost = grams.heights;
    for i in 0..grid {
        let (si, ci) = (w[i], centred(&w[i]));
        cost[i * grid + i] = 0.0;
        for j in i + 1..grid {
            let at = i * grid + j;
            let sj = w[j];
            let a = f64::from(grams.dot[at]) - (si[0] * sj[0] + si[1] * sj[1]) / n;
            let b = f64::from(grams.cross[at]) - (si[0] * sj[1] - si[1] * sj[0]) / n;
            let value =
                ci + centred(&sj) - 2.0 * f64::from(cost[at]) - 2.0 * (a * a + b * b).sqrt();
            let value = (value / n).max(0.0) as f32;
            cost[at] = value;
            cost[j * grid + i] = value;
        }
    }
    cost
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic cloud of `n` points.
    fn cloud(n: usize, seed: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|i| {
                let x = i as f64 + seed;
                [(x * 1.3).sin(), (x * 0.7).cos() * 0.5, 0.5 + 0.4 * (x * 2.1).sin()]
            })
            .collect()
    }

    #[test]
    fn distance_is_zero_to_itself_and_symmetric() {
        let a = cloud(40, 0.0);
        let b = cloud(40, 3.7);
        assert_eq!(aligned_distance(&a, &a), 0.0);
        let (ab, ba) = (aligned_distance(&a, &b), aligned_distance(&b, &a));
        assert!(ab > 1e-3 && (ab - ba).abs() < 1e-12, "{ab} {ba}");
    }

    #[test]
    fn distance_ignores_a_turn_about_up_and_a_floor_shift() {
        let a = cloud(40, 0.0);
        let b = cloud(40, 1.9);
        let (sin, cos) = 0.83f64.sin_cos();
        let moved: Vec<[f64; 3]> = b
            .iter()
            .map(|p| [cos * p[0] - sin * p[1] + 2.5, sin * p[0] + cos * p[1] - 1.0, p[2]])
            .collect();
        let (before, after) = (aligned_distance(&a, &b), aligned_distance(&a, &moved));
        assert!((before - after).abs() < 1e-12, "{before} {after}");
        assert!(aligned_distance(&b, &moved) < 1e-20);
        // A height change is not forgiven.
        let lifted: Vec<[f64; 3]> = b.iter().map(|p| [p[0], p[1], p[2] + 0.1]).collect();
        assert!((aligned_distance(&b, &lifted) - 0.01).abs() < 1e-12);
    }
}

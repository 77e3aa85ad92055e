//! A small rasteriser for `render_mode="rgb_array"`: the chain (base, joints, tool point) and
//! the goal zone projected onto two planes of the base frame, side by side: x–z (from the side,
//! z up) on the left, x–y (from above, y up) on the right. Each panel has one scale for both of
//! its axes, fixed per condition (the chain's reach over a fixed sample of configurations and
//! the task box), so pictures of one condition compare.

use feedfreq_kinematics::sampling::JointSampler;
use feedfreq_kinematics::{Condition, DVec3, MAX_POINTS, TaskBox, TaskSpace};
use feedfreq_rng::stream;

/// (height, width) of a picture: two square panels.
pub const SIZE: (usize, usize) = (240, 480);
const PANEL: usize = SIZE.0;

/// The colours (RGB) of what is drawn.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
pub const DIVIDER: [u8; 3] = [200, 200, 200];
pub const GOAL: [u8; 3] = [120, 200, 120];
pub const LINK: [u8; 3] = [40, 70, 160];
pub const JOINT: [u8; 3] = [30, 30, 30];
pub const TOOL: [u8; 3] = [220, 40, 40];

/// The base-frame axes of the two panels: (horizontal, vertical).
const AXES: [(usize, usize); 2] = [(0, 2), (0, 1)];

/// Where a panel looks: its centre (metres, on its two axes) and half its width.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    centre: [[f64; 2]; 2],
    half: [f64; 2],
}

impl Frame {
    /// The window of `cond`: every chain point of 512 seeded configurations, the joint box's
    /// middle and the task box, with a margin of a tenth.
    pub fn of(cond: &Condition, task_box: &TaskBox) -> Frame {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut grow = |p: DVec3| {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        };
        let mut q: Vec<f64> = cond.limits().iter().map(|&(a, b)| 0.5 * (a + b)).collect();
        let mut points = [DVec3::ZERO; MAX_POINTS];
        let n = cond.chain_points(&q, &mut points);
        points[..n].iter().for_each(|&p| grow(p));
        let mut sampler = JointSampler::new(stream(0x7265_6e64, 0));
        for _ in 0..512 {
            sampler.sample(cond, &mut q);
            let n = cond.chain_points(&q, &mut points);
            points[..n].iter().for_each(|&p| grow(p));
        }
        // Goals are drawn from the same reachable set; the task box covers what the sample
        // may miss on the task axes.
        if let TaskSpace::Plane(axes) = cond.task_space() {
            for (i, &a) in axes.iter().enumerate() {
                lo[a] = lo[a].min(task_box.lo[i]);
                hi[a] = hi[a].max(task_box.hi[i]);
            }
        } else {
            for a in 0..3 {
                lo[a] = lo[a].min(task_box.lo[a]);
                hi[a] = hi[a].max(task_box.hi[a]);
            }
        }
        let mut frame = Frame {
            centre: [[0.0; 2]; 2],
            half: [0.0; 2],
        };
        for (p, &(h, v)) in AXES.iter().enumerate() {
            frame.centre[p] = [0.5 * (lo[h] + hi[h]), 0.5 * (lo[v] + hi[v])];
            let half = 0.5 * (hi[h] - lo[h]).max(hi[v] - lo[v]);
            frame.half[p] = 1.1 * half.max(1e-3) + cond.goal_radius();
        }
        frame
    }

    /// Pixel (column, row) of base-frame point `p` in panel `panel`.
    fn pixel(&self, panel: usize, p: DVec3) -> (f64, f64) {
        let (h, v) = AXES[panel];
        let scale = PANEL as f64 / (2.0 * self.half[panel]);
        let x = (p[h] - self.centre[panel][0]) * scale + PANEL as f64 / 2.0;
        let y = PANEL as f64 / 2.0 - (p[v] - self.centre[panel][1]) * scale;
        (x + (panel * PANEL) as f64, y)
    }

    fn pixels_per_metre(&self, panel: usize) -> f64 {
        PANEL as f64 / (2.0 * self.half[panel])
    }
}

/// A disc of radius `r` pixels at (x, y), clipped to the panel `panel`.
fn disc(out: &mut [u8], panel: usize, (x, y): (f64, f64), r: f64, colour: [u8; 3]) {
    let (x0, x1) = (panel * PANEL, (panel + 1) * PANEL);
    let cols = ((x - r).floor().max(x0 as f64) as usize)..((x + r).ceil().min(x1 as f64) as usize);
    let rows = ((y - r).floor().max(0.0) as usize)..((y + r).ceil().min(PANEL as f64) as usize);
    for row in rows {
        for col in cols.clone() {
            let (dx, dy) = (col as f64 + 0.5 - x, row as f64 + 0.5 - y);
            if dx * dx + dy * dy <= r * r {
                out[(row * SIZE.1 + col) * 3..][..3].copy_from_slice(&colour);
            }
        }
    }
}

/// A line of half-width `r` pixels from `a` to `b`, stamped as discs half a pixel apart.
fn line(out: &mut [u8], panel: usize, a: (f64, f64), b: (f64, f64), r: f64, colour: [u8; 3]) {
    let length = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    let n = (2.0 * length).ceil().clamp(1.0, 4.0 * PANEL as f64) as usize;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        disc(
            out,
            panel,
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)),
            r,
            colour,
        );
    }
}

/// Draws the chain at the moving joints `q` and the goal zone around `goal` (task-space
/// coordinates) into `out` (RGB, [`SIZE`]).
pub fn draw(frame: &Frame, cond: &Condition, q: &[f64], goal: &[f64], out: &mut [u8]) {
    for px in out.chunks_exact_mut(3) {
        px.copy_from_slice(&BACKGROUND);
    }
    for row in 0..PANEL {
        out[(row * SIZE.1 + PANEL) * 3..][..3].copy_from_slice(&DIVIDER);
    }
    let mut points = [DVec3::ZERO; MAX_POINTS];
    let n = cond.chain_points(q, &mut points);
    let tool = points[n - 1];
    // A planar task's goal lies in the tool point's plane (its other coordinate is the tool's).
    let mut g = tool;
    match cond.task_space() {
        TaskSpace::Plane([a, b]) => {
            g[a] = goal[0];
            g[b] = goal[1];
        }
        TaskSpace::Space => g = DVec3::new(goal[0], goal[1], goal[2]),
    }
    for panel in 0..2 {
        let r = (cond.goal_radius() * frame.pixels_per_metre(panel)).max(2.0);
        disc(out, panel, frame.pixel(panel, g), r, GOAL);
        let mut px = [(0.0, 0.0); MAX_POINTS];
        for (x, &p) in px.iter_mut().zip(&points[..n]) {
            *x = frame.pixel(panel, p);
        }
        let px = &px[..n];
        for w in px.windows(2) {
            line(out, panel, w[0], w[1], 2.0, LINK);
        }
        for &p in &px[..n - 1] {
            disc(out, panel, p, 3.0, JOINT);
        }
        disc(out, panel, px[n - 1], 3.5, TOOL);
    }
}

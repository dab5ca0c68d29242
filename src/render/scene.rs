//! What a frame shows, as triangles: the static track (surface shaded by
//! camber, rail, fence, finish post, 50 m marks) built once, and per frame
//! the boxes (until they open), the lure, the runners with their rugs,
//! numbers and trails, bump markers and the heads-up text.

use super::camera::View;
use super::font::{GLYPH, draw_text, text_cells};
use super::mesh::{Mesh, Rgba, rgb};
use crate::scenario::{RenderSpec, RugPattern, parse_colour};
use crate::track::{RaceLayout, RailKind, Track, TrackCoord};
use glam::DVec2;

/// One runner in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunnerPose {
    /// Box number.
    pub box_number: usize,
    /// Position, m.
    pub position: DVec2,
    /// Heading, rad.
    pub heading: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Distance run, m.
    pub distance: f64,
}

/// An immutable picture of the race at one instant: everything the
/// renderer reads. Extracted from the simulation (or a race folder), so
/// rendering cannot change the race.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameState {
    /// Race time, s.
    pub time: f64,
    /// Runners in box order.
    pub runners: Vec<RunnerPose>,
    /// Lure position, m.
    pub lure: DVec2,
    /// Recent positions of each runner, oldest first (box order), m.
    pub trails: Vec<Vec<DVec2>>,
    /// Bumps to mark: position (m) and age (s).
    pub bumps: Vec<(DVec2, f64)>,
}

/// Track-side colours.
const INFIELD: [u8; 3] = [0x3b, 0x6e, 0x3a];
const RAIL: [u8; 3] = [0xf2, 0xf2, 0xf2];
const FENCE: [u8; 3] = [0x9e, 0x9e, 0x9e];
const MARK: [u8; 3] = [0xff, 0xff, 0xff];
const LURE: [u8; 3] = [0xff, 0xeb, 0x3b];
const BUMP: [u8; 3] = [0xff, 0x17, 0x44];
const HUD: [u8; 3] = [0xff, 0xff, 0xff];
const HUD_BACK: [u8; 3] = [0x10, 0x10, 0x10];
const BOX: [u8; 3] = [0x5d, 0x40, 0x37];

/// Surface colour at banking angle `theta` (rad): sand, darker where steeper.
fn surface_colour(theta: f64) -> Rgba {
    let steep = (theta.to_degrees() / 5.0).clamp(0.0, 1.0) as f32;
    let base = [0.86, 0.74, 0.55];
    let k = 1.0 - 0.35 * steep;
    [base[0] * k, base[1] * k, base[2] * k, 1.0]
}

/// The static part of every frame.
pub fn track_mesh(track: &Track, layout: &RaceLayout) -> Mesh {
    let mut m = Mesh::default();
    let line = track.line();
    let lap = track.lap();
    let width = track.width();
    // Surface strips, shaded by camber (bank angle = atan(camber)).
    let steps = (lap / 1.0).ceil() as usize;
    for i in 0..steps {
        let (s0, s1) = (i as f64 * lap / steps as f64, (i + 1) as f64 * lap / steps as f64);
        let p = |s: f64, n: f64| line.to_world(TrackCoord { s, n });
        let (c0, c1) = (
            surface_colour(track.camber_at(s0).atan()),
            surface_colour(track.camber_at(s1).atan()),
        );
        m.quad_shaded([p(s0, 0.0), p(s1, 0.0), p(s1, width), p(s0, width)], [c0, c1, c1, c0]);
        // The infield just inside the rail, so the rail stands out.
        m.quad(p(s0, -3.0), p(s1, -3.0), p(s1, 0.0), p(s0, 0.0), rgb(INFIELD, 1.0));
    }
    for (rail, colour, w) in [(RailKind::Inside, RAIL, 0.25), (RailKind::Fence, FENCE, 0.35)] {
        let pts: Vec<DVec2> = track
            .rails()
            .points()
            .iter()
            .filter(|p| p.rail == rail)
            .map(|p| p.position)
            .collect();
        let mut closed = pts.clone();
        closed.push(pts[0]);
        m.polyline(&closed, w, rgb(colour, 1.0));
    }
    // Distance marks every 50 m from the start line, and the finish post.
    let mut d = 50.0;
    while d < layout.distance {
        let s = layout.start_s + d;
        let a = line.to_world(TrackCoord { s, n: 0.0 });
        let b = line.to_world(TrackCoord { s, n: 0.8 });
        m.segment(a, b, 0.3, rgb(MARK, 0.9));
        d += 50.0;
    }
    let f0 = line.to_world(TrackCoord {
        s: layout.finish_s,
        n: -1.5,
    });
    let f1 = line.to_world(TrackCoord {
        s: layout.finish_s,
        n: width,
    });
    m.segment(f0, f1, 0.35, rgb([0xff, 0xff, 0xff], 1.0));
    m.ellipse(f0, DVec2::X, 0.6, 0.6, 16, rgb([0xd3, 0x2f, 0x2f], 1.0));
    m
}

/// Rug colours by box, parsed once.
#[derive(Debug, Clone)]
pub struct Rugs {
    rugs: Vec<(Rgba, Rgba, RugPattern, Rgba)>,
    /// Trail length, s.
    pub trail_seconds: f64,
}

impl Rugs {
    /// From a validated `[render]` section.
    pub fn new(spec: &RenderSpec) -> Self {
        let c = |s: &str| rgb(parse_colour(s).unwrap_or([255, 0, 255]), 1.0);
        Self {
            rugs: spec
                .rugs
                .iter()
                .map(|r| (c(&r.colour), c(&r.second), r.pattern, c(&r.number)))
                .collect(),
            trail_seconds: spec.trail_seconds,
        }
    }

    fn of(&self, box_number: usize) -> (Rgba, Rgba, RugPattern, Rgba) {
        self.rugs[(box_number.max(1) - 1) % self.rugs.len()]
    }
}

/// Body length and width of a drawn greyhound, m (about 1 m by 0.3 m).
const BODY: (f64, f64) = (1.0, 0.34);

/// Adds the moving part of a frame to `m`.
pub fn frame_mesh(m: &mut Mesh, state: &FrameState, layout: &RaceLayout, rugs: &Rugs, view: &View) {
    // Boxes, until they open at t = 0 (drawn on the opening frame only).
    if state.time <= 0.0 {
        for b in &layout.boxes {
            let dir = DVec2::from_angle(b.heading);
            m.ellipse(b.position - dir * 0.6, dir, 0.7, 0.36, 4, rgb(BOX, 1.0));
        }
    }
    // Trails, fading toward their old end.
    for (pose, trail) in state.runners.iter().zip(&state.trails) {
        let (colour, ..) = rugs.of(pose.box_number);
        let n = trail.len();
        for (i, pair) in trail.windows(2).enumerate() {
            let a = 0.6 * (i + 1) as f32 / n as f32;
            m.segment(pair[0], pair[1], 0.18, [colour[0], colour[1], colour[2], a]);
        }
    }
    // The lure.
    m.ellipse(state.lure, DVec2::X, 0.35, 0.35, 12, rgb(LURE, 1.0));
    // Runners: a body ellipse along the heading, rug on top, number.
    for pose in &state.runners {
        let (colour, second, pattern, number) = rugs.of(pose.box_number);
        let dir = DVec2::from_angle(pose.heading);
        let across = dir.perp();
        m.ellipse(
            pose.position,
            dir,
            0.5 * BODY.0,
            0.5 * BODY.1,
            16,
            [0.45, 0.33, 0.25, 1.0],
        );
        let (hl, hw) = (0.3, 0.15);
        let c = pose.position - dir * 0.05;
        let corner = |u: f64, w: f64| c + dir * u + across * w;
        match pattern {
            RugPattern::Solid => m.quad(
                corner(-hl, -hw),
                corner(hl, -hw),
                corner(hl, hw),
                corner(-hl, hw),
                colour,
            ),
            RugPattern::Checks | RugPattern::Hoops => {
                let (nu, nw) = if pattern == RugPattern::Checks { (4, 2) } else { (4, 1) };
                for i in 0..nu {
                    for j in 0..nw {
                        let u0 = -hl + 2.0 * hl * i as f64 / nu as f64;
                        let u1 = -hl + 2.0 * hl * (i + 1) as f64 / nu as f64;
                        let w0 = -hw + 2.0 * hw * j as f64 / nw as f64;
                        let w1 = -hw + 2.0 * hw * (j + 1) as f64 / nw as f64;
                        let col = if (i + j) % 2 == 0 { colour } else { second };
                        m.quad(corner(u0, w0), corner(u1, w0), corner(u1, w1), corner(u0, w1), col);
                    }
                }
            }
        }
        // The number, upright on screen, beside the dog.
        let text = pose.box_number.to_string();
        let cell = view.text_cell(0.67);
        let origin =
            pose.position + view.up() * (0.6 + 7.0 * cell) - view.right() * (0.5 * text_cells(&text) as f64 * cell);
        let w = text_cells(&text) as f64 * cell;
        let back0 = origin - view.right() * cell + view.up() * cell;
        let back = [
            back0,
            back0 + view.right() * (w + cell),
            back0 + view.right() * (w + cell) - view.up() * ((GLYPH.1 + 2) as f64 * cell),
            back0 - view.up() * ((GLYPH.1 + 2) as f64 * cell),
        ];
        m.quad(back[0], back[1], back[2], back[3], colour);
        draw_text(m, &text, origin, cell, view.right(), view.up(), number);
    }
    // Bump markers, fading over a second.
    for &(p, age) in &state.bumps {
        let a = (1.0 - age / 1.0).clamp(0.0, 1.0) as f32;
        m.ring(p, 0.9 + 0.6 * age, 0.15, 24, rgb(BUMP, a));
    }
    hud(m, state, view);
}

/// The heads-up overlay: race time, the leader's box and speed.
fn hud(m: &mut Mesh, state: &FrameState, view: &View) {
    let leader = state.runners.iter().fold(None::<&RunnerPose>, |best, r| match best {
        Some(b) if b.distance >= r.distance => Some(b),
        _ => Some(r),
    });
    let mut text = format!("T {:6.2} S", state.time.max(0.0));
    if let Some(l) = leader {
        text.push_str(&format!("   LEADER {}  {:4.1} M/S", l.box_number, l.speed));
    }
    if !state.bumps.is_empty() {
        text.push_str("   BUMP");
    }
    let cell = view.text_cell(1.0);
    let origin = view.top_left() + view.right() * (4.0 * cell) - view.up() * (4.0 * cell);
    let w = (text_cells(&text) + 2) as f64 * cell;
    let h = (GLYPH.1 + 2) as f64 * cell;
    let b0 = origin - view.right() * cell + view.up() * cell;
    m.quad(
        b0,
        b0 + view.right() * w,
        b0 + view.right() * w - view.up() * h,
        b0 - view.up() * h,
        rgb(HUD_BACK, 0.7),
    );
    draw_text(m, &text, origin, cell, view.right(), view.up(), rgb(HUD, 1.0));
}

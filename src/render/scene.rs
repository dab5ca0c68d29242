//! What a frame shows, as triangles: the static track (surface shaded by
//! camber, rail, fence, finish post, 50 m marks) built once, and per frame
//! the boxes (until they open), the lure, the runners with their rugs,
//! numbers and trails (a fallen runner greyed), the congestion marks
//! ([`super::marks`]) and the heads-up text.

use super::camera::View;
use super::font::{GLYPH, draw_text, text_cells};
use super::marks::{EventMark, draw_mark};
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
    /// Whether each runner has fallen, box order (drawn greyed from its
    /// fall on; missing entries: not fallen).
    pub fallen: Vec<bool>,
    /// Congestion events to mark (every kind), oldest first.
    pub marks: Vec<EventMark>,
}

/// Track-side colours.
const INFIELD: [u8; 3] = [0x3b, 0x6e, 0x3a];
const RAIL: [u8; 3] = [0xf2, 0xf2, 0xf2];
const FENCE: [u8; 3] = [0x9e, 0x9e, 0x9e];
const MARK: [u8; 3] = [0xff, 0xff, 0xff];
const LURE: [u8; 3] = [0xff, 0xeb, 0x3b];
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

/// `c` as a fallen runner's: mostly grey (its own lightness, a little of
/// its hue left so the rug can still be told) and part transparent, so
/// the field's runners stand out against it.
fn greyed(c: Rgba) -> Rgba {
    let l = 0.3 * c[0] + 0.59 * c[1] + 0.11 * c[2];
    let g = |v: f32| 0.8 * (0.35 + 0.4 * l) + 0.2 * v;
    [g(c[0]), g(c[1]), g(c[2]), 0.75 * c[3]]
}

/// The body's colour (brown).
const DOG: Rgba = [0.45, 0.33, 0.25, 1.0];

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
    // Runners: a body ellipse along the heading, rug on top, number; a
    // fallen runner all greyed (drawn first, under the field).
    let fallen = |i: usize| state.fallen.get(i).copied().unwrap_or(false);
    let order = (0..state.runners.len())
        .filter(|&i| fallen(i))
        .chain((0..state.runners.len()).filter(|&i| !fallen(i)));
    for i in order {
        let pose = &state.runners[i];
        let tone = |c: Rgba| if fallen(i) { greyed(c) } else { c };
        let (colour, second, pattern, number) = rugs.of(pose.box_number);
        let (colour, second, number) = (tone(colour), tone(second), tone(number));
        let dir = DVec2::from_angle(pose.heading);
        let across = dir.perp();
        m.ellipse(pose.position, dir, 0.5 * BODY.0, 0.5 * BODY.1, 16, tone(DOG));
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
    // Congestion marks over the runners, so a mark is never hidden.
    for mark in &state.marks {
        draw_mark(m, mark, view);
    }
    hud(m, state, view);
}

/// The heads-up overlay: race time, the leader's box and speed, and the
/// kind of the newest event marked.
fn hud(m: &mut Mesh, state: &FrameState, view: &View) {
    // A fallen runner leads no one, however far it got.
    let running = state
        .runners
        .iter()
        .enumerate()
        .filter(|(i, _)| !state.fallen.get(*i).copied().unwrap_or(false));
    let leader = running.fold(None::<&RunnerPose>, |best, (_, r)| match best {
        Some(b) if b.distance >= r.distance => Some(b),
        _ => Some(r),
    });
    let mut text = format!("T {:6.2} S", state.time.max(0.0));
    if let Some(l) = leader {
        text.push_str(&format!("   LEADER {}  {:4.1} M/S", l.box_number, l.speed));
    }
    if let Some(newest) = state.marks.iter().min_by(|a, b| a.age.total_cmp(&b.age)) {
        text.push_str("   ");
        text.push_str(&newest.kind.name().to_uppercase());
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

#[cfg(test)]
mod tests {
    use super::super::marks::event_colour;
    use super::super::mesh::Vertex;
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
    use crate::sim::components::EventKind;

    /// The moving part of a frame of two runners side by side, box 2
    /// `fallen`, with one mark of `kind` between them.
    fn frame(fallen: bool, kind: EventKind) -> (Mesh, Rugs) {
        let scenario = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).unwrap();
        let track = Track::new(&scenario.track);
        let layout = RaceLayout::new(&track, scenario.race.distance, &scenario.boxes, &scenario.lure);
        let pose = |box_number: usize, y: f64| RunnerPose {
            box_number,
            position: DVec2::new(0.0, y),
            heading: 0.0,
            speed: if box_number == 2 && fallen { 0.0 } else { 18.0 },
            distance: 100.0 + y,
        };
        let state = FrameState {
            time: 5.0,
            runners: vec![pose(1, 0.0), pose(2, 3.0)],
            lure: DVec2::new(20.0, 0.0),
            trails: vec![Vec::new(), Vec::new()],
            fallen: vec![false, fallen],
            marks: vec![EventMark {
                kind,
                position: DVec2::new(0.0, 1.5),
                age: 0.3,
            }],
        };
        let rugs = Rugs::new(&scenario.render);
        let view = View {
            centre: DVec2::ZERO,
            half_extent: DVec2::new(30.0, 17.0),
            pixels: (640, 360),
        };
        let mut m = Mesh::default();
        frame_mesh(&mut m, &state, &layout, &rugs, &view);
        (m, rugs)
    }

    fn has(m: &Mesh, c: Rgba) -> bool {
        m.vertices.iter().any(|v| v.colour == c)
    }

    #[test]
    fn a_fallen_runner_is_greyed_and_its_mark_drawn() {
        let (m, rugs) = frame(false, EventKind::Bump);
        let (rug2, ..) = rugs.of(2);
        assert!(has(&m, rug2) && has(&m, DOG), "a runner in its rug");
        let (m, _) = frame(true, EventKind::Fall);
        // Box 2's rug is gone, a grey one drawn in its place; box 1 keeps its own.
        assert!(!has(&m, rug2) && has(&m, greyed(rug2)));
        assert!(has(&m, rugs.of(1).0) && has(&m, DOG) && has(&m, greyed(DOG)));
        let g = greyed(rug2);
        assert!((g[0] - g[1]).abs() < 0.25 && (g[1] - g[2]).abs() < 0.25 && g[3] < 1.0);
        // The fall's cross at the event, in its colour, faded a little at 0.3 s.
        let cross = rgb(event_colour(EventKind::Fall), 1.0);
        let at = |v: &Vertex| DVec2::new(f64::from(v.position[0]), f64::from(v.position[1]));
        let marked: Vec<_> = m
            .vertices
            .iter()
            .filter(|v| v.colour[..3] == cross[..3] && at(v).distance(DVec2::new(0.0, 1.5)) < 2.0)
            .collect();
        assert_eq!(marked.len(), 12, "two strokes");
        assert!(marked.iter().all(|v| v.colour[3] > 0.9 && v.colour[3] < 1.0));
    }
}

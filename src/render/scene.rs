//! What a frame shows, as triangles: the static track (surface shaded by
//! camber, rail, fence, finish post, 50 m marks) built once, and per frame
//! the boxes (until they open), the lure, each runner as a body along its
//! heading in its rug (a fallen runner greyed) with its trail, the
//! congestion marks ([`super::marks`]), the runners' number tags and the
//! incidents' labels ([`super::labels`]), and the broadcast panels
//! ([`super::overlay`]: heads-up line, running-order board, the moving
//! cameras' map).

use super::camera::CameraKind;
use super::frame_state::{FrameState, Rugs};
use super::labels::{Placer, PxRect, quiet_tag, tag};
use super::marks::{EventMark, draw_mark, opacity};
use super::mesh::{Mesh, Rgba, rgb};
use super::overlay::{MiniTrack, board, heads_up, minimap};
use super::text::Atlas;
use super::view::View;
use crate::scenario::{RenderSpec, RugPattern};
use crate::track::{RaceLayout, RailKind, Track, TrackCoord};
use glam::DVec2;

/// What every frame of one replay shares: the race's layout, the rugs,
/// the text atlas, the map (moving cameras) and where the board goes.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Start, finish and boxes.
    pub layout: RaceLayout,
    /// Rug colours.
    pub rugs: Rugs,
    /// The text's glyphs.
    pub atlas: Atlas,
    /// The track's map, drawn by the moving cameras.
    pub minimap: Option<MiniTrack>,
    /// The board centred (the overview's infield) or in the corner.
    pub board_centred: bool,
    /// The distance marks every 50 m from the start line: the world point
    /// just inside the rail their number is drawn by, and the number
    /// (`"150 m"`).
    pub distance_marks: Vec<(DVec2, String)>,
}

impl Scene {
    /// For frames `frame_height` px high of `track` through `camera`.
    pub fn new(track: &Track, layout: RaceLayout, render: &RenderSpec, frame_height: u32, camera: CameraKind) -> Self {
        let overview = camera == CameraKind::Overview;
        let distance_marks = distance_marks(track, &layout);
        Self {
            layout,
            rugs: Rugs::new(render),
            atlas: Atlas::new(frame_height),
            minimap: (!overview).then(|| MiniTrack::new(track)),
            board_centred: overview,
            distance_marks,
        }
    }
}

/// Every 50 m from the start line short of the finish: the running-line
/// distance from the start (m), the mark's point 1 m inside the rail (over
/// the infield) and its number.
fn distance_marks(track: &Track, layout: &RaceLayout) -> Vec<(DVec2, String)> {
    let line = track.line();
    (1..)
        .map(|k| 50.0 * f64::from(k))
        .take_while(|&d| d < layout.distance)
        .map(|d| {
            let at = line.to_world(TrackCoord {
                s: layout.start_s + d,
                n: -1.0,
            });
            (at, format!("{d:.0} m"))
        })
        .collect()
}

/// Track-side colours.
const INFIELD: [u8; 3] = [0x3b, 0x6e, 0x3a];
const RAIL: [u8; 3] = [0xf2, 0xf2, 0xf2];
const FENCE: [u8; 3] = [0x9e, 0x9e, 0x9e];
const MARK: [u8; 3] = [0xff, 0xff, 0xff];
const LURE: [u8; 3] = [0xff, 0xeb, 0x3b];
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
pub fn frame_mesh(m: &mut Mesh, state: &FrameState, scene: &Scene, view: &View) {
    let (layout, rugs, atlas) = (&scene.layout, &scene.rugs, &scene.atlas);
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
    // Runners: a body ellipse along the heading, rug on top; a
    // fallen runner all greyed (drawn first, under the field).
    let fallen = |i: usize| state.fallen.get(i).copied().unwrap_or(false);
    let order = (0..state.runners.len())
        .filter(|&i| fallen(i))
        .chain((0..state.runners.len()).filter(|&i| !fallen(i)));
    for i in order {
        let pose = &state.runners[i];
        let tone = |c: Rgba| if fallen(i) { greyed(c) } else { c };
        let (colour, second, pattern, _) = rugs.of(pose.box_number);
        let (colour, second) = (tone(colour), tone(second));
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
    }
    // Congestion marks over the runners, so a mark is never hidden.
    for mark in &state.marks {
        draw_mark(m, mark, view);
    }
    // The panels (on top of everything, so drawn last: into their own
    // mesh first, for their places).
    let mut panels = Mesh::default();
    let mut rects = vec![
        heads_up(&mut panels, view, atlas, state),
        board(&mut panels, view, atlas, rugs, state, scene.board_centred),
    ];
    if let Some(map) = &scene.minimap {
        rects.push(minimap(&mut panels, view, map, rugs, state));
    }
    labels(m, state, scene, view, &rects);
    m.vertices.extend(panels.vertices);
}

/// The runners' number tags (the leader's placed first) and the
/// incidents' labels (the newest first), clear of each other, of the
/// runners' bodies and of the panels.
fn labels(m: &mut Mesh, state: &FrameState, scene: &Scene, view: &View, panels: &[PxRect]) {
    let mut placer = Placer::new(view.frame_px(), panels);
    let body = DVec2::splat(BODY.0 / view.pixel_size());
    for pose in &state.runners {
        placer.block(PxRect::centred(view.px_of_world(pose.position), body));
    }
    let fallen = |b: usize| {
        state
            .runners
            .iter()
            .position(|r| r.box_number == b)
            .and_then(|i| state.fallen.get(i).copied())
            .unwrap_or(false)
    };
    for row in &state.board.rows {
        let Some(pose) = state.runners.iter().find(|r| r.box_number == row.box_number) else {
            continue;
        };
        let (colour, _, _, number) = scene.rugs.of(pose.box_number);
        let (back, ink) = if fallen(pose.box_number) {
            (greyed(colour), greyed(number))
        } else {
            (colour, number)
        };
        let anchor = view.px_of_world(pose.position);
        tag(
            m,
            view,
            &scene.atlas,
            &mut placer,
            anchor,
            &pose.box_number.to_string(),
            back,
            ink,
        );
    }
    let mut newest: Vec<&EventMark> = state.marks.iter().collect();
    newest.sort_by(|a, b| a.age.total_cmp(&b.age));
    for mark in newest {
        let a = opacity(mark.age);
        let c = rgb(super::marks::event_colour(mark.kind), a);
        let anchor = view.px_of_world(mark.position);
        tag(
            m,
            view,
            &scene.atlas,
            &mut placer,
            anchor,
            &mark.label(),
            c,
            [1.0, 1.0, 1.0, a],
        );
    }
    // The distance marks' numbers last: only where nothing else is.
    for (at, text) in &scene.distance_marks {
        let anchor = view.px_of_world(*at);
        let frame = view.frame_px();
        if anchor.x >= 0.0 && anchor.y >= 0.0 && anchor.x <= frame.x && anchor.y <= frame.y {
            quiet_tag(m, view, &scene.atlas, &mut placer, anchor, text);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::marks::event_colour;
    use super::super::pose::RunnerPose;
    use super::super::standings::Board;
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
    use crate::sim::components::EventKind;

    #[test]
    fn every_50_m_mark_short_of_the_finish_carries_its_number() {
        let scenario = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).unwrap();
        let track = Track::new(&scenario.track);
        let layout = RaceLayout::new(&track, scenario.race.distance, &scenario.boxes, &scenario.lure);
        let marks = distance_marks(&track, &layout);
        let names: Vec<&str> = marks.iter().map(|m| m.1.as_str()).collect();
        assert_eq!(
            names,
            [
                "50 m", "100 m", "150 m", "200 m", "250 m", "300 m", "350 m", "400 m", "450 m", "500 m"
            ]
        );
        // Each 1 m over the infield from the rail at its distance.
        for (k, (at, _)) in marks.iter().enumerate() {
            let c = track.to_track(*at).expect("on the plan");
            assert!((c.n + 1.0).abs() < 1e-6, "{c:?}");
            let d = (c.s - layout.start_s).rem_euclid(track.lap());
            let want = (50.0 * (k + 1) as f64).rem_euclid(track.lap());
            assert!((d - want).abs() < 1e-6, "mark {k}: {d} vs {want}");
        }
    }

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
                boxes: (2, None),
            }],
            board: Board::default(),
        };
        let scene = Scene::new(&track, layout, &scenario.render, 360, CameraKind::Overview);
        let mut m = Mesh::default();
        frame_mesh(&mut m, &state, &scene, &view());
        (m, scene.rugs)
    }

    fn view() -> View {
        View {
            centre: DVec2::ZERO,
            half_extent: DVec2::new(30.0, 17.0),
            pixels: (640, 360),
        }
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
        // The fall's cross at the event, in its colour, faded a little at
        // 0.3 s: every vertex of the mark is in the frame.
        let mark = EventMark {
            kind: EventKind::Fall,
            position: DVec2::new(0.0, 1.5),
            age: 0.3,
            boxes: (2, None),
        };
        let mut alone = Mesh::default();
        draw_mark(&mut alone, &mark, &view());
        let cross = rgb(event_colour(EventKind::Fall), 1.0);
        assert_eq!(alone.vertices.len(), 12, "two strokes");
        assert!(
            alone
                .vertices
                .iter()
                .all(|v| m.vertices.contains(v) && v.colour[..3] == cross[..3])
        );
        let marked = &alone.vertices;
        assert!(marked.iter().all(|v| v.colour[3] > 0.9 && v.colour[3] < 1.0));
    }
}

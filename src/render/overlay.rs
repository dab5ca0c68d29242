//! The broadcast panels drawn over a frame, in screen pixels: the heads-up
//! line (race time, distance to go, the leader and its speed), the
//! running-order board (place, rug, number, margin to the leader in
//! lengths, the finish times, the splits) and, for the moving cameras, a
//! small map of the whole track with every runner on it and the view's
//! outline. Each returns its rectangle, so labels keep clear of it.

use super::frame_state::{FrameState, Rugs};
use super::labels::PxRect;
use super::mesh::{Mesh, Rgba, rgb};
use super::standings::RowStatus;
use super::text::{Atlas, TextSize};
use super::view::View;
use crate::scenario::RugPattern;
use crate::track::{RailKind, Track};
use glam::DVec2;

/// Panel backing, translucent near-black.
const PANEL: Rgba = [0.06, 0.06, 0.07, 0.72];
/// Panel text.
const INK: Rgba = [1.0, 1.0, 1.0, 1.0];
/// Quieter panel text (headings, units).
const DIM: Rgba = [0.78, 0.80, 0.82, 1.0];

/// Pixels per 720 px of frame height: every panel scales with it.
fn scale(view: &View) -> f64 {
    view.frame_px().y / 720.0
}

/// Inner margin of the panels, px, in a frame `frame_height` px high.
fn panel_pad(frame_height: f64) -> f64 {
    (8.0 * frame_height / 720.0).round().max(2.0)
}

/// Where the heads-up line's race clock starts (its pen on the baseline,
/// px from the top-left) in a frame `frame_height` px high.
pub fn clock_pen(frame_height: u32, atlas: &Atlas) -> DVec2 {
    let pad = panel_pad(f64::from(frame_height));
    DVec2::new(2.0 * pad, 2.0 * pad + atlas.ascent(TextSize::Title))
}

/// The heads-up line in the top-left corner.
pub fn heads_up(m: &mut Mesh, view: &View, atlas: &Atlas, state: &FrameState) -> PxRect {
    let k = scale(view);
    let pad = panel_pad(view.frame_px().y);
    let clock = format!("{:.2} s", state.time.max(0.0));
    let board = &state.board;
    let mut rest = format!("{:.0} m to go", board.to_go);
    if let Some((b, speed)) = board.leader {
        rest.push_str(&format!("   Leader {b} · {speed:.1} m/s"));
    }
    let gap = (14.0 * k).round();
    let w = atlas.width(TextSize::Title, &clock) + gap + atlas.width(TextSize::Body, &rest);
    let h = atlas.line_height(TextSize::Title);
    let rect = PxRect {
        lo: DVec2::splat(pad),
        hi: DVec2::new(3.0 * pad + w, 2.0 * pad + h),
    };
    rect.fill(m, view, PANEL);
    let pen = clock_pen(view.pixels.1, atlas);
    atlas.draw(m, view, &clock, pen, TextSize::Title, INK);
    let (x, baseline) = (pen.x, pen.y);
    let x = x + atlas.width(TextSize::Title, &clock) + gap;
    atlas.draw(m, view, &rest, DVec2::new(x, baseline), TextSize::Body, DIM);
    rect
}

/// A margin as a result reads: the winner's time, lengths behind, or
/// `fell`.
fn margin_text(place: usize, margin: f64, status: RowStatus) -> String {
    match status {
        RowStatus::Fell => "fell".into(),
        RowStatus::Finished(t) if place == 0 => format!("{t:.2} s"),
        _ if place == 0 => String::new(),
        _ if margin >= 9.95 => format!("{margin:.0} L"),
        _ => format!("{margin:.1} L"),
    }
}

/// The running-order board: centred in the frame (the overview's infield)
/// when `centred`, else in the top-right corner.
pub fn board(m: &mut Mesh, view: &View, atlas: &Atlas, rugs: &Rugs, state: &FrameState, centred: bool) -> PxRect {
    let k = scale(view);
    let pad = panel_pad(view.frame_px().y);
    let row_h = (atlas.line_height(TextSize::Body) + 4.0 * k).round();
    let head_h = atlas.line_height(TextSize::Label) + pad;
    let place_w = atlas.width(TextSize::Body, "8th") + 6.0 * k;
    let swatch = DVec2::new((28.0 * k).round(), row_h - (4.0 * k).round().max(1.0));
    let margin_w = atlas.width(TextSize::Body, "30.00 s");
    let board = &state.board;
    let splits: Vec<String> = board
        .splits
        .iter()
        .map(|s| format!("{}  {:.2} s  ({})", s.name, s.time, s.box_number))
        .collect();
    let splits_w = splits
        .iter()
        .map(|s| atlas.width(TextSize::Label, s))
        .fold(0.0, f64::max);
    let w = (place_w + swatch.x + 10.0 * k + margin_w)
        .max(splits_w)
        .max(atlas.width(TextSize::Label, "Running order"))
        + 2.0 * pad;
    let lines = board.rows.len() as f64 * row_h + splits.len() as f64 * atlas.line_height(TextSize::Label);
    let h = head_h + lines + 2.0 * pad;
    let frame = view.frame_px();
    let lo = if centred {
        (0.5 * (frame - DVec2::new(w, h))).round()
    } else {
        DVec2::new(frame.x - w - pad, pad)
    };
    let rect = PxRect {
        lo,
        hi: lo + DVec2::new(w, h),
    };
    rect.fill(m, view, PANEL);
    let x0 = lo.x + pad;
    let mut y = lo.y + pad;
    atlas.draw(
        m,
        view,
        "Running order",
        DVec2::new(x0, y + atlas.ascent(TextSize::Label)),
        TextSize::Label,
        DIM,
    );
    y += head_h;
    let ordinal = [
        "1st", "2nd", "3rd", "4th", "5th", "6th", "7th", "8th", "9th", "10th", "11th", "12th",
    ];
    for (place, row) in board.rows.iter().enumerate() {
        let baseline = y + 0.5 * (row_h - atlas.line_height(TextSize::Body)) + atlas.ascent(TextSize::Body);
        let ink = if row.status == RowStatus::Fell { DIM } else { INK };
        let name = ordinal.get(place).copied().unwrap_or("");
        atlas.draw(m, view, name, DVec2::new(x0, baseline), TextSize::Body, ink);
        let s_lo = DVec2::new(x0 + place_w, y + 0.5 * (row_h - swatch.y));
        rug_swatch(m, view, atlas, rugs, row.box_number, (s_lo, swatch), baseline);
        let margin = margin_text(place, row.margin, row.status);
        let mx = rect.hi.x - pad - atlas.width(TextSize::Body, &margin);
        atlas.draw(m, view, &margin, DVec2::new(mx, baseline), TextSize::Body, ink);
        y += row_h;
    }
    for split in &splits {
        y += atlas.line_height(TextSize::Label);
        atlas.draw(m, view, split, DVec2::new(x0, y - 2.0 * k), TextSize::Label, DIM);
    }
    rect
}

/// The rug swatch for `box_number` at `lo`, `size` px: its colour (the
/// second in a band for a patterned one) and the number in the rug's
/// number colour on the text `baseline`.
fn rug_swatch(
    m: &mut Mesh,
    view: &View,
    atlas: &Atlas,
    rugs: &Rugs,
    box_number: usize,
    (lo, size): (DVec2, DVec2),
    baseline: f64,
) {
    let (colour, second, pattern, number) = rugs.of(box_number);
    let sw = PxRect { lo, hi: lo + size };
    sw.fill(m, view, colour);
    if pattern != RugPattern::Solid {
        let band = PxRect {
            lo: DVec2::new(sw.lo.x, sw.lo.y + 0.62 * size.y),
            hi: sw.hi,
        };
        band.fill(m, view, second);
    }
    let text = box_number.to_string();
    let tx = sw.lo.x + 0.5 * (size.x - atlas.width(TextSize::Body, &text));
    atlas.draw(m, view, &text, DVec2::new(tx, baseline), TextSize::Body, number);
}

/// The whole track reduced to its rail and fence outlines, for the map.
#[derive(Debug, Clone)]
pub struct MiniTrack {
    rail: Vec<DVec2>,
    fence: Vec<DVec2>,
    lo: DVec2,
    hi: DVec2,
}

impl MiniTrack {
    /// The rail and fence of `track`, every ~4 m.
    pub fn new(track: &Track) -> Self {
        let pick = |kind: RailKind| {
            let pts: Vec<DVec2> = track
                .rails()
                .points()
                .iter()
                .filter(|p| p.rail == kind)
                .map(|p| p.position)
                .collect();
            let step = (pts.len() / 150).max(1);
            let mut out: Vec<DVec2> = pts.iter().step_by(step).copied().collect();
            out.extend(pts.first());
            out
        };
        let (lo, hi) = track.rails().bounds();
        Self {
            rail: pick(RailKind::Inside),
            fence: pick(RailKind::Fence),
            lo,
            hi,
        }
    }
}

/// The map in the bottom-right corner: 24 % of the frame's width.
pub fn minimap(m: &mut Mesh, view: &View, map: &MiniTrack, rugs: &Rugs, state: &FrameState) -> PxRect {
    let k = scale(view);
    let pad = panel_pad(view.frame_px().y);
    let frame = view.frame_px();
    let span = map.hi - map.lo;
    let w = (0.24 * frame.x).round();
    let px_per_m = (w - 2.0 * pad) / span.x;
    let h = (span.y * px_per_m + 2.0 * pad).round();
    let rect = PxRect {
        lo: frame - DVec2::new(w + pad, h + pad),
        hi: frame - DVec2::splat(pad),
    };
    rect.fill(m, view, PANEL);
    // World (m) to the map's pixels, north up.
    let map_px = |p: DVec2| {
        DVec2::new(
            rect.lo.x + pad + (p.x - map.lo.x) * px_per_m,
            rect.hi.y - pad - (p.y - map.lo.y) * px_per_m,
        )
    };
    let at = |p: DVec2| view.world_of_px(map_px(p));
    let stroke = (1.5 * k).max(1.0) * view.pixel_size();
    for (line, colour) in [(&map.fence, [0.62, 0.62, 0.62, 1.0]), (&map.rail, INK)] {
        let pts: Vec<DVec2> = line.iter().map(|&p| at(p)).collect();
        m.polyline(&pts, stroke, colour);
    }
    // The part of the track the frame shows, kept inside the map's panel
    // where the view reaches past the track's bounds.
    let (a, b) = (view.centre - view.half_extent, view.centre + view.half_extent);
    let inside = |p: DVec2| view.world_of_px(map_px(p).clamp(rect.lo, rect.hi));
    let corners = [a, DVec2::new(b.x, a.y), b, DVec2::new(a.x, b.y), a].map(inside);
    m.polyline(&corners, stroke, rgb([0xff, 0xeb, 0x3b], 0.9));
    let r = (3.5 * k).max(1.5) * view.pixel_size();
    for (i, pose) in state.runners.iter().enumerate() {
        let (colour, ..) = rugs.of(pose.box_number);
        let fell = state.fallen.get(i).copied().unwrap_or(false);
        let c = at(pose.position);
        m.ellipse(
            c,
            DVec2::X,
            r * 1.35,
            r * 1.35,
            10,
            [0.0, 0.0, 0.0, if fell { 0.4 } else { 0.9 }],
        );
        m.ellipse(c, DVec2::X, r, r, 10, if fell { [0.5, 0.5, 0.5, 0.8] } else { colour });
    }
    rect
}

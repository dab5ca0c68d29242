//! Labels that do not overlap: each runner's number tag in its rug colour
//! and each incident's short label ("Bump 2–5"), placed in screen pixels
//! beside what they name, on the first free spot of rings of candidates
//! round it (above first), clear of the labels already placed and of the
//! board's and heads-up panels. A label moved off its first ring keeps a
//! thin leader line to what it names.

use super::mesh::{Mesh, Rgba};
use super::text::{Atlas, TextSize};
use super::view::View;
use glam::DVec2;

/// A screen rectangle, px (x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PxRect {
    /// Top-left, px.
    pub lo: DVec2,
    /// Bottom-right, px.
    pub hi: DVec2,
}

impl PxRect {
    /// The rectangle of `size` px centred on `centre`.
    pub fn centred(centre: DVec2, size: DVec2) -> Self {
        Self {
            lo: centre - 0.5 * size,
            hi: centre + 0.5 * size,
        }
    }

    /// Area shared with `other`, px².
    pub fn overlap(&self, other: &PxRect) -> f64 {
        let lo = self.lo.max(other.lo);
        let hi = self.hi.min(other.hi);
        let d = (hi - lo).max(DVec2::ZERO);
        d.x * d.y
    }

    /// Area outside the frame of `frame` px, px².
    fn outside(&self, frame: DVec2) -> f64 {
        let area = (self.hi - self.lo).x * (self.hi - self.lo).y;
        area - self.overlap(&PxRect {
            lo: DVec2::ZERO,
            hi: frame,
        })
    }

    /// Fills the rectangle in `colour`.
    pub fn fill(&self, m: &mut Mesh, view: &View, colour: Rgba) {
        let (a, b) = (view.world_of_px(self.lo), view.world_of_px(self.hi));
        m.quad(a, DVec2::new(b.x, a.y), b, DVec2::new(a.x, b.y), colour);
    }
}

/// Directions tried round a point, in order: above first (a viewer reads
/// a label over what it names), then the sides, then below.
const DIRECTIONS: [(f64, f64); 8] = [
    (0.0, -1.0),
    (1.0, -1.0),
    (-1.0, -1.0),
    (1.0, 0.0),
    (-1.0, 0.0),
    (0.0, 1.0),
    (1.0, 1.0),
    (-1.0, 1.0),
];

/// Rings of candidates, each `gap` px farther out.
const RINGS: usize = 4;

/// The labels of one frame, placed one after another.
#[derive(Debug, Clone, Default)]
pub struct Placer {
    /// Labels placed and panels to keep clear of, px.
    taken: Vec<PxRect>,
    frame: DVec2,
}

impl Placer {
    /// For a frame of `frame` px with `panels` kept clear.
    pub fn new(frame: DVec2, panels: &[PxRect]) -> Self {
        Self {
            taken: panels.to_vec(),
            frame,
        }
    }

    /// Also keeps `rect` clear (a runner's body, say) without it counting
    /// as a label.
    pub fn block(&mut self, rect: PxRect) {
        self.taken.push(rect);
    }

    /// Places a label of `size` px next to `anchor` (px), `gap` px from it
    /// on the first ring; returns where, and whether it left the first
    /// ring (then it needs a leader line). The spot overlapping least is
    /// taken when none is free.
    pub fn place(&mut self, anchor: DVec2, size: DVec2, gap: f64) -> (PxRect, bool) {
        let mut best: Option<(f64, PxRect, bool)> = None;
        'rings: for ring in 0..RINGS {
            for (dx, dy) in DIRECTIONS {
                let reach = gap * (ring + 1) as f64;
                let centre = anchor + DVec2::new(dx * (reach + 0.5 * size.x), dy * (reach + 0.5 * size.y));
                let rect = PxRect::centred(centre, size);
                let cost = self.taken.iter().map(|t| rect.overlap(t)).sum::<f64>() + 4.0 * rect.outside(self.frame);
                if best.is_none_or(|(c, ..)| cost < c) {
                    best = Some((cost, rect, ring > 0));
                }
                if cost == 0.0 {
                    break 'rings;
                }
            }
        }
        let (_, rect, far) = best.expect("at least one candidate");
        self.taken.push(rect);
        (rect, far)
    }
}

impl Placer {
    /// Places a label of `size` px next to `anchor` (px) only where it
    /// overlaps nothing taken and lies wholly in the frame (a label that
    /// may be left out: a distance mark's number); `None` otherwise.
    pub fn place_free(&mut self, anchor: DVec2, size: DVec2, gap: f64) -> Option<PxRect> {
        for ring in 0..RINGS {
            for (dx, dy) in DIRECTIONS {
                let reach = gap * (ring + 1) as f64;
                let centre = anchor + DVec2::new(dx * (reach + 0.5 * size.x), dy * (reach + 0.5 * size.y));
                let rect = PxRect::centred(centre, size);
                if rect.outside(self.frame) == 0.0 && self.taken.iter().all(|t| rect.overlap(t) == 0.0) {
                    self.taken.push(rect);
                    return Some(rect);
                }
            }
        }
        None
    }
}

/// The size (px) of a label of `text` with `pad` px round it.
fn label_size(atlas: &Atlas, text: &str, pad: f64) -> DVec2 {
    DVec2::new(
        atlas.width(TextSize::Label, text) + 2.0 * pad,
        atlas.line_height(TextSize::Label) + pad,
    )
}

/// Fills `rect` with `back` and writes `text` in `ink` inside it, `pad` px in.
#[allow(clippy::too_many_arguments)]
fn fill_label(m: &mut Mesh, view: &View, atlas: &Atlas, rect: PxRect, pad: f64, text: &str, back: Rgba, ink: Rgba) {
    rect.fill(m, view, back);
    let baseline = rect.lo.y + 0.5 * pad + atlas.ascent(TextSize::Label);
    atlas.draw(
        m,
        view,
        text,
        DVec2::new(rect.lo.x + pad, baseline),
        TextSize::Label,
        ink,
    );
}

/// Draws `text` (small, on a translucent dark back) beside `anchor` (px)
/// where there is room for it, else not at all: the distance marks'
/// numbers give way to the runners' tags and the incidents' labels.
pub fn quiet_tag(m: &mut Mesh, view: &View, atlas: &Atlas, placer: &mut Placer, anchor: DVec2, text: &str) {
    let k = view.frame_px().y / 720.0;
    let pad = (2.0 * k).round().max(1.0);
    let size = label_size(atlas, text, pad);
    if let Some(rect) = placer.place_free(anchor, size, (3.0 * k).max(2.0)) {
        fill_label(
            m,
            view,
            atlas,
            rect,
            pad,
            text,
            [0.0, 0.0, 0.0, 0.45],
            [1.0, 1.0, 1.0, 0.9],
        );
    }
}

/// Draws a tag: `text` on a `back` rectangle placed by `placer` beside
/// `anchor` (px), a leader line from `anchor` when it had to move out.
#[allow(clippy::too_many_arguments)]
pub fn tag(
    m: &mut Mesh,
    view: &View,
    atlas: &Atlas,
    placer: &mut Placer,
    anchor: DVec2,
    text: &str,
    back: Rgba,
    ink: Rgba,
) {
    let k = view.frame_px().y / 720.0;
    let pad = (3.0 * k).round().max(1.0);
    let (rect, far) = placer.place(anchor, label_size(atlas, text, pad), (5.0 * k).max(2.0));
    if far {
        // To the tag's nearest point.
        let to = anchor.clamp(rect.lo, rect.hi);
        m.segment(
            view.world_of_px(anchor),
            view.world_of_px(to),
            (1.0 * k).max(1.0) * view.pixel_size(),
            [back[0], back[1], back[2], 0.8 * back[3]],
        );
    }
    fill_label(m, view, atlas, rect, pad, text, back, ink);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_that_may_be_left_out_is_placed_only_where_nothing_is() {
        let frame = DVec2::new(1280.0, 720.0);
        let size = DVec2::new(40.0, 14.0);
        // Free: placed on the first ring, clear of the anchor's block.
        let mut free = Placer::new(frame, &[]);
        free.block(PxRect::centred(DVec2::new(600.0, 300.0), DVec2::splat(10.0)));
        let rect = free
            .place_free(DVec2::new(600.0, 300.0), size, 3.0)
            .expect("room for it");
        assert!(rect.overlap(&PxRect::centred(DVec2::new(600.0, 300.0), DVec2::splat(10.0))) == 0.0);
        // Everything round the anchor taken: left out, nothing added.
        let all = PxRect::centred(DVec2::new(600.0, 300.0), DVec2::splat(400.0));
        let mut full = Placer::new(frame, &[all]);
        assert_eq!(full.place_free(DVec2::new(600.0, 300.0), size, 3.0), None);
        assert_eq!(full.taken.len(), 1);
        // At the frame's edge only the spots inside it count.
        let mut edge = Placer::new(frame, &[]);
        let r = edge.place_free(DVec2::new(1279.0, 719.0), size, 3.0).expect("inside");
        assert!(r.hi.x <= frame.x && r.hi.y <= frame.y && r.lo.x >= 0.0);
    }

    #[test]
    fn labels_of_a_bunched_field_never_overlap() {
        // Eight runners within 6 px of each other, a panel in the corner.
        let panel = PxRect {
            lo: DVec2::ZERO,
            hi: DVec2::new(200.0, 60.0),
        };
        let mut placer = Placer::new(DVec2::new(640.0, 360.0), &[panel]);
        let size = DVec2::new(18.0, 14.0);
        let placed: Vec<(PxRect, bool)> = (0..8)
            .map(|i| {
                placer.place(
                    DVec2::new(320.0 + (i % 3) as f64 * 3.0, 180.0 + (i / 3) as f64 * 3.0),
                    size,
                    4.0,
                )
            })
            .collect();
        for (i, (a, _)) in placed.iter().enumerate() {
            assert_eq!(a.overlap(&panel), 0.0);
            for (b, _) in &placed[i + 1..] {
                assert_eq!(a.overlap(b), 0.0, "{a:?} {b:?}");
            }
        }
        // The first one sits right above its runner; some had to move out.
        assert_eq!(placed[0].0.hi.y, 180.0 - 4.0);
        assert!(!placed[0].1 && placed.iter().any(|p| p.1));
        // At the frame's top edge, a label goes below rather than off it.
        let mut edge = Placer::new(DVec2::new(640.0, 360.0), &[]);
        let (r, _) = edge.place(DVec2::new(320.0, 2.0), size, 4.0);
        assert!(r.lo.y >= 0.0, "{r:?}");
    }
}

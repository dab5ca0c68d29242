//! The `[render]` section: how replays look. Rug colours are data, so
//! another jurisdiction's colours are a file edit.

use super::range::{Problem, problem};
use serde::{Deserialize, Serialize};

/// Pattern of a rug.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RugPattern {
    /// One colour.
    Solid,
    /// Checks of `colour` and `second`.
    Checks,
    /// Hoops (bands across the body) of `colour` and `second`.
    Hoops,
}

/// One box's rug.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rug {
    /// Main colour, `#rrggbb`.
    pub colour: String,
    /// Second colour of a patterned rug, `#rrggbb`.
    #[serde(default = "white")]
    pub second: String,
    /// Pattern.
    #[serde(default = "solid")]
    pub pattern: RugPattern,
    /// Colour of the box number, `#rrggbb`.
    pub number: String,
}

fn white() -> String {
    "#ffffff".into()
}

fn solid() -> RugPattern {
    RugPattern::Solid
}

/// Replay rendering settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderSpec {
    /// Rugs by box number (the first entry is box 1); boxes beyond the list
    /// reuse it from the start.
    pub rugs: Vec<Rug>,
    /// Length of the fading trail behind each runner, s.
    pub trail_seconds: f64,
}

impl Default for RenderSpec {
    /// The colours used in Australian racing: 1 red, 2 black-and-white
    /// checks, 3 white, 4 blue, 5 yellow, 6 green, 7 black, 8 pink.
    fn default() -> Self {
        let rug = |colour: &str, second: &str, pattern, number: &str| Rug {
            colour: colour.into(),
            second: second.into(),
            pattern,
            number: number.into(),
        };
        use RugPattern::*;
        Self {
            rugs: vec![
                rug("#d32f2f", "#ffffff", Solid, "#ffffff"),
                rug("#111111", "#f5f5f5", Checks, "#e53935"),
                rug("#f5f5f5", "#ffffff", Solid, "#111111"),
                rug("#1e40c8", "#ffffff", Solid, "#ffffff"),
                rug("#fdd835", "#ffffff", Solid, "#111111"),
                rug("#2e7d32", "#ffffff", Solid, "#ffffff"),
                rug("#111111", "#ffffff", Solid, "#fdd835"),
                rug("#f06292", "#ffffff", Solid, "#111111"),
            ],
            trail_seconds: 1.0,
        }
    }
}

/// Parses `#rrggbb` into linear-free 8-bit RGB.
pub fn parse_colour(text: &str) -> Option<[u8; 3]> {
    let hex = text.strip_prefix('#')?;
    if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
    Some([byte(0)?, byte(2)?, byte(4)?])
}

/// Checks the colours and the trail length.
pub(crate) fn validate_render(r: &RenderSpec) -> Result<(), Problem> {
    if r.rugs.is_empty() {
        return Err(problem("render.rugs", "no rugs given", "at least one rug"));
    }
    for (i, rug) in r.rugs.iter().enumerate() {
        for (name, value) in [
            ("colour", &rug.colour),
            ("second", &rug.second),
            ("number", &rug.number),
        ] {
            if parse_colour(value).is_none() {
                return Err(problem(
                    &format!("render.rugs[{i}].{name}"),
                    format!("`{value}` is not a colour"),
                    "#rrggbb (hexadecimal)",
                ));
            }
        }
    }
    super::field_tables::in_section_range("render.trail_seconds", "render.trail_seconds", r.trail_seconds)
}

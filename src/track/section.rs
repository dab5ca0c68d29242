//! The named sections of a track along its running line (the home
//! straight, the bends, the back straight): their kinds, spans and the one
//! place their names are spelled. Shared by the oval (`layout`) and the egg
//! (`egg`) that build them.

use serde::Serialize;

/// Whether a section is straight or curved in plan view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SectionKind {
    /// A straight (camber transitions belong to it).
    Straight,
    /// A bend, including its easements.
    Bend,
}

/// A named stretch of track along the running line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Section {
    /// Section name: `home_straight`, `first_bend`, `back_straight`, `second_bend`.
    pub name: &'static str,
    /// Straight or bend.
    pub kind: SectionKind,
    /// Start along the running line from the start of the home straight, m.
    pub start: f64,
    /// Length along the running line, m.
    pub length: f64,
    /// Radius of the circular part at the running line, m (bends only).
    pub radius: Option<f64>,
}

impl Section {
    /// End along the running line, m.
    pub fn end(&self) -> f64 {
        self.start + self.length
    }
}

/// Name of the straight the race starts and finishes on.
pub const HOME_STRAIGHT: &str = "home_straight";
/// Name of the bend after the home straight.
pub const FIRST_BEND: &str = "first_bend";
/// Name of the straight opposite the home straight.
pub const BACK_STRAIGHT: &str = "back_straight";
/// Name of the bend back into the home straight.
pub const SECOND_BEND: &str = "second_bend";

/// Names of the oval's sections, in chain order: the one place the names
/// are spelled (the files, plots and summaries take them from here or from
/// [`Track::sections`](super::Track::sections)).
pub const SECTION_NAMES: [&str; 4] = [HOME_STRAIGHT, FIRST_BEND, BACK_STRAIGHT, SECOND_BEND];

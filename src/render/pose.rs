//! [`RunnerPose`]: one runner as a frame draws it (box, position, heading,
//! speed, distance run); what the scene, the standings and the replay's
//! readers share.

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

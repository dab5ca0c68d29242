//! The validation table's rows: the seed paper's figures (sections
//! 4.1-4.3) and the real races' (`REAL-RACES.md`), each a figure with its
//! unit, published value, source and accepted range, and how the races'
//! figures make its estimate and interval.

use super::{Figure, QRIC, SHORT_FIGURE, ValidationRow, YAW_FIGURE, YAW_TOLERANCE, mean};
use crate::figures::{RaceFigures, SHORT_PATH};

/// One figure of every race.
fn per(races: &[RaceFigures], f: fn(&RaceFigures) -> f64) -> Vec<f64> {
    races.iter().map(f).collect()
}

/// A (numerator, denominator) count of every race, as reals.
fn parts(races: &[RaceFigures], f: fn(&RaceFigures) -> (usize, usize)) -> Vec<(f64, f64)> {
    races
        .iter()
        .map(|r| {
            let (y, x) = f(r);
            (y as f64, x as f64)
        })
        .collect()
}

/// A figure: what it is, its unit, the published value and source, and the
/// range accepted.
fn fig(
    figure: &'static str,
    unit: &'static str,
    published: &'static str,
    source: &'static str,
    tolerance: (f64, f64),
) -> Figure {
    Figure {
        figure,
        unit,
        published,
        source,
        tolerance,
    }
}

/// The rows of the seed paper's figures (sections 4.1-4.3), in order.
pub(super) fn paper_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    [speed_rows(races), yaw_rows(races), pack_and_lure_rows(races)].concat()
}

/// The paper's speed figures (4.1.2 and the abstract).
fn speed_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    vec![
        fig(
            "top speed (field mean)",
            "m/s",
            "19.4-19.5",
            "seed paper 4.1.2",
            (19.0, 20.0),
        )
        .mean_of(per(races, |r| mean(&r.top_speed))),
        // From 2.5 s, not the paper's ~5: the real first split (5.23 s to
        // 75 m, the outcome rows) needs an acceleration near 7.7 m/s² held
        // almost to top speed, which puts 95 % of it before 3 s; the
        // paper's 5 s is the end of its own first-order approach (MODEL.md).
        fig("time to 95 % of top speed", "s", "~5", "seed paper 4.1.2", (2.5, 5.5))
            .mean_of(per(races, |r| mean(&r.time_to_95))),
        // The field's median runner, as the contact-model issue defines the
        // figure: one runner checked at the start does not make it.
        fig(
            "mean acceleration over the first 5 s (field median)",
            "m/s^2",
            ">= 3.9",
            "seed paper, abstract (minimum average, first 5 s)",
            (3.9, 5.0),
        )
        .mean_of(per(races, |r| crate::figures::median(&r.accel_5s))),
        fig(
            "loss of speed after top speed",
            "m/s^2",
            "0.13",
            "seed paper 4.1.2",
            (0.07, 0.20),
        )
        // A runner that fell before a second past its top speed has no
        // slope (NaN): the mean is over the others.
        .mean_of(per(races, |r| {
            let finite: Vec<f64> = r.decel.iter().copied().filter(|x| x.is_finite()).collect();
            mean(&finite)
        })),
    ]
}

/// The paper's yaw-rate figures (4.1.3).
fn yaw_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    vec![
        fig(
            "yaw rate mid first bend",
            "rad/s",
            "0.37",
            "seed paper 4.1.3",
            (0.32, 0.42),
        )
        .mean_of(per(races, |r| r.bend_yaw[0])),
        fig(
            "yaw rate mid second bend",
            "rad/s",
            "0.37",
            "seed paper 4.1.3",
            (0.32, 0.42),
        )
        .mean_of(per(races, |r| r.bend_yaw[1])),
        fig(
            "early yaw spike",
            "rad/s",
            "~0.4",
            "seed paper 4.1.3",
            EARLY_SPIKE_RANGE,
        )
        .mean_of(per(races, |r| r.early_spike)),
        fig(
            "early yaw spike time (over the run from the boxes)",
            "s",
            "2.84 (1.49 in the real race)",
            "seed paper 4.1.3",
            (1.5, 3.4),
        )
        .mean_of(per(races, |r| r.early_spike_time)),
    ]
}

/// The paper's pack and lure figures (4.3).
fn pack_and_lure_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    vec![
        fig(
            "centroid distance at the finish minus at 3 s",
            "m",
            "> 0 (pack spreads)",
            "seed paper 4.3.1",
            (0.0, f64::INFINITY),
        )
        .mean_of(per(races, |r| r.centroid_at_win - r.centroid_3s)),
        fig(
            "r(lure speed, separation) after 3 s",
            "",
            "< 0 (inverse)",
            "seed paper 4.3.3",
            (-1.0, 0.0),
        )
        .mean_of(per(races, |r| r.lure_speed_separation_r)),
        fig(
            "r(separation, mean distance from lure) after 2 s",
            "",
            "> 0 (proportional)",
            "seed paper 4.3.6",
            (0.0, 1.0),
        )
        .mean_of(per(races, |r| r.separation_mean_distance_r)),
        fig(
            "min(mean distance from lure - separation) after 2 s",
            "m",
            "> 0 (always greater)",
            "seed paper 4.3.6",
            (0.0, f64::INFINITY),
        )
        .mean_of(per(races, |r| r.lure_margin_min)),
    ]
}

/// The rows of the real races' figures (`REAL-RACES.md`: stewards' reports,
/// race records, tracking), in order.
pub(super) fn real_race_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    [
        interference_rows(races),
        path_rows(races),
        outcome_rows(races),
        first_post_rows(races),
    ]
    .concat()
}

/// The form lines' figures of a race's shape: the first split, the ground
/// each running line costs, the fence on the run-up, the early spike race
/// by race.
fn outcome_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    // A figure some races lack (no finisher of a style): the mean over
    // the races that have it.
    let defined = |f: fn(&RaceFigures) -> f64| -> Vec<f64> { races.iter().map(f).filter(|x| x.is_finite()).collect() };
    vec![
        fig(
            "time from the boxes to 75 m (field median)",
            "s",
            "median 5.23 over all runners (p10-p90 5.12-5.39)",
            "thedogs.com.au form lines, The Meadows 525 m first split (568 timed runs 2023-25), tallied",
            (5.10, 5.40),
        )
        .mean_of(per(races, |r| crate::figures::median(&r.time_to_75))),
        fig(
            "extra ground, middle minus railer (finishers)",
            "m",
            "about +4 over 500 m",
            EXTRA_GROUND,
            (2.0, 6.0),
        )
        .mean_of(defined(|r| r.extra_ground[0])),
        fig(
            "extra ground, wide minus railer (finishers)",
            "m",
            "about +8 over 500 m",
            EXTRA_GROUND,
            (5.0, 11.0),
        )
        .mean_of(defined(|r| r.extra_ground[1])),
        fig(
            "races with an outside-fence contact on the run-up to the first bend",
            "share of races",
            "rare: stewards name each one",
            QRIC,
            (0.0, 0.05),
        )
        .pooled(parts(races, |r| (usize::from(r.runup_fence), 1)), true),
        fig(
            "races whose early yaw spike is outside 0.3-0.6 rad/s",
            "share of races",
            "~0.4 rad/s before the first bend",
            "seed paper 4.1.3",
            (0.0, 0.05),
        )
        .pooled(
            parts(races, |r| {
                (
                    usize::from(!(EARLY_SPIKE_RANGE.0..=EARLY_SPIKE_RANGE.1).contains(&r.early_spike)),
                    1,
                )
            }),
            true,
        ),
    ]
}

/// The source of the extra-ground rows.
const EXTRA_GROUND: &str = "UK form rule of thumb (bettingonthedogs, \"The Red Jacket\"); every metre off the rail costs 2π m per 360° of bend";

/// Where the winners were at the first post: how much of a race the start
/// decides.
fn first_post_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    vec![
        fig(
            "winners that led at the first post",
            "share of races",
            "40 % (Hatrick 520 m)",
            FIRST_POST,
            (0.30, 0.50),
        )
        .pooled(
            parts(races, |r| {
                r.winner_at_first_post
                    .map_or((0, 0), |place| (usize::from(place == 1), 1))
            }),
            true,
        ),
        fig(
            "winners in the first two at the first post",
            "share of races",
            "62 % (Hatrick 520 m)",
            FIRST_POST,
            (0.52, 0.72),
        )
        .pooled(
            parts(races, |r| {
                r.winner_at_first_post
                    .map_or((0, 0), |place| (usize::from(place <= 2), 1))
            }),
            true,
        ),
    ]
}

/// The source of the first-post rows: another two-turn track's record (a
/// band of +-10 points around it, for a track that is not this one).
const FIRST_POST: &str = "formproratings.co.nz, Hatrick Raceway 520 m box and speed-map statistics (2018): 40 % of winners led at the first post, 62 % were in the first two";

/// The accepted range of the early yaw spike, rad/s (its row and the
/// race-by-race share outside it).
pub const EARLY_SPIKE_RANGE: (f64, f64) = (0.3, 0.6);

/// The interference and falls of the stewards' reports and race records.
fn interference_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    vec![
        fig(
            "runners interfered with (bump, check, crowd or fall)",
            "share of runners",
            "about half (34 of 64)",
            QRIC,
            (0.35, 0.60),
        )
        .pooled(parts(races, |r| (r.interfered, r.runners)), true),
        fig(
            "incidents in the first bend",
            "share of incidents",
            "~60 %",
            QRIC,
            (0.45, 0.75),
        )
        .pooled(parts(races, |r| (r.incidents_first_bend, r.incidents)), true),
        fig(
            "incidents in the home straight (start, run to the first bend, run home)",
            "share of incidents",
            "~25 % leaving the boxes and to the first bend",
            QRIC,
            (0.15, 0.40),
        )
        .pooled(parts(races, |r| (r.incidents_home_straight, r.incidents)), true),
        fig(
            "races with a fall",
            "share of races",
            "5.5 % (12 months); 6 % (27 of 425)",
            "Australian Racing Greyhound, \"Falls And Interference - A Year On\" (2012)",
            (0.02, 0.10),
        )
        .pooled(parts(races, |r| (usize::from(r.fall), 1)), true),
    ]
}

/// The pack's spread, the paths run and the yaw rates of tracked races.
fn path_rows(races: &[RaceFigures]) -> Vec<ValidationRow> {
    vec![
        fig(
            "mean distance from the pack centroid at 7 s",
            "m",
            "about 2 (tight until ~7 s)",
            "seed paper 4.3.1 (actual race)",
            (1.5, 2.5),
        )
        .mean_of(per(races, |r| r.centroid_7s)),
        fig(
            "path length over the race distance, minus 1 (finishers)",
            "",
            "0.005-0.04 (598 and 620 m in a 595 m race)",
            "IsoLynx tracking, Mount Gambier GRC",
            (0.005, 0.04),
        )
        .pooled(
            races
                .iter()
                .map(|r| (r.path_excess.iter().sum::<f64>(), r.path_excess.len() as f64))
                .collect(),
            false,
        ),
        fig(
            SHORT_FIGURE,
            "share of finishers",
            "none",
            "IsoLynx tracking, Mount Gambier GRC",
            (0.0, 0.0),
        )
        .pooled(
            parts(races, |r| {
                (
                    r.path_excess.iter().filter(|&&e| e < -SHORT_PATH).count(),
                    r.path_excess.len(),
                )
            }),
            true,
        ),
        fig(
            YAW_FIGURE,
            "share of moving runner-ticks",
            "> 0.4 only briefly, except in bumps",
            "Eager et al., Animals 2021, 11(9):2687",
            (0.0, YAW_TOLERANCE),
        )
        .pooled(parts(races, |r| (r.yaw_violations, r.moving_ticks)), true),
    ]
}

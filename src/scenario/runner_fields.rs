//! The per-runner character fields, declared once in the
//! `runner_fields!` table below: each field's doc, unit, allowed range and
//! default distribution. The table generates the scenario's
//! [`RunnersSpec`] (a distribution per field), a box's
//! [`RunnerOverride`] (an optional value per field), the drawn
//! [`RunnerCharacter`] (a value per field), the defaults, the draw and the
//! checks' list ([`RUNNER_FIELDS`]), so a new field is one row here.
//!
//! **The draw order is part of the seed contract:** a runner's fields are
//! drawn from its random stream in the order of the table, then its style.
//! A new field goes at the end of the table, or every runner drawn before
//! it changes.
//!
//! The defaults are the default scenario's (`meadows-525.toml`; a test
//! holds them equal), so a scenario that leaves a field out races the
//! default field of greyhounds.

use super::range::Interval;
use super::uncertainty::{Basis, Uncertainty};
use super::{Distribution, RunningStyle, StyleShares};
use serde::{Deserialize, Serialize};

/// One character field of the table.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RunnerField {
    /// Its name in the scenario (`runners.<name>`, `overrides[i].<name>`).
    pub(crate) name: &'static str,
    /// The values a runner may have, with the unit.
    pub(crate) range: Interval,
}

macro_rules! runner_fields {
    ($(
        $(#[doc = $doc:literal])+
        $name:ident in $range:expr, default ($mean:expr, $sd:expr, $min:expr, $max:expr),
            plausible mean $umean:expr, sd $usd:expr;
    )+) => {
        /// The field of greyhounds: per-field distributions, optionally
        /// overridden runner by runner. A field left out of the scenario
        /// takes the default (the default scenario's).
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct RunnersSpec {
            /// Number of runners, 1..=`boxes.count`; they fill boxes 1..=count.
            pub count: usize,
            $(
                $(#[doc = $doc])+
                pub $name: Distribution,
            )+
            /// Greyhound minimum speed once running, m/s.
            pub min_speed: f64,
            /// Shares of the running styles the runners are drawn from (each in
            /// [0, 1], summing to 1). No published share of each style was found
            /// (REAL-RACES.md); the default, 40 % railers, 35 % middle and 25 %
            /// wide runners, is this simulator's choice: most runners prefer the
            /// rail, many do not.
            pub styles: StyleShares,
            /// Per-runner values that replace the drawn ones.
            pub overrides: Vec<RunnerOverride>,
            /// How a race's field is drawn from the population: from one
            /// grade, as real races are (`scenario::grading`), or ungraded.
            pub grading: super::grading::Grading,
        }

        impl Default for RunnersSpec {
            fn default() -> Self {
                Self {
                    count: 8,
                    $($name: Distribution { mean: $mean, sd: $sd, min: $min, max: $max },)+
                    min_speed: 0.0,
                    styles: StyleShares::default(),
                    overrides: Vec::new(),
                    grading: super::grading::Grading::default(),
                }
            }
        }

        /// Values fixed for one runner; any field left out is drawn as usual.
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct RunnerOverride {
            /// The runner's box number, 1-based.
            #[serde(rename = "box")]
            pub box_number: usize,
            /// Runner name (default `Box N`).
            pub name: Option<String>,
            $(
                $(#[doc = $doc])+
                pub $name: Option<f64>,
            )+
            /// Running style (`railer`, `middle` or `wide`).
            pub style: Option<RunningStyle>,
        }

        /// One greyhound's fixed traits for a race.
        #[derive(Debug, Clone, PartialEq, Serialize)]
        pub struct RunnerCharacter {
            /// Box number, 1-based.
            pub box_number: usize,
            /// Display name.
            pub name: String,
            $(
                $(#[doc = $doc])+
                pub $name: f64,
            )+
            /// Preferred line.
            pub style: RunningStyle,
        }

        /// Every character field, in the table's (the draw's) order.
        pub(crate) const RUNNER_FIELDS: [RunnerField; RUNNER_FIELD_COUNT] =
            [$(RunnerField { name: stringify!($name), range: $range },)+];

        /// Each field's plausible range of its population mean and of its
        /// standard deviation (`scenario::uncertainty`), in table order.
        pub(crate) const RUNNER_UNCERTAINTY: [(&str, Uncertainty, Uncertainty); RUNNER_FIELD_COUNT] =
            [$((stringify!($name), $umean, $usd),)+];

        /// How many character fields there are.
        const RUNNER_FIELD_COUNT: usize = [$(stringify!($name),)+].len();

        impl RunnersSpec {
            /// Each field's distribution, in [`RUNNER_FIELDS`] order.
            pub(crate) fn distributions(&self) -> [&Distribution; RUNNER_FIELD_COUNT] {
                [$(&self.$name,)+]
            }
        }

        impl RunnerOverride {
            /// Each field's value, in [`RUNNER_FIELDS`] order.
            pub(crate) fn values(&self) -> [Option<f64>; RUNNER_FIELD_COUNT] {
                [$(self.$name,)+]
            }

            /// An override that fixes every trait of `c`.
            pub fn pinning(c: &RunnerCharacter) -> Self {
                Self {
                    box_number: c.box_number,
                    name: Some(c.name.clone()),
                    $($name: Some(c.$name),)+
                    style: Some(c.style),
                }
            }
        }

        impl RunnerCharacter {
            /// The runner in `box_number` with each field drawn from
            /// `spec`'s distribution by `draw` from the random source
            /// `rng`, in the table's order, then its style by `style`
            /// (drawn after the other fields, so adding the styles did not
            /// change any runner's other draws).
            pub(crate) fn drawn<R>(
                box_number: usize,
                spec: &RunnersSpec,
                rng: &mut R,
                draw: impl Fn(&Distribution, &mut R) -> f64,
                style: impl FnOnce(&mut R) -> RunningStyle,
            ) -> Self {
                // A struct expression evaluates its fields in the order
                // written: the table's.
                Self {
                    box_number,
                    name: format!("Box {box_number}"),
                    $($name: draw(&spec.$name, rng),)+
                    style: style(rng),
                }
            }

            /// The values `o` fixes replace the drawn ones.
            pub(crate) fn override_with(&mut self, o: &RunnerOverride) {
                if let Some(name) = &o.name {
                    self.name.clone_from(name);
                }
                $(
                    if let Some(v) = o.$name {
                        self.$name = v;
                    }
                )+
                if let Some(style) = o.style {
                    self.style = style;
                }
            }
        }
    };
}

runner_fields! {
    /// Greyhound maximum speed, m/s.
    top_speed in Interval::open_closed(0.0, 30.0, "m/s"), default (19.75, 0.35, 18.9, 20.4),
        plausible mean Uncertainty::range(19.4, 20.1, Basis::Measured, "tracked peaks 18.7-20.0 m/s, the median runner's 19.2-19.7 (Eager et al., Animals 2021; Sandown IsoLynx)"),
        sd Uncertainty::range(0.25, 0.45, Basis::Reasoned, "the spread of one field's peaks (7 of 8 within 18.7-19.3 m/s); +-30 %");
    /// Greyhound maximum average (stride) acceleration, m/s² (paper eq. 3:
    /// 19.4² / (2·15) = 12.5 m/s²).
    stride_acceleration in Interval::open_closed(0.0, 50.0, "m/s^2"), default (13.0, 0.6, 11.5, 14.5),
        plausible mean Uncertainty::range(10.4, 15.6, Basis::Reasoned, "paper eq. 3's 12.5 m/s^2; +-20 % (the start is capped below it by model.drive)"),
        sd Uncertainty::range(0.48, 0.72, Basis::Reasoned, "+-20 %");
    /// Delay between the boxes opening and the runner leaving, s.
    reaction_time in Interval::closed(0.0, 5.0, "s"), default (0.12, 0.04, 0.05, 0.30),
        plausible mean Uncertainty::range(0.08, 0.16, Basis::Reasoned, "a box start's reaction, about a tenth of a second; +-33 %"),
        sd Uncertainty::range(0.03, 0.05, Basis::Reasoned, "+-25 %");
    /// Scale of the rail-offset-when-lagging habit (paper eq. 16),
    /// dimensionless (1 = the paper's 0.5 m per 5 m to the lure).
    rail_offset_habit in Interval::closed(0.0, 10.0, ""), default (1.0, 0.3, 0.3, 2.0),
        plausible mean Uncertainty::range(0.8, 1.2, Basis::Reasoned, "paper eq. 16's habit; +-20 %"),
        sd Uncertainty::range(0.24, 0.36, Basis::Reasoned, "+-20 %");
    /// Race weight, kg.
    mass in Interval::open_closed(0.0, 100.0, "kg"), default (31.0, 2.5, 26.0, 36.0),
        plausible mean Uncertainty::range(29.0, 33.0, Basis::Measured, "race weights 26-36 kg (MODEL.md)"),
        sd Uncertainty::range(2.0, 3.0, Basis::Reasoned, "+-20 %");
    /// Half-width of the body's contact capsule, m (`sim::body`).
    body_radius in Interval::open_closed(0.0, 1.0, "m"), default (0.35, 0.0, 0.35, 0.35),
        plausible mean Uncertainty::range(0.28, 0.42, Basis::Reasoned, "+-20 %"),
        sd Uncertainty::fixed("every runner's body alike");
    /// How fast the runner tires, as a multiple of `model.fatigue_rate`,
    /// dimensionless (1 = the paper's typical runner, whose speed falls at
    /// ~0.13 m/s² after its peak, paper 4.1.2). Dogs differ in how long
    /// they hold their speed: a fast beginner that fades and a stayer that
    /// runs it down are the two ends of real form ("early pace" against
    /// "strength at the finish"), and a field of both is what lets a runner
    /// drawn wide win from behind.
    stamina in Interval::open_closed(0.0, 5.0, ""), default (1.0, 0.25, 0.5, 1.5),
        plausible mean Uncertainty::range(0.8, 1.2, Basis::Reasoned, "the paper's fatigue is its typical runner's; +-20 %"),
        sd Uncertainty::range(0.15, 0.35, Basis::Calibrated, "to the winners' place at the first post: 40 % led there, 62 % were in the first two (Hatrick 520 m, formproratings 2018)");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_TOML, parse_str};

    #[test]
    fn the_tables_defaults_are_the_default_scenarios_field() {
        let s = parse_str(DEFAULT_SCENARIO_TOML, "default").unwrap();
        assert_eq!(s.runners, RunnersSpec::default());
        for (field, d) in RUNNER_FIELDS.iter().zip(RunnersSpec::default().distributions()) {
            assert!(
                field.range.contains(d.min) && field.range.contains(d.max),
                "{}: the default draw lies in the allowed range",
                field.name
            );
        }
    }

    #[test]
    fn a_scenario_without_the_character_fields_races_the_defaults() {
        let mut text = String::new();
        for line in DEFAULT_SCENARIO_TOML.lines() {
            if !RUNNER_FIELDS
                .iter()
                .any(|f| line.starts_with(&format!("{} = ", f.name)))
            {
                text.push_str(line);
                text.push('\n');
            }
        }
        assert!(text.len() < DEFAULT_SCENARIO_TOML.len(), "the fields were taken out");
        let s = parse_str(&text, "without").unwrap();
        assert_eq!(s.runners, RunnersSpec::default());
    }

    #[test]
    fn an_override_pinning_a_character_fixes_every_field() {
        let c = RunnerCharacter {
            box_number: 3,
            name: "Three".into(),
            top_speed: 19.0,
            stride_acceleration: 12.0,
            reaction_time: 0.1,
            rail_offset_habit: 1.5,
            mass: 30.0,
            body_radius: 0.3,
            stamina: 1.2,
            style: RunningStyle::Wide,
        };
        let o = RunnerOverride::pinning(&c);
        assert!(o.values().iter().all(Option::is_some));
        let mut drawn = RunnerCharacter::drawn(
            3,
            &RunnersSpec::default(),
            &mut (),
            |d, _| d.mean,
            |_| RunningStyle::Railer,
        );
        assert_ne!(drawn, c);
        drawn.override_with(&o);
        assert_eq!(drawn, c);
    }

    #[test]
    fn every_trait_s_plausible_mean_and_sd_hold_its_default() {
        let d = RunnersSpec::default();
        let defaults = toml::Value::try_from(&d).unwrap();
        for (name, mean, sd) in RUNNER_UNCERTAINTY {
            let dist = &defaults[name];
            let (m, s) = (dist["mean"].as_float().unwrap(), dist["sd"].as_float().unwrap());
            assert!(
                mean.low < m && m < mean.high,
                "{name}: mean {m} outside [{}, {}]",
                mean.low,
                mean.high
            );
            assert!(!mean.why.is_empty() && !sd.why.is_empty(), "{name}");
            if sd.basis == Basis::Fixed {
                assert_eq!(s, 0.0, "{name}: a fixed sd is none");
            } else {
                assert!(
                    sd.low < s && s < sd.high,
                    "{name}: sd {s} outside [{}, {}]",
                    sd.low,
                    sd.high
                );
            }
        }
    }
}

//! The field registry: every field a scenario file may set, by its TOML
//! path, with its type, unit and allowed values, as `--set`, `sweep
//! --vary` and `scenario --fields` (the README's list) show them.
//!
//! It is built from the tables the scenario's checks run on: the `[model]`
//! constants' (`MODEL_FIELDS`), the runner fields' (`RUNNER_FIELDS`), the
//! lure's (`LURE_FIELDS`, `LURE_RULE_FIELDS`) and, for the other sections,
//! `SECTION_FIELDS` (`field_tables.rs`), whose fixed ranges the checks look
//! up. So a range changed in one place is changed for the checks, the flags
//! and the list at once. A range that depends on other fields (a box's
//! clearance inside the track's width) is stated as a rule, and the
//! validator computes it for the scenario at hand.

use super::field_tables::{Allowed, FieldInfo, FieldType, LURE_FIELDS, LURE_RULE_FIELDS, SECTION_FIELDS};
use super::model::{MODEL_FIELD_TYPES, MODEL_FIELDS};
use super::runner_fields::RUNNER_FIELDS;
use Allowed::{Rule, Within};
use FieldType::{Real, Whole};
/// Every field, in file order: the sections' own, the runner fields'
/// distributions and the lure's, the `[model]` constants.
pub fn fields() -> Vec<FieldInfo> {
    let field = |path: String, ty, allowed| FieldInfo { path, ty, allowed };
    let mut all: Vec<FieldInfo> = Vec::new();
    for &(path, ty, allowed) in SECTION_FIELDS {
        all.push(field(path.to_string(), ty, allowed));
        if path == "runners.min_speed" {
            for r in RUNNER_FIELDS {
                let p = |part: &str| format!("runners.{}.{part}", r.name);
                all.push(field(p("min"), Real, Within(r.range)));
                all.push(field(p("max"), Real, Rule("[min, the field's range]", r.range.unit)));
                all.push(field(p("mean"), Real, Rule("[min, max]", r.range.unit)));
                all.push(field(p("sd"), Real, Rule("[0, the range's width]", r.range.unit)));
                all.push(field(format!("runners.overrides[].{}", r.name), Real, Within(r.range)));
            }
        }
        if path == "lure.rules" {
            for (name, range, _) in LURE_FIELDS {
                all.push(field(format!("lure.{name}"), Real, Within(range)));
            }
            for (name, range, _) in LURE_RULE_FIELDS {
                all.push(field(format!("lure.rules[].{name}"), Real, Within(range)));
            }
        }
    }
    for &(name, range) in MODEL_FIELDS {
        let whole = MODEL_FIELD_TYPES.iter().any(|&(n, ty)| n == name && ty != "f64");
        let ty = if whole { Whole } else { Real };
        all.push(field(format!("model.{name}"), ty, Within(range)));
    }
    all
}

/// `path` with every array index written `[]`.
pub fn generic_path(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

/// The registry's entry for `path` (`lure.rules[3].speed` is
/// `lure.rules[].speed`'s).
pub fn lookup(path: &str) -> Option<FieldInfo> {
    let generic = generic_path(path);
    fields().into_iter().find(|f| f.path == generic)
}

/// The registry's field closest to the misspelt `path` (`track.easment_length`
/// gives `track.easement_length`), when one is close: at most 3 edits and
/// under a third of the path's length, as a typo is.
pub fn suggest(path: &str) -> Option<String> {
    let generic = generic_path(path);
    fields()
        .into_iter()
        .map(|f| (strsim::levenshtein(&generic, &f.path), f.path))
        .filter(|(d, _)| *d > 0 && *d <= 3 && 3 * d < generic.len())
        .min_by(|a, b| a.cmp(b))
        .map(|(_, p)| p)
}

/// `message` with "; did you mean `X`?" where [`suggest`] finds a field.
pub fn with_suggestion(message: String, path: &str) -> String {
    match suggest(path) {
        Some(p) => format!("{message}; did you mean `{p}`?"),
        None => message,
    }
}

/// The plausible range of the field at `path`: a `[model]` constant, or
/// the population mean or sd of a runner trait (`runners.<trait>.mean`).
fn plausible(path: &str) -> Option<super::Uncertainty> {
    if let Some(name) = path.strip_prefix("model.") {
        return super::model::plausible_range(name);
    }
    let (name, part) = path.strip_prefix("runners.")?.rsplit_once('.')?;
    let &(_, mean, sd) = super::runner_fields::RUNNER_UNCERTAINTY
        .iter()
        .find(|(n, _, _)| *n == name)?;
    match part {
        "mean" => Some(mean),
        "sd" => Some(sd),
        _ => None,
    }
}

/// The registry as a Markdown table (`scenario --fields`, the README's
/// list), with each model constant's and trait's plausible range.
pub fn markdown() -> String {
    let mut s = String::from(
        "| field | type | unit | allowed | plausible | basis: source or reasoning |\n|---|---|---|---|---|---|\n",
    );
    for f in fields() {
        let unit = if f.unit().is_empty() { "-" } else { f.unit() };
        // A `[model]` constant's or a trait's plausible range and what
        // gives it.
        let (plausible, basis) = plausible(&f.path).map_or(("-".to_string(), "-".to_string()), |u| {
            (u.text(), format!("{}: {}", u.basis.name(), u.why))
        });
        s.push_str(&format!(
            "| `{}` | {} | {unit} | {} | {plausible} | {basis} |\n",
            f.path,
            f.ty.name(),
            f.allowed
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, Override, parse_with_overrides};

    /// Every leaf of `v` under `at`, as generic paths; an array of tables
    /// is a field itself and its elements' fields below it.
    fn leaves(at: &str, v: &toml::Value, out: &mut Vec<String>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let p = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
                    leaves(&p, v, out);
                }
            }
            toml::Value::Array(a) if a.iter().any(toml::Value::is_table) => {
                out.push(at.to_string());
                for e in a {
                    leaves(&format!("{at}[]"), e, out);
                }
            }
            _ => out.push(at.to_string()),
        }
    }

    #[test]
    fn every_field_of_the_default_scenario_is_registered_and_every_registered_field_is_real() {
        let doc: toml::Value = toml::from_str(DEFAULT_SCENARIO_TOML).unwrap();
        let mut paths = Vec::new();
        leaves("", &doc, &mut paths);
        let registered: Vec<String> = fields().into_iter().map(|f| f.path).collect();
        // The rugs' own fields are the render section's (colours, checked by name).
        let unregistered: Vec<&String> = paths
            .iter()
            .filter(|p| !registered.contains(p) && !p.starts_with("render.rugs[]"))
            .collect();
        assert!(unregistered.is_empty(), "not in the registry: {unregistered:?}");
        // Optional fields the default file leaves out: a second bend, zones and overrides.
        let optional = [
            "track.second_bend.",
            "track.survey.",
            "track.surface_zones[].",
            "runners.overrides[].",
            "simulation.factors_off",
        ];
        let absent: Vec<&String> = registered
            .iter()
            .filter(|p| !paths.contains(p) && !optional.iter().any(|o| p.starts_with(o)))
            .collect();
        assert!(
            absent.is_empty(),
            "registered but not a field of the default scenario: {absent:?}"
        );
        assert!(registered.len() > 100, "{}", registered.len());
    }

    /// The default scenario with `sets` applied.
    fn with(sets: &[String]) -> Result<crate::scenario::Scenario, crate::error::InputError> {
        let o: Vec<Override> = sets.iter().map(|a| Override::parse("--set", a).unwrap()).collect();
        parse_with_overrides(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME, &o)
    }

    #[test]
    fn every_fixed_range_of_the_registry_is_the_one_the_checks_refuse_outside() {
        let mut checked = 0;
        for f in fields() {
            let Allowed::Within(range) = f.allowed else { continue };
            // An element to set: the first of an array the default has or is given.
            let (setup, path) = match f.path.split_once("[]") {
                Some(("track.surface_zones", rest)) => (
                    vec!["track.surface_zones=[{ from = 10.0, length = 5.0, hardness = 1.0, friction = 1.0 }]".into()],
                    format!("track.surface_zones[0]{rest}"),
                ),
                Some(("runners.overrides", rest)) => (
                    vec!["runners.overrides=[{ box = 1 }]".into()],
                    format!("runners.overrides[0]{rest}"),
                ),
                Some((array, rest)) => (vec![], format!("{array}[0]{rest}")),
                None => (vec![], f.path.clone()),
            };
            assert!(with(&setup).is_ok(), "{setup:?}");
            let step = if f.ty == FieldType::Whole {
                1.0
            } else {
                (range.hi - range.lo) * 1e-3
            };
            let below = if range.contains(range.lo) {
                range.lo - step
            } else {
                range.lo
            };
            let above = if range.contains(range.hi) {
                range.hi + step
            } else {
                range.hi
            };
            for v in [below, above] {
                let text = if f.ty == FieldType::Whole {
                    format!("{v:.0}")
                } else {
                    format!("{v:?}")
                };
                let mut sets = setup.clone();
                sets.push(format!("{path}={text}"));
                let e = with(&sets).expect_err(&format!("{path}={text} outside {range} was accepted"));
                let named = e.field.as_deref().unwrap_or_default();
                assert!(
                    named == path || (f.ty == FieldType::Whole && v < 0.0),
                    "{path}={text}: refused as {named}: {e}"
                );
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked}");
    }

    #[test]
    fn a_path_with_indices_finds_its_generic_entry() {
        assert_eq!(lookup("lure.rules[3].speed").unwrap().path, "lure.rules[].speed");
        assert_eq!(lookup("model.grip").unwrap().ty, FieldType::Real);
        assert_eq!(lookup("model.avoidance_iterations").unwrap().ty, FieldType::Whole);
        assert_eq!(lookup("track.easement_length").unwrap().unit(), "m");
        assert!(lookup("track.no_such_field").is_none());
        assert!(markdown().contains("| `boxes.rail_clearance` | number | m |"));
    }
}

#[cfg(test)]
mod suggest_tests {
    use super::*;

    #[test]
    fn a_typo_gets_the_field_it_meant_and_nonsense_gets_none() {
        assert_eq!(
            suggest("track.easment_length").as_deref(),
            Some("track.easement_length")
        );
        assert_eq!(suggest("boxes.rail_clearence").as_deref(), Some("boxes.rail_clearance"));
        assert_eq!(suggest("lure.rules[2].sped").as_deref(), Some("lure.rules[].speed"));
        assert_eq!(suggest("track.no_such_field"), None);
        assert_eq!(suggest("track.easement_length"), None, "a field is no typo");
        assert!(
            with_suggestion("`x` is not a scenario field".into(), "model.gripp")
                .ends_with("did you mean `model.grip`?")
        );
    }
}

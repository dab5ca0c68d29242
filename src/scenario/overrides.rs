//! One-off overrides of scenario fields from the command line
//! (`--set FIELD=VALUE`): a field by its TOML path (`track.easement_length`,
//! `lure.rules[3].speed`), a value as TOML reads it (a number, a boolean, a
//! quoted string; a bare word is taken as a string), applied to the
//! scenario's document before it is parsed and validated, so a bad value is
//! refused with the same checks, ranges and units as in a file, and the
//! scenario as run (`scenario.toml`) shows the overridden values.
//!
//! A refusal caused by an override names the flag, the field and the value
//! (`--set lure.target_separation=500: field ...`); one the validator finds
//! in a combination (style shares that no longer sum to 1) also names the
//! overrides it ran with.

use super::Scenario;
use super::load::parse_str;
use crate::error::InputError;
use std::fmt;

/// One `FIELD=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The flag it came from (`--set`, `--set-a`, `--set-b`).
    pub flag: &'static str,
    /// The field's TOML path as given.
    pub path: String,
    keys: Vec<Key>,
    value: toml::Value,
    /// The value as given.
    pub text: String,
}

/// One step of a field's path.
#[derive(Debug, Clone, PartialEq)]
enum Key {
    /// A table's key.
    Name(String),
    /// An array's element, 0-based.
    Index(usize),
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}={}", self.flag, self.path, self.text)
    }
}

/// An error about the argument `arg` of `flag`.
fn bad_arg(flag: &str, arg: &str, message: impl Into<String>, allowed: &str) -> InputError {
    InputError::field("command line", format!("{flag} {arg}"), message, allowed)
}

const PATH_FORM: &str = "FIELD=VALUE, FIELD a scenario field's TOML path (track.easement_length, lure.rules[3].speed)";

impl Override {
    /// Parses `arg` (`FIELD=VALUE`) of `flag`.
    pub fn parse(flag: &'static str, arg: &str) -> Result<Self, InputError> {
        let Some((path, text)) = arg.split_once('=') else {
            return Err(bad_arg(flag, arg, "has no `=`", PATH_FORM));
        };
        let (path, text) = (path.trim(), text.trim());
        let keys =
            keys_of(path).ok_or_else(|| bad_arg(flag, arg, format!("`{path}` is not a field path"), PATH_FORM))?;
        if text.is_empty() {
            return Err(bad_arg(
                flag,
                arg,
                "has no value",
                "a number, true or false, or a string",
            ));
        }
        // TOML's integers end at i64::MAX: a larger one (a seed past 2^63)
        // cannot be carried into the document, and is never read as text.
        if text.parse::<u64>().is_ok() && text.parse::<i64>().is_err() {
            return Err(bad_arg(
                flag,
                arg,
                format!(
                    "`{text}` is above {}, the largest integer --set and --vary carry",
                    i64::MAX
                ),
                "a seed that large by the command's --seed, or written in the scenario file",
            ));
        }
        // As TOML reads it; a bare word (not a number or boolean) as a string.
        let value = toml::from_str::<toml::Table>(&format!("v = {text}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(text.to_string()));
        check_against_registry(flag, arg, path, &value)?;
        Ok(Self {
            flag,
            path: path.to_string(),
            keys,
            value,
            text: text.to_string(),
        })
    }

    /// Sets the field in the document `doc`; an error where the path does
    /// not lead to a field (through a value that is not a table, or past the
    /// end of an array).
    fn apply(&self, doc: &mut toml::Table) -> Result<(), InputError> {
        let refuse = |message: String, allowed: &str| {
            InputError::field("command line", format!("{} {}", self.flag, self.path), message, allowed)
        };
        let mut at: &mut toml::Value = &mut *doc.entry(name_of(&self.keys[0])).or_insert_with(empty_table);
        let mut walked = name_of(&self.keys[0]);
        for key in &self.keys[1..] {
            at = match (key, at) {
                (Key::Name(n), toml::Value::Table(t)) => {
                    walked = format!("{walked}.{n}");
                    t.entry(n.clone()).or_insert_with(empty_table)
                }
                (Key::Index(i), toml::Value::Array(a)) => {
                    let len = a.len();
                    walked = format!("{walked}[{i}]");
                    a.get_mut(*i).ok_or_else(|| {
                        refuse(
                            format!("`{walked}` is past the end: the array has {len} elements"),
                            &format!("an index in 0..{len}"),
                        )
                    })?
                }
                (_, other) => {
                    let kind = other.type_str();
                    return Err(refuse(
                        format!("`{walked}` is a {kind}, not a table or an array"),
                        "the path of a scenario field",
                    ));
                }
            };
        }
        *at = self.value.clone();
        Ok(())
    }

    /// Whether the validator's `field` is this override's, or inside it.
    fn covers(&self, field: &str) -> bool {
        field == self.path
            || field
                .strip_prefix(self.path.as_str())
                .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
    }
}

/// The field must be the registry's (or a table of its fields), and a
/// number where it holds one.
fn check_against_registry(flag: &str, arg: &str, path: &str, value: &toml::Value) -> Result<(), InputError> {
    let generic = super::fields::generic_path(path);
    let Some(field) = super::fields::lookup(path) else {
        let is_table = super::fields::fields().iter().any(|f| {
            f.path
                .strip_prefix(generic.as_str())
                .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
        });
        if is_table {
            return Ok(());
        }
        return Err(bad_arg(
            flag,
            arg,
            super::fields::with_suggestion(format!("`{path}` is not a scenario field"), path),
            "a field of `greyhound-sim scenario --fields`",
        ));
    };
    let fits = match (field.ty, value) {
        (super::FieldType::Real, toml::Value::Float(_) | toml::Value::Integer(_)) => true,
        (super::FieldType::Whole, toml::Value::Integer(_)) => true,
        (super::FieldType::Real | super::FieldType::Whole, _) => false,
        _ => true,
    };
    if !fits {
        return Err(bad_arg(
            flag,
            arg,
            format!("`{path}` is a {}, not `{}`", field.ty.name(), value),
            &format!("a {} in {}", field.ty.name(), field.allowed),
        ));
    }
    Ok(())
}

fn empty_table() -> toml::Value {
    toml::Value::Table(toml::Table::new())
}

fn name_of(key: &Key) -> String {
    match key {
        Key::Name(n) => n.clone(),
        Key::Index(i) => format!("[{i}]"),
    }
}

/// The steps of `path`: names of letters, digits and `_`, each optionally
/// followed by `[N]`s; the first a name.
fn keys_of(path: &str) -> Option<Vec<Key>> {
    let mut keys = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return None;
        }
        keys.push(Key::Name(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            let index: usize = rest.strip_prefix('[')?[..close - 1].parse().ok()?;
            keys.push(Key::Index(index));
            rest = &rest[close + 1..];
        }
    }
    Some(keys)
}

/// Loads, parses and validates the scenario file at `path` with
/// `overrides` applied first.
pub fn load_file_with(path: &std::path::Path, overrides: &[Override]) -> Result<Scenario, InputError> {
    let label = path.display().to_string();
    let text = crate::input_file::read_text(path, &label, "scenario file")?;
    parse_with_overrides(&text, &label, overrides)
}

/// Parses and validates scenario `text` (`file` names it, and relative
/// survey paths are against its folder) with `overrides` applied to its
/// document first.
pub fn parse_with_overrides(text: &str, file: &str, overrides: &[Override]) -> Result<Scenario, InputError> {
    if overrides.is_empty() {
        return parse_str(text, file);
    }
    // A file that is not TOML is named as without overrides; a scenario
    // the edited document cannot hold (an integer past i64::MAX, a seed
    // past 2^63) is refused: its overrides are never dropped silently.
    let Ok(mut doc) = toml::from_str::<toml::Table>(text) else {
        parse_str(text, file)?;
        return Err(InputError::file(
            file,
            format!(
                "--set or --vary cannot be applied to this file: it holds an integer above {} (a seed \
                 past 2^63), more than an edited TOML document carries; give that seed by --seed, or \
                 write the overridden values into the file",
                i64::MAX
            ),
        ));
    };
    for o in overrides {
        o.apply(&mut doc)?;
    }
    let changed =
        toml::to_string(&doc).map_err(|e| InputError::file(file, format!("cannot apply the overrides: {e}")))?;
    parse_str(&changed, file).map_err(|e| blame(e, file, overrides))
}

/// A refusal of the overridden document: blamed on the override of its
/// field, or on the file with the overrides it ran with. Lines and columns
/// (of the rewritten document) are dropped.
fn blame(mut e: InputError, file: &str, overrides: &[Override]) -> InputError {
    if e.file != file {
        // A survey file's own error.
        return e;
    }
    e.location = None;
    let field = e.field.clone().unwrap_or_default();
    if let Some(o) = overrides.iter().find(|o| o.covers(&field)) {
        e.file = o.to_string();
    } else {
        let list: Vec<String> = overrides.iter().map(Override::to_string).collect();
        e.file = format!("{file} with {}", list.join(" "));
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML};

    fn set(args: &[&str]) -> Result<Scenario, InputError> {
        let overrides: Vec<Override> = args
            .iter()
            .map(|a| Override::parse("--set", a))
            .collect::<Result<_, _>>()?;
        parse_with_overrides(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME, &overrides)
    }

    #[test]
    fn a_field_an_array_element_and_a_string_are_set() {
        let s = set(&[
            "lure.target_separation=10",
            "boxes.rail_clearance = 1.2",
            "lure.rules[3].speed=16.5",
            "simulation.factors_off=[\"camber\"]",
            "runners.overrides=[{ box = 2, style = \"wide\" }]",
        ])
        .unwrap();
        assert_eq!(s.lure.target_separation, 10.0);
        assert_eq!(s.boxes.rail_clearance, 1.2);
        assert_eq!(s.lure.rules[3].speed, 16.5);
        assert_eq!(s.simulation.factors_off, ["camber"]);
        assert_eq!(s.runners.overrides[0].style, Some(crate::scenario::RunningStyle::Wide));
        // Everything else as in the file.
        let d = set(&[]).unwrap();
        assert_eq!((s.track, s.model), (d.track, d.model));
    }

    #[test]
    fn a_bad_value_names_the_flag_the_field_the_value_and_the_range() {
        let e = set(&["lure.target_separation=500"]).unwrap_err().to_string();
        assert!(
            e.contains("--set lure.target_separation=500")
                && e.contains("field `lure.target_separation`")
                && e.contains("(0, 100] m"),
            "{e}"
        );
        let e = set(&["model.grip=slippery"]).unwrap_err().to_string();
        assert!(
            e.contains("--set model.grip=slippery") && e.contains("`model.grip` is a number") && e.contains("(0, 2]"),
            "{e}"
        );
        let e = set(&["boxes.count=7.5"]).unwrap_err().to_string();
        assert!(e.contains("is a whole number, not `7.5`"), "{e}");
        let e = set(&["track.no_such_field=1"]).unwrap_err().to_string();
        assert!(
            e.contains("`track.no_such_field` is not a scenario field") && e.contains("scenario --fields"),
            "{e}"
        );
        let e = set(&["lure.rules[30].speed=1"]).unwrap_err().to_string();
        assert!(
            e.contains("--set lure.rules[30].speed") && e.contains("11 elements"),
            "{e}"
        );
        let e = set(&["lure.target_separation.x=1"]).unwrap_err().to_string();
        assert!(e.contains("`lure.target_separation.x` is not a scenario field"), "{e}");
        // A table set whole, and a table's field set where the file has none.
        let s = set(&[
            "runners.top_speed={ mean = 19.5, sd = 0.3, min = 18.9, max = 20.4 }",
            "track.second_bend.camber=9",
        ])
        .unwrap();
        assert_eq!(
            (s.runners.top_speed.mean, s.track.second_bend.unwrap().camber),
            (19.5, Some(9.0))
        );
        for bad in ["noequals", "=3", "a..b=1", "a[x]=1", "track.straight_length="] {
            let e = set(&[bad]).unwrap_err();
            assert_eq!(e.file, "command line", "{bad}: {e}");
        }
    }

    #[test]
    fn a_combination_the_validator_refuses_names_the_overrides() {
        let e = set(&["runners.styles.railer=0.6"]).unwrap_err().to_string();
        assert!(
            e.contains("--set runners.styles.railer=0.6") && e.contains("runners.styles") && e.contains("sum"),
            "{e}"
        );
    }
}

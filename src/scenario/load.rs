//! Reading a scenario: TOML text → [`Scenario`], with errors that point at
//! the file, the field and its line:column.

use super::range::Problem;
use super::survey::SurveyError;
use super::validate::validate;
use super::{Scenario, TrackSpec};
use crate::error::InputError;
use std::path::Path;
use toml::de::{DeTable, DeValue};

/// The default scenario (the 525 m race at The Meadows), embedded in the
/// binary so every command works without a file.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("../../assets/scenarios/meadows-525.toml");

/// How the embedded default scenario is named in messages.
pub const DEFAULT_SCENARIO_NAME: &str = "<embedded default: assets/scenarios/meadows-525.toml>";

impl Scenario {
    /// The embedded default scenario, the 525 m race at The Meadows
    /// (`assets/scenarios/meadows-525.toml`), parsed and validated.
    pub fn default_meadows() -> Self {
        parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME)
            .expect("the embedded default scenario is valid (tested)")
    }
}

/// Reads, parses and validates the scenario file at `path`.
pub fn load_file(path: &Path) -> Result<Scenario, InputError> {
    let label = path.display().to_string();
    let text = crate::input_file::read_text(path, &label, "scenario file")?;
    parse_str(&text, &label)
}

/// The default race with a crowded start: boxes packed tight (0.72 m
/// apart) and angled 20° at the rail, and weak avoidance (gain 0.2), so the
/// field bumps from the first strides. The one copy of the scenario that
/// the tests of the congestion detectors and the heats use.
pub fn crowded_start() -> Scenario {
    let mut s = Scenario::default_meadows();
    s.boxes.spacing = 0.72;
    s.boxes.angle = 20.0;
    s.model.avoidance_gain = 0.2;
    s
}

/// Parses and validates scenario `text`; `file` names it in errors.
///
/// A `[track.survey]`'s files are read, checked and fitted here, relative
/// paths against the folder of `file` taken as a path.
pub fn parse_str(text: &str, file: &str) -> Result<Scenario, InputError> {
    let mut scenario: Scenario = toml::from_str(text).map_err(|e| parse_error(text, file, &e))?;
    required_track_fields(&mut scenario.track).map_err(|p| locate_problem(text, file, p))?;
    if scenario.track.survey.is_some() {
        super::validate_track::validate_survey_inputs(&scenario.track).map_err(|p| locate_problem(text, file, p))?;
        let base = Path::new(file).parent().unwrap_or(Path::new(""));
        super::survey::load(&mut scenario.track, base).map_err(|e| match e {
            SurveyError::Field(p) => locate_problem(text, file, p),
            SurveyError::File(e) => e,
        })?;
    }
    validate(&scenario).map_err(|p| locate_problem(text, file, p))?;
    Ok(scenario)
}

/// The `[track]` fields left out of the file ([`super::UNSET`]) that its
/// survey does not make unused: missing, like serde's own missing fields. A
/// left-out `easement_length` without a survey is 0 (none).
fn required_track_fields(t: &mut TrackSpec) -> Result<(), Problem> {
    let survey = t.survey.as_ref();
    if survey.is_none() && t.easement_length.is_nan() {
        t.easement_length = 0.0;
    }
    let camber_file = survey.is_some_and(|s| s.camber.is_some());
    let fields = [
        ("straight_length", t.straight_length, survey.is_some()),
        ("bend_radius", t.bend_radius, survey.is_some()),
        ("camber_bend", t.camber_bend, camber_file),
        ("camber_straight", t.camber_straight, camber_file),
        ("camber_transition_length", t.camber_transition_length, camber_file),
    ];
    for (name, value, unused) in fields {
        if value.is_nan() && !unused {
            let field = format!("track.{name}");
            let why = if name.starts_with("camber") {
                "needed without a [track.survey] camber file"
            } else {
                "needed without [track.survey]"
            };
            return Err(Problem {
                allowed: allowed_range_of(&field).unwrap_or_default(),
                field,
                message: format!("missing field `{name}` ({why})"),
            });
        }
    }
    Ok(())
}

/// Turns a TOML/serde error into an [`InputError`] naming the field the
/// error's span falls in.
fn parse_error(text: &str, file: &str, e: &toml::de::Error) -> InputError {
    let message = e.message().trim().to_string();
    let Some(span) = e.span() else {
        return InputError::file(file, message);
    };
    let (line, col) = line_col(text, span.start);
    if message.starts_with("duplicate key") {
        return duplicate_key(text, file, span).at(line, col);
    }
    let mut field = DeTable::parse(text)
        .ok()
        .and_then(|t| path_at(t.get_ref(), span.start))
        .unwrap_or_default();
    // serde names the missing or unknown key only in its message.
    if let Some(key) = backticked(&message)
        && (message.starts_with("missing field") || message.starts_with("unknown field"))
        && !field.ends_with(&key)
    {
        if !field.is_empty() {
            field.push('.');
        }
        field.push_str(&key);
    }
    // `[[simulation]]` (an array of tables where one table belongs): serde
    // reads the array's first table as the table's first field.
    if message.starts_with("invalid type: map, expected")
        && let Some(table) = field
            .strip_suffix(']')
            .and_then(|f| f.rsplit_once('['))
            .map(|(t, _)| t.to_string())
        && !table.is_empty()
    {
        let mut err = InputError::file(
            file,
            format!("`[[{table}]]` is an array of tables, but `{table}` is one table"),
        )
        .at(line, col);
        err.allowed = Some(format!("one table `[{table}]`"));
        err.field = Some(table);
        return err;
    }
    let message = if message.starts_with("unknown field") {
        super::fields::with_suggestion(message, &field)
    } else {
        message
    };
    let mut err = InputError::file(file, message).at(line, col);
    if !field.is_empty() {
        err.allowed = allowed_range_of(&field);
        err.field = Some(field);
    }
    err
}

/// A key given twice: its name and table, from the text at `span` (the
/// parser's message names neither).
fn duplicate_key(text: &str, file: &str, span: std::ops::Range<usize>) -> InputError {
    if let Some(e) = duplicate_table(text, file, span.start) {
        return e;
    }
    let key = text
        .get(span.clone())
        .unwrap_or_default()
        .split(['=', '\n'])
        .next()
        .unwrap_or_default()
        .trim()
        .trim_matches('"');
    // The table is the last `[header]` before the key (none: the top level).
    let table = text[..span.start.min(text.len())]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(['[', ']']).trim().to_string());
    let (field, place) = match &table {
        Some(t) if !key.is_empty() => (format!("{t}.{key}"), format!("table `[{t}]`")),
        Some(t) => (t.clone(), "the file".to_string()),
        None => (key.to_string(), "the top level".to_string()),
    };
    InputError::field(
        file,
        field,
        format!("duplicate key `{key}` in {place}: each key once"),
        "one value per key",
    )
}

/// A table header at `offset` that repeats a key: `[simulation]` given
/// twice, or after `simulation = 3` or `simulation.dt = ...`. Its field is
/// the header's own path (the text before `offset` on its line is only the
/// `[`, which read as the table `[]` named `.simulation`); `None` when
/// `offset` is not in a header.
fn duplicate_table(text: &str, file: &str, offset: usize) -> Option<InputError> {
    let start = text[..offset.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    let line = text[start..].lines().next()?.trim();
    if !line.starts_with('[') {
        return None;
    }
    let header = line.split('#').next()?.trim().trim_start_matches('[');
    let path: String = header
        .split(']')
        .next()?
        .split('.')
        .map(|p| p.trim().trim_matches('"'))
        .collect::<Vec<_>>()
        .join(".");
    let (place, key) = match path.rsplit_once('.') {
        Some((parent, key)) => (format!("table `[{parent}]`"), key.to_string()),
        None => ("the top level".to_string(), path.clone()),
    };
    Some(InputError::field(
        file,
        &path,
        format!("duplicate key `{key}` in {place}: `[{path}]` is given twice, or both as a value and as a table"),
        format!("`{path}` once, as a table `[{path}]`"),
    ))
}

fn backticked(msg: &str) -> Option<String> {
    let start = msg.find('`')? + 1;
    let len = msg[start..].find('`')?;
    Some(msg[start..start + len].to_string())
}

/// Attaches file and line:column to a validation problem.
fn locate_problem(text: &str, file: &str, p: Problem) -> InputError {
    let mut err = InputError::field(file, &p.field, p.message, p.allowed);
    // A missing field is pointed at by its table, as serde's are.
    let missing = err.message.starts_with("missing field");
    let parent = p.field.rsplit_once('.').map_or("", |(t, _)| t);
    if let Ok(table) = DeTable::parse(text)
        && let Some(offset) =
            span_of(table.get_ref(), &p.field).or_else(|| missing.then(|| span_of(table.get_ref(), parent)).flatten())
    {
        let (line, col) = line_col(text, offset);
        err = err.at(line, col);
    }
    err
}

/// Byte offset of the value at dotted `path` (`a.b[2].c`).
fn span_of(table: &DeTable<'_>, path: &str) -> Option<usize> {
    let mut current: Option<&toml::Spanned<DeValue<'_>>> = None;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, rest)) => (k, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let next = match current {
            None => table.get(key),
            Some(v) => match v.get_ref() {
                DeValue::Table(t) => t.get(key),
                _ => None,
            },
        }?;
        current = Some(match index {
            Some(i) => match next.get_ref() {
                DeValue::Array(a) => a.get(i)?,
                _ => return Some(next.span().start),
            },
            None => next,
        });
    }
    current.map(|v| v.span().start)
}

/// Dotted path of the innermost key whose key or value spans `offset`.
/// Tables are searched whatever their own span, because a `[table]`
/// header's span covers only the header.
fn path_at(table: &DeTable<'_>, offset: usize) -> Option<String> {
    for (key, value) in table.iter() {
        let name = key.get_ref().to_string();
        let inner = match value.get_ref() {
            DeValue::Table(t) => path_at(t, offset).map(|p| format!(".{p}")),
            DeValue::Array(a) => a.iter().enumerate().find_map(|(i, item)| match item.get_ref() {
                DeValue::Table(t) => path_at(t, offset)
                    .map(|p| format!("[{i}].{p}"))
                    .or_else(|| item.span().contains(&offset).then(|| format!("[{i}]"))),
                _ => item.span().contains(&offset).then(|| format!("[{i}]")),
            }),
            _ => None,
        };
        if let Some(inner) = inner {
            return Some(format!("{name}{inner}"));
        }
        if key.span().contains(&offset) || value.span().contains(&offset) {
            return Some(name);
        }
    }
    None
}

/// The allowed range of the number field at `path`: a `[model]` constant's
/// from its table entry; any other's found by asking the validator about the
/// default scenario with that field set to NaN, so the ranges are written
/// once, in `validate.rs`.
fn allowed_range_of(path: &str) -> Option<String> {
    if let Some(name) = path.strip_prefix("model.") {
        return super::model::allowed_range(name).map(|range| range.to_string());
    }
    let mut doc = toml::Value::Table(toml::from_str(DEFAULT_SCENARIO_TOML).ok()?);
    let mut slot: &mut toml::Value = &mut doc;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, rest)) => (k, Some(rest.trim_end_matches(']').parse::<usize>().ok()?)),
            None => (part, None),
        };
        slot = slot.get_mut(key)?;
        if let Some(i) = index {
            slot = slot.get_mut(i)?;
        }
    }
    // A number is probed with a value no range allows: NaN for a real,
    // 0 for a count (every count starts at 1); a whole number that takes
    // 0 (a seed) is any 64-bit one.
    let integer = slot.is_integer();
    if integer {
        *slot = toml::Value::Integer(0);
    } else if slot.is_float() {
        *slot = toml::Value::Float(f64::NAN);
    } else {
        return None;
    }
    let scenario: Scenario = doc.try_into().ok()?;
    match validate(&scenario) {
        Err(p) if p.field == path => Some(p.allowed),
        Ok(()) if integer => Some(format!("a whole number in 0..={}", u64::MAX)),
        _ => None,
    }
}

/// 1-based line and column of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scenario_model_section_matches_the_calibrated_defaults() {
        let s = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).expect("default is valid");
        assert_eq!(s.model, crate::scenario::ModelSpec::default());
        assert_eq!(s.render, crate::scenario::RenderSpec::default());
        let without: String = DEFAULT_SCENARIO_TOML
            .split("\n[model]")
            .next()
            .expect("text before [model]")
            .to_string();
        let t = parse_str(&without, "no-model.toml").expect("the section is optional");
        assert_eq!(t.model, s.model);
    }

    #[test]
    fn default_scenario_parses_and_validates() {
        let s = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).expect("default is valid");
        assert_eq!(s.race.distance, 525.0);
        assert_eq!(s.runners.count, 8);
        assert_eq!(s.lure.rules.len(), 11);
    }

    #[test]
    fn range_error_points_at_the_field() {
        let text = DEFAULT_SCENARIO_TOML.replace("dt = 0.01 ", "dt = 0.2  ");
        let e = parse_str(&text, "x.toml").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("simulation.dt"));
        let line = text.lines().position(|l| l.starts_with("dt = 0.2")).unwrap() + 1;
        assert_eq!(e.location, Some((line, 6)));
        assert_eq!(e.allowed.as_deref(), Some("[0.0005, 0.05] s"));
    }

    #[test]
    fn unknown_field_is_named_with_its_table() {
        let text = DEFAULT_SCENARIO_TOML.replace("run_out = 1.0", "run_out = 1.0\nrunout = 2.0");
        let e = parse_str(&text, "x.toml").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("simulation.runout"), "{e}");
        assert!(e.message.contains("unknown field"), "{e}");
    }

    #[test]
    fn missing_field_is_named_with_its_table() {
        let text = DEFAULT_SCENARIO_TOML.replace("seed = 525\n", "");
        let e = parse_str(&text, "x.toml").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("simulation.seed"), "{e}");
    }

    #[test]
    fn array_element_paths_resolve() {
        let text = DEFAULT_SCENARIO_TOML.replace(
            "{ when = \"ahead\", gap_over = 20.0, speed = 3.3378 }",
            "{ when = \"ahead\", gap_over = 20.0, speed = -3.0 }",
        );
        let e = parse_str(&text, "x.toml").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("lure.rules[1].speed"));
        assert!(e.location.is_some());
    }
}

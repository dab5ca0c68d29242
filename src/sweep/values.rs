//! The values of a `--vary` or `--with` field: a list (`0,10,20,30`) or a
//! range `a:b:step` (`5:15:2.5`; `b` included when it falls on a step,
//! within 1e-9), checked against the field registry: the field must be a
//! scenario field that holds a number, and a whole-number field takes whole
//! values only.

use crate::error::InputError;
use crate::scenario::{FieldInfo, FieldType, lookup};

/// The most values one field may take (and points a sweep may have).
pub const MAX_POINTS: usize = 10_000;

/// A field with the values a sweep gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldValues {
    /// The flag it came from (`--vary`, `--with`).
    pub flag: &'static str,
    /// Its TOML path.
    pub path: String,
    /// Its unit (the registry's; empty for none).
    pub unit: &'static str,
    /// Whether it is a whole number.
    pub whole: bool,
    /// The values, in order.
    pub values: Vec<f64>,
    /// Each value as given to the scenario and named in folders: a whole
    /// number exactly as an integer (a seed above 2^53 is not its f64
    /// neighbour), a real as the shortest text that reads back as it.
    pub texts: Vec<String>,
}

impl FieldValues {
    /// The `i`-th value as the scenario file is given it (a whole number
    /// without a decimal point, a real as the shortest text that reads
    /// back as it).
    pub fn text(&self, i: usize) -> String {
        self.texts[i].clone()
    }
}

/// `v` as written in a file, a folder name and a table.
pub fn value_text(v: f64, whole: bool) -> String {
    if whole { format!("{v:.0}") } else { format!("{v}") }
}

/// An error about the argument `arg` of `flag`.
fn bad(flag: &str, arg: &str, message: impl Into<String>, allowed: impl Into<String>) -> InputError {
    InputError::field("command line", format!("{flag} {arg}"), message, allowed)
}

const FORM: &str = "FIELD=VALUES: a list 0,10,20 or a range a:b:step (b included when on a step)";

/// Parses `arg` (`FIELD=VALUES`) of `flag`.
pub fn parse(flag: &'static str, arg: &str) -> Result<FieldValues, InputError> {
    let Some((path, text)) = arg.split_once('=') else {
        return Err(bad(flag, arg, "has no `=`", FORM));
    };
    let (path, text) = (path.trim(), text.trim());
    // One spelling per field: `rules[+0]` and `rules[00]` are `rules[0]`.
    let path = &canonical_path(path);
    let field = number_field(flag, arg, path)?;
    let values = if text.contains(':') {
        range(flag, arg, text)?
    } else {
        list(flag, arg, text)?
    };
    let whole = field.ty == FieldType::Whole;
    if whole && let Some(v) = values.iter().find(|v| v.fract() != 0.0) {
        return Err(bad(
            flag,
            arg,
            format!("`{path}` is a whole number, not {v}"),
            format!("whole numbers in {}", field.allowed),
        ));
    }
    let texts = if whole {
        whole_texts(text, &values)
    } else {
        values.iter().map(|&v| value_text(v, false)).collect()
    };
    // A step below the 9 decimals a range's values are kept to would give
    // points of one value under several names: refused, never collapsed.
    if let Some(w) = texts.windows(2).find(|w| w[0] == w[1]).filter(|_| text.contains(':')) {
        return Err(bad(
            flag,
            arg,
            format!("the step is too small: two values both read {}", w[0]),
            "a step of at least 1e-9 that gives distinct values",
        ));
    }
    Ok(FieldValues {
        flag,
        path: path.to_string(),
        unit: field.unit(),
        whole,
        values,
        texts,
    })
}

/// The whole values of `text` (a list or an `a:b:step` range) as exact
/// integers, where they are written as integers; else as `values` reads.
fn whole_texts(text: &str, values: &[f64]) -> Vec<String> {
    let int = |t: &str| t.trim().parse::<i128>().ok();
    let parts: Vec<&str> = text.split(if text.contains(':') { ':' } else { ',' }).collect();
    if text.contains(':')
        && let [Some(a), Some(_), Some(step)] = [int(parts[0]), int(parts[1]), int(parts[2])]
    {
        return (0..values.len() as i128).map(|i| (a + i * step).to_string()).collect();
    }
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| match parts.get(i).and_then(|t| int(t)) {
            Some(n) if !text.contains(':') => n.to_string(),
            _ => value_text(v, true),
        })
        .collect()
}

/// `path` with each array index written as its plain number (`[+0]`,
/// `[00]`: `[0]`), so a field has one spelling; an index that is no
/// number is left as written (the registry refuses it).
fn canonical_path(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut rest = path;
    while let Some(open) = rest.find('[') {
        out.push_str(&rest[..=open]);
        rest = &rest[open + 1..];
        let Some(close) = rest.find(']') else { break };
        let index = &rest[..close];
        match index.trim().parse::<u64>() {
            Ok(n) => out.push_str(&n.to_string()),
            Err(_) => out.push_str(index),
        }
        rest = &rest[close..];
    }
    out.push_str(rest);
    out
}

/// The registry's entry for `path`, which must hold a number.
fn number_field(flag: &str, arg: &str, path: &str) -> Result<FieldInfo, InputError> {
    let field = lookup(path).ok_or_else(|| {
        bad(
            flag,
            arg,
            crate::scenario::with_suggestion(format!("`{path}` is not a scenario field"), path),
            "a field of `greyhound-sim scenario --fields`",
        )
    })?;
    if !field.ty.is_number() {
        return Err(bad(
            flag,
            arg,
            format!("`{path}` is {}, not a number", field.ty.name()),
            "a field that holds a number (`greyhound-sim scenario --fields`)",
        ));
    }
    Ok(field)
}

/// A finite number.
fn number(flag: &str, arg: &str, text: &str) -> Result<f64, InputError> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(flag, arg, format!("`{}` is not a number", text.trim()), FORM))
}

fn list(flag: &str, arg: &str, text: &str) -> Result<Vec<f64>, InputError> {
    let values: Vec<f64> = text
        .split(',')
        .map(|t| number(flag, arg, t))
        .collect::<Result<_, _>>()?;
    if values.len() > MAX_POINTS {
        return Err(bad(
            flag,
            arg,
            format!("{} values", values.len()),
            format!("at most {MAX_POINTS}"),
        ));
    }
    Ok(values)
}

/// `a:b:step`: a, a + step, ... up to b (included within 1e-9).
fn range(flag: &str, arg: &str, text: &str) -> Result<Vec<f64>, InputError> {
    let parts: Vec<&str> = text.split(':').collect();
    let [a, b, step] = parts[..] else {
        return Err(bad(flag, arg, format!("`{text}` is not a:b:step"), FORM));
    };
    let (a, b, step) = (number(flag, arg, a)?, number(flag, arg, b)?, number(flag, arg, step)?);
    if step == 0.0 || (b - a) * step < 0.0 {
        return Err(bad(
            flag,
            arg,
            format!("step {step} never goes from {a} to {b}"),
            "a step that is not zero and has the sign of b - a",
        ));
    }
    let steps = ((b - a) / step + 1e-9).floor();
    if steps + 1.0 > MAX_POINTS as f64 {
        return Err(bad(
            flag,
            arg,
            format!("{} values", steps + 1.0),
            format!("at most {MAX_POINTS}"),
        ));
    }
    Ok((0..=steps as usize)
        .map(|i| {
            let v = a + i as f64 * step;
            // The shortest decimal near it: 0.1 x 3 is 0.3, not 0.30000000000000004.
            let tidy: f64 = format!("{v:.9}").parse().unwrap_or(v);
            if (tidy - b).abs() <= 1e-9 { b } else { tidy }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(arg: &str) -> Result<Vec<f64>, InputError> {
        parse("--vary", arg).map(|f| f.values)
    }

    #[test]
    fn lists_and_ranges_give_their_values() {
        assert_eq!(values("lure.target_separation=5,10,15").unwrap(), [5.0, 10.0, 15.0]);
        assert_eq!(
            values("lure.target_separation=5:15:2.5").unwrap(),
            [5.0, 7.5, 10.0, 12.5, 15.0]
        );
        // b off the steps: not included; on them within 1e-9: included.
        assert_eq!(
            values("lure.target_separation=5:14:2.5").unwrap(),
            [5.0, 7.5, 10.0, 12.5]
        );
        assert_eq!(values("model.grip=0.1:0.3:0.1").unwrap(), [0.1, 0.2, 0.3]);
        assert_eq!(values("boxes.angle=3:-3:-3").unwrap(), [3.0, 0.0, -3.0]);
        assert_eq!(values("boxes.angle=2:2:1").unwrap(), [2.0]);
        let f = parse("--vary", "lure.rules[3].speed=16,17").unwrap();
        assert_eq!((f.unit, f.text(1)), ("m/s", "17".to_string()));
        assert_eq!(parse("--vary", "boxes.rail_clearance=0.75").unwrap().text(0), "0.75");
        // Whole numbers exactly as written, past 2^53 too.
        let seeds = parse("--vary", "simulation.seed=9007199254740993,9007199254740995").unwrap();
        assert_eq!(seeds.texts, ["9007199254740993", "9007199254740995"]);
        let seeds = parse("--vary", "simulation.seed=9007199254740993:9007199254740997:2").unwrap();
        assert_eq!(
            seeds.texts,
            ["9007199254740993", "9007199254740995", "9007199254740997"]
        );
        // One spelling of an index.
        assert_eq!(
            parse("--vary", "lure.rules[+03].speed=16").unwrap().path,
            "lure.rules[3].speed"
        );
    }

    #[test]
    fn bad_values_name_the_flag_and_the_value() {
        let cases = [
            ("track.nonsense=1,2", "is not a scenario field"),
            ("track.name=1,2", "is text, not a number"),
            ("lure.target_separation=5:15:0", "never goes"),
            ("lure.target_separation=15:5:1", "never goes"),
            ("lure.target_separation=5,x", "`x` is not a number"),
            ("lure.target_separation=1:5", "is not a:b:step"),
            ("lure.target_separation=0:20000:1", "20001 values"),
            ("boxes.count=6,7.5", "whole number, not 7.5"),
            ("lure.target_separation", "has no `=`"),
            (
                "lure.target_separation=5:5.0000000001:0.00000000001",
                "the step is too small",
            ),
        ];
        for (arg, what) in cases {
            let e = parse("--vary", arg).unwrap_err().to_string();
            assert!(e.contains(&format!("--vary {arg}")) && e.contains(what), "{arg}: {e}");
        }
    }
}

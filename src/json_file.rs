//! Typed reads of the JSON files the program writes (a race's or a batch's
//! `summary.json`): the text deserialised into the writer's own type, an
//! error naming the field by its path in the file (`shard`, `build.commit`,
//! `runners[2].place`), what is wrong with it, and what the writer puts
//! there.

use crate::error::InputError;
use serde::de::DeserializeOwned;

/// `text`, the file `file` written by `writer` (e.g. "a batch of this
/// version"), as a `T`. `allowed` gives, per top-level field, what that
/// field holds, for the message (other fields: "the value … writes").
pub fn parse<T: DeserializeOwned>(
    file: &str,
    text: &str,
    writer: &str,
    allowed: &[(&str, &str)],
) -> Result<T, InputError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let (line, column) = (inner.line(), inner.column());
        // The message without serde_json's own " at line L column C": the
        // location is the error's own.
        let full = inner.to_string();
        let text = full
            .rsplit_once(" at line ")
            .map_or(full.as_str(), |(m, _)| m)
            .to_string();
        // serde reports a missing key at the object holding it: name the key.
        let missing = text.strip_prefix("missing field `").and_then(|m| m.split_once('`'));
        let (field, what, at) = match missing {
            Some((key, _)) if path == "." => (key.to_string(), "is missing".to_string(), None),
            Some((key, _)) => (format!("{path}.{key}"), "is missing".to_string(), None),
            None if path == "." => (
                String::new(),
                format!("is not JSON of this kind ({text})"),
                Some((line, column)),
            ),
            None => (path, format!("is not valid ({text})"), Some((line, column))),
        };
        let top = field.split(['.', '[']).next().unwrap_or_default();
        let allowed = allowed
            .iter()
            .find(|(name, _)| *name == top)
            .map_or_else(|| format!("the value {writer} writes"), |(_, a)| (*a).to_string());
        let message = format!("{what}, not what {writer} writes");
        let error = if field.is_empty() {
            InputError::file(file, message)
        } else {
            InputError::field(file, &field, message, allowed)
        };
        match at {
            Some((line, column)) => error.at(line, column),
            None => error,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    struct Shard {
        #[allow(dead_code)]
        first_seed: u64,
        #[allow(dead_code)]
        build: Build,
    }

    #[derive(Debug, serde::Deserialize)]
    struct Build {
        #[allow(dead_code)]
        commit: String,
    }

    const ALLOWED: [(&str, &str); 1] = [("first_seed", "a whole number >= 0")];

    fn message(text: &str) -> String {
        parse::<Shard>("s/summary.json", text, "a batch", &ALLOWED)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn errors_name_the_field_by_its_path_and_what_belongs_there() {
        let m = message(r#"{"build": {"commit": "abc"}}"#);
        assert_eq!(
            m,
            "s/summary.json: field `first_seed`: is missing, not what a batch writes (allowed: a whole number >= 0)"
        );
        let m = message(r#"{"first_seed": 1, "build": {"commit": 7}}"#);
        assert_eq!(
            m,
            "s/summary.json:1:39: field `build.commit`: is not valid (invalid type: integer `7`, expected a string), \
             not what a batch writes (allowed: the value a batch writes)"
        );
        let m = message(r#""just text""#);
        assert!(
            m.starts_with("s/summary.json:1:11: is not JSON of this kind (invalid type: string"),
            "{m}"
        );
    }
}

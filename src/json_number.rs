//! Values in the JSON files the program writes that serde's defaults would
//! read back wrong: serde_json writes a non-finite `f64` (NaN, a mean over
//! no runners) as `null`, so a reader takes `null` back as NaN instead of
//! refusing its own file; an `Option` the writer always writes (`null` for
//! none) is required, not taken for `None` when the key is missing.

use serde::{Deserialize, Deserializer};

/// Deserializes an `f64` written by serde_json: a number, or `null` for the
/// NaN it was (`#[serde(deserialize_with = "crate::json_number::nan_if_null")]`).
pub fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Deserializes an `Option` that must be present (`null` for `None`):
/// serde takes a missing `Option` field for `None` unless the field has a
/// `deserialize_with`, so this one makes the key required.
pub fn present<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    Option::<T>::deserialize(d)
}

/// NaN: the value of a number a file of an older version left out
/// (`#[serde(default = "crate::json_number::nan")]`).
pub fn nan() -> f64 {
    f64::NAN
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize)]
    struct Mean {
        #[serde(deserialize_with = "super::nan_if_null")]
        value: f64,
    }

    #[test]
    fn a_nan_written_as_null_reads_back_as_nan_and_a_number_as_itself() {
        let text = serde_json::to_string(&Mean { value: f64::NAN }).unwrap();
        assert_eq!(text, r#"{"value":null}"#);
        assert!(serde_json::from_str::<Mean>(&text).unwrap().value.is_nan());
        assert_eq!(serde_json::from_str::<Mean>(r#"{"value":2.5}"#).unwrap().value, 2.5);
        assert!(serde_json::from_str::<Mean>(r#"{"value":"x"}"#).is_err());
    }
}

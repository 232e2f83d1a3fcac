//! What the case study writes besides the figures: files in its output folder, and
//! `summary.json` put together from the studies' parts.

use std::fmt::Write as _;
use std::path::Path;

/// Writes `text` to `name` in `out`.
pub fn write(out: &Path, name: &str, text: &str) -> Result<(), String> {
    std::fs::write(out.join(name), text)
        .map_err(|e| format!("cannot write {}: {e}", out.join(name).display()))
}

/// Merges `part` into `summary`: objects key by key, objects under a key likewise (two studies
/// may add to one key, as the mismatch adds to `collision`); anything else replaces.
pub fn merge(summary: &mut serde_json::Value, part: serde_json::Value) {
    match (summary, part) {
        (serde_json::Value::Object(summary), serde_json::Value::Object(part)) => {
            for (key, value) in part {
                match summary.get_mut(&key) {
                    Some(existing) => merge(existing, value),
                    None => {
                        summary.insert(key, value);
                    }
                }
            }
        }
        (summary, part) => *summary = part,
    }
}

/// The studies' `summary` parts merged into one object, pretty-printed with a final newline.
pub fn summary_text(parts: impl IntoIterator<Item = serde_json::Value>) -> Result<String, String> {
    let mut summary = serde_json::json!({});
    for part in parts {
        merge(&mut summary, part);
    }
    let mut text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    let _ = writeln!(text);
    Ok(text)
}

/// A study's part of `summary.json` from its run under the real sensor: each top-level key's
/// figures go under that key's `real_sensor`, beside the ideal sensor's.
pub fn under_real_sensor(part: serde_json::Value) -> serde_json::Value {
    match part {
        serde_json::Value::Object(map) => map
            .into_iter()
            .map(|(key, value)| (key, serde_json::json!({ "real_sensor": value })))
            .collect::<serde_json::Map<_, _>>()
            .into(),
        other => serde_json::json!({ "real_sensor": other }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_merge_under_shared_keys() {
        let text = summary_text([
            serde_json::json!({ "a": 1, "collision": { "x": 1 } }),
            serde_json::json!({ "collision": { "y": { "z": 2 } } }),
        ])
        .unwrap();
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            value,
            serde_json::json!({ "a": 1, "collision": { "x": 1, "y": { "z": 2 } } })
        );
        assert!(text.ends_with("}\n"));
    }

    #[test]
    fn the_real_sensors_figures_go_beside_the_ideal_ones() {
        let text = summary_text([
            serde_json::json!({ "collision": { "rate": 1.0 } }),
            under_real_sensor(serde_json::json!({ "collision": { "rate": 0.9 } })),
        ])
        .unwrap();
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            value,
            serde_json::json!({ "collision": { "rate": 1.0, "real_sensor": { "rate": 0.9 } } })
        );
    }
}

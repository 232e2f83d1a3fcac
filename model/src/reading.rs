//! What both readers of robot descriptions (robot files and URDFs) share, below both: the
//! largest robot supported, the rounding of a number as written, and the suggestion for a
//! misspelt name.

/// The largest robot supported, in joints: `tests/large_robot.rs` builds one in debug.
pub const MAX_JOINTS: usize = 256;

/// Half a unit in the last significant digit of `v` as written, taken from its shortest
/// decimal form (what a file that wrote it would hold; trailing zeros are not seen, so
/// `0.500` counts as `0.5`): 0.00167 -> 5e-6.
pub(crate) fn half_unit_of_last_digit(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return 0.0;
    }
    // `{:e}` is the shortest round-trip form: `1.67e-3`.
    let text = format!("{:e}", v.abs());
    let Some((mantissa, exponent)) = text.split_once('e') else {
        return 0.0;
    };
    let digits = mantissa.chars().filter(char::is_ascii_digit).count() as i32;
    let exponent: i32 = exponent.parse().unwrap_or(0);
    0.5 * 10f64.powi(exponent - (digits - 1))
}

/// The allowed word a misspelt one most likely meant: at most two edits away.
pub(crate) fn closest<'a>(word: &str, allowed: &[&'a str]) -> Option<&'a str> {
    allowed
        .iter()
        .map(|a| (edit_distance(word, a), *a))
        .filter(|(d, _)| *d <= 2)
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous + usize::from(ca != *cb);
            previous = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(previous + 1);
        }
    }
    row[b.len()]
}

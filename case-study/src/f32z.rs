//! The committed collision datasets' table format, `.f32z` (written by
//! `validation/f32z.py`, whose docstring is the specification): `F32Z`, the row and column
//! counts (u32, little-endian), then one zlib stream of the float32 bit patterns column by
//! column, each as the wrapping difference from the previous row's, with the bytes of all
//! values shuffled (lowest bytes first). Lossless: decoding gives the exact float32 values.

use flate2::read::ZlibDecoder;
use std::io::Read;

/// A decoded table: `rows` x `columns` values, row after row.
pub struct Table {
    pub rows: usize,
    pub columns: usize,
    pub values: Vec<f32>,
}

pub fn decode(bytes: &[u8], name: &str) -> Result<Table, String> {
    let header = bytes
        .get(..12)
        .filter(|h| &h[..4] == b"F32Z")
        .ok_or_else(|| format!("{name}: not an .f32z table"))?;
    let count =
        |k: usize| u32::from_le_bytes([header[k], header[k + 1], header[k + 2], header[k + 3]]);
    let (rows, columns) = (count(4) as usize, count(8) as usize);
    let expected = rows
        .checked_mul(columns)
        .and_then(|n| n.checked_mul(4))
        .ok_or_else(|| format!("{name}: {rows} x {columns} is too large"))?;
    let mut shuffled = Vec::with_capacity(expected);
    ZlibDecoder::new(&bytes[12..])
        .take(expected as u64 + 1)
        .read_to_end(&mut shuffled)
        .map_err(|e| format!("{name}: {e}"))?;
    if shuffled.len() != expected {
        return Err(format!(
            "{name}: {} bytes for {rows} rows of {columns} columns",
            shuffled.len()
        ));
    }
    let n = rows * columns;
    let mut values = vec![0f32; n];
    for c in 0..columns {
        let mut bits = 0u32;
        for r in 0..rows {
            let k = c * rows + r;
            let delta = u32::from_le_bytes([
                shuffled[k],
                shuffled[n + k],
                shuffled[2 * n + k],
                shuffled[3 * n + k],
            ]);
            bits = bits.wrapping_add(delta);
            values[r * columns + c] = f32::from_bits(bits);
        }
    }
    Ok(Table {
        rows,
        columns,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::write::ZlibEncoder;
    use std::io::Write;

    /// The encoding, as `validation/f32z.py` does it, for a test table.
    fn encode(rows: usize, columns: usize, values: &[f32]) -> Vec<u8> {
        let n = rows * columns;
        let mut shuffled = vec![0u8; 4 * n];
        for c in 0..columns {
            let mut previous = 0u32;
            for r in 0..rows {
                let bits = values[r * columns + c].to_bits();
                let delta = bits.wrapping_sub(previous).to_le_bytes();
                previous = bits;
                for (b, byte) in delta.iter().enumerate() {
                    shuffled[b * n + c * rows + r] = *byte;
                }
            }
        }
        let mut out = b"F32Z".to_vec();
        out.extend((rows as u32).to_le_bytes());
        out.extend((columns as u32).to_le_bytes());
        let mut z = ZlibEncoder::new(out, flate2::Compression::best());
        z.write_all(&shuffled).unwrap();
        z.finish().unwrap()
    }

    #[test]
    fn decodes_exactly_what_was_encoded() {
        let values: Vec<f32> = (0..60)
            .map(|k| match k % 3 {
                0 => k as f32 * 0.001,
                1 => -(k as f32).sin() * 4e4,
                _ => f32::from_bits(0x8000_0001 + k),
            })
            .collect();
        let table = decode(&encode(20, 3, &values), "test").unwrap();
        assert_eq!((table.rows, table.columns), (20, 3));
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&table.values), bits(&values));
    }

    #[test]
    fn bad_tables_are_errors() {
        assert!(decode(b"F32", "short").is_err());
        assert!(decode(b"NOPE00000000", "magic").is_err());
        let mut truncated = encode(20, 3, &[1.0; 60]);
        truncated.truncate(truncated.len() - 4);
        assert!(decode(&truncated, "truncated").is_err());
        assert!(decode(&encode(20, 3, &[1.0; 60])[..12], "empty").is_err());
    }
}

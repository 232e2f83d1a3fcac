//! Line and column of a byte of a URDF's text, for messages. roxmltree's `text_pos_at` scans
//! the text from its start on every call, which made reading a large URDF quadratic (10 000
//! links in 1 MiB took 43 s); this table is made once per file, in one pass, and each position
//! costs a binary search and at most one block of bytes.

use crate::diagnostics::Location;

/// Bytes per block of the character-count table.
const BLOCK: usize = 256;

pub struct Positions<'t> {
    text: &'t [u8],
    /// The byte each line starts at: 0, then the byte after each `\n`.
    line_starts: Vec<usize>,
    /// Characters before each block's first byte.
    chars_before_block: Vec<usize>,
}

impl<'t> Positions<'t> {
    pub fn new(text: &'t str) -> Self {
        let text = text.as_bytes();
        let mut line_starts = vec![0];
        line_starts.extend(
            text.iter()
                .enumerate()
                .filter(|(_, &b)| b == b'\n')
                .map(|(i, _)| i + 1),
        );
        let mut chars_before_block = Vec::with_capacity(text.len() / BLOCK + 1);
        let mut chars = 0;
        for block in text.chunks(BLOCK) {
            chars_before_block.push(chars);
            chars += count_chars(block);
        }
        chars_before_block.push(chars);
        Positions {
            text,
            line_starts,
            chars_before_block,
        }
    }

    /// 1-based line and column (in characters, as roxmltree counts them) of `byte`.
    pub fn location(&self, byte: usize) -> Location {
        let byte = byte.min(self.text.len());
        let line = self.line_starts.partition_point(|&start| start <= byte);
        let start = self.line_starts[line - 1];
        Location {
            line,
            column: self.chars_before(byte) - self.chars_before(start) + 1,
        }
    }

    fn chars_before(&self, byte: usize) -> usize {
        let block = byte / BLOCK;
        self.chars_before_block[block] + count_chars(&self.text[block * BLOCK..byte])
    }
}

/// The characters of UTF-8 bytes: those that are not continuation bytes (any slice of the
/// text, cut inside a character or not).
fn count_chars(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| (b & 0xC0) != 0x80).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What roxmltree's own scan gives, the reference.
    fn scanned(text: &str, byte: usize) -> Location {
        let before = &text[..byte];
        Location {
            line: before.matches('\n').count() + 1,
            column: before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1,
        }
    }

    #[test]
    fn every_character_boundary_matches_a_scan_from_the_start() {
        let line = "<link name=\"ä€𝄞\">\r\n  <inertial/>\n\n";
        let text = line.repeat(40);
        let positions = Positions::new(&text);
        for byte in (0..=text.len()).filter(|&b| text.is_char_boundary(b)) {
            assert_eq!(
                positions.location(byte),
                scanned(&text, byte),
                "byte {byte}"
            );
        }
        assert_eq!(positions.location(0), Location { line: 1, column: 1 });
        // Line 2 starts after the first `\n`; the `\r` before it is a character of line 1.
        let second = line.find('\n').unwrap() + 1;
        assert_eq!(positions.location(second), Location { line: 2, column: 1 });
        assert_eq!(
            positions.location(second - 1),
            Location {
                line: 1,
                column: 19
            }
        );
    }
}

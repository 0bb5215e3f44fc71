//! Byte offsets (the checker's spans) to LSP positions and back. An LSP
//! position is a line and a column in UTF-16 code units (the protocol's
//! default encoding), so a line with `≤` or `²` in a comment has fewer
//! columns than bytes.

use lsp_types::{Position, Range};

/// The start of every line of one text, for converting offsets.
#[derive(Debug, Clone)]
pub struct LineIndex {
    /// Byte offset of each line's first character.
    starts: Vec<usize>,
}

impl LineIndex {
    /// The index of `text`.
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// The position of byte `offset` of `text` (clamped to the text, and
    /// down to a character boundary).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let col: usize = text[self.starts[line]..offset]
            .chars()
            .map(char::len_utf16)
            .sum();
        Position::new(line as u32, col as u32)
    }

    /// The range of bytes `start..end` of `text`.
    pub fn range(&self, text: &str, start: usize, end: usize) -> Range {
        Range::new(self.position(text, start), self.position(text, end))
    }

    /// The byte offset of position `p` in `text`: a column past the end of
    /// its line is the line's end, a line past the last is the text's end.
    pub fn offset(&self, text: &str, p: Position) -> usize {
        let Some(&start) = self.starts.get(p.line as usize) else {
            return text.len();
        };
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        let mut units = 0usize;
        for (i, ch) in text[start..line_end].char_indices() {
            if units >= p.character as usize {
                return start + i;
            }
            units += ch.len_utf16();
        }
        line_end
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_utf16_units_and_round_trip() {
        // `≤` is 3 bytes and 1 UTF-16 unit; `𝜏` is 4 bytes and 2 units.
        let text = "a ≤ b\n𝜏 knee\n\nend";
        let ix = LineIndex::new(text);
        let knee = text.find("knee").unwrap();
        assert_eq!(ix.position(text, knee), Position::new(1, 3));
        assert_eq!(ix.offset(text, Position::new(1, 3)), knee);
        let b = text.find('b').unwrap();
        assert_eq!(ix.position(text, b), Position::new(0, 4));
        assert_eq!(ix.offset(text, Position::new(0, 4)), b);
        assert_eq!(ix.position(text, text.len()), Position::new(3, 3));
        assert_eq!(
            ix.offset(text, Position::new(2, 7)),
            text.find("\nend").unwrap()
        );
        assert_eq!(ix.offset(text, Position::new(9, 0)), text.len());
        // Inside a multi-byte character: its start.
        assert_eq!(ix.position(text, 3), Position::new(0, 2));
    }
}

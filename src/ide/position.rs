//! Byte offsets ↔ (line, column) with columns in UTF-16 code units, as the
//! Language Server Protocol counts them by default. Lines come from the
//! diagnostics' [`crate::diagnostics::LineIndex`]; only the column unit differs.

use crate::diagnostics;

/// Line starts of a text, for converting positions.
pub struct LineIndex<'a> {
    text: &'a str,
    lines: diagnostics::LineIndex<'a>,
}

impl<'a> LineIndex<'a> {
    /// The index of `text`.
    pub fn new(text: &'a str) -> Self {
        LineIndex { text, lines: diagnostics::LineIndex::new(text) }
    }

    /// The 0-based line and UTF-16 column of byte `offset` (clamped to the text,
    /// and back to a character boundary).
    pub fn position(&self, offset: usize) -> (u32, u32) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.lines.line_of(offset);
        let start = self.lines.line_range(line).map_or(0, |r| r.start);
        let column: usize = self.text[start..offset].chars().map(char::len_utf16).sum();
        (line as u32, column as u32)
    }

    /// The byte offset of a 0-based line and UTF-16 column; past the end of a
    /// line is its end, past the last line is the end of the text.
    pub fn offset(&self, line: u32, column: u32) -> usize {
        let Some(range) = self.lines.line_range(line as usize) else { return self.text.len() };
        let mut units = 0usize;
        for (i, c) in self.text[range.clone()].char_indices() {
            if units >= column as usize {
                return range.start + i;
            }
            units += c.len_utf16();
        }
        range.end
    }
}

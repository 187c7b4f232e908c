//! User-given text (scenario names, captions, file and column names) as it is counted and
//! shown: what a reader calls a character, and which characters may reorder a line.

use unicode_segmentation::UnicodeSegmentation;

/// Whether `c` is a bidirectional control: it changes the direction of the text after it
/// (U+202E RIGHT-TO-LEFT OVERRIDE prints the rest of a line reversed), so echoed text must
/// show it as an escape and a caption must not hold it.
pub fn is_bidi_control(c: char) -> bool {
    matches!(
        c,
        '\u{061c}' | '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}'
    )
}

/// The characters of `s` as a reader counts them (extended grapheme clusters): "é" written
/// as "e" and a combining accent is one, a flag or a family emoji is one.
pub fn characters(s: &str) -> usize {
    s.graphemes(true).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn characters_are_counted_as_read() {
        assert_eq!(characters("abc"), 3);
        assert_eq!(characters("e\u{301}"), 1);
        assert_eq!(characters("\u{1f468}\u{200d}\u{1f469}\u{200d}\u{1f467}"), 1);
        assert!(is_bidi_control('\u{202e}') && is_bidi_control('\u{2067}'));
        assert!(!is_bidi_control('a') && !is_bidi_control('\u{5d0}'));
    }
}

//! Errors about a kernel declaration, each pointing at the part of the input it is about.

use std::fmt;
use std::ops::Range;

/// Which part of a piece an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PiecePart {
    /// The left breakpoint.
    From,
    /// The right breakpoint.
    To,
    /// The polynomial text; with a byte range inside it when known.
    Body,
}

/// Where in the declaration an error is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Loc {
    /// The declaration as a whole.
    Whole,
    /// Piece `index` (0-based, in declaration order), part `part`.
    Piece {
        /// Index of the piece.
        index: usize,
        /// Which part of it.
        part: PiecePart,
        /// Byte range inside the polynomial text, for [`PiecePart::Body`].
        span: Option<Range<usize>>,
    },
}

/// An error in a kernel declaration. `Display` is the user-facing message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodegenError {
    /// Where it is.
    pub location: Loc,
    /// What is wrong, for a person.
    pub message: String,
}

impl CodegenError {
    pub(crate) fn whole(message: impl Into<String>) -> Self {
        CodegenError {
            location: Loc::Whole,
            message: message.into(),
        }
    }

    pub(crate) fn piece(index: usize, part: PiecePart, message: impl Into<String>) -> Self {
        CodegenError {
            location: Loc::Piece {
                index,
                part,
                span: None,
            },
            message: message.into(),
        }
    }
}

impl fmt::Display for CodegenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CodegenError {}

//! Text fields of the run's CSV outputs (`probes.csv`, `wall_forces.csv`): a name as the scene
//! gives it, quoted (RFC 4180) where it holds a comma, a quote or a line break.

use std::borrow::Cow;

/// `text` as one CSV field.
pub fn field(text: &str) -> Cow<'_, str> {
    if text.contains([',', '"', '\n', '\r']) {
        Cow::Owned(format!("\"{}\"", text.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(text)
    }
}

#[cfg(test)]
mod tests {
    use super::field;

    #[test]
    fn names_with_separators_are_quoted() {
        assert_eq!(field("lid"), "lid");
        assert_eq!(field("inner, rotating"), "\"inner, rotating\"");
        assert_eq!(field("the \"lid\""), "\"the \"\"lid\"\"\"");
    }
}

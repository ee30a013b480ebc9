//! Parsing kernel polynomials from text such as `(1-q)^6 (1+6q+35/3 q^2)`.
//!
//! A kernel shape is a polynomial in the variable `q` with exact rational coefficients. People
//! write it the way a paper or the kernel table does, so the notation here is forgiving where
//! that is safe and strict where it is not. [`parse_polynomial`] turns the text into a [`UPoly`],
//! and [`parse_rational`] reads a rational constant such as a breakpoint (`1/2`, `-3/4`, `2`).
//! Both give a [`ParseError`] instead of panicking, on any input. The error has a byte span and a
//! message that says what was found and what was expected.
//!
//! # Grammar
//!
//! Whitespace (any Unicode whitespace) may appear between tokens and is ignored.
//!
//! ```text
//! expr     = term (("+" | "-") term)*
//! term     = unary (("*" | "/") unary | power)*      -- a bare `power` is implicit multiplication
//! unary    = ("+" | "-")* power
//! power    = atom ("^" unary)?                       -- the exponent must be a constant integer
//! atom     = integer | "q" | "(" expr ")"
//! integer  = [0-9]+                                  -- any size; no decimal point
//! ```
//!
//! Precedence, from loosest to tightest binding:
//!
//! * binary `+` and `-`, left-associative;
//! * `*`, `/` and *juxtaposition* (implicit multiplication: `6q`, `4(1/2 - q)`,
//!   `(1-q)^6 (1+6q)`, `q q`, `2 3`). All three have **the same precedence and are
//!   left-associative**, so `35/3 q^2` is `(35/3)·q²` and `1/2q` is `(1/2)·q`. That is how the
//!   kernel table writes coefficients. Note that `1/2q` does *not* mean `1/(2q)`, which would not
//!   be a polynomial anyway. An implicit factor never starts with a sign: `2 - q` and `2 -q` are
//!   both the difference `2 − q`, never `2·(−q)`;
//! * unary `-` and `+` (repeatable, `--q` is `q`);
//! * `^`, right-associative, binding tighter than unary minus: `-q^2` is `−(q²)`, and `2^3^2` is
//!   `2⁹`.
//!
//! # What is rejected
//!
//! * Empty input (`"empty kernel expression"`).
//! * Decimals: `0.5` is rejected with a suggested fraction (`write 1/2 instead of 0.5`). A
//!   fraction is just division of constants: `35/3`, `(1/2)`.
//! * Any name other than `q`: `x`, `r`, `sqrt`, `exp`, `π` (``unknown name `sqrt`: a kernel is a
//!   polynomial in `q` ``). The span covers only the name, so for `sqrt(q)` it is `sqrt`.
//! * Exponents that are not constant non-negative integers (`q^-1`, `q^q`, `q^(1/2)`), or are
//!   larger than [`MAX_EXPONENT`]. The exponent may be any constant expression with an integer
//!   value, e.g. `q^(1+1)`. A decimal exponent like `q^0.5` gets the exponent message. Beware
//!   that `q^1/2` is `(q¹)/2` by the usual precedence.
//! * Division by anything that is not a non-zero constant. The divisor may be any constant
//!   expression (`(1-q)/4`, `q/(2*3)`). `1/q` and `1/(1-q)` give ``division by a polynomial in `q`
//!   is not a polynomial``. `1/0` and `1/(1-1)` give `division by zero`. Whether a divisor is
//!   constant depends on its *value*, so `1/(q-q+2)` is allowed.
//! * Unbalanced parentheses (the span is the unmatched `(` or `)`), trailing tokens, and any other
//!   character (the span is that character). Common look-alikes get a hint: superscripts (`q²`:
//!   "write powers with `^`, as in `q^2`"), the Unicode minus `−`, `·`, `×`, `÷`, `√`,
//!   and brackets.
//! * Inputs whose result or intermediate values would be absurdly large: degree above
//!   [`MAX_DEGREE`], a coefficient above [`MAX_BITS`] bits (numerator plus denominator), or
//!   nesting deeper than [`MAX_NESTING`]. These limits are far beyond any real kernel. They bound
//!   the time and memory the parser can use, and they keep deep nesting from overflowing the stack.
//!
//! Spans are byte ranges into the input, always on `char` boundaries. They are non-empty whenever
//! the input is. When the input ends too early, the span is the last token (e.g. the dangling `+`
//! in `1 +`).

use crate::poly::UPoly;
use crate::rational::{display, Q};
use num_bigint::BigInt;
use num_traits::{Signed, ToPrimitive, Zero};
use std::fmt;
use std::ops::Range;

/// The largest exponent allowed after `^`.
pub const MAX_EXPONENT: u32 = 64;
/// The largest degree in `q` allowed for the result or any intermediate value.
pub const MAX_DEGREE: usize = 128;
/// The largest size of a coefficient allowed anywhere, in bits of numerator plus denominator
/// (about 1,200 decimal digits).
pub const MAX_BITS: u64 = 1 << 12;
/// The deepest nesting of parentheses and exponents allowed.
pub const MAX_NESTING: usize = 100;

/// Why some text is not a valid kernel polynomial (or rational), and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// Byte range in the text of the offending part, on `char` boundaries. It is non-empty
    /// whenever the text is. When the input ends too early, it is the last token.
    pub span: Range<usize>,
    /// User-facing message: what was found and what was expected, e.g.
    /// "expected a number, `q` or `(`, found `)`".
    pub message: String,
}

impl ParseError {
    fn new(span: Range<usize>, message: impl Into<String>) -> Self {
        ParseError {
            span,
            message: message.into(),
        }
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} (at characters {}..{})",
            self.message, self.span.start, self.span.end
        )
    }
}

impl std::error::Error for ParseError {}

/// Parses a polynomial in `q` written as text, e.g. `(1-q)^6 (1+6q+35/3 q^2)`. See the
/// [module docs](self) for the grammar and for what is rejected.
pub fn parse_polynomial(text: &str) -> Result<UPoly, ParseError> {
    if text.trim().is_empty() {
        return Err(ParseError::new(0..text.len(), "empty kernel expression"));
    }
    Ok(parse_all(text)?.poly)
}

/// Parses a rational constant such as a breakpoint: `0`, `1/2`, `-3/4`, `2`.
///
/// It uses the same grammar as [`parse_polynomial`], so any constant expression is accepted
/// (`(1/2)`, `1 - 1/3`). An expression that depends on `q` is rejected, with the span covering
/// the whole expression.
pub fn parse_rational(text: &str) -> Result<Q, ParseError> {
    if text.trim().is_empty() {
        return Err(ParseError::new(
            0..text.len(),
            "empty number: expected a rational number such as `1/2`",
        ));
    }
    let value = parse_all(text)?;
    if value.poly.degree().unwrap_or(0) > 0 {
        return Err(ParseError::new(
            value.span,
            "expected a rational number such as `1/2`, found a polynomial in `q`",
        ));
    }
    Ok(value.poly.coeff(0))
}

/// Parses the whole (non-blank) text as one expression.
fn parse_all(text: &str) -> Result<Value, ParseError> {
    let (tokens, lex_error) = lex(text);
    let mut parser = Parser {
        text,
        tokens,
        lex_error,
        pos: 0,
        depth: 0,
    };
    let value = parser.parse_expr()?;
    match parser.peek()? {
        None => Ok(value),
        Some((Kind::RParen, span)) => Err(ParseError::new(
            span,
            "unmatched `)`: there is no `(` before it to close",
        )),
        Some((_, span)) => Err(ParseError::new(
            span.clone(),
            format!(
                "expected an operator or the end of the input, found {}",
                snippet(text, span)
            ),
        )),
    }
}

// ---------------------------------------------------------------------------------------------
// Lexer
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Number,
    Q,
    Name,
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
}

#[derive(Clone, Debug)]
struct Token {
    kind: Kind,
    span: Range<usize>,
    /// The value of a `Number` token.
    value: Option<BigInt>,
}

/// The end of the run of chars from byte `from` (a char boundary) that satisfy `pred`.
fn scan(text: &str, from: usize, pred: impl Fn(char) -> bool) -> usize {
    text.get(from..)
        .and_then(|rest| rest.char_indices().find(|&(_, c)| !pred(c)))
        .map_or(text.len(), |(k, _)| from + k)
}

/// Splits the text into tokens. Lexing stops at the first bad character (or decimal), and that
/// error is returned next to the tokens before it. The parser reports it only when it reaches
/// that point, so errors always come out in reading order.
fn lex(text: &str) -> (Vec<Token>, Option<ParseError>) {
    let mut tokens: Vec<Token> = Vec::new();
    let mut i = 0;
    while let Some(c) = text.get(i..).and_then(|rest| rest.chars().next()) {
        let next = i + c.len_utf8();
        let single = move |kind| Token {
            kind,
            span: i..next,
            value: None,
        };
        let token = match c {
            c if c.is_whitespace() => {
                i = next;
                continue;
            }
            '+' => single(Kind::Plus),
            '-' => single(Kind::Minus),
            '*' => single(Kind::Star),
            '/' => single(Kind::Slash),
            '^' => single(Kind::Caret),
            '(' => single(Kind::LParen),
            ')' => single(Kind::RParen),
            '0'..='9' => {
                let end = scan(text, i, |c| c.is_ascii_digit());
                if text[end..].starts_with('.') {
                    let after_caret = tokens.last().is_some_and(|t| t.kind == Kind::Caret);
                    return (tokens, Some(decimal_error(text, i, end, after_caret)));
                }
                match BigInt::parse_bytes(&text.as_bytes()[i..end], 10) {
                    Some(n) => Token {
                        kind: Kind::Number,
                        span: i..end,
                        value: Some(n),
                    },
                    None => {
                        return (
                            tokens,
                            Some(ParseError::new(i..end, "this is not a valid integer")),
                        )
                    }
                }
            }
            '.' if text[next..].starts_with(|c: char| c.is_ascii_digit()) => {
                let after_caret = tokens.last().is_some_and(|t| t.kind == Kind::Caret);
                return (tokens, Some(decimal_error(text, i, i, after_caret)));
            }
            c if c.is_alphabetic() || c == '_' => {
                let end = scan(text, i, |c| {
                    c.is_alphabetic() || c.is_ascii_digit() || c == '_'
                });
                Token {
                    kind: if &text[i..end] == "q" {
                        Kind::Q
                    } else {
                        Kind::Name
                    },
                    span: i..end,
                    value: None,
                }
            }
            _ => return (tokens, Some(bad_character(text, i, c))),
        };
        i = token.span.end;
        tokens.push(token);
    }
    (tokens, None)
}

/// The error for a decimal number that starts at byte `start`, with its `.` at byte `dot`.
fn decimal_error(text: &str, start: usize, dot: usize, after_caret: bool) -> ParseError {
    let end = scan(text, dot + 1, |c| c.is_ascii_digit());
    let span = start..end;
    let written = &text[span.clone()];
    if after_caret {
        return ParseError::new(
            span,
            format!("the exponent must be a non-negative integer, found `{written}`"),
        );
    }
    let digits = format!("{}{}", &text[start..dot], &text[dot + 1..end]);
    let frac_len = end - dot - 1;
    let exact = if written.len() <= 40 {
        BigInt::parse_bytes(digits.as_bytes(), 10)
            .map(|n| Q::new(n, num_traits::pow(BigInt::from(10), frac_len)))
    } else {
        None
    };
    let message = match exact {
        Some(x) => format!(
            "decimal numbers are not exact: write {} instead of {written}",
            display(&x)
        ),
        None => "decimal numbers are not exact: write them as fractions such as 1/2".to_string(),
    };
    ParseError::new(span, message)
}

/// `⁰`…`⁹` and `⁻` as their ASCII counterparts.
fn superscript_char(c: char) -> Option<char> {
    Some(match c {
        '⁰' => '0',
        '¹' => '1',
        '²' => '2',
        '³' => '3',
        '⁴' => '4',
        '⁵' => '5',
        '⁶' => '6',
        '⁷' => '7',
        '⁸' => '8',
        '⁹' => '9',
        '⁻' => '-',
        _ => return None,
    })
}

/// The error for a character `c` at byte `i` that starts no token, with a hint for look-alikes.
fn bad_character(text: &str, i: usize, c: char) -> ParseError {
    let next = i + c.len_utf8();
    if superscript_char(c).is_some() {
        let end = scan(text, i, |c| superscript_char(c).is_some());
        let run = &text[i..end];
        let ascii: String = run.chars().filter_map(superscript_char).collect();
        let what = if run.chars().count() > 1 {
            "characters"
        } else {
            "character"
        };
        return ParseError::new(
            i..end,
            format!("unexpected {what} `{run}`: write powers with `^`, as in `q^{ascii}`"),
        );
    }
    let hint = match c {
        '−' | '–' | '—' | '‐' | '‒' => ": write the minus sign as the ASCII `-`",
        '·' | '⋅' | '∙' | '×' => ": write multiplication as `*` or by juxtaposition (`6q`)",
        '÷' | '∕' | '⁄' => ": write division as `/`",
        '[' | ']' | '{' | '}' => ": use round parentheses `(` and `)`",
        '√' | '∛' => ": a kernel is a polynomial in `q`, and roots are not polynomials",
        _ => "",
    };
    ParseError::new(i..next, format!("unexpected character `{c}`{hint}"))
}

/// The text of `span`, in backticks, shortened if long.
fn snippet(text: &str, span: Range<usize>) -> String {
    let s = text.get(span).unwrap_or("");
    if s.chars().count() > 32 {
        let head: String = s.chars().take(32).collect();
        format!("`{head}…`")
    } else {
        format!("`{s}`")
    }
}

// ---------------------------------------------------------------------------------------------
// Parser
// ---------------------------------------------------------------------------------------------

/// A parsed subexpression and the byte range of text it came from.
#[derive(Debug)]
struct Value {
    poly: UPoly,
    span: Range<usize>,
}

#[derive(Debug)]
struct Parser<'a> {
    text: &'a str,
    tokens: Vec<Token>,
    /// The lexical error that follows the last token, if lexing stopped early.
    lex_error: Option<ParseError>,
    pos: usize,
    depth: usize,
}

/// Size of the largest coefficient: bits of numerator plus bits of denominator.
fn bits(p: &UPoly) -> u64 {
    p.coeffs()
        .iter()
        .map(|c| c.numer().bits() + c.denom().bits())
        .max()
        .unwrap_or(0)
}

fn degree(p: &UPoly) -> usize {
    p.degree().unwrap_or(0)
}

fn too_large_degree(span: Range<usize>) -> ParseError {
    ParseError::new(
        span,
        format!("the expression is too large: its degree in `q` would exceed {MAX_DEGREE}"),
    )
}

fn too_large_numbers(span: Range<usize>) -> ParseError {
    ParseError::new(
        span,
        format!("the expression is too large: its numbers would exceed {MAX_BITS} bits"),
    )
}

/// Checks a computed value against the size limits.
fn checked(poly: UPoly, span: Range<usize>) -> Result<Value, ParseError> {
    if degree(&poly) > MAX_DEGREE {
        return Err(too_large_degree(span));
    }
    if bits(&poly) > MAX_BITS {
        return Err(too_large_numbers(span));
    }
    Ok(Value { poly, span })
}

impl Parser<'_> {
    /// The next token's kind and span. At the end of the tokens this is the lexical error if
    /// there was one, and `None` otherwise.
    fn peek(&self) -> Result<Option<(Kind, Range<usize>)>, ParseError> {
        match self.tokens.get(self.pos) {
            Some(t) => Ok(Some((t.kind, t.span.clone()))),
            None => match &self.lex_error {
                Some(e) => Err(e.clone()),
                None => Ok(None),
            },
        }
    }

    /// Consumes the next token (the caller has peeked it).
    fn bump(&mut self) -> Option<Token> {
        let t = self.tokens.get(self.pos).cloned();
        self.pos += 1;
        t
    }

    /// The span to blame when the input ends too early: the last token.
    fn end_span(&self) -> Range<usize> {
        self.tokens
            .last()
            .map_or(0..self.text.len(), |t| t.span.clone())
    }

    /// "`+`" for the token before the current one, if any.
    fn previous_text(&self) -> Option<String> {
        let t = self.tokens.get(self.pos.checked_sub(1)?)?;
        Some(snippet(self.text, t.span.clone()))
    }

    fn parse_expr(&mut self) -> Result<Value, ParseError> {
        let mut acc = self.parse_term()?;
        while let Some((kind @ (Kind::Plus | Kind::Minus), _)) = self.peek()? {
            self.bump();
            let rhs = self.parse_term()?;
            let span = acc.span.start..rhs.span.end;
            let poly = if kind == Kind::Plus {
                &acc.poly + &rhs.poly
            } else {
                &acc.poly - &rhs.poly
            };
            acc = checked(poly, span)?;
        }
        Ok(acc)
    }

    fn parse_term(&mut self) -> Result<Value, ParseError> {
        let mut acc = self.parse_unary()?;
        loop {
            let rhs = match self.peek()? {
                Some((Kind::Star, _)) => {
                    self.bump();
                    self.parse_unary()?
                }
                Some((Kind::Slash, _)) => {
                    self.bump();
                    let divisor = self.parse_unary()?;
                    let span = acc.span.start..divisor.span.end;
                    let c = constant_divisor(&divisor)?;
                    acc = checked(acc.poly.scale(&c.recip()), span)?;
                    continue;
                }
                // Implicit multiplication: a factor that starts with a number, `q`, a name or
                // `(` (never a sign, so that `2 - q` stays a difference).
                Some((Kind::Number | Kind::Q | Kind::Name | Kind::LParen, _)) => {
                    self.parse_power()?
                }
                _ => break,
            };
            let span = acc.span.start..rhs.span.end;
            if degree(&acc.poly) + degree(&rhs.poly) > MAX_DEGREE {
                return Err(too_large_degree(span));
            }
            if bits(&acc.poly) + bits(&rhs.poly) > MAX_BITS {
                return Err(too_large_numbers(span));
            }
            acc = checked(&acc.poly * &rhs.poly, span)?;
        }
        Ok(acc)
    }

    /// Signs, then a power. All recursion passes through here, so this is where the
    /// nesting depth is limited.
    fn parse_unary(&mut self) -> Result<Value, ParseError> {
        if self.depth >= MAX_NESTING {
            let span = self.peek()?.map_or_else(|| self.end_span(), |(_, s)| s);
            return Err(ParseError::new(
                span,
                format!("the expression is nested too deeply (more than {MAX_NESTING} levels)"),
            ));
        }
        self.depth += 1;
        let result = self.parse_unary_inner();
        self.depth -= 1;
        result
    }

    fn parse_unary_inner(&mut self) -> Result<Value, ParseError> {
        let mut negative = false;
        let mut start = None;
        while let Some((kind @ (Kind::Plus | Kind::Minus), span)) = self.peek()? {
            self.bump();
            start.get_or_insert(span.start);
            negative ^= kind == Kind::Minus;
        }
        let value = self.parse_power()?;
        let span = start.unwrap_or(value.span.start)..value.span.end;
        let poly = if negative { -value.poly } else { value.poly };
        Ok(Value { poly, span })
    }

    fn parse_power(&mut self) -> Result<Value, ParseError> {
        let base = self.parse_atom()?;
        let Some((Kind::Caret, _)) = self.peek()? else {
            return Ok(base);
        };
        self.bump();
        let exponent = self.parse_unary()?;
        let span = base.span.start..exponent.span.end;
        let k = self.exponent_value(&exponent)?;
        if degree(&base.poly).saturating_mul(k as usize) > MAX_DEGREE {
            return Err(too_large_degree(span));
        }
        if bits(&base.poly).saturating_mul(u64::from(k)) > MAX_BITS {
            return Err(too_large_numbers(span));
        }
        checked(base.poly.pow(k), span)
    }

    /// The value of an exponent: a constant integer in `0..=MAX_EXPONENT`.
    fn exponent_value(&self, exponent: &Value) -> Result<u32, ParseError> {
        let not_integer = || {
            ParseError::new(
                exponent.span.clone(),
                format!(
                    "the exponent must be a non-negative integer, found {}",
                    snippet(self.text, exponent.span.clone())
                ),
            )
        };
        if degree(&exponent.poly) > 0 {
            return Err(not_integer());
        }
        let c = exponent.poly.coeff(0);
        if !c.is_integer() || c.is_negative() {
            return Err(not_integer());
        }
        match c.to_integer().to_u32() {
            Some(k) if k <= MAX_EXPONENT => Ok(k),
            _ => Err(ParseError::new(
                exponent.span.clone(),
                format!(
                    "the exponent {} is too large: at most {MAX_EXPONENT} is allowed",
                    display(&c)
                ),
            )),
        }
    }

    fn parse_atom(&mut self) -> Result<Value, ParseError> {
        let Some((kind, span)) = self.peek()? else {
            let after = self
                .previous_text()
                .map_or(String::new(), |p| format!(" after {p}"));
            return Err(ParseError::new(
                self.end_span(),
                format!("expected a number, `q` or `(`{after}, found the end of the input"),
            ));
        };
        match kind {
            Kind::Number => {
                let value = self
                    .bump()
                    .and_then(|t| t.value)
                    .map_or_else(Q::zero, Q::from_integer);
                checked(UPoly::constant(value), span)
            }
            Kind::Q => {
                self.bump();
                Ok(Value {
                    poly: UPoly::x(),
                    span,
                })
            }
            Kind::Name => Err(unknown_name(self.text, span)),
            Kind::LParen => {
                self.bump();
                let inner = self.parse_expr()?;
                match self.peek()? {
                    Some((Kind::RParen, close)) => {
                        self.bump();
                        Ok(Value {
                            poly: inner.poly,
                            span: span.start..close.end,
                        })
                    }
                    None => Err(ParseError::new(
                        span,
                        "unmatched `(`: the input ends before a `)` closes it",
                    )),
                    Some((_, other)) => Err(ParseError::new(
                        other.clone(),
                        format!(
                            "expected `)` or an operator, found {}",
                            snippet(self.text, other)
                        ),
                    )),
                }
            }
            Kind::Plus | Kind::Minus | Kind::Star | Kind::Slash | Kind::Caret | Kind::RParen => {
                let found = snippet(self.text, span.clone());
                let previous = self.previous_text();
                let after = previous
                    .as_ref()
                    .map_or(String::new(), |p| format!(" after {p}"));
                let hint = if kind == Kind::Star && previous.as_deref() == Some("`*`") {
                    " (`**` is not an operator: write powers as `q^2`)"
                } else {
                    ""
                };
                Err(ParseError::new(
                    span,
                    format!("expected a number, `q` or `(`{after}, found {found}{hint}"),
                ))
            }
        }
    }
}

/// The value of a divisor, which must be a non-zero constant.
fn constant_divisor(divisor: &Value) -> Result<Q, ParseError> {
    if degree(&divisor.poly) > 0 {
        return Err(ParseError::new(
            divisor.span.clone(),
            "division by a polynomial in `q` is not a polynomial",
        ));
    }
    let c = divisor.poly.coeff(0);
    if c.is_zero() {
        return Err(ParseError::new(divisor.span.clone(), "division by zero"));
    }
    Ok(c)
}

/// The error for a name other than `q`.
fn unknown_name(text: &str, span: Range<usize>) -> ParseError {
    let name = text.get(span.clone()).unwrap_or("");
    let hint = match name.strip_prefix('q') {
        Some(digits) if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) => {
            format!(" (for a power write `q^{digits}`)")
        }
        _ if name == "Q" => " (the variable is a lowercase `q`)".to_string(),
        _ => String::new(),
    };
    ParseError::new(
        span.clone(),
        format!(
            "unknown name {}: a kernel is a polynomial in `q`{hint}",
            snippet(text, span)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rational::{q, qi};
    use num_traits::One;
    use proptest::prelude::*;

    /// A polynomial from integer coefficients, lowest degree first.
    fn ints(c: &[i64]) -> UPoly {
        UPoly::new(c.iter().map(|&n| qi(n)).collect())
    }

    /// A polynomial from `(numerator, denominator)` coefficients, lowest degree first.
    fn fracs(c: &[(i64, i64)]) -> UPoly {
        UPoly::new(c.iter().map(|&(n, d)| q(n, d)).collect())
    }

    /// Coefficients of `(a + b q)ⁿ` by the binomial theorem: `C(n,k) a^(n−k) b^k`.
    fn binomial(a: Q, b: Q, n: usize) -> Vec<Q> {
        let mut out = Vec::new();
        let mut choose = Q::one();
        for k in 0..=n {
            out.push(&choose * num_traits::pow(a.clone(), n - k) * num_traits::pow(b.clone(), k));
            choose = choose * qi((n - k) as i64) / qi(k as i64 + 1);
        }
        out
    }

    /// Product of coefficient lists (a plain convolution, independent of `UPoly`'s `*`).
    fn convolve(a: &[Q], b: &[Q]) -> Vec<Q> {
        let mut out = vec![Q::zero(); a.len() + b.len() - 1];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                out[i + j] += x * y;
            }
        }
        out
    }

    /// `Σ cᵢ · listᵢ`, coefficient-wise.
    fn combine(terms: &[(Q, Vec<Q>)]) -> UPoly {
        let n = terms.iter().map(|(_, l)| l.len()).max().unwrap_or(0);
        let mut out = vec![Q::zero(); n];
        for (c, list) in terms {
            for (k, x) in list.iter().enumerate() {
                out[k] += c * x;
            }
        }
        UPoly::new(out)
    }

    fn parse(text: &str) -> UPoly {
        match parse_polynomial(text) {
            Ok(p) => p,
            Err(e) => panic!("{text:?} failed to parse: {e}"),
        }
    }

    /// `∫₀¹ k(q) q dq` over the pieces `(from, to, k)`; the table's `C` is `1 / (2π · this)`.
    fn moment(pieces: &[(Q, Q, &UPoly)]) -> Q {
        pieces
            .iter()
            .map(|(a, b, p)| p.shift(1).integrate(a, b))
            .fold(Q::zero(), |x, y| x + y)
    }

    #[test]
    fn wendland_kernels() {
        let w2 = parse("(1-q)^4(1+4q)");
        assert_eq!(w2, ints(&[1, 0, -10, 20, -15, 4]));
        let w2_binomial = convolve(&binomial(qi(1), qi(-1), 4), &[qi(1), qi(4)]);
        assert_eq!(w2, UPoly::new(w2_binomial));

        let w4 = parse("(1-q)^6 (1+6q+35/3 q^2)");
        let w4_expected = fracs(&[
            (1, 1),
            (0, 1),
            (-28, 3),
            (0, 1),
            (70, 1),
            (-448, 3),
            (140, 1),
            (-64, 1),
            (35, 3),
        ]);
        assert_eq!(w4, w4_expected);
        let w4_binomial = convolve(&binomial(qi(1), qi(-1), 6), &[qi(1), qi(6), q(35, 3)]);
        assert_eq!(w4, UPoly::new(w4_binomial));

        let w6 = parse("(1-q)^8(1+8q+25q^2+32q^3)");
        let w6_expected = ints(&[1, 0, -11, 0, 66, 0, -462, 1056, -1155, 704, -231, 32]);
        assert_eq!(w6, w6_expected);
        let w6_binomial = convolve(&binomial(qi(1), qi(-1), 8), &[qi(1), qi(8), qi(25), qi(32)]);
        assert_eq!(w6, UPoly::new(w6_binomial));

        // The table's normalisations: C = 7/π, 9/π, 78/(7π)  ⇔  ∫ k q dq = 1/14, 1/18, 7/156.
        let (zero, one) = (qi(0), qi(1));
        assert_eq!(moment(&[(zero.clone(), one.clone(), &w2)]), q(1, 14));
        assert_eq!(moment(&[(zero.clone(), one.clone(), &w4)]), q(1, 18));
        assert_eq!(moment(&[(zero, one, &w6)]), q(7, 156));
    }

    #[test]
    fn spline_and_poly6_kernels() {
        let one_minus_q = |n| binomial(qi(1), qi(-1), n);

        let cubic0 = parse("(1-q)^3 - 4(1/2-q)^3");
        let cubic1 = parse("(1-q)^3");
        assert_eq!(cubic0, fracs(&[(1, 2), (0, 1), (-3, 1), (3, 1)]));
        assert_eq!(
            cubic0,
            combine(&[
                (qi(1), one_minus_q(3)),
                (qi(-4), binomial(q(1, 2), qi(-1), 3))
            ])
        );
        assert_eq!(cubic1, ints(&[1, -3, 3, -1]));

        let quintic0 = parse("(1-q)^5 - 6(2/3-q)^5 + 15(1/3-q)^5");
        let quintic1 = parse("(1-q)^5 - 6(2/3-q)^5");
        let quintic2 = parse("(1-q)^5");
        assert_eq!(
            quintic0,
            fracs(&[(22, 81), (0, 1), (-20, 9), (0, 1), (10, 1), (-10, 1)])
        );
        assert_eq!(
            quintic0,
            combine(&[
                (qi(1), one_minus_q(5)),
                (qi(-6), binomial(q(2, 3), qi(-1), 5)),
                (qi(15), binomial(q(1, 3), qi(-1), 5)),
            ])
        );
        assert_eq!(
            quintic1,
            fracs(&[(17, 81), (25, 27), (-70, 9), (50, 3), (-15, 1), (5, 1)])
        );
        assert_eq!(quintic2, ints(&[1, -5, 10, -10, 5, -1]));

        let poly6 = parse("(1-q^2)^3");
        assert_eq!(poly6, ints(&[1, 0, -3, 0, 3, 0, -1]));

        // The table's normalisations: C = 80/(7π), 15309/(478π), 4/π.
        let third = |n| q(n, 3);
        let half = q(1, 2);
        let cubic = [(qi(0), half.clone(), &cubic0), (half, qi(1), &cubic1)];
        assert_eq!(moment(&cubic), q(7, 160));
        let quintic = [
            (qi(0), third(1), &quintic0),
            (third(1), third(2), &quintic1),
            (third(2), qi(1), &quintic2),
        ];
        assert_eq!(moment(&quintic), q(239, 15309));
        assert_eq!(moment(&[(qi(0), qi(1), &poly6)]), q(1, 8));
    }

    #[test]
    fn precedence_and_implicit_multiplication() {
        assert_eq!(parse("-q^2"), ints(&[0, 0, -1]));
        assert_eq!(parse("(-q)^2"), ints(&[0, 0, 1]));
        assert_eq!(parse("2-q"), ints(&[2, -1]));
        assert_eq!(parse("2 -q"), ints(&[2, -1]));
        assert_eq!(parse("2 - q"), ints(&[2, -1]));
        assert_eq!(parse("1/2q"), fracs(&[(0, 1), (1, 2)]));
        assert_eq!(parse("35/3 q^2"), fracs(&[(0, 1), (0, 1), (35, 3)]));
        assert_eq!(parse("(1-q)(1+q)"), ints(&[1, 0, -1]));
        assert_eq!(parse("q^0"), ints(&[1]));
        assert_eq!(parse("0^0"), ints(&[1]));
        assert_eq!(parse("6q"), ints(&[0, 6]));
        assert_eq!(parse("4(1/2 - q)"), ints(&[2, -4]));
        assert_eq!(parse("q q"), ints(&[0, 0, 1]));
        assert_eq!(parse("q(1-q)"), ints(&[0, 1, -1]));
        assert_eq!(parse("2 3"), ints(&[6]));
        assert_eq!(parse("2*-q"), ints(&[0, -2]));
        assert_eq!(parse("--q"), ints(&[0, 1]));
        assert_eq!(parse("+q"), ints(&[0, 1]));
        assert_eq!(parse("1 - -q"), ints(&[1, 1]));
        assert_eq!(parse("2^3^2"), ints(&[512]));
        assert_eq!(parse("q^2q"), ints(&[0, 0, 0, 1]));
        assert_eq!(parse("q^(1+1)"), ints(&[0, 0, 1]));
        assert_eq!(parse("8/2/2"), ints(&[2]));
        assert_eq!(parse("(1-q)/4"), fracs(&[(1, 4), (-1, 4)]));
        assert_eq!(parse("q/(2*3)"), fracs(&[(0, 1), (1, 6)]));
        assert_eq!(parse("1/(q-q+2)"), fracs(&[(1, 2)]));
        assert_eq!(parse("(1/2)"), fracs(&[(1, 2)]));
        assert_eq!(parse("q - q"), UPoly::zero());
        assert_eq!(parse(" \t(1 -\n q) "), ints(&[1, -1]));
        assert_eq!(parse("q^64"), UPoly::monomial(qi(1), 64));
        let big = "123456789012345678901234567890";
        let expected: BigInt = big.parse().unwrap();
        assert_eq!(parse(big), UPoly::constant(Q::from_integer(expected)));
    }

    #[test]
    fn rationals() {
        assert_eq!(parse_rational("0"), Ok(qi(0)));
        assert_eq!(parse_rational("1/2"), Ok(q(1, 2)));
        assert_eq!(parse_rational("-3/4"), Ok(q(-3, 4)));
        assert_eq!(parse_rational(" 2 "), Ok(qi(2)));
        assert_eq!(parse_rational("2/4"), Ok(q(1, 2)));
        assert_eq!(parse_rational("1 - 1/3"), Ok(q(2, 3)));
        let e = parse_rational(" q/2 ").unwrap_err();
        assert_eq!(e.span, 1..4);
        assert!(e.message.contains("found a polynomial in `q`"), "{e}");
        let e = parse_rational("").unwrap_err();
        assert_eq!(e.span, 0..0);
        assert!(e.message.contains("empty"), "{e}");
        let e = parse_rational("0.5").unwrap_err();
        assert_eq!(e.span, 0..3);
        assert!(e.message.contains("write 1/2 instead of 0.5"), "{e}");
    }

    /// Asserts that `text` fails with exactly `span` and a message containing `needle`.
    #[track_caller]
    fn fails(text: &str, span: Range<usize>, needle: &str) {
        match parse_polynomial(text) {
            Ok(p) => panic!("{text:?} parsed as {p}, expected an error"),
            Err(e) => {
                assert_eq!(e.span, span, "{text:?}: {e}");
                assert!(e.message.contains(needle), "{text:?}: {e}");
            }
        }
    }

    #[test]
    fn errors_have_exact_spans() {
        // Empty input.
        fails("", 0..0, "empty kernel expression");
        fails("  ", 0..2, "empty kernel expression");
        // Decimals.
        fails(
            "0.5 q",
            0..3,
            "decimal numbers are not exact: write 1/2 instead of 0.5",
        );
        fails("1 + 2.25q", 4..8, "write 9/4 instead of 2.25");
        fails(".5", 0..2, "write 1/2 instead of .5");
        fails("3.", 0..2, "write 3 instead of 3.");
        fails("q^0.5", 2..5, "the exponent must be a non-negative integer");
        // Unknown names.
        fails(
            "sqrt(q)",
            0..4,
            "unknown name `sqrt`: a kernel is a polynomial in `q`",
        );
        fails("1 - exp(q)", 4..7, "unknown name `exp`");
        fails("x^2", 0..1, "unknown name `x`");
        fails("2r", 1..2, "unknown name `r`");
        fails("q2", 0..2, "for a power write `q^2`");
        fails("Q", 0..1, "lowercase `q`");
        fails("2π", 1..3, "unknown name `π`");
        // Exponents.
        fails(
            "q^-1",
            2..4,
            "the exponent must be a non-negative integer, found `-1`",
        );
        fails(
            "q^q",
            2..3,
            "the exponent must be a non-negative integer, found `q`",
        );
        fails(
            "q^(1/2)",
            2..7,
            "the exponent must be a non-negative integer",
        );
        fails("q^65", 2..4, "the exponent 65 is too large: at most 64");
        fails("q^99999999999999999999", 2..22, "too large");
        fails(
            "q^",
            1..2,
            "expected a number, `q` or `(` after `^`, found the end of the input",
        );
        fails("q**2", 2..3, "`**` is not an operator");
        // Division.
        fails(
            "1/q",
            2..3,
            "division by a polynomial in `q` is not a polynomial",
        );
        fails(
            "1/(1-q)",
            2..7,
            "division by a polynomial in `q` is not a polynomial",
        );
    }

    #[test]
    fn more_errors_have_exact_spans() {
        fails("1/0", 2..3, "division by zero");
        fails("q/(1-1)", 2..7, "division by zero");
        // Parentheses.
        fails("(1-q", 0..1, "unmatched `(`");
        fails("((1-q)", 0..1, "unmatched `(`");
        fails("(1-q))", 5..6, "unmatched `)`");
        fails(")", 0..1, "expected a number, `q` or `(`, found `)`");
        fails(
            "()",
            1..2,
            "expected a number, `q` or `(` after `(`, found `)`",
        );
        fails("(1-q)^6 (1+6q", 8..9, "unmatched `(`");
        // Dangling operators and unexpected ends.
        fails("1 +", 2..3, "after `+`, found the end of the input");
        fails("1 + ", 2..3, "found the end of the input");
        fails("q * / 2", 4..5, "after `*`, found `/`");
        // Bad characters.
        fails("q $ 2", 2..3, "unexpected character `$`");
        fails(
            "q²",
            1..3,
            "unexpected character `²`: write powers with `^`, as in `q^2`",
        );
        fails("(1-q)¹²", 5..9, "as in `q^12`");
        fails("√q", 0..3, "unexpected character `√`");
        fails("(1−q)", 2..5, "ASCII `-`");
        fails("2·q", 1..3, "write multiplication as `*`");
        fails("[1-q]", 0..1, "round parentheses");
        fails("q = 1", 2..3, "unexpected character `=`");
        // Errors come in reading order: the `)` before the bad character.
        fails("1 + ) $", 4..5, "found `)`");
        // Size limits.
        fails("(q^64)^3", 0..8, "degree in `q` would exceed 128");
        fails("q^64 q^64 q", 0..11, "degree in `q` would exceed 128");
        fails("(2^64)^64", 0..9, "would exceed 4096 bits");
        fails("1 + ((2^64)^64)^7", 5..14, "would exceed 4096 bits");
        assert_eq!(parse("(q^64)^2"), UPoly::monomial(qi(1), 128));
        let deep = format!("{}q{}", "(".repeat(200), ")".repeat(200));
        let e = parse_polynomial(&deep).unwrap_err();
        assert!(e.message.contains("nested too deeply"), "{e}");
        let deep_signs = format!("{}q", "-".repeat(100_000));
        assert_eq!(parse_polynomial(&deep_signs), Ok(ints(&[0, 1])));
    }

    #[test]
    fn display_appends_the_span() {
        let e = parse_polynomial("1/q").unwrap_err();
        assert_eq!(
            e.to_string(),
            "division by a polynomial in `q` is not a polynomial (at characters 2..3)"
        );
    }

    /// Writes `Σ cₖ qᵏ` (coefficient `(n, d)` for `qᵏ`, lowest degree first) the way a person
    /// would: highest degree first, `q^k`, unit coefficients left out, optional `*` and spaces.
    fn write_polynomial(coeffs: &[(i64, i64)], star: bool, spaced: bool) -> String {
        let mut out = String::new();
        for (k, &(n, d)) in coeffs.iter().enumerate().rev() {
            if n == 0 {
                continue;
            }
            let sign = if n < 0 { "-" } else { "+" };
            if out.is_empty() {
                if n < 0 {
                    out.push('-');
                }
            } else if spaced {
                out.push_str(&format!(" {sign} "));
            } else {
                out.push_str(sign);
            }
            let m = n.abs();
            let coeff = if d == 1 {
                m.to_string()
            } else {
                format!("{m}/{d}")
            };
            let power = match k {
                0 => String::new(),
                1 => "q".to_string(),
                _ => format!("q^{k}"),
            };
            match (k, m == 1 && d == 1) {
                (0, _) => out.push_str(&coeff),
                (_, true) => out.push_str(&power),
                _ if star => out.push_str(&format!("{coeff}*{power}")),
                _ if spaced => out.push_str(&format!("{coeff} {power}")),
                _ => out.push_str(&format!("{coeff}{power}")),
            }
        }
        if out.is_empty() {
            out.push('0');
        }
        out
    }

    proptest! {
        #[test]
        fn arbitrary_text_never_panics(
            text in prop_oneof![
                "\\PC{0,40}",
                "[0-9q+\\-*/^() .²√xé]{0,40}",
            ]
        ) {
            match parse_polynomial(&text) {
                Ok(p) => {
                    prop_assert!(p.degree().unwrap_or(0) <= MAX_DEGREE);
                    let _ = p.eval(&q(1, 3));
                }
                Err(e) => {
                    prop_assert!(e.span.start <= e.span.end && e.span.end <= text.len(), "{e}");
                    prop_assert!(text.is_char_boundary(e.span.start), "{e}");
                    prop_assert!(text.is_char_boundary(e.span.end), "{e}");
                    prop_assert!(text.is_empty() || !e.span.is_empty(), "{e}");
                    prop_assert!(!e.message.is_empty());
                }
            }
            let _ = parse_rational(&text);
        }

        #[test]
        fn written_polynomials_parse_back(
            coeffs in proptest::collection::vec((-20i64..=20, 1i64..=6), 0..9),
            star in any::<bool>(),
            spaced in any::<bool>(),
        ) {
            let text = write_polynomial(&coeffs, star, spaced);
            let expected = UPoly::new(coeffs.iter().map(|&(n, d)| q(n, d)).collect());
            prop_assert_eq!(parse_polynomial(&text), Ok(expected), "{}", text);
        }
    }
}

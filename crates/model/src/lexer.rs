//! Tokens of the expression language, with byte offsets into the expression text.

use crate::expr::ExprError;

/// One token.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    Num(f64),
    Name(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    LBracket,
    RBracket,
    DotDot,
    Comma,
    End,
}

impl Tok {
    /// How the token reads in an error message.
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::Num(v) => format!("number {v}"),
            Tok::Name(n) => format!("'{n}'"),
            Tok::Plus => "'+'".into(),
            Tok::Minus => "'-'".into(),
            Tok::Star => "'*'".into(),
            Tok::Slash => "'/'".into(),
            Tok::Caret => "'^'".into(),
            Tok::LParen => "'('".into(),
            Tok::RParen => "')'".into(),
            Tok::LBracket => "'['".into(),
            Tok::RBracket => "']'".into(),
            Tok::DotDot => "'..'".into(),
            Tok::Comma => "','".into(),
            Tok::End => "the end of the expression".into(),
        }
    }
}

/// A token and the byte offset where it starts.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    pub tok: Tok,
    pub at: usize,
}

/// Splits `src` into tokens; the last one is [`Tok::End`].
pub(crate) fn lex(src: &str) -> Result<Vec<Token>, ExprError> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        let simple = match c {
            b'+' => Some(Tok::Plus),
            b'-' => Some(Tok::Minus),
            b'*' => Some(Tok::Star),
            b'/' => Some(Tok::Slash),
            b'^' => Some(Tok::Caret),
            b'(' => Some(Tok::LParen),
            b')' => Some(Tok::RParen),
            b'[' => Some(Tok::LBracket),
            b']' => Some(Tok::RBracket),
            b',' => Some(Tok::Comma),
            _ => None,
        };
        if let Some(tok) = simple {
            out.push(Token { tok, at: start });
            i += 1;
            continue;
        }
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == b'.' && bytes.get(i + 1) == Some(&b'.') {
            out.push(Token {
                tok: Tok::DotDot,
                at: start,
            });
            i += 2;
            continue;
        }
        if c.is_ascii_digit() || (c == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            // `1..n` is a range, not the number `1.` and a dot.
            if i < bytes.len() && bytes[i] == b'.' && bytes.get(i + 1) != Some(&b'.') {
                i += 1;
                while i < bytes.len() && bytes[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    while j < bytes.len() && bytes[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                } else {
                    return Err(ExprError::new(
                        start,
                        format!(
                            "malformed number '{}': an exponent needs digits",
                            &src[start..j]
                        ),
                    ));
                }
            }
            let text = &src[start..i];
            let value: f64 = text
                .parse()
                .map_err(|_| ExprError::new(start, format!("malformed number '{text}'")))?;
            if !value.is_finite() {
                return Err(ExprError::new(
                    start,
                    format!("number '{text}' is too large for a 64-bit float"),
                ));
            }
            out.push(Token {
                tok: Tok::Num(value),
                at: start,
            });
            continue;
        }
        if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Name(src[start..i].to_owned()),
                at: start,
            });
            continue;
        }
        let ch = src[start..].chars().next().unwrap_or('?');
        return Err(ExprError::new(
            start,
            format!("unexpected character '{}'", ch.escape_default()),
        ));
    }
    out.push(Token {
        tok: Tok::End,
        at: src.len(),
    });
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(s: &str) -> Vec<Tok> {
        lex(s).unwrap().into_iter().map(|t| t.tok).collect()
    }

    #[test]
    fn numbers_names_and_operators() {
        assert_eq!(
            toks("1 + 1.5e-3*x_2^.5"),
            [
                Tok::Num(1.0),
                Tok::Plus,
                Tok::Num(1.5e-3),
                Tok::Star,
                Tok::Name("x_2".into()),
                Tok::Caret,
                Tok::Num(0.5),
                Tok::End
            ]
        );
        assert_eq!(toks("2.")[0], Tok::Num(2.0));
        assert_eq!(toks("1E+2")[0], Tok::Num(100.0));
        assert_eq!(
            toks("u[1..n]"),
            [
                Tok::Name("u".into()),
                Tok::LBracket,
                Tok::Num(1.0),
                Tok::DotDot,
                Tok::Name("n".into()),
                Tok::RBracket,
                Tok::End
            ]
        );
    }

    #[test]
    fn offsets_and_errors() {
        let t = lex("  ab (").unwrap();
        assert_eq!((t[0].at, t[1].at, t[2].at), (2, 5, 6));
        assert_eq!(lex("1e+").unwrap_err().offset, 0);
        assert_eq!(lex("x # y").unwrap_err().offset, 2);
        assert!(lex("1e999").unwrap_err().message.contains("too large"));
        assert_eq!(lex("x é").unwrap_err().offset, 2);
    }
}

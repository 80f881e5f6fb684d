//! The BVH tokenizer: whitespace-separated tokens with their line numbers, and the error
//! helpers every parse step shares.

use super::error::{BvhError, BvhErrorKind};

/// A cursor over whitespace-separated tokens that knows their line numbers. It scans the
/// text lazily: collecting every token first needed about 15× the file's size.
pub(super) struct Tokens<'a> {
    pub(super) rest: &'a str,
    /// Line of the scan position in `rest`.
    line: usize,
    peeked: Option<(usize, &'a str)>,
    /// Line of the last token taken (where "the file ends" is reported).
    pub(super) last_line: usize,
}

impl<'a> Tokens<'a> {
    pub(super) fn new(text: &'a str) -> Self {
        Self {
            rest: text,
            line: 1,
            peeked: None,
            last_line: 1,
        }
    }

    pub(super) fn scan(&mut self) -> Option<(usize, &'a str)> {
        let start = self.rest.find(|c: char| {
            if c == '\n' {
                self.line += 1;
            }
            !c.is_whitespace()
        })?;
        let rest = &self.rest[start..];
        let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
        self.rest = &rest[end..];
        Some((self.line, &rest[..end]))
    }

    pub(super) fn peek_token(&mut self) -> Option<(usize, &'a str)> {
        if self.peeked.is_none() {
            self.peeked = self.scan();
        }
        self.peeked
    }

    pub(super) fn line(&mut self) -> usize {
        self.peek_token().map_or(self.last_line, |t| t.0)
    }

    pub(super) fn peek(&mut self) -> Option<&'a str> {
        self.peek_token().map(|t| t.1)
    }

    pub(super) fn take(&mut self) -> Option<(usize, &'a str)> {
        let token = self.peek_token()?;
        self.peeked = None;
        self.last_line = token.0;
        Some(token)
    }

    pub(super) fn error(&mut self, kind: BvhErrorKind) -> BvhError {
        BvhError {
            line: self.line(),
            kind,
        }
    }

    pub(super) fn next(&mut self, expected: &str) -> Result<&'a str, BvhError> {
        match self.take() {
            Some((_, token)) => Ok(token),
            None => Err(self.error(BvhErrorKind::UnexpectedEnd {
                expected: expected.into(),
            })),
        }
    }

    pub(super) fn expect(&mut self, keyword: &str) -> Result<(), BvhError> {
        let line = self.line();
        let token = self.next(keyword)?;
        if token.eq_ignore_ascii_case(keyword) {
            Ok(())
        } else {
            Err(BvhError {
                line,
                kind: BvhErrorKind::Expected {
                    expected: keyword.into(),
                    found: shown(token),
                },
            })
        }
    }

    pub(super) fn number(&mut self, what: &str) -> Result<f32, BvhError> {
        let line = self.line();
        let token = self.next(what)?;
        parse_number(token).ok_or(BvhError {
            line,
            kind: BvhErrorKind::BadNumber {
                token: shown(token),
            },
        })
    }

    /// The rest of the current line up to an opening brace, joined by single spaces.
    pub(super) fn name(&mut self) -> Result<String, BvhError> {
        let line = self.line();
        let mut parts = Vec::new();
        while let Some((l, t)) = self.peek_token() {
            if l != line || t == "{" {
                break;
            }
            parts.push(t);
            self.take();
        }
        if parts.is_empty() {
            let found = shown(self.peek().unwrap_or("end of file"));
            return Err(self.error(BvhErrorKind::Expected {
                expected: "a joint name".into(),
                found,
            }));
        }
        Ok(parts.join(" "))
    }
}

/// A token as an error quotes it: at most 40 characters (a 5 MB token must not come back
/// whole).
pub(super) fn shown(token: &str) -> String {
    if token.chars().count() <= 40 {
        token.to_string()
    } else {
        format!("{}…", token.chars().take(40).collect::<String>())
    }
}

/// A finite number, or `None`.
pub(super) fn parse_number(token: &str) -> Option<f32> {
    token.parse::<f32>().ok().filter(|v| v.is_finite())
}

//! A whitespace token reader shared by the ASCII formats: every token knows its line,
//! so every parse error can name the file and line at fault.

use std::path::Path;

use crate::error::{Error, Result};

/// Tokens of a text file, in order, with 1-based line numbers. Text after `comment`
/// (when given) up to the end of its line is skipped.
pub(crate) struct Tokens<'a> {
    file: &'a Path,
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    current: std::str::SplitAsciiWhitespace<'a>,
    line: usize,
    comment: Option<char>,
    peeked: Option<(usize, &'a str)>,
}

impl<'a> Tokens<'a> {
    /// Starts reading `text`, which came from `file`.
    pub fn new(file: &'a Path, text: &'a str, comment: Option<char>) -> Tokens<'a> {
        Tokens {
            file,
            lines: text.lines().enumerate(),
            current: "".split_ascii_whitespace(),
            line: 0,
            comment,
            peeked: None,
        }
    }

    /// The file being read, for error messages.
    pub fn file(&self) -> &'a Path {
        self.file
    }

    /// The line of the last token returned (or of the end of file).
    pub fn line(&self) -> usize {
        self.line
    }

    /// The next token, or None at end of file.
    pub(crate) fn next_opt(&mut self) -> Option<&'a str> {
        if let Some((line, tok)) = self.peeked.take() {
            self.line = line;
            return Some(tok);
        }
        loop {
            if let Some(tok) = self.current.next() {
                return Some(tok);
            }
            let (i, mut text) = self.lines.next()?;
            self.line = i + 1;
            if let Some(c) = self.comment {
                if let Some(pos) = text.find(c) {
                    text = &text[..pos];
                }
            }
            self.current = text.split_ascii_whitespace();
        }
    }

    /// The next token without consuming it.
    pub fn peek(&mut self) -> Option<&'a str> {
        if self.peeked.is_none() {
            let before = self.line;
            let tok = self.next_opt()?;
            self.peeked = Some((self.line, tok));
            self.line = before;
        }
        self.peeked.map(|(_, t)| t)
    }

    /// The next token; `what` names it in the error if the file ends first.
    pub fn next(&mut self, what: &str) -> Result<&'a str> {
        match self.next_opt() {
            Some(t) => Ok(t),
            None => Err(self.err(format!("unexpected end of file: expected {}", what))),
        }
    }

    /// The next token as a finite real number.
    pub fn f64(&mut self, what: &str) -> Result<f64> {
        let tok = self.next(what)?;
        parse_f64(tok).ok_or_else(|| self.err(format!("expected {} (a finite number), found '{}'", what, tok)))
    }

    /// The next token as a signed integer.
    pub fn i64(&mut self, what: &str) -> Result<i64> {
        let tok = self.next(what)?;
        tok.parse::<i64>().map_err(|_| self.err(format!("expected {} (an integer), found '{}'", what, tok)))
    }

    /// The next token as an integer label that fits in i32.
    pub fn label(&mut self, what: &str) -> Result<i32> {
        let v = self.i64(what)?;
        i32::try_from(v).map_err(|_| self.err(format!("{} {} does not fit in 32 bits", what, v)))
    }

    /// The next token as a count (a non-negative integer), at most `max`.
    pub fn count(&mut self, what: &str, max: usize) -> Result<usize> {
        let v = self.i64(what)?;
        if v < 0 || v as u64 > max as u64 {
            return Err(self.err(format!("{} {} is out of range (0 to {})", what, v, max)));
        }
        Ok(v as usize)
    }

    /// The next token as a vertex index in `base`-based numbering, converted to 0-based
    /// and checked against `n_vertices` when known.
    pub fn vertex(&mut self, base: i64, n_vertices: Option<usize>) -> Result<u32> {
        let v = self.i64("a vertex index")?;
        let i = v - base;
        let limit = n_vertices.map(|n| n as i64).unwrap_or(u32::MAX as i64);
        if i < 0 || i >= limit {
            return Err(self.err(match n_vertices {
                Some(n) => format!("vertex index {} is out of range ({} vertices, numbered from {})", v, n, base),
                None => format!("vertex index {} is out of range", v),
            }));
        }
        Ok(i as u32)
    }

    /// Expects the exact keyword `word` next.
    pub fn expect(&mut self, word: &str) -> Result<()> {
        let tok = self.next(word)?;
        if tok != word {
            return Err(self.err(format!("expected '{}', found '{}'", word, tok)));
        }
        Ok(())
    }

    /// Skips the rest of the current line.
    pub(crate) fn skip_line(&mut self) {
        self.peeked = None;
        self.current = "".split_ascii_whitespace();
    }

    /// True when the current line has no more tokens (peeked tokens count as a new line).
    pub(crate) fn at_line_end(&mut self) -> bool {
        self.peeked.is_none() && self.current.clone().next().is_none()
    }

    /// A parse error at the current line.
    pub fn err(&self, msg: impl Into<String>) -> Error {
        Error::parse(self.file, self.line, msg)
    }
}

/// Parses a finite real number, accepting Fortran-style 'D' exponents; None otherwise.
pub(crate) fn parse_f64(tok: &str) -> Option<f64> {
    let v = match tok.parse::<f64>() {
        Ok(v) => v,
        Err(_) if tok.contains(['d', 'D']) => tok.replace(['d', 'D'], "e").parse::<f64>().ok()?,
        Err(_) => return None,
    };
    v.is_finite().then_some(v)
}

/// The significant lines of a line-oriented file (TetGen): comments after `#` removed,
/// blank lines skipped, each line kept with its 1-based number.
pub fn rows<'a>(file: &'a Path, text: &'a str) -> impl Iterator<Item = Row<'a>> + 'a {
    text.lines().enumerate().filter_map(move |(i, l)| {
        let l = l.split('#').next().unwrap_or("");
        (!l.trim().is_empty()).then(|| Row { file, line: i + 1, fields: l.split_ascii_whitespace(), taken: 0 })
    })
}

/// One line of a line-oriented file, read field by field.
pub struct Row<'a> {
    file: &'a Path,
    /// 1-based line number.
    pub line: usize,
    fields: std::str::SplitAsciiWhitespace<'a>,
    taken: usize,
}

impl<'a> Row<'a> {
    /// The next field; `what` names it in the error if the line ends first.
    pub fn next(&mut self, what: &str) -> Result<&'a str> {
        self.taken += 1;
        self.fields
            .next()
            .ok_or_else(|| self.err(format!("line ends after {} field(s): expected {}", self.taken - 1, what)))
    }

    /// The next field as a finite real number.
    pub fn f64(&mut self, what: &str) -> Result<f64> {
        let tok = self.next(what)?;
        parse_f64(tok).ok_or_else(|| self.err(format!("expected {} (a finite number), found '{}'", what, tok)))
    }

    /// The next field as an integer.
    pub fn i64(&mut self, what: &str) -> Result<i64> {
        let tok = self.next(what)?;
        tok.parse::<i64>().map_err(|_| self.err(format!("expected {} (an integer), found '{}'", what, tok)))
    }

    /// The next field as an integer label; integral reals such as "2.0" are accepted
    /// (TetGen writes region attributes as reals).
    pub fn label(&mut self, what: &str) -> Result<i32> {
        let tok = self.next(what)?;
        let v = tok.parse::<i64>().ok().or_else(|| {
            let x = parse_f64(tok)?;
            (x.fract() == 0.0 && x.abs() < 1e15).then_some(x as i64)
        });
        v.and_then(|v| i32::try_from(v).ok())
            .ok_or_else(|| self.err(format!("expected {} (a 32-bit integer label), found '{}'", what, tok)))
    }

    /// The next field as a count in 0..=max.
    pub fn count(&mut self, what: &str, max: usize) -> Result<usize> {
        let v = self.i64(what)?;
        if v < 0 || v as u64 > max as u64 {
            return Err(self.err(format!("{} {} is out of range (0 to {})", what, v, max)));
        }
        Ok(v as usize)
    }

    /// The next field as a `base`-numbered vertex index among `n` vertices, made 0-based.
    pub fn vertex(&mut self, base: i64, n: usize) -> Result<u32> {
        let v = self.i64("a vertex index")?;
        if v < base || v - base >= n as i64 {
            return Err(
                self.err(format!("vertex index {} is out of range ({} vertices, numbered from {})", v, n, base))
            );
        }
        Ok((v - base) as u32)
    }

    /// The number of fields left on the line (not consumed).
    pub fn remaining(&self) -> usize {
        self.fields.clone().count()
    }

    /// Checks that the line holds no field beyond those read: a column the header does
    /// not declare is refused rather than ignored, since it means the header and the
    /// rows disagree (`what` names the columns the header declares).
    pub fn end(&self, what: &str) -> Result<()> {
        match self.remaining() {
            0 => Ok(()),
            extra => Err(self.err(format!(
                "{} column(s) beyond the {} the header declares ({} field(s) expected on this line)",
                extra, what, self.taken
            ))),
        }
    }

    /// A parse error at this line.
    pub fn err(&self, msg: impl Into<String>) -> Error {
        Error::parse(self.file, self.line, msg)
    }
}

/// Checks how `text` (the contents of `file`) ends. Every writer of the formats tetbound
/// reads ends its files with a newline, so a file that does not was most likely cut:
/// when its last line carries data (anything but blanks, a comment after `comment`, or a
/// closing keyword for which `closing` is true) the data may be incomplete — a number
/// cut short still parses — so that is an error; when the last line is only a comment or
/// a closing keyword, nothing can be lost and a warning is pushed onto `warnings`.
pub(crate) fn check_final_newline(
    file: &Path,
    text: &str,
    comment: Option<char>,
    closing: fn(&str) -> bool,
    warnings: &mut Vec<String>,
) -> Result<()> {
    if text.is_empty() || text.ends_with('\n') {
        return Ok(());
    }
    let start = text.rfind('\n').map_or(0, |i| i + 1);
    let line = text[..start].bytes().filter(|&b| b == b'\n').count() + 1;
    let last = &text[start..];
    let data = match comment.and_then(|c| last.find(c)) {
        Some(at) => &last[..at],
        None => last,
    }
    .trim();
    if !data.is_empty() && !closing(data) {
        return Err(Error::parse(
            file,
            line,
            "the file ends inside a record without a final newline: the file looks truncated",
        ));
    }
    let after = if data.is_empty() { "a comment or blanks".to_string() } else { format!("'{}'", data) };
    warnings.push(format!(
        "{}:{}: the file ends without a final newline after {}; its writers always end with one, so check that the file is complete",
        file.display(),
        line,
        after
    ));
    Ok(())
}

/// "1 hexahedron" or "3 hexahedra": a count with the right form of the noun.
pub fn count_of(n: usize, singular: &str, plural: &str) -> String {
    format!("{} {}", n, if n == 1 { singular } else { plural })
}

/// "a", "a and b", "a, b and c".
pub(crate) fn and_list(parts: &[String]) -> String {
    match parts {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {}", init.join(", "), last),
    }
}

/// The error for a file holding volume cells other than linear tets (`what` lists them
/// with counts, e.g. "2 hexahedra (VTK type 12)"): tetbound would otherwise drop them.
pub(crate) fn other_volume_cells(file: &Path, line: usize, what: &str, n_tets: usize) -> Error {
    Error::parse(
        file,
        line,
        format!(
            "holds {} besides {}: tetbound reads linear tetrahedra only (plus triangles as boundary faces); convert or remove the other cells first",
            what,
            count_of(n_tets, "tet", "tets")
        ),
    )
}

/// The warning for cells of lower dimension that are skipped (`what` lists them with
/// counts), so that nothing is dropped without a word.
pub(crate) fn skipped_cells(file: &Path, line: usize, what: &str) -> String {
    format!(
        "{}:{}: skipped {}: tetbound keeps tetrahedra and triangles only, and writes none of these back",
        file.display(),
        line,
        what
    )
}

/// Checks that a cell read at `line` lists no vertex twice; indices are reported in the
/// file's `base`-numbering.
pub(crate) fn check_distinct_at(file: &Path, line: usize, kind: &str, cell: &[u32], base: i64) -> Result<()> {
    for a in 0..cell.len() {
        for b in a + 1..cell.len() {
            if cell[a] == cell[b] {
                return Err(Error::parse(file, line, format!("{} lists vertex {} twice", kind, cell[a] as i64 + base)));
            }
        }
    }
    Ok(())
}

/// A plausible capacity for `count` items of at least `min_bytes` each in a file of
/// `len` bytes: never trust a count in a file for an allocation.
pub(crate) fn capacity(count: usize, len: usize, min_bytes: usize) -> usize {
    count.min(len / min_bytes.max(1) + 1)
}

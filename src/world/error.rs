//! Errors in world files, each tied to a place in the source: file, line, column, the
//! field path and what would be valid. The binary renders them with a snippet and a caret.

use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;
use toml::de::DeValue;

/// One thing wrong with a world file.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Field path, such as `people[0].route[2].walk_to.speed_mps` (empty for the whole file).
    pub path: String,
    /// What is wrong.
    pub message: String,
    /// What would be valid.
    pub help: Option<String>,
    /// Byte range of the offending text in the source.
    pub span: Range<usize>,
    /// 1-based line of the span start.
    pub line: usize,
    /// 1-based column (in characters) of the span start.
    pub column: usize,
}

/// A world file that could not be read, parsed or accepted.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The file could not be read.
    #[error("cannot read world file {}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file was read but is not a valid world.
    #[error("{}", render_plain(file, problems))]
    Invalid {
        /// The file (or a name for text that came from elsewhere).
        file: PathBuf,
        /// The whole source text, for snippets.
        source_text: Arc<str>,
        /// Everything found wrong, in source order.
        problems: Vec<Problem>,
    },
}

impl WorldError {
    /// The problems, if the file was parsed.
    pub fn problems(&self) -> &[Problem] {
        match self {
            WorldError::Io { .. } => &[],
            WorldError::Invalid { problems, .. } => problems,
        }
    }
}

fn render_plain(file: &std::path::Path, problems: &[Problem]) -> String {
    let mut out = String::new();
    for (i, p) in problems.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&format!("{}:{}:{}: ", file.display(), p.line, p.column));
        if !p.path.is_empty() {
            out.push_str(&format!("{}: ", p.path));
        }
        out.push_str(&p.message);
        if let Some(help) = &p.help {
            out.push_str(&format!(" ({help})"));
        }
    }
    out
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// A parsed document with spans, used to point problems found after deserialisation
/// back at the text.
pub(crate) struct SpannedDoc<'i> {
    root: Option<toml::Spanned<DeValue<'i>>>,
    source: &'i str,
}

/// The source range a value's text covers, children included: the parser gives a table
/// header (`[robot]`, `[[people]]`) only the span of the header, not of the lines below it.
fn extent(value: &toml::Spanned<DeValue<'_>>) -> Range<usize> {
    let mut r = value.span();
    let mut widen = |c: Range<usize>| {
        if c.start < c.end {
            if r.start >= r.end {
                r = c;
            } else {
                r = r.start.min(c.start)..r.end.max(c.end);
            }
        }
    };
    match value.get_ref() {
        DeValue::Table(table) => {
            for (key, child) in table.iter() {
                widen(key.span());
                widen(extent(child));
            }
        }
        DeValue::Array(array) => {
            for child in array.iter() {
                widen(extent(child));
            }
        }
        _ => {}
    }
    r
}

enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

fn segments(path: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            out.push(Segment::Key(key));
        }
        while let Some(close) = rest.find(']') {
            if let Ok(i) = rest[1..close].parse() {
                out.push(Segment::Index(i));
            }
            rest = &rest[close + 1..];
        }
    }
    out
}

impl<'i> SpannedDoc<'i> {
    pub(crate) fn parse(source: &'i str) -> Self {
        Self {
            // A world file is a document (a table of key = value lines): `DeValue::parse`
            // reads a single value and fails on it, which left every span at 0..0.
            root: toml::de::DeTable::parse(source).ok().map(|table| {
                let span = table.span();
                toml::Spanned::new(span, DeValue::Table(table.into_inner()))
            }),
            source,
        }
    }

    /// The span of the deepest existing value along `path`; the whole file if none.
    pub(crate) fn span_of(&self, path: &str) -> Range<usize> {
        let Some(root) = &self.root else {
            return 0..0;
        };
        let mut node = root;
        let mut best = 0..0;
        for seg in segments(path) {
            let next = match seg {
                Segment::Key(k) => node.get_ref().get(k),
                Segment::Index(i) => node.get_ref().get(i),
            };
            match next {
                Some(n) => {
                    node = n;
                    best = extent(n);
                }
                None => break,
            }
        }
        best
    }

    /// The field path of the innermost key or value that holds `span`.
    pub(crate) fn path_at(&self, span: &Range<usize>) -> String {
        let Some(root) = &self.root else {
            return String::new();
        };
        let mut path = String::new();
        let mut node = root.get_ref();
        'descend: loop {
            match node {
                DeValue::Table(table) => {
                    for (key, value) in table.iter() {
                        let (k, v) = (key.span(), extent(value));
                        let in_key = k.start <= span.start && span.end <= k.end.max(k.start + 1);
                        let in_value = v.start <= span.start && span.end <= v.end;
                        if in_key || in_value {
                            if !path.is_empty() {
                                path.push('.');
                            }
                            path.push_str(key.get_ref());
                            if in_key && !in_value {
                                break 'descend;
                            }
                            node = value.get_ref();
                            continue 'descend;
                        }
                    }
                    break;
                }
                DeValue::Array(array) => {
                    for (i, value) in array.iter().enumerate() {
                        let v = extent(value);
                        if v.start <= span.start && span.end <= v.end {
                            path.push_str(&format!("[{i}]"));
                            node = value.get_ref();
                            continue 'descend;
                        }
                    }
                    break;
                }
                _ => break,
            }
        }
        path
    }

    pub(crate) fn problem(
        &self,
        path: impl Into<String>,
        span: Range<usize>,
        message: impl Into<String>,
        help: Option<String>,
    ) -> Problem {
        let (line, column) = line_column(self.source, span.start);
        Problem {
            path: path.into(),
            message: message.into(),
            help,
            span,
            line,
            column,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one_in_characters() {
        let src = "a = 1\nbé = 2\n";
        assert_eq!(line_column(src, 0), (1, 1));
        assert_eq!(line_column(src, 6), (2, 1));
        let eq = src.find("= 2").unwrap();
        assert_eq!(line_column(src, eq), (2, 4));
    }

    #[test]
    fn spans_resolve_through_tables_and_arrays() {
        let src = "[robot]\nmass_kg = 40\n[[people]]\nid = \"a\"\n[[people]]\nid = \"b\"\n";
        let doc = SpannedDoc::parse(src);
        let span = doc.span_of("people[1].id");
        assert_eq!(&src[span.clone()], "\"b\"");
        assert_eq!(doc.path_at(&span), "people[1].id");
        let mass = doc.span_of("robot.mass_kg");
        assert_eq!(&src[mass], "40");
        // A missing leaf falls back to its deepest existing parent.
        let missing = doc.span_of("robot.inertia_kgm2");
        assert!(src[missing].contains("mass_kg"));
    }
}

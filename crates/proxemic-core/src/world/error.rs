//! Errors in world files, each tied to a place in the source: file, line, column, the
//! field path and what would be valid. The binary renders them with a snippet and a caret.

use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;
use toml::de::{DeTable, DeValue};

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

/// A world file's problems as a diagnostic: the plain `file:line:column` lines (each with
/// its help) as its message, and the source with a caret under each problem. The command
/// line and the viewer both render it (the viewer through [`render_report`]).
impl miette::Diagnostic for WorldError {
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        match self {
            WorldError::Io { .. } => None,
            WorldError::Invalid { source_text, .. } => Some(source_text),
        }
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let problems = self.problems();
        if problems.is_empty() {
            return None;
        }
        let single = problems.len() == 1;
        Some(Box::new(problems.iter().map(move |p| {
            let label = if single || p.path.is_empty() {
                "here".to_string()
            } else {
                p.path.clone()
            };
            miette::LabeledSpan::new(Some(label), p.span.start, p.span.len())
        })))
    }
}

/// `err` rendered as the command line shows it, without colours: the message, then the
/// source with a caret under each problem.
pub fn render_report(err: &dyn miette::Diagnostic) -> String {
    let handler =
        miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
            .with_width(100);
    let mut out = String::new();
    if handler.render_report(&mut out, err).is_err() {
        out = err.to_string();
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

fn holds(outer: &Range<usize>, inner: &Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end.max(outer.start + 1)
}

/// Appends to `path` the keys and indices down to what holds `span`; false if nothing does.
/// A table opened by a `[header]` has only the header as its span, so children are searched
/// even when the parent's own span does not hold `span`.
fn find_path(node: &DeValue<'_>, span: &Range<usize>, path: &mut String) -> bool {
    match node {
        DeValue::Table(table) => table.iter().any(|(key, value)| {
            let len = path.len();
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(key.get_ref());
            if find_path(value.get_ref(), span, path)
                || holds(&key.span(), span)
                || holds(&value.span(), span)
            {
                return true;
            }
            path.truncate(len);
            false
        }),
        DeValue::Array(array) => array.iter().enumerate().any(|(i, value)| {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            if find_path(value.get_ref(), span, path) || holds(&value.span(), span) {
                return true;
            }
            path.truncate(len);
            false
        }),
        _ => false,
    }
}

impl<'i> SpannedDoc<'i> {
    pub(crate) fn parse(source: &'i str) -> Self {
        // Best-effort recovery keeps the spans of what did parse, even around a syntax error.
        let (table, _) = DeTable::parse_recoverable(source);
        let span = table.span();
        Self {
            root: Some(toml::Spanned::new(span, DeValue::Table(table.into_inner()))),
            source,
        }
    }

    /// The source text.
    pub(crate) fn source(&self) -> &'i str {
        self.source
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
                    best = n.span();
                }
                None => break,
            }
        }
        best
    }

    /// The field path of the innermost key or value that holds `span`.
    pub(crate) fn path_at(&self, span: &Range<usize>) -> String {
        let mut path = String::new();
        if let Some(root) = &self.root {
            find_path(root.get_ref(), span, &mut path);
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
    fn a_report_names_the_place_and_puts_a_caret_under_it() {
        let text = "[run]\nduration_s = \"long\"\n";
        let err = crate::world::World::from_source("bad.toml", text).unwrap_err();
        let report = render_report(&err);
        assert!(report.contains("bad.toml:2:14: run.duration_s"), "{report}");
        // The caret line sits under the quoted value, in the snippet of line 2.
        assert!(report.contains("duration_s = \"long\""), "{report}");
        assert!(report.contains("╰── here"), "{report}");
    }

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
        // A missing leaf falls back to its deepest existing parent: here the table header.
        let missing = doc.span_of("robot.inertia_kgm2");
        assert_eq!(&src[missing], "[robot]");
    }
}

//! Measured numbers in a lesson's prose: placeholders such as `{following.min_rho_m:.2f}`
//! that the lesson renderer fills from a run, so that a changed follower or crowd changes
//! the text with it instead of leaving it stale.
//!
//! A placeholder is `{[RUN/]QUANTITY[:.Nf]}`:
//! - `RUN`: a run of `[lesson.runs]` by name, or `tryN`, the run of the N-th "try this"
//!   (from 1); without it, the lesson's own run.
//! - `QUANTITY`: a metric column (`proxemic sweep`'s names, docs/metrics.md), or a value of
//!   the run's trace (the columns of `trace.csv`, one row a control tick):
//!   - `trace.COLUMN@T`: the value at the first tick at or after `T` s (`@end`: the last tick);
//!   - `AGG trace.COLUMN[@A..B]`, `AGG` one of `min`, `max`, `mean`, `argmin`, `argmax`
//!     (the time of the smallest or largest value), over ticks from `A` to `B` s (the whole
//!     run without a window);
//!   - `first trace.COLUMN>X[@A..B]`, `last ...` (also `<`): the time of the first or last
//!     tick where the condition holds, `never` if none.
//! - `:.Nf`: N decimals (without it, as the handout prints a metric).
//!
//! `{=TEXT}` is a number the lesson derives by hand from its inputs (a damping ratio from
//! Table I's gains, a geometric offset), printed as written: not measured, but marked as
//! given, so that `tests/lessons.rs` can require every other number in the prose to be a
//! measured placeholder or an input of the world.
//!
//! `{{` and `}}` write a brace.

use crate::runner::{Observer, ObserverError};
use crate::sim::Sim;

/// A placeholder as written in a lesson's text.
#[derive(Debug, Clone, PartialEq)]
pub struct Placeholder {
    /// The text from `{` to `}`, both included.
    pub raw: String,
    /// Byte offset of the `{` in the text.
    pub offset: usize,
    /// The run by name (`None`: the lesson's own run).
    pub run: Option<String>,
    /// What is measured.
    pub quantity: Quantity,
    /// Decimals to print (`None`: as the handout prints a metric).
    pub decimals: Option<usize>,
}

/// What a placeholder measures.
#[derive(Debug, Clone, PartialEq)]
pub enum Quantity {
    /// A metric column of the run's summary.
    Metric(String),
    /// A number derived by hand from the lesson's inputs (`{=0.625}`), printed as written.
    Given(String),
    /// A value read from the run's trace.
    Trace {
        /// How the ticks' values are reduced to one.
        agg: Aggregate,
        /// The trace column.
        column: String,
        /// The condition of `first`/`last`: `>` (true) or `<` (false), and the threshold.
        condition: Option<(bool, f64)>,
        /// Which ticks.
        when: When,
    },
}

/// How a trace placeholder reduces the ticks' values to one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aggregate {
    /// The value at one tick (`trace.COLUMN@T`).
    Value,
    /// The smallest value.
    Min,
    /// The largest value.
    Max,
    /// The mean.
    Mean,
    /// The time of the smallest value, s.
    ArgMin,
    /// The time of the largest value, s.
    ArgMax,
    /// The time of the first tick where the condition holds, s.
    First,
    /// The time of the last tick where the condition holds, s.
    Last,
}

/// Which ticks of the trace a placeholder reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum When {
    /// Every tick.
    All,
    /// The first tick at or after this time, s.
    At(f64),
    /// The last tick.
    End,
    /// The ticks from the first time to the second, s, ends included.
    Between(f64, f64),
}

/// A placeholder that does not parse: where, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct BadPlaceholder {
    /// The text from `{` to `}` (or to the end of the text when unclosed).
    pub raw: String,
    /// Byte offset of the `{` in the text.
    pub offset: usize,
    /// Why it does not parse.
    pub why: String,
}

/// A piece of lesson text: literal text or a placeholder.
#[derive(Debug, Clone, PartialEq)]
pub enum Piece {
    /// Text as written (braces unescaped).
    Text(String),
    /// A placeholder.
    Placeholder(Placeholder),
}

/// The text's pieces, or the first placeholder that does not parse.
pub fn parse(text: &str) -> Result<Vec<Piece>, BadPlaceholder> {
    let mut pieces = Vec::new();
    let mut literal = String::new();
    let mut rest = text;
    let mut at = 0;
    while let Some(i) = rest.find(['{', '}']) {
        literal.push_str(&rest[..i]);
        let tail = &rest[i..];
        if let Some(after) = tail.strip_prefix("{{").or_else(|| tail.strip_prefix("}}")) {
            literal.push_str(&tail[..1]);
            at += i + 2;
            rest = after;
            continue;
        }
        let offset = at + i;
        if tail.starts_with('}') {
            return Err(BadPlaceholder {
                raw: "}".into(),
                offset,
                why: "a `}` closes no placeholder (write `}}` for a brace)".into(),
            });
        }
        let Some(close) = tail.find('}') else {
            return Err(BadPlaceholder {
                raw: tail.to_string(),
                offset,
                why: "the placeholder is not closed with `}` (write `{{` for a brace)".into(),
            });
        };
        let raw = &tail[..=close];
        let placeholder = parse_one(&raw[1..close]).map_err(|why| BadPlaceholder {
            raw: raw.to_string(),
            offset,
            why,
        })?;
        if !literal.is_empty() {
            pieces.push(Piece::Text(std::mem::take(&mut literal)));
        }
        pieces.push(Piece::Placeholder(Placeholder {
            raw: raw.to_string(),
            offset,
            ..placeholder
        }));
        at += i + close + 1;
        rest = &tail[close + 1..];
    }
    literal.push_str(rest);
    if !literal.is_empty() {
        pieces.push(Piece::Text(literal));
    }
    Ok(pieces)
}

/// Every placeholder of `text`, or the first that does not parse.
pub fn placeholders(text: &str) -> Result<Vec<Placeholder>, BadPlaceholder> {
    Ok(parse(text)?
        .into_iter()
        .filter_map(|p| match p {
            Piece::Placeholder(p) => Some(p),
            Piece::Text(_) => None,
        })
        .collect())
}

/// `text` with each placeholder replaced by what `value` gives for it (or its error, with
/// the placeholder).
pub fn fill(
    text: &str,
    mut value: impl FnMut(&Placeholder) -> Result<String, String>,
) -> Result<String, BadPlaceholder> {
    let mut out = String::with_capacity(text.len());
    for piece in parse(text)? {
        match piece {
            Piece::Text(t) => out.push_str(&t),
            Piece::Placeholder(p) => out.push_str(&value(&p).map_err(|why| BadPlaceholder {
                raw: p.raw.clone(),
                offset: p.offset,
                why,
            })?),
        }
    }
    Ok(out)
}

fn number(s: &str, what: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("{what} {s:?} is not a number"))
}

/// The inside of `{...}`.
fn parse_one(inner: &str) -> Result<Placeholder, String> {
    let inner = inner.trim();
    if let Some(given) = inner.strip_prefix('=') {
        let given = given.trim();
        if given.is_empty() {
            return Err("`{=}` gives nothing: write the derived number, e.g. {=0.625}".into());
        }
        return Ok(Placeholder {
            raw: String::new(),
            offset: 0,
            run: None,
            quantity: Quantity::Given(given.to_string()),
            decimals: None,
        });
    }
    let (body, decimals) = match inner.rsplit_once(':') {
        Some((body, format)) => {
            let n = format
                .strip_prefix('.')
                .and_then(|f| f.strip_suffix('f'))
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|&n| n <= 6)
                .ok_or_else(|| {
                    format!("the format {format:?} is not `.Nf` (N decimals, 0 to 6)")
                })?;
            (body.trim(), Some(n))
        }
        None => (inner, None),
    };
    if body.is_empty() {
        return Err(
            "the placeholder is empty: write a metric, e.g. {following.min_rho_m:.2f}".into(),
        );
    }
    let (agg_word, expr) = match body.split_once(' ') {
        Some((a, e)) => (Some(a), e.trim()),
        None => (None, body),
    };
    let (run, expr) = match expr.split_once('/') {
        Some((r, e)) => (Some(r.trim().to_string()), e.trim()),
        None => (None, expr),
    };
    if let Some(r) = &run
        && (r.is_empty() || !r.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
    {
        return Err(format!("{r:?} is not a run's name (letters, digits, _)"));
    }
    let quantity = match expr.strip_prefix("trace.") {
        None => {
            if let Some(a) = agg_word {
                return Err(format!(
                    "{a:?} applies to a trace column (`{a} trace.COLUMN`), not to a metric"
                ));
            }
            if expr.is_empty() || expr.contains(char::is_whitespace) {
                return Err(format!("{expr:?} is not a metric's name"));
            }
            Quantity::Metric(expr.to_string())
        }
        Some(trace) => {
            let agg = match agg_word {
                None => Aggregate::Value,
                Some("min") => Aggregate::Min,
                Some("max") => Aggregate::Max,
                Some("mean") => Aggregate::Mean,
                Some("argmin") => Aggregate::ArgMin,
                Some("argmax") => Aggregate::ArgMax,
                Some("first") => Aggregate::First,
                Some("last") => Aggregate::Last,
                Some(other) => {
                    return Err(format!(
                        "{other:?} is not min, max, mean, argmin, argmax, first or last"
                    ));
                }
            };
            let (column, when) = match trace.split_once('@') {
                None => (trace, When::All),
                Some((c, w)) => (c, parse_when(w.trim())?),
            };
            let (column, condition) = match column.split_once(['>', '<']) {
                Some((c, x)) => {
                    let greater = column[c.len()..].starts_with('>');
                    (c.trim(), Some((greater, number(x, "the threshold")?)))
                }
                None => (column.trim(), None),
            };
            let conditional = matches!(agg, Aggregate::First | Aggregate::Last);
            if conditional != condition.is_some() {
                return Err(if conditional {
                    "first and last need a condition, e.g. `first trace.robot_contacts>0`".into()
                } else {
                    "only first and last take a condition".into()
                });
            }
            match (agg, when) {
                (Aggregate::Value, When::At(_) | When::End) => {}
                (Aggregate::Value, _) => {
                    return Err(format!(
                        "trace.{column} needs a time: `trace.{column}@T` or `@end`, or an aggregate such as `min trace.{column}`"
                    ));
                }
                (_, When::At(_) | When::End) => {
                    return Err("an aggregate takes a window `@A..B`, not one time".into());
                }
                _ => {}
            }
            if column.is_empty() {
                return Err("no trace column after `trace.`".into());
            }
            Quantity::Trace {
                agg,
                column: column.to_string(),
                condition,
                when,
            }
        }
    };
    Ok(Placeholder {
        raw: String::new(),
        offset: 0,
        run,
        quantity,
        decimals,
    })
}

fn parse_when(w: &str) -> Result<When, String> {
    if w == "end" {
        return Ok(When::End);
    }
    match w.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (
                number(a, "the window's start")?,
                number(b, "the window's end")?,
            );
            if a > b {
                return Err(format!("the window {a}..{b} runs backwards"));
            }
            Ok(When::Between(a, b))
        }
        None => Ok(When::At(number(w, "the time")?)),
    }
}

/// A run's trace as `trace.csv` would hold it, kept in memory: one row a control tick,
/// numbers only (a word or an empty field reads as NaN).
#[derive(Debug, Clone, Default)]
pub struct TraceTable {
    /// The column names ([`crate::record::columns`]).
    pub columns: Vec<String>,
    /// The rows, in tick order.
    pub rows: Vec<Vec<f64>>,
}

impl Observer for TraceTable {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        if self.columns.is_empty() {
            self.columns = crate::record::columns(sim);
        }
        let row = crate::record::trace_row(sim, 0)
            .iter()
            .map(|f| f.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        self.rows.push(row);
        Ok(())
    }
}

impl TraceTable {
    /// The index of `column`.
    pub fn column(&self, column: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == column)
    }

    /// `(time, value)` of `column` at every tick (NaN where the tick has none).
    pub fn series(&self, column: &str) -> Option<Vec<(f64, f64)>> {
        let c = self.column(column)?;
        Some(self.rows.iter().map(|r| (r[0], r[c])).collect())
    }

    /// What `agg` gives for `column` over `when` (`None`: nothing to measure, `never`).
    pub fn evaluate(
        &self,
        agg: Aggregate,
        column: &str,
        condition: Option<(bool, f64)>,
        when: When,
    ) -> Result<Option<f64>, String> {
        let series = self
            .series(column)
            .ok_or_else(|| format!("the trace has no column {column:?}"))?;
        let picked: Vec<(f64, f64)> = match when {
            When::All => series,
            When::End => series.last().copied().into_iter().collect(),
            // Small slack: a time of 2.0 belongs to the tick at 1.99999..
            When::At(t) => series
                .iter()
                .find(|(s, _)| *s >= t - 1e-9)
                .or(series.last())
                .copied()
                .into_iter()
                .collect(),
            When::Between(a, b) => series
                .into_iter()
                .filter(|(s, _)| *s >= a - 1e-9 && *s <= b + 1e-9)
                .collect(),
        };
        let finite = || picked.iter().filter(|(_, v)| v.is_finite());
        let best = |better: fn(f64, f64) -> bool| {
            finite().fold(None, |acc: Option<(f64, f64)>, &(t, v)| match acc {
                Some((_, bv)) if !better(v, bv) => acc,
                _ => Some((t, v)),
            })
        };
        let holds = |v: f64| match condition {
            Some((true, x)) => v > x,
            Some((false, x)) => v < x,
            None => false,
        };
        Ok(match agg {
            Aggregate::Value => picked.first().map(|(_, v)| *v).filter(|v| v.is_finite()),
            Aggregate::Min => best(|a, b| a < b).map(|(_, v)| v),
            Aggregate::Max => best(|a, b| a > b).map(|(_, v)| v),
            Aggregate::ArgMin => best(|a, b| a < b).map(|(t, _)| t),
            Aggregate::ArgMax => best(|a, b| a > b).map(|(t, _)| t),
            Aggregate::Mean => {
                let (n, sum) = finite().fold((0usize, 0.0), |(n, s), (_, v)| (n + 1, s + v));
                (n > 0).then(|| sum / n as f64)
            }
            Aggregate::First => finite().find(|(_, v)| holds(*v)).map(|(t, _)| *t),
            Aggregate::Last => finite().rev().find(|(_, v)| holds(*v)).map(|(t, _)| *t),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placeholders_parse_with_their_run_window_and_format() {
        let p = placeholders("held {slow/following.min_rho_m:.2f} m, {{not}} this").unwrap();
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].raw, "{slow/following.min_rho_m:.2f}");
        assert_eq!(p[0].offset, 5);
        assert_eq!(p[0].run.as_deref(), Some("slow"));
        assert_eq!(
            p[0].quantity,
            Quantity::Metric("following.min_rho_m".into())
        );
        assert_eq!(p[0].decimals, Some(2));
        let t = &placeholders("{first trace.robot_contacts>0@10..20:.2f}").unwrap()[0];
        assert_eq!(
            t.quantity,
            Quantity::Trace {
                agg: Aggregate::First,
                column: "robot_contacts".into(),
                condition: Some((true, 0.0)),
                when: When::Between(10.0, 20.0),
            }
        );
        let filled = fill("a {x} {{b}}", |_| Ok("1".into())).unwrap();
        assert_eq!(filled, "a 1 {b}");
    }

    #[test]
    fn a_bad_placeholder_says_where_and_why() {
        for (text, offset, why) in [
            ("x {following.min_rho_m:2f}", 2, "`.Nf`"),
            ("x {min following.min_rho_m}", 2, "trace column"),
            ("x {trace.rho_m}", 2, "needs a time"),
            ("x {first trace.rho_m@0..1}", 2, "need a condition"),
            ("x {median trace.rho_m}", 2, "is not min"),
            ("x {trace.rho_m@3..1}", 2, "backwards"),
            ("ab {open", 3, "not closed"),
            ("ab } x", 3, "closes no"),
        ] {
            let e = parse(text).unwrap_err();
            assert_eq!(e.offset, offset, "{text}: {e:?}");
            assert!(e.why.contains(why), "{text}: {}", e.why);
        }
    }

    #[test]
    fn trace_values_come_from_their_ticks_and_window() {
        let table = TraceTable {
            columns: vec!["time_s".into(), "rho_m".into()],
            rows: [
                (0.0, 2.0),
                (0.5, 1.0),
                (1.0, 0.5),
                (1.5, 0.8),
                (2.0, f64::NAN),
            ]
            .iter()
            .map(|&(t, v)| vec![t, v])
            .collect(),
        };
        let eval = |agg, cond, when| table.evaluate(agg, "rho_m", cond, when).unwrap();
        assert_eq!(eval(Aggregate::Value, None, When::At(0.4)), Some(1.0));
        assert_eq!(eval(Aggregate::Value, None, When::End), None);
        assert_eq!(eval(Aggregate::Min, None, When::All), Some(0.5));
        assert_eq!(eval(Aggregate::ArgMin, None, When::All), Some(1.0));
        assert_eq!(
            eval(Aggregate::Max, None, When::Between(0.4, 2.0)),
            Some(1.0)
        );
        assert_eq!(
            eval(Aggregate::Mean, None, When::Between(1.0, 1.5)),
            Some(0.65)
        );
        assert_eq!(
            eval(Aggregate::First, Some((false, 0.9)), When::All),
            Some(1.0)
        );
        assert_eq!(
            eval(Aggregate::Last, Some((false, 0.9)), When::All),
            Some(1.5)
        );
        assert_eq!(eval(Aggregate::First, Some((true, 5.0)), When::All), None);
        assert!(
            table
                .evaluate(Aggregate::Min, "beta", None, When::All)
                .is_err()
        );
    }
}

//! Time-series plots of a lesson's run for its handout: the distance rho with Hall's zones as
//! bands, the heading error beta, and the speeds v and w. Each is a [`Frame`] in a plot's own
//! coordinates (time along x, the value along y, both scaled into a 16 by 8 box), so the one
//! renderer draws it like a scene: bands and data as lines (in that order), axes and tick
//! labels, a legend naming each colour and a caption that says what is drawn.

use super::TraceTable;
use crate::proxemics;
use proxemic_frame::{Frame, Label, LegendEntry, Line, Rgba, Swatch, palette};

/// The plot box in its own coordinates: x from 0 to `WIDTH`, y from 0 to `HEIGHT`.
const WIDTH: f64 = 16.0;
const HEIGHT: f64 = 8.0;

/// One plot: its file stem (`rho`, `beta`, `v`, `w`) and its frame.
#[derive(Debug, Clone)]
pub struct Plot {
    /// The PNG's stem.
    pub name: String,
    /// What to draw.
    pub frame: Frame,
}

/// A horizontal band `[lo, hi]` of the value, in the plot's coordinates.
struct Band {
    lo: f64,
    hi: f64,
    color: Rgba,
    text: String,
}

/// The plots of `trace` (the lesson's run): rho with the intimate, personal and social zones
/// and rho_d; beta; v; w. A plot whose column the trace lacks is left out.
pub fn plots(trace: &TraceTable, rho_d_m: f64, title: &str) -> Vec<Plot> {
    specs(trace, rho_d_m, title)
        .iter()
        .map(|s| plot(s, f64::INFINITY))
        .collect()
}

/// A "nice" step for about four ticks over `span`.
fn tick_step(span: f64) -> f64 {
    let raw = (span / 4.0).max(1e-9);
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude)
}

fn line(from: [f64; 2], to: [f64; 2], width: f64, in_m: bool, color: Rgba) -> Line {
    Line {
        from_in_world_m: from,
        to_in_world_m: to,
        width,
        width_in_m: in_m,
        color,
        round: false,
    }
}

/// What one plot shows: its name, title and caption, the series with its unit, the bands
/// and the level.
struct Spec<'a> {
    name: &'a str,
    title: String,
    caption: String,
    series: Vec<(f64, f64)>,
    unit: &'a str,
    bands: Vec<Band>,
    level: Option<(f64, &'a str)>,
}

/// The plots' specs from `trace` (see [`plots`]).
fn specs<'a>(trace: &TraceTable, rho_d_m: f64, title: &str) -> Vec<Spec<'a>> {
    let mut out = Vec::new();
    if let Some(rho) = trace.series("rho_m") {
        let bands = vec![
            Band {
                lo: 0.0,
                hi: proxemics::INTIMATE_M,
                color: palette::VERMILLION.with_alpha(0.3),
                text: format!("intimate zone < {:.2} m", proxemics::INTIMATE_M),
            },
            Band {
                lo: proxemics::PERSONAL_M,
                hi: proxemics::SOCIAL_M,
                color: palette::INDIGO.with_alpha(0.12),
                text: format!(
                    "social zone {:.2}-{:.2} m",
                    proxemics::PERSONAL_M,
                    proxemics::SOCIAL_M
                ),
            },
        ];
        out.push(Spec {
            name: "rho",
            title: format!("{title}: distance rho to the target"),
            caption: "rho, m (orange); bands: intimate zone (vermillion), social zone (indigo); rho_d (sky-blue line)".into(),
            series: rho,
            unit: "m",
            bands,
            level: Some((rho_d_m, "rho_d")),
        });
    }
    for (name, column, unit, what) in [
        ("beta", "beta_rad", "rad", "heading error beta"),
        ("v", "robot_v_mps", "m/s", "speed v"),
        ("w", "robot_w_radps", "rad/s", "turn rate w"),
    ] {
        if let Some(series) = trace.series(column) {
            out.push(Spec {
                name,
                title: format!("{title}: {what}"),
                caption: format!("{name}, {unit} (orange) against time, s"),
                series,
                unit,
                bands: Vec::new(),
                level: None,
            });
        }
    }
    out
}

/// The plots of `trace` as a strip under a lesson's animation: the same four, scaled to the
/// whole run, with the data drawn up to `until_s` only, so that the curve grows as the
/// animation plays. A strip's panels are small: each is titled with what it shows and its
/// colours, without the handout plot's caption and legend.
pub fn strip(trace: &TraceTable, rho_d_m: f64, until_s: f64) -> Vec<Plot> {
    specs(trace, rho_d_m, "")
        .into_iter()
        .map(|s| {
            let title = match s.name {
                "rho" => "rho, m; bands: intimate, social; sky-blue line: rho_d".to_string(),
                name => format!("{name}, {}", s.unit),
            };
            let mut p = plot(&s, until_s);
            p.frame.title = Some(title);
            p.frame.caption = None;
            p.frame.legend.clear();
            p
        })
        .collect()
}

fn plot(spec: &Spec<'_>, until_s: f64) -> Plot {
    let Spec {
        name,
        ref title,
        ref caption,
        ref series,
        unit,
        ref bands,
        level,
    } = *spec;
    let finite: Vec<(f64, f64)> = series
        .iter()
        .copied()
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .collect();
    let t_end = finite.last().map_or(1.0, |(t, _)| *t).max(1e-3);
    let (mut lo, mut hi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, v)| {
            (l.min(*v), h.max(*v))
        });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    // Distances start at 0 and keep the level and the bands in view; others keep 0 in view.
    if !bands.is_empty() {
        lo = 0.0;
        hi = hi.max(level.map_or(0.0, |(l, _)| l) * 1.2);
    }
    lo = lo.min(0.0);
    hi = hi.max(0.0);
    if hi - lo < 1e-6 {
        hi = lo + 1.0;
    }
    let pad = 0.05 * (hi - lo);
    let (lo, hi) = (lo - if lo < 0.0 { pad } else { 0.0 }, hi + pad);
    let x = |t: f64| t / t_end * WIDTH;
    let y = |v: f64| (v - lo) / (hi - lo) * HEIGHT;
    let mut frame = Frame {
        bounds_in_world_m: [-2.2, -1.4, WIDTH + 0.6, HEIGHT + 0.4],
        background: palette::BACKGROUND,
        title: Some(title.to_string()),
        caption: Some(caption.to_string()),
        ..Frame::default()
    };
    for b in bands {
        let (b0, b1) = (y(b.lo.max(lo)), y(b.hi.min(hi)));
        if b1 > b0 {
            let mid = 0.5 * (b0 + b1);
            frame
                .lines
                .push(line([0.0, mid], [WIDTH, mid], b1 - b0, true, b.color));
            frame.legend.push(LegendEntry {
                color: b.color,
                swatch: Swatch::Fill,
                text: b.text.clone(),
            });
        }
    }
    if let Some((v, text)) = level {
        frame.lines.push(line(
            [0.0, y(v)],
            [WIDTH, y(v)],
            2.0,
            false,
            palette::SKY_BLUE,
        ));
        frame.legend.push(LegendEntry {
            color: palette::SKY_BLUE,
            swatch: Swatch::Line,
            text: format!("{text} = {v:.2} {unit}"),
        });
    }
    // Up to `until_s`: the strip's curve as far as the animation has played.
    for w in finite.windows(2).filter(|w| w[1].0 <= until_s + 1e-9) {
        frame.lines.push(line(
            [x(w[0].0), y(w[0].1)],
            [x(w[1].0), y(w[1].1)],
            2.5,
            false,
            palette::ORANGE,
        ));
    }
    frame.legend.insert(
        0,
        LegendEntry {
            color: palette::ORANGE,
            swatch: Swatch::Line,
            text: format!("{name}, {unit}"),
        },
    );
    // Axes: time along the bottom (at the value 0 where it is in view), the value up the left.
    let axis_y = y(0.0).clamp(0.0, HEIGHT);
    frame.lines.push(line(
        [0.0, axis_y],
        [WIDTH, axis_y],
        1.5,
        false,
        palette::BLACK,
    ));
    frame
        .lines
        .push(line([0.0, 0.0], [0.0, HEIGHT], 1.5, false, palette::BLACK));
    let label = |text: String, at: [f64; 2]| Label {
        text,
        color: palette::BLACK,
        anchors_in_world_m: vec![at],
        clearance_m: 0.15,
    };
    let step_t = tick_step(t_end);
    let mut t = 0.0;
    while t <= t_end + 1e-9 {
        frame.lines.push(line(
            [x(t), axis_y],
            [x(t), axis_y - 0.15],
            1.5,
            false,
            palette::BLACK,
        ));
        frame
            .labels
            .push(label(format!("{t} s"), [x(t), axis_y - 0.2]));
        t += step_t;
    }
    let step_v = tick_step(hi - lo);
    let mut v = (lo / step_v).ceil() * step_v;
    while v <= hi + 1e-9 {
        frame
            .lines
            .push(line([0.0, y(v)], [-0.15, y(v)], 1.5, false, palette::BLACK));
        let text = format!("{} {unit}", (v / step_v).round() * step_v);
        frame.labels.push(label(text, [-0.2, y(v)]));
        v += step_v;
    }
    Plot {
        name: name.to_string(),
        frame,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_distance_plot_has_its_bands_level_and_named_colours() {
        let table = TraceTable {
            columns: vec!["time_s".into(), "rho_m".into(), "beta_rad".into()],
            rows: (0..50)
                .map(|i| vec![i as f64 * 0.1, 2.0 - i as f64 * 0.02, 0.1])
                .collect(),
        };
        let p = plots(&table, 1.0, "L");
        let names: Vec<&str> = p.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["rho", "beta"]);
        let rho = &p[0].frame;
        // Two bands, the level, 49 data segments, two axes and their ticks.
        assert!(rho.lines.len() > 2 + 1 + 49 + 2);
        assert_eq!(rho.legend.len(), 4);
        let colours: Vec<_> = rho.legend.iter().map(|e| e.color.0).collect();
        for (i, a) in colours.iter().enumerate() {
            assert!(colours[i + 1..].iter().all(|b| b[..3] != a[..3]));
        }
        assert!(rho.caption.as_deref().unwrap().contains("orange"));
        assert_eq!(tick_step(20.0), 5.0);
        assert_eq!(tick_step(0.9), 0.5);
    }

    #[test]
    fn a_strip_draws_the_curve_up_to_its_time_on_the_whole_run_s_axes() {
        let table = TraceTable {
            columns: vec!["time_s".into(), "rho_m".into()],
            rows: (0..=50)
                .map(|i| vec![i as f64 * 0.1, 2.0 - i as f64 * 0.02])
                .collect(),
        };
        let data = |p: &Plot| {
            p.frame
                .lines
                .iter()
                .filter(|l| l.color == palette::ORANGE)
                .count()
        };
        let early = &strip(&table, 1.0, 1.0)[0];
        let late = &strip(&table, 1.0, 4.0)[0];
        let whole = &plots(&table, 1.0, "L")[0];
        // Segments end every 0.1 s: 10 of them by 1 s, 40 by 4 s, all 50 in the handout's.
        assert_eq!((data(early), data(late), data(whole)), (10, 40, 50));
        // The same axes and ticks at every time: only the curve grows.
        assert_eq!(early.frame.bounds_in_world_m, late.frame.bounds_in_world_m);
        assert_eq!(early.frame.labels, late.frame.labels);
        assert_eq!(early.frame.lines.len() + 30, late.frame.lines.len());
        assert!(early.frame.caption.is_none() && early.frame.legend.is_empty());
        assert!(early.frame.title.as_deref().unwrap().contains("rho_d"));
    }
}

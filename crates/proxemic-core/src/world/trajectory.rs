//! Recorded walks for `motion = "replay"`: the `replay` table of a `[[people]]` entry, the
//! three file formats it reads (a CSV of `time_s, id, x_m, y_m`; the ETH/UCY text format
//! `frame id x y`; JuPedSim's SQLite trajectory output), and the smooth motion a person
//! follows between the samples.
//!
//! Between samples a person moves along a cubic Hermite curve through the samples with
//! Catmull-Rom tangents (centred differences over the non-uniform sample times), so position
//! and velocity are continuous (C1). The tangent is zero at the first and the last sample:
//! before the first sample the person stands at it and after the last they stand at the last,
//! and the velocity stays continuous there too. The heading follows the velocity; below
//! [`HEADING_MIN_SPEED_MPS`] the person keeps the heading they had.

use crate::math::{Pose2, wrap_angle};
use crate::world::PersonMotion;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// Below this speed a replayed person keeps their heading: a standing person's recorded
/// position jitters by centimetres, and the direction of that jitter is not where they face.
pub const HEADING_MIN_SPEED_MPS: f64 = 0.1;

/// The `replay` table of a `[[people]]` entry with `motion = "replay"`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReplaySpec {
    /// The trajectory file, relative to the world file's folder.
    pub file: PathBuf,
    /// The file's format; by default from its extension (`.csv`, `.txt`, `.sqlite`/`.db`).
    #[serde(default)]
    pub format: Option<TrajectoryFormat>,
    /// The one id of the file this person walks; without it every id in the file becomes a
    /// person (a crowd), named `<entry id>_<file id>`.
    #[serde(default)]
    pub track: Option<String>,
    /// Frames per second of an ETH/UCY file (its first column counts frames).
    #[serde(default)]
    pub frame_rate_hz: Option<f64>,
    /// Added to every (scaled, possibly swapped) position, metres: where the file's origin
    /// lies in the world.
    #[serde(default)]
    pub offset_m: [f64; 2],
    /// Multiplies every position before the offset (file units to metres).
    #[serde(default = "one")]
    pub scale: f64,
    /// Reads the file's columns as `y x` instead of `x y` (some ETH/UCY files are written so).
    #[serde(default)]
    pub swap_xy: bool,
}

fn one() -> f64 {
    1.0
}

/// A trajectory file's format.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryFormat {
    /// Comma-separated with a header naming `time_s`, `id`, `x_m` and `y_m` (in any order).
    Csv,
    /// Whitespace-separated `frame id x y`, one sample a line; time is `frame / frame_rate_hz`.
    EthUcy,
    /// JuPedSim's SQLite output: `trajectory_data(frame, id, pos_x, pos_y, ...)` and the
    /// `fps` in `metadata`.
    Jupedsim,
}

impl TrajectoryFormat {
    /// The format as written in a world file.
    pub fn as_str(self) -> &'static str {
        match self {
            TrajectoryFormat::Csv => "csv",
            TrajectoryFormat::EthUcy => "eth_ucy",
            TrajectoryFormat::Jupedsim => "jupedsim",
        }
    }

    /// The format a file's extension implies, if any.
    pub fn from_extension(path: &Path) -> Option<TrajectoryFormat> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "csv" => Some(TrajectoryFormat::Csv),
            "txt" => Some(TrajectoryFormat::EthUcy),
            "sqlite" | "sqlite3" | "db" => Some(TrajectoryFormat::Jupedsim),
            _ => None,
        }
    }
}

/// Something wrong in a trajectory file, with where: `file:line:column` for text files
/// (column 0 when a whole line is meant), the table row for SQLite.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryError {
    /// The file.
    pub file: PathBuf,
    /// Where in it: `line:column`, or a row description for SQLite; empty for the whole file.
    pub at: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.at.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(f, "{}:{}: {}", self.file.display(), self.at, self.message)
        }
    }
}

impl std::error::Error for TrajectoryError {}

/// One person's samples and the curve through them, in world coordinates and in simulation
/// time (the file's earliest sample, over all its ids, plays at t = 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// The id in the file.
    pub id: String,
    /// Sample times, s, strictly increasing.
    pub times_s: Vec<f64>,
    /// Sample positions in the world, m.
    pub points_m: Vec<[f64; 2]>,
    /// Velocities at the samples (the Hermite tangents), m/s.
    pub tangents_mps: Vec<[f64; 2]>,
    /// The heading before the person first moves: along their first displacement.
    pub initial_heading_rad: f64,
}

impl Track {
    fn new(id: String, times_s: Vec<f64>, points_m: Vec<[f64; 2]>) -> Track {
        let n = points_m.len();
        let tangents_mps = (0..n)
            .map(|k| {
                if k == 0 || k + 1 == n {
                    [0.0, 0.0]
                } else {
                    let dt = times_s[k + 1] - times_s[k - 1];
                    [
                        (points_m[k + 1][0] - points_m[k - 1][0]) / dt,
                        (points_m[k + 1][1] - points_m[k - 1][1]) / dt,
                    ]
                }
            })
            .collect();
        let initial_heading_rad = points_m
            .windows(2)
            .map(|w| [w[1][0] - w[0][0], w[1][1] - w[0][1]])
            .find(|d| d[0] != 0.0 || d[1] != 0.0)
            .map_or(0.0, |d| d[1].atan2(d[0]));
        Track {
            id,
            times_s,
            points_m,
            tangents_mps,
            initial_heading_rad,
        }
    }

    /// Position and velocity at time `t_s`: on the Hermite curve between samples, standing at
    /// the first sample before it and at the last after it.
    pub fn position_velocity(&self, t_s: f64) -> ([f64; 2], [f64; 2]) {
        let n = self.times_s.len();
        if t_s <= self.times_s[0] {
            return (self.points_m[0], [0.0, 0.0]);
        }
        if t_s >= self.times_s[n - 1] {
            return (self.points_m[n - 1], [0.0, 0.0]);
        }
        // The segment [k, k + 1] that holds t_s.
        let k = self.times_s.partition_point(|&t| t <= t_s) - 1;
        let h = self.times_s[k + 1] - self.times_s[k];
        let s = (t_s - self.times_s[k]) / h;
        let (p0, p1) = (self.points_m[k], self.points_m[k + 1]);
        let (m0, m1) = (self.tangents_mps[k], self.tangents_mps[k + 1]);
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let (d00, d10, d01, d11) = (
            6.0 * s2 - 6.0 * s,
            3.0 * s2 - 4.0 * s + 1.0,
            -6.0 * s2 + 6.0 * s,
            3.0 * s2 - 2.0 * s,
        );
        let pos = |i: usize| h00 * p0[i] + h10 * h * m0[i] + h01 * p1[i] + h11 * h * m1[i];
        let vel = |i: usize| (d00 * p0[i] + d01 * p1[i]) / h + d10 * m0[i] + d11 * m1[i];
        ([pos(0), pos(1)], [vel(0), vel(1)])
    }

    /// The person's motion at `t_s`, given where they were one step of `dt_s` before
    /// (`before`, for the heading they keep when slow and the turning rate).
    pub fn sample(&self, t_s: f64, dt_s: f64, before: &PersonMotion) -> PersonMotion {
        let (pos, vel) = self.position_velocity(t_s);
        let speed = vel[0].hypot(vel[1]);
        let theta = if speed >= HEADING_MIN_SPEED_MPS {
            vel[1].atan2(vel[0])
        } else {
            before.pose.theta_rad
        };
        PersonMotion {
            pose: Pose2::new(pos[0], pos[1], theta),
            velocity_mps: vel,
            w_radps: wrap_angle(theta - before.pose.theta_rad) / dt_s,
            speed_mps: speed,
        }
    }

    /// The motion at t = 0 (no step before it).
    pub fn start(&self) -> PersonMotion {
        let (pos, vel) = self.position_velocity(0.0);
        let speed = vel[0].hypot(vel[1]);
        let theta = if speed >= HEADING_MIN_SPEED_MPS {
            vel[1].atan2(vel[0])
        } else {
            self.initial_heading_rad
        };
        PersonMotion {
            pose: Pose2::new(pos[0], pos[1], theta),
            velocity_mps: vel,
            w_radps: 0.0,
            speed_mps: speed,
        }
    }

    /// Time of the last sample, s.
    pub fn end_s(&self) -> f64 {
        *self.times_s.last().expect("a track has samples")
    }
}

/// Every track of a trajectory file, ordered by id (numerically where ids are integers).
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFile {
    /// The tracks.
    pub tracks: Vec<Track>,
}

/// One raw sample: file time, id, position in file units, and where it was read.
struct Raw {
    time_s: f64,
    id: String,
    xy: [f64; 2],
    at: String,
}

/// Files carried in memory, `(name relative to the world file's folder, contents)`: the
/// Python package's shipped walks, which its shipped worlds name.
pub type EmbeddedFiles = &'static [(&'static str, &'static str)];

/// Where a world's relative file names (its replays' trajectory files) are read from.
#[derive(Debug, Clone, PartialEq)]
pub struct FileSource {
    /// The world file's folder, which relative names are joined to.
    pub dir: PathBuf,
    /// When set, relative names are read from these files (an installed package, far from
    /// the repository the world came from) and never from the disk; absolute names always
    /// come from the disk.
    pub embedded: Option<EmbeddedFiles>,
}

impl FileSource {
    /// Relative names from `dir` on the disk.
    pub fn dir(dir: impl Into<PathBuf>) -> FileSource {
        FileSource {
            dir: dir.into(),
            embedded: None,
        }
    }

    /// The folder of the world file `file`, with `embedded` standing for its files if given.
    pub fn beside(file: &Path, embedded: Option<EmbeddedFiles>) -> FileSource {
        FileSource {
            dir: file.parent().unwrap_or(Path::new("")).to_path_buf(),
            embedded,
        }
    }

    /// The embedded text named `name`, when `name` is relative and files are embedded:
    /// `Some(Err(..))` when it is not among them.
    fn embedded_text(&self, name: &Path) -> Option<Result<&'static str, String>> {
        let files = self.embedded.filter(|_| name.is_relative())?;
        // "./walks/a.csv" names "walks/a.csv".
        let key = |p: &Path| -> PathBuf {
            p.components()
                .filter(|c| *c != std::path::Component::CurDir)
                .collect()
        };
        let want = key(name);
        Some(
            files
                .iter()
                .find(|(n, _)| key(Path::new(n)) == want)
                .map(|(_, text)| *text)
                .ok_or_else(|| {
                    let names: Vec<&str> = files.iter().map(|(n, _)| *n).collect();
                    format!(
                        "not among the files carried with this world ({})",
                        names.join(", ")
                    )
                }),
        )
    }
}

impl TrajectoryFile {
    /// Reads and checks the file `spec` names, resolved against `base_dir` (the world file's
    /// folder) when relative.
    pub fn load(spec: &ReplaySpec, base_dir: &Path) -> Result<TrajectoryFile, TrajectoryError> {
        TrajectoryFile::load_from(spec, &FileSource::dir(base_dir))
    }

    /// Reads and checks the file `spec` names from `files`.
    pub fn load_from(
        spec: &ReplaySpec,
        files: &FileSource,
    ) -> Result<TrajectoryFile, TrajectoryError> {
        let path = if spec.file.is_absolute() {
            spec.file.clone()
        } else {
            files.dir.join(&spec.file)
        };
        let embedded = files.embedded_text(&spec.file);
        let read_text = |path: &Path| match &embedded {
            Some(Ok(text)) => Ok(text.to_string()),
            Some(Err(message)) => Err(TrajectoryError {
                file: path.to_path_buf(),
                at: String::new(),
                message: message.clone(),
            }),
            None => read_text(path),
        };
        let whole = |message: String| TrajectoryError {
            file: path.clone(),
            at: String::new(),
            message,
        };
        let format = match spec
            .format
            .or_else(|| TrajectoryFormat::from_extension(&path))
        {
            Some(f) => f,
            None => {
                return Err(whole(
                    "cannot tell the format from the extension: give format = \"csv\", \
                     \"eth_ucy\" or \"jupedsim\""
                        .into(),
                ));
            }
        };
        let raw = match format {
            TrajectoryFormat::Csv => read_text(&path).and_then(|t| parse_csv(&path, &t))?,
            TrajectoryFormat::EthUcy => {
                let rate = spec.frame_rate_hz.ok_or_else(|| {
                    whole("an eth_ucy file counts frames: give frame_rate_hz".into())
                })?;
                read_text(&path).and_then(|t| parse_eth_ucy(&path, &t, rate))?
            }
            TrajectoryFormat::Jupedsim => match &embedded {
                None => read_jupedsim(&path)?,
                // SQLite reads a file, and carried files are text.
                Some(_) => {
                    return Err(whole(
                        "a JuPedSim SQLite file cannot be carried with a world; load the \
                         world from its file instead"
                            .into(),
                    ));
                }
            },
        };
        build(&path, raw, spec)
    }

    /// The track with file id `id`, if there is one.
    pub fn track(&self, id: &str) -> Option<&Track> {
        self.tracks.iter().find(|t| t.id == id)
    }
}

fn read_text(path: &Path) -> Result<String, TrajectoryError> {
    std::fs::read_to_string(path).map_err(|e| TrajectoryError {
        file: path.to_path_buf(),
        at: String::new(),
        message: format!("cannot read the trajectory file: {e}"),
    })
}

/// A finite number from `text`, or what is wrong with it.
fn number(text: &str, what: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("{what} is {v}, not a finite number")),
        Err(_) => Err(format!("{what} {:?} is not a number", text.trim())),
    }
}

/// An id as a person reads it: integral floats (`3.0`, `3.000e+00`) as integers.
fn normal_id(text: &str) -> String {
    let t = text.trim().trim_matches('"');
    match t.parse::<f64>() {
        Ok(v) if v.fract() == 0.0 && v.abs() < 1e15 => format!("{}", v as i64),
        _ => t.to_string(),
    }
}

fn parse_csv(path: &Path, text: &str) -> Result<Vec<Raw>, TrajectoryError> {
    let err = |line: usize, column: usize, message: String| TrajectoryError {
        file: path.to_path_buf(),
        at: format!("{line}:{column}"),
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        return Err(TrajectoryError {
            file: path.to_path_buf(),
            at: String::new(),
            message: "the file is empty: it needs a header time_s,id,x_m,y_m and samples".into(),
        });
    };
    let names: Vec<&str> = header
        .split(',')
        .map(|n| n.trim().trim_matches('"'))
        .collect();
    let mut col = [0usize; 4];
    for (k, want) in ["time_s", "id", "x_m", "y_m"].iter().enumerate() {
        col[k] = names.iter().position(|n| n == want).ok_or_else(|| {
            err(
                header_line,
                1,
                format!("the header has no column {want:?} (it needs time_s, id, x_m and y_m)"),
            )
        })?;
    }
    let mut out = Vec::new();
    for (line, l) in lines {
        // Each field with the 1-based column it starts at.
        let mut fields = Vec::new();
        let mut start = 0;
        for f in l.split(',') {
            fields.push((f, l[..start].chars().count() + 1));
            start += f.len() + 1;
        }
        let field = |k: usize, what: &str| {
            fields.get(col[k]).copied().ok_or_else(|| {
                err(
                    line,
                    l.chars().count() + 1,
                    format!(
                        "the line has {} field(s), and {what} is column {} of the header",
                        fields.len(),
                        col[k] + 1
                    ),
                )
            })
        };
        let (t, tc) = field(0, "time_s")?;
        let (id, _) = field(1, "id")?;
        let (x, xc) = field(2, "x_m")?;
        let (y, yc) = field(3, "y_m")?;
        let time_s = number(t, "time_s").map_err(|m| err(line, tc, m))?;
        let x = number(x, "x_m").map_err(|m| err(line, xc, m))?;
        let y = number(y, "y_m").map_err(|m| err(line, yc, m))?;
        out.push(Raw {
            time_s,
            id: normal_id(id),
            xy: [x, y],
            at: format!("{line}:{tc}"),
        });
    }
    Ok(out)
}

fn parse_eth_ucy(path: &Path, text: &str, rate_hz: f64) -> Result<Vec<Raw>, TrajectoryError> {
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let line = i + 1;
        if l.trim().is_empty() || l.trim_start().starts_with('#') {
            continue;
        }
        // Fields with their 1-based columns.
        let mut fields = Vec::new();
        let mut rest = l;
        let mut offset = 0;
        while let Some(s) = rest.find(|c: char| !c.is_whitespace()) {
            let tail = &rest[s..];
            let len = tail.find(char::is_whitespace).unwrap_or(tail.len());
            fields.push((&tail[..len], l[..offset + s].chars().count() + 1));
            offset += s + len;
            rest = &tail[len..];
        }
        let err = |column: usize, message: String| TrajectoryError {
            file: path.to_path_buf(),
            at: format!("{line}:{column}"),
            message,
        };
        if fields.len() < 4 {
            return Err(err(
                1,
                format!(
                    "{} field(s): an eth_ucy line holds frame, id, x and y",
                    fields.len()
                ),
            ));
        }
        let frame = number(fields[0].0, "the frame").map_err(|m| err(fields[0].1, m))?;
        let x = number(fields[2].0, "x").map_err(|m| err(fields[2].1, m))?;
        let y = number(fields[3].0, "y").map_err(|m| err(fields[3].1, m))?;
        out.push(Raw {
            time_s: frame / rate_hz,
            id: normal_id(fields[1].0),
            xy: [x, y],
            at: format!("{line}:{}", fields[0].1),
        });
    }
    Ok(out)
}

fn read_jupedsim(path: &Path) -> Result<Vec<Raw>, TrajectoryError> {
    use rusqlite::{Connection, OpenFlags};
    let whole = |message: String| TrajectoryError {
        file: path.to_path_buf(),
        at: String::new(),
        message,
    };
    if !path.is_file() {
        return Err(whole(
            "cannot read the trajectory file: no such file".into(),
        ));
    }
    let db = Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_ONLY)
        .map_err(|e| whole(format!("cannot open it as SQLite: {e}")))?;
    let fps: String = db
        .query_row("SELECT value FROM metadata WHERE key = 'fps'", [], |r| {
            r.get(0)
        })
        .map_err(|e| {
            whole(format!(
                "no fps in table metadata ({e}): is this JuPedSim's SqliteTrajectoryWriter output?"
            ))
        })?;
    let fps = number(&fps, "metadata fps").map_err(whole)?;
    if fps <= 0.0 {
        return Err(whole(format!("metadata fps is {fps}, not positive")));
    }
    let mut stmt = db
        .prepare("SELECT frame, id, pos_x, pos_y FROM trajectory_data ORDER BY id, frame")
        .map_err(|e| {
            whole(format!(
                "no table trajectory_data(frame, id, pos_x, pos_y): {e}"
            ))
        })?;
    let rows = stmt
        .query_map([], |r| {
            Ok((
                r.get::<_, i64>(0)?,
                r.get::<_, i64>(1)?,
                r.get::<_, f64>(2)?,
                r.get::<_, f64>(3)?,
            ))
        })
        .map_err(|e| whole(format!("cannot read trajectory_data: {e}")))?;
    let mut out = Vec::new();
    for row in rows {
        let (frame, id, x, y) =
            row.map_err(|e| whole(format!("a bad trajectory_data row: {e}")))?;
        let at = format!("trajectory_data row (frame {frame}, id {id})");
        if !(x.is_finite() && y.is_finite()) {
            return Err(TrajectoryError {
                file: path.to_path_buf(),
                at,
                message: format!("position ({x}, {y}) is not finite"),
            });
        }
        out.push(Raw {
            time_s: frame as f64 / fps,
            id: id.to_string(),
            xy: [x, y],
            at,
        });
    }
    Ok(out)
}

/// Groups the samples by id (in file order), checks each id's times increase, maps positions
/// into the world and shifts time so that the earliest sample plays at t = 0.
fn build(path: &Path, raw: Vec<Raw>, spec: &ReplaySpec) -> Result<TrajectoryFile, TrajectoryError> {
    if raw.is_empty() {
        return Err(TrajectoryError {
            file: path.to_path_buf(),
            at: String::new(),
            message: "the file holds no samples".into(),
        });
    }
    let t0 = raw.iter().map(|r| r.time_s).fold(f64::INFINITY, f64::min);
    // By id (integers in numeric order): times, world positions, where the last was read.
    type Samples = (Vec<f64>, Vec<[f64; 2]>, String);
    let mut by_id: BTreeMap<(Option<i64>, String), Samples> = BTreeMap::new();
    for r in raw {
        let (x, y) = if spec.swap_xy {
            (r.xy[1], r.xy[0])
        } else {
            (r.xy[0], r.xy[1])
        };
        let key = (r.id.parse::<i64>().ok(), r.id.clone());
        let entry = by_id
            .entry(key)
            .or_insert_with(|| (Vec::new(), Vec::new(), String::new()));
        let t = r.time_s - t0;
        if let Some(&last) = entry.0.last()
            && t <= last
        {
            return Err(TrajectoryError {
                file: path.to_path_buf(),
                at: r.at,
                message: format!(
                    "id {:?}: time {} s is not after its previous sample at {} s (at {}): \
                     each id's samples must come in increasing time",
                    r.id,
                    t + t0,
                    last + t0,
                    entry.2
                ),
            });
        }
        entry.0.push(t);
        entry.1.push([
            spec.scale * x + spec.offset_m[0],
            spec.scale * y + spec.offset_m[1],
        ]);
        entry.2 = r.at;
    }
    let tracks = by_id
        .into_iter()
        .map(|((_, id), (times, points, _))| Track::new(id, times, points))
        .collect();
    Ok(TrajectoryFile { tracks })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A replay of `file` with every option at its default.
    fn plain(file: &Path) -> ReplaySpec {
        ReplaySpec {
            file: file.into(),
            format: None,
            track: None,
            frame_rate_hz: None,
            offset_m: [0.0, 0.0],
            scale: 1.0,
            swap_xy: false,
        }
    }

    fn track(times: &[f64], points: &[[f64; 2]]) -> Track {
        Track::new("a".into(), times.to_vec(), points.to_vec())
    }

    #[test]
    fn the_curve_passes_through_every_sample() {
        let t = track(
            &[0.0, 1.0, 2.5, 3.0],
            &[[0.0, 0.0], [1.0, 0.5], [2.0, 2.0], [2.2, 3.0]],
        );
        for (time, p) in t.times_s.iter().zip(&t.points_m) {
            let (q, _) = t.position_velocity(*time);
            assert!((q[0] - p[0]).abs() < 1e-12 && (q[1] - p[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn velocity_is_continuous_across_samples_and_matches_the_position() {
        let t = track(
            &[0.0, 1.0, 2.5, 3.0],
            &[[0.0, 0.0], [1.0, 0.5], [2.0, 2.0], [2.2, 3.0]],
        );
        let eps = 1e-7;
        for &knot in &t.times_s {
            let (_, before) = t.position_velocity(knot - eps);
            let (_, after) = t.position_velocity(knot + eps);
            // A C1 curve: the two sides differ by O(eps) times the acceleration.
            assert!((before[0] - after[0]).abs() < 1e-5 && (before[1] - after[1]).abs() < 1e-5);
        }
        // The velocity is the derivative of the position (central difference, O(h^2)).
        for time in [0.3, 1.7, 2.8] {
            let h = 1e-5;
            let (a, _) = t.position_velocity(time - h);
            let (b, _) = t.position_velocity(time + h);
            let (_, v) = t.position_velocity(time);
            for ((a, b), v) in a.iter().zip(b).zip(v) {
                assert!(((b - a) / (2.0 * h) - v).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn a_person_stands_at_the_ends_and_faces_the_way_they_move() {
        let t = track(&[1.0, 2.0, 3.0], &[[0.0, 0.0], [0.0, 1.0], [0.0, 2.0]]);
        assert_eq!(t.position_velocity(0.0), ([0.0, 0.0], [0.0, 0.0]));
        assert_eq!(t.position_velocity(9.0), ([0.0, 2.0], [0.0, 0.0]));
        // Standing before the first sample, facing along the first displacement (+y).
        let start = t.start();
        assert!((start.pose.theta_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // Mid-walk, the heading is the velocity's direction and the speed its length.
        let m = t.sample(2.0, 0.01, &start);
        assert!((m.pose.theta_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(
            (m.speed_mps - 1.0).abs() < 1e-12,
            "centred tangent: 2 m over 2 s"
        );
    }

    #[test]
    fn csv_errors_name_line_and_column() {
        let p = Path::new("w.csv");
        let e = parse_csv(p, "time_s,id,x_m\n0,a,1\n").err().unwrap();
        assert_eq!(e.at, "1:1");
        assert!(e.message.contains("\"y_m\""), "{}", e.message);
        let e = parse_csv(p, "time_s,id,x_m,y_m\n0,a,1,2\n0.5,a,NaN,2\n")
            .err()
            .unwrap();
        assert_eq!(e.to_string(), "w.csv:3:7: x_m is NaN, not a finite number");
        let raw = parse_csv(p, "time_s,id,x_m,y_m\n1,a,0,0\n0.5,a,1,0\n").unwrap();
        let spec = plain(p);
        let e = build(p, raw, &spec).err().unwrap();
        assert_eq!(e.at, "3:1");
        assert!(
            e.message.contains("not after its previous sample"),
            "{}",
            e.message
        );
    }

    #[test]
    fn eth_ucy_frames_become_seconds_and_positions_map_into_the_world() {
        let p = Path::new("e.txt");
        let raw =
            parse_eth_ucy(p, "780.0\t1.0\t8.46\t3.59\n790.0\t1.0\t9.57\t3.79\n", 25.0).unwrap();
        let spec = ReplaySpec {
            file: p.into(),
            format: None,
            track: None,
            frame_rate_hz: Some(25.0),
            offset_m: [1.0, -1.0],
            scale: 2.0,
            swap_xy: true,
        };
        let f = build(p, raw, &spec).unwrap();
        let t = f.track("1").expect("integral float ids read as integers");
        // 790 / 25 - 780 / 25: the difference of two seconds near 31.6 s carries their
        // rounding, a few ulps of 31.6.
        assert_eq!(t.times_s[0], 0.0);
        assert!((t.times_s[1] - 0.4).abs() <= 4.0 * f64::EPSILON * 31.6);
        assert_eq!(t.points_m[0], [2.0 * 3.59 + 1.0, 2.0 * 8.46 - 1.0]);
        let e = parse_eth_ucy(p, "1 2 3\n", 25.0).err().unwrap();
        assert_eq!(e.at, "1:1");
    }

    #[test]
    fn carried_files_stand_for_the_disk_and_say_which_they_hold() {
        const FILES: EmbeddedFiles = &[("walks/a.csv", "time_s,id,x_m,y_m\n0,7,0,0\n1,7,1,0\n")];
        // A folder that does not exist: nothing may come from the disk.
        let source = FileSource::beside(Path::new("/nowhere/w.toml"), Some(FILES));
        let spec = |file: &str| plain(Path::new(file));
        for name in ["walks/a.csv", "./walks/a.csv"] {
            let f = TrajectoryFile::load_from(&spec(name), &source).unwrap();
            assert_eq!(f.track("7").unwrap().points_m, [[0.0, 0.0], [1.0, 0.0]]);
        }
        let e = TrajectoryFile::load_from(&spec("walks/b.csv"), &source).unwrap_err();
        assert_eq!(e.file, Path::new("/nowhere/walks/b.csv"));
        assert!(e.message.contains("walks/a.csv"), "{}", e.message);
        let e = TrajectoryFile::load_from(&spec("walks/a.sqlite"), &source).unwrap_err();
        assert!(e.message.contains("cannot be carried"), "{}", e.message);
        // An absolute name is the disk's, carried files or not.
        let e = TrajectoryFile::load_from(&spec("/nowhere/walks/a.csv"), &source).unwrap_err();
        assert!(e.message.contains("cannot read"), "{}", e.message);
    }
}

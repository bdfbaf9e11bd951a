//! Benchmark suites (`proxemic bench suite`, `docs/benchmark.md`): a versioned matrix of
//! scenarios, each a world template filled per episode from its seed, run with several
//! controllers and many seeds, scored with the episode metrics
//! ([`crate::metrics::episode`]) and aggregated with confidence intervals ([`stats`]).
//!
//! A suite is a folder: `suite.toml` (the matrix), the templates it names, and
//! `controllers.toml` (one parameter table per controller the suite runs). Its name and the
//! SHA-256 of all its files go into every output, so that numbers from two versions are never
//! mixed. A suite may extend a built-in one (`extends = "follow-v1"`): it takes the base's
//! templates, controllers and, unless it lists its own, its scenarios, and changes what it
//! names (the tracker, say); its SHA-256 then covers the base's files too. The built-in suites
//! are `follow-v1` (`benchmarks/follow-v1/`, the oracle tracker) and the default, `follow-v2`
//! (`benchmarks/follow-v2/`: follow-v1's matrix with the line-of-sight tracker).

use crate::world::{World, WorldError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub mod output;
pub mod run;
pub mod stats;

/// The suites built into the binary, by name: each file of the suite's folder, as text.
const BUILTIN: &[(&str, &[(&str, &str)])] = &[
    (
        "follow-v1",
        &[
            (
                "suite.toml",
                include_str!("../../../../benchmarks/follow-v1/suite.toml"),
            ),
            (
                "controllers.toml",
                include_str!("../../../../benchmarks/follow-v1/controllers.toml"),
            ),
            (
                "corner.toml",
                include_str!("../../../../benchmarks/follow-v1/corner.toml"),
            ),
            (
                "corridor.toml",
                include_str!("../../../../benchmarks/follow-v1/corridor.toml"),
            ),
            (
                "doorway.toml",
                include_str!("../../../../benchmarks/follow-v1/doorway.toml"),
            ),
            (
                "formation.toml",
                include_str!("../../../../benchmarks/follow-v1/formation.toml"),
            ),
            (
                "intersection.toml",
                include_str!("../../../../benchmarks/follow-v1/intersection.toml"),
            ),
            (
                "open.toml",
                include_str!("../../../../benchmarks/follow-v1/open.toml"),
            ),
            (
                "open_empty.toml",
                include_str!("../../../../benchmarks/follow-v1/open_empty.toml"),
            ),
            (
                "pillars.toml",
                include_str!("../../../../benchmarks/follow-v1/pillars.toml"),
            ),
            (
                "stop_step_back.toml",
                include_str!("../../../../benchmarks/follow-v1/stop_step_back.toml"),
            ),
        ],
    ),
    (
        "follow-v2",
        &[
            (
                "suite.toml",
                include_str!("../../../../benchmarks/follow-v2/suite.toml"),
            ),
            (
                "controllers.toml",
                include_str!("../../../../benchmarks/follow-v2/controllers.toml"),
            ),
        ],
    ),
];

/// The name of the default suite.
pub const DEFAULT_SUITE: &str = "follow-v2";

/// The line-of-sight tracker's `[sensing.tracker]` with field of view `$fov_rad`.
macro_rules! line_of_sight_tracker {
    ($fov_rad:literal) => {
        concat!(
            "[sensing.tracker]\nrate_hz = 20.0\nline_of_sight = true\nrange_m = 10.0\n",
            "fov_rad = ",
            $fov_rad,
            "\nmin_visible_fraction = 0.5\nassociation = \"nearest\"\ngate_m = 1.0\n"
        )
    };
}

/// The target trackers a suite may name, and the `[sensing.tracker]` text each puts into the
/// worlds: `oracle` sees the target through walls and crowds (follow-v1's); `line_of_sight`
/// sees them as a forward camera would (20 Hz, 10 m, a 120-degree field of view, half the
/// person's disc in sight, taking the nearest person within 1 m of the prediction while the
/// target is unseen), so that episodes can lose the person and the perception metrics count;
/// `line_of_sight_360` is the same all round (a lidar's person tracker), for a robot that
/// keeps its person beside it, outside a forward camera's view.
pub const TRACKERS: &[(&str, &str)] = &[
    ("oracle", ""),
    ("line_of_sight", line_of_sight_tracker!("2.0944")),
    (
        "line_of_sight_360",
        line_of_sight_tracker!("6.283185307179586"),
    ),
];

/// Whether [`TRACKERS`] has `name`.
fn is_tracker(name: &str) -> bool {
    TRACKERS.iter().any(|(t, _)| *t == name)
}

/// The names of [`TRACKERS`], for an error that lists them.
fn tracker_names() -> String {
    TRACKERS
        .iter()
        .map(|(t, _)| *t)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Why a suite could not be loaded or an episode's world could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    /// No suite of that name is built in, and it is no folder with a `suite.toml`.
    #[error("unknown suite {name:?}: the built-in suites are {}; or give a folder with a suite.toml", known.join(", "))]
    Unknown {
        /// What was asked for.
        name: String,
        /// The built-in suites.
        known: Vec<String>,
    },
    /// A file of the suite could not be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A suite file is wrong at a place: `file:line:column: what`.
    #[error("{file}:{line}:{column}: {message}")]
    At {
        /// The file, as the suite names it.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A controller the suite has no table for.
    #[error("unknown controller {name:?}: this suite runs {}", known.join(", "))]
    UnknownController {
        /// What was asked for.
        name: String,
        /// The controllers of `controllers.toml`.
        known: Vec<String>,
    },
    /// An episode's filled template is not a valid world.
    #[error(transparent)]
    World(#[from] Box<WorldError>),
}

/// One scenario of the matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Its name, unique in the suite (`corridor-1.5`).
    pub name: String,
    /// Its family (`corridor`): the report compares within families.
    pub family: String,
    /// The template's file name in the suite's folder.
    pub template: String,
    /// Simulated seconds of each episode.
    pub duration_s: f64,
    /// Fixed values, by placeholder name (the suite's `[set]` under the scenario's own).
    pub set: BTreeMap<String, toml::Value>,
    /// Values drawn per episode, uniform in `[low, high]`, by placeholder name.
    pub draw: BTreeMap<String, [f64; 2]>,
    /// The tracker its worlds use ([`TRACKERS`]): the suite's, unless its values name
    /// another (`tracker = "line_of_sight_360"`).
    pub tracker: String,
}

/// A loaded suite.
#[derive(Debug, Clone)]
pub struct Suite {
    /// Its name (`follow-v1`).
    pub name: String,
    /// One line on what it covers.
    pub description: String,
    /// Hex SHA-256 of all its files (names and texts, in name order).
    pub sha256: String,
    /// The tracker its worlds use (one of [`TRACKERS`]).
    pub tracker: String,
    /// The scenarios, in matrix order.
    pub scenarios: Vec<Scenario>,
    /// The controllers `controllers.toml` has a table for, in its order.
    pub controllers: Vec<String>,
    files: BTreeMap<String, String>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct MatrixFile {
    name: String,
    #[serde(default)]
    extends: Option<toml::Spanned<String>>,
    #[serde(default)]
    description: String,
    duration_s: Option<toml::Spanned<f64>>,
    tracker: Option<toml::Spanned<String>>,
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    /// Values for named scenarios (of this suite or the one it extends), over their own.
    #[serde(default)]
    scenario_set: BTreeMap<String, toml::Spanned<BTreeMap<String, toml::Value>>>,
    #[serde(default)]
    scenario: Vec<ScenarioFile>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: toml::Spanned<String>,
    family: String,
    template: toml::Spanned<String>,
    #[serde(default)]
    duration_s: Option<f64>,
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    #[serde(default)]
    draw: BTreeMap<String, toml::Spanned<[f64; 2]>>,
}

/// The 1-based line and column of byte `offset` of `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |i| before.len() - i - 1)
        + 1;
    (line, column)
}

fn at(file: &str, text: &str, offset: usize, message: String) -> SuiteError {
    let (line, column) = line_column(text, offset);
    SuiteError::At {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> SuiteError {
    at(
        file,
        text,
        e.span().map_or(0, |s| s.start),
        e.message().trim().to_string(),
    )
}

/// The names of the built-in suites.
pub fn builtin_names() -> Vec<String> {
    BUILTIN.iter().map(|(n, _)| n.to_string()).collect()
}

impl Suite {
    /// The suite `name_or_dir`: a built-in one by name, else a folder holding a `suite.toml`.
    pub fn find(name_or_dir: &str) -> Result<Suite, SuiteError> {
        if let Some((_, files)) = BUILTIN.iter().find(|(n, _)| *n == name_or_dir) {
            let files = files
                .iter()
                .map(|(f, t)| (f.to_string(), t.to_string()))
                .collect();
            return Suite::from_files(files);
        }
        let dir = Path::new(name_or_dir);
        if dir.join("suite.toml").is_file() {
            return Suite::load_dir(dir);
        }
        Err(SuiteError::Unknown {
            name: name_or_dir.to_string(),
            known: builtin_names(),
        })
    }

    /// The suite in folder `dir`: every `.toml` file in it.
    pub fn load_dir(dir: &Path) -> Result<Suite, SuiteError> {
        let read_err = |path: &Path| {
            let path = path.to_path_buf();
            move |source| SuiteError::Read { path, source }
        };
        let mut files = BTreeMap::new();
        for entry in std::fs::read_dir(dir).map_err(read_err(dir))? {
            let path = entry.map_err(read_err(dir))?.path();
            if path.extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(&path).map_err(read_err(&path))?;
                let name = path.file_name().expect("a file").to_string_lossy();
                files.insert(name.into_owned(), text);
            }
        }
        Suite::from_files(files)
    }

    /// The suite made of `files` (file name to text): `suite.toml`, `controllers.toml` and
    /// the templates, every one checked (each template filled once) before anything runs.
    pub fn from_files(files: BTreeMap<String, String>) -> Result<Suite, SuiteError> {
        let missing = |f: &str| SuiteError::At {
            file: f.to_string(),
            line: 1,
            column: 1,
            message: format!("the suite has no {f}"),
        };
        let text = files
            .get("suite.toml")
            .ok_or_else(|| missing("suite.toml"))?
            .clone();
        let text = text.as_str();
        let mut m: MatrixFile =
            toml::from_str(text).map_err(|e| toml_error("suite.toml", text, &e))?;
        let mut files = files;
        // Where the scenarios were written, for their errors' places.
        let mut scenarios_in = ("suite.toml".to_string(), text.to_string());
        if let Some(base_name) = m.extends.take() {
            let base = BUILTIN
                .iter()
                .find(|(n, _)| *n == base_name.get_ref())
                .ok_or_else(|| {
                    at(
                        "suite.toml",
                        text,
                        base_name.span().start,
                        format!(
                            "extends {:?}: a suite extends a built-in one: {}",
                            base_name.get_ref(),
                            builtin_names().join(", ")
                        ),
                    )
                })?;
            let base_files: BTreeMap<String, String> = base
                .1
                .iter()
                .map(|(f, t)| (f.to_string(), t.to_string()))
                .collect();
            let base_text = &base_files["suite.toml"];
            let b: MatrixFile = toml::from_str(base_text)
                .map_err(|e| toml_error(&format!("{}/suite.toml", base.0), base_text, &e))?;
            // The child's own values win; what it leaves out comes from the base.
            m.duration_s = m.duration_s.or(b.duration_s);
            m.tracker = m.tracker.or(b.tracker);
            let mut set = b.set;
            set.extend(std::mem::take(&mut m.set));
            m.set = set;
            let mut scenario_set = b.scenario_set;
            scenario_set.extend(std::mem::take(&mut m.scenario_set));
            m.scenario_set = scenario_set;
            if m.scenario.is_empty() {
                m.scenario = b.scenario;
                scenarios_in = (format!("{}/suite.toml", base.0), base_text.clone());
            }
            // The base's files join under the child's (which may replace any), its matrix
            // under its own name, so that the digest covers all that the suite runs.
            for (f, t) in base_files {
                if f == "suite.toml" {
                    files.insert(format!("{}/suite.toml", base.0), t);
                } else {
                    files.entry(f).or_insert(t);
                }
            }
        }
        let need = |what: &str| SuiteError::At {
            file: "suite.toml".into(),
            line: 1,
            column: 1,
            message: format!("the matrix gives no {what} (nor a suite it extends)"),
        };
        let duration_s = *m
            .duration_s
            .as_ref()
            .ok_or_else(|| need("duration_s"))?
            .get_ref();
        let tracker_at = m.tracker.as_ref().ok_or_else(|| need("tracker"))?;
        let tracker = tracker_at.get_ref().clone();
        if !is_tracker(&tracker) {
            return Err(at(
                "suite.toml",
                text,
                tracker_at.span().start,
                format!("unknown tracker {tracker:?}: known are {}", tracker_names()),
            ));
        }
        if m.scenario.is_empty() {
            return Err(need("[[scenario]]"));
        }
        let controllers_text = files
            .get("controllers.toml")
            .ok_or_else(|| missing("controllers.toml"))?;
        let controllers = controller_names(controllers_text)?;
        for (name, values) in &m.scenario_set {
            if !m.scenario.iter().any(|s| s.name.get_ref() == name) {
                let known: Vec<&str> = m
                    .scenario
                    .iter()
                    .map(|s| s.name.get_ref().as_str())
                    .collect();
                return Err(at(
                    "suite.toml",
                    text,
                    values.span().start,
                    format!(
                        "scenario_set names {name:?}, which is no scenario of the suite: {}",
                        known.join(", ")
                    ),
                ));
            }
        }
        let mut scenarios: Vec<Scenario> = Vec::new();
        let text_of_matrix = text;
        let (file, text) = (scenarios_in.0.as_str(), scenarios_in.1.as_str());
        for s in m.scenario {
            let name = s.name.get_ref().clone();
            if scenarios.iter().any(|o| o.name == name) {
                return Err(at(
                    file,
                    text,
                    s.name.span().start,
                    format!("scenario {name:?} is named twice"),
                ));
            }
            let template = s.template.get_ref().clone();
            if !files.contains_key(&template) || template == "suite.toml" {
                return Err(at(
                    file,
                    text,
                    s.template.span().start,
                    format!("no template {template:?} in the suite's folder"),
                ));
            }
            let mut draw = BTreeMap::new();
            for (k, v) in s.draw {
                let [lo, hi] = *v.get_ref();
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    return Err(at(
                        file,
                        text,
                        v.span().start,
                        format!("draw {k} = [{lo}, {hi}]: give [low, high] with low <= high"),
                    ));
                }
                draw.insert(k, [lo, hi]);
            }
            let mut set = m.set.clone();
            set.extend(s.set);
            // Where the scenario's values were written, for an error in them.
            let mut values_at = (file, text, s.name.span().start);
            if let Some(values) = m.scenario_set.get(&name) {
                set.extend(values.get_ref().clone());
                values_at = ("suite.toml", text_of_matrix, values.span().start);
            }
            let scenario_tracker = match set.remove("tracker") {
                None => tracker.clone(),
                Some(toml::Value::String(t)) if is_tracker(&t) => t,
                Some(other) => {
                    return Err(at(
                        values_at.0,
                        values_at.1,
                        values_at.2,
                        format!(
                            "scenario {name:?}: tracker = {other}: name a tracker: {}",
                            tracker_names()
                        ),
                    ));
                }
            };
            scenarios.push(Scenario {
                name,
                family: s.family,
                template,
                duration_s: s.duration_s.unwrap_or(duration_s),
                set,
                draw,
                tracker: scenario_tracker,
            });
        }
        let sha256 = digest(&files);
        let suite = Suite {
            name: m.name,
            description: m.description,
            sha256,
            tracker,
            scenarios,
            controllers,
            files,
        };
        // Every template must fill with every controller: typos show now, with their place.
        for (i, _) in suite.scenarios.iter().enumerate() {
            for c in &suite.controllers {
                suite.world_text(i, 1, c)?;
            }
        }
        Ok(suite)
    }

    /// The text of file `name` of the suite.
    pub fn file(&self, name: &str) -> Option<&str> {
        self.files.get(name).map(String::as_str)
    }

    /// The scenario named `name`, by index.
    pub fn scenario_index(&self, name: &str) -> Option<usize> {
        self.scenarios.iter().position(|s| s.name == name)
    }

    /// Checks that the suite runs `controller`.
    pub fn check_controller(&self, controller: &str) -> Result<(), SuiteError> {
        if self.controllers.iter().any(|c| c == controller) {
            Ok(())
        } else {
            Err(SuiteError::UnknownController {
                name: controller.to_string(),
                known: self.controllers.clone(),
            })
        }
    }

    /// The run seed of episode `seed` (1, 2, ...) of scenario `scenario`: the first 8 bytes of
    /// SHA-256 of `suite/scenario/seed`, so that every controller meets the same episode and
    /// no two scenarios share a seed.
    pub fn run_seed(&self, scenario: usize, seed: u64) -> u64 {
        let key = format!("{}/{}/{seed}", self.name, self.scenarios[scenario].name);
        let d = Sha256::digest(key.as_bytes());
        // Keep it within TOML's integers (i64).
        u64::from_le_bytes(d[..8].try_into().expect("8 bytes")) >> 1
    }

    /// The placeholder values of an episode: the scenario's fixed values, its draws (from the
    /// run seed, in name order, rounded to mm or ms), and the built-ins.
    fn values(&self, scenario: usize, seed: u64) -> BTreeMap<String, String> {
        let s = &self.scenarios[scenario];
        let run_seed = self.run_seed(scenario, seed);
        let mut values: BTreeMap<String, String> = s
            .set
            .iter()
            .map(|(k, v)| {
                let text = match v {
                    toml::Value::String(s) => s.clone(),
                    other => other.to_string(),
                };
                (k.clone(), text)
            })
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(run_seed);
        for (k, [lo, hi]) in &s.draw {
            let x = lo + (hi - lo) * rng.random::<f64>();
            values.insert(k.clone(), format_float((x * 1000.0).round() / 1000.0));
        }
        values.insert("seed".into(), run_seed.to_string());
        values.insert("duration_s".into(), format_float(s.duration_s));
        let tracker = TRACKERS
            .iter()
            .find(|(t, _)| *t == s.tracker)
            .map_or("", |(_, text)| text);
        values.insert("tracker".into(), tracker.to_string());
        values
    }

    /// The world file of episode `seed` of scenario `scenario` with `controller`: the
    /// template filled in, with the `[controller]` section of `controllers.toml`.
    pub fn world_text(
        &self,
        scenario: usize,
        seed: u64,
        controller: &str,
    ) -> Result<String, SuiteError> {
        self.check_controller(controller)?;
        self.fill_world(scenario, seed, Some(controller))
    }

    /// The world file of episode `seed` of scenario `scenario` for a controller the program
    /// supplies: `kind = "external"` with the scenario's rho_d as its desired distance.
    pub fn world_text_external(&self, scenario: usize, seed: u64) -> Result<String, SuiteError> {
        self.fill_world(scenario, seed, None)
    }

    /// The filled template with built-in `controller`'s section, or the external one.
    fn fill_world(
        &self,
        scenario: usize,
        seed: u64,
        controller: Option<&str>,
    ) -> Result<String, SuiteError> {
        let s = &self.scenarios[scenario];
        let mut values = self.values(scenario, seed);
        let section = match controller {
            Some(controller) => {
                let filled = fill("controllers.toml", &self.files["controllers.toml"], &values)?;
                let controllers: toml::Table = toml::from_str(&filled)
                    .map_err(|e| toml_error("controllers.toml (filled)", &filled, &e))?;
                controller_section(&controllers, controller)
            }
            None => {
                let rho = values.get("rho_d_m").map_or("1.0", String::as_str);
                let table: toml::Table = toml::from_str(&format!("desired_distance_m = {rho}"))
                    .map_err(|e| toml_error("suite.toml (rho_d_m)", rho, &e))?;
                let mut tables = toml::Table::new();
                tables.insert("external".into(), toml::Value::Table(table));
                controller_section(&tables, "external")
            }
        };
        values.insert("controller".into(), section);
        let text = fill(&s.template, &self.files[&s.template], &values)?;
        Ok(format!("name = \"{}/{}\"\n{text}", self.name, s.name))
    }

    /// The world of an episode, checked; `external` for a controller the program supplies.
    pub fn world(
        &self,
        scenario: usize,
        seed: u64,
        controller: &str,
        external: bool,
    ) -> Result<World, SuiteError> {
        let text = if external {
            self.world_text_external(scenario, seed)?
        } else {
            self.world_text(scenario, seed, controller)?
        };
        let file = format!(
            "{}/{}/seed-{seed}/{controller}.toml",
            self.name, self.scenarios[scenario].name
        );
        Ok(World::from_source(file, &text).map_err(Box::new)?)
    }
}

/// A float as a TOML value: `1.0`, not `1`.
fn format_float(x: f64) -> String {
    toml::Value::Float(x).to_string()
}

/// The top-level tables of `controllers.toml`, in file order.
fn controller_names(text: &str) -> Result<Vec<String>, SuiteError> {
    // Placeholders are no TOML: read the table headers.
    let names: Vec<String> = text
        .lines()
        .filter_map(|l| {
            let l = l.trim();
            l.strip_prefix('[')
                .and_then(|r| r.strip_suffix(']'))
                .map(|n| n.trim().to_string())
        })
        .collect();
    if names.is_empty() {
        return Err(SuiteError::At {
            file: "controllers.toml".into(),
            line: 1,
            column: 1,
            message: "no controller tables: write [impedance], [pid], ...".into(),
        });
    }
    Ok(names)
}

/// `[controller]` with `kind` and its parameter table from the filled `controllers.toml`.
fn controller_section(filled: &toml::Table, kind: &str) -> String {
    let mut controller = toml::Table::new();
    controller.insert("kind".into(), toml::Value::String(kind.into()));
    if let Some(t) = filled.get(kind) {
        controller.insert(kind.into(), t.clone());
    }
    let mut doc = toml::Table::new();
    doc.insert("controller".into(), toml::Value::Table(controller));
    toml::to_string(&doc).expect("a table serialises")
}

/// `text` with every `${name}` replaced by its value; an unknown name is an error at its
/// place.
fn fill(file: &str, text: &str, values: &BTreeMap<String, String>) -> Result<String, SuiteError> {
    let mut out = String::with_capacity(text.len() + 256);
    let mut rest = text;
    let mut offset = 0;
    while let Some(i) = rest.find("${") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        let Some(end) = after.find('}') else {
            return Err(at(file, text, offset + i, "`${` without its `}`".into()));
        };
        let name = &after[..end];
        match values.get(name) {
            Some(v) => out.push_str(v),
            None => {
                let known: Vec<&str> = values.keys().map(String::as_str).collect();
                return Err(at(
                    file,
                    text,
                    offset + i,
                    format!(
                        "unknown placeholder ${{{name}}}: this scenario gives {}",
                        known.join(", ")
                    ),
                ));
            }
        }
        rest = &after[end + 1..];
        offset += i + 2 + end + 1;
    }
    out.push_str(rest);
    Ok(out)
}

/// SHA-256 over the suite's files in name order: each name, its length and its text.
fn digest(files: &BTreeMap<String, String>) -> String {
    let mut h = Sha256::new();
    for (name, text) in files {
        h.update(format!("{name}\n{}\n", text.len()).as_bytes());
        h.update(text.as_bytes());
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests;

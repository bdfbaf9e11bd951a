//! `run.mcap`: a run as Foxglove opens it. Every control tick writes, stamped with the
//! simulation time in nanoseconds:
//!
//! - `/scene`, a `foxglove.SceneUpdate` with one entity per kind: `walls` (walls and boxes as
//!   cubes, thin walls as lines), `obstacles`, `people` (named people and the crowd, a flat
//!   cylinder each with a heading line), `robots`, `zones` (the target's intimate zone and
//!   each robot's threshold distance rho_d as flat discs) and `forces` (each robot's
//!   interaction force as an arrow, as long as the renderer draws it by default), in the
//!   renderer's colours; with a line-of-sight tracker also `line_of_sight`, `last_seen`,
//!   `prediction` and `lost` (the renderer's `perception` layer);
//! - `/tf`, a `foxglove.FrameTransforms` from `world` to `robot_<id>` for every robot and to
//!   `target`;
//! - `/trace/<robot id>`, the robot's `trace.csv` row as a JSON object (numbers as numbers,
//!   empty fields as null).
//!
//! Messages are JSON with JSON schemas (the `mcap` crate, no compression), so the bytes depend
//! on the world and seed only. The [`super::Recorder`] writes it beside the traces when asked
//! ([`super::Recorder::with_mcap`]): under `run.mcap.partial` as the run goes, renamed when
//! the run ends (or is stopped); a run that fails keeps the `.partial` name.

use crate::files::{FileContext, FileError, WriteStopped};
use crate::proxemics;
use crate::record::{columns, trace_row};
use crate::sim::Sim;
use crate::world::Footprint;
use proxemic_frame::{Rgba, palette};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The file name of the recording in a run's folder.
pub const MCAP_FILE: &str = "run.mcap";

/// Height of the flat discs and cylinders the 2D world is drawn with, m.
const FLAT_M: f64 = 0.02;

/// Height people and robots stand in the 3D view, m (low, so the plane stays readable).
const BODY_M: f64 = 0.3;

/// Writes `run.mcap` as a run goes.
pub struct McapWriter {
    writer: Option<::mcap::Writer<BufWriter<File>>>,
    scene: u16,
    tf: u16,
    traces: Vec<u16>,
    columns: Vec<String>,
    sequence: u32,
    ticks: u64,
    partial: PathBuf,
    done: PathBuf,
}

fn mcap_err(path: &Path, e: ::mcap::McapError) -> std::io::Error {
    std::io::Error::other(format!("{}: {e}", path.display()))
}

impl McapWriter {
    /// Starts `dir/run.mcap.partial` for the run of `sim`: its schemas and channels.
    pub fn create(dir: &Path, sim: &Sim) -> Result<McapWriter, FileError> {
        let done = dir.join(MCAP_FILE);
        let partial = dir.join(format!("{MCAP_FILE}.partial"));
        let file = File::create(&partial).file_context("cannot create", &partial)?;
        let wrap = |e| mcap_err(&partial, e);
        let options = ::mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .library(concat!("proxemic ", env!("CARGO_PKG_VERSION")));
        let mut w = options
            .create(BufWriter::new(file))
            .map_err(wrap)
            .file_context("cannot write", &partial)?;
        let none = BTreeMap::new();
        let channel = |w: &mut ::mcap::Writer<BufWriter<File>>,
                       schema: &str,
                       text: &str,
                       topic: &str|
         -> ::mcap::McapResult<u16> {
            let id = w.add_schema(schema, "jsonschema", text.as_bytes())?;
            w.add_channel(id, topic, "json", &none)
        };
        let channels = (|| -> ::mcap::McapResult<(u16, u16, Vec<u16>)> {
            let scene = channel(
                &mut w,
                "foxglove.SceneUpdate",
                SCENE_UPDATE_SCHEMA,
                "/scene",
            )?;
            let tf = channel(
                &mut w,
                "foxglove.FrameTransforms",
                FRAME_TRANSFORMS_SCHEMA,
                "/tf",
            )?;
            let trace_schema = trace_schema(&columns(sim));
            let traces = (0..sim.robot_count())
                .map(|i| {
                    let topic = format!("/trace/{}", sim.robot_id(i));
                    channel(&mut w, "proxemic.TraceRow", &trace_schema, &topic)
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok((scene, tf, traces))
        })();
        let (scene, tf, traces) = channels
            .map_err(wrap)
            .file_context("cannot write", &partial)?;
        Ok(McapWriter {
            writer: Some(w),
            scene,
            tf,
            traces,
            columns: columns(sim),
            sequence: 0,
            ticks: 0,
            partial,
            done,
        })
    }

    /// Where the file will be once finished.
    pub fn path(&self) -> &Path {
        &self.done
    }

    fn write(&mut self, channel: u16, time_ns: u64, message: &Value) -> ::mcap::McapResult<()> {
        let w = self.writer.as_mut().expect("written before the end");
        let header = ::mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.sequence += 1;
        let data = serde_json::to_vec(message).expect("JSON of plain values");
        w.write_to_known_channel(&header, &data)
    }

    /// Writes the messages of the tick that just ran.
    pub fn tick(&mut self, sim: &Sim) -> Result<(), WriteStopped> {
        self.try_tick(sim).map_err(|e| WriteStopped {
            path: self.partial.clone(),
            at_s: sim.time_s(),
            rows: self.ticks,
            source: mcap_err(&self.partial, e),
        })?;
        self.ticks += 1;
        Ok(())
    }

    fn try_tick(&mut self, sim: &Sim) -> ::mcap::McapResult<()> {
        let time_ns = (sim.time_s() * 1e9).round() as u64;
        let stamp = stamp(time_ns);
        let (scene, tf) = (self.scene, self.tf);
        self.write(scene, time_ns, &scene_update(sim, &stamp))?;
        self.write(tf, time_ns, &frame_transforms(sim, &stamp))?;
        for (i, channel) in self.traces.clone().into_iter().enumerate() {
            let row: serde_json::Map<String, Value> = self
                .columns
                .iter()
                .zip(trace_row(sim, i))
                .map(|(name, field)| (name.clone(), field_value(&field)))
                .collect();
            self.write(channel, time_ns, &Value::Object(row))?;
        }
        Ok(())
    }

    /// Ends the file (its summary and footer) and gives it its final name; returns its path.
    pub fn finish(mut self) -> Result<PathBuf, FileError> {
        self.end()?;
        std::fs::rename(&self.partial, &self.done).file_context("cannot rename", &self.done)?;
        Ok(self.done)
    }

    /// Ends the file as far as it can, keeping its `.partial` name (a run that failed).
    pub fn abandon(mut self) {
        let _ = self.end();
    }

    fn end(&mut self) -> Result<(), FileError> {
        if let Some(mut w) = self.writer.take() {
            w.finish()
                .map_err(|e| mcap_err(&self.partial, e))
                .file_context("cannot finish", &self.partial)?;
            let file = w.into_inner();
            file.into_inner()
                .map_err(|e| e.into_error())
                .file_context("cannot finish", &self.partial)?;
        }
        Ok(())
    }
}

/// A trace field as JSON: a number where it reads as one, null where empty, else text.
fn field_value(field: &str) -> Value {
    if field.is_empty() {
        return Value::Null;
    }
    match field.parse::<f64>() {
        Ok(x) => serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number),
        Err(_) => Value::String(field.to_string()),
    }
}

fn stamp(time_ns: u64) -> Value {
    json!({ "sec": time_ns / 1_000_000_000, "nsec": time_ns % 1_000_000_000 })
}

fn color(c: Rgba) -> Value {
    let [r, g, b, a] = c.0;
    json!({ "r": r, "g": g, "b": b, "a": a })
}

/// A pose in the plane: at `[x, y]`, `z` up, turned `theta_rad` about z.
fn pose(xy: [f64; 2], z: f64, theta_rad: f64) -> Value {
    let (s, c) = (0.5 * theta_rad).sin_cos();
    json!({
        "position": { "x": xy[0], "y": xy[1], "z": z },
        "orientation": { "x": 0.0, "y": 0.0, "z": s, "w": c },
    })
}

fn cylinder(xy: [f64; 2], radius_m: f64, height_m: f64, fill: Rgba) -> Value {
    json!({
        "pose": pose(xy, 0.5 * height_m, 0.0),
        "size": { "x": 2.0 * radius_m, "y": 2.0 * radius_m, "z": height_m },
        "bottom_scale": 1.0,
        "top_scale": 1.0,
        "color": color(fill),
    })
}

fn cube(center: [f64; 2], angle_rad: f64, size: [f64; 3], fill: Rgba) -> Value {
    json!({
        "pose": pose(center, 0.5 * size[2], angle_rad),
        "size": { "x": size[0], "y": size[1], "z": size[2] },
        "color": color(fill),
    })
}

/// A line list (`type` 2: pairs of points) at height `z`.
fn line_list(segments: &[([f64; 2], [f64; 2])], z: f64, thickness_px: f64, c: Rgba) -> Value {
    let points: Vec<Value> = segments
        .iter()
        .flat_map(|(a, b)| [*a, *b])
        .map(|p| json!({ "x": p[0], "y": p[1], "z": z }))
        .collect();
    json!({
        "type": 2,
        "pose": pose([0.0, 0.0], 0.0, 0.0),
        "thickness": thickness_px,
        "scale_invariant": true,
        "points": points,
        "color": color(c),
        "colors": [],
        "indices": [],
    })
}

fn entity(stamp: &Value, id: &str, mut parts: serde_json::Map<String, Value>) -> Value {
    for kind in [
        "arrows",
        "cubes",
        "spheres",
        "cylinders",
        "lines",
        "triangles",
        "texts",
        "models",
    ] {
        parts.entry(kind).or_insert_with(|| json!([]));
    }
    parts.insert("timestamp".into(), stamp.clone());
    parts.insert("frame_id".into(), json!("world"));
    parts.insert("id".into(), json!(id));
    parts.insert("lifetime".into(), json!({ "sec": 0, "nsec": 0 }));
    parts.insert("frame_locked".into(), json!(false));
    parts.insert("metadata".into(), json!([]));
    Value::Object(parts)
}

fn parts(items: Vec<(&str, Vec<Value>)>) -> serde_json::Map<String, Value> {
    items
        .into_iter()
        .map(|(k, v)| (k.to_string(), Value::Array(v)))
        .collect()
}

/// The `foxglove.SceneUpdate` of `sim` now.
fn scene_update(sim: &Sim, stamp: &Value) -> Value {
    let spec = &sim.world().spec;
    let arena = &spec.arena;
    let mut wall_cubes = Vec::new();
    let mut thin = Vec::new();
    for w in &arena.walls {
        if w.thickness_m > 0.0 {
            let (dx, dy) = (w.to[0] - w.from[0], w.to[1] - w.from[1]);
            let mid = [(w.from[0] + w.to[0]) / 2.0, (w.from[1] + w.to[1]) / 2.0];
            let size = [dx.hypot(dy), w.thickness_m, BODY_M];
            wall_cubes.push(cube(mid, dy.atan2(dx), size, palette::WALL));
        } else {
            thin.push((w.from, w.to));
        }
    }
    for b in &arena.boxes {
        let [hx, hy] = b.half_extents_m;
        wall_cubes.push(cube(
            b.center,
            b.angle_rad,
            [2.0 * hx, 2.0 * hy, BODY_M],
            palette::WALL,
        ));
    }
    let wall_lines = if thin.is_empty() {
        Vec::new()
    } else {
        vec![line_list(&thin, 0.0, 3.0, palette::WALL)]
    };
    let obstacles: Vec<Value> = arena
        .obstacles
        .iter()
        .map(|o| cylinder(o.center, o.radius_m, BODY_M, palette::WALL.with_alpha(0.85)))
        .collect();

    let mut bodies = Vec::new();
    let mut headings = Vec::new();
    for person in sim.people().iter().chain(sim.crowd()) {
        let p = person.motion.pose;
        let fill = if person.role == crate::world::Role::Target {
            palette::BLUE
        } else {
            palette::REDDISH_PURPLE
        };
        bodies.push(cylinder(p.position(), person.radius_m, BODY_M, fill));
        let [hx, hy] = p.heading_in_world();
        let tip = [p.x_m + hx * person.radius_m, p.y_m + hy * person.radius_m];
        headings.push((p.position(), tip));
    }
    let mut people = parts(vec![("cylinders", bodies)]);
    if !headings.is_empty() {
        people.insert(
            "lines".into(),
            json!([line_list(&headings, BODY_M + 0.01, 2.0, palette::YELLOW)]),
        );
    }

    let mut robot_cylinders = Vec::new();
    let mut robot_cubes = Vec::new();
    let mut robot_marks = Vec::new();
    for i in 0..sim.robot_count() {
        let pose = sim.robot_state_of(i).pose;
        let fill = if spec.robot_is_ghost(i) {
            palette::robot(i).with_alpha(0.5)
        } else {
            palette::robot(i)
        };
        let front_m = match spec.robot.footprint {
            Footprint::Disc { radius_m } => {
                robot_cylinders.push(cylinder(pose.position(), radius_m, BODY_M, fill));
                radius_m
            }
            Footprint::Box {
                half_length_m,
                half_width_m,
            } => {
                let size = [2.0 * half_length_m, 2.0 * half_width_m, BODY_M];
                robot_cubes.push(cube(pose.position(), pose.theta_rad, size, fill));
                half_length_m
            }
        };
        let [hx, hy] = pose.heading_in_world();
        robot_marks.push((
            pose.position(),
            [pose.x_m + hx * front_m, pose.y_m + hy * front_m],
        ));
    }
    let robots = parts(vec![
        ("cylinders", robot_cylinders),
        ("cubes", robot_cubes),
        (
            "lines",
            vec![line_list(&robot_marks, BODY_M + 0.01, 3.0, palette::BLACK)],
        ),
    ]);

    let mut zones = Vec::new();
    if let Some(t) = sim.target_index() {
        let c = sim.people()[t].motion.pose.position();
        let mut thresholds: Vec<f64> = (0..sim.robot_count())
            .map(|i| spec.controller_of(i).rho_d_m())
            .collect();
        thresholds.sort_by(|a, b| b.total_cmp(a));
        thresholds.dedup();
        for rho_d_m in thresholds {
            zones.push(cylinder(
                c,
                rho_d_m,
                FLAT_M,
                palette::SKY_BLUE.with_alpha(0.25),
            ));
        }
        zones.push(cylinder(
            c,
            proxemics::INTIMATE_M,
            2.0 * FLAT_M,
            palette::VERMILLION.with_alpha(0.3),
        ));
    }

    let mut arrows = Vec::new();
    for i in 0..sim.robot_count() {
        if let Some([fx, fy]) = sim.output_of(i).diagnostics.interaction_force_n {
            let length_m = fx.hypot(fy) / proxemic_frame::Layers::default().force_n_per_m;
            if length_m > 0.0 {
                let from = sim.robot_state_of(i).pose.position();
                arrows.push(json!({
                    "pose": pose(from, BODY_M + 0.05, fy.atan2(fx)),
                    "shaft_length": (length_m - 0.15).max(0.0),
                    "shaft_diameter": 0.04,
                    "head_length": length_m.min(0.15),
                    "head_diameter": 0.12,
                    "color": color(palette::BLUISH_GREEN),
                }));
            }
        }
    }

    let mut entities = vec![
        entity(
            stamp,
            "walls",
            parts(vec![("cubes", wall_cubes), ("lines", wall_lines)]),
        ),
        entity(stamp, "obstacles", parts(vec![("cylinders", obstacles)])),
        entity(stamp, "zones", parts(vec![("cylinders", zones)])),
        entity(stamp, "people", people),
        entity(stamp, "robots", robots),
        entity(stamp, "forces", parts(vec![("arrows", arrows)])),
    ];
    entities.extend(perception_entities(sim, stamp));
    json!({
        "deletions": [],
        "entities": entities,
    })
}

/// With a line-of-sight tracker (none otherwise): `line_of_sight` (sensor to target, bluish
/// green while visible, vermillion while hidden), `last_seen` (a ring where the tracker last
/// saw its track), `prediction` (while unseen: the predicted position joined to the last-seen
/// one) and `lost` (while unseen: a text with the prediction's age), as the renderer's
/// `perception` layer draws them.
fn perception_entities(sim: &Sim, stamp: &Value) -> Vec<Value> {
    let (Some(sight), Some(t)) = (sim.sight(), sim.target_index()) else {
        return Vec::new();
    };
    let target = &sim.people()[t];
    let c = if sight.target_in_sight {
        palette::BLUISH_GREEN
    } else {
        palette::VERMILLION
    };
    let sight_line = line_list(
        &[(sim.sight_origin_in_world_m(), target.motion.pose.position())],
        BODY_M,
        2.0,
        c,
    );
    let mut last_seen = Vec::new();
    let mut prediction = Vec::new();
    let mut lost = Vec::new();
    if let Some((_, seen)) = sight.last_seen {
        last_seen.push(cylinder(
            seen.position(),
            target.radius_m,
            0.02,
            palette::BLUE,
        ));
        if !sight.visible
            && let Some(p) = sim.observe().target
        {
            let at = p.pose.position();
            prediction.push(line_list(
                &[(seen.position(), at)],
                0.02,
                1.5,
                palette::ORANGE,
            ));
            lost.push(json!({
                "pose": pose(at, BODY_M, 0.0),
                "billboard": true,
                "font_size": 14.0,
                "scale_invariant": true,
                "color": color(palette::VERMILLION),
                "text": format!("lost {:.1} s", p.age_s),
            }));
            prediction.push(cylinder(at, target.radius_m, 0.02, palette::ORANGE));
        }
    }
    // Cylinders and lines under their own keys: split the prediction's two kinds.
    let (pred_lines, pred_cyl): (Vec<Value>, Vec<Value>) = prediction
        .into_iter()
        .partition(|v| v.get("points").is_some());
    vec![
        entity(
            stamp,
            "line_of_sight",
            parts(vec![("lines", vec![sight_line])]),
        ),
        entity(stamp, "last_seen", parts(vec![("cylinders", last_seen)])),
        entity(
            stamp,
            "prediction",
            parts(vec![("lines", pred_lines), ("cylinders", pred_cyl)]),
        ),
        entity(stamp, "lost", parts(vec![("texts", lost)])),
    ]
}

/// The `foxglove.FrameTransforms` of `sim` now: `world` to every robot and to the target.
fn frame_transforms(sim: &Sim, stamp: &Value) -> Value {
    let transform = |child: String, p: crate::math::Pose2| {
        let (s, c) = (0.5 * p.theta_rad).sin_cos();
        json!({
            "timestamp": stamp,
            "parent_frame_id": "world",
            "child_frame_id": child,
            "translation": { "x": p.x_m, "y": p.y_m, "z": 0.0 },
            "rotation": { "x": 0.0, "y": 0.0, "z": s, "w": c },
        })
    };
    let mut transforms: Vec<Value> = (0..sim.robot_count())
        .map(|i| {
            transform(
                format!("robot_{}", sim.robot_id(i)),
                sim.robot_state_of(i).pose,
            )
        })
        .collect();
    if let Some(t) = sim.target_index() {
        transforms.push(transform("target".into(), sim.people()[t].motion.pose));
    }
    json!({ "transforms": transforms })
}

/// The JSON schema of a trace row with `columns`.
fn trace_schema(columns: &[String]) -> String {
    let properties: serde_json::Map<String, Value> = columns
        .iter()
        .map(|c| {
            let kind = if c == "zone" {
                json!(["string", "null"])
            } else {
                json!(["number", "null"])
            };
            (c.clone(), json!({ "type": kind }))
        })
        .collect();
    json!({
        "title": "proxemic.TraceRow",
        "description": "One row of the robot's trace.csv (see the trace columns in docs/outputs.md)",
        "type": "object",
        "properties": properties,
    })
    .to_string()
}

/// Foxglove's `foxglove.SceneUpdate` JSON schema, cut to what the recording uses (the
/// primitives' fields as Foxglove's schemas define them).
const SCENE_UPDATE_SCHEMA: &str = r##"{"title":"foxglove.SceneUpdate","type":"object","$defs":{"time":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"vector3":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"quaternion":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}},"pose":{"type":"object","properties":{"position":{"$ref":"#/$defs/vector3"},"orientation":{"$ref":"#/$defs/quaternion"}}},"color":{"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}},"arrow":{"type":"object","properties":{"pose":{"$ref":"#/$defs/pose"},"shaft_length":{"type":"number"},"shaft_diameter":{"type":"number"},"head_length":{"type":"number"},"head_diameter":{"type":"number"},"color":{"$ref":"#/$defs/color"}}},"cube":{"type":"object","properties":{"pose":{"$ref":"#/$defs/pose"},"size":{"$ref":"#/$defs/vector3"},"color":{"$ref":"#/$defs/color"}}},"cylinder":{"type":"object","properties":{"pose":{"$ref":"#/$defs/pose"},"size":{"$ref":"#/$defs/vector3"},"bottom_scale":{"type":"number"},"top_scale":{"type":"number"},"color":{"$ref":"#/$defs/color"}}},"line":{"type":"object","properties":{"type":{"type":"integer","description":"0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST"},"pose":{"$ref":"#/$defs/pose"},"thickness":{"type":"number"},"scale_invariant":{"type":"boolean"},"points":{"type":"array","items":{"$ref":"#/$defs/vector3"}},"color":{"$ref":"#/$defs/color"},"colors":{"type":"array","items":{"$ref":"#/$defs/color"}},"indices":{"type":"array","items":{"type":"integer"}}}},"entity":{"type":"object","properties":{"timestamp":{"$ref":"#/$defs/time"},"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":{"$ref":"#/$defs/time"},"frame_locked":{"type":"boolean"},"metadata":{"type":"array","items":{"type":"object","properties":{"key":{"type":"string"},"value":{"type":"string"}}}},"arrows":{"type":"array","items":{"$ref":"#/$defs/arrow"}},"cubes":{"type":"array","items":{"$ref":"#/$defs/cube"}},"spheres":{"type":"array","items":{"type":"object"}},"cylinders":{"type":"array","items":{"$ref":"#/$defs/cylinder"}},"lines":{"type":"array","items":{"$ref":"#/$defs/line"}},"triangles":{"type":"array","items":{"type":"object"}},"texts":{"type":"array","items":{"type":"object"}},"models":{"type":"array","items":{"type":"object"}}}}},"properties":{"deletions":{"type":"array","items":{"type":"object","properties":{"timestamp":{"$ref":"#/$defs/time"},"type":{"type":"integer"},"id":{"type":"string"}}}},"entities":{"type":"array","items":{"$ref":"#/$defs/entity"}}}}"##;

/// Foxglove's `foxglove.FrameTransforms` JSON schema.
const FRAME_TRANSFORMS_SCHEMA: &str = r##"{"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"rotation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}}}}"##;

//! `trace.csv`: one row per control tick, written to a temporary name and renamed when done.
//! Rows go out whole ([`RowSink`]): a write that fails (a full disk) leaves the `.partial`
//! file valid CSV up to its last complete row, and the error says which file, when and how
//! many rows it keeps.

use super::recorder::{FileMark, FinishError, Synced, mark_of, resume_file, sync_csv};
use crate::files::{RowFile, RowSink, WriteStopped};
use crate::metrics::Zone;
use crate::sim::{Sim, relative_state};
use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Writes trace rows as the run goes, to a file (by default) or any [`RowFile`].
pub struct TraceWriter<F: RowFile = File> {
    writer: csv::Writer<RowSink<F>>,
    partial: PathBuf,
    done: PathBuf,
    rows: u64,
    has_target: bool,
    robot: usize,
    /// The row being written, its fields' buffers kept from row to row.
    fields: Fields,
}

/// The fields of a row in buffers that are cleared, not freed, between rows: a row has
/// dozens of numbers, and allocating each was a tenth of the trace's cost.
#[derive(Default)]
struct Fields {
    buffers: Vec<String>,
    len: usize,
}

impl Fields {
    fn clear(&mut self) {
        self.len = 0;
    }

    /// The next field, empty.
    fn next(&mut self) -> &mut String {
        if self.len == self.buffers.len() {
            self.buffers.push(String::with_capacity(16));
        }
        let field = &mut self.buffers[self.len];
        field.clear();
        self.len += 1;
        field
    }

    /// A number as [`num`] writes it.
    fn num(&mut self, x: f64) {
        push_fixed6(self.next(), x);
    }

    /// A number as [`num`] writes it, or nothing for none.
    fn opt(&mut self, x: Option<f64>) {
        let field = self.next();
        if let Some(x) = x {
            push_fixed6(field, x);
        }
    }

    fn text(&mut self, text: &str) {
        self.next().push_str(text);
    }

    fn as_slice(&self) -> &[String] {
        &self.buffers[..self.len]
    }
}

/// The trace file of robot `index` of `sim`: `trace.csv` for `[robot]`, `trace_<id>.csv`
/// for the others.
pub fn trace_file_name(sim: &Sim, index: usize) -> String {
    match index {
        0 => "trace.csv".to_string(),
        i => format!("trace_{}.csv", sim.robot_id(i)),
    }
}

/// The trace's column names for `sim`, in order.
pub fn columns(sim: &Sim) -> Vec<String> {
    let mut cols: Vec<String> = [
        "time_s",
        "robot_x_m",
        "robot_y_m",
        "robot_theta_rad",
        "robot_v_mps",
        "robot_w_radps",
        "v_ref",
        "w_ref",
        "torque_left_nm",
        "torque_right_nm",
        "robot_contacts",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for p in sim.people() {
        for suffix in ["x_m", "y_m", "theta_rad"] {
            cols.push(format!("{}_{suffix}", p.id));
        }
    }
    if sim.target_index().is_some() {
        for c in [
            "rho_m",
            "alpha_rad",
            "beta_rad",
            "zone",
            "interaction_force_x_n",
            "interaction_force_y_n",
            "compensator_ref",
            "avoidance_ref",
            "repulsion_n",
            "compensator_active",
            "error_x_in_robot_m",
            "error_y_in_robot_m",
            "command_x_mps2",
            "command_y_mps2",
        ] {
            cols.push(c.to_string());
        }
        // Only with a line-of-sight tracker, so other worlds' traces stay as they were.
        if sim.sight().is_some() {
            cols.push("target_visible".to_string());
            cols.push("tracked_id".to_string());
        }
    }
    cols
}

pub(super) fn num(x: f64) -> String {
    let mut s = String::with_capacity(16);
    push_fixed6(&mut s, x);
    s
}

/// Appends `x` as `format!("{x:.6}")` writes it, byte for byte: the exact binary value
/// rounded to millionths, ties to even, from its integer mantissa and exponent. The traces
/// write every number this way, and the standard formatter's general path was a tenth of a
/// headless run. NaN, infinities and magnitudes from 2^64 millionths on go to it.
fn push_fixed6(out: &mut String, x: f64) {
    use std::fmt::Write;
    // x = m 2^e exactly, m an integer below 2^53.
    let bits = x.to_bits();
    let exp_bits = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    if exp_bits == 0x7ff {
        let _ = write!(out, "{x:.6}");
        return;
    }
    let (m, e) = if exp_bits == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp_bits - 1075)
    };
    const SCALE: u128 = 1_000_000;
    // n = |x| 10^6 rounded to an integer, half to even.
    let n: u128 = if e >= 0 {
        if e > 54 {
            let _ = write!(out, "{x:.6}");
            return;
        }
        ((m as u128) << e) * SCALE
    } else {
        let sh = (-e) as u32;
        let num = m as u128 * SCALE;
        if sh >= 100 {
            0
        } else {
            let q = num >> sh;
            let r = num & ((1u128 << sh) - 1);
            let half = 1u128 << (sh - 1);
            if r > half || (r == half && q & 1 == 1) {
                q + 1
            } else {
                q
            }
        }
    };
    // Beyond 2^64 millionths (1.8e13) the standard formatter does it.
    let Ok(n) = u64::try_from(n) else {
        let _ = write!(out, "{x:.6}");
        return;
    };
    if x.is_sign_negative() {
        out.push('-');
    }
    // Digits right to left into a buffer: the integer part, the point, six decimals.
    let mut buf = [0u8; 32];
    let mut at = buf.len();
    let (mut int, mut fr) = (n / 1_000_000, n % 1_000_000);
    for _ in 0..6 {
        at -= 1;
        buf[at] = b'0' + (fr % 10) as u8;
        fr /= 10;
    }
    at -= 1;
    buf[at] = b'.';
    loop {
        at -= 1;
        buf[at] = b'0' + (int % 10) as u8;
        int /= 10;
        if int == 0 {
            break;
        }
    }
    out.push_str(std::str::from_utf8(&buf[at..]).expect("ASCII digits"));
}

/// The fields of robot `robot`'s trace row now, as `trace.csv` writes them (with the target's
/// columns when `has_target`).
fn fill_row(rec: &mut Fields, sim: &Sim, robot_index: usize, has_target: bool) {
    let robot = sim.robot_state_of(robot_index);
    let out = sim.output_of(robot_index);
    let forces = sim.wheel_forces_of(robot_index);
    let drive = sim.drive();
    rec.clear();
    rec.num(sim.time_s());
    rec.num(robot.pose.x_m);
    rec.num(robot.pose.y_m);
    rec.num(robot.pose.theta_rad);
    rec.num(robot.v_mps);
    rec.num(robot.w_radps);
    rec.num(out.command.v_ref);
    rec.num(out.command.w_ref);
    rec.opt(forces.map(|f| f.left_torque_nm(drive)));
    rec.opt(forces.map(|f| f.right_torque_nm(drive)));
    let contacts = sim.contacts_of(robot_index).touching().len();
    write!(rec.next(), "{contacts}").expect("writing to a string cannot fail");
    for p in sim.people() {
        let pose = p.motion.pose;
        rec.num(pose.x_m);
        rec.num(pose.y_m);
        rec.num(pose.theta_rad);
    }
    if let (true, Some(t)) = (has_target, sim.target_index()) {
        let (rho, alpha, beta) = relative_state(&robot.pose, &sim.people()[t].motion.pose);
        let d = &out.diagnostics;
        rec.num(rho);
        rec.num(alpha);
        rec.num(beta);
        rec.text(Zone::of_distance(rho).as_str());
        rec.opt(d.interaction_force_n.map(|f| f[0]));
        rec.opt(d.interaction_force_n.map(|f| f[1]));
        rec.opt(d.compensator_ref);
        rec.opt(d.avoidance_ref);
        rec.opt(d.repulsion_n);
        rec.text(match d.compensator_active {
            Some(true) => "1",
            Some(false) => "0",
            None => "",
        });
        rec.opt(d.position_error_in_robot_m.map(|e| e[0]));
        rec.opt(d.position_error_in_robot_m.map(|e| e[1]));
        rec.opt(d.cartesian_command_mps2.map(|u| u[0]));
        rec.opt(d.cartesian_command_mps2.map(|u| u[1]));
        if let Some(sight) = sim.sight() {
            // 1 while the tracker's latest sample is a detection (of whomever it tracks).
            rec.text(if sight.visible { "1" } else { "0" });
            rec.text(
                sight
                    .tracked_id
                    .and_then(|k| sim.person_id_of_key(k))
                    .unwrap_or(""),
            );
        }
    }
}

/// Robot `robot_index`'s trace row now, field by field as `trace.csv` writes it (an empty
/// field for a value the row does not have), in the order of [`columns`].
pub fn trace_row(sim: &Sim, robot_index: usize) -> Vec<String> {
    let mut fields = Fields::default();
    fill_row(&mut fields, sim, robot_index, sim.target_index().is_some());
    fields.as_slice().to_vec()
}

impl TraceWriter {
    /// Creates the partial trace of robot `index` in `dir` (see [`trace_file_name`]) and
    /// writes the header; the columns are the same for every robot.
    pub fn create_for(dir: &Path, sim: &Sim, index: usize) -> std::io::Result<TraceWriter> {
        let name = trace_file_name(sim, index);
        let partial = dir.join(format!("{name}.partial"));
        let done = dir.join(name);
        TraceWriter::with_file(File::create(&partial)?, partial, done, sim, index)
    }
}

impl TraceWriter {
    /// The trace of robot `index`, resumed in `dir` where `mark` says it stood: from the
    /// partial trace there, or copied from the one in `source_dir` (see [`resume_file`]).
    pub fn resume(
        dir: &Path,
        source_dir: &Path,
        sim: &Sim,
        index: usize,
        mark: &FileMark,
    ) -> std::io::Result<TraceWriter> {
        let (sink, partial, done) = resume_file(dir, source_dir, mark)?;
        Ok(TraceWriter {
            writer: csv::Writer::from_writer(sink),
            partial,
            done,
            rows: mark.records.saturating_sub(1),
            has_target: sim.target_index().is_some(),
            robot: index,
            fields: Fields::default(),
        })
    }
}

impl<F: RowFile> TraceWriter<F> {
    /// The trace of robot `index` written to `file`, which stands for `partial` (renamed to
    /// `done` by [`TraceWriter::finish`]); writes the header.
    pub fn with_file(
        file: F,
        partial: PathBuf,
        done: PathBuf,
        sim: &Sim,
        index: usize,
    ) -> std::io::Result<TraceWriter<F>> {
        let mut writer = csv::Writer::from_writer(RowSink::new(file));
        writer.write_record(columns(sim))?;
        writer.flush()?;
        Ok(TraceWriter {
            writer,
            partial,
            done,
            rows: 0,
            has_target: sim.target_index().is_some(),
            robot: index,
            fields: Fields::default(),
        })
    }

    /// The `.partial` file being written.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Appends the row of the tick that just ran; a failed write stops the trace at its last
    /// complete row.
    pub fn row(&mut self, sim: &Sim) -> Result<(), WriteStopped> {
        self.try_row(sim)
            .map_err(|source| self.stopped(sim.time_s(), source))
    }

    /// The error of a failed write at simulated time `at_s`.
    fn stopped(&self, at_s: f64, source: std::io::Error) -> WriteStopped {
        WriteStopped {
            path: self.partial.clone(),
            at_s,
            rows: self.writer.get_ref().records_on_file().saturating_sub(1),
            source,
        }
    }

    fn try_row(&mut self, sim: &Sim) -> std::io::Result<()> {
        fill_row(&mut self.fields, sim, self.robot, self.has_target);
        self.writer.write_record(self.fields.as_slice())?;
        // A row boundary for the sink.
        self.writer.flush()?;
        self.rows += 1;
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Writes the rows held, syncs, and says where the file stands (for a checkpoint).
    pub fn mark(&mut self) -> std::io::Result<FileMark> {
        mark_of(&mut self.writer, &self.done)
    }

    /// Writes the rows still held and syncs, keeping the `.partial` name; returns the file.
    /// `at_s` is the simulated time now, for the error.
    pub fn sync(self, at_s: f64) -> Result<Synced<F>, WriteStopped> {
        sync_csv(self.writer, self.partial, self.done, at_s)
    }

    /// Writes the rows still held, syncs and renames to `trace.csv`; returns the final path.
    pub fn finish(self, at_s: f64) -> Result<PathBuf, FinishError> {
        self.sync(at_s)?.rename()
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    /// The fast formatter writes what `format!("{x:.6}")` writes: random bit patterns,
    /// numbers of every size a trace holds, exact ties (multiples of powers of two) and
    /// the edges.
    #[test]
    fn numbers_are_formatted_as_the_standard_formatter_does() {
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut s = String::new();
        let mut check = |x: f64| {
            s.clear();
            push_fixed6(&mut s, x);
            assert_eq!(s, format!("{x:.6}"), "{x:e}");
        };
        for _ in 0..300_000 {
            let r = next();
            check(f64::from_bits(r));
            let scale = [1e-6, 1e-3, 1.0, 30.0, 1e4, 1e9, 1e17][(r % 7) as usize];
            check((r as f64 / u64::MAX as f64 - 0.5) * scale);
            let (k, j) = ((next() % 2_000_000) as f64, (next() % 30) as i32);
            check(k / 2f64.powi(j));
            check(-k / 2f64.powi(j));
        }
        for x in [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -5e-324,
            f64::MAX,
            f64::MIN,
            2f64.powi(54),
            2f64.powi(55) + 4.0,
            0.0000005,
            0.9999995,
            999_999.999_999_5,
            1.8446744073709e13,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            check(x);
        }
    }
}

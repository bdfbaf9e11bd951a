//! The Rust core of `proxemic.gym.FollowVecEnv`: a batch of [`FollowCore`]s stepped on all
//! cores with the GIL released.

use crate::env::*;
use crate::world::PyWorld;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use proxemic_core::crew::Crew;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};

/// One environment of the vector env, with what its next step needs and what it returns.
/// Aligned to a cache line, so threads stepping neighbouring slots share no line.
#[repr(align(64))]
struct Slot {
    core: FollowCore,
    /// Whether the episode ended at the last step.
    ended: bool,
    /// The seed of the next autoreset.
    next_seed: u64,
    /// The action of the next step.
    action: [f64; 2],
    /// The last step's reward, terminated, truncated (or the autoreset's error).
    out: Result<(f64, bool, bool), String>,
    /// The last step's info, as a single environment's: simulated time, collisions, time in
    /// the intimate zone and threshold entries so far (all zero after an autoreset).
    info: Info,
    /// The observation after the last step or reset.
    obs: Vec<f32>,
}

/// A step's `info` of one environment ([`FollowCore`]'s `step` gives the same keys).
#[derive(Debug, Clone, Copy, Default)]
struct Info {
    time_s: f64,
    collisions: u64,
    intimate_s: f64,
    threshold_entries: u64,
}

impl Slot {
    /// Steps (or autoresets) the environment and observes it.
    fn step(&mut self, seed_stride: u64) {
        self.out = if self.ended {
            let seed = self.next_seed;
            self.core.reset(Some(seed)).map(|()| {
                self.next_seed = seed.wrapping_add(seed_stride);
                self.ended = false;
                self.info = Info::default();
                (0.0, false, false)
            })
        } else {
            let out = self.core.step(self.action);
            self.ended = out.terminated || out.truncated;
            self.info = Info {
                time_s: self.core.runner.sim().time_s(),
                collisions: out.collisions,
                intimate_s: out.intimate_s,
                threshold_entries: out.entries,
            };
            Ok((out.reward, out.terminated, out.truncated))
        };

        self.core.observe(&mut self.obs);
    }
}

/// A slot's lock; a panic in an earlier step (raised to Python then) leaves no other harm.
fn lock(slot: &Mutex<Slot>) -> MutexGuard<'_, Slot> {
    slot.lock().unwrap_or_else(|e| e.into_inner())
}

/// N environments stepped together on all cores with the GIL released
/// (`proxemic._proxemic.FollowVecCore`; `proxemic.gym.FollowVecEnv` wraps it). An episode
/// that ends is reset at the next call to `step`, which ignores that environment's action
/// (Gymnasium's next-step autoreset). Each environment is stepped exactly as a single one,
/// whichever thread steps it, so the results do not depend on the number of threads.
#[pyclass(name = "FollowVecCore", module = "proxemic", unsendable)]
pub struct PyFollowVecCore {
    /// The environments, shared with `crew`'s workers.
    slots: Arc<Vec<Mutex<Slot>>>,
    /// min(N, cores) threads, the caller's included; an item is one environment's step.
    crew: Crew,
}

impl PyFollowVecCore {
    /// The observation's bounds of one environment, `(low, high)`.
    fn bounds(&self) -> (Vec<f32>, Vec<f32>) {
        lock(&self.slots[0]).core.observation_bounds.clone()
    }

    /// The environments' observations, one row each.
    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let len = lock(&self.slots[0]).obs.len();
        let obs = PyArray2::zeros(py, (self.slots.len(), len), false);
        // Safety: the array was made here and is not shared yet.
        let rows = unsafe { obs.as_slice_mut() }.expect("a new contiguous array");
        for (slot, row) in self.slots.iter().zip(rows.chunks_exact_mut(len.max(1))) {
            row.copy_from_slice(&lock(slot).obs);
        }
        obs
    }
}

#[pymethods]
impl PyFollowVecCore {
    /// `num_envs` environments on `world`; see `FollowEnv` for the other arguments.
    #[new]
    // The Python constructor's arguments, one for one.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (world, num_envs, lidar_sectors, nearby_people, weights, action_low, action_high, normalize_actions = false, velocity_response_s = None, action_repeat = 1))]
    fn new(
        world: PyRef<'_, PyWorld>,
        num_envs: usize,
        lidar_sectors: usize,
        nearby_people: usize,
        weights: HashMap<String, f64>,
        action_low: [f64; 2],
        action_high: [f64; 2],
        normalize_actions: bool,
        velocity_response_s: Option<f64>,
        action_repeat: u32,
    ) -> PyResult<PyFollowVecCore> {
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let slots = (0..num_envs)
            .map(|_| {
                let core = core_from_args(
                    &world,
                    lidar_sectors,
                    nearby_people,
                    &weights,
                    ActionArgs {
                        low: action_low,
                        high: action_high,
                        normalize: normalize_actions,
                        velocity_response_s,
                        repeat: action_repeat,
                    },
                )?;
                let obs = vec![0.0; core.layout.len()];
                Ok(Mutex::new(Slot {
                    core,
                    ended: false,
                    next_seed: 0,
                    action: [0.0; 2],
                    out: Ok((0.0, false, false)),
                    info: Info::default(),
                    obs,
                }))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let slots = Arc::new(slots);
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let work = {
            let slots = slots.clone();
            let stride = num_envs as u64;
            Arc::new(move |i: usize| lock(&slots[i]).step(stride))
        };
        Ok(PyFollowVecCore {
            crew: Crew::new(num_envs.min(cores), num_envs, work),
            slots,
        })
    }

    /// Threads that step the environments (the calling one included): the smaller of
    /// `num_envs` and the number of cores.
    #[getter]
    fn threads(&self) -> usize {
        self.crew.threads()
    }

    /// The observation's bounds of one environment, `(low, high)`.
    #[getter]
    fn observation_bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        let (low, high) = self.bounds();
        (PyArray1::from_vec(py, low), PyArray1::from_vec(py, high))
    }

    /// Resets every environment: environment i gets seed `seed + i` (else the world's seed
    /// plus i), and its later autoresets `seed + i + k num_envs`, k = 1, 2, ...
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.slots.len() as u64;
        let base = seed.unwrap_or(lock(&self.slots[0]).core.world.spec.run.seed);
        for (i, slot) in self.slots.iter().enumerate() {
            let slot = &mut *lock(slot);
            let s = base.wrapping_add(i as u64);
            slot.core.reset(Some(s)).map_err(PyValueError::new_err)?;
            slot.next_seed = s.wrapping_add(n);
            slot.ended = false;
            slot.info = Info::default();
            slot.core.observe(&mut slot.obs);
        }
        Ok(self.observations(py))
    }

    /// Steps every environment with its row of `actions` (shape (N, 2)), in parallel with
    /// the GIL released; returns `(observations, rewards, terminated, truncated)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let a = actions.as_array();
        let n = self.slots.len();
        if a.shape() != [n, 2] {
            return Err(PyValueError::new_err(format!(
                "actions must have shape ({n}, 2), not {:?}",
                a.shape()
            )));
        }
        for (slot, row) in self.slots.iter().zip(a.rows()) {
            lock(slot).action = [row[0], row[1]];
        }
        let crew = &self.crew;
        py.detach(|| crew.run());
        let rewards = PyArray1::zeros(py, n, false);
        let terminated = PyArray1::zeros(py, n, false);
        let truncated = PyArray1::zeros(py, n, false);
        {
            // Safety: the arrays were made here and are not shared yet.
            let (r, te, tr) = unsafe {
                (
                    rewards.as_slice_mut().expect("a new array"),
                    terminated.as_slice_mut().expect("a new array"),
                    truncated.as_slice_mut().expect("a new array"),
                )
            };
            for (i, slot) in self.slots.iter().enumerate() {
                (r[i], te[i], tr[i]) = lock(slot).out.clone().map_err(PyValueError::new_err)?;
            }
        }
        Ok((self.observations(py), rewards, terminated, truncated))
    }

    /// The last step's info of every environment, as Gymnasium's vector envs give it: for
    /// each key of a single environment's info an array over the environments, and beside it
    /// `_key`, which environments have it (all of them).
    fn infos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let infos: Vec<Info> = self.slots.iter().map(|s| lock(s).info).collect();
        let dict = PyDict::new(py);
        let every = PyArray1::from_vec(py, vec![true; infos.len()]);
        let f = |g: fn(&Info) -> f64| PyArray1::from_vec(py, infos.iter().map(g).collect());
        let i = |g: fn(&Info) -> u64| PyArray1::from_vec(py, infos.iter().map(g).collect());
        dict.set_item("time_s", f(|x| x.time_s))?;
        dict.set_item("collisions", i(|x| x.collisions))?;
        dict.set_item("intimate_s", f(|x| x.intimate_s))?;
        dict.set_item("threshold_entries", i(|x| x.threshold_entries))?;
        for key in ["time_s", "collisions", "intimate_s", "threshold_entries"] {
            dict.set_item(format!("_{key}"), every.clone())?;
        }
        Ok(dict)
    }
}

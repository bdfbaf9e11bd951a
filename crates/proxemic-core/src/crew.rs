//! Long-lived worker threads that run many short jobs of a few items each, in lockstep: the
//! calling thread and the workers share each job's items. The Python package's vector
//! environment steps its worlds with it (an item is one world's control period), and a Rust
//! program stepping many [`Runner`](crate::runner::Runner)s together can do the same.
//!
//! A vector step is ~100 us of work per environment. Rayon's per-call hand-off (inject the
//! job, wake a sleeping worker, block the caller until it is done) cost more than that on a
//! 2-core machine, so two environments ran slower than one. Here a worker spins briefly on
//! an epoch counter (yielding the core to anything else that wants it), so a step that
//! follows within the spin window starts at once, and parks after it, so an idle vector env
//! costs no CPU.
//!
//! Each thread owns a block of items and steps them first, every job, so an environment
//! stays in one core's cache from step to step (taken from one shared counter, environments
//! wandered between the cores, and 8 of them on 2 cores ran ~10% slower). A thread done with
//! its own takes what is left of the others' (from the ends of their blocks), so a worker
//! that is slow to wake (a busy machine) costs no waiting: the caller steps its items too.

use std::any::Any;
use std::ops::Range;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::{self, JoinHandle, Thread};
use std::time::{Duration, Instant};

/// How long a waiting thread spins before it parks: more than the Python side of a vector
/// step (actions in, arrays out), so a training loop keeps the workers awake. Waking a
/// parked thread costs tens of microseconds on a virtual machine, a large part of a step.
const SPIN: Duration = Duration::from_micros(200);

/// One item of work, by index; the same function for every step.
pub type Work = Arc<dyn Fn(usize) + Send + Sync>;

/// An item's claim: the last epoch whose job took it. On a cache line of its own, since
/// threads on other cores claim its neighbours.
#[repr(align(64))]
struct Claim(AtomicU64);

/// State shared by the caller and the workers.
struct Shared {
    /// Items per job.
    items: usize,
    /// Threads, the caller (thread 0) included.
    threads: usize,
    work: Work,
    /// Bumped by the caller when a job starts (the first job is epoch 1): wakes the
    /// workers.
    epoch: AtomicU64,
    /// Per item: the epoch of the last job that took it.
    claims: Vec<Claim>,
    /// Items finished in this job.
    finished: AtomicUsize,
    /// Set, with an epoch bump, when the crew is dropped.
    stop: AtomicBool,
    /// The thread that runs the job, to wake when the last item is finished.
    caller: Mutex<Thread>,
    /// The first panic of an item in this job.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
}

impl Shared {
    /// The items thread `k` owns: the k-th of `threads` contiguous blocks.
    fn block(&self, k: usize) -> Range<usize> {
        k * self.items / self.threads..(k + 1) * self.items / self.threads
    }

    /// Takes item `i` for the job of `epoch` if no thread has; a thread that saw an older
    /// epoch (woken late) takes nothing, since every item then holds a newer one.
    fn claim(&self, i: usize, epoch: u64) -> bool {
        self.claims[i].0.fetch_max(epoch, Ordering::AcqRel) < epoch
    }

    /// Runs item `i`, and wakes the caller if it was the job's last.
    fn run_item(&self, i: usize) {
        if let Err(p) = catch_unwind(AssertUnwindSafe(|| (self.work)(i))) {
            lock(&self.panic).get_or_insert(p);
        }
        if self.finished.fetch_add(1, Ordering::AcqRel) + 1 == self.items {
            lock(&self.caller).unpark();
        }
    }

    /// As thread `k` in the job of `epoch`: runs its own items, then takes the others'
    /// from the ends of their blocks (where their owners get last) until none is left.
    fn take_items(&self, k: usize, epoch: u64) {
        for i in self.block(k) {
            if self.claim(i, epoch) {
                self.run_item(i);
            }
        }
        for other in (1..self.threads).map(|d| (k + d) % self.threads) {
            for i in self.block(other).rev() {
                if self.claim(i, epoch) {
                    self.run_item(i);
                }
            }
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Spins (then yields) until `ready()`, for up to [`SPIN`], then parks until it is (the
/// other side unparks this thread after making it true).
fn wait(ready: impl Fn() -> bool) {
    let start = Instant::now();
    let mut spins = 0u32;
    while !ready() {
        spins = spins.wrapping_add(1);
        if spins < 64 {
            std::hint::spin_loop();
        } else if start.elapsed() < SPIN {
            // Gives the core away if anything else wants it (a busy machine), so waiting
            // does not take CPU time from the thread being waited for.
            thread::yield_now();
        } else {
            // Spurious returns are fine: the loop checks again.
            thread::park();
        }
    }
}

/// The caller and `threads - 1` workers, running the `items` items of `work` together.
pub struct Crew {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
}

impl Crew {
    /// A crew of `threads` (at least 1, at most `items` when there are items) for jobs of
    /// `items` items of `work`; the `threads - 1` workers are started now.
    pub fn new(threads: usize, items: usize, work: Work) -> Crew {
        let threads = threads.clamp(1, items.max(1));
        let shared = Arc::new(Shared {
            items,
            threads,
            work,
            epoch: AtomicU64::new(0),
            claims: (0..items).map(|_| Claim(AtomicU64::new(0))).collect(),
            finished: AtomicUsize::new(items),
            stop: AtomicBool::new(false),
            caller: Mutex::new(thread::current()),
            panic: Mutex::new(None),
        });
        let workers = (1..threads)
            .map(|k| {
                let shared = shared.clone();
                thread::Builder::new()
                    .name(format!("proxemic-env-{k}"))
                    .spawn(move || work_loop(&shared, k))
                    .expect("a worker thread for the vector env")
            })
            .collect();
        Crew { shared, workers }
    }

    /// Threads in the crew, the caller included.
    pub fn threads(&self) -> usize {
        self.workers.len() + 1
    }

    /// Runs every item once, on this thread and the workers, and returns when all are
    /// finished. A panic in an item is raised here, after all have finished.
    pub fn run(&self) {
        let s = &*self.shared;
        *lock(&s.caller) = thread::current();
        // The last job is over (all finished): a worker that woke late claims nothing of
        // this one until it has seen its epoch.
        s.finished.store(0, Ordering::Relaxed);
        let epoch = s.epoch.fetch_add(1, Ordering::AcqRel) + 1;
        for w in &self.workers {
            // No system call when the worker is spinning.
            w.thread().unpark();
        }
        s.take_items(0, epoch);
        wait(|| s.finished.load(Ordering::Acquire) == s.items);
        if let Some(p) = lock(&s.panic).take() {
            resume_unwind(p);
        }
    }
}

/// Worker `k`: takes items whenever a job starts, until the crew is dropped.
fn work_loop(s: &Shared, k: usize) {
    let mut seen = 0u64;
    loop {
        wait(|| s.epoch.load(Ordering::Acquire) != seen);
        seen = s.epoch.load(Ordering::Acquire);
        if s.stop.load(Ordering::Acquire) {
            return;
        }
        s.take_items(k, seen);
    }
}

impl Drop for Crew {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        self.shared.epoch.fetch_add(1, Ordering::Release);
        for w in &self.workers {
            w.thread().unpark();
        }
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A crew whose items count their runs.
    fn counting(threads: usize, items: usize) -> (Crew, Arc<Vec<AtomicUsize>>) {
        let counts: Arc<Vec<AtomicUsize>> =
            Arc::new((0..items).map(|_| AtomicUsize::new(0)).collect());
        let c = counts.clone();
        let work: Work = Arc::new(move |i| {
            c[i].fetch_add(1, Ordering::Relaxed);
        });
        (Crew::new(threads, items, work), counts)
    }

    #[test]
    fn every_item_runs_once_per_job_whatever_the_threads() {
        for threads in 1..=4 {
            for items in [1, 2, 3, 8, 13] {
                let (crew, counts) = counting(threads, items);
                assert_eq!(crew.threads(), threads.min(items));
                for job in 1..=200 {
                    crew.run();
                    // run() returns only when every item is done, and none runs again late.
                    for (i, n) in counts.iter().enumerate() {
                        assert_eq!(
                            n.load(Ordering::Relaxed),
                            job,
                            "item {i}, {threads} threads"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_blocks_cover_every_item_once() {
        for (threads, items) in [(1, 5), (2, 2), (2, 8), (3, 8), (4, 13)] {
            let (crew, _) = counting(threads, items);
            let s = &crew.shared;
            let all: Vec<usize> = (0..s.threads).flat_map(|k| s.block(k)).collect();
            assert_eq!(all, (0..items).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_panic_is_raised_after_the_job_and_the_crew_goes_on() {
        let counts: Arc<Vec<AtomicUsize>> = Arc::new((0..4).map(|_| AtomicUsize::new(0)).collect());
        let c = counts.clone();
        let work: Work = Arc::new(move |i| {
            if c[i].fetch_add(1, Ordering::Relaxed) == 0 && i == 3 {
                panic!("item 3 fails once");
            }
        });
        let crew = Crew::new(2, 4, work);
        assert!(catch_unwind(AssertUnwindSafe(|| crew.run())).is_err());
        assert!(counts.iter().all(|n| n.load(Ordering::Relaxed) == 1));
        crew.run();
        assert!(counts.iter().all(|n| n.load(Ordering::Relaxed) == 2));
    }
}

//! The batch's worlds in contiguous chunks, and the persistent worker threads that step them
//! beside the calling thread.
//!
//! The N envs are cut into `K` contiguous chunks of sizes differing by at most one (up to
//! [`CHUNKS_PER_THREAD`] per thread). A step hands every chunk over at once: the calling
//! thread takes chunks from the front (0, 1, …), the workers from the back (K − 1, K − 2, …),
//! until the two meet, so each steps one contiguous run of the batch. On an idle machine each
//! thread steps about the same half every step (its worlds stay in its cache), and when a
//! worker is late — the 2-core machine is shared, a thread may wait for a core — the others
//! take its chunks instead of waiting for it. The threads live as long as the batch, so a step spawns
//! nothing; between steps a worker spins for a short while before it parks, so that
//! back-to-back steps do not pay for waking a sleeping thread. Each env's step touches its
//! own state only, so the numbers do not depend on which thread stepped which chunk.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::{self, JoinHandle, Thread};
use std::time::{Duration, Instant};

use super::super::episode::EnvConfig;
use super::slot::{Autoreset, Slot};

/// The longest a thread waits spinning (yielding the core) before it parks: the caller for
/// the workers, a worker for the next step.
const SPIN: Duration = Duration::from_micros(50);

/// The shortest spin of a worker waiting for the next step.
const MIN_SPIN: Duration = Duration::from_micros(5);

/// Chunks per thread, at most: one env per chunk up to N = 64 per thread. Small chunks let a
/// thread that is on time take over more of a late one's work and shorten the wait for the
/// last chunk; a claim costs one compare-and-swap.
const CHUNKS_PER_THREAD: usize = 64;

/// A contiguous run of the batch's envs, stepped by one thread at a time.
pub(super) struct Chunk {
    pub(super) slots: Vec<Slot>,
    /// The actions of the next step, `slots.len() × dim`.
    pub(super) actions: Vec<f32>,
    /// A panic while stepping (a bug): its message, reported by the caller.
    pub(super) failed: Option<String>,
}

impl Chunk {
    fn step(&mut self, cfg: &EnvConfig, mode: Autoreset) {
        let dim = cfg.action_dim();
        let Chunk { slots, actions, .. } = self;
        for (slot, a) in slots.iter_mut().zip(actions.chunks_exact(dim)) {
            slot.step(cfg, mode, a);
        }
    }

    /// Step, turning a panic into `failed`; whether it panicked.
    fn step_caught(&mut self, cfg: &EnvConfig, mode: Autoreset) -> bool {
        let Err(e) = catch_unwind(AssertUnwindSafe(|| self.step(cfg, mode))) else {
            return false;
        };
        let msg = e
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| e.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".to_string());
        self.failed = Some(msg);
        true
    }
}

/// The chunks of one step not yet taken, `front..back`, packed in one word (front in the
/// low half) so that both ends are claimed with one compare-and-swap.
struct Claims(AtomicU64);

impl Claims {
    fn set(&self, front: usize, back: usize) {
        self.0
            .store(front as u64 | (back as u64) << 32, Ordering::Release);
    }

    /// Take the next chunk from the front or from the back; `None` when none is left.
    fn take(&self, from_front: bool) -> Option<usize> {
        let mut v = self.0.load(Ordering::Acquire);
        loop {
            let (front, back) = (v & 0xffff_ffff, v >> 32);
            if front >= back {
                return None;
            }
            let (next, got) = if from_front {
                (v + 1, front)
            } else {
                (v - (1 << 32), back - 1)
            };
            match self
                .0
                .compare_exchange_weak(v, next, Ordering::AcqRel, Ordering::Acquire)
            {
                Ok(_) => return Some(got as usize),
                Err(now) => v = now,
            }
        }
    }
}

/// What the calling thread and the workers share.
struct Shared {
    cfg: EnvConfig,
    mode: Autoreset,
    chunks: Vec<Mutex<Chunk>>,
    /// The step count handed over last; a worker steps when it moves.
    go: AtomicU64,
    claims: Claims,
    /// The chunks of this step not yet stepped.
    left: AtomicUsize,
    /// The thread waiting for the step's end (woken by whoever steps its last chunk).
    waiter: Mutex<Option<Thread>>,
    /// A chunk has a panic message.
    failed: AtomicBool,
    shutdown: AtomicBool,
}

impl Shared {
    fn step_chunk(&self, k: usize) {
        if lock(&self.chunks[k]).step_caught(&self.cfg, self.mode) {
            self.failed.store(true, Ordering::Release);
        }
    }

    /// Take chunks and step them until none is left.
    fn run(&self, from_front: bool) {
        while let Some(k) = self.claims.take(from_front) {
            self.step_chunk(k);
            if self.left.fetch_sub(1, Ordering::AcqRel) == 1 {
                if let Some(t) = lock(&self.waiter).as_ref() {
                    t.unpark();
                }
            }
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Wait until `ready`: for `spin` check it between yields of the core (on an idle machine a
/// yield returns at once, so this is a spin; on a busy one it lets the thread that has the
/// work run), then park (the other side unparks after it has made `ready` true; the timeout
/// only guards against a lost wake-up).
fn wait_until(spin: Duration, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        if start.elapsed() < spin {
            thread::yield_now();
        } else {
            thread::park_timeout(Duration::from_millis(50));
        }
    }
}

/// A worker: waits for the next step, steps chunks until none is left. It spins for twice
/// the last wait between two steps (at least [`MIN_SPIN`]), or only [`MIN_SPIN`] after a wait
/// longer than [`SPIN`], so that back-to-back steps find it awake while a caller that comes
/// back late (a learner's Python, a busy machine) does not have it burn the core meanwhile.
fn worker(shared: Arc<Shared>) {
    let mut seen = 0;
    let mut spin = SPIN;
    loop {
        let idle = Instant::now();
        wait_until(spin, || shared.go.load(Ordering::Acquire) != seen);
        let gap = idle.elapsed();
        spin = if gap < SPIN {
            (gap * 2).clamp(MIN_SPIN, SPIN)
        } else {
            MIN_SPIN
        };
        seen = shared.go.load(Ordering::Acquire);
        if shared.shutdown.load(Ordering::Acquire) {
            return;
        }
        shared.run(false);
    }
}

/// The batch: its envs in chunks, the worker threads.
pub(super) struct Pool {
    shared: Arc<Shared>,
    /// Where each chunk starts; `starts[K]` = the number of envs.
    starts: Vec<usize>,
    /// The threads that step the batch, the calling one included.
    threads: usize,
    /// The workers, spawned at the first step: `threads − 1` of them, one more at the first
    /// asynchronous step (whose caller steps nothing).
    workers: Vec<JoinHandle<()>>,
}

impl Pool {
    /// `n` idle envs stepped by `threads` threads.
    pub(super) fn new(cfg: EnvConfig, mode: Autoreset, n: usize, threads: usize) -> Self {
        let threads = threads.clamp(1, n.max(1));
        let k = if threads == 1 {
            1
        } else {
            (threads * CHUNKS_PER_THREAD).min(n)
        };
        let dim = cfg.action_dim();
        let starts: Vec<usize> = (0..=k).map(|c| c * n / k).collect();
        let chunks = starts
            .windows(2)
            .map(|w| {
                Mutex::new(Chunk {
                    slots: (w[0]..w[1]).map(|_| Slot::idle()).collect(),
                    actions: vec![0.0; (w[1] - w[0]) * dim],
                    failed: None,
                })
            })
            .collect();
        Self {
            shared: Arc::new(Shared {
                cfg,
                mode,
                chunks,
                go: AtomicU64::new(0),
                claims: Claims(AtomicU64::new(0)),
                left: AtomicUsize::new(0),
                waiter: Mutex::new(None),
                failed: AtomicBool::new(false),
                shutdown: AtomicBool::new(false),
            }),
            starts,
            threads,
            workers: Vec::new(),
        }
    }

    pub(super) fn cfg(&self) -> &EnvConfig {
        &self.shared.cfg
    }

    pub(super) fn mode(&self) -> Autoreset {
        self.shared.mode
    }

    /// The threads that step the batch (the calling one and its workers).
    pub(super) fn threads(&self) -> usize {
        self.threads
    }

    pub(super) fn num_chunks(&self) -> usize {
        self.shared.chunks.len()
    }

    /// Chunk `k`'s envs' indices.
    pub(super) fn range(&self, k: usize) -> std::ops::Range<usize> {
        self.starts[k]..self.starts[k + 1]
    }

    /// Chunk `k`, locked (between steps the workers hold no chunk: no waiting).
    pub(super) fn chunk(&self, k: usize) -> MutexGuard<'_, Chunk> {
        lock(&self.shared.chunks[k])
    }

    /// The chunk of env `i` and its place there.
    pub(super) fn locate(&self, i: usize) -> (usize, usize) {
        let k = self.starts.partition_point(|&s| s <= i) - 1;
        (k, i - self.starts[k])
    }

    /// Every env's slot in order, each chunk locked in turn.
    pub(super) fn for_each_slot(&self, mut f: impl FnMut(usize, &Slot)) {
        for k in 0..self.num_chunks() {
            let start = self.starts[k];
            for (j, s) in self.chunk(k).slots.iter().enumerate() {
                f(start + j, s);
            }
        }
    }

    /// `f(k, chunk k)` for each chunk, on `threads` scoped threads (this one included)
    /// taking chunks in turn: for the rare batch-wide jobs (resets, generated arenas), not
    /// for steps. The results in chunk order.
    pub(super) fn per_chunk<T: Send>(&self, f: impl Fn(usize, &mut Chunk) -> T + Sync) -> Vec<T> {
        let n = self.num_chunks();
        let next = AtomicUsize::new(0);
        let run = || {
            let mut out = Vec::new();
            loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= n {
                    return out;
                }
                out.push((k, f(k, &mut self.chunk(k))));
            }
        };
        let mut all: Vec<(usize, T)> = thread::scope(|s| {
            let others: Vec<_> = (1..self.threads.min(n)).map(|_| s.spawn(run)).collect();
            let mut all = run();
            for h in others {
                all.extend(h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)));
            }
            all
        });
        all.sort_by_key(|(k, _)| *k);
        all.into_iter().map(|(_, t)| t).collect()
    }

    /// Hand every chunk over (their actions are set), the workers woken; with `caller`,
    /// this thread steps chunks too (from the front) and returns when the step is done,
    /// else at once ([`Pool::wait`] then waits). Call without the GIL.
    fn hand_over(&mut self, caller: bool) -> std::io::Result<()> {
        let want = self.threads - usize::from(caller);
        while self.workers.len() < want {
            let shared = Arc::clone(&self.shared);
            let h = thread::Builder::new()
                .name(format!("spark-vec-{}", self.workers.len() + 1))
                .spawn(move || worker(shared))?;
            self.workers.push(h);
        }
        self.register_waiter();
        let s = &self.shared;
        // `left` before the claims: a worker late from the last step may claim at once.
        s.left.store(s.chunks.len(), Ordering::Release);
        s.claims.set(0, s.chunks.len());
        s.go.fetch_add(1, Ordering::AcqRel);
        for h in &self.workers {
            h.thread().unpark();
        }
        if caller {
            s.run(true);
            self.wait();
        }
        Ok(())
    }

    /// A synchronous step: this thread and the workers step the chunks; returns when all
    /// are stepped. One chunk is stepped here, with no hand-over.
    pub(super) fn step_here(&mut self) -> std::io::Result<()> {
        if self.num_chunks() == 1 {
            self.shared.step_chunk(0);
            return Ok(());
        }
        self.hand_over(true)
    }

    /// An asynchronous step: the workers step every chunk; [`Pool::wait`] waits for them.
    pub(super) fn start(&mut self) -> std::io::Result<()> {
        self.hand_over(false)
    }

    /// Make this thread the one to wake at the step's end.
    fn register_waiter(&self) {
        let mut w = lock(&self.shared.waiter);
        let me = thread::current();
        if w.as_ref().map(Thread::id) != Some(me.id()) {
            *w = Some(me);
        }
    }

    /// Wait until every chunk of the step handed over last is stepped.
    pub(super) fn wait(&self) {
        self.register_waiter();
        let left = &self.shared.left;
        wait_until(SPIN, || left.load(Ordering::Acquire) == 0);
    }

    /// A chunk's panic message from the last step, cleared.
    pub(super) fn take_failure(&self) -> Option<String> {
        if !self.shared.failed.swap(false, Ordering::AcqRel) {
            return None;
        }
        (0..self.num_chunks()).find_map(|k| self.chunk(k).failed.take())
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        self.shared.shutdown.store(true, Ordering::Release);
        self.shared.go.fetch_add(1, Ordering::AcqRel);
        for h in &self.workers {
            h.thread().unpark();
        }
        for h in self.workers.drain(..) {
            let _ = h.join();
        }
    }
}

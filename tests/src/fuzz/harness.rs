//! The harness: each input judged (panic, time, memory, message) and a parser's run on threads.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::MAX_MESSAGE;
pub use super::parsers::{Parser, Seed};

/// No input may take longer than this.
pub const SLOW: Duration = Duration::from_millis(100);

/// No input may make the parser allocate more than this many bytes at once.
pub const MAX_BYTES: usize = 256 << 20;

/// Measures the bytes an input makes the parser allocate at most (the binary's allocator; a
/// harness without one measures nothing).
pub trait PeakMemory: Sync {
    /// Starts measuring on this thread.
    fn start(&self);
    /// The most bytes held above the start since, on this thread.
    fn peak(&self) -> usize;
}

/// No measurement.
pub struct NoMemory;

impl PeakMemory for NoMemory {
    fn start(&self) {}
    fn peak(&self) -> usize {
        0
    }
}

/// What went wrong with one input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Failure {
    /// The parser panicked (the message).
    Panic(String),
    /// It took longer than [`SLOW`] (milliseconds).
    Slow(u128),
    /// It allocated more than [`MAX_BYTES`] (bytes).
    Memory(usize),
    /// Its refusal was empty or longer than [`MAX_MESSAGE`] (the length).
    Message(usize),
}

/// A parser's run.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Inputs tried.
    pub inputs: u64,
    /// Inputs accepted.
    pub accepted: u64,
    /// Inputs refused.
    pub refused: u64,
    /// The slowest input.
    pub slowest: Duration,
    /// The most bytes one input made the parser allocate.
    pub peak_bytes: usize,
    /// The longest refusal.
    pub longest_message: usize,
    /// The failures, with their inputs (at most [`KEPT_FAILURES`]).
    pub failures: Vec<(Failure, Vec<u8>)>,
    /// Failures in all.
    pub failure_count: u64,
}

/// Failures kept with their inputs per run.
pub const KEPT_FAILURES: usize = 20;

impl Report {
    fn merge(&mut self, other: Report) {
        self.inputs += other.inputs;
        self.accepted += other.accepted;
        self.refused += other.refused;
        self.slowest = self.slowest.max(other.slowest);
        self.peak_bytes = self.peak_bytes.max(other.peak_bytes);
        self.longest_message = self.longest_message.max(other.longest_message);
        self.failure_count += other.failure_count;
        for f in other.failures {
            if self.failures.len() < KEPT_FAILURES {
                self.failures.push(f);
            }
        }
    }
}

/// What one input got.
#[derive(Clone, Debug)]
pub struct Judgement {
    /// Passed, or how it failed.
    pub verdict: Result<(), Failure>,
    /// Whether the parser accepted it.
    pub accepted: bool,
    /// How long the parser took.
    pub took: Duration,
    /// The most bytes it held at once.
    pub bytes: usize,
    /// The length of its refusal (0 when accepted).
    pub message: usize,
}

/// Feeds one input to `parser`, judging it.
pub fn judge(parser: Parser, input: &[u8], memory: &dyn PeakMemory) -> Judgement {
    memory.start();
    let t = Instant::now();
    let answer = catch_unwind(AssertUnwindSafe(|| parser.parse(input)));
    let took = t.elapsed();
    let bytes = memory.peak();
    let (verdict, accepted, message) = match answer {
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            (Err(Failure::Panic(msg)), false, 0)
        }
        Ok(Ok(())) => (Ok(()), true, 0),
        Ok(Err(msg)) if msg.is_empty() || msg.len() > MAX_MESSAGE => {
            (Err(Failure::Message(msg.len())), false, msg.len())
        }
        Ok(Err(msg)) => (Ok(()), false, msg.len()),
    };
    let verdict = verdict.and_then(|()| {
        if took > SLOW {
            Err(Failure::Slow(took.as_millis()))
        } else if bytes > MAX_BYTES {
            Err(Failure::Memory(bytes))
        } else {
            Ok(())
        }
    });
    Judgement {
        verdict,
        accepted,
        took,
        bytes,
        message,
    }
}

/// Runs `count` mutated inputs through `parser` on `threads` threads, the inputs drawn from
/// generators seeded with `seed` (thread k's with `seed + k`).
pub fn run(parser: Parser, count: u64, seed: u64, threads: u64, memory: &dyn PeakMemory) -> Report {
    let seeds = parser.seeds();
    let threads = threads.max(1);
    let mut total = Report::default();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|k| {
                let seeds = &seeds;
                let n = count / threads + u64::from(k < count % threads);
                // The main thread's stack (8 MB): what a front end parses on.
                std::thread::Builder::new()
                    .stack_size(8 << 20)
                    .spawn_scoped(scope, move || {
                        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(k));
                        let mut r = Report::default();
                        for i in 0..n {
                            let s = (i as usize) % seeds.len();
                            let input = parser.mutate(&mut rng, &seeds[s]);
                            if let Some(path) = std::env::var_os("FUZZ_TRACE") {
                                // Each input on disk before it is parsed (an abort leaves it there).
                                let _ = std::fs::write(path, &input);
                            }
                            let j = judge(parser, &input, memory);
                            r.inputs += 1;
                            if j.accepted {
                                r.accepted += 1;
                            } else {
                                r.refused += 1;
                            }
                            r.slowest = r.slowest.max(j.took);
                            r.peak_bytes = r.peak_bytes.max(j.bytes);
                            r.longest_message = r.longest_message.max(j.message);
                            if let Err(f) = j.verdict {
                                r.failure_count += 1;
                                if r.failures.len() < KEPT_FAILURES {
                                    r.failures.push((f, input));
                                }
                            }
                        }
                        r
                    })
                    .expect("a fuzz thread starts")
            })
            .collect();
        for h in handles {
            total.merge(
                h.join()
                    .expect("a fuzz thread does not panic: the parser's panics are caught"),
            );
        }
    });
    total
}

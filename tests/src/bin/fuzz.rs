//! `fuzz`: feeds every user-facing parser mutated inputs and reports, per parser, the inputs
//! tried, accepted and refused, the slowest input, the most memory one input took and the
//! failures (panics, inputs over 100 ms or 256 MB, refusals without a short message). Failing
//! inputs are written to `tests/data/fuzz/` (the regression cases the tests replay). Exits 1 on
//! any failure.
//!
//! Usage: `fuzz [--count N] [--seed S] [--threads T] [PARSER...]` (all parsers by default:
//! scenario, batch, policy, share, recipe, train-config).

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    use skyharvest_tests::fuzz::{self, Failure, Parser, PeakMemory};

    /// The system allocator, counting each thread's bytes held and their peak.
    pub struct Counting;

    thread_local! {
        static HELD: Cell<isize> = const { Cell::new(0) };
        static START: Cell<isize> = const { Cell::new(0) };
        static PEAK: Cell<isize> = const { Cell::new(0) };
    }

    fn add(delta: isize) {
        let _ = HELD.try_with(|h| {
            let now = h.get() + delta;
            h.set(now);
            let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
        });
    }

    // SAFETY: every call is forwarded to the system allocator unchanged; only counters change.
    #[allow(unsafe_code)]
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            add(layout.size() as isize);
            // SAFETY: the caller's contract is passed on.
            unsafe { System.alloc(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            add(-(layout.size() as isize));
            // SAFETY: the caller's contract is passed on.
            unsafe { System.dealloc(ptr, layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            add(new_size as isize - layout.size() as isize);
            // SAFETY: the caller's contract is passed on.
            unsafe { System.realloc(ptr, layout, new_size) }
        }
    }

    struct Measured;

    impl PeakMemory for Measured {
        fn start(&self) {
            let now = HELD.with(Cell::get);
            START.with(|s| s.set(now));
            PEAK.with(|p| p.set(now));
        }
        fn peak(&self) -> usize {
            (PEAK.with(Cell::get) - START.with(Cell::get)).max(0) as usize
        }
    }

    /// Feeds every user-facing parser mutated inputs (see the module documentation).
    #[derive(clap::Parser)]
    #[command(name = "fuzz")]
    struct Args {
        /// Inputs per parser.
        #[arg(long, default_value_t = 20_000)]
        count: u64,
        /// Seed of the mutations (thread k draws from seed + k).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Threads per parser.
        #[arg(long, default_value_t = 2)]
        threads: u64,
        /// Instead of fuzzing, feed this file to the named parsers and print their answers.
        #[arg(long, value_name = "FILE")]
        replay: Option<std::path::PathBuf>,
        /// The parsers (all when none is named): scenario, batch, policy, share, recipe,
        /// train-config.
        parsers: Vec<String>,
    }

    pub fn main() {
        let Args {
            count,
            seed,
            threads,
            replay,
            parsers: names,
        } = clap::Parser::parse();
        let mut named = Vec::new();
        for a in &names {
            match Parser::from_name(a) {
                Some(p) => named.push(p),
                None => {
                    eprintln!(
                        "fuzz: unknown parser `{a}`, expected one of {}",
                        Parser::ALL.map(Parser::name).join(", ")
                    );
                    std::process::exit(2);
                }
            }
        }
        let parsers = if named.is_empty() {
            Parser::ALL.to_vec()
        } else {
            named
        };
        if let Some(path) = replay {
            let input = std::fs::read(&path).expect("the replayed file reads");
            for p in &parsers {
                let j = fuzz::judge(*p, &input, &Measured);
                let answer = p.parse(&input);
                println!(
                    "{}: {:?}, {:.1} ms, {:.1} MB: {answer:?}",
                    p.name(),
                    j.verdict,
                    j.took.as_secs_f64() * 1e3,
                    j.bytes as f64 / (1 << 20) as f64
                );
            }
            return;
        }
        // The parsers' panics are caught and counted; keep them off the terminal.
        std::panic::set_hook(Box::new(|_| {}));
        let out = fuzz::parsers::root().join("tests/data/fuzz");
        println!(
            "| parser | inputs | accepted | refused | failures | slowest (ms) | peak memory (MB) | longest refusal (chars) |"
        );
        println!("|---|---|---|---|---|---|---|---|");
        let mut failed = false;
        let started = std::time::Instant::now();
        for p in parsers {
            let r = fuzz::run(p, count, seed, threads, &Measured);
            println!(
                "| {} | {} | {} | {} | {} | {:.1} | {:.1} | {} |",
                p.name(),
                r.inputs,
                r.accepted,
                r.refused,
                r.failure_count,
                r.slowest.as_secs_f64() * 1e3,
                r.peak_bytes as f64 / (1 << 20) as f64,
                r.longest_message
            );
            for (k, (f, input)) in r.failures.iter().enumerate() {
                failed = true;
                let what = match f {
                    Failure::Panic(m) => format!("panic: {m}"),
                    Failure::Slow(ms) => format!("{ms} ms"),
                    Failure::Memory(b) => format!("{} MB", b >> 20),
                    Failure::Message(n) => format!("a refusal of {n} characters"),
                };
                let path = out.join(format!("{}-seed{seed}-{k}.in", p.name()));
                let _ = std::fs::create_dir_all(&out);
                let kept = if input.len() <= 1 << 20 {
                    std::fs::write(&path, input).map(|()| path.display().to_string())
                } else {
                    Ok(format!("({} bytes, not kept)", input.len()))
                };
                eprintln!("  {}: {what}: {}", p.name(), kept.unwrap_or_default());
            }
        }
        println!(
            "\n{count} inputs per parser, seed {seed}, {threads} threads, {:.1} s",
            started.elapsed().as_secs_f64()
        );
        if failed {
            std::process::exit(1);
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
#[global_allocator]
static ALLOCATOR: native::Counting = native::Counting;

fn main() {
    #[cfg(not(target_arch = "wasm32"))]
    native::main();
}

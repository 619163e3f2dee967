//! Training end to end: determinism, checkpoint and exact resume, and a learning test that can
//! fail (a short run must clearly beat the untrained network).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use uav_core::config::{Range, Setting};
use uav_core::metrics::Tally;
use uav_core::qnet::{Algo, PolicyFile, QPolicy};
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::trajectory::evaluate;

use super::*;

fn temp_runs(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skyharvest-train-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small, fast configuration of the real pipeline.
fn tiny(name: &str, episodes: u64) -> TrainConfig {
    let mut cfg = TrainConfig::new(name, Algo::D3qn, Setting::S1);
    cfg.episodes = episodes;
    cfg.eps_episodes = episodes;
    cfg.hidden = vec![32, 32];
    cfg.batch = 32;
    cfg.replay = 5000;
    cfg.learn_start = 64;
    cfg.target_update = 50;
    cfg.stats_samples = 2000;
    cfg.checkpoint_every = 3;
    cfg.eval_every = 3;
    cfg.eval_episodes = 4;
    cfg.generator.others = Range::new(2, 4);
    cfg
}

/// A stop flag that is never raised.
fn no_stop() -> Arc<AtomicBool> {
    Arc::new(AtomicBool::new(false))
}

fn read_policy(path: &std::path::Path) -> PolicyFile {
    PolicyFile::from_json(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_run_is_deterministic_and_resumes_exactly() {
    let runs = temp_runs("resume");
    // Uninterrupted: 6 episodes.
    let full = train(&tiny("full", 6), &runs, false, no_stop(), false, "test").unwrap();
    assert_eq!(full.episodes, 6);
    assert!(!full.interrupted);
    // The same again: identical weights.
    train(&tiny("again", 6), &runs, false, no_stop(), false, "test").unwrap();
    let a = read_policy(&runs.join("full/policy.json"));
    let b = read_policy(&runs.join("again/policy.json"));
    assert!(
        a.layers == b.layers,
        "the same seed and config gave different weights"
    );
    // Interrupted after 3 episodes (a stop request is honoured at the episode's end), then
    // resumed to 6: the same weights as the uninterrupted run.
    let stop = Arc::new(AtomicBool::new(true));
    let part = train(&tiny("split", 6), &runs, false, stop, false, "test").unwrap();
    assert!(part.interrupted);
    assert_eq!(part.episodes, 1);
    let rest = train(&tiny("split", 6), &runs, true, no_stop(), false, "test").unwrap();
    assert_eq!(rest.episodes, 6);
    let c = read_policy(&runs.join("split/policy.json"));

    assert!(a.layers == c.layers, "resuming changed the result");
    // The metrics hold each episode once.
    let (_, rows) = metrics::read(&runs.join("split/metrics.csv")).unwrap();
    assert_eq!(
        rows.iter().map(|r| r[0] as u64).collect::<Vec<_>>(),
        (0..6).collect::<Vec<_>>()
    );
    // Every validated network is kept, one file per row of eval.csv, the same ones after a
    // resume; the best by validation is one of them.
    let kept = kept_networks(&runs.join("full"));
    let validated: Vec<u64> = std::fs::read_to_string(runs.join("full/eval.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(
        kept.iter().map(|(e, _)| *e).collect::<Vec<_>>(),
        validated,
        "one kept network per validation"
    );
    assert!(
        validated.len() >= 2,
        "the tiny run validates more than once"
    );
    let resumed = kept_networks(&runs.join("split"));
    assert_eq!(kept.len(), resumed.len());
    for ((e, a), (f, b)) in kept.iter().zip(&resumed) {
        assert_eq!(e, f);
        assert!(
            a.layers == b.layers,
            "the network kept at {e} differs after a resume"
        );
    }
    let best = read_policy(&runs.join("full/policy-best.json"));
    assert!(kept.iter().any(|(_, n)| n.layers == best.layers));
    // Each start and resume records the CPU it ran on; the policy file names it too.
    let cpu = crate::train::machine::cpu_features();
    assert_eq!(
        std::fs::read_to_string(runs.join("split/machine.log")).unwrap(),
        format!("start {cpu}\nresume {cpu}\n")
    );
    assert_eq!(c.meta.get("cpu"), Some(&cpu));
    // A second fresh run under the same name is refused.
    assert!(train(&tiny("full", 6), &runs, false, no_stop(), false, "test").is_err());
    let _ = std::fs::remove_dir_all(&runs);
}

/// The networks a run kept in `networks/`, by episode.
fn kept_networks(run: &std::path::Path) -> Vec<(u64, PolicyFile)> {
    let mut kept: Vec<(u64, PolicyFile)> = std::fs::read_dir(run.join("networks"))
        .unwrap()
        .map(|f| {
            let path = f.unwrap().path();
            let name = path.file_stem().unwrap().to_str().unwrap().to_owned();
            let episode = name.strip_prefix("ep-").unwrap().parse().unwrap();
            (episode, read_policy(&path))
        })
        .collect();
    kept.sort_by_key(|(e, _)| *e);
    kept
}

/// Greedy SR of a policy file on `n` episodes of `cfg`'s task.
fn success_rate(cfg: &TrainConfig, file: &PolicyFile, n: u64) -> f64 {
    let mut policy = QPolicy::from_file(file).unwrap();
    let mut tally = Tally::default();
    for i in 0..n {
        let s = generate(&cfg.generator, &mut stream(77, i)).unwrap();
        tally.add(&evaluate(&cfg.env, &s, &mut policy).unwrap());
    }
    tally.summary().sr
}

#[test]
fn a_short_run_learns_a_small_task() {
    // One node, no other UAVs, no zones: fly from S to D, collecting on the way.
    let runs = temp_runs("learn");
    let mut cfg = tiny("learn", 250);
    cfg.hidden = vec![64, 64];
    cfg.batch = 64;
    cfg.learn_start = 500;
    cfg.target_update = 200;
    cfg.eval_every = 0;
    cfg.checkpoint_every = 1000;
    cfg.generator.others = Range::new(0, 0);
    cfg.generator.nodes = Range::new(1, 1);
    cfg.generator.no_fly_zones.clear();
    cfg.env.reward.progress = 0.5;
    cfg.eps_start = 0.3;
    cfg.eps_end = 0.05;
    train(&cfg, &runs, false, no_stop(), false, "test").unwrap();
    let trained = read_policy(&runs.join("learn/policy.json"));
    // The untrained network: the same initialisation, no updates.
    let mut untrained_cfg = cfg.clone();
    untrained_cfg.name = "untrained".into();
    untrained_cfg.episodes = 1;
    untrained_cfg.learn_start = cfg.replay;
    train(&untrained_cfg, &runs, false, no_stop(), false, "test").unwrap();
    let untrained = read_policy(&runs.join("untrained/policy.json"));
    let (before, after) = (
        success_rate(&cfg, &untrained, 100),
        success_rate(&cfg, &trained, 100),
    );
    eprintln!("learning test: untrained SR {before:.2}, trained SR {after:.2}");
    assert!(
        after >= before + 0.4 && after >= 0.6,
        "training did not learn: SR {before:.2} → {after:.2}"
    );
    let _ = std::fs::remove_dir_all(&runs);
}

#[test]
fn training_behind_the_shield_explores_only_what_the_shield_allows() {
    // Exploring at random (ε = 1) among all actions, a UAV soon leaves the area or enters a
    // zone; among the shield's actions it never does (a zone-free fallback always exists here,
    // with no other UAVs around).
    let runs = temp_runs("mask");
    let mut cfg = tiny("mask", 8);
    cfg.eps_start = 1.0;
    cfg.eps_end = 1.0;
    cfg.generator.others = Range::new(0, 0);
    let mut plain = cfg.clone();
    plain.name = "nomask".into();
    cfg.shield_mask = Some(uav_core::shield::ShieldConfig::default());
    train(&cfg, &runs, false, no_stop(), false, "test").unwrap();
    train(&plain, &runs, false, no_stop(), false, "test").unwrap();
    let zone_entries = |name: &str| {
        let (header, rows) = metrics::read(&runs.join(name).join("metrics.csv")).unwrap();
        let col = header.iter().position(|h| h == "collided_zone").unwrap();
        rows.iter().filter(|r| r[col] > 0.0).count()
    };
    assert_eq!(zone_entries("mask"), 0);
    assert!(
        zone_entries("nomask") > 0,
        "random flight never left the area"
    );
    // The exported files say how they were trained.
    let masked = read_policy(&runs.join("mask").join("policy.json"));
    let unmasked = read_policy(&runs.join("nomask").join("policy.json"));
    assert_eq!(
        masked.meta.get("shield_mask").map(String::as_str),
        Some("true")
    );
    assert!(!unmasked.meta.contains_key("shield_mask"));
    assert!(!masked.meta.contains_key("demonstrations"));
    let _ = std::fs::remove_dir_all(&runs);
}

#[test]
fn validation_in_lockstep_equals_episodes_flown_one_by_one() {
    // The reference is the loop validation ran before lockstep: one policy, reused, each
    // episode flown alone. Plain and behind the shield, with the shipped networks.
    for (name, shield) in [
        ("d3qn-s1", None),
        (
            "d3qn-s1-masked",
            Some(uav_core::shield::ShieldConfig::default()),
        ),
    ] {
        let path = format!(
            "{}/../docs/training/{name}/policy.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let file = read_policy(std::path::Path::new(&path));
        let mut cfg = TrainConfig::new(name, Algo::D3qn, Setting::S1);
        cfg.env = file.env.clone();
        cfg.eval_episodes = 40;
        cfg.shield_mask = shield;
        let mut policy: Box<dyn uav_core::policy::Policy> = match shield {
            Some(s) => Box::new(uav_core::shield::Shielded::new(
                QPolicy::from_file(&file).unwrap(),
                s,
            )),
            None => Box::new(QPolicy::from_file(&file).unwrap()),
        };
        let mut tally = Tally::default();
        for i in 0..cfg.eval_episodes {
            let s = generate(&cfg.generator, &mut stream(export::VALIDATION_SEED, i)).unwrap();
            tally.add(&evaluate(&cfg.env.for_evaluation(), &s, &mut policy).unwrap());
        }
        let want = tally.summary();
        let got = export::validate(&cfg, &file).unwrap();
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "{name}");
    }
}

#[test]
fn the_demonstration_share_decays_linearly_then_holds() {
    let fixed = DemoConfig {
        share: 0.5,
        ..DemoConfig::default()
    };
    assert_eq!(fixed.share_at(0), 0.5);
    assert_eq!(fixed.share_at(9_999), 0.5);
    let decaying = DemoConfig {
        share: 0.5,
        share_end: Some(0.1),
        share_episodes: 8000,
        ..DemoConfig::default()
    };
    assert_eq!(decaying.share_at(0), 0.5);
    // Halfway: (0.5 + 0.1) / 2.
    assert!((decaying.share_at(4000) - 0.3).abs() < 1e-12);
    assert_eq!(decaying.share_at(8000), 0.1);
    assert_eq!(decaying.share_at(10_000), 0.1);
    // A decay of length 0 is the end share at once.
    let at_once = DemoConfig {
        share_episodes: 0,
        ..decaying
    };
    assert_eq!(at_once.share_at(0), 0.1);
    // Out-of-range end shares are refused by name.
    let mut cfg = TrainConfig::new("share", Algo::D3qn, Setting::S1);
    cfg.demonstrations.share_end = Some(1.5);
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("share_end"), "{err}");
}

#[test]
fn a_config_that_would_diverge_or_exhaust_memory_is_refused_before_the_first_episode() {
    let refused = |edit: &dyn Fn(&mut TrainConfig)| {
        let mut cfg = tiny("refused", 1);
        edit(&mut cfg);
        cfg.validate().unwrap_err().to_string()
    };
    assert!(refused(&|c| c.lr = f64::NAN).starts_with("--lr must be finite"));
    assert!(refused(&|c| c.lr = f64::INFINITY).starts_with("--lr must be finite"));
    assert!(refused(&|c| c.batch = 0).starts_with("--batch must be in 1..=--replay"));
    assert!(refused(&|c| c.hidden = vec![1_000_000_000]).starts_with("hidden: at most 8 layers"));
    assert!(refused(&|c| c.replay = usize::MAX).starts_with("--replay must be at most"));
    assert!(
        refused(&|c| c.demonstrations.episodes = u64::MAX)
            .starts_with("demonstrations.episodes must be at most")
    );
    // A config file longer than any run's is refused before it is parsed.
    let json = serde_json::to_string(&tiny("long", 1)).unwrap();
    assert!(TrainConfig::from_json(&json).is_ok());
    let long = format!("{json}{}", " ".repeat(super::config::MAX_CONFIG_BYTES));
    let err = TrainConfig::from_json(&long).unwrap_err().to_string();
    assert!(
        err.starts_with("training config: is ")
            && err.ends_with("more than the 262144 a training config may have"),
        "{err}"
    );
}

/// `tiny` learning from two planner episodes, with 10 pre-training steps and 3-step returns.
fn tiny_dqfd(name: &str, episodes: u64, share_end: Option<f64>) -> TrainConfig {
    let mut cfg = tiny(name, episodes);
    cfg.demonstrations = DemoConfig {
        episodes: 2,
        share: 0.5,
        share_end,
        share_episodes: episodes,
        pretrain_steps: 10,
        margin: 0.8,
        weight: 1.0,
    };
    cfg.n_step = 3;
    cfg.td_both = true;
    cfg
}

#[test]
fn a_demonstration_run_resumes_exactly_and_its_file_says_it_learned_from_the_planner() {
    let runs = temp_runs("dqfd");
    let (decay, split) = (
        tiny_dqfd("decay", 6, Some(0.0)),
        tiny_dqfd("split", 6, Some(0.0)),
    );
    let fixed = tiny_dqfd("fixed", 6, None);
    train(&decay, &runs, false, no_stop(), false, "test").unwrap();
    let stop = Arc::new(AtomicBool::new(true));
    let part = train(&split, &runs, false, stop, false, "test").unwrap();
    assert!(part.interrupted);
    train(&split, &runs, true, no_stop(), false, "test").unwrap();
    train(&fixed, &runs, false, no_stop(), false, "test").unwrap();
    let decay = read_policy(&runs.join("decay/policy.json"));
    let split = read_policy(&runs.join("split/policy.json"));
    let fixed = read_policy(&runs.join("fixed/policy.json"));
    assert!(
        decay.layers == split.layers,
        "resuming a decaying share changed the result"
    );
    assert!(
        decay.layers != fixed.layers,
        "the share's decay changed nothing"
    );
    assert_eq!(
        decay.meta.get("demonstrations").map(String::as_str),
        Some("2")
    );
    assert!(!decay.meta.contains_key("shield_mask"));
    let _ = std::fs::remove_dir_all(&runs);
}

#[test]
fn a_backend_this_build_lacks_is_refused_by_name() {
    let mut cfg = tiny("backend", 1);
    cfg.backend = Backend::Ndarray;
    if Backend::Ndarray.available() {
        cfg.validate().unwrap();
    } else {
        let err = cfg.validate().unwrap_err().to_string();
        assert!(
            err.contains("--backend ndarray") && err.contains("--features trainer-cli/ndarray"),
            "{err}"
        );
    }
    assert!(Backend::Flex.available());
}

/// The run on one thread, its learner inline, as the browser's worker trains: every episode
/// row (but the clock's column), every validation and the final weights equal the two-thread
/// run's, advanced in pieces of any size.
#[test]
fn the_inline_run_in_pieces_is_the_two_thread_run() {
    use skyharvest_trainer::train::reinforce::{Event, Reinforcement, SEED_STATS};
    use uav_core::rng::derive_seed;

    let runs = temp_runs("inline");
    let cfg = tiny("threads", 5);
    train(&cfg, &runs, false, no_stop(), false, "test").unwrap();
    let threaded = read_policy(&runs.join("threads/policy.json"));
    let rows = |text: String| -> Vec<String> {
        text.lines()
            .skip(1)
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect()
    };
    let want_rows = rows(std::fs::read_to_string(runs.join("threads/metrics.csv")).unwrap());
    let want_evals: Vec<String> = std::fs::read_to_string(runs.join("threads/eval.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect();

    for piece in [1, 7, u64::MAX] {
        let std_ = stats::compute(
            &cfg.env,
            &cfg.generator,
            cfg.stats_samples,
            derive_seed(cfg.seed, SEED_STATS),
        )
        .unwrap();
        let mut rl = on_own_pool(|| Reinforcement::inline(&cfg, std_, Default::default())).unwrap();
        let (mut got_rows, mut got_evals) = (Vec::new(), Vec::new());
        while !rl.is_done() {
            match on_own_pool(|| rl.advance(Some(piece))).unwrap() {
                Some(Event::Episode(row)) => got_rows.push(row.csv()),
                Some(Event::Validated {
                    episode,
                    summary: s,
                    ..
                }) => got_evals.push(format!(
                    "{episode},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.2}",
                    s.episodes, s.sr, s.dr, s.cr, s.zone_rate, s.timeout_rate, s.mission_time_s
                )),
                None => {}
            }
        }
        assert_eq!(
            rows(format!("h\n{}", got_rows.join("\n"))),
            want_rows,
            "pieces of {piece}"
        );
        assert_eq!(got_evals, want_evals, "pieces of {piece}");
        let inline = on_own_pool(|| rl.latest()).unwrap();
        assert!(
            inline.layers == threaded.layers,
            "pieces of {piece}: other weights"
        );
    }
    let _ = std::fs::remove_dir_all(&runs);
}

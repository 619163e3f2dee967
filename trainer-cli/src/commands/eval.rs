//! `trainer-cli eval`: many episodes on all cores, the paper's metrics.

use anyhow::{Context, Result};
use uav_core::metrics::{Summary, TeamSummary};

use crate::cli::EvalArgs;
use crate::evaluate::{Source, team_summary};
use crate::io;
use crate::policies;

pub fn run(args: EvalArgs) -> Result<()> {
    if let Some(t) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .context("cannot set the thread count")?;
    }
    let started = std::time::Instant::now();
    let pb = super::progress(0, "evaluating");
    let Evaluated {
        policy,
        setting,
        deadline_s,
        summary,
        team,
    } = evaluate(&args, &pb)?;
    pb.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();

    if args.json {
        let mut report = serde_json::json!({
            "policy": policy,
            "weights": args.policy.weights.as_ref().map(|p| p.display().to_string()),
            "setting": setting.name(),
            "source": if args.batch.is_some() { "batch" } else { "random" },
            "seed": args.seed,
            "nodes": args.generator.nodes,
            "others": args.generator.others,
            "data": args.generator.data,
            "deadline_s": deadline_s,
            "episodes": summary.episodes,
            "sr": summary.sr, "sr_ci95": summary.sr_ci,
            "dr": summary.dr, "dsr": summary.dsr,
            "cr": summary.cr, "cr_ci95": summary.cr_ci,
            "zone_rate": summary.zone_rate, "timeout_rate": summary.timeout_rate, "arrival_rate": summary.arrival_rate,
            "mission_time_s": summary.mission_time_s, "mission_time_success_s": summary.mission_time_success_s,
            "lower_bound_s": summary.lower_bound_s, "bound_ratio": summary.bound_ratio,
            "elapsed_s": elapsed,
        });
        // A team's rates beside the team's SR, DR, CR (any collision) and mission time (the
        // last landing); one UAV's report is the paper's fields alone.
        if let Some(t) = &team {
            let fields = serde_json::json!({
                "team": [args.generator.team.first().copied().unwrap_or(1), args.generator.team.last().copied().unwrap_or(1)],
                "mean_team_size": t.mean_team_size,
                "cr_mate": t.cr_mate, "cr_mate_ci95": t.cr_mate_ci,
                "cr_other": t.cr_other, "cr_other_ci95": t.cr_other_ci,
                "member_share": t.member_share,
            });
            if let (Some(r), serde_json::Value::Object(f)) = (report.as_object_mut(), fields) {
                r.extend(f);
            }
        }
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&args, &policy, deadline_s, &summary, elapsed);
        if let Some(t) = &team {
            print_team(t);
        }
    }
    Ok(())
}

/// What `eval` measured: the policy's id, the missions' deadline and the tally.
pub struct Evaluated {
    /// The policy's id (`--policy`, or the weights' name).
    pub policy: String,
    /// The setting flown (`--setting`, else the policy's own, else S1).
    pub setting: uav_core::config::Setting,
    /// The missions' deadline T_t in seconds.
    pub deadline_s: f64,
    /// The tally.
    pub summary: Summary,
    /// A team's own rates, when some mission flew a team (SPEC.md, "Teams").
    pub team: Option<TeamSummary>,
}

/// Flies `args`' episodes (ticking `bar`, whose length it sets) and tallies them: `eval`'s
/// work without its printing (`sweep gather` evaluates each task's network with it).
pub fn evaluate(args: &EvalArgs, bar: &indicatif::ProgressBar) -> Result<Evaluated> {
    let chosen = policies::choose(&args.policy)?;
    let (cfg, setting) = super::env_config(&args.world, &chosen)?;
    let generator = args.generator.to_config(setting)?;
    let batch = match &args.batch {
        Some(path) => Some(io::read_batch(path)?),
        None => None,
    };
    let source = match &batch {
        Some(b) => Source::Batch(b),
        None => Source::Random {
            generator: &generator,
            seed: args.seed,
            episodes: args.random.unwrap_or(0),
        },
    };
    anyhow::ensure!(
        !source.is_empty(),
        "nothing to evaluate: --random needs at least 1 episode"
    );
    bar.set_length(source.len());
    let flies_team = match &batch {
        Some(b) => b.iter().any(|s| s.team_size() > 1),
        None => generator.team.max > 1,
    };
    let (summary, team) = team_summary(&source, &cfg, &|_| chosen.build(), &|n| bar.inc(n))?;
    Ok(Evaluated {
        policy: chosen.id(),
        setting,
        deadline_s: generator.deadline_s,
        summary,
        team: flies_team.then_some(team),
    })
}

fn print_table(args: &EvalArgs, policy: &str, deadline: f64, s: &Summary, elapsed: f64) {
    let pct = |x: f64| format!("{:6.2} %", 100.0 * x);
    let ci = |(lo, hi): (f64, f64)| format!("[{:.2}, {:.2}]", 100.0 * lo, 100.0 * hi);
    let source = match (&args.batch, args.random) {
        (Some(p), _) => format!("batch {}", p.display()),
        _ => format!(
            "random, seed {}, N {}-{}, J {}-{}, D {}-{}{}",
            args.seed,
            args.generator.nodes[0],
            args.generator.nodes[1],
            args.generator.others[0],
            args.generator.others[1],
            args.generator.data[0],
            args.generator.data[1],
            match args.generator.team.as_slice() {
                [] | [1] | [1, 1] => String::new(),
                [k] => format!(", team of {k}"),
                [k, m, ..] => format!(", team of {k}-{m}"),
            }
        ),
    };
    println!(
        "policy {policy} · {} episodes · {source} · T_t {deadline} s · {elapsed:.1} s",
        s.episodes
    );
    println!("  SR  {}  95% CI {}", pct(s.sr), ci(s.sr_ci));
    println!("  DR  {}  (over successful episodes)", pct(s.dr));
    println!("  DSR {}", pct(s.dsr));
    println!("  CR  {}  95% CI {}", pct(s.cr), ci(s.cr_ci));
    println!(
        "  zone entries {}  timeouts {}  arrivals {}",
        pct(s.zone_rate),
        pct(s.timeout_rate),
        pct(s.arrival_rate)
    );
    println!(
        "  mission time {:.2} s (arrived), {:.2} s (successful)",
        s.mission_time_s, s.mission_time_success_s
    );
    println!(
        "  lower bound {:.2} s (flight or link, whichever is longer); mission time / bound {:.2}x (arrived)",
        s.lower_bound_s, s.bound_ratio
    );
}

fn print_team(t: &TeamSummary) {
    let pct = |x: f64| format!("{:6.2} %", 100.0 * x);
    let ci = |(lo, hi): (f64, f64)| format!("[{:.2}, {:.2}]", 100.0 * lo, 100.0 * hi);
    println!(
        "  team of {:.2} on average: SR, DR and CR above are the team's (CR: any collision; mission time: the last landing)",
        t.mean_team_size
    );
    println!(
        "    CR between members   {}  95% CI {}",
        pct(t.cr_mate),
        ci(t.cr_mate_ci)
    );
    println!(
        "    CR with other UAVs   {}  95% CI {}",
        pct(t.cr_other),
        ci(t.cr_other_ci)
    );
    let shares: Vec<String> = t
        .member_share
        .iter()
        .enumerate()
        .map(|(i, s)| format!("#{} {:.1} %", i + 1, 100.0 * s))
        .collect();
    println!("    each member's share of the data: {}", shares.join(", "));
}

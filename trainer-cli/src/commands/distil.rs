//! `trainer-cli distil`: flags → DistilConfig, one line a round, the student's file.

use std::fs;

use anyhow::{Context, Result};
use uav_core::qnet::PolicyFile;

use crate::cli::DistilArgs;
use crate::distil::{DistilConfig, distil};

pub fn run(args: DistilArgs) -> Result<()> {
    run_with(args, &crate::command_line())
}

/// `distil` with `command` recorded as the command that made the files (a recipe's stage).
pub fn run_with(args: DistilArgs, command: &str) -> Result<()> {
    let text = fs::read_to_string(&args.teacher)
        .with_context(|| format!("cannot read {}", args.teacher.display()))?;
    let teacher = PolicyFile::from_json(&text)
        .with_context(|| format!("{} is not a valid policy file", args.teacher.display()))?;
    let setting = args.setting.map_or(teacher.setting, Into::into);
    let mut cfg = DistilConfig::new(&args.name, args.generator.to_config(setting)?);
    cfg.setting = args.setting.map(Into::into);
    cfg.seed = args.seed;
    cfg.rounds = args.rounds;
    cfg.missions = args.missions;
    cfg.epsilon = args.epsilon;
    cfg.epochs = args.epochs;
    cfg.batch = args.batch;
    cfg.lr = args.lr;
    cfg.hidden = args.hidden.clone();
    cfg.validate = args.validate;
    cfg.ranking = args.ranking;
    cfg.blind = args.blind;
    cfg.refused_weight = args.refused_weight;
    cfg.noise = args.noise;
    cfg.layout = args.layout.map(Into::into);
    cfg.teacher_layout = args.teacher_layout.map(Into::into);
    cfg.planner_teacher = args.teacher_planner.map(|t| match t {
        crate::cli::PlannerTeacherArg::Planner => uav_core::policy::PlannerConfig::default(),
        crate::cli::PlannerTeacherArg::PlannerTeam => uav_core::policy::PlannerConfig::team(),
    });
    cfg.shield_gap = args.shield_gap;
    if args.shielded_teacher {
        cfg.shield = Some(uav_core::shield::ShieldConfig {
            margin: args.shield_margin,
        });
    }
    let meta = crate::provenance_meta(command);
    let dir = args.runs.join(&args.name);
    let started = std::time::Instant::now();
    let out = distil(&cfg, &teacher, Some(&dir), meta, &mut |r| {
        println!(
            "round {} ({}): +{} observations ({} in all), collect SR {:.1} %, agreement {:.1} %, regret {:.2} (random {:.2}), loss {:.4}; validation SR {:.2} % DR {:.2} % CR {:.2} % zone {:.2} % [{:.0} s]",
            r.round,
            r.driver,
            r.added,
            r.total,
            100.0 * r.collect_sr,
            100.0 * r.agreement,
            r.regret,
            r.random_regret,
            r.loss,
            100.0 * r.val_sr,
            100.0 * r.val_dr,
            100.0 * r.val_cr,
            100.0 * r.val_zone,
            started.elapsed().as_secs_f64()
        );
    })?;
    fs::write(&args.out, out.policy.to_json())
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!(
        "wrote {} (distilled from {}; rounds in {})",
        args.out.display(),
        teacher.name,
        dir.display()
    );
    Ok(())
}

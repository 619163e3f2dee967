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
    let cfg = config_of(&args, &teacher)?;
    let meta = crate::provenance_meta(command);
    report_and_write(&args, &teacher, &cfg, meta)
}

/// The run's settings: the flags over the defaults, for `teacher`'s setting.
pub fn config_of(args: &DistilArgs, teacher: &PolicyFile) -> Result<DistilConfig> {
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
    Ok(cfg)
}

/// Runs the distillation (its rounds under `--runs`, a line printed a round) and writes the
/// student to `--out`.
fn report_and_write(
    args: &DistilArgs,
    teacher: &PolicyFile,
    cfg: &DistilConfig,
    meta: std::collections::BTreeMap<String, String>,
) -> Result<()> {
    let dir = args.runs.join(&args.name);
    let started = std::time::Instant::now();
    let out = distil(cfg, teacher, Some(&dir), meta, &mut |r| {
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

#[cfg(test)]
mod tests {
    use skyharvest_trainer::recipes::{BrowserRecipe, RecipeConfig};
    use uav_core::config::Setting;

    use crate::cli::{Cli, Command};

    /// The browser's recipes are `trainer-cli distil` and `train` runs: the command line each
    /// one names parses to the very config the worker trains with.
    #[test]
    fn each_browser_recipe_is_the_run_its_command_line_names() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for recipe in BrowserRecipe::ALL {
            for (seed, setting) in [(1, Setting::S1), (42, Setting::S1), (7, Setting::S3)] {
                let line = recipe.command(seed, setting);
                // The command's files are named from the repository's root.
                let argv: Vec<String> = shlex::split(&line)
                    .unwrap()
                    .into_iter()
                    .map(|a| {
                        if a.starts_with("docs/") {
                            root.join(&a).display().to_string()
                        } else {
                            a
                        }
                    })
                    .collect();
                let cli = <Cli as clap::Parser>::try_parse_from(&argv).unwrap();
                let got = match cli.command {
                    Command::Distil(args) => {
                        let teacher = uav_core::qnet::PolicyFile::from_json(
                            &std::fs::read_to_string(root.join(&args.teacher)).unwrap(),
                        )
                        .unwrap();
                        assert_eq!(
                            args.teacher,
                            std::path::Path::new("static/policies")
                                .join(BrowserRecipe::ENVIRONMENT_FILE)
                        );
                        RecipeConfig::Distil(Box::new(super::config_of(&args, &teacher).unwrap()))
                    }
                    Command::Train(args) => RecipeConfig::Train(Box::new(
                        crate::commands::train::config_from_args(&args).unwrap(),
                    )),
                    _ => panic!("{line}: neither distil nor train"),
                };
                assert_eq!(got, recipe.config(seed, setting), "{line}");
            }
        }
    }
}

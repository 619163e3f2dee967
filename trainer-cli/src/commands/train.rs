//! `trainer-cli train`: flags → TrainConfig, signals → a clean checkpoint.

use anyhow::{Context, Result};
use uav_core::config::Setting;

use crate::cli::TrainArgs;
use crate::train::{self, TrainConfig};

pub fn run(args: TrainArgs) -> Result<()> {
    let command = crate::command_line();
    let cfg = if args.resume {
        let path = args.runs.join(&args.name).join("config.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let mut cfg = TrainConfig::from_json(&text)
            .with_context(|| format!("{} is not a training config", path.display()))?;
        if let Some(e) = args.episodes {
            cfg.episodes = e;
        }
        cfg
    } else {
        config_from_args(&args)?
    };

    let stop = super::interrupt_flag("checkpointing at the end of this episode")?;

    let out = train::train(&cfg, &args.runs, args.resume, stop, !args.quiet, &command)?;
    let state = if out.interrupted {
        "interrupted; resume with --resume"
    } else {
        "done"
    };
    println!(
        "{}: {} of {} episodes, {state}. {:.0} gradient steps/s, {:.0} environment steps/s. Policy: {}",
        cfg.name,
        out.episodes,
        cfg.episodes,
        out.updates_per_s,
        out.env_steps_per_s,
        out.policy.display()
    );
    Ok(())
}

/// The training config of `train`'s flags (a fresh run's; `--resume` reads the run's own).
pub fn config_from_args(a: &TrainArgs) -> Result<TrainConfig> {
    let setting: Setting = a.setting.into();
    let mut cfg = TrainConfig::new(&a.name, a.algo.into(), setting);
    cfg.seed = a.seed;
    cfg.env = super::overlay(cfg.env, a.config.as_deref())?;
    cfg.env.sensing.layout = a.layout.into();
    if let Some(b) = a.progress {
        cfg.env.reward.progress = b;
    }
    cfg.generator = a.generator.one_uav_config(setting, "train")?;
    if let Some(e) = a.episodes {
        cfg.episodes = e;
        cfg.eps_episodes = e;
    }
    if let Some(v) = a.gamma {
        cfg.gamma = v;
    }
    if let Some(v) = a.n_step {
        cfg.n_step = v;
    }
    if let Some(v) = a.lr {
        cfg.lr = v;
    }
    if let Some(v) = a.target_update {
        cfg.target_update = v;
    }
    if let Some(v) = a.batch {
        cfg.batch = v;
    }
    if let Some(v) = a.replay {
        cfg.replay = v;
    }
    if let Some(v) = a.learn_start {
        cfg.learn_start = v;
    }
    if let Some(v) = &a.epsilon {
        cfg.eps_start = v[0];
        cfg.eps_end = v[1];
        cfg.eps_episodes = v[2] as u64;
    }
    if let Some(v) = a.loss {
        cfg.loss = v;
    }
    if let Some(v) = &a.hidden {
        cfg.hidden = v.clone();
    }
    if let Some(v) = a.stats_samples {
        cfg.stats_samples = v;
    }
    if let Some(v) = a.checkpoint_every {
        cfg.checkpoint_every = v;
    }
    if let Some(v) = &a.validate {
        cfg.eval_every = v[0];
        cfg.eval_episodes = v[1];
    }
    cfg.backend = a.backend;
    if let Some(n) = a.demonstrations {
        cfg.demonstrations.episodes = n;
    }
    if let Some(v) = a.demo_share {
        cfg.demonstrations.share = v;
    }
    if let Some(v) = &a.demo_share_decay {
        anyhow::ensure!(
            v[1] >= 0.0 && v[1].fract() == 0.0,
            "--demo-share-decay: EPISODES must be a whole number >= 0, got {}",
            v[1]
        );
        cfg.demonstrations.share_end = Some(v[0]);
        cfg.demonstrations.share_episodes = v[1] as u64;
    }
    if let Some(v) = a.pretrain_steps {
        cfg.demonstrations.pretrain_steps = v;
    }
    if let Some(v) = &a.demo_margin {
        cfg.demonstrations.margin = v[0];
        cfg.demonstrations.weight = v[1];
    }
    cfg.td_both |= a.td_both;
    if let Some(v) = &a.deadline_range {
        cfg.deadline_range = Some([v[0], v[1]]);
    }
    if a.shield_mask {
        cfg.shield_mask = Some(uav_core::shield::ShieldConfig::default());
    }
    let mut cfg = super::overlay(cfg, a.train_config.as_deref())?;
    // After --train-config: the ablation's α2 = 0 and blindness win over a file's α2 (the
    // DQfD recipe's file sets α2 50).
    if a.no_collision_avoidance {
        cfg = cfg.without_collision_avoidance();
    }
    cfg.validate()?;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        train: TrainArgs,
    }

    fn config(extra: &[&str]) -> TrainConfig {
        let mut args = vec!["trainer-cli", "--name", "t"];
        args.extend_from_slice(extra);
        config_from_args(&Cli::parse_from(args).train).unwrap()
    }

    #[test]
    fn the_ablation_flag_wins_over_a_train_config_that_sets_alpha2() {
        let dir =
            std::env::temp_dir().join(format!("skyharvest-train-args-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("a2-50.json");
        std::fs::write(
            &file,
            r#"{"env": {"reward": {"alpha2": 50.0, "alpha3": 40.0}}}"#,
        )
        .unwrap();
        let path = file.to_str().unwrap();

        let plain = config(&["--train-config", path]);
        assert_eq!(plain.env.reward.alpha2, 50.0);
        assert!(plain.env.sensing.sense_others);

        let blind = config(&["--train-config", path, "--no-collision-avoidance"]);
        assert_eq!(blind.env.reward.alpha2, 0.0);
        assert!(!blind.env.sensing.sense_others);
        // The file's other fields still apply.
        assert_eq!(blind.env.reward.alpha3, 40.0);
        std::fs::remove_dir_all(&dir).ok();
    }
}

//! Turning policy flags into a policy and the environment it flies in.

use anyhow::{Context, Result};
use uav_core::EnvConfig;
use uav_core::config::Setting;
use uav_core::policy::{Baseline, Policy};
use uav_core::qnet::{PolicyFile, QPolicy};
use uav_core::shield::{GoalScores, ShieldConfig, Shielded};

use crate::cli::{PolicyArgs, PolicyName};

/// A policy ready to be cloned per episode (policies hold per-episode state).
#[derive(Clone, Debug)]
pub enum Chosen {
    /// A baseline.
    Baseline(Baseline),
    /// A learned network.
    Learned(Box<QPolicy>, Setting),
    /// A learned network behind the safety shield.
    Shielded(Box<QPolicy>, Setting, ShieldConfig),
    /// The straight-line baseline behind the safety shield.
    ShieldedStraight(ShieldConfig),
}

fn shield_config(args: &PolicyArgs) -> Result<ShieldConfig> {
    anyhow::ensure!(
        args.shield_margin.is_finite() && args.shield_margin >= 0.0,
        "--shield-margin must be a finite number >= 0, got {}",
        args.shield_margin
    );
    Ok(ShieldConfig { margin: args.shield_margin })
}

impl Chosen {
    /// Reads the policy flags (and the policy file).
    pub fn from_args(args: &PolicyArgs) -> Result<Self> {
        Ok(match args.policy {
            PolicyName::Straight if args.shield => Chosen::ShieldedStraight(shield_config(args)?),
            PolicyName::Straight => Chosen::Baseline(Baseline::Straight),
            PolicyName::Waypoints => {
                anyhow::ensure!(!args.shield, "--shield needs a policy that scores its actions: d3qn or straight, not waypoints");
                Chosen::Baseline(Baseline::Waypoints)
            }
            PolicyName::D3qn => {
                let path = args.weights.as_ref().context("--policy d3qn needs --weights FILE")?;
                let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
                let file = PolicyFile::from_json(&text).with_context(|| format!("{} is not a usable policy", path.display()))?;
                let setting = file.setting;
                let policy = Box::new(QPolicy::from_file(&file)?);
                if args.shield {
                    Chosen::Shielded(policy, setting, shield_config(args)?)
                } else {
                    Chosen::Learned(policy, setting)
                }
            }
        })
    }

    /// A fresh policy for one episode.
    pub fn build(&self) -> Box<dyn Policy + Send> {
        match self {
            Chosen::Baseline(b) => b.build(),
            Chosen::Learned(p, _) => Box::new((**p).clone()),
            Chosen::Shielded(p, _, cfg) => Box::new(Shielded::new((**p).clone(), *cfg)),
            Chosen::ShieldedStraight(cfg) => Box::new(Shielded::new(GoalScores::default(), *cfg)),
        }
    }

    /// The environment a learned policy was trained in, if any.
    pub fn env(&self) -> Option<&EnvConfig> {
        match self {
            Chosen::Baseline(_) | Chosen::ShieldedStraight(_) => None,
            Chosen::Learned(p, _) | Chosen::Shielded(p, _, _) => Some(p.env()),
        }
    }

    /// A learned policy's setting, if any.
    pub fn setting(&self) -> Option<Setting> {
        match self {
            Chosen::Baseline(_) | Chosen::ShieldedStraight(_) => None,
            Chosen::Learned(_, s) | Chosen::Shielded(_, s, _) => Some(*s),
        }
    }

    /// The policy's name for reports.
    pub fn name(&self) -> String {
        self.build().name().to_string()
    }
}

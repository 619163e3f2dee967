//! Turning policy flags into a [`PolicyChoice`].

use std::sync::Arc;

use anyhow::{Context, Result};
use uav_core::policy::{PolicyChoice, PolicyKind};
use uav_core::qnet::PolicyFile;
use uav_core::shield::ShieldConfig;

use crate::cli::{PolicyArgs, PolicyName};

fn shield_config(args: &PolicyArgs) -> Result<ShieldConfig> {
    let cfg = ShieldConfig {
        margin: args.shield_margin,
    };
    cfg.validate()
        .map_err(|e| anyhow::anyhow!("--shield-{e}"))?;
    Ok(cfg)
}

/// Reads a policy file.
pub fn read_policy_file(path: &std::path::Path) -> Result<PolicyFile> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    PolicyFile::from_json(&text)
        .with_context(|| format!("{} is not a usable policy", path.display()))
}

/// Reads the policy flags (and the policy file).
pub fn choose(args: &PolicyArgs) -> Result<PolicyChoice> {
    let plain = match args.policy {
        PolicyName::Straight => PolicyChoice::plain(PolicyKind::Straight),
        PolicyName::Waypoints => PolicyChoice::plain(PolicyKind::Waypoints),
        // The planner always flies behind the shield (--shield-margin still sets its margin).
        PolicyName::Planner => return Ok(PolicyChoice::planner().shielded(shield_config(args)?)?),
        PolicyName::D3qn => {
            let path = args
                .weights
                .as_ref()
                .context("--policy d3qn needs --weights FILE")?;
            let file = read_policy_file(path)?;
            let id = path
                .file_stem()
                .map_or_else(|| file.name.clone(), |s| s.to_string_lossy().into_owned());
            PolicyChoice::learned(id, Arc::new(file))
                .with_context(|| format!("{} is not a usable policy", path.display()))?
        }
    };
    Ok(if args.shield {
        plain.shielded(shield_config(args)?)?
    } else {
        plain
    })
}

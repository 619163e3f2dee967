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

/// The id of the policy in a file: its stem (`static/policies/d3qn-s1-distilled.json` is
/// `d3qn-s1-distilled`), or its folder's name for a run's `NAME/policy.json`
/// (`docs/training/d3qn-s1/policy.json` is `d3qn-s1`).
pub fn policy_id(path: &std::path::Path) -> Option<String> {
    let stem = path.file_stem()?.to_string_lossy().into_owned();
    if stem == "policy"
        && let Some(dir) = path.parent().and_then(|d| d.file_name())
    {
        return Some(dir.to_string_lossy().into_owned());
    }
    Some(stem)
}

/// Reads the policy flags (and the policy file).
pub fn choose(args: &PolicyArgs) -> Result<PolicyChoice> {
    let plain = match args.policy {
        PolicyName::Straight => PolicyChoice::plain(PolicyKind::Straight),
        PolicyName::Waypoints => PolicyChoice::plain(PolicyKind::Waypoints),
        // The planner always flies behind the shield (--shield-margin still sets its margin).
        PolicyName::Planner => return Ok(PolicyChoice::planner().shielded(shield_config(args)?)?),
        PolicyName::PlannerHover => {
            return Ok(PolicyChoice::planner_hover().shielded(shield_config(args)?)?);
        }
        PolicyName::PlannerTeam => {
            return Ok(PolicyChoice::team_planner().shielded(shield_config(args)?)?);
        }
        PolicyName::D3qn => {
            let path = args
                .weights
                .as_ref()
                .context("--policy d3qn needs --weights FILE")?;
            let file = read_policy_file(path)?;
            let id = policy_id(path).unwrap_or_else(|| file.name.clone());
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

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::policy_id;

    #[test]
    fn a_policy_is_named_by_its_file_or_its_run_folder() {
        let id = |p: &str| policy_id(Path::new(p));
        assert_eq!(
            id("static/policies/d3qn-s1-distilled.json").as_deref(),
            Some("d3qn-s1-distilled")
        );
        assert_eq!(
            id("docs/training/d3qn-s1/policy.json").as_deref(),
            Some("d3qn-s1")
        );
        assert_eq!(id("policy.json").as_deref(), Some("policy"));
        assert_eq!(
            id("runs/x/policy-best.json").as_deref(),
            Some("policy-best")
        );
    }
}

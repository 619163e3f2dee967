//! `trainer-cli tables`: the paper's quantitative results (section IV) recomputed with the
//! shipped policies, each cell beside the paper's value, each rate with its 95 % Wilson
//! interval; the Fig. 9 curve; the trajectory figures; and `RESULTS.md` putting them together.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use uav_core::config::{GeneratorConfig, OthersConfig, Range};
use uav_core::digest::Digest;
use uav_core::metrics::{Summary, TeamSummary};
use uav_core::observation::SensingNoise;
use uav_core::policy::{Policy, PolicyChoice};
use uav_core::rng::derive_seed;

use crate::evaluate::{Source, summary, team_summary};

mod baselines;
mod beyond;
mod figures;
mod mission_time;
mod paper_tables;
mod teams;

/// The policies the tables name as lists: Table VI's three blocks (the paper's seven's
/// algorithms, the paper's recipe at its 10 000 episodes, the shipped recipe), the S3 policies
/// beyond the paper (Tables IV and V) and the ablation at the shipped recipe (the baselines).
pub use baselines::NOCA_RECIPE;
pub use paper_tables::{
    PAPER_ALGORITHMS, PAPER_LENGTH_ALGORITHMS, RECIPE_ALGORITHMS, S3_BEYOND_PAPER,
};

/// The tables, by name (`--only`).
pub const TABLES: [&str; 11] = [
    "by-nodes",
    "by-data",
    "by-others",
    "noise",
    "algorithms",
    "baselines",
    "shield",
    "worlds",
    "mission-time",
    "teams",
    "figures",
];

/// The policies the tables fly, each found once and loaded once.
pub struct Policies {
    dirs: Vec<PathBuf>,
    loaded: std::collections::BTreeMap<String, Option<PolicyChoice>>,
}

impl Policies {
    /// Policies from `dirs`, searched in order: the app's lineup (`static/policies/NAME.json`)
    /// and every other kept run (`docs/training/NAME/policy.json`).
    pub fn new(dirs: &[PathBuf]) -> Self {
        Self {
            dirs: dirs.to_vec(),
            loaded: Default::default(),
        }
    }

    /// Where the policy `name` is: the first of `DIR/NAME.json` and `DIR/NAME/policy.json`
    /// over the folders in order.
    pub fn find(&self, name: &str) -> Option<PathBuf> {
        self.dirs.iter().find_map(|dir| {
            [
                dir.join(format!("{name}.json")),
                dir.join(name).join("policy.json"),
            ]
            .into_iter()
            .find(|p| p.is_file())
        })
    }

    fn get(&mut self, name: &str) -> Result<Option<PolicyChoice>> {
        if !self.loaded.contains_key(name) {
            let p = match self.find(name) {
                Some(path) => {
                    let file = crate::policies::read_policy_file(&path)?;
                    Some(PolicyChoice::learned(name, std::sync::Arc::new(file))?)
                }
                None => None,
            };
            self.loaded.insert(name.to_string(), p);
        }
        Ok(self.loaded[name].clone())
    }
}

/// Options of a tables run.
pub struct Options {
    /// Episodes per cell.
    pub episodes: u64,
    /// Seed of the scenarios (cell k uses a stream derived from it).
    pub seed: u64,
    /// Output folder.
    pub out: PathBuf,
    /// Tables to compute (all when empty).
    pub only: Vec<String>,
}

struct Runner<'a> {
    opts: &'a Options,
    policies: Policies,
    bar: ProgressBar,
}

/// A generator of the paper's randomisation with a deadline and ranges.
fn generator(
    deadline: f64,
    nodes: (u32, u32),
    data: (f64, f64),
    others: (u32, u32),
) -> GeneratorConfig {
    GeneratorConfig {
        deadline_s: deadline,
        nodes: Range::new(nodes.0, nodes.1),
        data: Range::new(data.0, data.1),
        others: Range::new(others.0, others.1),
        ..GeneratorConfig::default()
    }
}

/// The two planners as the tables' rows name them: the policy, its label and its CSV key.
fn planners() -> [(PolicyChoice, &'static str, &'static str); 2] {
    [
        (
            PolicyChoice::planner(),
            "Data-aware planner + shield (beyond the paper, no learning)",
            "planner",
        ),
        (
            PolicyChoice::planner_hover(),
            "Hovering planner + shield (beyond the paper, no learning)",
            "planner-hover",
        ),
    ]
}

/// The seed of a cell's sensing noise: `base` mixed with the FNV-1a digest of the cell's
/// definition (the policy's id, the generator, the noise and the world of other UAVs).
fn cell_seed(
    base: u64,
    id: &str,
    g: &GeneratorConfig,
    noise: SensingNoise,
    others: &OthersConfig,
) -> u64 {
    let mut key = Digest::default();
    // A team of one, the default, leaves the generator's part of the key as it was before
    // teams existed, so that the noise of every earlier cell stays what it was.
    let generator = format!("{g:?}").replace(", team: Range { min: 1, max: 1 }", "");
    key.bytes(format!("{id}|{generator}|{noise:?}|{others:?}").as_bytes());
    derive_seed(base, key.value())
}

impl Runner<'_> {
    /// One cell: `flier` on `episodes` scenarios of `g`, with optional sensing noise.
    fn cell(
        &mut self,
        flier: &PolicyChoice,
        g: &GeneratorConfig,
        noise: SensingNoise,
    ) -> Result<Summary> {
        self.cell_in(flier, g, noise, &OthersConfig::default())
    }

    /// One cell in the world of `others`.
    fn cell_in(
        &mut self,
        flier: &PolicyChoice,
        g: &GeneratorConfig,
        noise: SensingNoise,
        others: &OthersConfig,
    ) -> Result<Summary> {
        // The sensing noise's generator is seeded from what the cell is, not from how many
        // cells ran before it: adding a table changes no other table.
        let seed = cell_seed(self.opts.seed, &flier.id(), g, noise, others);
        let source = Source::Random {
            generator: g,
            seed: self.opts.seed,
            episodes: self.opts.episodes,
        };
        let env = flier.env(None, others);
        let make = |i: u64| -> Box<dyn Policy + Send> {
            flier.build_with_noise(noise, derive_seed(seed, i))
        };
        summary(&source, &env, &make, &|n| self.bar.inc(n))
    }

    /// One cell of team missions: `flier` (one copy per member) on `episodes` scenarios of
    /// `g`, without sensing noise, in the default world.
    fn team_cell(
        &mut self,
        flier: &PolicyChoice,
        g: &GeneratorConfig,
        episodes: u64,
    ) -> Result<(Summary, TeamSummary)> {
        let source = Source::Random {
            generator: g,
            seed: self.opts.seed,
            episodes,
        };
        let env = flier.env(None, &OthersConfig::default());
        team_summary(&source, &env, &|_| flier.build(), &|n| self.bar.inc(n))
    }

    fn learned(&mut self, name: &str) -> Result<Option<PolicyChoice>> {
        self.policies.get(name)
    }
}

/// Runs the tables; returns the Markdown of RESULTS.md's generated part.
pub fn run(opts: &Options, policy_dirs: &[PathBuf], bar: ProgressBar) -> Result<String> {
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("cannot create {}", opts.out.display()))?;
    let want = |name: &str| opts.only.is_empty() || opts.only.iter().any(|o| o == name);
    let mut r = Runner {
        opts,
        policies: Policies::new(policy_dirs),
        bar,
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Every cell: {} random missions of the paper's randomisation (N in [5,10], D in [1,3], J in [2,10] unless the row fixes one), seed {}; \"ours [95 % Wilson interval] (paper)\", rates in %.\n",
        opts.episodes, opts.seed
    );

    if want("by-nodes") {
        md += &paper_tables::by_nodes(&mut r)?;
    }

    if want("by-data") {
        md += &paper_tables::by_data(&mut r)?;
    }

    if want("by-others") {
        md += &paper_tables::by_others(&mut r)?;
    }

    if want("noise") {
        md += &paper_tables::noise(&mut r)?;
    }

    if want("algorithms") {
        md += &paper_tables::algorithms(&mut r)?;
    }

    if want("baselines") {
        md += &baselines::baselines(&mut r)?;
    }

    if want("shield") {
        md += &beyond::shield(&mut r)?;
    }

    if want("worlds") {
        md += &beyond::worlds(&mut r)?;
    }

    if want("mission-time") {
        md += &mission_time::mission_time(&mut r)?;
    }

    if want("teams") {
        md += &teams::teams(&mut r)?;
    }

    if want("figures") {
        md += &figures::figures(&mut r)?;
    }
    r.bar.finish_and_clear();
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;
    use uav_core::config::OthersPreset;

    #[test]
    fn a_cells_noise_seed_depends_on_the_cell_alone() {
        let g = generator(200.0, (5, 10), (1.0, 3.0), (20, 20));
        let others = OthersConfig::default();
        let noise = SensingNoise {
            position: 3.0,
            velocity: 0.0,
        };
        let seed = |id: &str, g: &GeneratorConfig, n: SensingNoise, o: &OthersConfig| {
            cell_seed(2, id, g, n, o)
        };
        let base = seed("d3qn-s3", &g, noise, &others);
        assert_eq!(base, seed("d3qn-s3", &g, noise, &others), "a pure function");
        assert_ne!(base, seed("d3qn-s2", &g, noise, &others));
        assert_ne!(
            base,
            seed(
                "d3qn-s3",
                &generator(100.0, (5, 10), (1.0, 3.0), (20, 20)),
                noise,
                &others
            )
        );
        let velocities = SensingNoise {
            position: 0.0,
            velocity: 3.0,
        };
        assert_ne!(base, seed("d3qn-s3", &g, velocities, &others));
        assert_ne!(
            base,
            seed("d3qn-s3", &g, noise, &OthersPreset::NonCooperative.config())
        );
        assert_ne!(
            base,
            cell_seed(3, "d3qn-s3", &g, noise, &others),
            "the test seed matters"
        );
        // The seed recorded before teams existed (the published Table V's noise).
        assert_eq!(base, 0x39ab_3d70_fd49_645d, "{base:#x}");
        let team = GeneratorConfig {
            team: Range::new(2, 2),
            ..g.clone()
        };
        assert_ne!(
            base,
            seed("d3qn-s3", &team, noise, &others),
            "a team is another cell"
        );
    }
}

//! `trainer-cli tables`: the paper's quantitative results (section IV) recomputed with the
//! shipped policies, each cell beside the paper's value, each rate with its 95 % Wilson
//! interval; the Fig. 9 curve; the trajectory figures; and `RESULTS.md` putting them together.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use plotters::prelude::*;
use uav_core::config::{GeneratorConfig, OthersConfig, OthersPreset, Range, Setting};
use uav_core::metrics::Summary;
use uav_core::observation::SensingNoise;
use uav_core::policy::{Policy, PolicyChoice, PolicyKind};
use uav_core::rng::{derive_seed, stream};
use uav_core::scenario::generate;
use uav_core::shield::ShieldConfig;
use uav_core::trajectory::simulate;

use crate::evaluate::{Source, summary};
use crate::paper;

/// The tables, by name (`--only`).
pub const TABLES: [&str; 9] = [
    "by-nodes",
    "by-data",
    "by-others",
    "noise",
    "algorithms",
    "baselines",
    "shield",
    "worlds",
    "figures",
];

/// The shipped policies, loaded once.
pub struct Policies {
    dir: PathBuf,
    loaded: std::collections::BTreeMap<String, Option<PolicyChoice>>,
}

impl Policies {
    /// Policies from `dir` (files `NAME.json`).
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            loaded: Default::default(),
        }
    }

    fn get(&mut self, name: &str) -> Result<Option<PolicyChoice>> {
        if !self.loaded.contains_key(name) {
            let path = self.dir.join(format!("{name}.json"));
            let p = if path.exists() {
                let file = crate::policies::read_policy_file(&path)?;
                Some(PolicyChoice::learned(name, std::sync::Arc::new(file))?)
            } else {
                None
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
    cells: u64,
}

fn pct(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else {
        format!("{:.1}", 100.0 * x)
    }
}

fn ci(s: &Summary, which: &str) -> String {
    let (lo, hi) = if which == "sr" { s.sr_ci } else { s.cr_ci };
    format!("[{:.1}, {:.1}]", 100.0 * lo, 100.0 * hi)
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
        self.cells += 1;
        let seed = derive_seed(self.opts.seed, self.cells);
        let source = Source::Random {
            generator: g,
            seed: self.opts.seed,
            episodes: self.opts.episodes,
        };
        let env = flier.env(None, others);
        let make = |i: u64| -> Box<dyn Policy + Send> {
            flier.build_with_noise(noise, derive_seed(seed, i))
        };
        summary(&source, &env, &make, &self.bar)
    }

    fn learned(&mut self, name: &str) -> Result<Option<PolicyChoice>> {
        self.policies.get(name)
    }
}

fn missing(name: &str) -> String {
    format!("*Policy `{name}` is not in the policies folder: not evaluated.*\n\n")
}

/// Writes a table as Markdown (returned) and CSV (`out/NAME.csv`).
fn emit(
    out: &Path,
    name: &str,
    header: &[String],
    rows: &[Vec<String>],
    csv_rows: &[Vec<String>],
    csv_header: &[&str],
) -> Result<String> {
    let mut md = String::new();
    let _ = writeln!(md, "| {} |", header.join(" | "));
    let _ = writeln!(
        md,
        "|{}|",
        header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for r in rows {
        let _ = writeln!(md, "| {} |", r.join(" | "));
    }
    let mut csv = csv_header.join(",") + "\n";
    for r in csv_rows {
        csv += &(r.join(",") + "\n");
    }
    std::fs::write(out.join(format!("{name}.csv")), csv)?;
    std::fs::write(out.join(format!("{name}.md")), &md)?;
    Ok(md)
}

fn csv_row(table: &str, row: &str, s: &Summary, paper_sr: f64, paper_cr: f64) -> Vec<String> {
    vec![
        table.into(),
        row.into(),
        s.episodes.to_string(),
        format!("{:.4}", s.sr),
        format!("{:.4}", s.sr_ci.0),
        format!("{:.4}", s.sr_ci.1),
        format!("{:.4}", s.dr),
        format!("{:.4}", s.dsr),
        format!("{:.4}", s.cr),
        format!("{:.4}", s.cr_ci.0),
        format!("{:.4}", s.cr_ci.1),
        format!("{:.3}", s.mission_time_s),
        format!("{paper_sr}"),
        format!("{paper_cr}"),
    ]
}

const CSV_HEADER: [&str; 14] = [
    "table",
    "row",
    "episodes",
    "sr",
    "sr_lo",
    "sr_hi",
    "dr",
    "dsr",
    "cr",
    "cr_lo",
    "cr_hi",
    "mission_time_s",
    "paper_sr_pct",
    "paper_cr_pct",
];

/// Runs the tables; returns the Markdown of RESULTS.md's generated part.
pub fn run(opts: &Options, policies_dir: &Path, bar: ProgressBar) -> Result<String> {
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("cannot create {}", opts.out.display()))?;
    let want = |name: &str| opts.only.is_empty() || opts.only.iter().any(|o| o == name);
    let mut r = Runner {
        opts,
        policies: Policies::new(policies_dir),
        bar,
        cells: 0,
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Every cell: {} random missions of the paper's randomisation (N in [5,10], D in [1,3], J in [2,10] unless the row fixes one), seed {}; \"ours [95 % Wilson interval] (paper)\", rates in %.\n",
        opts.episodes, opts.seed
    );

    if want("by-nodes") {
        let _ = writeln!(
            md,
            "## SR, DR, DSR and CR by number of nodes (paper Table II; d3qn-s1)\n"
        );
        match r.learned("d3qn-s1")? {
            None => md += &missing("d3qn-s1"),
            Some(f) => {
                let mut header = vec!["".to_string()];
                header.extend(paper::by_nodes::N.iter().map(|n| format!("N = {n}")));
                let mut rows: Vec<Vec<String>> =
                    ["SR (T_t = 100 s)", "DR", "DSR", "CR", "SR (T_t = 200 s)"]
                        .iter()
                        .map(|s| vec![s.to_string()])
                        .collect();
                let mut csv = Vec::new();
                for (k, &n) in paper::by_nodes::N.iter().enumerate() {
                    let s100 = r.cell(
                        &f,
                        &generator(100.0, (n, n), (1.0, 3.0), (2, 10)),
                        SensingNoise::default(),
                    )?;
                    let s200 = r.cell(
                        &f,
                        &generator(200.0, (n, n), (1.0, 3.0), (2, 10)),
                        SensingNoise::default(),
                    )?;
                    rows[0].push(format!(
                        "{} {} ({})",
                        pct(s100.sr),
                        ci(&s100, "sr"),
                        paper::by_nodes::SR_100[k]
                    ));
                    rows[1].push(format!("{} ({})", pct(s100.dr), paper::by_nodes::DR[k]));
                    rows[2].push(format!("{} ({})", pct(s100.dsr), paper::by_nodes::DSR[k]));
                    rows[3].push(format!(
                        "{} {} ({})",
                        pct(s100.cr),
                        ci(&s100, "cr"),
                        paper::by_nodes::CR[k]
                    ));
                    rows[4].push(format!(
                        "{} {} ({})",
                        pct(s200.sr),
                        ci(&s200, "sr"),
                        paper::by_nodes::SR_200[k]
                    ));
                    csv.push(csv_row(
                        "by-nodes",
                        &format!("N={n} T_t=100"),
                        &s100,
                        paper::by_nodes::SR_100[k],
                        paper::by_nodes::CR[k],
                    ));
                    csv.push(csv_row(
                        "by-nodes",
                        &format!("N={n} T_t=200"),
                        &s200,
                        paper::by_nodes::SR_200[k],
                        f64::NAN,
                    ));
                }
                md += &emit(&opts.out, "by-nodes", &header, &rows, &csv, &CSV_HEADER)?;
                md += "\n";
            }
        }
    }

    if want("by-data") {
        let _ = writeln!(
            md,
            "## By data per node D^L_0 (paper Table III; d3qn-s1, T_t = 100 s)\n"
        );
        match r.learned("d3qn-s1")? {
            None => md += &missing("d3qn-s1"),
            Some(f) => {
                let header: Vec<String> = std::iter::once(String::new())
                    .chain(paper::by_data::D.iter().map(|d| format!("D = {d}")))
                    .collect();
                let mut rows: Vec<Vec<String>> = ["SR", "DR", "DSR", "CR"]
                    .iter()
                    .map(|s| vec![s.to_string()])
                    .collect();
                let mut csv = Vec::new();
                for (k, &d) in paper::by_data::D.iter().enumerate() {
                    let s = r.cell(
                        &f,
                        &generator(100.0, (5, 10), (d, d), (2, 10)),
                        SensingNoise::default(),
                    )?;
                    rows[0].push(format!(
                        "{} {} ({})",
                        pct(s.sr),
                        ci(&s, "sr"),
                        paper::by_data::SR[k]
                    ));
                    rows[1].push(format!("{} ({})", pct(s.dr), paper::by_data::DR[k]));
                    rows[2].push(format!("{} ({})", pct(s.dsr), paper::by_data::DSR[k]));
                    rows[3].push(format!(
                        "{} {} ({})",
                        pct(s.cr),
                        ci(&s, "cr"),
                        paper::by_data::CR[k]
                    ));
                    csv.push(csv_row(
                        "by-data",
                        &format!("D={d}"),
                        &s,
                        paper::by_data::SR[k],
                        paper::by_data::CR[k],
                    ));
                }
                md += &emit(&opts.out, "by-data", &header, &rows, &csv, &CSV_HEADER)?;
                md += "\n";
            }
        }
    }

    if want("by-others") {
        let _ = writeln!(
            md,
            "## By number of other UAVs J, settings S1, S2, S3 (paper Table IV; d3qn-s1/s2/s3 at their deadlines)\n"
        );
        let mut header = vec!["".to_string(), "".to_string()];
        header.extend(paper::by_others::J.iter().map(|j| format!("J = {j}")));
        let mut rows = Vec::new();
        let mut csv = Vec::new();
        for (si, setting) in Setting::ALL.iter().enumerate() {
            let name = format!("d3qn-{setting}");
            let Some(f) = r.learned(&name)? else {
                md += &missing(&name);
                continue;
            };
            let mut cr = vec![setting.to_string().to_uppercase(), "CR".to_string()];
            let mut sr = vec!["".to_string(), "SR".to_string()];
            let mut dr = vec!["".to_string(), "DR".to_string()];
            for (k, &j) in paper::by_others::J.iter().enumerate() {
                let s = r.cell(
                    &f,
                    &generator(setting.deadline_s(), (5, 10), (1.0, 3.0), (j, j)),
                    SensingNoise::default(),
                )?;
                cr.push(format!(
                    "{} {} ({})",
                    pct(s.cr),
                    ci(&s, "cr"),
                    paper::by_others::CR[si][k]
                ));
                sr.push(format!(
                    "{} {} ({})",
                    pct(s.sr),
                    ci(&s, "sr"),
                    paper::by_others::SR[si][k]
                ));
                dr.push(format!("{} ({})", pct(s.dr), paper::by_others::DR[si][k]));
                csv.push(csv_row(
                    "by-others",
                    &format!("{setting} J={j}"),
                    &s,
                    paper::by_others::SR[si][k],
                    paper::by_others::CR[si][k],
                ));
            }
            rows.extend([cr, sr, dr]);
        }
        if !rows.is_empty() {
            md += &emit(&opts.out, "by-others", &header, &rows, &csv, &CSV_HEADER)?;
            md += "\n";
        }
    }

    if want("noise") {
        let _ = writeln!(
            md,
            "## CR with noisy observations, J = 20 (paper Table V; d3qn-s3, T_t = 200 s)\n"
        );
        match r.learned("d3qn-s3")? {
            None => md += &missing("d3qn-s3"),
            Some(f) => {
                let g = generator(200.0, (5, 10), (1.0, 3.0), (20, 20));
                let clean = r.cell(&f, &g, SensingNoise::default())?;
                let mut header = vec!["noise on".to_string()];
                header.extend(paper::noise::U.iter().map(|u| format!("u = {u}")));
                let mut rows = Vec::new();
                let mut csv = vec![csv_row(
                    "noise",
                    "none",
                    &clean,
                    f64::NAN,
                    paper::noise::CLEAN,
                )];
                for (label, paper_row, pos, vel) in [
                    ("positions", paper::noise::POSITION, true, false),
                    ("velocities", paper::noise::VELOCITY, false, true),
                    ("both", paper::noise::BOTH, true, true),
                ] {
                    let mut row = vec![label.to_string()];
                    for (k, &u) in paper::noise::U.iter().enumerate() {
                        let noise = SensingNoise {
                            position: if pos { u } else { 0.0 },
                            velocity: if vel { u } else { 0.0 },
                        };
                        let s = r.cell(&f, &g, noise)?;
                        row.push(format!("{} {} ({})", pct(s.cr), ci(&s, "cr"), paper_row[k]));
                        csv.push(csv_row(
                            "noise",
                            &format!("{label} u={u}"),
                            &s,
                            f64::NAN,
                            paper_row[k],
                        ));
                    }
                    rows.push(row);
                }
                rows.push(vec![
                    "none".into(),
                    format!(
                        "{} {} ({})",
                        pct(clean.cr),
                        ci(&clean, "cr"),
                        paper::noise::CLEAN
                    ),
                    "".into(),
                    "".into(),
                ]);
                md += &emit(&opts.out, "noise", &header, &rows, &csv, &CSV_HEADER)?;
                md += "\n";
            }
        }
    }

    if want("algorithms") {
        let _ = writeln!(
            md,
            "## Algorithms in setting S1 (paper Table VI; T_t = 100 s)\n"
        );
        let header: Vec<String> = ["", "SR", "DR", "DSR", "CR"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let mut rows = Vec::new();
        let mut csv = Vec::new();
        for (k, (name, label)) in ["d3qn-s1", "dueling-s1", "ddqn-s1", "dqn-s1"]
            .iter()
            .zip(paper::algorithms::NAMES)
            .enumerate()
        {
            let Some(f) = r.learned(name)? else {
                md += &missing(name);
                continue;
            };
            let s = r.cell(
                &f,
                &generator(100.0, (5, 10), (1.0, 3.0), (2, 10)),
                SensingNoise::default(),
            )?;
            rows.push(vec![
                label.to_string(),
                format!(
                    "{} {} ({})",
                    pct(s.sr),
                    ci(&s, "sr"),
                    paper::algorithms::SR[k]
                ),
                format!("{} ({})", pct(s.dr), paper::algorithms::DR[k]),
                format!("{} ({})", pct(s.dsr), paper::algorithms::DSR[k]),
                format!(
                    "{} {} ({})",
                    pct(s.cr),
                    ci(&s, "cr"),
                    paper::algorithms::CR[k]
                ),
            ]);
            csv.push(csv_row(
                "algorithms",
                label,
                &s,
                paper::algorithms::SR[k],
                paper::algorithms::CR[k],
            ));
        }
        // Beyond the paper: the classical planner (no learning) every learned policy must beat.
        let s = r.cell(
            &PolicyChoice::planner(),
            &generator(100.0, (5, 10), (1.0, 3.0), (2, 10)),
            SensingNoise::default(),
        )?;
        rows.push(vec![
            "Planner + shield (beyond the paper, no learning)".into(),
            format!("{} {}", pct(s.sr), ci(&s, "sr")),
            pct(s.dr),
            pct(s.dsr),
            format!("{} {}", pct(s.cr), ci(&s, "cr")),
        ]);
        csv.push(csv_row("algorithms", "planner", &s, f64::NAN, f64::NAN));
        if !rows.is_empty() {
            md += &emit(&opts.out, "algorithms", &header, &rows, &csv, &CSV_HEADER)?;
            md += "\n";
        }
    }

    if want("baselines") {
        md += &baselines(&mut r)?;
    }

    if want("shield") {
        md += &shield(&mut r)?;
    }

    if want("worlds") {
        md += &worlds(&mut r)?;
    }

    if want("figures") {
        md += &figures(&mut r)?;
    }
    r.bar.finish_and_clear();
    Ok(md)
}

/// Beyond the paper: every shipped policy with and without the safety shield.
fn shield(r: &mut Runner) -> Result<String> {
    let mut md = String::from(
        "## The safety shield (beyond the paper)\n\nEach policy at its own deadline, J in [2,10] and J = 20, as trained (plain) and behind `uav_core::shield` (margin 2: actions that would come within 2 of a sensed UAV over the next step, or enter a zone, are dropped before the argmax).\n\n",
    );
    let header: Vec<String> = [
        "policy",
        "J",
        "SR plain",
        "SR shielded",
        "CR plain",
        "CR shielded",
        "zone plain",
        "zone shielded",
        "DR shielded",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // (label, CSV key, plain, shielded, deadline): each shipped policy at its own deadline, then
    // what the shield alone achieves: the straight-line baseline behind it (no learning).
    let mut pairs = Vec::new();
    for name in [
        "d3qn-s1",
        "d3qn-s1-long",
        "d3qn-s2",
        "d3qn-s3",
        "dueling-s1",
        "ddqn-s1",
        "dqn-s1",
        "d3qn-noca-s1",
    ] {
        match r.policies.get(name)? {
            Some(p) => {
                let deadline = p.setting().unwrap_or(Setting::S1).deadline_s();
                pairs.push((
                    name,
                    name,
                    p.clone(),
                    p.shielded(ShieldConfig::default())?,
                    deadline,
                ));
            }
            None => md += &missing(name),
        }
    }
    let straight = PolicyChoice::plain(PolicyKind::Straight);
    pairs.push((
        "straight (no learning)",
        "straight",
        straight.clone(),
        straight.shielded(ShieldConfig::default())?,
        Setting::S1.deadline_s(),
    ));
    let planner = PolicyChoice::planner();
    pairs.push((
        "planner (no learning)",
        "planner",
        planner.clone().unshielded(),
        planner,
        Setting::S1.deadline_s(),
    ));
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    for (label, key, plain_flier, shielded_flier, deadline) in &pairs {
        for j in [(2, 10), (20, 20)] {
            let g = generator(*deadline, (5, 10), (1.0, 3.0), j);
            let plain = r.cell(plain_flier, &g, SensingNoise::default())?;
            let shielded = r.cell(shielded_flier, &g, SensingNoise::default())?;
            let jl = if j.0 == j.1 {
                j.0.to_string()
            } else {
                format!("{}-{}", j.0, j.1)
            };
            rows.push(vec![
                label.to_string(),
                jl.clone(),
                pct(plain.sr),
                format!("{} {}", pct(shielded.sr), ci(&shielded, "sr")),
                pct(plain.cr),
                format!("{} {}", pct(shielded.cr), ci(&shielded, "cr")),
                pct(plain.zone_rate),
                pct(shielded.zone_rate),
                pct(shielded.dr),
            ]);
            csv.push(csv_row(
                "shield",
                &format!("{key} J={jl} plain"),
                &plain,
                f64::NAN,
                f64::NAN,
            ));
            csv.push(csv_row(
                "shield",
                &format!("{key} J={jl} shielded"),
                &shielded,
                f64::NAN,
                f64::NAN,
            ));
        }
    }
    if !rows.is_empty() {
        md += &emit(&r.opts.out, "shield", &header, &rows, &csv, &CSV_HEADER)?;
        md += "\n";
    }
    Ok(md)
}

/// Beyond the paper: the baselines, the planner and d3qn-s1 in both worlds of other UAVs (the
/// calibrated default and the `non-cooperative` worst case), by J.
fn worlds(r: &mut Runner) -> Result<String> {
    let mut md = String::from(
        "## The two worlds of other UAVs (beyond the paper)\n\nEach policy at T_t = 100 s in the calibrated world (the default: the other UAVs run ORCA at 5 Hz with a 0.175 margin, docs/CALIBRATION.md) and in the `non-cooperative` preset (one ORCA update per step on the typical UAV's previous velocity, no margin: the world before calibration, the worst case).\n\n",
    );
    let mut fliers = vec![
        PolicyChoice::plain(PolicyKind::Waypoints),
        PolicyChoice::plain(PolicyKind::Straight),
        PolicyChoice::planner(),
    ];
    match r.learned("d3qn-s1")? {
        Some(p) => {
            fliers.push(p.clone());
            fliers.push(p.shielded(ShieldConfig::default())?);
        }
        None => md += &missing("d3qn-s1"),
    }
    let header: Vec<String> = [
        "policy",
        "J",
        "world",
        "SR",
        "DR",
        "CR",
        "zone entries",
        "timeouts",
        "mission time (s)",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    for flier in &fliers {
        for j in [(0, 0), (2, 10), (20, 20)] {
            let jl = if j.0 == j.1 {
                j.0.to_string()
            } else {
                format!("{}-{}", j.0, j.1)
            };
            for preset in OthersPreset::ALL {
                let g = generator(100.0, (5, 10), (1.0, 3.0), j);
                let s = r.cell_in(flier, &g, SensingNoise::default(), &preset.config())?;
                rows.push(vec![
                    flier.label(),
                    jl.clone(),
                    preset.name().to_string(),
                    format!("{} {}", pct(s.sr), ci(&s, "sr")),
                    pct(s.dr),
                    format!("{} {}", pct(s.cr), ci(&s, "cr")),
                    pct(s.zone_rate),
                    pct(s.timeout_rate),
                    format!("{:.2}", s.mission_time_s),
                ]);
                csv.push(csv_row(
                    "worlds",
                    &format!("{} J={jl} {}", flier.id(), preset.name()),
                    &s,
                    f64::NAN,
                    f64::NAN,
                ));
            }
        }
    }
    md += &emit(&r.opts.out, "worlds", &header, &rows, &csv, &CSV_HEADER)?;
    md += "\n";
    Ok(md)
}

fn baselines(r: &mut Runner) -> Result<String> {
    let mut md = String::from("## Baselines (paper IV-F and Fig. 9)\n\n");
    let waypoints = PolicyChoice::plain(PolicyKind::Waypoints);
    let d3qn = r.learned("d3qn-s1")?;
    let noca = r.learned("d3qn-noca-s1")?;
    // Mission time with no other UAVs, both at S1's T_t = 100 s: the deadline d3qn-s1 was
    // trained with (a learned policy sees the time left, so a longer deadline lies outside its
    // training); our waypoint baseline needs about 65 s, well within it.
    let g0 = generator(100.0, (5, 10), (1.0, 3.0), (0, 0));
    let w0 = r.cell(&waypoints, &g0, SensingNoise::default())?;
    let mut rows = vec![vec![
        "nodes as waypoints".to_string(),
        format!(
            "{:.2} ({})",
            w0.mission_time_s,
            paper::baselines::MISSION_TIME_J0.0
        ),
        "".into(),
    ]];
    let mut csv = vec![csv_row(
        "baselines",
        "waypoints J=0",
        &w0,
        f64::NAN,
        f64::NAN,
    )];
    let g20 = generator(100.0, (5, 10), (1.0, 3.0), (20, 20));
    let w20 = r.cell(&waypoints, &g20, SensingNoise::default())?;
    rows[0][2] = format!(
        "{} {} ({})",
        pct(w20.cr),
        ci(&w20, "cr"),
        paper::baselines::CR_J20.0
    );
    csv.push(csv_row(
        "baselines",
        "waypoints J=20",
        &w20,
        f64::NAN,
        paper::baselines::CR_J20.0,
    ));
    if let Some(f) = &noca {
        let s = r.cell(f, &g20, SensingNoise::default())?;
        rows.push(vec![
            "D3QN without collision avoidance".into(),
            "".into(),
            format!(
                "{} {} ({})",
                pct(s.cr),
                ci(&s, "cr"),
                paper::baselines::CR_J20.1
            ),
        ]);
        csv.push(csv_row(
            "baselines",
            "noca J=20",
            &s,
            f64::NAN,
            paper::baselines::CR_J20.1,
        ));
    } else {
        md += &missing("d3qn-noca-s1");
    }
    if let Some(f) = &d3qn {
        let t0 = r.cell(f, &g0, SensingNoise::default())?;
        let s20 = r.cell(f, &g20, SensingNoise::default())?;
        rows.push(vec![
            "D3QN (d3qn-s1)".into(),
            format!(
                "{:.2} ({})",
                t0.mission_time_s,
                paper::baselines::MISSION_TIME_J0.1
            ),
            format!(
                "{} {} ({})",
                pct(s20.cr),
                ci(&s20, "cr"),
                paper::baselines::CR_J20.2
            ),
        ]);
        csv.push(csv_row("baselines", "d3qn J=0", &t0, f64::NAN, f64::NAN));
        csv.push(csv_row(
            "baselines",
            "d3qn J=20",
            &s20,
            f64::NAN,
            paper::baselines::CR_J20.2,
        ));
    } else {
        md += &missing("d3qn-s1");
    }
    let planner = PolicyChoice::planner();
    let p0 = r.cell(&planner, &g0, SensingNoise::default())?;
    let p20 = r.cell(&planner, &g20, SensingNoise::default())?;
    rows.push(vec![
        "Planner + shield (beyond the paper, no learning)".into(),
        format!("{:.2}", p0.mission_time_s),
        format!("{} {}", pct(p20.cr), ci(&p20, "cr")),
    ]);
    csv.push(csv_row("baselines", "planner J=0", &p0, f64::NAN, f64::NAN));
    csv.push(csv_row(
        "baselines",
        "planner J=20",
        &p20,
        f64::NAN,
        f64::NAN,
    ));
    let header: Vec<String> = ["", "mission time, J = 0 (s)", "CR, J = 20"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    md += &emit(&r.opts.out, "baselines", &header, &rows, &csv, &CSV_HEADER)?;
    md += "\nMission times at J = 0 are means over the missions that arrived, with T_t = 100 s for both (the paper's waypoint baseline, 112.54 s, must have had a longer deadline). The paper's D3QN row at J = 20 is setting S3 (CR 0.6 %); d3qn-s1 is shown here, d3qn-s3 in the noise table.\n\n";

    // Fig. 9: CR against J with and without collision avoidance in training.
    let js: Vec<u32> = (1..=10).map(|k| 2 * k).collect();
    let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for name in ["d3qn-s1", "d3qn-s2", "d3qn-noca-s1"] {
        let Some(f) = r.learned(name)? else { continue };
        let setting = f.setting().unwrap_or(Setting::S1);
        let mut pts = Vec::new();
        for &j in &js {
            let s = r.cell(
                &f,
                &generator(setting.deadline_s(), (5, 10), (1.0, 3.0), (j, j)),
                SensingNoise::default(),
            )?;
            pts.push((j as f64, 100.0 * s.cr));
        }
        curves.push((name.to_string(), pts));
    }
    if !curves.is_empty() {
        let base = r.opts.out.join("fig9-cr-vs-j");
        plot_cr(&curves, &base)?;
        md += "![CR against J](results/fig9-cr-vs-j.png)\n\n";
        let mut csv = String::from("policy,j,cr_pct\n");
        for (name, pts) in &curves {
            for (j, cr) in pts {
                let _ = writeln!(csv, "{name},{j},{cr:.3}");
            }
        }
        std::fs::write(r.opts.out.join("fig9-cr-vs-j.csv"), csv)?;
    }
    Ok(md)
}

fn plot_cr(curves: &[(String, Vec<(f64, f64)>)], base: &Path) -> Result<()> {
    crate::plot::register_font()?;
    draw_cr(
        SVGBackend::new(&base.with_extension("svg"), (760, 480)).into_drawing_area(),
        curves,
    )?;
    draw_cr(
        BitMapBackend::new(&base.with_extension("png"), (760, 480)).into_drawing_area(),
        curves,
    )
}

fn draw_cr<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    curves: &[(String, Vec<(f64, f64)>)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: &dyn std::fmt::Debug| anyhow::anyhow!("{e:?}");
    let max = curves
        .iter()
        .flat_map(|(_, p)| p.iter().map(|x| x.1))
        .fold(5.0, f64::max)
        * 1.1;
    let palette = [
        RGBColor(31, 42, 107),
        RGBColor(44, 160, 44),
        RGBColor(192, 57, 43),
    ];
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Collision rate against the number of other UAVs",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(0.0..21.0, 0.0..max)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("J (other UAVs)")
        .y_desc("CR (%)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    for (k, (name, pts)) in curves.iter().enumerate() {
        let c = palette[k % palette.len()];
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)).point_size(3))
            .map_err(|e| err(&e))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The trajectory figures (paper Figs. 6, 7, 8, 10) with d3qn-s1 (or the waypoint baseline).
fn figures(r: &mut Runner) -> Result<String> {
    let mut md = String::from("## Trajectories (paper Figs. 6-8 and 10)\n\n");
    let (choice, label) = match r.learned("d3qn-s1")? {
        Some(p) => (p, "d3qn-s1"),
        None => (
            PolicyChoice::plain(PolicyKind::Waypoints),
            "nodes-as-waypoints (no d3qn-s1 policy)",
        ),
    };
    let policy = || choice.build();
    let env = choice.env(None, &OthersConfig::default());
    let seed = r.opts.seed;
    let fly = |g: &GeneratorConfig,
               k: u64,
               title: String|
     -> Result<(uav_core::trajectory::Trajectory, String)> {
        let s = generate(g, &mut stream(derive_seed(seed, 1000 + k), 0))?;
        let mut p = policy();
        Ok((simulate(&env, &s, &mut p)?, title))
    };
    let figs: Vec<(&str, &str, Vec<(GeneratorConfig, String)>)> = vec![
        (
            "fig6-nodes",
            "N ∈ {8, 9, 10} nodes, D = 1, J ∈ [2, 10]",
            [8u32, 9, 10]
                .iter()
                .map(|&n| {
                    (
                        generator(100.0, (n, n), (1.0, 1.0), (2, 10)),
                        format!("{n} nodes"),
                    )
                })
                .collect(),
        ),
        (
            "fig7-data",
            "D ∈ {1, 2, 3} data units per node, N = 7, J = 2",
            [1.0f64, 2.0, 3.0]
                .iter()
                .map(|&d| {
                    (
                        generator(100.0, (7, 7), (d, d), (2, 2)),
                        format!("{d} data units"),
                    )
                })
                .collect(),
        ),
        (
            "fig8-others",
            "J ∈ {2, 10, 20} other UAVs, N = 6, D = 1",
            [2u32, 10, 20]
                .iter()
                .map(|&j| {
                    (
                        generator(100.0, (6, 6), (1.0, 1.0), (j, j)),
                        format!("{j} other UAVs"),
                    )
                })
                .collect(),
        ),
        (
            "fig10-threshold",
            "SNR threshold −5 dB and −4 dB, N = 5, D = 1, J = 2",
            [-5.0f64, -4.0]
                .iter()
                .map(|&t| {
                    (
                        GeneratorConfig {
                            snr_threshold_db: t,
                            ..generator(100.0, (5, 5), (1.0, 1.0), (2, 2))
                        },
                        format!("T_s = {t} dB"),
                    )
                })
                .collect(),
        ),
    ];
    for (k, (file, caption, panels)) in figs.into_iter().enumerate() {
        let trajs = panels
            .iter()
            .enumerate()
            .map(|(i, (g, t))| fly(g, (k * 10 + i) as u64, t.clone()))
            .collect::<Result<Vec<_>>>()?;
        crate::figure::write_figure(&trajs, &r.opts.out.join(file))?;
        let outcomes: Vec<String> = trajs
            .iter()
            .map(|(t, title)| format!("{title}: {}", describe(&t.outcome)))
            .collect();
        let _ = writeln!(
            md,
            "**{caption}** ({label}). {}\n\n![{caption}](results/{file}.png)\n",
            outcomes.join("; ")
        );
    }
    Ok(md)
}

fn describe(o: &uav_core::trajectory::Outcome) -> String {
    let state = if o.success {
        format!("landed at {:.1} s", o.mission_time_s)
    } else if o.collided_uav {
        "collided".into()
    } else if o.collided_zone {
        "entered a zone".into()
    } else {
        "missed the deadline".into()
    };
    format!("{state}, {:.0} % of the data", 100.0 * o.data_ratio())
}

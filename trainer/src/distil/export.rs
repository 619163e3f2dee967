//! The student's policy file: its network mapped back to Q values, its environment and what
//! it was taught, in `meta`.

use std::collections::BTreeMap;

use uav_core::qnet::{FORMAT, FORMAT_VERSION, PolicyFile, QNet};
use uav_core::shield::ShieldConfig;

use super::{DEFAULT_SHIELD_GAP, DistilConfig, Student, student_env};

/// `net` with its outputs mapped back from the scaled targets: Q = scale · y + shift.
pub(super) fn unscaled(net: QNet, shift: f32, scale: f32) -> QNet {
    let mut layers = net.layers().to_vec();
    if let Some(last) = layers.last_mut() {
        last.weights.iter_mut().for_each(|w| *w *= scale);
        last.bias.iter_mut().for_each(|b| *b = *b * scale + shift);
    }
    QNet::new(layers)
}

/// The student's policy file.
pub(super) fn export(
    cfg: &DistilConfig,
    teacher: &PolicyFile,
    student: &Student,
    mut meta: BTreeMap<String, String>,
) -> PolicyFile {
    // What the student was taught beyond the defaults, one clause each, in this order.
    let mut how = Vec::new();
    match &cfg.shield {
        None => {}
        Some(s) if *s == ShieldConfig::default() => how.push(" behind the shield".to_string()),
        Some(s) => how.push(format!(" behind the shield (margin {})", s.margin)),
    }
    if cfg.noise > 0.0 {
        how.push(format!(
            ", the student sensing the other UAVs with noise u in [0, {}]",
            cfg.noise
        ));
    }
    if cfg.shield.is_some() && cfg.shield_gap != DEFAULT_SHIELD_GAP {
        how.push(format!(
            ", its refused actions labelled {} below",
            cfg.shield_gap
        ));
    }
    if cfg.refused_weight > 1 {
        how.push(format!(
            ", the states where it refused an action counted {} times",
            cfg.refused_weight
        ));
    }
    if cfg.blind {
        how.push(", the student blind to the other UAVs".to_string());
    }
    if let Some(l) = cfg.layout.filter(|&l| l != teacher.env.sensing.layout) {
        let name = serde_json::to_value(l).map_or_else(|_| format!("{l:?}"), |v| v.to_string());
        how.push(format!(", the student observing with layout {name}"));
    }
    if let Some(s) = cfg.setting.filter(|&s| s != teacher.setting) {
        how.push(format!(
            ", on setting {s}'s missions (T_t {} s) for a student of that setting",
            cfg.generator.deadline_s
        ));
    }
    let teacher_name = match &cfg.planner_teacher {
        Some(pc) if pc.split => "the team planner (its scores)".to_string(),
        Some(_) => "the planner (its scores)".to_string(),
        None => teacher.name.clone(),
    };
    meta.insert(
        "distilled_from".into(),
        format!(
            "{}{} ({} rounds of {} missions, epsilon {}, {} epochs a round)",
            teacher_name,
            how.concat(),
            cfg.rounds,
            cfg.missions,
            cfg.epsilon,
            cfg.epochs
        ),
    );
    // Training facts that hold for the teacher hold for what imitates it.
    if let Some(d) = teacher.meta.get("demonstrations") {
        meta.insert("demonstrations".into(), d.clone());
    }
    PolicyFile {
        format: FORMAT.into(),
        version: FORMAT_VERSION,
        name: cfg.name.clone(),
        algo: teacher.algo,
        setting: cfg.setting.unwrap_or(teacher.setting),
        seed: cfg.seed,
        env: student_env(cfg, teacher),
        trained_zones: teacher.trained_zones.clone(),
        actions: teacher.actions.clone(),
        standardizer: student.standardizer.clone(),
        layers: student.net.to_layer_files(),
        meta,
    }
}

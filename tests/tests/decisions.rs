//! The decision benchmark's workload chooses the same 1000 actions on every target: natively
//! here (and the checksum file is current), under Node in `decisions_node`, in headless
//! Chromium in `decisions_browser`. Regenerate with `UPDATE_GOLDEN=1`.
#![cfg(not(target_arch = "wasm32"))]

#[test]
fn the_decision_benchmark_chooses_the_recorded_actions() {
    let (mut policy, w) = skyharvest_tests::decision_workload(1000);
    assert_eq!(w.len(), 1000);
    let got = format!("{}\n", w.decide(&mut policy));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(
            concat!(env!("CARGO_MANIFEST_DIR"), "/data/decisions.txt"),
            &got,
        )
        .unwrap();
        return;
    }
    assert_eq!(got, skyharvest_tests::DECISIONS_FILE);
}

#[test]
fn the_benchmark_times_every_half() {
    let start = std::time::Instant::now();
    let now = move || start.elapsed().as_secs_f64() * 1000.0;
    let r = skyharvest_tests::decision_benchmark(&now, 200, 1);
    assert_eq!(r.decisions, 200);
    assert!(
        r.decide_us > 0.0 && r.observe_us > 0.0 && r.forward_us > 0.0,
        "{r:?}"
    );
    assert!(r.to_string().contains("over 200 decisions"));
}

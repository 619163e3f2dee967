//! Golden digests: fixed seeded episodes must hash to the values in `tests/data/golden.txt`,
//! natively and in wasm32 (run with `cargo test -p skyharvest-tests --target
//! wasm32-unknown-unknown --test golden`). Regenerate after an intended change of behaviour
//! with `UPDATE_GOLDEN=1 cargo test -p skyharvest-tests --test golden`.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test;

const GOLDEN: &str = include_str!("../data/golden.txt");

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test)]
fn golden_episodes_have_their_recorded_digests() {
    let lines = skyharvest_tests::golden_lines();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/golden.txt");
        std::fs::write(path, lines.join("\n") + "\n").expect("write the golden file");
        return;
    }
    let expected: Vec<&str> = GOLDEN.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(
        expected.len(),
        lines.len(),
        "the golden file lists {} cases, the code {}",
        expected.len(),
        lines.len()
    );
    for (got, want) in lines.iter().zip(&expected) {
        assert_eq!(got, want, "digest changed (got left, recorded right)");
    }
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test)]
fn golden_episodes_are_not_trivial() {
    // Guard against a digest of nothing: the cases fly, collect data and meet traffic.
    let cases = skyharvest_tests::golden_cases();
    let mut collected = 0.0;
    let mut collisions = 0;
    for c in &cases {
        let (_, steps, outcome) = skyharvest_tests::run_golden(c);
        assert!(steps > 5, "{} took {steps} steps", c.name);
        collected += outcome.collected;
        collisions += outcome.collided_uav as u32;
    }
    assert!(collected > 10.0);
    assert!(collisions >= 1, "no golden case meets another UAV");
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test)]
fn the_non_cooperative_preset_is_the_world_before_calibration() {
    // Digests recorded before the calibration (golden.txt at commit df2d7ce), when the one
    // world was what the `non-cooperative` preset is now. The straight line and the network
    // do not depend on the waypoint baseline's heading rule, so they must not have changed.
    let before = [
        ("noncoop-straight-default-0", "e2c4fed69020c53e"),
        ("noncoop-straight-default-1", "f7d7ad125523e4f7"),
        ("noncoop-straight-default-2", "f30a86cccaa76708"),
        ("noncoop-straight-crowded-s3", "6555bc4c48edb32b"),
        ("noncoop-qnet-random-net", "3092dc72ef28a459"),
    ];
    let cases = skyharvest_tests::golden_cases();
    for (name, digest) in before {
        let case = cases
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("no golden case {name}"));
        assert_eq!(skyharvest_tests::run_golden(case).0, digest, "{name}");
    }
}

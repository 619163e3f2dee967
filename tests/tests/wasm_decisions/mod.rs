//! The body of the wasm decision benchmark, shared by `decisions_node` and
//! `decisions_browser` (the runner picks Node or Chromium per test binary).

use wasm_bindgen::prelude::wasm_bindgen;
use wasm_bindgen_test::console_log;

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

/// Times 1000 decisions (5 passes) with `performance.now()`, prints the figures under `label`
/// and checks the actions against the checksum recorded natively.
pub fn run(label: &str) {
    let r = skyharvest_tests::decision_benchmark(&performance_now, 1000, 5);
    console_log!("{label}: {r}");
    assert_eq!(
        format!("{}\n", r.checksum),
        skyharvest_tests::DECISIONS_FILE,
        "the actions differ from native"
    );
    assert!(r.decide_us > 0.0);
}

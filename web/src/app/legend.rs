//! The map's legend: each mark the canvas draws, drawn the same way (the colours of
//! `crate::render`) beside what it means. Static markup: it costs the bundle a string, not the
//! code a view of eleven SVGs would.

use leptos::prelude::*;

/// The legend's items, one `<li>` each: a small SVG and its meaning.
const ITEMS: [&str; 11] = [
    r##"<li data-testid="legend-uav"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><circle cx="10" cy="8" r="5" fill="#1f2a6b" /> <line x1="10" y1="8" x2="22" y2="8" stroke="#1f2a6b" stroke-width="2" /></svg><span>the harvesting UAV and its heading</span></li>"##,
    r##"<li data-testid="legend-trail"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><polyline points="2,12 14,6 26,8" fill="none" stroke="#1f2a6b" stroke-width="1.8" /> <circle cx="14" cy="6" r="2" fill="#1f2a6b" /></svg><span>its trail, a dot per step</span></li>"##,
    r##"<li data-testid="legend-destination"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><path d="M9 3 L19 13 M19 3 L9 13" stroke="#1f2a6b" stroke-width="2.5" /></svg><span>its destination</span></li>"##,
    r##"<li data-testid="legend-node"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><path d="M7 2 L1 12 L13 12 Z" fill="#1e8449" /> <rect x="15" y="6" width="12" height="4" fill="#dfe6e0" /> <rect x="15" y="6" width="7" height="4" fill="#1e8449" /></svg><span>an IoT node and the data it still holds</span></li>"##,
    r##"<li data-testid="legend-coverage"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><circle cx="14" cy="8" r="6.5" fill="none" stroke="rgba(30, 132, 73, 0.7)" stroke-dasharray="3 2" /></svg><span>coverage: where its SNR clears the threshold</span></li>"##,
    r##"<li data-testid="legend-link"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><line x1="2" y1="8" x2="26" y2="8" stroke="#1e8449" stroke-width="1.5" stroke-dasharray="3 2" /></svg><span>the link to the node being served</span></li>"##,
    r##"<li data-testid="legend-others"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><polyline points="2,13 12,9" fill="none" stroke="rgba(192, 57, 43, 0.5)" stroke-width="1.2" /> <circle cx="16" cy="7" r="4" fill="#c0392b" /></svg><span>other UAVs and their trails</span></li>"##,
    r##"<li data-testid="legend-other-destination"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><path d="M10 4 L18 12 M18 4 L10 12" stroke="rgba(192, 57, 43, 0.6)" stroke-width="1.2" /></svg><span>another UAV's first destination</span></li>"##,
    r##"<li data-testid="legend-zone"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><rect x="4" y="2" width="20" height="12" fill="#9a9a9a" /></svg><span>a no-fly zone</span></li>"##,
    r##"<li data-testid="legend-departure"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><rect x="4" y="2" width="20" height="12" fill="rgba(52, 120, 246, 0.35)" /></svg><span>the departure area</span></li>"##,
    r##"<li data-testid="legend-landing"><svg width="28" height="16" viewBox="0 0 28 16" aria-hidden="true"><rect x="4" y="2" width="20" height="12" fill="rgba(46, 160, 67, 0.35)" /></svg><span>the landing area</span></li>"##,
];

/// The legend under the map.
#[component]
pub(super) fn Legend() -> impl IntoView {
    view! { <ul class="legend" data-testid="legend" aria-label="Legend" inner_html=ITEMS.concat() /> }
}

// End-to-end test of the browser app: Playwright drives Debian's Chromium (it never downloads
// a browser) against the app served at the URL given as the first argument.
//
//   node tests/e2e/e2e.mjs http://127.0.0.1:8080/ [screenshot.png] [metrics.json]
//
// It loads the page, adds a node, presses play, waits for the outcome banner and saves a
// screenshot; checks that a hostile share link is reported and leaves the default mission, and
// that a 10 MB link, a file of 10 000 zones and a wrong-shaped policy are refused plainly, the
// mission kept, with a frame within 200 ms; and
// measures the first render, the frame rate with 20 other UAVs at 10x (with one harvester and
// with a team of four) and the decision time (`decision_us`: the app's mean over 1000 decisions
// at J = 20).
import { chromium } from "playwright-core";
import { writeFileSync } from "node:fs";

const url = process.argv[2] ?? "http://127.0.0.1:8080/";
const shot = process.argv[3] ?? "e2e.png";
const metricsPath = process.argv[4];

const fail = (msg) => {
  console.error(`e2e: FAIL: ${msg}`);
  process.exit(1);
};

// Chooses a policy in menu `which` ("a" or "b"): ID is a menu value with "+shield" for the
// "+ safety shield" box beside the menu.
const pick = async (page, which, id) => {
  const base = id.replace(/\+shield$/, "");
  await page.selectOption(`[data-testid=policy-${which}]`, base);
  const box = page.locator(`[data-testid=shield-${which}]`);
  if (!base.startsWith("planner")) await box.setChecked(id.endsWith("+shield"));
  await page.waitForFunction(() => document.querySelector("[data-testid=loading]") === null);
};

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync"],
});
const metrics = {};
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const consoleErrors = [];
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
  page.on("pageerror", (e) => consoleErrors.push(String(e)));

  // First render: from navigation start to the app mounted.
  await page.goto(url);
  await page.waitForSelector("[data-testid=map-0]");
  await page.waitForFunction(() => window.__skyharvestReady !== undefined);
  metrics.first_render_ms = await page.evaluate(() => window.__skyharvestReady);

  // The mission's total data before and after adding a node by clicking the map.
  const totalData = async () => {
    const text = await page.locator("[data-testid=data]").first().innerText();
    return parseFloat(text.split(" of ")[1]);
  };
  await page.waitForFunction(() => document.querySelector("[data-testid=loading]") === null);
  const before = await totalData();
  await page.click("[data-testid=tool-node]");
  const box = await page.locator("[data-testid=map-0]").boundingBox();
  await page.mouse.click(box.x + box.width * 0.55, box.y + box.height * 0.45);
  const after = await totalData();
  if (!(after > before + 1.99 && after < before + 2.01)) fail(`adding a node: total data ${before} -> ${after}`);
  await page.click("[data-testid=tool-select]");

  // Fly it at full speed and wait for the banner.
  await page.locator("input[type=range]").first().fill("20");
  await page.click("[data-testid=play]");
  const banner = page.locator("[data-testid=outcome]").first();
  await banner.waitFor({ timeout: 60000 });
  metrics.outcome = await banner.innerText();
  await page.screenshot({ path: shot });
  // The mission's lower bound beside the time, and a landing's ratio to it in the banner.
  metrics.bound = await page.locator("[data-testid=bound]").first().innerText();
  const boundS = Number(await page.locator("[data-testid=bound]").first().getAttribute("data-s"));
  if (!(boundS > 10 && boundS < 100) || !/^\d+\.\d s \((flight|link);/.test(metrics.bound)) fail(`lower bound: ${boundS}, ${metrics.bound}`);
  if (metrics.outcome.includes("Success") && !/\(\d+\.\d\dx the lower bound\)/.test(metrics.outcome)) fail(`banner without the ratio: ${metrics.outcome}`);

  // The curated menu: the lineup in its groups (at most 8 learned policies), then the
  // baselines; the chosen policy's sentence beside it; the map's legend.
  metrics.menu_groups = await page.locator("[data-testid=policy-a] optgroup").evaluateAll((gs) => gs.map((g) => `${g.label} (${g.children.length})`));
  const learned = await page.locator("[data-testid=policy-a] optgroup:not([label=Baselines]) option").count();
  if (learned < 1 || learned > 8) fail(`menu: ${learned} learned policies`);
  if (metrics.menu_groups[metrics.menu_groups.length - 1] !== "Baselines (5)") fail(`menu: ${metrics.menu_groups}`);
  const labels = await page.locator("[data-testid=policy-a] option").allInnerTexts();
  if (labels.some((l) => l.length > 40)) fail(`menu: a label over 40 characters: ${labels}`);
  metrics.description = await page.locator("[data-testid=description]").innerText();
  if (!metrics.description.endsWith(".")) fail(`description: ${metrics.description}`);
  metrics.legend_items = await page.locator("[data-testid=legend] li").count();
  if (metrics.legend_items < 10) fail(`legend: ${metrics.legend_items} items`);
  // What the first page load downloaded (the page, the app's wasm and script, the manifest and
  // the default policy: nothing else).
  metrics.first_load = await page.evaluate(() => {
    const nav = performance.getEntriesByType("navigation")[0];
    const res = performance.getEntriesByType("resource");
    return { bytes: nav.encodedBodySize + res.reduce((s, r) => s + r.encodedBodySize, 0), files: res.map((r) => new URL(r.name).pathname).sort() };
  });
  const policyFiles = metrics.first_load.files.filter((f) => f.startsWith("/policies/") && f !== "/policies/index.json");
  if (policyFiles.length !== 1) fail(`first load fetched policies ${policyFiles}`);

  // The best policy behind the shield next to the paper's D3QN, on the same mission.
  await page.click("[data-testid=reset]");
  await pick(page, "a", "d3qn-s1-distilled+shield");
  await page.check("[data-testid=compare]");
  await pick(page, "b", "d3qn-s1-long");
  await page.click("[data-testid=play]");
  await page.waitForFunction(() => document.querySelectorAll("[data-testid=outcome]").length === 2, null, { timeout: 60000 });
  metrics.compare_outcomes = await page.locator("[data-testid=outcome]").allInnerTexts();
  if (!metrics.compare_outcomes[0].includes("+ shield")) fail(`compare: ${metrics.compare_outcomes}`);
  await page.screenshot({ path: shot.replace(/\.png$/, "-compare.png") });
  await page.uncheck("[data-testid=compare]");

  // Frame rate with 20 other UAVs at 10x.
  await page.click("[data-testid=reset]");
  const sliders = page.locator("input[type=range]");
  const count = await sliders.count();
  const othersSlider = sliders.nth(count - 1);
  await othersSlider.fill("20");
  await othersSlider.dispatchEvent("change");
  await sliders.first().fill("10");
  await page.click("[data-testid=play]");
  await page.waitForTimeout(2500);
  const fpsText = await page.locator("[data-testid=fps]").innerText();
  metrics.fps_20_uavs_10x = parseFloat(fpsText);
  metrics.frame_work_ms = parseFloat(fpsText.split(", ")[1]);

  // The decision time at J = 20: once the episode ends the app times 1000 decisions of its
  // policy on the mission's states, together, after a warm-up pass.
  await sliders.first().fill("20");
  await page.locator("[data-testid=outcome]").first().waitFor({ timeout: 60000 });
  await page.waitForFunction(() => (document.querySelector("[data-testid=decision]")?.dataset.us ?? "") !== "", null, { timeout: 30000 });
  const decisionCell = page.locator("[data-testid=decision]").first();
  metrics.decision_us = parseFloat(await decisionCell.getAttribute("data-us"));
  metrics.decision = await decisionCell.innerText();
  if (!(metrics.decision_us > 0) || !metrics.decision.includes("mean of 1000")) fail(`decision time: ${metrics.decision}`);

  // The planner (beyond the paper) in the worst-case world of other UAVs.
  await page.click("[data-testid=play]");
  await page.click("[data-testid=reset]");
  await pick(page, "a", "planner");
  await page.selectOption("[data-testid=world]", "non-cooperative");
  await sliders.first().fill("20");
  await page.click("[data-testid=play]");
  const plannerBanner = page.locator("[data-testid=outcome]").first();
  await plannerBanner.waitFor({ timeout: 60000 });
  metrics.planner_outcome = await plannerBanner.innerText();
  if (!metrics.planner_outcome.startsWith("planner")) fail(`planner banner: ${metrics.planner_outcome}`);
  await page.screenshot({ path: shot.replace(/\.png$/, "-planner.png") });
  await page.selectOption("[data-testid=world]", "calibrated");

  // A hostile share link: the error names the problem, the default mission stays.
  const page2 = await browser.newPage();
  const hostile = Buffer.from(JSON.stringify({ version: 1, uav: { start: [5, 5], destination: [95, 95] }, nodes: [{ position: [1, 1], data: -3 }] })).toString("base64url");
  await page2.goto(url + "#s=" + hostile);
  const err = page2.locator("[data-testid=error]");
  await err.waitFor({ timeout: 10000 });
  metrics.hostile_link_error = await err.innerText();
  if (!metrics.hostile_link_error.includes("share link: Node 1's data: must be > 0, got -3. Enter a positive number.")) fail(`hostile link: ${metrics.hostile_link_error}`);
  await page2.waitForSelector("[data-testid=map-0]");
  // The default mission is still there and flies.
  await page2.click("[data-testid=step]");
  if (!(await page2.locator("[data-testid=time]").first().innerText()).startsWith("1 /")) fail("the default mission did not step");

  // Hostile input: a 10 MB share link pasted into the open tab (Chromium refuses to navigate to
  // a URL over 2 MB, so a link that long can only arrive this way), a scenario file with 10 000
  // zones, a policy file of the wrong shape. Each gets a plain message, the mission stays, and
  // the page draws a frame within 200 ms of the refusal.
  {
    const page3 = await browser.newPage();
    await page3.goto(url);
    await page3.waitForSelector("[data-testid=map-0]");
    const mission = () => page3.evaluate(() => document.querySelector(".status details")?.textContent ?? "");
    const before = await mission();
    const refused = async (what, start) => {
      const err = page3.locator("[data-testid=error]");
      await err.waitFor({ timeout: 20000 });
      const waited = await page3.evaluate(() => new Promise((r) => { const t0 = performance.now(); requestAnimationFrame(() => r(performance.now() - t0)); }));
      const message = (await err.innerText()).replace(/\n×$/, "");
      if (waited > 200) fail(`${what}: no frame for ${waited} ms after the refusal`);
      if ((await mission()) !== before) fail(`${what}: the mission changed: ${before} -> ${await mission()}`);
      if (!(await page3.locator("[data-testid=policy-a]").inputValue()).startsWith("d3qn-s1-distilled")) fail(`${what}: the menu does not show the policy that flies`);
      await page3.locator("[data-testid=error] .dismiss").click();
      return { message, frame_ms: Math.round(waited * 10) / 10, refused_ms: Math.round(Date.now() - start) };
    };
    metrics.hostile = {};
    let t = Date.now();
    await page3.evaluate(() => { location.hash = "s=" + "A".repeat(10 << 20); });
    metrics.hostile.link_10mb = await refused("10 MB link", t);
    if (!metrics.hostile.link_10mb.message.startsWith("share link: the scenario is 10485760 characters long, more than the 200000 accepted")) fail(`10 MB link: ${metrics.hostile.link_10mb.message}`);
    const zones = { version: 1, uav: { start: [5, 5], destination: [95, 95] }, nodes: [{ position: [50, 50], data: 1 }],
      no_fly_zones: Array.from({ length: 10000 }, (_, k) => ({ min: [k % 90, 40], max: [k % 90 + 1, 41] })) };
    t = Date.now();
    await page3.setInputFiles("[data-testid=import]", { name: "zones.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(zones)) });
    metrics.hostile.zones_10000 = await refused("10 000 zones", t);
    if (!metrics.hostile.zones_10000.message.startsWith("zones.json:") || !metrics.hostile.zones_10000.message.includes("64")) fail(`10 000 zones: ${metrics.hostile.zones_10000.message}`);
    // The served file of a policy, one layer of the wrong shape.
    await page3.route("**/policies/d3qn-s1-long.json", async (route) => {
      const response = await route.fetch();
      const file = await response.json();
      file.layers[0].inputs += 1;
      await route.fulfill({ response, json: file });
    });
    t = Date.now();
    await page3.selectOption("[data-testid=policy-a]", "d3qn-s1-long");
    metrics.hostile.policy_shape = await refused("wrong-shaped policy", t);
    if (!metrics.hostile.policy_shape.message.startsWith("policies/d3qn-s1-long.json: policy file: layers[0]")) fail(`wrong-shaped policy: ${metrics.hostile.policy_shape.message}`);
    await page3.click("[data-testid=step]");
    if (!(await page3.locator("[data-testid=time]").first().innerText()).startsWith("1 /")) fail("after the hostile input the mission did not step");
    await page3.close();
  }

  // Keyboard: → steps, R resets, Space plays and pauses (focus on the page, not a control).
  await page2.locator("header.top").click();
  await page2.keyboard.press("ArrowRight");
  await page2.keyboard.press("ArrowRight");
  const timeAfterKeys = await page2.locator("[data-testid=time]").first().innerText();
  if (!timeAfterKeys.startsWith("3 /")) fail(`→ did not step: ${timeAfterKeys}`);
  await page2.keyboard.press("r");
  const timeAfterReset = await page2.locator("[data-testid=time]").first().innerText();
  if (!timeAfterReset.startsWith("0 /")) fail(`R did not reset: ${timeAfterReset}`);
  await page2.keyboard.press(" ");
  if ((await page2.locator("[data-testid=play]").innerText()).indexOf("Pause") < 0) fail("Space did not play");
  await page2.keyboard.press(" ");
  if ((await page2.locator("[data-testid=play]").innerText()).indexOf("Play") < 0) fail("Space did not pause");
  // Keys typed into a field stay there.
  const seedField = page2.locator("input[type=number]").first();
  if ((await seedField.count()) !== 1) fail("no seed field to type into");
  const t0 = await page2.locator("[data-testid=time]").first().innerText();
  await seedField.click();
  await page2.keyboard.press("ArrowRight");
  await page2.keyboard.press("r");
  const t1 = await page2.locator("[data-testid=time]").first().innerText();
  if (t0 !== t1) fail(`keys in the seed field reached the player: ${t0} -> ${t1}`);
  metrics.keyboard = "ok";

  // The paper's figures: every preset loads, with its nodes and other UAVs, and no error.
  if (await page2.locator("[data-testid=error]").count()) await page2.locator("[data-testid=error] .dismiss").click();
  const presetIds = await page2.locator("[data-testid=paper-figures] option:not([disabled])").evaluateAll((os) => os.map((o) => [o.value, o.textContent]));
  if (presetIds.length !== 13) fail(`paper's figures and teams: ${presetIds.length} presets`);
  for (const [id, label] of presetIds) {
    await page2.selectOption("[data-testid=paper-figures]", id);
    await page2.waitForFunction((l) => (document.querySelector(".notice")?.textContent ?? "").startsWith(l), label, { timeout: 10000 });
    if (await page2.locator("[data-testid=error]").count()) fail(`preset ${id}: ${await page2.locator("[data-testid=error]").innerText()}`);
    const n = parseInt(label.match(/N = (\d+)/)[1]);
    const rows = await page2.locator(".status details li").count();
    if (rows !== n) fail(`preset ${id}: ${rows} nodes in the panel, label says ${n}`);
  }
  metrics.presets = presetIds.length;
  // A team of four harvesters among 20 other UAVs: a row per harvester, the frame rate at 10x
  // with the team policy (each member on its share), "why this move" for the harvester clicked.
  await page2.selectOption("[data-testid=paper-figures]", "team4-n30-j20");
  await page2.waitForFunction(() => (document.querySelector(".notice")?.textContent ?? "").startsWith("Team of 4"), null, { timeout: 10000 });
  await pick(page2, "a", "d3qn-team");
  if ((await page2.locator("[data-testid=harvester]").count()) !== 4) fail("team: not one panel row per harvester");
  await page2.locator("input[type=range]").first().fill("10");
  await page2.click("[data-testid=play]");
  await page2.waitForTimeout(2500);
  const teamFps = await page2.locator("[data-testid=fps]").innerText();
  metrics.fps_team4_20_uavs_10x = parseFloat(teamFps);
  metrics.team_frame_work_ms = parseFloat(teamFps.split(", ")[1]);
  await page2.locator("input[type=range]").first().fill("20");
  await page2.locator("[data-testid=outcome]").waitFor({ timeout: 60000 });
  metrics.team_outcome = await page2.locator("[data-testid=outcome]").innerText();
  if (!/all 4 landed by|Collision|Deadline/.test(metrics.team_outcome)) fail(`team banner: ${metrics.team_outcome}`);
  metrics.team_rows = await page2.locator("[data-testid=harvester-data]").allInnerTexts();
  const shares = metrics.team_rows.map(parseFloat).reduce((a, b) => a + b, 0);
  const teamData = parseFloat((await page2.locator("[data-testid=data]").first().innerText()).split(" of ")[0]);
  if (Math.abs(shares - teamData) > 0.02) fail(`team: the rows' data ${shares} is not the team's ${teamData}`);
  await page2.click("[data-testid=reset]");
  await page2.check("[data-testid=explain]");
  await page2.locator("[data-testid=harvester]").nth(2).click();
  await page2.waitForFunction(() => (document.querySelector("[data-testid=why]")?.textContent ?? "").startsWith("H3:"), null, { timeout: 10000 });
  await page2.uncheck("[data-testid=explain]");
  await page2.screenshot({ path: shot.replace(/\.png$/, "-team.png") });
  await page2.selectOption("[data-testid=paper-figures]", "fig8-j20");
  await page2.waitForFunction(() => (document.querySelector(".notice")?.textContent ?? "").startsWith("Fig. 8: N = 6, D = 1, J = 20"));
  await page2.screenshot({ path: shot.replace(/\.png$/, "-preset.png") });

  // A refused edit says, in the page's words, what is wrong and what to do: a zone over the
  // whole map would cover the UAV's start.
  await page2.click("[data-testid=tool-zone]");
  const map2 = await page2.locator("[data-testid=map-0]").boundingBox();
  await page2.mouse.move(map2.x + 2, map2.y + 2);
  await page2.mouse.down();
  await page2.mouse.move(map2.x + map2.width / 2, map2.y + map2.height / 2, { steps: 4 });
  await page2.mouse.move(map2.x + map2.width - 2, map2.y + map2.height - 2, { steps: 4 });
  await page2.mouse.up();
  const refused = page2.locator("[data-testid=error]");
  await refused.waitFor({ timeout: 10000 });
  metrics.refused_edit = (await refused.innerText()).replace(/\s*×$/, "");
  if (!/^The UAV's start at \(\d+\.\d, \d+\.\d\) would lie inside no-fly zone \d+\. Move it out of the zone first, or put the zone elsewhere\.$/.test(metrics.refused_edit)) fail(`refused edit: ${metrics.refused_edit}`);
  await page2.click("[data-testid=tool-select]");

  // A zone drawn over another UAV's destination offers the obvious fix.
  const page3 = await browser.newPage();
  const known = Buffer.from(JSON.stringify({ version: 1, uav: { start: [5, 5], destination: [95, 95] }, nodes: [{ position: [20, 85], data: 1 }], others: [{ start: [90, 10], destination: [50, 50] }] })).toString("base64url");
  await page3.goto(url + "#s=" + known);
  await page3.waitForSelector("[data-testid=map-0]");
  await page3.click("[data-testid=tool-zone]");
  const map3 = await page3.locator("[data-testid=map-0]").boundingBox();
  const cx = map3.x + map3.width / 2, cy = map3.y + map3.height / 2;
  await page3.mouse.move(cx - 25, cy - 25);
  await page3.mouse.down();
  await page3.mouse.move(cx + 25, cy + 25, { steps: 5 });
  await page3.mouse.up();
  const zoneError = page3.locator("[data-testid=error]");
  await zoneError.waitFor({ timeout: 10000 });
  const zoneErrorText = await zoneError.innerText();
  if (!zoneErrorText.startsWith("Other UAV 1's destination at (50.0, 50.0) would lie inside no-fly zone 3.")) fail(`zone over a destination: ${zoneErrorText}`);
  const fix = page3.locator("[data-testid=fix]");
  metrics.zone_fix = await fix.innerText();
  if (metrics.zone_fix !== "Move other UAV 1's destination out of the zone") fail(`fix: ${metrics.zone_fix}`);
  await page3.screenshot({ path: shot.replace(/\.png$/, "-fix.png") });
  await fix.click();
  if (await page3.locator("[data-testid=error]").count()) fail(`after the fix: ${await page3.locator("[data-testid=error]").innerText()}`);
  await page3.close();

  // Why this move: the action values of the next decision (35 cells), the shield's vetoes,
  // the planner's target.
  const page4 = await browser.newPage();
  const close = Buffer.from(JSON.stringify({ version: 1, uav: { start: [5, 5], destination: [95, 95] }, nodes: [{ position: [50, 15], data: 1 }], others: [{ start: [8.5, 8.5], destination: [8, 90] }] })).toString("base64url");
  await page4.goto(url + "#s=" + close);
  await page4.waitForFunction(() => document.querySelector("[data-testid=loading]") === null && document.querySelector("[data-testid=policy-a] option[value='d3qn-s1-distilled']"));
  await pick(page4, "a", "d3qn-s1-distilled+shield");
  await page4.check("[data-testid=explain]");
  const why = page4.locator("[data-testid=why]").first();
  await why.waitFor({ timeout: 10000 });
  metrics.why_cells = parseInt(await why.getAttribute("data-cells"));
  metrics.why_vetoed = parseInt(await why.getAttribute("data-vetoed"));
  metrics.why = await why.innerText();
  if (metrics.why_cells !== 35) fail(`why this move: ${metrics.why_cells} cells`);
  if (!(metrics.why_vetoed > 0)) fail(`why this move: no veto next to another UAV (${metrics.why})`);
  await page4.screenshot({ path: shot.replace(/\.png$/, "-why.png") });
  await page4.click("[data-testid=step]");
  if ((await page4.locator("[data-testid=time]").first().innerText()).startsWith("1 /") === false) fail("why: step did not advance");
  await why.waitFor();
  await pick(page4, "a", "planner");
  await page4.waitForFunction(() => document.querySelector("[data-testid=why]")?.getAttribute("data-target") === "true", null, { timeout: 10000 });
  await page4.click("[data-testid=step]");
  await page4.screenshot({ path: shot.replace(/\.png$/, "-why-planner.png") });

  // An S3 policy (trained for T_t = 200 s) on this 100 s mission says so and offers its deadline.
  await page4.uncheck("[data-testid=explain]");
  await pick(page4, "a", "d3qn-s3-ensemble-taught");
  const note = page4.locator("[data-testid=deadline-note]");
  await note.waitFor({ timeout: 10000 });
  metrics.deadline_note = (await note.innerText()).replace(/\s*Use 200 s$/, "");
  if (!metrics.deadline_note.includes("T_t = 200 s") || !metrics.deadline_note.includes("this one has 100 s")) fail(`deadline note: ${metrics.deadline_note}`);
  await page4.screenshot({ path: shot.replace(/\.png$/, "-deadline.png") });
  await page4.click("[data-testid=use-trained-deadline]");
  await page4.waitForFunction(() => document.querySelector("[data-testid=deadline-note]") === null, null, { timeout: 10000 });
  const timeCell = await page4.locator("[data-testid=time]").first().innerText();
  if (timeCell !== "0 / 200 s") fail(`after using the trained deadline: ${timeCell}`);
  await page4.close();

  const unexpected = consoleErrors.filter((e) => !e.includes("favicon"));
  if (unexpected.length) fail(`console errors: ${unexpected.join(" | ")}`);
  console.log(`e2e: ok ${JSON.stringify(metrics)}`);
  if (metricsPath) writeFileSync(metricsPath, JSON.stringify(metrics, null, 2) + "\n");
} finally {
  await browser.close();
}

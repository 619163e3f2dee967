// End-to-end test of the Train panel, and the benchmark behind scripts/bench-train-web.sh:
// Playwright drives Debian's Chromium against the app served at URL. It opens training, trains
// the quick recipe (seed 1) while the mission on the map plays, pauses and resumes once,
// records each round's validation and the worker's time, and the canvas's frame rate while
// training; then flies the network ("Fly it now"), exports it, has the native
// `trainer-cli eval` fly the exported file on the same validation missions (its SR must be the
// panel's), and imports it back (a broken file gets a named error). Then it trains the paper
// recipe (plain D3QN) for a bounded time: the statistics, the untrained network's validation,
// the first episodes and gradient steps, the curve's reward and SR points; flies and exports
// that validated network and has `trainer-cli eval` repeat its validation.
//
//   node tests/e2e/train.mjs URL OUT_DIR [--seconds S] [--until-sr X] [--paper-seconds P]
//                            [--trainer PATH]
//
// --seconds: training wall time at most (default 150); --until-sr: stop once a round's
// validation SR reaches X (e.g. 0.9; default: run until --seconds or the recipe's end);
// --paper-seconds: the paper recipe's training time at most (default 90; 0 skips it);
// --paper-steps: it stops once this many gradient steps are taken (default 200).
// Writes OUT_DIR/train.png and train-panel.png (mid-training, after three rounds),
// OUT_DIR/train-flown.png, OUT_DIR/exported.json and OUT_DIR/train-metrics.json; fails (exit 1)
// on a broken check (the canvas's mean frame rate under TRAIN_E2E_MIN_FPS, default 40, too).
import { chromium } from "playwright-core";
import { execFileSync } from "node:child_process";
import { mkdirSync, writeFileSync } from "node:fs";

const args = process.argv.slice(2);
const url = args[0] ?? "http://127.0.0.1:8080/";
const out = args[1] ?? "target/e2e";
const opt = (name, def) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : def;
};
const seconds = parseFloat(opt("--seconds", "150"));
const untilSr = opt("--until-sr", null);
const paperSeconds = parseFloat(opt("--paper-seconds", "90"));
const paperSteps = parseInt(opt("--paper-steps", "200"));
const trainer = opt("--trainer", "target/release/trainer-cli");
mkdirSync(out, { recursive: true });

const fail = (msg) => {
  console.error(`train e2e: FAIL: ${msg}`);
  process.exit(1);
};

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync"],
});
const metrics = { rounds: [], fps: [] };
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 }, acceptDownloads: true });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  const workerScripts = [];
  page.on("request", (r) => { if (r.url().includes("/train/")) workerScripts.push(r.url()); });
  await page.goto(url);
  await page.waitForFunction(() => window.__skyharvestReady !== undefined);
  await page.waitForFunction(() => document.querySelector("[data-testid=loading]") === null);
  if (workerScripts.length !== 0) fail(`the worker was fetched before training opened: ${workerScripts}`);

  await page.click("[data-testid=train-open]");
  await page.fill("[data-testid=train-seed]", "1");
  await page.dispatchEvent("[data-testid=train-seed]", "change");
  const status = page.locator("[data-testid=train-status]");
  const attr = async (name) => status.getAttribute(name);
  await page.click("[data-testid=train-start]");
  await page.waitForFunction(() => document.querySelector("[data-testid=train-status]")?.dataset.state === "running",
    null, { timeout: 60000 });
  const started = Date.now();
  const untrained = parseFloat(await page.locator("[data-testid=train-about]").getAttribute("data-untrained-sr"));
  metrics.command = await page.locator("[data-testid=train-about] code").first().innerText();
  metrics.untrained_sr = untrained;
  await page.click("[data-testid=play]");

  let paused = false;
  let seen = 0;
  let shot = false;
  while ((Date.now() - started) / 1000 < seconds) {
    await page.waitForTimeout(1000);
    const state = await attr("data-state");
    const points = parseInt(await page.locator("[data-testid=train-curve]").getAttribute("data-points"));
    // The last finished round (one finishes every several seconds; a poll a second).
    if (points > seen) {
      seen = points;
      const val = page.locator("[data-testid=train-val]");
      metrics.rounds.push({
        round: points - 1,
        sr: parseFloat(await val.getAttribute("data-sr")),
        steps: parseInt(await val.getAttribute("data-steps")),
        worker_s: parseFloat(await val.getAttribute("data-elapsed")),
        wall_s: (Date.now() - started) / 1000,
      });
    }
    const fpsText = await page.locator("[data-testid=fps]").innerText().catch(() => "");
    const fps = parseFloat(fpsText);
    if (Number.isFinite(fps) && fps > 0) metrics.fps.push(fps);
    // Keep the mission flying: a finished one starts again.
    if ((await page.locator("[data-testid=play]").innerText()).includes("Play")) await page.click("[data-testid=play]");
    if (!shot && points >= 3) {
      await page.locator("[data-testid=train]").scrollIntoViewIfNeeded();
      await page.screenshot({ path: `${out}/train.png` });
      await page.locator("[data-testid=train]").screenshot({ path: `${out}/train-panel.png` });
      shot = true;
    }
    // Pause and resume once, after the first round: the steps must stand still meanwhile.
    if (!paused && points >= 1 && state === "running") {
      paused = true;
      await page.click("[data-testid=train-pause]");
      await page.waitForTimeout(600);
      const a = await attr("data-steps");
      await page.waitForTimeout(1500);
      const b = await attr("data-steps");
      if ((await attr("data-state")) !== "paused" || a !== b) fail(`pause: state ${await attr("data-state")}, steps ${a} -> ${b}`);
      await page.click("[data-testid=train-pause]");
      await page.waitForFunction((s) => document.querySelector("[data-testid=train-status]").dataset.steps !== s, b,
        { timeout: 20000 });
      metrics.pause_resume = "ok";
    }
    const last = metrics.rounds[metrics.rounds.length - 1];
    if (state === "done") break;
    if (untilSr !== null && last && last.sr >= parseFloat(untilSr)) break;
  }
  metrics.train_wall_s = (Date.now() - started) / 1000;
  metrics.steps = parseInt(await attr("data-steps"));
  metrics.worker_s = parseFloat(await attr("data-elapsed"));
  metrics.steps_per_s = parseFloat(await attr("data-steps-per-s"));
  if (!shot) {
    await page.locator("[data-testid=train]").scrollIntoViewIfNeeded();
    await page.screenshot({ path: `${out}/train.png` });
  }
  if (metrics.rounds.length < 1) fail(`no round finished in ${seconds} s`);
  if ((await attr("data-state")) !== "done") {
    await page.click("[data-testid=train-stop]");
    await page.waitForFunction(() => document.querySelector("[data-testid=train-status]")?.dataset.state === "stopped",
      null, { timeout: 10000 });
    if (await page.locator("[data-testid=train-start]").isDisabled()) fail("Train stays disabled after Stop");
  }
  const best = metrics.rounds[metrics.rounds.length - 1];
  if (!(best.sr > untrained)) fail(`validation SR ${best.sr} does not beat the untrained network's ${untrained}`);

  // Fly it now: the network on the map as policy A.
  await page.click("[data-testid=train-fly]");
  if ((await page.locator("[data-testid=policy-a]").inputValue()) !== "trained-here") fail("Fly it now did not choose the network");
  await page.click("[data-testid=play]");
  await page.waitForFunction(() => document.querySelectorAll("[data-testid=outcome]").length === 1, null, { timeout: 60000 });
  metrics.flown = await page.locator("[data-testid=outcome]").innerText();
  await page.screenshot({ path: `${out}/train-flown.png` });

  // Export, and the native evaluation of the file on the same validation missions.
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("[data-testid=train-export]")]);
  await download.saveAs(`${out}/exported.json`);
  const about = await page.locator("[data-testid=train-about]").innerText();
  const seed = about.match(/missions of seed (\d+)/)[1];
  const evaluated = JSON.parse(execFileSync(trainer, ["eval", "--policy", "d3qn", "--weights", `${out}/exported.json`,
    "--random", "300", "--seed", seed, "--json"]).toString());
  metrics.eval_sr = evaluated.sr ?? evaluated.summary?.sr;
  if (metrics.eval_sr === undefined) fail(`eval's JSON: ${JSON.stringify(evaluated).slice(0, 200)}`);
  if (Math.abs(metrics.eval_sr - best.sr) > 1e-9) fail(`trainer-cli eval SR ${metrics.eval_sr} against the panel's ${best.sr}`);
  // The app's import takes the exported file back (and names what is wrong with a broken one).
  await page.setInputFiles("[data-testid=train-import]", `${out}/exported.json`);
  await page.waitForFunction(() => [...document.querySelectorAll("[data-testid=policy-a] option")]
    .some((o) => o.selected && o.textContent === "Imported: exported.json"), null, { timeout: 10000 });
  writeFileSync(`${out}/broken.json`, '{"format": "skyharvest-policy", "version": 1}');
  await page.setInputFiles("[data-testid=train-import]", `${out}/broken.json`);
  await page.waitForSelector("[data-testid=train-error]", { timeout: 10000 });
  metrics.broken_import = await page.locator("[data-testid=train-error]").innerText();
  if (!metrics.broken_import.startsWith("broken.json: ")) fail(`broken import: ${metrics.broken_import}`);
  if (paperSeconds > 0) metrics.paper = await paperRecipe(page, paperSeconds);
  if (errors.length) fail(`page errors: ${errors.join(" | ")}`);
  metrics.fps_min = Math.min(...metrics.fps);
  metrics.fps_mean = metrics.fps.reduce((a, b) => a + b, 0) / Math.max(1, metrics.fps.length);
  writeFileSync(`${out}/train-metrics.json`, JSON.stringify(metrics, null, 1));
  console.log(`train e2e: ${metrics.rounds.length} rounds in ${metrics.worker_s.toFixed(0)} s of training, validation SR ${metrics.rounds.map((r) => (100 * r.sr).toFixed(1)).join(" ")} % (untrained ${(100 * untrained).toFixed(1)} %), ${metrics.steps_per_s.toFixed(0)} steps/s, canvas ${metrics.fps_min.toFixed(0)}-${metrics.fps_mean.toFixed(0)} fps (min-mean), trainer-cli eval SR ${(100 * metrics.eval_sr).toFixed(2)} %`);
  const minFps = parseFloat(process.env.TRAIN_E2E_MIN_FPS ?? "40");
  if (metrics.fps_mean < minFps) fail(`canvas ${metrics.fps_mean.toFixed(1)} fps while training (want ${minFps})`);
} finally {
  await browser.close();
}

// The paper recipe for `seconds` of training: its figures, and its first validated network
// flown, exported and evaluated natively.
async function paperRecipe(page, seconds) {
  const m = {};
  await page.selectOption("[data-testid=train-recipe]", "paper");
  await page.dispatchEvent("[data-testid=train-recipe]", "change");
  const about = await page.locator("[data-testid=train-recipe-about]").innerText();
  if (!about.includes("10 000 episodes")) fail(`the paper recipe's description: ${about}`);
  await page.click("[data-testid=train-start]");
  await page.waitForFunction(() => document.querySelector("[data-testid=train-status]")?.dataset.state === "running",
    null, { timeout: 60000 });
  const status = page.locator("[data-testid=train-status]");
  const started = Date.now();
  let validated = null;
  // The worker's time and steps when the first gradient steps were seen: the learning rate is
  // measured from there (the statistics and the first validation come before).
  let learning = null;
  while ((Date.now() - started) / 1000 < seconds) {
    await page.waitForTimeout(1000);
    const curve = page.locator("[data-testid=train-curve]");
    if (validated === null && parseInt(await curve.getAttribute("data-points")) >= 1) {
      validated = (Date.now() - started) / 1000;
    }
    const steps = parseInt(await status.getAttribute("data-steps"));
    if (learning === null && steps > 0) learning = { steps, s: parseFloat(await status.getAttribute("data-elapsed")) };
    if (validated !== null && steps >= paperSteps) break;
  }
  m.wall_s = (Date.now() - started) / 1000;
  m.first_validation_wall_s = validated;
  m.episodes = parseInt(await status.getAttribute("data-episodes"));
  m.steps = parseInt(await status.getAttribute("data-steps"));
  m.worker_s = parseFloat(await status.getAttribute("data-elapsed"));
  m.steps_per_s = parseFloat(await status.getAttribute("data-steps-per-s"));
  if (learning !== null && m.worker_s > learning.s) m.learning_steps_per_s = (m.steps - learning.steps) / (m.worker_s - learning.s);
  const curve = page.locator("[data-testid=train-curve]");
  m.curve_points = parseInt(await curve.getAttribute("data-points"));
  m.reward_points = parseInt(await curve.getAttribute("data-rewards"));
  m.command = await page.locator("[data-testid=train-about] code").first().innerText();
  m.sr = parseFloat(await page.locator("[data-testid=train-val]").getAttribute("data-sr"));
  await page.locator("[data-testid=train]").screenshot({ path: `${out}/train-paper.png` });
  if (m.curve_points < 1) fail(`paper recipe: no validation in ${seconds} s`);
  if (!(m.reward_points >= 1 && m.episodes >= 1)) fail(`paper recipe: ${m.episodes} episodes, ${m.reward_points} reward points`);
  if (!(m.steps > 0)) fail(`paper recipe: no gradient step in ${seconds} s (${m.episodes} episodes)`);
  if (!m.command.startsWith("trainer-cli train ") || !m.command.includes(" --setting s1 ")) fail(`paper recipe's command: ${m.command}`);
  await page.click("[data-testid=train-stop]");
  await page.waitForFunction(() => document.querySelector("[data-testid=train-status]")?.dataset.state === "stopped",
    null, { timeout: 10000 });
  // Its untrained network, validated first: flown, exported, evaluated natively.
  await page.click("[data-testid=train-fly]");
  const chosen = await page.locator("[data-testid=policy-a] option:checked").innerText();
  if (chosen !== "Trained here (0 episodes)") fail(`paper recipe's Fly it now chose ${chosen}`);
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("[data-testid=train-export]")]);
  await download.saveAs(`${out}/exported-paper.json`);
  const text = await page.locator("[data-testid=train-about]").innerText();
  const seed = text.match(/missions of seed (\d+)/)[1];
  const evaluated = JSON.parse(execFileSync(trainer, ["eval", "--policy", "d3qn", "--weights", `${out}/exported-paper.json`,
    "--random", "300", "--seed", seed, "--json"]).toString());
  m.eval_sr = evaluated.sr ?? evaluated.summary?.sr;
  if (Math.abs(m.eval_sr - m.sr) > 1e-9) fail(`paper recipe: trainer-cli eval SR ${m.eval_sr} against the panel's ${m.sr}`);
  console.log(`train e2e, paper recipe: first validation after ${validated?.toFixed(0)} s, ${m.episodes} episodes and ${m.steps} gradient steps in ${m.worker_s.toFixed(0)} s (${(m.learning_steps_per_s ?? NaN).toFixed(1)} steps/s while learning), untrained SR ${(100 * m.sr).toFixed(1)} % (trainer-cli eval: the same)`);
  return m;
}

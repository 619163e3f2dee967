// A screenshot of the app flying the default mission to its end at 20x, with one policy or two
// side by side (the README's pictures), printing the outcome banners:
//   node tests/e2e/shot.mjs URL OUT.png POLICY_A [POLICY_B]
// POLICY_* is a value of the policy menus, with "+shield" for the "+ safety shield" box beside
// it, e.g. d3qn-s1-distilled, d3qn-s1-long+shield, planner. PRESET=ID (an id of the
// "Paper's figures and teams" menu, e.g. team4-n30-j20) flies that mission instead.
import { chromium } from "playwright-core";

const [url, out, a, b] = process.argv.slice(2);
if (!url || !out || !a) {
  console.error("usage: node tests/e2e/shot.mjs URL OUT.png POLICY_A [POLICY_B]");
  process.exit(2);
}
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", args: ["--no-sandbox", "--disable-gpu"] });
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const loaded = () => page.waitForFunction(() => document.querySelector("[data-testid=loading]") === null);
  await page.goto(url);
  await page.waitForSelector("[data-testid=map-0]");
  await loaded();
  const pick = async (which, id) => {
    const base = id.replace(/\+shield$/, "");
    await page.selectOption(`[data-testid=policy-${which}]`, base);
    if (!base.startsWith("planner")) await page.locator(`[data-testid=shield-${which}]`).setChecked(id.endsWith("+shield"));
    await loaded();
  };
  if (process.env.PRESET) {
    await page.selectOption("[data-testid=paper-figures]", process.env.PRESET);
    await loaded();
    await page.waitForTimeout(300);
  }
  await pick("a", a);
  if (b) {
    await page.check("[data-testid=compare]");
    await pick("b", b);
  }
  await page.locator("input[type=range]").first().fill("20");
  await page.click("[data-testid=play]");
  const panes = b ? 2 : 1;
  await page.waitForFunction((n) => document.querySelectorAll("[data-testid=outcome]").length === n, panes, { timeout: 60000 });
  await page.waitForTimeout(500);
  console.log((await page.locator("[data-testid=outcome]").allInnerTexts()).join("\n"));
  await page.screenshot({ path: out });
} finally {
  await browser.close();
}

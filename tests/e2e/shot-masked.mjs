// Screenshot of d3qn-s1-masked behind the shield next to the planner on the default mission
// (docs/screenshots/app-masked.png):  node tests/e2e/shot-masked.mjs URL OUT.png
import { chromium } from "playwright-core";

const [url, out] = [process.argv[2], process.argv[3] ?? "app-masked.png"];
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", args: ["--no-sandbox", "--disable-gpu"] });
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  await page.goto(url);
  await page.waitForSelector("[data-testid=map-0]");
  await page.waitForFunction(() => document.querySelector("[data-testid=loading]") === null);
  await page.selectOption("[data-testid=policy-a]", "d3qn-s1-masked+shield");
  await page.waitForFunction(() => document.querySelector("[data-testid=loading]") === null);
  await page.check("[data-testid=compare]");
  await page.selectOption("[data-testid=policy-b]", "planner");
  await page.waitForFunction(() => document.querySelector("[data-testid=loading]") === null);
  await page.locator("input[type=range]").first().fill("20");
  await page.click("[data-testid=play]");
  await page.waitForFunction(() => document.querySelectorAll("[data-testid=outcome]").length === 2, null, { timeout: 60000 });
  await page.waitForTimeout(500);
  console.log((await page.locator("[data-testid=outcome]").allInnerTexts()).join("\n"));
  await page.screenshot({ path: out });
} finally {
  await browser.close();
}

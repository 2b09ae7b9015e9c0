// End-to-end test of seigyo studio in a real headless browser (Debian's Chromium, driven by
// playwright-core). Usage: node studio.mjs URL_WITH_TOKEN SCREENSHOT_DIR
// Walks seed 003's DC-motor design through the three screens and checks what a user would see.
import { chromium } from "playwright-core";

const [url, outDir] = process.argv.slice(2);
if (!url || !outDir) {
  console.error("usage: node studio.mjs URL SCREENSHOT_DIR");
  process.exit(2);
}
const fail = (msg) => {
  throw new Error(msg);
};
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
  ],
});
const errors = [];
try {
  const page = await browser.newPage({ viewport: { width: 1440, height: 1000 } });
  page.on("pageerror", (e) => errors.push("page error: " + e.message));
  page.on("console", (m) => {
    // 4xx answers are part of the test (a bad field, an unreachable target, no token)
    if (m.type() === "error" && !/status of 4\d\d/.test(m.text())) errors.push("console: " + m.text());
  });
  page.setDefaultTimeout(15000);
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById("status").textContent === "ready");

  // 1. Parameter screen: the seed 003 DC motor, Ap = 0.25 s^3 + 1.25 s^2 + s, Bp = 1.
  await page.fill("#f-name", "DC motor CDM");
  await page.selectOption("#f-plant-mode", "coeffs");
  await page.selectOption("#f-method", "cdm");
  await page.fill("#f-bp", "1");
  await page.fill("#f-delay", "0");
  await page.fill("#f-ac-deg", "0");
  await page.fill("#f-bc-deg", "1");
  await page.fill("#f-gamma", "2.5, 2");
  await page.fill("#f-tau-lo", "1");
  await page.fill("#f-tau-hi", "10");
  // a mistake is shown next to its field
  await page.fill("#f-ap", "0.25 1.25 x");
  await page.click("#btn-start");
  await page.waitForFunction(() => document.querySelector('[data-err="plant.ap"]').textContent.length > 0);
  const apErr = await page.textContent('[data-err="plant.ap"]');
  if (!/column/.test(apErr)) fail("the Ap error does not name the column: " + apErr);
  await page.fill("#f-ap", "0.25 1.25 1 0");
  if ((await page.textContent('[data-err="plant.ap"]')) !== "") fail("the error stays after the field is corrected");
  // specifications, checked on the design screen
  await page.fill("#f-sp-os", "5");
  await page.fill("#f-sp-pm", "50");
  await page.screenshot({ path: outDir + "/studio-parameters.png", fullPage: true });

  // 2. Calculation optimize -> design screen: Bc = 2.125 s + 3.125 (seed 003: 3.15 is a misprint).
  await page.click("#btn-start");
  await page.waitForSelector("#screen-design.on");
  const ctl = await page.textContent("#d-controller");
  if (!ctl.includes("2.125") || !ctl.includes("3.125")) fail("unexpected controller: " + ctl);
  const pm = await page.textContent("#d-metrics");
  if (!pm.includes("52.94")) fail("the phase margin 52.94 deg is not shown: " + pm);
  if (!pm.includes("overshoot ≤ 5") || !pm.includes("PM ≥ 50") || pm.includes("not met")) fail("specifications: " + pm);
  for (const f of ["#fig-diagram svg", "#fig-step svg", "#fig-bode svg", "#fig-roots svg"]) {
    if ((await page.$$(f)).length !== 1) fail("missing figure " + f);
  }
  const diagram0 = await page.innerHTML("#fig-diagram");
  const step0 = await page.innerHTML("#fig-step");
  // select k0 (Bc's constant term), step size 10 %, press + twice
  await page.click('tr[data-key="cdm.bc.1"]');
  await page.click("#ed-bar span:nth-child(4)");
  const before = await page.inputValue("#ed-value");
  await page.click("#ed-plus");
  await page.waitForFunction((b) => document.getElementById("ed-value").value !== b, before);
  const after = await page.inputValue("#ed-value");
  if (Math.abs(Number(after) - 1.1 * Number(before)) > 1e-6 * Number(before)) fail(`+10 %: ${before} -> ${after}`);
  const diagram1 = await page.innerHTML("#fig-diagram");
  const step1 = await page.innerHTML("#fig-step");
  if (diagram1 === diagram0) fail("the coefficient diagram did not change");
  if (step1 === step0) fail("the step response did not change");
  const timing = await page.textContent("#d-timing");
  console.log("change: " + timing);
  // type a value
  await page.fill("#ed-value", "3.125");
  await page.press("#ed-value", "Enter");
  await page.waitForFunction(() => document.querySelector('tr[data-key="cdm.bc.1"] td.v').textContent === "3.125");
  await page.screenshot({ path: outDir + "/studio-design.png", fullPage: true });

  // 3. Save, then a second design (k1 = 2.5), saved as new.
  await page.click("#btn-save");
  await page.waitForFunction(() => /saved as #\d+/.test(document.getElementById("status").textContent));
  await page.click('tr[data-key="cdm.bc.0"]');
  await page.fill("#ed-value", "2.5");
  await page.press("#ed-value", "Enter");
  await page.waitForFunction(() => document.querySelector('tr[data-key="cdm.bc.0"] td.v').textContent === "2.5");
  // a target no controller of this structure can meet is refused with the reason, the design kept
  await page.click('tr[data-key="cdm.tau"]');
  await page.fill("#ed-value", "0.5");
  await page.press("#ed-value", "Enter");
  await page.waitForFunction(() => document.getElementById("status").textContent === "error");
  const toast = await page.textContent("#toast");
  if (!toast) fail("no message for an unreachable target");
  console.log("unreachable target: " + toast);
  await page.click("#btn-saveas");
  await page.waitForFunction(() => /saved as #\d+/.test(document.getElementById("status").textContent) && document.getElementById("d-name").textContent.includes("(new)"));

  // 4. Results list: both designs; reopen the first; compare the two.
  await page.click("#tab-results");
  await page.waitForFunction(() => document.querySelectorAll("#r-table tr[data-id]").length >= 2);
  const names = await page.$$eval("#r-table tr[data-id] b", (bs) => bs.map((b) => b.textContent));
  if (!names.includes("DC motor CDM") || !names.includes("DC motor CDM (new)")) fail("list: " + names.join(" | "));
  const row = page.locator("#r-table tr[data-id]", { hasText: "DC motor CDM" }).filter({ hasNotText: "(new)" });
  await row.locator('button[data-a="open"]').click();
  await page.waitForSelector("#screen-design.on");
  const reopened = await page.textContent("#d-controller");
  if (!reopened.includes("3.125")) fail("reopened design: " + reopened);
  await page.click("#tab-results");
  await page.waitForFunction(() => document.querySelectorAll("#r-table tr[data-id]").length >= 2);
  const boxes = page.locator("#r-table tr[data-id] input[type=checkbox]");
  await boxes.nth(0).check();
  await boxes.nth(1).check();
  await page.click("#btn-compare");
  await page.waitForFunction(() => document.querySelectorAll("#r-compare .card").length === 3);
  if ((await page.$$("#r-compare .card:first-child svg")).length !== 3) fail("the overlay figures are missing");
  await page.screenshot({ path: outDir + "/studio-results.png", fullPage: true });

  // 5. A core method without a card of its own (lead-lag): its card is built from the method's parameter
  // schema; a decimal comma is refused beside its field, not coerced; the design is the core's (PM 45 deg).
  await page.click("#tab-params");
  await page.selectOption("#f-plant-mode", "expr");
  await page.fill("#f-expr", "exp(-0.1*s)/(s*(s+1))");
  await page.selectOption("#f-method", "lead-lag");
  if (!(await page.isVisible("#g-lead-lag-wc_rad_s"))) fail("the lead-lag card is not shown");
  await page.fill("#g-lead-lag-wc_rad_s", "2,5");
  await page.fill("#g-lead-lag-pm_deg", "45");
  await page.click("#btn-analyse");
  await page.waitForFunction(() => document.querySelector('[data-err="params.wc_rad_s"]').textContent.length > 0);
  const commaErr = await page.textContent('[data-err="params.wc_rad_s"]');
  if (!/decimal point/.test(commaErr)) fail("a decimal comma is not named: " + commaErr);
  await page.fill("#g-lead-lag-wc_rad_s", "2");
  await page.click("#btn-analyse");
  await page.waitForSelector("#screen-design.on");
  const ll = await page.textContent("#d-metrics");
  if (!/(^|[^\d.])45(\.0+)?phase margin/.test(ll)) fail("lead-lag: the phase margin 45 deg is not shown: " + ll);
  if ((await page.$$('tr[data-key="params.pm_deg"]')).length !== 1) fail("lead-lag: pm_deg is not a design-screen parameter");

  // 6. The API refuses a request without the token (the browser cannot forge Host; the Rust tests do).
  const status = await page.evaluate(async () => (await fetch("/api/designs")).status);
  if (status !== 401) fail("a request without the token answered " + status);
  if (errors.length) fail(errors.join("\n"));
  console.log("e2e ok: " + names.length + " designs listed");
} catch (e) {
  const pages = browser.contexts().flatMap((c) => c.pages());
  if (pages.length) await pages[0].screenshot({ path: outDir + "/studio-failure.png", fullPage: true });
  throw e;
} finally {
  await browser.close();
}

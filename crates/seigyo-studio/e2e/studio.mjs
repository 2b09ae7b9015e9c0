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
  // the README's screenshots: a laptop's 1280 x 800
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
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
  await page.waitForFunction(() => document.getElementById("d-figs").dataset.state === "current");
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
  // tau follows from gamma_1, gamma_2 in this structure (3 unknowns for 4 conditions): its row is a
  // result with the reason, not a target that always fails (issue 18 item 7)
  await page.click('tr[data-key="cdm.tau"]');
  if (!(await page.isDisabled("#ed-value")) || !(await page.isDisabled("#ed-plus"))) fail("the tau row can be changed");
  console.log("tau row: " + (await page.textContent("#ed-note")));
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
  await page.waitForFunction(() => document.querySelectorAll("#r-compare .card:first-child svg.plot").length === 2);
  const legends = await page.$$eval("#cmp-ov-step .legend text", (ts) => ts.map((t) => t.textContent));
  if (!legends.some((t) => t.startsWith("A: ")) || !legends.some((t) => t.startsWith("B: "))) fail("the overlay's legend: " + legends.join(" | "));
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

  // ---------------------------------------------------------------------------------------------------
  // Issue 18: each case on a page of its own (a fresh load of the studio, the same database).
  const ready = async (p) => {
    p.on("pageerror", (e) => errors.push("page error: " + e.message));
    p.on("console", (m) => {
      if (m.type() === "error" && !/status of 4\d\d/.test(m.text())) errors.push("console: " + m.text());
    });
    p.setDefaultTimeout(15000);
    await p.goto(url);
    await p.waitForFunction(() => document.getElementById("status").textContent === "ready");
  };
  const fresh = async () => {
    const p = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    await ready(p);
    return p;
  };
  // the computations a page asks for
  const computations = (p) => {
    const seen = { n: 0 };
    p.on("request", (r) => { if (/\/api\/(evaluate|optimize)/.test(r.url())) seen.n++; });
    return seen;
  };
  const current = (p) => p.waitForFunction(() => document.getElementById("d-figs").dataset.state === "current");
  const cell = (p, key) => p.textContent('tr[data-key="' + key + '"] td.v');
  const typeValue = async (p, key, v) => {
    await p.click('tr[data-key="' + key + '"]');
    await p.fill("#ed-value", v);
    await p.press("#ed-value", "Enter");
  };
  const roots = (p) => p.$$eval('#d-roots tr[data-root="char"]', (rs) => rs.map((r) => [Number(r.children[1].textContent), Number(r.children[2].textContent)]));

  // 7. Item 1: the verdict and the roots are those of P(s) = Ac·Ap + Bc·Bp (not of a transfer function
  // holding Bc's zeros): seed 003's design has 3 roots, none at -k0/k1; Ac = 1, Bc = -0.5 s + 0.3 gives
  // P = 0.25 s^3 + 1.25 s^2 + 0.5 s + 0.3, Hurwitz (1.25 * 0.5 > 0.25 * 0.3): stable, 3 roots, none at +0.6.
  {
    const p = await fresh();
    await p.click("#btn-start");
    await p.waitForSelector("#screen-design.on");
    if ((await p.textContent("#d-verdict")) !== "stable") fail("seed 003: not shown stable");
    if (!(await p.textContent("#d-char-label")).includes("P(s) = Ac·Ap + Bc·Bp")) fail("the roots are not labelled as P(s)'s");
    let r = await roots(p);
    if (r.length !== 3) fail("seed 003: " + r.length + " roots shown: " + JSON.stringify(r));
    if (r.some(([re]) => Math.abs(re + 3.125 / 2.125) < 1e-3)) fail("seed 003: Bc's zero -k0/k1 shown as a root: " + JSON.stringify(r));
    await typeValue(p, "cdm.bc.0", "-0.5");
    await p.waitForFunction(() => document.querySelector('tr[data-key="cdm.bc.0"] td.v').textContent === "-0.5");
    await typeValue(p, "cdm.bc.1", "0.3");
    await p.waitForFunction(() => document.querySelector('tr[data-key="cdm.bc.1"] td.v').textContent === "0.3");
    await current(p);
    const ctl = await p.textContent("#d-controller");
    if (!ctl.includes("Bc = -0.5*s + 0.3")) fail("controller: " + ctl);
    if ((await p.textContent("#d-verdict")) !== "stable") fail("Ac = 1, Bc = -0.5 s + 0.3 is shown unstable though P(s) is Hurwitz");
    const poly = await p.textContent("#d-char-poly");
    if (poly !== "0.25*s^3 + 1.25*s^2 + 0.5*s + 0.3") fail("P(s) shown as " + poly);
    r = await roots(p);
    if (r.length !== 3 || r.some(([re]) => re >= 0) || r.some(([re]) => Math.abs(re - 0.6) < 1e-3)) fail("roots of P(s): " + JSON.stringify(r));
    console.log("verdict: P(s) = " + poly + ", roots " + JSON.stringify(r));
    await p.close();
  }

  // 8. Item 3: no silent coercion. Each bad value is refused beside its field (aria-invalid, the message
  // element the field is described by) and nothing is computed from it.
  {
    const p = await fresh();
    const seen = computations(p);
    const refused = async (id, value, words, button) => {
      const el = "#" + id;
      const before = seen.n;
      await p.fill(el, value);
      await p.click(button || "#btn-start");
      const field = await p.getAttribute(el, "data-field");
      const slot = p.locator('[data-err="' + field + '"]');
      await p.waitForFunction((f) => document.querySelector('[data-err="' + f + '"]').textContent.length > 0, field);
      const msg = await slot.textContent();
      if (!words.test(msg)) fail(id + " = '" + value + "': the message beside it is '" + msg + "'");
      if ((await p.getAttribute(el, "aria-invalid")) !== "true") fail(id + " = '" + value + "': not marked aria-invalid");
      const described = await p.getAttribute(el, "aria-describedby");
      if (!described || described !== (await slot.getAttribute("id"))) fail(id + ": not described by its message (" + described + ")");
      await p.waitForTimeout(150);
      if (seen.n !== before) fail(id + " = '" + value + "': a computation was requested from it");
      return msg;
    };
    const screen = async (want) => { if (!(await p.isVisible("#screen-" + want))) fail("left the " + want + " screen"); };
    // the dead time: blank, letters, 1e400, a decimal comma (once read as 01 = 1 s)
    for (const [v, w] of [["", /enter a number/], ["abc", /not a number/], ["1e400", /out of range/], ["0,1", /use a decimal point: 0\.1/]]) await refused("f-delay", v, w);
    await p.fill("#f-delay", "0");
    // a degree of 1.5 (once read as 1), a specification of 1e400 (once "no bound"), a comma in a list
    await refused("f-ac-deg", "1.5", /whole number/);
    await p.fill("#f-ac-deg", "0");
    await refused("f-sp-pm", "1e400", /out of range/);
    await refused("f-sp-pm", "50,5", /use a decimal point: 50\.5/);
    await p.fill("#f-sp-pm", "");
    await refused("f-gamma", "2,5, 2", /comma between digits/);
    await p.fill("#f-gamma", "2.5, 2");
    await screen("params");
    if (seen.n !== 0) fail("computations were requested from bad values: " + seen.n);
    await p.fill("#f-delay", "0,1");
    await refused("f-delay", "0,1", /use a decimal point/);
    await p.screenshot({ path: outDir + "/studio-refused.png" });
    await p.fill("#f-delay", "0");
    // corrected, the design is computed
    await p.click("#btn-start");
    await p.waitForSelector("#screen-design.on");
    // the design screen's value box: letters and blank once set the parameter to 0
    await p.click('tr[data-key="cdm.bc.1"]');
    const k0 = await cell(p, "cdm.bc.1");
    const n0 = seen.n;
    for (const [v, w] of [["abc", /not a number/], ["", /enter a number/], ["3,5", /use a decimal point: 3\.5/], ["1e400", /out of range/]]) {
      await p.fill("#ed-value", v);
      await p.press("#ed-value", "Enter");
      await p.waitForFunction(() => document.querySelector('[data-err="set.value"]').textContent.length > 0);
      const msg = await p.textContent('[data-err="set.value"]');
      if (!w.test(msg)) fail("value box '" + v + "': " + msg);
      if ((await p.getAttribute("#ed-value", "aria-invalid")) !== "true") fail("value box '" + v + "': not aria-invalid");
      await p.waitForTimeout(150);
      if (seen.n !== n0 || (await cell(p, "cdm.bc.1")) !== k0) fail("value box '" + v + "': the design was changed");
    }
    // ArrowUp steps by the step size (10 %), not by 1
    await p.click("#ed-bar span:nth-child(4)");
    await p.fill("#ed-value", k0);
    await p.focus("#ed-value");
    if ((await p.textContent('[data-err="set.value"]')) !== "") fail("the value box's error stays after it is corrected");
    await p.keyboard.press("ArrowUp");
    await current(p);
    await p.waitForFunction((k) => document.querySelector('tr[data-key="cdm.bc.1"] td.v').textContent !== k, k0);
    const up = Number(await cell(p, "cdm.bc.1"));
    if (Math.abs(up - 1.1 * Number(k0)) > 1e-4) fail("ArrowUp: " + k0 + " -> " + up + " (10 % expected)");
    await p.close();
  }

  // 9. Item 4: ten fast presses on a slow redraw (each answer delayed 400 ms) give ten steps; the requests
  // are coalesced and the screen says "stale" until the latest value is drawn.
  let p9;
  {
    const p = await fresh();
    p9 = p;
    await p.fill("#f-name", "coalesced presses");
    await p.click("#btn-start");
    await p.waitForSelector("#screen-design.on");
    const seen = computations(p);
    await p.route("**/api/evaluate", async (route) => { await new Promise((r) => setTimeout(r, 400)); await route.continue(); });
    await p.click('tr[data-key="cdm.bc.1"]');
    await p.click("#ed-bar span:nth-child(4)");
    const k0 = Number(await p.inputValue("#ed-value"));
    for (let i = 0; i < 10; i++) await p.click("#ed-plus", { delay: 0 });
    if ((await p.getAttribute("#d-figs", "data-state")) !== "stale") fail("no stale state while computing");
    if (!/stale/.test(await p.textContent("#status"))) fail("the status does not say stale");
    await current(p);
    const want = k0 * Math.pow(1.1, 10);
    const got = Number(await cell(p, "cdm.bc.1")), box = Number(await p.inputValue("#ed-value"));
    if (Math.abs(got - want) > 1e-4 * want || Math.abs(box - want) > 1e-6 * want) fail(`ten presses of +10 %: ${k0} -> ${got} (box ${box}), want ${want}`);
    const ctl = await p.textContent("#d-controller");
    if (!(ctl.match(/-?\d+(\.\d+)?(e-?\d+)?/g) || []).map(Number).some((x) => Math.abs(x - want) < 1e-6 * want)) fail("the drawn controller is not the latest value " + want + ": " + ctl);
    if (seen.n >= 10) fail("ten presses sent " + seen.n + " requests (not coalesced)");
    console.log(`coalescing: 10 presses, ${seen.n} requests, ${k0} -> ${got}`);
    await p.unroute("**/api/evaluate");
  }

  // 10. Item 5: a reload with unsaved changes is warned about (and can be cancelled); saved, it is not.
  {
    const p = p9;
    const k = await cell(p, "cdm.bc.1");
    const dialog = p.waitForEvent("dialog");
    await p.evaluate(() => setTimeout(() => location.reload(), 0));
    const d = await dialog;
    if (d.type() !== "beforeunload") fail("a " + d.type() + " dialog instead of the unload warning");
    await d.dismiss();
    await p.waitForTimeout(300);
    if (!(await p.isVisible("#screen-design.on")) || (await cell(p, "cdm.bc.1")) !== k) fail("the work was lost after the warning was cancelled");
    await p.click("#btn-save");
    await p.waitForFunction(() => /saved as #\d+/.test(document.getElementById("status").textContent));
    let warned = false;
    const onDialog = (x) => { warned = true; x.accept(); };
    p.on("dialog", onDialog);
    await p.reload();
    await p.waitForFunction(() => document.getElementById("status").textContent === "ready");
    p.off("dialog", onDialog);
    if (warned) fail("a saved design warned on reload");
  }

  // 11. Item 5: renaming the open design, then Save, updates the same record (no duplicate).
  {
    const p = p9;
    await p.click("#tab-results");
    await p.waitForFunction(() => document.querySelectorAll("#r-table tr[data-id]").length >= 1);
    const count = async () => (await p.$$("#r-table tr[data-id]")).length;
    const n = await count();
    const row = p.locator("#r-table tr[data-id]", { hasText: "coalesced presses" });
    const id = await row.getAttribute("data-id");
    await row.locator('button[data-a="open"]').click();
    await p.waitForSelector("#screen-design.on");
    await p.click("#tab-results");
    await p.waitForFunction(() => document.querySelectorAll("#r-table tr[data-id]").length >= 1);
    p.once("dialog", (x) => x.accept("renamed motor"));
    await p.locator('#r-table tr[data-id="' + id + '"] button[data-a="rename"]').click();
    await p.waitForFunction((i) => (document.querySelector('#r-table tr[data-id="' + i + '"] b') || {}).textContent === "renamed motor", id);
    await p.click("#tab-design");
    if ((await p.textContent("#d-name")) !== "renamed motor") fail("the open design's name is not the new one");
    await typeValue(p, "cdm.bc.1", "3.5");
    await p.waitForFunction(() => document.querySelector('tr[data-key="cdm.bc.1"] td.v').textContent === "3.5");
    await p.click("#btn-save");
    await p.waitForFunction(() => /saved as #\d+/.test(document.getElementById("status").textContent));
    const st = await p.textContent("#status");
    if (!st.includes("#" + id + " ")) fail("rename then Save wrote another record: " + st + " (open #" + id + ")");
    await p.click("#tab-results");
    await p.waitForFunction((i) => !!document.querySelector('#r-table tr[data-id="' + i + '"]'), id);
    if ((await count()) !== n) fail("rename then Save made a duplicate: " + n + " -> " + (await count()));
    const names = await p.$$eval("#r-table tr[data-id] b", (bs) => bs.map((b) => b.textContent));
    if (names.filter((x) => x === "renamed motor").length !== 1 || names.includes("coalesced presses")) fail("list after rename and save: " + names.join(" | "));
  }

  // 12. Item 5: the runtime export of an improper controller shows the server's reason; the sample time
  // is a field, read strictly; a valid export downloads.
  {
    const p = p9;
    const id = await p.locator("#r-table tr[data-id]", { hasText: "renamed motor" }).getAttribute("data-id");
    const exports = { n: 0 };
    p.on("request", (r) => { if (/\/export\?/.test(r.url())) exports.n++; });
    const btn = (f) => p.locator('#r-table tr[data-id="' + id + '"] button[data-a="export"][data-format="' + f + '"]');
    await p.fill("#r-ts", "0,01");
    await btn("runtime").click();
    await p.waitForFunction(() => document.querySelector('[data-err="ts"]').textContent.length > 0);
    if (!/use a decimal point: 0\.01/.test(await p.textContent('[data-err="ts"]'))) fail("Ts 0,01: " + (await p.textContent('[data-err="ts"]')));
    if ((await p.getAttribute("#r-ts", "aria-invalid")) !== "true") fail("Ts: not aria-invalid");
    await p.fill("#r-ts", "0");
    await btn("runtime").click();
    await p.waitForFunction(() => /positive/.test(document.querySelector('[data-err="ts"]').textContent));
    if (exports.n !== 0) fail("an export was requested with a bad sample time");
    await p.fill("#r-ts", "0.005");
    await btn("runtime").click();
    await p.waitForFunction(() => document.getElementById("r-export-msg").textContent.length > 0);
    const why = await p.textContent("#r-export-msg");
    if (!/improper/.test(why)) fail("the runtime export's refusal is not shown with its reason: " + why);
    if (!(await p.isVisible("#r-export-msg"))) fail("the export message is hidden");
    console.log("runtime export refused: " + why);
    const dl = p.waitForEvent("download");
    await btn("toml").click();
    const file = await dl;
    if (!/\.toml$/.test(file.suggestedFilename())) fail("TOML download: " + file.suggestedFilename());
    if (exports.n !== 2) fail("exports requested: " + exports.n);
    await p.close();
  }

  // ---------------------------------------------------------------------------------------------------
  // Issue 18 item 6: plots readable at laptop widths (1280 x 800 and 1024 x 768).
  // The figures are the core's figure model drawn by the page at its own size.
  const panel = (p, fig, i) => p.locator("#" + fig + ' g.panel[data-panel="' + i + '"]');
  const range = async (p, fig, i) => {
    const g = panel(p, fig, i);
    return { x0: Number(await g.getAttribute("data-x0")), x1: Number(await g.getAttribute("data-x1")), y0: Number(await g.getAttribute("data-y0")), y1: Number(await g.getAttribute("data-y1")) };
  };
  // label boxes of a figure that must not overlap: marker labels against each other, reference-line
  // labels and legends
  const overlapsIn = (p, fig) => p.$$eval("#" + fig + " svg.plot g.panel", (gs) => {
    const bad = [];
    for (const g of gs) {
      const boxes = [...g.querySelectorAll("text.marker-label, text.note, g.legend > rect")].map((e) => { const r = e.getBoundingClientRect(); return { r, t: e.textContent || "legend", m: e.classList.contains("marker-label") }; });
      for (let i = 0; i < boxes.length; i++) for (let j = i + 1; j < boxes.length; j++) {
        const a = boxes[i].r, b = boxes[j].r;
        if (!(boxes[i].m || boxes[j].m)) continue;
        if (a.left < b.right - 1 && b.left < a.right - 1 && a.top < b.bottom - 1 && b.top < a.bottom - 1) bad.push(boxes[i].t + " / " + boxes[j].t);
      }
    }
    return bad;
  });
  const checkReadable = async (p, where) => {
    // every text of every figure at least 11 px (the computed style), tick labels included
    const sizes = await p.$$eval("#d-figs svg.plot text", (ts) => ts.map((t) => [t.textContent, parseFloat(getComputedStyle(t).fontSize), t.classList.contains("tick")]));
    if (sizes.filter((x) => x[2]).length < 30) fail(where + ": only " + sizes.length + " texts in the figures");
    const small = sizes.filter(([, px]) => !(px >= 11));
    if (small.length) fail(where + ": texts below 11 px: " + JSON.stringify(small.slice(0, 5)));
    // no figure wider than its box
    const wide = await p.$$eval("#d-figs .fig", (fs) => fs.filter((f) => { const s = f.querySelector("svg.plot"); return s && s.getBoundingClientRect().right > f.getBoundingClientRect().right + 1; }).map((f) => f.id));
    if (wide.length) fail(where + ": figures wider than their boxes: " + wide.join(", "));
    // log axes: 1 is labelled 1, never "0"
    const logs = await p.$$eval('#d-figs g.panel[data-log-x="1"]', (gs) => gs.map((g) => ({ x0: Number(g.dataset.x0), x1: Number(g.dataset.x1), labels: [...g.querySelectorAll("text.tick-x")].map((t) => t.textContent) })));
    if (!logs.length) fail(where + ": no log axis");
    for (const l of logs) {
      if (l.labels.includes("0")) fail(where + ": a log axis labelled 0: " + l.labels.join(" "));
      if (l.x0 < 0.9 && l.x1 > 1.1 && !l.labels.includes("1")) fail(where + ": a log axis over 1 without the label 1: " + l.labels.join(" "));
    }
    for (const f of ["fig-diagram", "fig-step", "fig-bode", "fig-roots"]) {
      const o = await overlapsIn(p, f);
      if (o.length) fail(where + ": overlapping labels in " + f + ": " + o.join("; "));
    }
    // the root map: every root whole inside its frame, the imaginary axis in view
    const roots = await p.$$eval("#fig-roots g.panel", (gs) => gs.map((g) => { const f = g.querySelector("rect.frame").getBoundingClientRect(); return { x0: Number(g.dataset.x0), x1: Number(g.dataset.x1), out: [...g.querySelectorAll("path.line")].filter((e) => { const r = e.getBoundingClientRect(); return r.left < f.left || r.right > f.right || r.top < f.top || r.bottom > f.bottom; }).length, n: g.querySelectorAll("path.line").length }; }));
    if (!roots.length || roots[0].n < 3 || roots[0].out || !(roots[0].x0 < 0 && roots[0].x1 > 0)) fail(where + ": the root map: " + JSON.stringify(roots));
  };
  for (const [w, h] of [[1280, 800], [1024, 768]]) {
    const where = w + "x" + h;
    const p = await browser.newPage({ viewport: { width: w, height: h } });
    await ready(p);
    await p.click("#btn-start");
    await p.waitForSelector("#screen-design.on");
    await checkReadable(p, where + " seed 003");
    // the stability limits gamma_i* of seed 003 lie between 0.35 and 0.5: a gamma tick below 1
    const gticks = await p.$$eval('#fig-diagram g.panel[data-panel="1"] text.tick-y', (ts) => ts.map((t) => Number(t.textContent)));
    if (!gticks.some((v) => v > 0 && v < 1)) fail(where + ": no gamma tick below 1: " + gticks.join(" "));
    // the step panels span the response (1.5 x the later of settling and the peak), not 14 s
    const m = await p.evaluate(() => state.ev.metrics);
    const sr = await range(p, "fig-step", 0);
    if (sr.x1 > 1.5 * Math.max(m.settling_time, m.peak_time) * 1.01 || sr.x1 < m.settling_time) fail(where + ": the step spans " + sr.x1 + " s for a settling time of " + m.settling_time);
    // the disturbance panel has its own markers, not the reference's
    const dl = await p.$$eval('#fig-step g.panel[data-panel="1"] text.marker-label', (ts) => ts.map((t) => t.textContent));
    if (!dl.some((t) => t.startsWith("largest deviation")) || dl.some((t) => t.startsWith("peak") || t.startsWith("settled"))) fail(where + ": the disturbance markers: " + dl.join(" | "));
    // hover: a read-out of the nearest value
    const frameBox = async () => { const l = p.locator('#fig-step g.panel[data-panel="0"] rect.frame'); await l.scrollIntoViewIfNeeded(); return l.boundingBox(); };
    let frame = await frameBox();
    await p.mouse.move(frame.x + frame.width * 0.4, frame.y + frame.height * 0.5);
    await p.waitForFunction(() => { const r = document.querySelector("#fig-step .readout"); return r && r.style.display === "block" && /time \(s\) [\d.]+, output [\d.-]+/.test(r.textContent); });
    const readout = await p.textContent("#fig-step .readout");
    // zoom: the wheel narrows the time axis around the pointer, "reset zoom" restores it
    await p.mouse.wheel(0, -400);
    await p.waitForFunction((x) => Number(document.querySelector('#fig-step g.panel[data-panel="0"]').dataset.x1) < x - 1e-9, sr.x1);
    const zr = await range(p, "fig-step", 0);
    if (!(zr.x1 - zr.x0 < 0.9 * (sr.x1 - sr.x0))) fail(where + ": zoom: " + JSON.stringify([sr, zr]));
    // a change keeps the zoom while tuning; the previous design is the dashed baseline
    await p.click('tr[data-key="cdm.bc.1"]');
    await p.click("#ed-bar span:nth-child(4)");
    await p.click("#ed-plus");
    await current(p);
    await p.waitForFunction(() => document.querySelectorAll("#fig-step path.baseline").length >= 2);
    const zk = await range(p, "fig-step", 0);
    if (Math.abs(zk.x1 - zr.x1) > 1e-9) fail(where + ": the zoom was lost on a change");
    const dash = await p.$$eval("#d-figs path.baseline", (ps) => ps.map((e) => e.getAttribute("stroke-dasharray")));
    if (!dash.length || dash.some((d) => !d || d === "none")) fail(where + ": the baseline is not dashed: " + dash.join(","));
    for (const f of ["fig-step", "fig-bode", "fig-diagram"]) {
      if (!(await p.$$eval("#" + f + " .legend-base", (ts) => ts.map((t) => t.textContent))).includes("previous design")) fail(where + ": no baseline legend in " + f);
    }
    if ((await p.$$("#fig-roots circle.baseline")).length < 3) fail(where + ": the previous roots are not shown");
    frame = await frameBox();
    if (w === 1280) {
      await p.mouse.move(frame.x + frame.width * 0.3, frame.y + frame.height * 0.4);
      await p.waitForFunction(() => document.querySelector("#fig-step .readout").style.display === "block");
      await p.screenshot({ path: outDir + "/studio-tuning.png", fullPage: true });
    }
    // reset: back to the figure's own window (the changed design's)
    await p.click("#fig-step .zoomreset");
    await p.waitForFunction(() => Number(document.querySelector('#fig-step g.panel[data-panel="0"]').dataset.x1) === FIGS["fig-step"].fig.panels[0].x_range[1]);
    // double click resets too, drag pans
    frame = await frameBox();
    await p.mouse.move(frame.x + frame.width * 0.5, frame.y + frame.height * 0.5);
    await p.mouse.wheel(0, -400);
    await p.waitForSelector("#fig-step .zoomreset");
    const before = await range(p, "fig-step", 0);
    await p.mouse.move(frame.x + frame.width * 0.5, frame.y + frame.height * 0.5);
    await p.mouse.down();
    await p.mouse.move(frame.x + frame.width * 0.3, frame.y + frame.height * 0.5, { steps: 4 });
    await p.mouse.up();
    const panned = await range(p, "fig-step", 0);
    if (!(panned.x0 > before.x0)) fail(where + ": dragging did not pan: " + JSON.stringify([before, panned]));
    await p.dblclick('#fig-step g.panel[data-panel="0"] rect.frame');
    await p.waitForFunction(() => !document.querySelector("#fig-step .zoomreset"));
    console.log(where + ": readable, hover '" + readout + "', zoom " + sr.x1.toFixed(3) + " -> " + zr.x1.toFixed(3) + " s, baseline dashed");
    // a dead time: the phase is shown down to its region of interest (not to -1400 deg), the crossovers in view
    await p.click("#tab-params");
    await p.selectOption("#f-plant-mode", "expr");
    await p.fill("#f-expr", "exp(-1*s)/(0.1*s+1)");
    await p.selectOption("#f-method", "pid");
    await p.click("#btn-start");
    await p.waitForFunction(() => document.getElementById("d-controller").textContent.startsWith("kp"));
    await current(p);
    await checkReadable(p, where + " dead time");
    const ph = await range(p, "fig-bode", 1);
    const phLabels = await p.$$eval('#fig-bode g.panel[data-panel="1"] text.tick-y', (ts) => ts.map((t) => Number(t.textContent)));
    if (ph.y0 < -360 || Math.min(...phLabels) < -360) fail(where + ": the phase runs to " + ph.y0 + " deg (labels " + phLabels.join(" ") + ")");
    const phNotes = await p.$$eval('#fig-bode g.panel[data-panel="1"] text', (ts) => ts.map((t) => t.textContent));
    if (!phNotes.includes("-180 deg") || !phNotes.some((t) => /^PM /.test(t))) fail(where + ": the crossover or -180 deg line is not in view: " + phNotes.join(" | "));
    if (w === 1280) await p.screenshot({ path: outDir + "/studio-dead-time.png", fullPage: true });
    if (w === 1024) await p.screenshot({ path: outDir + "/studio-design-1024.png", fullPage: true });
    console.log(where + ": dead-time phase shown from " + ph.y0 + " deg");
    await p.close();
  }

  // Issue 18 item 7: messages and notes.
  {
    const p = await fresh();
    // no parser text for malformed requests (a value of the wrong type past column 500, a range of one
    // entry, a change without its value, a generic card's text for a number)
    const answers = await p.evaluate(async () => {
      const h = { "Content-Type": "application/json" }; // the session cookie authenticates the page
      const d = await (await fetch("/api/default", { headers: h })).json();
      const post = async (body) => (await (await fetch("/api/evaluate", { method: "POST", headers: h, body })).json()).error;
      const long = JSON.parse(JSON.stringify(d));
      long.name = "x".repeat(520);
      const s = JSON.stringify({ doc: long }).replace('"delay":0', '"delay":"abc"');
      const one = JSON.parse(JSON.stringify(d)); one.cdm.tau_range = [1];
      const ll = JSON.parse(JSON.stringify(d)); ll.method = "lead-lag"; ll.plant = { mode: "expr", expr: "exp(-0.1*s)/(s*(s+1))" }; ll.params = { wc_rad_s: "abc", pm_deg: 45 };
      return [await post(s), await post(JSON.stringify({ doc: one })), await post(JSON.stringify({ doc: d, set: { key: "cdm.tau" } })), await post(JSON.stringify({ doc: ll }))];
    });
    for (const a of answers) {
      if (!a || !a.message || !(a.fields || []).length) fail("a malformed request without a field: " + JSON.stringify(a));
      if (/expected (f64|f32|usize|u64|struct|a sequence|an array)|invalid (type|length|value)|line \d+ column \d+|`/.test(a.message)) fail("parser text in a message: " + a.message);
    }
    console.log("malformed requests: " + answers.map((a) => a.fields[0].field + ": " + a.fields[0].message).join(" | "));
    // gamma and tau errors beside their fields, not under the buttons
    await p.fill("#f-gamma", "2.5, 2, 2");
    await p.click("#btn-start");
    await p.waitForFunction(() => document.querySelector('[data-err="cdm.gamma"]').textContent.length > 0);
    if (!/give 2 stability indices/.test(await p.textContent('[data-err="cdm.gamma"]'))) fail("gamma: " + (await p.textContent('[data-err="cdm.gamma"]')));
    if ((await p.textContent("#params-error")) !== "") fail("the gamma error under the buttons: " + (await p.textContent("#params-error")));
    await p.fill("#f-gamma", "2.5, 2");
    await p.fill("#f-tau-lo", "1.5");
    await p.fill("#f-tau-hi", "1.5");
    await p.click("#btn-start");
    await p.waitForFunction(() => document.querySelector('[data-err="cdm.tau_range"]').textContent.length > 0);
    const tauMsg = await p.textContent('[data-err="cdm.tau_range"]');
    if (!/3 unknowns/.test(tauMsg) || (await p.textContent("#params-error")) !== "") fail("tau: '" + tauMsg + "' / '" + (await p.textContent("#params-error")) + "'");
    if ((await p.getAttribute("#f-tau-lo", "aria-invalid")) !== "true") fail("tau: not marked beside its field");
    await p.screenshot({ path: outDir + "/studio-target-error.png" });
    // seed 003's structure sets tau from the gammas: the row is a result with its reason, not a target
    // that always fails
    await p.fill("#f-tau-lo", "1");
    await p.fill("#f-tau-hi", "10");
    await p.click("#btn-start");
    await p.waitForSelector("#screen-design.on");
    if ((await p.textContent('tr[data-key="cdm.tau"] td.k')) !== "result") fail("the tau row: " + (await p.textContent('tr[data-key="cdm.tau"]')));
    await p.click('tr[data-key="cdm.tau"]');
    if (!(await p.isDisabled("#ed-plus")) || !(await p.isDisabled("#ed-value"))) fail("the tau row can be changed");
    if (!/unknowns/.test(await p.textContent("#ed-note"))) fail("the tau row has no reason: " + (await p.textContent("#ed-note")));
    await p.click('tr[data-key="cdm.gamma.0"]');
    if (await p.isDisabled("#ed-plus")) fail("gamma_1 is not adjustable");
    // a pole-placement design with tau_d < 0 has the core's note; an unstable one its margins marked
    await p.click("#tab-params");
    await p.selectOption("#f-plant-mode", "expr");
    await p.fill("#f-expr", "0.4*exp(-0.008*s)");
    await p.selectOption("#f-method", "pole-placement");
    await p.fill("#f-name", "unstable pole placement");
    await p.fill("#f-pole-hz", "80");
    await p.fill("#f-filter-hz", "0");
    await p.click("#btn-analyse");
    await p.waitForFunction(() => /tau_d = -/.test(document.getElementById("d-notes").textContent));
    if (!/derivative-filter constant tau_d = -[\d.e-]+ s is negative/.test(await p.textContent("#d-notes"))) fail("no tau_d note: " + (await p.textContent("#d-notes")));
    // that design (80 Hz) is also unstable: its margins are marked
    await p.waitForSelector("#screen-design.on");
    if ((await p.textContent("#d-verdict")) !== "UNSTABLE") fail("80 Hz: " + (await p.textContent("#d-verdict")));
    const mt = await p.$$eval("#d-metrics .metric", (ms) => ms.map((m) => [m.querySelector(":scope > span").textContent, m.querySelector("b").innerHTML]));
    for (const name of ["gain margin (dB)", "phase margin (deg)", "delay margin (s)"]) {
      const c = mt.find((x) => x[0] === name);
      if (!c || !c[1].includes("— (unstable)")) fail("an unstable loop's " + name + ": " + JSON.stringify(c));
    }
    if (!mt.find((x) => x[0] === "phase margin (deg)")[1].includes('class="greyed"')) fail("the unstable loop's phase margin is not shown greyed");
    if (!/not stability margins/.test(await p.textContent("#d-notes"))) fail("no note on the unstable loop's margins");
    await p.screenshot({ path: outDir + "/studio-unstable.png", fullPage: true });
    await p.click("#btn-save");
    await p.waitForFunction(() => /saved as #\d+/.test(document.getElementById("status").textContent));
    await p.click("#tab-results");
    await p.waitForFunction(() => [...document.querySelectorAll("#r-table tr[data-id]")].some((r) => r.textContent.includes("unstable pole placement")));
    const rowText = await p.locator("#r-table tr[data-id]", { hasText: "unstable pole placement" }).textContent();
    if (!rowText.includes("— (unstable)")) fail("the list shows an unstable loop's margins as numbers: " + rowText);
    // a Smith predictor: the delay margin of its loop next to its phase margin (not 0 s)
    await p.click("#tab-params");
    await p.fill("#f-expr", "exp(-1*s)/(s+1)");
    await p.selectOption("#f-method", "smith");
    await p.fill("#f-model", "");
    await p.click("#btn-analyse");
    await p.waitForFunction(() => /Smith/.test(document.getElementById("d-controller").textContent));
    const sm = await p.$$eval("#d-metrics .metric", (ms) => Object.fromEntries(ms.map((m) => [m.querySelector(":scope > span").textContent, m.querySelector("b").textContent])));
    if (sm["phase margin (deg)"] !== "68.19" || sm["delay margin (s)"] !== "2.3485") fail("Smith predictor: " + JSON.stringify(sm));
    console.log("Smith predictor: PM " + sm["phase margin (deg)"] + " deg, delay margin " + sm["delay margin (s)"] + " s");
    await p.close();
  }

  // 13. Item 2: a slow design ("IAE-optimal" on exp(-1e4 s)/(s + 1), ~8 s of a worker) shows its
  // progress and a Cancel button after 300 ms, its button disabled; meanwhile another tab lists and saves
  // at once; Cancel stops it on the server (the worker is freed); a newer request from the same tab
  // cancels the older one.
  {
    const p = await fresh();
    const q = await fresh();
    const health = async () => (await q.evaluate(async () => (await (await fetch("/api/health")).json()).computations));
    const runningIs = async (n, ms) => {
      const t0 = Date.now();
      for (;;) {
        const c = await health();
        if (c.running === n) return Date.now() - t0;
        if (Date.now() - t0 > ms) fail(c.running + " computations running after " + ms + " ms, " + n + " expected");
        await q.waitForTimeout(25);
      }
    };
    const answers = [];
    p.on("response", (r) => { if (/\/api\/(evaluate|optimize)/.test(r.url())) answers.push(r.status()); });
    const slow = async () => {
      await p.selectOption("#f-plant-mode", "expr");
      await p.fill("#f-expr", "exp(-1e4*s)/(s+1)");
      await p.selectOption("#f-method", "pid");
      await p.selectOption("#f-rule", "optimal");
      await p.click("#btn-start");
    };
    await slow();
    if (!(await p.$eval("#btn-start", (b) => b.disabled))) fail("the optimize button is not disabled while its request runs");
    await p.waitForSelector("#busy:not([hidden])", { timeout: 2000 });
    if (!/computing…/.test(await p.textContent("#busy"))) fail("no progress shown: " + (await p.textContent("#busy")));
    await runningIs(1, 3000);
    // the other tab: a design, saved, and the list, while the slow one runs
    let t0 = Date.now();
    await q.fill("#f-name", "saved beside a slow design");
    await q.click("#btn-start");
    await q.waitForSelector("#screen-design.on");
    await q.click("#btn-save");
    await q.waitForFunction(() => /saved as #\d+/.test(document.getElementById("status").textContent));
    const saveMs = Date.now() - t0;
    t0 = Date.now();
    await q.click("#tab-results");
    await q.waitForFunction(() => [...document.querySelectorAll("#r-table tr[data-id] b")].some((b) => b.textContent === "saved beside a slow design"));
    const listMs = Date.now() - t0;
    if (saveMs > 5000 || listMs > 3000) fail(`beside a slow design: design and save ${saveMs} ms, list ${listMs} ms`);
    if ((await health()).running !== 1) fail("the slow design ended before it could be cancelled");
    // Cancel: the server stops it
    t0 = Date.now();
    await p.click("#btn-cancel");
    await p.waitForFunction(() => document.getElementById("status").textContent === "cancelled");
    const freed = await runningIs(0, 3000);
    if (!(await p.isHidden("#busy"))) fail("the progress stays after Cancel");
    if (await p.$eval("#btn-start", (b) => b.disabled)) fail("the optimize button stays disabled after Cancel");
    if (!answers.includes(499)) fail("the cancelled request was not answered 499: " + answers.join(","));
    console.log(`cancel: beside a slow design, design + save ${saveMs} ms, list ${listMs} ms; Cancel freed the worker in ${Date.now() - t0} ms (${freed} ms after the page said cancelled)`);
    // a newer request from the same tab (the fast seed 003 design) cancels the older, slow one
    answers.length = 0;
    await slow();
    await runningIs(1, 3000);
    await p.selectOption("#f-plant-mode", "coeffs");
    await p.selectOption("#f-method", "cdm");
    t0 = Date.now();
    await p.click("#btn-analyse");
    await p.waitForSelector("#screen-design.on");
    await runningIs(0, 3000);
    if (!answers.includes(499) || !answers.includes(200)) fail("newer request: answers " + answers.join(","));
    if (!(await p.textContent("#d-controller")).includes("Bc")) fail("the newer design is not the one drawn");
    console.log(`a newer request from the tab: the older cancelled, all workers free ${Date.now() - t0} ms after it`);
    await p.close();
    await q.close();
  }

  // 6. The API refuses a request without the token (the browser cannot forge Host; the Rust tests do): the
  // page holds no token (its URL lost it on the first visit), its session cookie is HttpOnly, and a
  // request without the cookie is refused.
  const status = await page.evaluate(async () => (await fetch("/api/designs", { credentials: "omit" })).status);
  if (status !== 401) fail("a request without the token answered " + status);
  const where = await page.evaluate(() => ({ search: location.search, cookie: document.cookie }));
  if (where.search !== "" || /seigyo_session/.test(where.cookie)) fail("the token or the session is visible to the page: " + JSON.stringify(where));
  if (errors.length) fail(errors.join("\n"));
  console.log("e2e ok: " + names.length + " designs listed");
} catch (e) {
  // the page that failed is the last one opened
  const pages = browser.contexts().flatMap((c) => c.pages());
  if (pages.length) await pages[pages.length - 1].screenshot({ path: outDir + "/studio-failure.png", fullPage: true }).catch(() => {});
  throw e;
} finally {
  await browser.close();
}

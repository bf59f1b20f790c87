// Browser test of the web forms: headless Chromium (Debian's package) driven by
// playwright-core. Starts the debug `deckvib-server` on a free port with a fresh SQLite
// database and its in-process workers, then:
//   1. creates a cabin through the form, runs a modal analysis, sees the frequency table and a
//      rendered plot (an SVG with marks);
//   2. types a negative mass and sees the API's error beside the mass field; types stiffnesses
//      as people do (a decimal comma, an ambiguous 1,200, the wheel over a focused field) and
//      sees what each was read as, or why not, beside it; archives a cabin, a vessel and a
//      spectrum from their pages;
//   3. uploads a measured spectrum as CSV (a bad cell shown by line and column, then a good file);
//   4. opens the job's report.html with every network request but the page itself blocked;
//   5. on a second server that requires keys: the page says a key is needed, takes one in the
//      header's key field, and then shows who the server takes the user for and the cabins.
// A screenshot of each page goes to $SCREENSHOT_DIR (default target/browser-screenshots).
// Usage: node web/tests/forms.mjs [path/to/deckvib-server]
import { execFileSync, spawn } from "node:child_process";
import { mkdtempSync, mkdirSync, rmSync } from "node:fs";
import { createServer } from "node:net";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { chromium } from "playwright-core";

const root = resolve(new URL("../..", import.meta.url).pathname);
const target = process.env.CARGO_TARGET_DIR || join(root, "target");
const bin = process.argv[2] || join(target, "debug", "deckvib-server");
const shots = process.env.SCREENSHOT_DIR || join(target, "browser-screenshots");
mkdirSync(shots, { recursive: true });

const port = await new Promise((ok) => { const s = createServer().listen(0, "127.0.0.1", () => { const p = s.address().port; s.close(() => ok(p)); }); });
const dir = mkdtempSync(join(tmpdir(), "deckvib-browser-"));
const server = spawn(bin, [], { env: { ...process.env, DECKVIB_BIND: `127.0.0.1:${port}`, DECKVIB_DATABASE_URL: `sqlite://${dir}/db.sqlite?mode=rwc`, DECKVIB_WORKERS: "2", DECKVIB_LOG: "warn" }, stdio: ["ignore", "inherit", "inherit"] });
const base = `http://127.0.0.1:${port}`;
for (let i = 0; ; i++) {
  try { if ((await fetch(`${base}/health`)).ok) break; } catch (_) { /* not yet */ }
  if (i > 200) throw new Error("the server did not start");
  await new Promise((r) => setTimeout(r, 100));
}

const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: ["--no-sandbox"] });
let failures = 0;
async function test(name, fn, viewport = { width: 1280, height: 900 }) {
  const context = await browser.newContext({ viewport });
  const page = await context.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  // A 4xx the test provokes is logged by the browser as a failed resource load: not an error of the page.
  page.on("console", (m) => { if (m.type() === "error" && !m.text().startsWith("Failed to load resource")) errors.push(m.text()); });
  try {
    await fn(page);
    if (errors.length) throw new Error(`errors in the page: ${errors.join(" | ")}`);
    console.log(`ok      ${name}`);
  } catch (e) {
    failures++;
    console.log(`FAILED  ${name}: ${e.stack || e}`);
  } finally {
    await page.screenshot({ path: join(shots, `${name}.png`), fullPage: true }).catch(() => {});
    await context.close();
  }
}
const byPointer = (page, p) => page.locator(`[data-pointer="${p}"]`);
let jobId = null;
/** The cabin picture's labels, as drawn (real font metrics): none overlaps another, and every
 * one lies inside the picture. */
async function labelsApart(page) {
  const bad = await page.locator(".picture svg").evaluate((svg) => {
    const vb = svg.viewBox.baseVal;
    const boxes = [...svg.querySelectorAll("text")].map((t) => ({ text: t.textContent, b: t.getBBox() }));
    const out = [];
    for (const { text, b } of boxes) if (b.x < vb.x - 0.5 || b.y < vb.y - 0.5 || b.x + b.width > vb.x + vb.width + 0.5 || b.y + b.height > vb.y + vb.height + 0.5) out.push(`${text} outside`);
    for (let i = 0; i < boxes.length; i++) for (let j = 0; j < i; j++) {
      const [p, q] = [boxes[i].b, boxes[j].b];
      if (p.x < q.x + q.width - 0.5 && q.x < p.x + p.width - 0.5 && p.y < q.y + q.height - 0.5 && q.y < p.y + p.height - 0.5) out.push(`${boxes[i].text} over ${boxes[j].text}`);
    }
    return out;
  });
  if (bad.length) throw new Error(`cabin picture labels: ${bad.join(" | ")}`);
}
/** Waits until every plot of the page has rendered (an SVG) or failed (its error, thrown). */
async function plotsRendered(page) {
  await page.waitForFunction(() => {
    const figs = [...document.querySelectorAll("figure.plot")];
    return figs.length > 0 && figs.every((f) => f.querySelector("svg.marks, .alert"));
  }, null, { timeout: 20_000 });
  const bad = await page.locator("figure.plot .alert").allTextContents();
  if (bad.length) throw new Error(`plots failed to render: ${bad.join(" | ")}`);
}

await test("cabin-form-modal-analysis", async (page) => {
  await page.goto(`${base}/#/cabins/new`);
  await byPointer(page, "/name").fill("Browser cabin");
  await byPointer(page, "/mass_kg").fill("4000");
  // The form starts with the example's four mounts; remove one and add it back by hand.
  await page.getByRole("button", { name: "remove mount 4" }).click();
  await page.getByRole("button", { name: "Add mount" }).click();
  await byPointer(page, "/mounts/3/name").fill("ar");
  for (const [j, v] of ["-1.2", "-1", "0"].entries()) await byPointer(page, `/mounts/3/position_m/${j}`).fill(v);
  for (const [j, v] of ["400000", "400000", "1000000"].entries()) await byPointer(page, `/mounts/3/stiffness_n_per_m/${j}`).fill(v);
  // The picture follows the input: four mounts drawn in each view.
  const drawn = await page.locator(".picture svg circle.mount").count();
  if (drawn !== 8) throw new Error(`picture shows ${drawn} mount marks, expected 8 (4 per view)`);
  await labelsApart(page);
  // Mounts close together (a narrow cabin) still get labels that never print over each other.
  for (const [i, y] of ["0.3", "-0.3", "0.3", "-0.3"].entries()) await byPointer(page, `/mounts/${i}/position_m/1`).fill(y);
  await labelsApart(page);
  for (const [i, y] of ["1", "-1", "1", "-1"].entries()) await byPointer(page, `/mounts/${i}/position_m/1`).fill(y);
  await page.getByRole("button", { name: "Create cabin" }).click();
  await page.waitForURL(/#\/cabins\/[0-9a-f-]{36}$/);
  await page.getByRole("link", { name: "Run an analysis" }).click();
  await page.waitForURL(/#\/jobs\/new/);
  await byPointer(page, "/kind").selectOption("modal");
  await page.getByRole("button", { name: "Run" }).click();
  await page.waitForURL(/#\/jobs\/[0-9a-f-]{36}$/);
  jobId = page.url().split("/").pop();
  await page.locator(".status.succeeded").waitFor({ timeout: 60_000 });
  const freqs = await page.locator("table.modes td.frequency").allTextContents();
  if (freqs.length !== 6) throw new Error(`mode table has ${freqs.length} rows`);
  // Compare with the API's numbers: the page shows the report, not numbers of its own.
  const rep = await (await fetch(`${base}/api/v1/jobs/${jobId}/report`)).json();
  rep.result.modes.forEach((m, i) => {
    const shown = Number(freqs[i]);
    if (!(Math.abs(shown - m.frequency_hz) <= 5e-4 * m.frequency_hz)) throw new Error(`mode ${i + 1}: page ${shown}, report ${m.frequency_hz}`);
  });
  // A rendered plot: vega-embed's SVG with marks in it.
  await plotsRendered(page);
  const marks = await page.locator(".plot svg.marks g.mark-rect path, .plot svg.marks g.mark-line path, .plot svg.marks g.mark-symbol path").count();
  if (marks === 0) throw new Error("the plots have no marks");
  const plotsShown = await page.locator(".plot svg.marks").count();
  if (plotsShown !== rep.plots.length) throw new Error(`${plotsShown} plots rendered, the report has ${rep.plots.length}`);
  // The report links back to its cabin.
  const job = await (await fetch(`${base}/api/v1/jobs/${jobId}`)).json();
  const back = await page.locator("a.cabin-link").getAttribute("href");
  if (!job.cabin_id || back !== `#/cabins/${job.cabin_id}`) throw new Error(`no link back to the cabin ${job.cabin_id}: ${back}`);
  // The analyses list names the job by its whole id and its cabin by name, at local time.
  await page.goto(`${base}/#/jobs`);
  const row = page.locator("table.jobs tbody tr", { hasText: jobId });
  await row.waitFor();
  const text = await row.textContent();
  if (!text.includes("Browser cabin (revision 1)")) throw new Error(`the job's row does not name its cabin: ${text}`);
  const when = await row.locator("time").evaluate((t) => [t.getAttribute("datetime"), t.textContent]);
  if (when[1] === when[0] || !when[1]) throw new Error(`the creation time is not shown as local time: ${when}`);
});

await test("negative-mass-field-error", async (page) => {
  await page.goto(`${base}/#/cabins/new`);
  await byPointer(page, "/name").fill("Bad cabin");
  await byPointer(page, "/mass_kg").fill("-5");
  // By keyboard: Enter in a field submits the form, as in any native form.
  await byPointer(page, "/mass_kg").press("Enter");
  const mass = byPointer(page, "/mass_kg");
  await page.locator(".field-error").first().waitFor();
  if ((await mass.getAttribute("aria-invalid")) !== "true") throw new Error("mass is not marked invalid");
  const msg = await page.locator(`#${await mass.getAttribute("aria-describedby")}`).textContent();
  if (!/> 0|positive/.test(msg)) throw new Error(`message beside the mass: ${msg}`);
  // Beside the field: the message sits in the mass field's own box.
  const inBox = await mass.evaluate((el) => !!el.closest(".field").querySelector(".field-error"));
  if (!inBox) throw new Error("the error is not beside the mass field");
  if (!page.url().endsWith("#/cabins/new")) throw new Error("navigated away on a rejected cabin");
  const list = await (await fetch(`${base}/api/v1/cabins`)).json();
  if (list.items.some((c) => c.spec.name === "Bad cabin")) throw new Error("the rejected cabin was stored");
}, { width: 820, height: 1180 });

await test("stiffness-entry", async (page) => {
  // The ways a stiffness went 10× wrong unseen (issue 23): a decimal comma read as a thousands
  // separator, the mouse wheel over a focused field, boxes too narrow to show the digits.
  await page.goto(`${base}/#/cabins/new`);
  // After the load: no frame around the page's content, a favicon of its own, and "Import
  // JSON" reachable by keyboard (it opens the file chooser).
  const frame = await page.locator("main").evaluate((m) => [document.activeElement === m, getComputedStyle(m).outlineStyle]);
  if (!frame[0]) throw new Error("the page's content does not have the focus after the load");
  if (frame[1] !== "none") throw new Error(`the focused page has a ${frame[1]} outline`);
  const icon = await page.locator("link[rel=icon]").getAttribute("href");
  const iconRes = await fetch(`${base}${icon}`);
  if (icon !== "/assets/favicon.svg" || !iconRes.ok || !iconRes.headers.get("content-type").startsWith("image/svg+xml")) throw new Error(`no favicon: ${icon}`);
  const chooser = page.waitForEvent("filechooser", { timeout: 5_000 });
  await page.getByRole("button", { name: "Import JSON" }).focus();
  await page.keyboard.press("Enter");
  await chooser;
  await byPointer(page, "/name").fill("Entry cabin");
  const kz = byPointer(page, "/mounts/0/stiffness_n_per_m/2");
  const echo = async (loc) => (await loc.evaluate((el) => el.parentElement.querySelector(".echo").textContent)).trim();
  // An unambiguous decimal comma is read as one, and the parsed value is echoed with its unit.
  await kz.fill("1,2e6");
  if (await echo(kz) !== "= 1.2 × 10⁶ N/m") throw new Error(`echo of 1,2e6: ${await echo(kz)}`);
  // What each way of writing a number is read as (or why not), as the field's echo says it.
  for (const [typed, shown] of [
    ["12000000", "= 12 × 10⁶ N/m"], ["1 200 000", "= 1.2 × 10⁶ N/m"], ["1.2E6", "= 1.2 × 10⁶ N/m"],
    ["999999", "= 999.999 × 10³ N/m"], ["999999.9", "= 1 × 10⁶ N/m"], ["0,500", "= 500 × 10⁻³ N/m"],
    ["-,5", "= -500 × 10⁻³ N/m"], ["4000,5", "= 4.0005 × 10³ N/m"], ["0", "= 0 N/m"], ["2.5e-5", "= 25 × 10⁻⁶ N/m"],
    ["1,500e3", /could be 1\.500e3 or 1500e3/], ["1,200,000", /thousands separators/],
    ["1.200,5", /mixes a comma and a point/], ["12e", /is not a number/], ["1e400", /too large/],
  ]) {
    await kz.fill(typed);
    const got = await echo(kz);
    if (typeof shown === "string" ? got !== shown : !shown.test(got)) throw new Error(`echo of ${typed}: ${got}`);
  }
  // The wheel over a focused field changes nothing.
  await kz.fill("1.2e6");
  await kz.focus();
  await kz.hover();
  await page.mouse.wheel(0, -300);
  await page.mouse.wheel(0, 300);
  if (await kz.inputValue() !== "1.2e6") throw new Error(`the wheel changed kz to ${await kz.inputValue()}`);
  // Wide enough for 1.234e6: the text fits the box.
  await kz.fill("1.234e6");
  const fits = await kz.evaluate((el) => el.scrollWidth <= el.clientWidth);
  if (!fits) throw new Error("1.234e6 does not fit the kz box");
  // Ambiguous or malformed numbers are refused at their fields, all at once, and nothing is stored.
  await kz.fill("1,200");
  const kx = byPointer(page, "/mounts/1/stiffness_n_per_m/0");
  await kx.fill("4e5e");
  await byPointer(page, "/mass_kg").fill("4.000,5");
  // Required numbers left empty are named at their fields in the same pass, in plain words.
  const y2 = byPointer(page, "/mounts/2/position_m/1");
  const cogZ = byPointer(page, "/cog_m/2");
  await y2.fill("");
  await cogZ.fill("");
  await page.getByRole("button", { name: "Create cabin" }).click();
  await page.locator(".field-error").nth(4).waitFor();
  const msgs = await page.locator(".field-error").allTextContents();
  if (msgs.length !== 5) throw new Error(`expected 5 field errors, got ${msgs.length}: ${msgs.join(" | ")}`);
  if (!/could be 1\.200 or 1200/.test(msgs.join(" "))) throw new Error(`no ambiguity message: ${msgs.join(" | ")}`);
  if (msgs.filter((m) => m === "required: give a number").length !== 2) throw new Error(`empty required fields: ${msgs.join(" | ")}`);
  if (/invalid type|expected f64/.test(msgs.join(" "))) throw new Error(`a parser's message reached the page: ${msgs.join(" | ")}`);
  await y2.fill("1");
  await cogZ.fill("1.2");
  for (const loc of [kz, kx, byPointer(page, "/mass_kg")]) {
    if ((await loc.getAttribute("aria-invalid")) !== "true") throw new Error(`${await loc.getAttribute("data-pointer")} is not marked invalid`);
  }
  const none = await (await fetch(`${base}/api/v1/cabins`)).json();
  if (none.items.some((c) => c.spec.name === "Entry cabin")) throw new Error("a cabin with unreadable numbers was stored");
  // Mended, it is stored with the numbers as typed.
  await kz.fill("1,2e6");
  await kx.fill("4e5");
  await byPointer(page, "/mass_kg").fill("4000,5");
  await page.getByRole("button", { name: "Create cabin" }).click();
  await page.waitForURL(/#\/cabins\/[0-9a-f-]{36}$/);
  const id = page.url().split("/").pop();
  const stored = await (await fetch(`${base}/api/v1/cabins/${id}`)).json();
  if (stored.spec.mounts[0].stiffness_n_per_m[2] !== 1.2e6) throw new Error(`kz stored as ${stored.spec.mounts[0].stiffness_n_per_m[2]}`);
  if (stored.spec.mounts[1].stiffness_n_per_m[0] !== 4e5) throw new Error(`kx stored as ${stored.spec.mounts[1].stiffness_n_per_m[0]}`);
  if (stored.spec.mass_kg !== 4000.5) throw new Error(`mass stored as ${stored.spec.mass_kg}`);
  // Archived from its page after a confirmation: no longer listed, kept with its revisions.
  page.once("dialog", (d) => d.accept());
  await page.getByRole("button", { name: "Archive" }).click();
  await page.waitForURL(/#\/cabins$/);
  const after = await (await fetch(`${base}/api/v1/cabins/${id}`)).json();
  if (after.archived !== true) throw new Error(`not archived: ${JSON.stringify(after.archived)}`);
  const listed = await (await fetch(`${base}/api/v1/cabins`)).json();
  if (listed.items.some((c) => c.id === id)) throw new Error("an archived cabin is still listed");
});

await test("archive-vessel-and-spectrum", async (page) => {
  // The other stored records are archived from their pages the same way.
  const post = async (path, body) => (await fetch(`${base}${path}`, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) })).json();
  const vessel = await post("/api/v1/vessels", { name: "Old dredger", vessel_type: "cutter_suction_dredger", length_overall_m: 86, beam_m: 17, depth_m: 4.8, draught_m: 3.2 });
  const sea = await post("/api/v1/spectra", { name: "Old sea", kind: "jonswap", hs_m: 1.5, tp_s: 7 });
  for (const [what, rec] of [["vessels", vessel], ["spectra", sea]]) {
    if (!rec.id) throw new Error(`${what}: not created: ${JSON.stringify(rec)}`);
    await page.goto(`${base}/#/${what}/${rec.id}`);
    page.once("dialog", (d) => d.accept());
    await page.getByRole("button", { name: "Archive" }).click();
    await page.waitForURL(new RegExp(`#/${what}$`));
    const after = await (await fetch(`${base}/api/v1/${what}/${rec.id}`)).json();
    if (after.archived !== true) throw new Error(`${what}: not archived: ${JSON.stringify(after)}`);
  }
});

await test("vessel-spectrum-transmissibility-pages", async (page) => {
  // The other forms on a tablet: a vessel with a source, a sea state, a transmissibility job.
  await page.goto(`${base}/#/vessels/new`);
  await byPointer(page, "/name").fill("Browser dredger");
  for (const [k, v] of [["length_overall_m", "86"], ["beam_m", "17"], ["depth_m", "4.8"], ["draught_m", "3.2"]]) await byPointer(page, `/${k}`).fill(v);
  await page.getByRole("button", { name: "Add source" }).click();
  await byPointer(page, "/sources/1/name").fill("dredge pump");
  await page.getByRole("button", { name: "Create vessel" }).click();
  await page.waitForURL(/#\/vessels\/[0-9a-f-]{36}$/);
  await plotsRendered(page);
  await page.screenshot({ path: join(shots, "vessel.png"), fullPage: true });
  await page.goto(`${base}/#/spectra`);
  // A hash change: the vessel page's own /name field is there until the spectra page replaces it.
  await page.getByRole("button", { name: "Create sea state" }).waitFor();
  await byPointer(page, "/name").fill("Hs 2 m, Tp 8 s");
  await page.getByRole("button", { name: "Create sea state" }).click();
  await page.waitForURL(/#\/spectra\/[0-9a-f-]{36}$/);
  await plotsRendered(page);
  if (!/m0/.test(await page.locator("main").textContent())) throw new Error("no statistics on the spectrum page");
  await page.screenshot({ path: join(shots, "spectrum.png"), fullPage: true });
  await page.goto(`${base}/#/jobs/new`);
  await byPointer(page, "/kind").selectOption("transmissibility");
  await page.getByRole("button", { name: "Run" }).click();
  await page.waitForURL(/#\/jobs\/[0-9a-f-]{36}$/);
  await page.locator(".status.succeeded").waitFor({ timeout: 60_000 });
  await plotsRendered(page);
  await page.goto(`${base}/#/jobs`);
  await page.locator("td .status").first().waitFor();
  // A bad parameter comes back beside the parameters with its pointer.
  await page.goto(`${base}/#/jobs/new`);
  await byPointer(page, "/kind").selectOption("transmissibility");
  await page.locator("#job-params").fill('{"frequencies_hz": {"start": -1, "stop": 10, "points": 5}}');
  await page.getByRole("button", { name: "Run" }).click();
  await page.locator(".field-error").first().waitFor();
  const msg = await page.locator(".field-error").first().textContent();
  if (!msg.includes("/frequencies_hz")) throw new Error(`parameter error: ${msg}`);
}, { width: 1024, height: 1366 });

await test("measured-spectrum-csv-upload", async (page) => {
  // The upload sends the file as text/csv with its metadata in the query string (the one
  // request the generated types leave untyped); a bad cell comes back by line and column.
  await page.goto(`${base}/#/spectra`);
  await byPointer(page, "/query/name").fill("Browser CSV");
  await byPointer(page, "/query/metric").selectOption("amplitude");
  await page.locator("#csv-file").setInputFiles({ name: "bad.csv", mimeType: "text/csv", buffer: Buffer.from("f,value\n1,0.5\n2,x\n") });
  await page.getByRole("button", { name: "Upload" }).click();
  const alert = page.locator("form[aria-label='Measured spectrum'] .alert");
  await alert.waitFor();
  if (!/line 3, column value/.test(await alert.textContent())) throw new Error(`CSV problem: ${await alert.textContent()}`);
  await page.locator("#csv-file").setInputFiles({ name: "good.csv", mimeType: "text/csv", buffer: Buffer.from("f,value\n1,0.5\n2,0.8\n4,0.3\n") });
  await page.getByRole("button", { name: "Upload" }).click();
  await page.waitForURL(/#\/spectra\/[0-9a-f-]{36}$/);
  await plotsRendered(page);
  const sp = await (await fetch(`${base}/api/v1/spectra/${page.url().split("/").pop()}`)).json();
  const s = sp.spec;
  if (s.name !== "Browser CSV" || s.kind !== "measured" || s.metric !== "amplitude" || s.quantity !== "velocity" || s.unit !== "mm/s" || s.direction !== "z" || s.frequency_hz.length !== 3)
    throw new Error(`stored spectrum: ${JSON.stringify(s)}`);
});

if (process.env.DECKVIB_BROWSER_REPORT_HTML !== "0") {
  await test("report-html-offline", async (page) => {
    if (!jobId) throw new Error("no job from the first case");
    const url = `${base}/api/v1/jobs/${jobId}/report.html`;
    const other = [];
    await page.route("**/*", (r) => (r.request().url() === url ? r.continue() : (other.push(r.request().url()), r.abort())));
    const res = await page.goto(url);
    if (res.status() !== 200) throw new Error(`report.html: ${res.status()}`);
    if (other.length) throw new Error(`report.html asked for ${other.join(", ")}`);
    if ((await page.locator("svg").count()) === 0) throw new Error("no inline SVG plot");
    const text = await page.locator("body").textContent();
    const rep = await (await fetch(`${base}/api/v1/jobs/${jobId}/report`)).json();
    if (!text.includes(rep.input_hash)) throw new Error("input hash not shown");
    await page.emulateMedia({ media: "print" });
  });
}

// A server that requires keys: an engineer key made on the command line before it starts.
const keyedDir = mkdtempSync(join(tmpdir(), "deckvib-browser-keys-"));
const keyedDb = `sqlite://${keyedDir}/db.sqlite?mode=rwc`;
const token = execFileSync(bin, ["keys", "create", "--role", "engineer", "--name", "browser engineer"],
  { env: { ...process.env, DECKVIB_DATABASE_URL: keyedDb }, stdio: ["ignore", "pipe", "ignore"] }).toString().trim();
const keyedPort = await new Promise((ok) => { const s = createServer().listen(0, "127.0.0.1", () => { const p = s.address().port; s.close(() => ok(p)); }); });
const keyed = spawn(bin, [], { env: { ...process.env, DECKVIB_BIND: `127.0.0.1:${keyedPort}`, DECKVIB_DATABASE_URL: keyedDb, DECKVIB_WORKERS: "0", DECKVIB_LOG: "warn" }, stdio: ["ignore", "inherit", "inherit"] });
const keyedBase = `http://127.0.0.1:${keyedPort}`;
for (let i = 0; ; i++) {
  try { if ((await fetch(`${keyedBase}/health`)).ok) break; } catch (_) { /* not yet */ }
  if (i > 200) throw new Error("the keyed server did not start");
  await new Promise((r) => setTimeout(r, 100));
}
await test("api-key-field", async (page) => {
  await page.goto(`${keyedBase}/#/cabins`);
  await page.locator("#caller").getByText("an API key is needed").waitFor();
  await page.getByLabel("API key").fill(token);
  await page.getByRole("button", { name: "Use key" }).click();
  await page.locator("#caller").getByText("browser engineer (engineer)").waitFor();
  // The cabins page now lists through the key (a fresh database: none yet, and no error).
  await page.waitForFunction(() => !document.querySelector("main .alert, main .error"));
  const me = await page.evaluate(async () => (await fetch("/api/v1/me", { headers: { Authorization: "Bearer " + sessionStorage.getItem("deckvib-api-key") } })).json());
  if (me.role !== "engineer" || me.mode !== "keys") throw new Error(`me: ${JSON.stringify(me)}`);
});
keyed.kill("SIGTERM");
await new Promise((r) => keyed.on("exit", r));
rmSync(keyedDir, { recursive: true, force: true });

await browser.close();
server.kill("SIGTERM");
await new Promise((r) => server.on("exit", r));
rmSync(dir, { recursive: true, force: true });
console.log(`browser tests: ${failures ? "FAILED" : "ok"} (screenshots in ${shots})`);
process.exit(failures ? 1 : 0);

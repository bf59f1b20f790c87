// deckvib web forms. Source: web/src/app.ts (TypeScript, this is the file to edit);
// server/assets/app.js is GENERATED from it by `tsc -p web/tsconfig.json` and committed, so the
// server embeds it and building the server never needs node (web/check.sh fails when the
// committed output is stale). The pages speak only the public API (/api/v1, documented at
// /openapi.json), as a supplier's integration does: every call goes through openapi-fetch's
// client typed by web/src/api.d.ts, which openapi-typescript generates from
// openapi/openapi.json, so paths, parameters, bodies and answers are checked against the
// contract. Routing is by URL fragment.
import createClient from "./vendor/openapi-fetch.js";
/**
 * A draft sent as the request body. The forms send what was typed (a missing mass, a
 * negative stiffness…); the server validates the body whole and answers every broken rule
 * with its JSON pointer, which `showProblem` puts beside its field. This is the one place a
 * draft is taken for the body the contract describes.
 */
const submitted = (draft) => draft;
// ---- the API --------------------------------------------------------------------------------
// A server that requires keys takes `Authorization: Bearer <key>`; the key typed into the
// header form is kept for this browser tab only (sessionStorage), never in the page's URL.
const KEY_SLOT = "deckvib-api-key";
const apiKey = () => sessionStorage.getItem(KEY_SLOT) || "";
const ACCEPT = "application/json, application/problem+json";
const client = createClient({ baseUrl: location.origin, headers: { Accept: ACCEPT } });
client.use({
    onRequest({ request }) {
        if (apiKey())
            request.headers.set("Authorization", "Bearer " + apiKey());
        return request;
    },
});
/**
 * One call of the typed client, as an `Answer` (a network failure is status 0). Every answer
 * of a 2xx the forms read has a body, so a 2xx without one counts as a failure.
 */
async function call(req) {
    let r;
    try {
        r = await req;
    }
    catch (e) {
        return { ok: false, status: 0, data: { title: "Network error", detail: String(e) } };
    }
    if (r.response.ok && r.data !== undefined)
        return { ok: true, status: r.response.status, data: r.data };
    return { ok: false, status: r.response.status, data: r.error };
}
/** Every item of a paginated list, up to `max`; `get` fetches one page from a cursor. */
async function listAll(get, max = 500) {
    const out = [];
    let cursor = null;
    do {
        const r = await get(cursor || undefined);
        if (!r.ok)
            return r;
        out.push(...r.data.items);
        cursor = r.data.next_cursor;
    } while (cursor && out.length < max);
    return { ok: true, status: 200, data: out };
}
const cabinsList = () => listAll((cursor) => call(client.GET("/api/v1/cabins", { params: { query: { limit: 100, cursor } } })));
const vesselsList = () => listAll((cursor) => call(client.GET("/api/v1/vessels", { params: { query: { limit: 100, cursor } } })));
const spectraList = () => listAll((cursor) => call(client.GET("/api/v1/spectra", { params: { query: { limit: 100, cursor } } })));
let schemaCache = null;
/**
 * The OpenAPI document's schemas (enums for the selects come from the running server's
 * contract). The document is not an operation of itself, so this one is a plain fetch.
 */
function schemas() {
    schemaCache ??= (async () => {
        try {
            const headers = { Accept: ACCEPT };
            if (apiKey())
                headers.Authorization = "Bearer " + apiKey();
            const res = await fetch("/openapi.json", { headers });
            const doc = await res.json();
            return (res.ok && doc.components?.schemas) || {};
        }
        catch (_) {
            return {};
        }
    })();
    return schemaCache;
}
/** An enum's values from the document, else `fallback` (checked against the generated types). */
async function enumOf(name, fallback) {
    const values = (await schemas())[name]?.enum?.filter((x) => typeof x === "string");
    return values && values.length ? values : fallback;
}
function h(tag, attrs, ...children) {
    const el = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
        if (v === undefined || v === null || v === false)
            continue;
        if (typeof v === "function") {
            if (k.startsWith("on"))
                el.addEventListener(k.slice(2), v);
        }
        else if (typeof v === "object") {
            if (k === "dataset")
                Object.assign(el.dataset, v);
        }
        else
            el.setAttribute(k, v === true ? "" : String(v));
    }
    for (const c of children.flat()) {
        if (c === undefined || c === null || c === false)
            continue;
        el.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return el;
}
const SVGNS = "http://www.w3.org/2000/svg";
function s(tag, attrs, ...children) {
    const el = document.createElementNS(SVGNS, tag);
    for (const [k, v] of Object.entries(attrs || {}))
        el.setAttribute(k, String(v));
    for (const c of children.flat())
        el.append(c instanceof Node ? c : document.createTextNode(String(c)));
    return el;
}
let uid = 0;
const nextId = (p) => `${p}-${++uid}`;
// ---- numbers typed by people ----------------------------------------------------------------
// Number fields are text inputs (inputmode decimal), not `type=number`: a focused number input
// changes its value under the mouse wheel (1.2 → 2.2), and its parsing depends on the browser's
// locale (`1,2e6` was read as 12,000,000). Every number is parsed here, by one rule, and its
// parsed value is echoed beside the field in engineering notation with its unit.
/** What a typed number means: `value` (undefined when empty), or `error` in plain words. */
function parseNumber(raw) {
    const t = raw.trim().replace(/[\s\u00a0\u202f]/g, "");
    if (t === "")
        return {};
    let u = t;
    const commas = (t.match(/,/g) || []).length;
    if (commas > 0) {
        if (t.includes("."))
            return { error: `“${raw.trim()}” mixes a comma and a point: write it with a decimal point only (no thousands separators), e.g. 1200000 or 1.2e6` };
        if (commas > 1)
            return { error: `“${raw.trim()}”: thousands separators are not read; write 1200000 or 1.2e6` };
        // One comma: a decimal comma, unless it could as well separate thousands: one to three
        // digits not starting with 0 before it and exactly three after it, before any exponent
        // (1,200 is 1.2 in one country and 1200 in another; 1,500e3 is 1.5e3 or 1.5e6).
        const [int, rest] = t.split(",");
        const frac = rest.split(/[eE]/)[0];
        if (/^[+-]?[1-9]\d{0,2}$/.test(int) && /^\d{3}$/.test(frac)) {
            const exp = rest.slice(3);
            return { error: `“${raw.trim()}” could be ${int}.${frac}${exp} or ${int}${frac}${exp}: write it with a decimal point, or without the comma` };
        }
        u = `${int}.${rest}`;
    }
    if (!/^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(u))
        return { error: `“${raw.trim()}” is not a number (write e.g. 1200000, 1.2e6 or 0.05)` };
    const value = Number(u);
    if (!Number.isFinite(value))
        return { error: `“${raw.trim()}” is too large a number` };
    return { value };
}
const SUPERSCRIPT = { "-": "⁻", 0: "⁰", 1: "¹", 2: "²", 3: "³", 4: "⁴", 5: "⁵", 6: "⁶", 7: "⁷", 8: "⁸", 9: "⁹" };
/** Engineering notation: a mantissa in [1, 1000) to six significant digits (trailing zeros
 * dropped, so what was typed shows through: 4000.5 is 4.0005 × 10³) and a power of ten that is a
 * multiple of three (1.2 × 10⁶, 50 × 10⁻³, 4.5). */
function engineering(x) {
    if (x === 0 || !Number.isFinite(x))
        return String(x);
    let e = Math.floor(Math.log10(Math.abs(x)) / 3) * 3;
    let m = Number((x / 10 ** e).toPrecision(6));
    if (Math.abs(m) >= 1000) {
        e += 3;
        m = Number((m / 1000).toPrecision(6));
    }
    return e === 0 ? String(m) : `${m} × 10${String(e).split("").map((c) => SUPERSCRIPT[c]).join("")}`;
}
/** Shows what a number field holds: its parsed value with the unit, or why it is not one. */
function echoNumber(input, echo, unit) {
    const update = () => {
        const r = parseNumber(input.value);
        echo.classList.toggle("bad", !!r.error);
        echo.textContent = r.error ? r.error : r.value === undefined ? "" : `= ${engineering(r.value)}${unit && unit !== "–" ? ` ${unit}` : ""}`;
    };
    input.addEventListener("input", update);
    update();
}
/** A number input (text with a decimal keypad, parsed by [`parseNumber`]) and the echo of its
 * parsed value with `unit`. */
function numberInput(attrs, unit) {
    const input = h("input", { ...attrs, type: "text", inputmode: "decimal", autocomplete: "off", spellcheck: "false", class: `number ${attrs.class ?? ""}`.trim(), dataset: { ...attrs.dataset, number: "" } });
    const echo = h("output", { class: "echo", for: attrs.id, "aria-live": "polite" });
    echoNumber(input, echo, unit);
    return { input, echo };
}
/** Every number field of `form` that holds no number (unreadable, or empty where required):
 * shown at each field at once (as the service's errors are); true when there was one, so the
 * caller sends nothing. */
function refuseBadNumbers(form) {
    const errors = [];
    for (const el of form.querySelectorAll("input[data-number]")) {
        const r = parseNumber(el.value);
        if (r.error)
            errors.push({ pointer: el.dataset.pointer, detail: r.error });
        else if (r.value === undefined && el.required)
            errors.push({ pointer: el.dataset.pointer, detail: "required: give a number" });
    }
    if (errors.length)
        showProblem(form, { title: "Some numbers could not be read", errors });
    return errors.length > 0;
}
/** A labelled input whose `data-pointer` is the JSON pointer of the value it edits; a number
 * field (the default) echoes its parsed value with the unit. */
function field(label, pointer, value, opts = {}) {
    const id = nextId("f");
    const attrs = { id, value: value ?? "", dataset: { pointer }, "aria-label": opts.aria || label, placeholder: opts.placeholder, required: opts.required, "aria-required": opts.required ? "true" : undefined };
    const { input, echo } = !opts.type || opts.type === "number"
        ? numberInput(attrs, opts.unit)
        : { input: h("input", { ...attrs, type: opts.type }), echo: null };
    const box = h("div", { class: "field" }, h("label", { for: id }, label, opts.required ? h("span", { class: "required", title: "required" }, " *") : null), h("span", { class: "inline" }, input, opts.unit ? h("span", { class: "unit" }, opts.unit) : null), echo);
    return { box, input };
}
function selectField(label, pointer, options, value, opts = {}) {
    const id = nextId("f");
    const sel = h("select", { id, dataset: { pointer } }, options.map((o) => {
        const [v, text] = typeof o === "string" ? [o, o] : o;
        return h("option", { value: v, selected: v === value }, text);
    }));
    if (opts.onchange)
        sel.addEventListener("change", opts.onchange);
    return { box: h("div", { class: "field" }, h("label", { for: id }, label), sel), input: sel };
}
/** A cell input of a table row (labelled for screen readers by column and row); a number cell
 * (the default) echoes its parsed value under it, with the unit of its column. */
function cell(pointer, value, aria, cls, type, unit, required = false) {
    const attrs = { value: value ?? "", class: cls, "aria-label": aria, dataset: { pointer }, required, "aria-required": required ? "true" : undefined };
    if (type === "text")
        return h("td", {}, h("input", { ...attrs, type }));
    const { input, echo } = numberInput(attrs, unit);
    return h("td", {}, input, echo);
}
/** The number a field holds (undefined when empty or unreadable: a submit refuses the latter
 * first, [`refuseBadNumbers`]). */
const num = (v) => (v === undefined || v === null ? undefined : parseNumber(v).value);
const fmt = (x, d = 3) => (typeof x === "number" && Number.isFinite(x) ? Number(x.toPrecision(d + 1)).toString() : "–");
const positive = (x) => typeof x === "number" && x > 0;
function download(name, text, type = "application/json") {
    const a = h("a", { href: URL.createObjectURL(new Blob([text], { type })), download: name });
    document.body.append(a);
    a.click();
    a.remove();
}
/** The input (or select) of a form whose `data-pointer` is `p`. */
const inputAt = (form, p) => form.querySelector(`[data-pointer="${p}"]`);
const isRecord = (x) => typeof x === "object" && x !== null && !Array.isArray(x);
/** The file chosen in the file input an event came from. */
const chosenFile = (e) => (e.currentTarget instanceof HTMLInputElement ? e.currentTarget.files?.[0] : undefined);
/** An "Import JSON" button: the chosen file's object is handed to `load` (it replaces the
 * form's spec); a file that is not a JSON object is shown as a problem on the form. */
/** "Import JSON": a button (reachable by keyboard, unlike a label around a hidden file input)
 * that opens the file chooser. */
function importJson(form, load) {
    const input = h("input", { type: "file", accept: ".json,application/json", hidden: true, onchange: async (e) => {
            const file = chosenFile(e);
            if (!file)
                return;
            try {
                const spec = JSON.parse(await file.text());
                if (!isRecord(spec))
                    throw new Error("not a JSON object");
                load(spec);
            }
            catch (err) {
                showProblem(form, { title: "Not JSON", detail: String(err) });
            }
        } });
    return h("span", {}, h("button", { type: "button", class: "secondary", onclick: () => input.click() }, "Import JSON"), input);
}
/** "Archive": the DELETE of a stored cabin, vessel or spectrum, after the reader confirms it.
 * The record is kept with every revision (reports that used it keep their input) but is no
 * longer listed or revisable; a refusal is shown in `where`. */
function archiveButton(what, id, name, where) {
    const remove = () => {
        const path = { params: { path: { id } } };
        return what === "cabins" ? client.DELETE("/api/v1/cabins/{id}", path)
            : what === "vessels" ? client.DELETE("/api/v1/vessels/{id}", path)
                : client.DELETE("/api/v1/spectra/{id}", path);
    };
    return h("button", { type: "button", class: "danger", onclick: async () => {
            if (!confirm(`Archive “${name}”? It is kept with every revision, and the analyses that used it keep their reports, but it is no longer listed or revisable.`))
                return;
            let r;
            try {
                r = await remove();
            }
            catch (e) {
                return showProblem(where, { title: "Network error", detail: String(e) });
            }
            if (!r.response.ok)
                return showProblem(where, r.error ?? { title: "Error", status: r.response.status });
            location.hash = `#/${what}`;
        } }, "Archive");
}
// ---- problems beside their fields -----------------------------------------------------------
function clearProblems(form) {
    form.querySelectorAll(".field-error").forEach((e) => e.remove());
    form.querySelectorAll(".invalid").forEach((e) => { e.classList.remove("invalid"); e.removeAttribute("aria-invalid"); });
    form.querySelectorAll(".alert").forEach((e) => e.remove());
}
/**
 * Shows a problem+json answer: each `errors[]` entry beside the input its pointer names (or
 * the nearest enclosing one), the rest in an alert at the top of the form. `prefix` is the
 * part of the pointer the form does not show (`/input` of a job).
 */
function showProblem(form, problem, prefix = "") {
    clearProblems(form);
    const p = problem && typeof problem === "object" ? problem : { title: "Error", detail: String(problem) };
    const entries = (p.errors && p.errors.length ? p.errors : [{ pointer: p.pointer, detail: p.detail }]);
    const unplaced = [];
    let first = null;
    for (const e of entries) {
        let ptr = e.pointer || "";
        if (prefix && ptr.startsWith(prefix))
            ptr = ptr.slice(prefix.length);
        // The pointer's own field, else the nearest enclosing one, up to a whole-body field ("/").
        let input = null;
        for (let q = ptr; !input; q = q.slice(0, q.lastIndexOf("/"))) {
            input = form.querySelector(`[data-pointer="${CSS.escape(q || "/")}"]`);
            if (!q)
                break;
        }
        const text = e.line ? `line ${e.line}, column ${e.column_name || e.column}: ${e.detail}` : e.detail;
        if (!input) {
            unplaced.push(`${e.pointer || ""} ${text}`.trim());
            continue;
        }
        const msg = h("div", { class: "field-error", id: nextId("err"), role: "alert" }, text);
        input.classList.add("invalid");
        input.setAttribute("aria-invalid", "true");
        input.setAttribute("aria-describedby", msg.id);
        (input.closest(".field") || input.closest("td") || input.parentElement)?.append(msg);
        first = first || input;
    }
    if (unplaced.length || !first) {
        form.prepend(h("div", { class: "alert", role: "alert" }, h("strong", {}, `${p.title || "Error"} (${p.status || ""})`), " ", unplaced.length ? h("ul", {}, unplaced.map((u) => h("li", {}, u))) : p.detail));
    }
    (first || form).focus();
}
// ---- pages ----------------------------------------------------------------------------------
function main() {
    const m = document.getElementById("main");
    if (!m)
        throw new Error("the page has no #main");
    return m;
}
function page(title, ...children) {
    const m = main();
    m.replaceChildren(h("h1", {}, title), ...children.flat().filter((c) => c !== null && c !== undefined && c !== false && c !== true).map((c) => (typeof c === "number" ? String(c) : c)));
    document.title = `${title} · deckvib`;
    m.focus({ preventScroll: true });
}
function failed(r) {
    const d = (r.data && typeof r.data === "object" ? r.data : {});
    return h("div", { class: "alert", role: "alert" }, `${d.title || "Error"}: ${d.detail || r.status}`);
}
async function home() {
    page("deckvib", h("p", {}, "Vibration isolation of cabins on the decks of working vessels: store vessels, cabins and excitation spectra, run the 6-DOF modal analysis, transmissibility, NSM sizing, nonlinear transmissibility, the response to the vessel's excitation and the design-approval check, and read their reports."), h("ul", {}, h("li", {}, h("a", { href: "#/cabins/new" }, "New cabin"), " — mounts, inertia, named points, with a picture"), h("li", {}, h("a", { href: "#/vessels/new" }, "New vessel"), " — main particulars and rotating sources"), h("li", {}, h("a", { href: "#/spectra" }, "Spectra"), " — sea states and measured spectra (CSV)"), h("li", {}, h("a", { href: "#/jobs/new" }, "Run an analysis"))));
}
async function resourceList(kind, title, columns, list) {
    page(title, h("p", { class: "muted" }, "Loading…"));
    const r = await list();
    if (!r.ok)
        return page(title, failed(r));
    const items = r.data;
    const rows = items.map((it) => h("tr", {}, h("td", {}, h("a", { href: `#/${kind}/${it.id}` }, it.spec?.name || it.id)), columns.map(([, f]) => h("td", {}, f(it))), h("td", { class: "num" }, it.revision)));
    page(title, h("div", { class: "actions" }, h("a", { class: "button", href: `#/${kind}/new` }, `New ${kind.replace(/s$/, "")}`)), items.length
        ? h("div", { class: "table-wrap" }, h("table", {}, h("thead", {}, h("tr", {}, h("th", {}, "Name"), columns.map(([c]) => h("th", {}, c)), h("th", { class: "num" }, "Revision"))), h("tbody", {}, rows)))
        : h("p", { class: "muted" }, `No ${kind} yet.`));
}
// ---- cabin ----------------------------------------------------------------------------------
const EXAMPLE_CABIN = {
    name: "Wheelhouse", mass_kg: 4000, cog_m: [0, 0, 1.2], box_m: [3, 2.5, 2.4],
    mounts: [["fl", 1.2, 1], ["fr", 1.2, -1], ["al", -1.2, 1], ["ar", -1.2, -1]].map(([name, x, y]) => ({
        name, position_m: [x, y, 0], stiffness_n_per_m: [4e5, 4e5, 1e6], damping_ratio: 0.05
    })),
    points: [{ name: "chair", position_m: [0.5, 0, 1.0] }],
};
const MOUNT_KEYS = ["name", "position_m", "stiffness_n_per_m", "damping_ratio"];
const CABIN_KEYS = ["name", "description", "mass_kg", "cog_m", "box_m", "inertia_kg_m2", "modal_damping_ratio", "mounts", "points"];
const INERTIA_KEYS = ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"];
const XYZ = [0, 1, 2];
async function cabinPage(id) {
    let res = null;
    if (id) {
        const r = await call(client.GET("/api/v1/cabins/{id}", { params: { path: { id } } }));
        if (!r.ok)
            return page("Cabin", failed(r));
        res = r.data;
    }
    const saved = res;
    const form = h("form", { novalidate: true, "aria-label": "Cabin" });
    const picture = h("figure", { class: "picture" });
    const state = { spec: structuredClone(saved ? saved.spec : { ...EXAMPLE_CABIN, name: "" }) };
    function read() {
        const q = (p) => inputAt(form, p);
        const v = (p) => num(q(p)?.value);
        const vec = (p) => XYZ.map((i) => v(`${p}/${i}`));
        // Fields the form does not edit (nsm, dynamic stiffness, loss factors…) travel unchanged.
        const out = Object.fromEntries(Object.entries(state.spec).filter(([k]) => !CABIN_KEYS.includes(k)));
        out.name = q("/name")?.value || undefined;
        const desc = q("/description")?.value;
        if (desc)
            out.description = desc;
        out.mass_kg = v("/mass_kg");
        out.cog_m = vec("/cog_m");
        if (form.querySelector("[name=inertia]:checked")?.value === "box")
            out.box_m = vec("/box_m");
        else
            out.inertia_kg_m2 = Object.fromEntries(INERTIA_KEYS
                .map((k) => [k, v(`/inertia_kg_m2/${k}`)]).filter(([, x]) => x !== undefined));
        const zeta = v("/modal_damping_ratio");
        if (zeta !== undefined)
            out.modal_damping_ratio = zeta;
        out.mounts = [...form.querySelectorAll("tr.mount")].map((tr, i) => {
            const old = state.spec.mounts?.[Number(tr.dataset.origin)] || {};
            const m = Object.fromEntries(Object.entries(old).filter(([k]) => !MOUNT_KEYS.includes(k)));
            m.name = q(`/mounts/${i}/name`)?.value;
            m.position_m = vec(`/mounts/${i}/position_m`);
            const k = vec(`/mounts/${i}/stiffness_n_per_m`);
            if (k.some((x) => x !== undefined) || !old.dynamic_stiffness)
                m.stiffness_n_per_m = k;
            const z = v(`/mounts/${i}/damping_ratio`);
            if (z !== undefined)
                m.damping_ratio = z;
            return m;
        });
        out.points = [...form.querySelectorAll("tr.point")].map((_, i) => ({
            name: q(`/points/${i}/name`)?.value, position_m: vec(`/points/${i}/position_m`)
        }));
        return out;
    }
    function redraw() {
        let c;
        try {
            c = read();
        }
        catch (_) {
            return;
        }
        picture.replaceChildren(cabinPicture(c), h("figcaption", {}, "Plan (x forward → right, y port ↑) and side view (x → right, z up ↑), side by side; mounts labelled with kz. Updates as you type."));
        const box = c.box_m, m = c.mass_kg;
        const helper = form.querySelector(".box-inertia");
        if (helper) {
            const [lx, ly, lz] = (box || []).map((x) => x ?? 0);
            helper.textContent = box && box.every(positive) && m !== undefined && m > 0
                ? `Uniform box: Ixx = ${fmt(m * (ly ** 2 + lz ** 2) / 12)} · Iyy = ${fmt(m * (lx ** 2 + lz ** 2) / 12)} · Izz = ${fmt(m * (lx ** 2 + ly ** 2) / 12)} kg·m²`
                : "Give the mass and the box to see its inertia.";
        }
    }
    /** Reads the form into the state, changes it, and draws the form again. */
    function edit(change) {
        state.spec = read();
        change(state.spec);
        render();
    }
    function mountRow(mt, i, origin) {
        const p = `/mounts/${i}`;
        return h("tr", { class: "mount", dataset: { origin } }, cell(`${p}/name`, mt.name, `mount ${i + 1} name`, "name", "text"), XYZ.map((j) => cell(`${p}/position_m/${j}`, mt.position_m?.[j], `mount ${i + 1} ${"xyz"[j]} [m]`, undefined, undefined, "m", true)), XYZ.map((j) => cell(`${p}/stiffness_n_per_m/${j}`, mt.stiffness_n_per_m?.[j], `mount ${i + 1} k${"xyz"[j]} [N/m]`, undefined, undefined, "N/m", !mt.dynamic_stiffness)), cell(`${p}/damping_ratio`, mt.damping_ratio, `mount ${i + 1} damping ratio`), h("td", {}, (mt.nsm || mt.dynamic_stiffness || mt.loss_factor)
            ? h("span", { class: "muted", title: "kept from the JSON; edit it there" }, [mt.nsm && "NSM", mt.dynamic_stiffness && "k(f)", mt.loss_factor && "η"].filter(Boolean).join(" "))
            : ""), h("td", {}, h("button", { type: "button", class: "danger", "aria-label": `remove mount ${i + 1}`, onclick: () => edit((c) => { c.mounts?.splice(i, 1); }) }, "×")));
    }
    function pointRow(pt, i) {
        const p = `/points/${i}`;
        return h("tr", { class: "point" }, cell(`${p}/name`, pt.name, `point ${i + 1} name`, "name", "text"), XYZ.map((j) => cell(`${p}/position_m/${j}`, pt.position_m?.[j], `point ${i + 1} ${"xyz"[j]} [m]`, undefined, undefined, "m", true)), h("td", {}, h("button", { type: "button", class: "danger", "aria-label": `remove point ${i + 1}`, onclick: () => edit((c) => { c.points?.splice(i, 1); }) }, "×")));
    }
    function render() {
        const c = state.spec;
        const useBox = !c.inertia_kg_m2;
        const vec3 = (label, ptr, vals, unit) => XYZ.map((i) => field(`${label} ${"xyz"[i]}`, `${ptr}/${i}`, vals?.[i], { unit, required: true }).box);
        const I = c.inertia_kg_m2 || {};
        form.replaceChildren(h("fieldset", {}, h("legend", {}, "Cabin"), h("div", { class: "grid" }, field("Name", "/name", c.name, { type: "text" }).box, field("Description", "/description", c.description, { type: "text" }).box, field("Mass", "/mass_kg", c.mass_kg, { unit: "kg", required: true }).box, field("Modal damping ratio (optional)", "/modal_damping_ratio", c.modal_damping_ratio, { unit: "–" }).box), h("h2", {}, "Centre of gravity"), h("div", { class: "grid" }, vec3("CoG", "/cog_m", c.cog_m, "m"))), h("fieldset", {}, h("legend", {}, "Inertia"), h("div", { class: "actions", role: "radiogroup", "aria-label": "inertia from" }, h("label", {}, h("input", { type: "radio", name: "inertia", value: "box", checked: useBox, onchange: () => edit((s) => { delete s.inertia_kg_m2; s.box_m = s.box_m || c.box_m || [3, 2.5, 2.4]; }) }), " uniform box"), h("label", {}, h("input", { type: "radio", name: "inertia", value: "tensor", checked: !useBox, onchange: () => edit((s) => { s.inertia_kg_m2 = s.inertia_kg_m2 || {}; }) }), " tensor about the CoG")), useBox
            ? h("div", {}, h("div", { class: "grid" }, vec3("Box", "/box_m", c.box_m, "m").map((b, i) => { const l = b.querySelector("label")?.firstChild; if (l)
                l.textContent = `Box l${"xyz"[i]}`; return b; })), h("p", { class: "box-inertia muted", "aria-live": "polite" }), h("button", { type: "button", class: "secondary", onclick: () => {
                    const r = read();
                    const b = r.box_m, m = r.mass_kg;
                    if (!(b && b.every(positive) && m !== undefined && m > 0))
                        return;
                    const [lx, ly, lz] = b.map((x) => x ?? 0);
                    state.spec = r;
                    delete state.spec.box_m;
                    state.spec.inertia_kg_m2 = { ixx: m * (ly ** 2 + lz ** 2) / 12, iyy: m * (lx ** 2 + lz ** 2) / 12, izz: m * (lx ** 2 + ly ** 2) / 12 };
                    render();
                } }, "Use the box's inertia as a tensor"))
            : h("div", { class: "grid" }, INERTIA_KEYS.map((k) => field(k.toUpperCase().replace("I", "I"), `/inertia_kg_m2/${k}`, I[k], { unit: "kg·m²", required: ["ixx", "iyy", "izz"].includes(k) }).box))), h("fieldset", {}, h("legend", {}, "Mounts"), h("div", { class: "table-wrap" }, h("table", { class: "mounts" }, h("thead", {}, h("tr", {}, ["name", "x [m]", "y [m]", "z [m]", "kx [N/m]", "ky [N/m]", "kz [N/m]", "ζ [–]", "", ""].map((t) => h("th", {}, t)))), h("tbody", {}, (c.mounts || []).map((m, i) => mountRow(m, i, i))))), h("div", { class: "actions" }, h("button", { type: "button", class: "secondary", onclick: () => {
                state.spec = read();
                const mounts = state.spec.mounts ??= [];
                const last = mounts.at(-1);
                mounts.push({ name: `m${mounts.length + 1}`, position_m: [0, 0, 0], stiffness_n_per_m: last?.stiffness_n_per_m || [4e5, 4e5, 1e6], damping_ratio: last?.damping_ratio });
                render();
                inputAt(form, `/mounts/${mounts.length - 1}/name`)?.focus();
            } }, "Add mount"))), h("fieldset", {}, h("legend", {}, "Named points (responses are reported there)"), h("div", { class: "table-wrap" }, h("table", { class: "mounts" }, h("thead", {}, h("tr", {}, ["name", "x [m]", "y [m]", "z [m]", ""].map((t) => h("th", {}, t)))), h("tbody", {}, (c.points || []).map(pointRow)))), h("div", { class: "actions" }, h("button", { type: "button", class: "secondary", onclick: () => edit((s) => {
                const points = s.points ??= [];
                points.push({ name: `p${points.length + 1}`, position_m: [0, 0, 0] });
            }) }, "Add point"))), h("div", { class: "actions" }, h("button", { type: "submit" }, saved ? `Save as revision ${saved.latest_revision + 1}` : "Create cabin"), h("button", { type: "button", class: "secondary", onclick: () => download(`${(read().name || "cabin").replace(/\W+/g, "_")}.json`, JSON.stringify(read(), null, 2)) }, "Export JSON"), importJson(form, (spec) => { state.spec = spec; render(); }), saved ? h("a", { class: "button secondary", href: `#/jobs/new?cabin=${saved.id}` }, "Run an analysis") : null, saved ? archiveButton("cabins", saved.id, saved.spec.name || saved.id, form) : null));
        redraw();
    }
    form.addEventListener("input", redraw);
    form.addEventListener("submit", async (e) => {
        e.preventDefault();
        if (refuseBadNumbers(form))
            return;
        const body = submitted(read());
        const btn = form.querySelector("button[type=submit]");
        if (btn)
            btn.disabled = true;
        const r = saved
            ? await call(client.PUT("/api/v1/cabins/{id}", { params: { path: { id: saved.id } }, body }))
            : await call(client.POST("/api/v1/cabins", { body }));
        if (btn)
            btn.disabled = false;
        if (!r.ok)
            return showProblem(form, r.data);
        location.hash = `#/cabins/${r.data.id}`;
        if (saved) {
            await cabinPage(r.data.id);
            main().prepend(h("div", { class: "note", role: "status" }, `Saved revision ${r.data.revision}.`));
        }
    });
    render();
    page(saved ? `Cabin ${saved.spec.name || saved.id} (revision ${saved.revision})` : "New cabin", saved ? h("p", { class: "muted" }, `id ${saved.id} · latest revision ${saved.latest_revision} · updated ${saved.updated_at}`) : null, h("div", { class: "split" }, form, picture));
}
/** A position whose three coordinates are all numbers, else null. */
function finite(p) {
    return p && p.every(Number.isFinite) ? p.map((x) => x ?? 0) : null;
}
const overlaps = (p, q) => p.x0 < q.x1 && q.x0 < p.x1 && p.y0 < q.y1 && q.y0 < p.y1;
function cabinPicture(c) {
    const W = 420, H = 230, pad = 34;
    const cog = (c.cog_m || [0, 0, 0]).map((x) => x ?? 0);
    const box = c.box_m && c.box_m.every(positive) ? c.box_m.map((x) => x ?? 0) : null;
    const pts = [];
    if (box)
        for (const sx of [-1, 1])
            for (const sy of [-1, 1])
                for (const sz of [-1, 1])
                    pts.push([cog[0] + sx * box[0] / 2, cog[1] + sy * box[1] / 2, cog[2] + sz * box[2] / 2]);
    const mounts = (c.mounts || []).flatMap((m) => { const p = finite(m.position_m); return p ? [{ m, p }] : []; });
    const points = (c.points || []).flatMap((pt) => { const p = finite(pt.position_m); return p ? [{ name: pt.name, p }] : []; });
    pts.push(cog, ...mounts.map(({ p }) => p), ...points.map(({ p }) => p));
    // The two views side by side (not stacked): the picture takes half the height above a form.
    const svg = s("svg", { viewBox: `0 0 ${2 * W} ${H}`, role: "img", "aria-label": "cabin plan and side view" });
    const view = (ox, a, b, title) => {
        const xs = pts.map((p) => p[a]), ys = pts.map((p) => p[b]);
        const [x0, x1] = [Math.min(...xs), Math.max(...xs)], [y0, y1] = [Math.min(...ys), Math.max(...ys)];
        const k = Math.min((W - 2 * pad) / Math.max(x1 - x0, 1e-6), (H - 2 * pad) / Math.max(y1 - y0, 1e-6));
        const X = (x) => ox + pad + (x - x0) * k + ((W - 2 * pad) - (x1 - x0) * k) / 2;
        const Y = (y) => H - pad - (y - y0) * k - ((H - 2 * pad) - (y1 - y0) * k) / 2;
        const g = s("g", { class: title });
        g.append(s("text", { x: ox + 6, y: 16, "font-size": 12, fill: "#5b6875" }, title));
        if (box) {
            const lo = [cog[a] - box[a] / 2, cog[b] - box[b] / 2];
            g.append(s("rect", { x: X(lo[0]), y: Y(lo[1] + box[b]), width: box[a] * k, height: box[b] * k, fill: "#eef3f8", stroke: "#1d2733" }));
        }
        g.append(s("path", { d: `M${X(cog[a]) - 6},${Y(cog[b])}h12M${X(cog[a])},${Y(cog[b]) - 6}v12`, stroke: "#b3261e", "stroke-width": 2 }), s("text", { x: X(cog[a]) + 7, y: Y(cog[b]) - 6, "font-size": 11, fill: "#b3261e" }, "CoG"));
        // Mounts that fall on one spot in this view (e.g. fore and aft pairs in the side view)
        // share one label, so names never print over each other.
        const spots = new Map();
        for (const { m, p } of mounts) {
            const key = `${Math.round(X(p[a]))},${Math.round(Y(p[b]))}`;
            const kz = m.stiffness_n_per_m?.[2];
            const k = typeof kz === "number" && Number.isFinite(kz) ? `kz ${fmt(kz / 1e3, 3)} kN/m` : m.nsm ? "NSM" : "";
            g.append(s("circle", { cx: X(p[a]), cy: Y(p[b]), r: 5, fill: "#0b5cad", class: "mount" }));
            spots.set(key, [...(spots.get(key) || []), [m.name || "?", k]]);
        }
        // Labels are placed where they overlap no label placed before them, the view's title or
        // the CoG's, and stay inside the view: the first free spot of a few around the mark,
        // then further out (the estimate of a label's width, 0.62 em a character, is generous: DejaVu Sans digits are 0.64 em, most letters less).
        const taken = [{ x0: ox, y0: 0, x1: ox + 6 + title.length * 7.5, y1: 20 },
            { x0: X(cog[a]) + 6, y0: Y(cog[b]) - 17, x1: X(cog[a]) + 32, y1: Y(cog[b]) - 3 }];
        const place = (x, y, text, fill) => {
            const w = text.length * 0.62 * 10.5, hgt = 12;
            const candidates = [];
            for (const d of [0, 1, 2, 3, 4]) {
                const dy = 13 + d * hgt;
                candidates.push([x + 7, y + dy], [x - 7 - w, y + dy], [x + 7, y - dy + 9], [x - 7 - w, y - dy + 9], [x - w / 2, y + dy + 4], [x - w / 2, y - dy + 5]);
            }
            const inside = (b) => b.x0 >= ox && b.x1 <= ox + W && b.y0 >= 0 && b.y1 <= H;
            const boxAt = ([lx, ly]) => ({ x0: lx, y0: ly - hgt + 2, x1: lx + w, y1: ly + 3 });
            const free = candidates.map(boxAt).find((b) => inside(b) && !taken.some((t) => overlaps(b, t)))
                ?? boxAt([Math.min(Math.max(x + 7, ox), ox + W - w), y + 13]);
            taken.push(free);
            g.append(s("text", { x: free.x0, y: free.y1 - 3, "font-size": 10.5, fill, class: "label" }, text));
        };
        for (const [key, ms] of spots) {
            const [x, y] = key.split(",").map(Number);
            const same = ms.every(([, k]) => k === ms[0][1]);
            const label = same ? `${ms.map(([n]) => n).join(", ")} ${ms[0][1]}` : ms.map(([n, k]) => `${n} ${k}`).join(" · ");
            place(x, y, label.trim(), "#0b5cad");
        }
        for (const { name, p } of points) {
            g.append(s("rect", { x: X(p[a]) - 3.5, y: Y(p[b]) - 3.5, width: 7, height: 7, fill: "#1e7b34" }));
            place(X(p[a]), Y(p[b]), name || "?", "#1e7b34");
        }
        svg.append(g);
    };
    view(0, 0, 1, "plan (x–y)");
    view(W, 0, 2, "side (x–z)");
    return svg;
}
// ---- vessel ---------------------------------------------------------------------------------
const SOURCE_KEYS = ["kind", "name", "rpm", "rpm_min", "rpm_max", "blades", "harmonics", "orders"];
const SOURCE_NUMBERS = ["rpm", "rpm_min", "rpm_max", "blades", "harmonics"];
const VESSEL_NUMBERS = ["length_overall_m", "length_between_perpendiculars_m", "beam_m", "depth_m", "draught_m", "displacement_kg"];
const VESSEL_KEYS = ["name", "vessel_type", "imo_number", ...VESSEL_NUMBERS, "sources"];
async function vesselPage(id) {
    let res = null;
    if (id) {
        const r = await call(client.GET("/api/v1/vessels/{id}", { params: { path: { id } } }));
        if (!r.ok)
            return page("Vessel", failed(r));
        res = r.data;
    }
    const saved = res;
    const types = await enumOf("VesselType", ["cutter_suction_dredger", "other"]);
    const sourceKinds = await enumOf("SourceKind", ["cutter", "pump", "engine", "motor", "propeller"]);
    const start = { name: "", vessel_type: "cutter_suction_dredger", sources: [{ kind: "cutter", name: "cutter", rpm_min: 20, rpm_max: 40, blades: 6 }] };
    const state = { spec: structuredClone(saved ? saved.spec : start) };
    const form = h("form", { novalidate: true, "aria-label": "Vessel" });
    function read() {
        const q = (p) => inputAt(form, p)?.value ?? "";
        const v = (p) => num(inputAt(form, p)?.value);
        const out = Object.fromEntries(Object.entries(state.spec).filter(([k]) => !VESSEL_KEYS.includes(k)));
        out.name = q("/name");
        out.vessel_type = submitted(q("/vessel_type"));
        if (q("/imo_number"))
            out.imo_number = q("/imo_number");
        for (const k of VESSEL_NUMBERS) {
            const x = v(`/${k}`);
            if (x !== undefined)
                out[k] = x;
        }
        out.sources = [...form.querySelectorAll("tr.source")].map((tr, i) => {
            const old = state.spec.sources?.[Number(tr.dataset.origin)] || {};
            const src = Object.fromEntries(Object.entries(old).filter(([k]) => !SOURCE_KEYS.includes(k)));
            src.kind = submitted(q(`/sources/${i}/kind`));
            src.name = q(`/sources/${i}/name`);
            for (const k of SOURCE_NUMBERS) {
                const x = v(`/sources/${i}/${k}`);
                if (x !== undefined)
                    src[k] = x;
            }
            const orders = q(`/sources/${i}/orders`).trim();
            if (orders)
                src.orders = orders.split(/[,\s]+/).map(Number);
            return src;
        });
        return out;
    }
    function edit(change) {
        state.spec = read();
        change(state.spec);
        render();
    }
    function render() {
        const c = state.spec;
        const REQUIRED = ["length_overall_m", "beam_m", "depth_m", "draught_m"];
        const f = (label, key, unit, type) => field(label, `/${key}`, c[key], { unit, type, required: REQUIRED.includes(key) }).box;
        form.replaceChildren(h("fieldset", {}, h("legend", {}, "Main particulars"), h("div", { class: "grid" }, f("Name", "name", null, "text"), selectField("Type", "/vessel_type", types, c.vessel_type ?? "").box, f("IMO number", "imo_number", null, "text"), f("Length over all", "length_overall_m", "m"), f("Length between perpendiculars", "length_between_perpendiculars_m", "m"), f("Beam", "beam_m", "m"), f("Depth", "depth_m", "m"), f("Draught", "draught_m", "m"), f("Displacement", "displacement_kg", "kg"))), h("fieldset", {}, h("legend", {}, "Rotating sources"), h("div", { class: "table-wrap" }, h("table", { class: "mounts" }, h("thead", {}, h("tr", {}, ["kind", "name", "rpm", "rpm min", "rpm max", "blades", "harmonics", "orders", ""].map((t) => h("th", {}, t)))), h("tbody", {}, (c.sources || []).map((src, i) => h("tr", { class: "source", dataset: { origin: i } }, h("td", {}, h("select", { dataset: { pointer: `/sources/${i}/kind` }, "aria-label": `source ${i + 1} kind` }, sourceKinds.map((k) => h("option", { value: k, selected: k === src.kind }, k)))), cell(`/sources/${i}/name`, src.name, `source ${i + 1} name`, "name", "text"), SOURCE_NUMBERS.map((k) => cell(`/sources/${i}/${k}`, src[k], `source ${i + 1} ${k}`)), cell(`/sources/${i}/orders`, (src.orders || []).join(", "), `source ${i + 1} orders`, "name", "text"), h("td", {}, h("button", { type: "button", class: "danger", "aria-label": `remove source ${i + 1}`, onclick: () => edit((s) => { s.sources?.splice(i, 1); }) }, "×"))))))), h("div", { class: "actions" }, h("button", { type: "button", class: "secondary", onclick: () => edit((s) => {
                const sources = s.sources ??= [];
                sources.push({ kind: "pump", name: `source ${sources.length + 1}`, rpm: 216, blades: 3 });
            }) }, "Add source"))), h("div", { class: "actions" }, h("button", { type: "submit" }, saved ? `Save as revision ${saved.latest_revision + 1}` : "Create vessel"), h("button", { type: "button", class: "secondary", onclick: () => download("vessel.json", JSON.stringify(read(), null, 2)) }, "Export JSON"), importJson(form, (spec) => { state.spec = spec; render(); }), saved ? h("a", { class: "button secondary", href: `/api/v1/vessels/${saved.id}/excitation` }, "Excitation bands (JSON)") : null, saved ? archiveButton("vessels", saved.id, saved.spec.name || saved.id, form) : null));
    }
    form.addEventListener("submit", async (e) => {
        e.preventDefault();
        if (refuseBadNumbers(form))
            return;
        const body = submitted(read());
        const r = saved
            ? await call(client.PUT("/api/v1/vessels/{id}", { params: { path: { id: saved.id } }, body }))
            : await call(client.POST("/api/v1/vessels", { body }));
        if (!r.ok)
            return showProblem(form, r.data);
        location.hash = `#/vessels/${r.data.id}`;
    });
    render();
    const extra = h("div", {});
    page(saved ? `Vessel ${saved.spec.name} (revision ${saved.revision})` : "New vessel", form, extra);
    if (saved) {
        const x = await call(client.GET("/api/v1/vessels/{id}/excitation", { params: { path: { id: saved.id } } }));
        if (x.ok) {
            const d = x.data;
            extra.append(h("h2", {}, "Excitation and isolation windows"), h("p", {}, d.windows.length
                ? `Isolation windows (margin ±${Math.round(100 * d.margin)} %): ${d.windows.map((w) => `${fmt(w.min_hz)}–${fmt(w.max_hz)} Hz`).join(", ")}` + (d.target_hz ? `; recommended natural frequency ${fmt(d.target_hz)} Hz.` : ".")
                : "No isolation window between the bands."), h("div", { class: "table-wrap" }, h("table", {}, h("thead", {}, h("tr", {}, ["Source", "Origin", "from [Hz]", "to [Hz]"].map((t, i) => h("th", { class: i > 1 ? "num" : "" }, t)))), h("tbody", {}, d.bands.map((b) => h("tr", {}, h("td", {}, b.source), h("td", {}, originText(b)), h("td", { class: "num" }, fmt(b.min_hz)), h("td", { class: "num" }, fmt(b.max_hz))))))), ...plots([d.plot]));
        }
        else
            extra.append(failed(x));
    }
}
/** A band's origin in words: "blade passing ×2 (6 blades)", "shaft order 1", "waves". */
function originText(b) {
    const o = b.origin;
    const rpm = b.rpm_min ? ` at ${fmt(b.rpm_min)}${b.rpm_max && b.rpm_max !== b.rpm_min ? `–${fmt(b.rpm_max)}` : ""} rpm` : "";
    const type = o.type;
    switch (o.type) {
        case "sea": return "wave-induced motion";
        case "shaft_order": return `shaft order ${o.order}${rpm}`;
        case "blade_passing": return `blade passing ×${o.harmonic} (${o.blades} blades)${rpm}`;
        case "measured": return "measured line";
        default: return type || "";
    }
}
// ---- spectra --------------------------------------------------------------------------------
async function spectraPage() {
    const list = await spectraList();
    if (!list.ok)
        return page("Spectra", failed(list));
    const items = list.data;
    const sea = h("form", { novalidate: true, "aria-label": "Sea state" }, h("fieldset", {}, h("legend", {}, "New sea state"), h("div", { class: "grid" }, field("Name", "/name", "", { type: "text" }).box, selectField("Spectrum", "/kind", [["jonswap", "JONSWAP"], ["pierson_moskowitz", "Pierson–Moskowitz"]], "jonswap").box, field("Significant wave height Hs", "/hs_m", 2, { unit: "m", required: true }).box, field("Peak period Tp", "/tp_s", 8, { unit: "s", required: true }).box, field("Peak enhancement γ (JONSWAP; empty: DNV's rule)", "/gamma", 3.3, { unit: "–" }).box), h("div", { class: "actions" }, h("button", { type: "submit" }, "Create sea state"))));
    sea.addEventListener("submit", async (e) => {
        e.preventDefault();
        if (refuseBadNumbers(sea))
            return;
        const q = (p) => inputAt(sea, p)?.value ?? "";
        const body = { name: q("/name"), kind: submitted(q("/kind")), hs_m: num(q("/hs_m")), tp_s: num(q("/tp_s")) };
        if (body.kind === "jonswap" && q("/gamma") !== "")
            body.gamma = num(q("/gamma"));
        const r = await call(client.POST("/api/v1/spectra", { body: submitted(body) }));
        if (!r.ok)
            return showProblem(sea, r.data);
        location.hash = `#/spectra/${r.data.id}`;
    });
    const quantities = await enumOf("Quantity", ["displacement", "velocity", "acceleration"]);
    const metrics = await enumOf("Metric", ["amplitude", "rms", "psd"]);
    const directions = await enumOf("Direction", ["x", "y", "z", "roll", "pitch", "yaw"]);
    const csv = h("form", { novalidate: true, "aria-label": "Measured spectrum" }, h("fieldset", {}, h("legend", {}, "Upload a measured spectrum (CSV with a header row)"), h("div", { class: "grid" }, field("Name", "/query/name", "", { type: "text" }).box, selectField("Quantity", "/query/quantity", quantities, "velocity").box, selectField("Metric", "/query/metric", metrics, "rms").box, field("Unit (as measured, e.g. mm/s)", "/query/unit", "mm/s", { type: "text" }).box, selectField("Direction", "/query/direction", directions, "z").box, field("Measurement point", "/query/measurement_point", "", { type: "text" }).box), h("div", { class: "field" }, h("label", { for: "csv-file" }, "CSV file"), h("input", { id: "csv-file", type: "file", accept: ".csv,text/csv", dataset: { pointer: "/body" } })), h("div", { class: "actions" }, h("button", { type: "submit" }, "Upload"))));
    csv.addEventListener("submit", async (e) => {
        e.preventDefault();
        if (refuseBadNumbers(csv))
            return;
        const query = {};
        for (const el of csv.querySelectorAll("[data-pointer^='/query/']"))
            if (el.value)
                query[(el.dataset.pointer ?? "").slice(7)] = el.value;
        const file = csv.querySelector("#csv-file")?.files?.[0];
        // The CSV's metadata travel in the query string (the operation's documented parameters);
        // the fields are sent as typed, and the server names a bad one by `/query/<name>`.
        const r = await call(client.POST("/api/v1/spectra", {
            params: { query: submitted(query) },
            body: file ? await file.text() : "", bodySerializer: (b) => b,
            headers: { "Content-Type": "text/csv" },
        }));
        if (!r.ok)
            return showProblem(csv, r.data);
        location.hash = `#/spectra/${r.data.id}`;
    });
    page("Spectra", items.length ? h("div", { class: "table-wrap" }, h("table", {}, h("thead", {}, h("tr", {}, ["Name", "Kind", "Revision", "Id"].map((t) => h("th", {}, t)))), h("tbody", {}, items.map((it) => h("tr", {}, h("td", {}, h("a", { href: `#/spectra/${it.id}` }, it.spec?.name || it.id)), h("td", {}, it.spec?.kind), h("td", { class: "num" }, it.revision), h("td", {}, h("code", {}, it.id)))))))
        : h("p", { class: "muted" }, "No spectra yet."), h("div", { class: "split" }, sea, csv));
}
async function spectrumPage(id) {
    const r = await call(client.GET("/api/v1/spectra/{id}", { params: { path: { id } } }));
    if (!r.ok)
        return page("Spectrum", failed(r));
    const sp = r.data;
    const isVessel = sp.spec.kind === "vessel_response";
    const dof = isVessel ? "heave" : undefined;
    const query = sp.spec.kind === "measured"
        ? { frequency_hz: (sp.spec.frequency_hz || []).join(","), dof }
        : { start: 0.02, stop: 1, points: 400, spacing: "log", dof };
    const samples = await call(client.GET("/api/v1/spectra/{id}/samples", { params: { path: { id: sp.id }, query } }));
    const stats = sp.spec.kind === "measured" && sp.spec.metric !== "psd" ? null
        : await call(client.GET("/api/v1/spectra/{id}/statistics", { params: { path: { id: sp.id }, query: { dof } } }));
    const rows = samples.ok ? samples.data.frequency_hz.map((f, i) => ({ f, v: samples.data.value[i] })).filter((x) => x.v !== null && x.v > 0) : [];
    const actions = h("div", { class: "actions" });
    actions.append(archiveButton("spectra", sp.id, sp.spec.name || sp.id, actions));
    page(`Spectrum ${sp.spec.name} (revision ${sp.revision})`, h("p", { class: "muted" }, `${sp.spec.kind} · id ${sp.id}`), actions, stats && stats.ok ? h("table", {}, h("tbody", {}, Object.entries(stats.data).flatMap(([k, v]) => (typeof v === "number" ? [h("tr", {}, h("th", {}, k), h("td", { class: "num" }, fmt(v, 4)))] : [])))) : null, samples.ok ? plots([{ name: "samples", title: `${samples.data.quantity} ${samples.data.metric} [${samples.data.unit}]`, spec: {
                $schema: "https://vega.github.io/schema/vega-lite/v5.json", width: 640, height: 260, data: { values: rows }, mark: { type: "line", point: sp.spec.kind === "measured" },
                encoding: { x: { field: "f", type: "quantitative", scale: { type: "log" }, title: "frequency [Hz]" }, y: { field: "v", type: "quantitative", scale: { type: "log" }, title: samples.data.unit } }
            } }]) : failed(samples), h("h2", {}, "Stored body"), h("pre", {}, JSON.stringify(sp.spec, null, 2)));
}
// ---- analyses -------------------------------------------------------------------------------
/**
 * A kind's form defaults, from the contract alone (no list of kinds in this page): its
 * request schema (`JobRequest`'s mapping → `…JobRequest` → its `input`) says whether it takes
 * a stored cabin (`cabin_id`) or vessel (`vessel_id`); its example (the kind's
 * `examples/<kind>.json`) is the form's starting parameters, less the inline cabin and vessel
 * that the pickers replace.
 */
async function kindDefaults(kind) {
    const s = await schemas();
    const name = (ref) => (typeof ref === "string" ? ref.split("/").pop() || "" : "");
    const job = s[name(s.JobRequest?.discriminator?.mapping?.[kind])];
    const input = s[name(job?.properties?.input?.$ref)];
    const props = input?.properties || {};
    const example = input?.examples?.[0];
    const params = isRecord(example) ? { ...example } : {};
    const cabin = "cabin_id" in props && "cabin" in params;
    const vessel = "vessel_id" in props;
    if (cabin)
        delete params.cabin;
    if (vessel)
        delete params.vessel;
    return { cabin, vessel, params };
}
async function newJobPage(query) {
    const kinds = await enumOf("Kind", []);
    const [cl, vl] = await Promise.all([cabinsList(), vesselsList()]);
    if (!cl.ok)
        return page("Run an analysis", failed(cl));
    if (!vl.ok)
        return page("Run an analysis", failed(vl));
    const cabins = cl.data, vessels = vl.data;
    const form = h("form", { novalidate: true, "aria-label": "Analysis" });
    const params = h("textarea", { id: "job-params", rows: 12, dataset: { pointer: "/" }, "aria-describedby": "params-help" });
    const kindSel = selectField("Kind", "/kind", kinds, query.get("kind") || "modal", { onchange: () => fill(true) });
    const cabinSel = selectField("Cabin", "/cabin_id", [["", "— none (give it in the parameters) —"], ...cabins.map((c) => [c.id, `${c.spec.name || c.id} (rev ${c.revision})`])], query.get("cabin") || cabins.at(-1)?.id || "");
    const vesselSel = selectField("Vessel", "/vessel_id", [["", "— none —"], ...vessels.map((v) => [v.id, `${v.spec.name} (rev ${v.revision})`])], vessels.at(-1)?.id || "");
    async function fill(reset) {
        const d = await kindDefaults(kindSel.input.value);
        if (reset || !params.value)
            params.value = JSON.stringify(d.params, null, 2);
        if (reset && !d.cabin)
            cabinSel.input.value = "";
        if (reset && d.cabin && !cabinSel.input.value)
            cabinSel.input.value = query.get("cabin") || cabins.at(-1)?.id || "";
        vesselSel.box.hidden = !d.vessel;
    }
    form.append(h("fieldset", {}, h("legend", {}, "Analysis"), h("div", { class: "grid" }, kindSel.box, cabinSel.box, vesselSel.box), h("div", { class: "field" }, h("label", { for: "job-params" }, "Parameters (JSON: the kind's input besides cabin_id and vessel_id; units in the field names)"), params, h("span", { id: "params-help", class: "muted" }, "See the kind's input schema in the ", h("a", { href: "/docs/" }, "API docs"), "."))), h("div", { class: "actions" }, h("button", { type: "submit" }, "Run")));
    await fill(false);
    form.addEventListener("submit", async (e) => {
        e.preventDefault();
        let input;
        try {
            const parsed = JSON.parse(params.value || "{}");
            if (!isRecord(parsed))
                throw new Error("the parameters are not a JSON object");
            input = parsed;
        }
        catch (err) {
            return showProblem(form, { title: "Parameters are not JSON", detail: String(err), pointer: "/" });
        }
        if (cabinSel.input.value)
            input.cabin_id = cabinSel.input.value;
        if (!vesselSel.box.hidden && vesselSel.input.value)
            input.vessel_id = vesselSel.input.value;
        const r = await call(client.POST("/api/v1/jobs", { body: submitted({ kind: kindSel.input.value, input }) }));
        if (!r.ok) {
            // Pointers into the input: cabin_id / vessel_id have their selects; the rest are the
            // parameters' (shown beside the text area with their pointer).
            const p = structuredClone(r.data);
            if (p && typeof p === "object") {
                for (const x of p.errors || [])
                    if (!/^\/input\/(cabin_id|vessel_id)/.test(x.pointer || "") && x.pointer?.startsWith("/input"))
                        x.detail = `${x.pointer.slice(6) || "/"}: ${x.detail}`;
            }
            return showProblem(form, p, "/input");
        }
        location.hash = `#/jobs/${r.data.id}`;
    });
    page("Run an analysis", cabins.length ? null : h("p", { class: "note" }, "No stored cabin yet: ", h("a", { href: "#/cabins/new" }, "create one"), " or give `cabin` in the parameters."), form);
}
/** A stored time as the reader's local date and time (the UTC text as its tooltip). */
function localTime(iso) {
    const d = new Date(iso);
    return h("time", { datetime: iso, title: iso }, Number.isNaN(d.getTime()) ? iso : d.toLocaleString());
}
async function jobsPage() {
    const [r, cabins] = await Promise.all([call(client.GET("/api/v1/jobs", { params: { query: { limit: 100 } } })), cabinsList()]);
    if (!r.ok)
        return page("Analyses", failed(r));
    // Cabins by id, to name each job's cabin (a cabin the caller cannot list shows its revision only).
    const names = new Map((cabins.ok ? cabins.data : []).map((c) => [c.id, c.spec.name || c.id]));
    page("Analyses", h("div", { class: "actions" }, h("a", { class: "button", href: "#/jobs/new" }, "Run an analysis")), r.data.items.length ? h("div", { class: "table-wrap" }, h("table", { class: "jobs" }, h("thead", {}, h("tr", {}, ["Job", "Kind", "Status", "Created", "Cabin"].map((t) => h("th", {}, t)))), h("tbody", {}, r.data.items.slice().reverse().map((j) => h("tr", {}, 
    // The whole id: two jobs' first characters may be the same (UUIDv7 starts with the time).
    h("td", {}, h("a", { href: `#/jobs/${j.id}` }, h("code", { class: "id" }, j.id))), h("td", {}, j.kind), h("td", {}, h("span", { class: `status ${j.status}` }, j.status)), h("td", {}, localTime(j.created_at)), h("td", {}, j.cabin_id ? h("a", { href: `#/cabins/${j.cabin_id}` }, `${names.get(j.cabin_id) ?? "cabin"} (revision ${j.cabin_revision})`) : "inline"))))))
        : h("p", { class: "muted" }, "No analyses yet."));
}
let polling;
async function jobPage(id) {
    clearTimeout(polling);
    const status = h("p", { role: "status", "aria-live": "polite" });
    const body = h("div", {});
    page("Analysis", status, body);
    const tick = async () => {
        const r = await call(client.GET("/api/v1/jobs/{id}", { params: { path: { id } } }));
        if (!r.ok) {
            status.replaceChildren(failed(r));
            return;
        }
        const j = r.data;
        const h1 = main().querySelector("h1");
        if (h1)
            h1.textContent = `Analysis ${j.kind} · ${j.id}`;
        const cancel = () => call(client.POST("/api/v1/jobs/{id}/cancel", { params: { path: { id: j.id } } }));
        status.replaceChildren(...[h("span", { class: `status ${j.status}` }, j.status), " ",
            j.status === "running" || j.status === "queued" ? h("progress", { max: 1, value: j.progress, "aria-label": "progress" }) : null,
            j.status === "running" ? ` ${Math.round(100 * j.progress)} %` : "", j.error ? h("span", { class: "muted" }, ` — ${j.error}`) : "",
            j.status === "queued" || j.status === "running" ? h("button", { type: "button", class: "secondary", style: "margin-left:1rem", onclick: cancel }, "Cancel") : null].filter((x) => x !== null && x !== ""));
        if (j.status === "queued" || j.status === "running") {
            polling = setTimeout(tick, 400);
            return;
        }
        if (j.status !== "succeeded")
            return;
        const rep = await call(getReport(j.id));
        if (!rep.ok) {
            body.replaceChildren(failed(rep));
            return;
        }
        body.replaceChildren(...reportView(j, rep.data));
    };
    await tick();
    const here = location.hash;
    window.addEventListener("hashchange", () => { if (location.hash !== here)
        clearTimeout(polling); }, { once: true });
}
const getReport = (id) => client.GET("/api/v1/jobs/{id}/report", { params: { path: { id } } });
function reportView(job, rep) {
    const id = job.id;
    const out = [
        h("div", { class: "actions" }, h("a", { class: "button secondary", href: `/api/v1/jobs/${id}/report`, download: `report-${id}.json`,
            onclick: withKey(() => client.GET("/api/v1/jobs/{id}/report", { params: { path: { id } }, parseAs: "blob" })) }, "Download JSON report"), h("a", { class: "button secondary", href: `/api/v1/jobs/${id}/report.html`, target: "_blank",
            onclick: withKey(() => client.GET("/api/v1/jobs/{id}/report.html", { params: { path: { id } }, parseAs: "blob" })) }, "Printable HTML report")),
        h("p", {}, rep.summary),
        h("p", { class: "muted" }, `input hash ${rep.input_hash}`, job.cabin_id ? [" · ", h("a", { href: `#/cabins/${job.cabin_id}`, class: "cabin-link" }, `the cabin ${job.cabin_id}`), ` at revision ${job.cabin_revision}`] : " · inline cabin"),
        ...rep.warnings.map((w) => h("div", { class: "warn" }, w)),
    ];
    const r = rep.result || {};
    // What the page shows besides the plots: the verdict and findings of a design-approval
    // check, the modes of a modal analysis (typed by the report's kind).
    const verdict = rep.kind === "approval_check" ? rep.result.verdict : undefined;
    const findings = rep.kind === "approval_check" ? rep.result.findings : undefined;
    const modes = rep.kind === "modal" ? rep.result.modes : undefined;
    if (verdict)
        out.push(h("p", {}, "Verdict: ", h("span", { class: verdict === "pass" ? "verdict-pass" : "verdict-fail" }, String(verdict).toUpperCase())));
    if (Array.isArray(modes)) {
        out.push(h("h2", {}, "Modes"), h("div", { class: "table-wrap" }, h("table", { class: "modes" }, h("thead", {}, h("tr", {}, ["Mode", "f [Hz]", "f [cpm]", "dominant DOF", "kinetic energy surge/sway/heave/roll/pitch/yaw [%]"].map((t, i) => h("th", { class: i && i < 3 ? "num" : "" }, t)))), h("tbody", {}, modes.map((m) => h("tr", {}, h("td", {}, m.index), h("td", { class: "num frequency" }, fmt(m.frequency_hz, 3)), h("td", { class: "num" }, fmt(m.frequency_cpm, 3)), h("td", {}, m.dominant_dof), h("td", {}, (m.kinetic_energy_percent || []).map((e) => fmt(e, 2)).join(" / "))))))));
    }
    if (Array.isArray(findings) && findings.length) {
        out.push(h("h2", {}, "Findings"), h("div", { class: "table-wrap" }, h("table", {}, h("thead", {}, h("tr", {}, ["Rule", "Severity", "Message"].map((t) => h("th", {}, t)))), h("tbody", {}, findings.map((f) => h("tr", {}, h("td", {}, f.rule), h("td", {}, f.severity), h("td", {}, f.message)))))));
    }
    out.push(h("h2", {}, "Plots"), ...plots(rep.plots || []));
    out.push(h("details", {}, h("summary", {}, "All numbers (the report's result as JSON)"), h("pre", {}, JSON.stringify(r, null, 2))));
    return out;
}
/**
 * Inline CSV data (`values` as text with `format.type = "csv"`, how the wide Bode tables
 * travel) as rows, in place. Vega's own CSV reader compiles a row constructor with
 * `new Function`, which the page's Content-Security-Policy (no `unsafe-eval`) forbids.
 * Cells are numbers where they parse as one, empty cells null, the rest strings.
 */
function inlineCsv(node) {
    if (Array.isArray(node)) {
        node.forEach(inlineCsv);
        return node;
    }
    if (!isRecord(node))
        return node;
    const n = node;
    if (typeof n.values === "string" && isRecord(n.format) && n.format.type === "csv") {
        const lines = n.values.split(/\r?\n/).filter((l) => l.length);
        const split = (l) => [...l.matchAll(/("([^"]|"")*"|[^,]*)(,|$)/g)].slice(0, -1).map((m) => m[1].startsWith('"') ? m[1].slice(1, -1).replace(/""/g, '"') : m[1]);
        const head = split(lines[0]);
        n.values = lines.slice(1).map((l) => Object.fromEntries(split(l).map((c, i) => [head[i], c === "" ? null : Number.isFinite(Number(c)) ? Number(c) : c])));
        delete n.format;
    }
    for (const v of Object.values(n))
        if (v && typeof v === "object")
            inlineCsv(v);
    return node;
}
/** Renders Vega-Lite plots with vega-embed (vendored). SVG, so marks are in the page. */
function plots(list) {
    return list.map((p) => {
        const box = h("figure", { class: "plot", dataset: { plot: p.name } }, h("figcaption", {}, p.title));
        const target = h("div", {});
        box.append(target);
        if (window.vegaEmbed) {
            window.vegaEmbed(target, inlineCsv(structuredClone(p.spec)), { renderer: "svg", actions: { export: true, source: false, compiled: false, editor: false }, ast: true, expr: window.vega?.expressionInterpreter })
                .catch((e) => target.replaceChildren(h("div", { class: "alert" }, `Plot ${p.name}: ${e instanceof Error ? e.message : String(e)}`)));
        }
        else {
            target.append(h("p", { class: "muted" }, "Vega did not load."));
        }
        return box;
    });
}
// ---- routing --------------------------------------------------------------------------------
/** A link to an API resource, followed with the key when one is set (a plain link cannot
 * carry an Authorization header): fetched through the client, then saved or opened from a blob. */
function withKey(get) {
    return async (e) => {
        if (!apiKey())
            return;
        e.preventDefault();
        const a = e.currentTarget;
        if (!(a instanceof HTMLAnchorElement))
            return;
        const r = await get();
        const blob = r.data ?? new Blob([typeof r.error === "string" ? r.error : JSON.stringify(r.error)], { type: "application/problem+json" });
        const url = URL.createObjectURL(blob);
        if (a.hasAttribute("download")) {
            const d = h("a", { href: url, download: a.getAttribute("download") });
            document.body.append(d);
            d.click();
            d.remove();
        }
        else {
            window.open(url, "_blank");
        }
        setTimeout(() => URL.revokeObjectURL(url), 60000);
    };
}
/** The header's key form and the caller the server sees (`GET /api/v1/me`). */
async function showCaller() {
    const box = document.getElementById("caller");
    if (!box)
        return;
    const r = await call(client.GET("/api/v1/me"));
    const who = r.ok
        ? `${r.data.name} (${r.data.role}${r.data.mode === "local" ? ", local server without keys" : ""})`
        : (apiKey() ? "key not accepted" : "an API key is needed");
    const id = nextId("key");
    const input = h("input", { id, type: "password", autocomplete: "off", placeholder: "dvk_…", value: apiKey(), "aria-label": "API key" });
    box.replaceChildren(h("span", { class: "muted", "aria-live": "polite" }, who), h("form", { class: "inline", onsubmit: (e) => {
            e.preventDefault();
            if (input.value.trim())
                sessionStorage.setItem(KEY_SLOT, input.value.trim());
            else
                sessionStorage.removeItem(KEY_SLOT);
            showCaller();
            route();
        } }, h("label", { for: id, class: "visually-hidden" }, "API key"), input, h("button", { type: "submit", class: "secondary" }, "Use key")));
}
async function route() {
    const [path, qs] = (location.hash.slice(1) || "/").split("?");
    const query = new URLSearchParams(qs || "");
    const parts = path.split("/").filter(Boolean);
    for (const a of document.querySelectorAll(".top nav a")) {
        a.toggleAttribute("aria-current", a.getAttribute("href") === `#/${parts[0] || ""}`);
        if (a.hasAttribute("aria-current"))
            a.setAttribute("aria-current", "page");
    }
    clearTimeout(polling);
    try {
        switch (parts[0]) {
            case undefined: return await home();
            case "cabins": return parts[1] ? await cabinPage(parts[1] === "new" ? null : parts[1]) : await resourceList("cabins", "Cabins", [["Mass [kg]", (c) => c.spec.mass_kg], ["Mounts", (c) => c.spec.mounts.length]], cabinsList);
            case "vessels": return parts[1] ? await vesselPage(parts[1] === "new" ? null : parts[1]) : await resourceList("vessels", "Vessels", [["Type", (v) => v.spec.vessel_type], ["Sources", (v) => (v.spec.sources || []).length + (v.spec.cutter ? 1 : 0)]], vesselsList);
            case "spectra": return parts[1] && parts[1] !== "new" ? await spectrumPage(parts[1]) : await spectraPage();
            case "jobs": return parts[1] === "new" ? await newJobPage(query) : parts[1] ? await jobPage(parts[1]) : await jobsPage();
            default: return page("Not found", h("p", {}, "No such page. ", h("a", { href: "#/" }, "Start page")));
        }
    }
    catch (e) {
        page("Error", h("div", { class: "alert" }, String(e instanceof Error && e.message ? e.message : JSON.stringify(e))));
    }
}
window.addEventListener("hashchange", route);
showCaller();
route();

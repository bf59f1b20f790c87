//! A picture of the input: plan (x–y) and side (x–z) views of the cabin drawn from its spec
//! (box, CoG, mounts with name and stiffness, named points), and each mode shape as the
//! displaced outline over the undisplaced one.
//!
//! Hand-written SVG rather than plotters: the point of the drawing is that a mount entered at
//! the wrong coordinate shows at the wrong place, so every element sits at exactly
//! [`View::to_px`] of its deck coordinates and the transform is stated on the drawing
//! (`data-*` attributes and the caption), which the tests read back.

use std::fmt::Write;

use analysis::cabin::CabinSpec;
use analysis::dof::{point_transform, Vec6};
use analysis::modal::Mode;
use nalgebra::Vector3;

use crate::fmt::{esc, sig};

/// Which deck axes a view shows: `(horizontal, vertical)` on paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Projection {
    /// Looking down: x (forward) to the right, y (port) up the page.
    Plan,
    /// Looking to port from starboard: x (forward) to the right, z (up) up the page.
    Side,
}

impl Projection {
    /// The deck axes `(u, v)` drawn across and up the page (0 = x, 1 = y, 2 = z).
    pub fn axes(self) -> (usize, usize) {
        match self {
            Projection::Plan => (0, 1),
            Projection::Side => (0, 2),
        }
    }

    fn title(self) -> &'static str {
        match self {
            Projection::Plan => "Plan view (x–y, looking down)",
            Projection::Side => "Side view (x–z, looking to port)",
        }
    }

    fn axis_labels(self) -> (&'static str, &'static str) {
        match self {
            Projection::Plan => ("x forward", "y port"),
            Projection::Side => ("x forward", "z up"),
        }
    }
}

/// The view transform of one drawing: deck metres to SVG pixels, the same scale on both
/// axes, the page's vertical axis pointing down (hence the sign).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    pub projection: Projection,
    pub scale_px_per_m: f64,
    /// Deck coordinate at the left edge of the drawing area [m].
    pub u_min_m: f64,
    /// Deck coordinate at the top edge of the drawing area [m].
    pub v_max_m: f64,
    /// Blank border around the drawing area [px].
    pub margin_px: f64,
    pub width_px: f64,
    pub height_px: f64,
}

impl View {
    /// `(px, py)` of the deck point whose projected coordinates are `(u, v)` [m].
    pub fn to_px(&self, u_m: f64, v_m: f64) -> (f64, f64) {
        (
            self.margin_px + self.scale_px_per_m * (u_m - self.u_min_m),
            self.margin_px + self.scale_px_per_m * (self.v_max_m - v_m),
        )
    }

    /// `(px, py)` of a deck point `p` [m] in this view.
    pub fn project(&self, p: &[f64; 3]) -> (f64, f64) {
        let (a, b) = self.projection.axes();
        self.to_px(p[a], p[b])
    }
}

/// Everything the drawing shows, in deck axes [m].
#[derive(Debug, Clone)]
pub struct Geometry {
    pub cog_m: [f64; 3],
    /// The 8 corners of the outline: `box_m` centred on the CoG, or (no box given) the
    /// bounding box of the CoG, mounts and points.
    pub corners_m: [[f64; 3]; 8],
    /// Whether the outline is the spec's `box_m` (false: the bounding box of what is given).
    pub outline_is_box: bool,
    /// `(name, position, stiffness label)`.
    pub mounts: Vec<(String, [f64; 3], String)>,
    pub points: Vec<(String, [f64; 3])>,
}

/// The 12 edges of a box by corner index (corner bit 0: +x, bit 1: +y, bit 2: +z).
const EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

fn corners(lo: [f64; 3], hi: [f64; 3]) -> [[f64; 3]; 8] {
    std::array::from_fn(|i| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    })
}

fn stiffness_label(m: &analysis::cabin::MountSpec) -> String {
    let mut s = match (&m.stiffness_n_per_m, &m.dynamic_stiffness) {
        (Some(k), _) => format!(
            "k {}/{}/{} kN/m",
            sig(k[0] / 1e3, 3),
            sig(k[1] / 1e3, 3),
            sig(k[2] / 1e3, 3)
        ),
        (None, Some(_)) => "k(f) table".to_string(),
        (None, None) => String::new(),
    };
    if m.nsm.is_some() {
        s.push_str(" + NSM");
    }
    s
}

impl Geometry {
    pub fn of(spec: &CabinSpec) -> Geometry {
        let cog = spec.cog_m;
        let mounts: Vec<_> = spec
            .mounts
            .iter()
            .map(|m| (m.name.clone(), m.position_m, stiffness_label(m)))
            .collect();
        let points: Vec<_> = spec
            .points
            .iter()
            .map(|p| (p.name.clone(), p.position_m))
            .collect();
        let (corners_m, outline_is_box) = match spec.box_m {
            Some(b) => (
                corners(
                    std::array::from_fn(|i| cog[i] - b[i] / 2.0),
                    std::array::from_fn(|i| cog[i] + b[i] / 2.0),
                ),
                true,
            ),
            None => {
                let mut lo = cog;
                let mut hi = cog;
                for p in mounts
                    .iter()
                    .map(|m| &m.1)
                    .chain(points.iter().map(|p| &p.1))
                {
                    for i in 0..3 {
                        lo[i] = lo[i].min(p[i]);
                        hi[i] = hi[i].max(p[i]);
                    }
                }
                (corners(lo, hi), false)
            }
        };
        Geometry {
            cog_m: cog,
            corners_m,
            outline_is_box,
            mounts,
            points,
        }
    }

    fn all_points(&self) -> impl Iterator<Item = &[f64; 3]> {
        self.corners_m
            .iter()
            .chain(std::iter::once(&self.cog_m))
            .chain(self.mounts.iter().map(|m| &m.1))
            .chain(self.points.iter().map(|p| &p.1))
    }

    /// Bounds `(lo, hi)` per deck axis of everything drawn, padded so a mode's displaced
    /// outline (at most 10 % of the largest dimension, see [`mode_scale`]) stays inside.
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in self.all_points() {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        let size = self.largest_dimension_m();
        let pad = 0.15 * size;
        (lo.map(|x| x - pad), hi.map(|x| x + pad))
    }

    /// The largest side of the outline [m] (1 m for a degenerate outline, e.g. one mount
    /// under the CoG, so the scale stays finite).
    pub fn largest_dimension_m(&self) -> f64 {
        let (lo, hi) = (self.corners_m[0], self.corners_m[7]);
        let d = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
        if d > 0.0 {
            d
        } else {
            1.0
        }
    }

    /// The view of `projection` fitting `max_w_px × max_h_px` (margins included).
    pub fn view(&self, projection: Projection, max_w_px: f64, max_h_px: f64) -> View {
        let (lo, hi) = self.bounds();
        let (a, b) = projection.axes();
        let margin = 36.0;
        let (du, dv) = ((hi[a] - lo[a]).max(1e-9), (hi[b] - lo[b]).max(1e-9));
        let scale = ((max_w_px - 2.0 * margin) / du).min((max_h_px - 2.0 * margin) / dv);
        View {
            projection,
            scale_px_per_m: scale,
            u_min_m: lo[a],
            v_max_m: hi[b],
            margin_px: margin,
            width_px: 2.0 * margin + scale * du,
            height_px: 2.0 * margin + scale * dv,
        }
    }

    /// Both views at one scale (the smaller of the two fits), so plan and side compare.
    pub fn views(&self, max_w_px: f64, max_h_px: f64) -> (View, View) {
        let p = self.view(Projection::Plan, max_w_px, max_h_px);
        let s = self.view(Projection::Side, max_w_px, max_h_px);
        let scale = p.scale_px_per_m.min(s.scale_px_per_m);
        let rescale = |v: View| {
            let k = scale / v.scale_px_per_m;
            View {
                scale_px_per_m: scale,
                width_px: 2.0 * v.margin_px + k * (v.width_px - 2.0 * v.margin_px),
                height_px: 2.0 * v.margin_px + k * (v.height_px - 2.0 * v.margin_px),
                ..v
            }
        };
        (rescale(p), rescale(s))
    }
}

/// Rigid-body displacement of deck point `p` for the cabin motion `q` about `cog`:
/// `u = T q`, `T = [I₃, −skew(r)]`, `r = p − cog` (the model's own kinematics,
/// `analysis::dof::point_transform`; docs/design.md, Modal analysis).
pub fn displace(p: &[f64; 3], cog: &[f64; 3], q: &[f64; 6]) -> [f64; 3] {
    let r = Vector3::new(p[0] - cog[0], p[1] - cog[1], p[2] - cog[2]);
    let u = point_transform(&r) * Vec6::from_column_slice(q);
    [u[0], u[1], u[2]]
}

/// The factor by which a mode shape is multiplied for drawing: its largest corner
/// displacement becomes 10 % of the outline's largest side (a readable size; the mode
/// shape's amplitude itself is arbitrary). 0 for a zero shape.
pub fn mode_scale(g: &Geometry, shape: &[f64; 6]) -> f64 {
    let largest = g
        .corners_m
        .iter()
        .map(|c| {
            let u = displace(c, &g.cog_m, shape);
            (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
        })
        .fold(0.0, f64::max);
    if largest > 0.0 {
        0.1 * g.largest_dimension_m() / largest
    } else {
        0.0
    }
}

/// The outline's corners displaced by `factor × shape`.
pub fn displaced_corners(g: &Geometry, shape: &[f64; 6], factor: f64) -> [[f64; 3]; 8] {
    g.corners_m.map(|c| {
        let u = displace(&c, &g.cog_m, shape);
        [
            c[0] + factor * u[0],
            c[1] + factor * u[1],
            c[2] + factor * u[2],
        ]
    })
}

fn svg_open(out: &mut String, v: &View, class: &str) {
    let _ = write!(
        out,
        r#"<svg class="{class}" viewBox="0 0 {w:.0} {h:.0}" width="{w:.0}" height="{h:.0}" role="img" data-projection="{proj}" data-scale-px-per-m="{s}" data-u-min-m="{u}" data-v-max-m="{vm}" data-margin-px="{m}">"#,
        w = v.width_px,
        h = v.height_px,
        proj = match v.projection {
            Projection::Plan => "plan",
            Projection::Side => "side",
        },
        s = v.scale_px_per_m,
        u = v.u_min_m,
        vm = v.v_max_m,
        m = v.margin_px,
    );
}

fn outline_path(v: &View, c: &[[f64; 3]; 8]) -> String {
    let mut d = String::new();
    for (a, b) in EDGES {
        let (x0, y0) = v.project(&c[a]);
        let (x1, y1) = v.project(&c[b]);
        let _ = write!(d, "M{x0:.2} {y0:.2}L{x1:.2} {y1:.2}");
    }
    d
}

/// Axis arrows in the lower left corner and a scale bar of a round length.
fn axes_and_scale(out: &mut String, v: &View) {
    let (ul, vl) = v.projection.axis_labels();
    let (x0, y0) = (8.0, v.height_px - 8.0);
    let _ = write!(
        out,
        r##"<g class="axes"><path d="M{x0} {y0}h28M{x0} {y0}v-28" stroke="#444" fill="none" marker-end="none"/><text x="{tx}" y="{y0}" font-size="10">{ul}</text><text x="{x0}" y="{ty}" font-size="10">{vl}</text></g>"##,
        tx = x0 + 31.0,
        ty = y0 - 31.0,
    );
    // A bar of 10^n, 2·10^n or 5·10^n metres, about 80 px long.
    let target = 80.0 / v.scale_px_per_m;
    let p = 10f64.powf(target.log10().floor());
    let len = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * p)
        .rfind(|l| *l <= target)
        .unwrap_or(p);
    let px = len * v.scale_px_per_m;
    let xs = v.width_px - px - 8.0;
    let _ = write!(
        out,
        r##"<g class="scale-bar"><path d="M{xs:.2} {y:.2}h{px:.2}" stroke="#000" stroke-width="2"/><text x="{xs:.2}" y="{ty:.2}" font-size="10">{l} m</text></g>"##,
        y = v.height_px - 8.0,
        ty = v.height_px - 12.0,
        l = sig(len, 2),
    );
}

/// One view of the cabin as it was entered.
pub fn input_view_svg(g: &Geometry, v: &View) -> String {
    let mut out = String::with_capacity(4096);
    svg_open(&mut out, v, "input-view");
    let _ = write!(
        out,
        r##"<path class="outline" d="{}" stroke="#333" stroke-width="1.5" fill="none"/>"##,
        outline_path(v, &g.corners_m)
    );
    let (cx, cy) = v.project(&g.cog_m);
    let _ = write!(
        out,
        r##"<g class="cog"><circle cx="{cx:.2}" cy="{cy:.2}" r="6" fill="none" stroke="#000"/><path d="M{l:.2} {cy:.2}H{r:.2}M{cx:.2} {t:.2}V{b:.2}" stroke="#000"/><text x="{tx:.2}" y="{ty:.2}" font-size="11">CoG</text></g>"##,
        l = cx - 8.0,
        r = cx + 8.0,
        t = cy - 8.0,
        b = cy + 8.0,
        tx = cx + 8.0,
        ty = cy - 8.0,
    );
    for (name, p, k) in &g.mounts {
        let (x, y) = v.project(p);
        let _ = write!(
            out,
            r##"<g class="mount"><circle class="mount" data-name="{n}" cx="{x:.2}" cy="{y:.2}" r="5" fill="#c0392b"/><text x="{tx:.2}" y="{y1:.2}" font-size="11">{n}</text><text x="{tx:.2}" y="{y2:.2}" font-size="9" fill="#555">{k}</text></g>"##,
            n = esc(name),
            k = esc(k),
            tx = x + 7.0,
            y1 = y + 4.0,
            y2 = y + 15.0,
        );
    }
    for (name, p) in &g.points {
        let (x, y) = v.project(p);
        let _ = write!(
            out,
            r##"<g class="point"><rect class="point" data-name="{n}" x="{x0:.2}" y="{y0:.2}" width="7" height="7" fill="#2471a3" transform="rotate(45 {x:.2} {y:.2})"/><text x="{tx:.2}" y="{ty:.2}" font-size="11" fill="#2471a3">{n}</text></g>"##,
            n = esc(name),
            x0 = x - 3.5,
            y0 = y - 3.5,
            tx = x + 7.0,
            ty = y - 6.0,
        );
    }
    axes_and_scale(&mut out, v);
    out.push_str("</svg>");
    out
}

/// One view of a mode: the displaced outline (solid) over the undisplaced one (dashed).
pub fn mode_view_svg(g: &Geometry, v: &View, shape: &[f64; 6], factor: f64) -> String {
    let mut out = String::with_capacity(2048);
    svg_open(&mut out, v, "mode-view");
    let _ = write!(
        out,
        r##"<path class="undisplaced" d="{}" stroke="#999" stroke-dasharray="4 3" fill="none"/><path class="displaced" d="{}" stroke="#c0392b" stroke-width="1.5" fill="none"/>"##,
        outline_path(v, &g.corners_m),
        outline_path(v, &displaced_corners(g, shape, factor)),
    );
    for (_, p, _) in &g.mounts {
        let (x, y) = v.project(p);
        let _ = write!(
            out,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="3" fill="#c0392b" fill-opacity="0.5"/>"##
        );
    }
    axes_and_scale(&mut out, v);
    out.push_str("</svg>");
    out
}

/// The "Input drawing" block: both views with captions, and one figure per mode.
pub fn input_drawing_html(spec: &CabinSpec, modes: &[Mode]) -> String {
    let g = Geometry::of(spec);
    let (plan, side) = g.views(460.0, 340.0);
    let mut out = String::new();
    let outline = if g.outline_is_box {
        "outline: box_m centred on the CoG"
    } else {
        "outline: extent of the CoG, mounts and points (no box_m given)"
    };
    out.push_str(r#"<div class="views">"#);
    for v in [&plan, &side] {
        let _ = write!(
            out,
            r#"<figure class="drawing">{}<figcaption>{}; scale 1 m = {} px; {outline}. Mounts (red) with name and stiffness [kx/ky/kz], named points (blue).</figcaption></figure>"#,
            input_view_svg(&g, v),
            v.projection.title(),
            sig(v.scale_px_per_m, 3),
        );
    }
    out.push_str("</div>");
    if !modes.is_empty() {
        let (plan, side) = g.views(300.0, 220.0);
        out.push_str(r#"<h3>Mode shapes</h3><div class="modes">"#);
        for m in modes {
            let factor = mode_scale(&g, &m.shape);
            let _ = write!(
                out,
                r#"<figure class="mode"><div class="views">{}{}</div><figcaption>Mode {} — {} Hz, {}: displaced outline (red) over the undisplaced one (dashed); shape (dominant entry 1 m or rad) drawn ×{} so the largest corner motion is 10 % of the largest side; small-rotation kinematics.</figcaption></figure>"#,
                mode_view_svg(&g, &plan, &m.shape, factor),
                mode_view_svg(&g, &side, &m.shape, factor),
                m.index,
                sig(m.frequency_hz, 4),
                esc(&m.dominant_dof),
                sig(factor, 3),
            );
        }
        out.push_str("</div>");
    }
    out
}

//! Response amplitude operators of the vessel and the wave-induced motion spectrum at a point
//! on board (thesis §3.2.1.1–3.2.2: `S_r(f) = |RAO(f)|² S_ζ(f)`).
//!
//! A table gives, per DOF, amplitude and phase (convention `e^{+iωt}`, lag negative) per
//! heading and frequency, about a stated reference point in deck axes. Translations are per
//! metre of wave amplitude [m/m], rotations per metre [rad/m or deg/m, stated]. Between
//! table points amplitude and phase are interpolated linearly (phase along the shorter arc),
//! first in frequency, then in heading; outside the table nothing is extrapolated.
//!
//! At a point `p` the complex motion is the rigid-body transform of the reference motion:
//! `u_p = u_ref + θ × (p − ref)`, rotations unchanged (small angles; same `T = [I, −skew(r)]`
//! as for the mounts, docs/design.md, Modal analysis).

use nalgebra::{Complex, Vector3};
use serde::Deserialize;

use crate::dof::{point_transform, DOF_NAMES};
use crate::error::{from_value, Errors, InputError};

/// How rotational RAOs are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum RotationUnit {
    #[default]
    DegPerM,
    RadPerM,
}

/// One DOF's table: `amplitude[heading][frequency]`, `phase_deg[heading][frequency]`.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct DofRaoSpec {
    pub amplitude: Vec<Vec<f64>>,
    pub phase_deg: Vec<Vec<f64>>,
}

/// The RAO table as submitted. All six DOFs are required (give zeros where a motion is
/// negligible): a missing rotation would silently drop its lever-arm term at other points.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct RaoSpec {
    /// Point the RAOs refer to, in deck axes [m].
    pub reference_point_m: [f64; 3],
    /// Ascending, > 0 [Hz].
    pub frequencies_hz: Vec<f64>,
    /// Ascending within [0, 360) [deg]; 180 = head seas (waves from the bow).
    pub headings_deg: Vec<f64>,
    #[serde(default)]
    pub rotation_unit: RotationUnit,
    pub surge: DofRaoSpec,
    pub sway: DofRaoSpec,
    pub heave: DofRaoSpec,
    pub roll: DofRaoSpec,
    pub pitch: DofRaoSpec,
    pub yaw: DofRaoSpec,
}

/// A validated RAO table (rotations held in rad/m).
#[derive(Debug, Clone, PartialEq)]
pub struct RaoTable {
    reference_m: Vector3<f64>,
    frequencies_hz: Vec<f64>,
    headings_deg: Vec<f64>,
    /// `[dof][heading][frequency]` amplitude and phase [rad].
    amplitude: [Vec<Vec<f64>>; 6],
    phase_rad: [Vec<Vec<f64>>; 6],
}

fn ascending(errs: &mut Errors, pointer: &str, xs: &[f64], lo: f64, hi: f64, unit: &str) {
    if xs.is_empty() {
        errs.push(pointer, "must have at least one value");
    }
    for (i, x) in xs.iter().enumerate() {
        let p = format!("{pointer}/{i}");
        if !errs.finite(&p, *x) {
            continue;
        }
        if !(*x >= lo && *x < hi) {
            errs.push(&p, format!("must lie in [{lo}, {hi}) {unit}"));
        } else if i > 0 && *x <= xs[i - 1] {
            errs.push(
                &p,
                "must be greater than the value before it (strictly ascending)",
            );
        }
    }
}

/// Checks one DOF's `rows[heading][frequency]` at `p`: one row per heading, one value per
/// frequency, each finite (and ≥ 0 when `nonneg`). A row of the wrong length is named once,
/// not value by value.
fn check_rows(errs: &mut Errors, p: &str, rows: &[Vec<f64>], nonneg: bool, nh: usize, nf: usize) {
    if rows.len() != nh {
        errs.push(
            p,
            format!("must have one row per heading ({nh}), has {}", rows.len()),
        );
        return;
    }
    for (h, row) in rows.iter().enumerate() {
        if row.len() != nf {
            errs.push(
                format!("{p}/{h}"),
                format!(
                    "must have one value per frequency ({nf}), has {}",
                    row.len()
                ),
            );
            continue;
        }
        for (i, x) in row.iter().enumerate() {
            let q = format!("{p}/{h}/{i}");
            if nonneg {
                errs.non_negative(&q, *x);
            } else {
                errs.finite(&q, *x);
            }
        }
    }
}

/// Every value of `rows` times `factor` (the amplitudes in SI: rotations deg → rad).
fn scaled(rows: &[Vec<f64>], factor: f64) -> Vec<Vec<f64>> {
    rows.iter()
        .map(|r| r.iter().map(|a| a * factor).collect())
        .collect()
}

/// Phases [deg] to rad, unwrapped along frequency (each step the shorter arc, in [−π, π)),
/// so the interpolation in frequency is a plain lerp on the hot path of sampling.
fn unwrapped_rad(rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
    rows.iter()
        .map(|r| {
            let mut prev: Option<f64> = None;
            r.iter()
                .map(|p| {
                    let x = match prev {
                        Some(q) => q + wrap_pi(p.to_radians() - q),
                        None => p.to_radians(),
                    };
                    prev = Some(x);
                    x
                })
                .collect()
        })
        .collect()
}

impl RaoTable {
    /// Parses and validates a table; `pointer` locates it in the whole input.
    pub fn from_json(value: &serde_json::Value, pointer: &str) -> Result<RaoTable, InputError> {
        let spec: RaoSpec = from_value(value, pointer)?;
        let mut errs = Errors::default();
        for (i, x) in spec.reference_point_m.iter().enumerate() {
            errs.finite(&format!("{pointer}/reference_point_m/{i}"), *x);
        }
        let pf = format!("{pointer}/frequencies_hz");
        ascending(
            &mut errs,
            &pf,
            &spec.frequencies_hz,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            "Hz",
        );
        let ph = format!("{pointer}/headings_deg");
        ascending(&mut errs, &ph, &spec.headings_deg, 0.0, 360.0, "deg");
        let (nh, nf) = (spec.headings_deg.len(), spec.frequencies_hz.len());
        let to_rad = |d: usize| match (d >= 3, spec.rotation_unit) {
            (true, RotationUnit::DegPerM) => std::f64::consts::PI / 180.0,
            _ => 1.0,
        };
        let dofs = [
            &spec.surge,
            &spec.sway,
            &spec.heave,
            &spec.roll,
            &spec.pitch,
            &spec.yaw,
        ];
        let mut amplitude: [Vec<Vec<f64>>; 6] = Default::default();
        let mut phase_rad: [Vec<Vec<f64>>; 6] = Default::default();
        for (d, t) in dofs.iter().enumerate() {
            let base = format!("{pointer}/{}", DOF_NAMES[d]);
            for (name, rows, nonneg) in [
                ("amplitude", &t.amplitude, true),
                ("phase_deg", &t.phase_deg, false),
            ] {
                check_rows(&mut errs, &format!("{base}/{name}"), rows, nonneg, nh, nf);
            }
            amplitude[d] = scaled(&t.amplitude, to_rad(d));
            phase_rad[d] = unwrapped_rad(&t.phase_deg);
        }
        errs.into_result()?;
        Ok(RaoTable {
            reference_m: Vector3::from(spec.reference_point_m),
            frequencies_hz: spec.frequencies_hz,
            headings_deg: spec.headings_deg,
            amplitude,
            phase_rad,
        })
    }

    pub fn reference_m(&self) -> [f64; 3] {
        self.reference_m.into()
    }
    pub fn frequencies_hz(&self) -> &[f64] {
        &self.frequencies_hz
    }
    pub fn headings_deg(&self) -> &[f64] {
        &self.headings_deg
    }

    /// The complex RAOs about the reference point at `(f, heading)`, rotations in rad/m;
    /// `None` outside the table (frequency outside its range, or a heading it does not
    /// bracket — a table that spans the circle wraps around 360°).
    pub fn at(&self, f_hz: f64, heading_deg: f64) -> Option<[Complex<f64>; 6]> {
        let fb = bracket(&self.frequencies_hz, f_hz)?;
        let hb = self.heading_bracket(heading_deg)?;
        let mut out = [Complex::new(0.0, 0.0); 6];
        for (d, o) in out.iter_mut().enumerate() {
            *o = self.interpolate(d, fb, hb);
        }
        Some(out)
    }

    /// One DOF's RAO between the bracketing table points: amplitude and phase linear in
    /// frequency, then in heading (phase along the shorter arc).
    fn interpolate(
        &self,
        d: usize,
        (i0, i1, tf): (usize, usize, f64),
        (h0, h1, th): (usize, usize, f64),
    ) -> Complex<f64> {
        let (a, p) = (&self.amplitude[d], &self.phase_rad[d]);
        // Phases are unwrapped along frequency at parse: a plain lerp is the shorter arc.
        let at_h = |h: usize| (lerp(a[h][i0], a[h][i1], tf), lerp(p[h][i0], p[h][i1], tf));
        let (a0, p0) = at_h(h0);
        let (a1, p1) = at_h(h1);
        Complex::from_polar(lerp(a0, a1, th), lerp_angle(p0, p1, th))
    }

    /// One DOF of the RAOs at `point_m`, prepared for sampling many frequencies: the heading
    /// bracket and the lever arm are found once, and only what that DOF needs is
    /// interpolated (a translation: itself and the two rotations of its `θ × r` term; a
    /// rotation: itself). `None` if the table does not bracket the heading. Same numbers as
    /// [`RaoTable::at_point`] (VALIDATION S15).
    pub fn dof_sampler(
        &self,
        heading_deg: f64,
        point_m: [f64; 3],
        dof: usize,
    ) -> Option<DofSampler<'_>> {
        assert!(dof < 6, "DOF index {dof} out of range");
        Some(DofSampler {
            table: self,
            heading: self.heading_bracket(heading_deg)?,
            lever_m: Vector3::from(point_m) - self.reference_m,
            dof,
        })
    }

    /// The RAOs at `point_m` (deck axes): translations through the rigid-body transform,
    /// rotations unchanged.
    pub fn at_point(
        &self,
        f_hz: f64,
        heading_deg: f64,
        point_m: [f64; 3],
    ) -> Option<[Complex<f64>; 6]> {
        let r = self.at(f_hz, heading_deg)?;
        Some(move_to(&r, &(Vector3::from(point_m) - self.reference_m)))
    }

    fn heading_bracket(&self, h: f64) -> Option<(usize, usize, f64)> {
        let hs = &self.headings_deg;
        let h = h.rem_euclid(360.0);
        if let Some(b) = bracket(hs, h) {
            return Some(b);
        }
        // Wrap only when the table spans the circle: its gap across 0° is no wider than the
        // widest gap inside it, so a user's 0–180° table is not silently mirrored.
        let (first, last) = (hs[0], *hs.last()?);
        let widest = hs.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        let gap = first + 360.0 - last;
        if hs.len() < 2 || gap > widest + 1e-9 {
            return None;
        }
        let n = hs.len() - 1;
        let t = if h >= last {
            (h - last) / gap
        } else {
            (h + 360.0 - last) / gap
        };
        Some((n, 0, t))
    }
}

/// One DOF of a table's RAOs at a fixed heading and point (see [`RaoTable::dof_sampler`]).
pub struct DofSampler<'a> {
    table: &'a RaoTable,
    heading: (usize, usize, f64),
    lever_m: Vector3<f64>,
    dof: usize,
}

impl DofSampler<'_> {
    /// The complex RAO of the DOF at `f_hz`; `None` outside the table's frequencies.
    /// A translation `i` at the point is `u_i + (θ × r)_i` with `r` the lever arm from the
    /// reference point (the row `i` of `T = [I, −skew(r)]`).
    pub fn at(&self, f_hz: f64) -> Option<Complex<f64>> {
        let t = self.table;
        let fb = bracket(&t.frequencies_hz, f_hz)?;
        let q = |d: usize| t.interpolate(d, fb, self.heading);
        let r = &self.lever_m;
        Some(match self.dof {
            0 => q(0) + q(4) * r.z - q(5) * r.y,
            1 => q(1) + q(5) * r.x - q(3) * r.z,
            2 => q(2) + q(3) * r.y - q(4) * r.x,
            d => q(d),
        })
    }
}

/// Moves complex 6-DOF motion by the lever arm `r` (`u_p = u + θ × r`).
pub fn move_to(q: &[Complex<f64>; 6], r: &Vector3<f64>) -> [Complex<f64>; 6] {
    let t = point_transform(r);
    let mut out = *q;
    for (row, o) in out.iter_mut().take(3).enumerate() {
        *o = (0..6).map(|j| q[j] * t[(row, j)]).sum();
    }
    out
}

/// Motion spectrum at a point from the wave spectrum: `S_r,i = |RAO_i|² S_ζ` per DOF
/// [m²/Hz for translations, rad²/Hz for rotations] (thesis §3.2.2).
pub fn response_psd(rao: &[Complex<f64>; 6], s_zeta: f64) -> [f64; 6] {
    rao.map(|r| r.norm_sqr() * s_zeta)
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// Interpolates an angle along the shorter arc.
fn lerp_angle(a: f64, b: f64, t: f64) -> f64 {
    a + wrap_pi(b - a) * t
}

/// The angle `d` in `[−π, π)` (the remainder is taken only when it is outside: sampling
/// calls this per frequency).
fn wrap_pi(d: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..PI).contains(&d) {
        d
    } else {
        (d + PI).rem_euclid(TAU) - PI
    }
}

/// `(i0, i1, t)` with `xs[i0] ≤ x ≤ xs[i1]` and weight `t` of `xs[i1]`; `None` outside.
fn bracket(xs: &[f64], x: f64) -> Option<(usize, usize, f64)> {
    let (first, last) = (*xs.first()?, *xs.last()?);
    if !(x >= first && x <= last) {
        return None;
    }
    if xs.len() == 1 {
        return Some((0, 0, 0.0));
    }
    let i1 = xs.partition_point(|v| *v < x).clamp(1, xs.len() - 1);
    let i0 = i1 - 1;
    Some((i0, i1, (x - xs[i0]) / (xs[i1] - xs[i0])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn zeros(nh: usize, nf: usize) -> serde_json::Value {
        json!({"amplitude": vec![vec![0.0; nf]; nh], "phase_deg": vec![vec![0.0; nf]; nh]})
    }

    /// A table with only roll: 2°/m with −30° phase at 0.1 and 0.2 Hz, at two headings.
    fn roll_table() -> RaoTable {
        let mut v = json!({
            "reference_point_m": [0.0, 0.0, 0.0],
            "frequencies_hz": [0.1, 0.2],
            "headings_deg": [90.0, 180.0],
            "rotation_unit": "deg_per_m",
        });
        for d in DOF_NAMES {
            v[d] = zeros(2, 2);
        }
        v["roll"] = json!({"amplitude": [[2.0, 1.0], [2.0, 1.0]], "phase_deg": [[-30.0, -30.0], [-30.0, -30.0]]});
        RaoTable::from_json(&v, "/rao").unwrap()
    }

    /// By hand: roll 2°/m = 0.034907 rad/m; at 0.15 Hz amplitude interpolates to 1.5°/m.
    /// Moved 10 m off the centreline (p = (0, 10, 0)): u = θ × r = (0, 0, 10 θx), so heave is
    /// 10 × the roll RAO with the same phase, sway 0; at p = (0, 10, 5) sway is −5 θx.
    /// With S_ζ = 0.5 m²/Hz, S_heave = (10 · 1.5π/180)² · 0.5.
    #[test]
    fn roll_rao_moved_ten_metres_off_the_centreline() {
        let t = roll_table();
        let r = t.at(0.15, 135.0).unwrap();
        let roll = 1.5f64.to_radians();
        assert!((r[3].norm() - roll).abs() < 1e-15);
        assert!((r[3].arg() - (-30f64).to_radians()).abs() < 1e-15);
        let p = t.at_point(0.15, 135.0, [0.0, 10.0, 0.0]).unwrap();
        assert!((p[2] - r[3] * 10.0).norm() < 1e-15);
        assert!(p[1].norm() < 1e-15 && p[0].norm() < 1e-15);
        let q = t.at_point(0.15, 135.0, [0.0, 10.0, 5.0]).unwrap();
        assert!((q[1] + r[3] * 5.0).norm() < 1e-15);
        let s = response_psd(&p, 0.5);
        assert!((s[2] - (10.0 * roll).powi(2) * 0.5).abs() < 1e-15);
        assert!((s[3] - roll * roll * 0.5).abs() < 1e-18);
    }

    /// The one-DOF sampler gives the numbers of the full transform, for every DOF, at table
    /// points and between them, at a point off all three axes (rounding only: 1e-12).
    #[test]
    fn dof_sampler_equals_at_point() {
        let mut spec = json!({
            "reference_point_m": [1.0, -2.0, 3.0],
            "frequencies_hz": [0.1, 0.2, 0.4],
            "headings_deg": [90.0, 180.0],
        });
        for (k, name) in DOF_NAMES.iter().enumerate() {
            let a: Vec<Vec<f64>> = (0..2)
                .map(|h| (0..3).map(|i| 0.1 + 0.3 * (k + h + i) as f64).collect())
                .collect();
            let p: Vec<Vec<f64>> = (0..2)
                .map(|h| {
                    (0..3)
                        .map(|i| -170.0 + 55.0 * (2 * k + h + 3 * i) as f64)
                        .collect()
                })
                .collect();
            spec[*name] = json!({"amplitude": a, "phase_deg": p});
        }
        let t = RaoTable::from_json(&spec, "/rao").unwrap();
        let point = [7.5, 4.0, -1.25];
        for dof in 0..6 {
            let s = t.dof_sampler(135.0, point, dof).unwrap();
            for f in [0.1, 0.13, 0.2, 0.31, 0.4] {
                let full = t.at_point(f, 135.0, point).unwrap()[dof];
                let one = s.at(f).unwrap();
                assert!(
                    (full - one).norm() <= 1e-12 * full.norm().max(1.0),
                    "{dof} {f}"
                );
            }
            assert!(s.at(0.05).is_none() && s.at(0.41).is_none());
        }
        assert!(t.dof_sampler(45.0, point, 2).is_none());
    }

    #[test]
    fn nothing_outside_the_table() {
        let t = roll_table();
        assert!(t.at(0.05, 135.0).is_none());
        assert!(t.at(0.25, 135.0).is_none());
        // 0–180° table does not span the circle: 270° is not invented from it.
        assert!(t.at(0.15, 270.0).is_none());
    }

    #[test]
    fn heading_wraps_for_a_table_around_the_circle() {
        let mut v = json!({
            "reference_point_m": [0.0, 0.0, 0.0],
            "frequencies_hz": [0.1],
            "headings_deg": [0.0, 90.0, 180.0, 270.0],
        });
        for d in DOF_NAMES {
            v[d] = zeros(4, 1);
        }
        v["heave"] = json!({"amplitude": [[1.0], [2.0], [3.0], [4.0]], "phase_deg": [[0.0], [0.0], [0.0], [0.0]]});
        let t = RaoTable::from_json(&v, "").unwrap();
        assert!((t.at(0.1, 315.0).unwrap()[2].norm() - 2.5).abs() < 1e-12);
        assert!((t.at(0.1, -45.0).unwrap()[2].norm() - 2.5).abs() < 1e-12);
    }

    #[test]
    fn phase_interpolates_along_the_shorter_arc() {
        let a = lerp_angle(170f64.to_radians(), (-170f64).to_radians(), 0.5);
        assert!((a.cos() + 1.0).abs() < 1e-12, "{}", a.to_degrees());
        // Through a table, in frequency (phases unwrapped at parse) and in heading: heave
        // 170° → −170° (and on to 160°: a second step across ±180°) between table points.
        let mut spec = json!({"reference_point_m": [0.0, 0.0, 0.0],
            "frequencies_hz": [0.1, 0.2, 0.3], "headings_deg": [0.0, 90.0]});
        for name in DOF_NAMES {
            spec[name] = zeros(2, 3);
        }
        spec["heave"] = json!({"amplitude": [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]],
            "phase_deg": [[170.0, -170.0, 160.0], [-150.0, 150.0, -10.0]]});
        let t = RaoTable::from_json(&spec, "/rao").unwrap();
        let deg = |f: f64, h: f64| t.at(f, h).unwrap()[2].arg().to_degrees();
        assert!(
            (deg(0.15, 0.0).abs() - 180.0).abs() < 1e-9,
            "{}",
            deg(0.15, 0.0)
        );
        assert!((deg(0.25, 0.0) - 175.0).abs() < 1e-9, "{}", deg(0.25, 0.0));
        assert!(
            (deg(0.15, 90.0).abs() - 180.0).abs() < 1e-9,
            "{}",
            deg(0.15, 90.0)
        );
        // Between the headings at 0.1 Hz: 170° and −150° are 40° apart across ±180°.
        assert!((deg(0.1, 45.0) + 170.0).abs() < 1e-9, "{}", deg(0.1, 45.0));
    }

    #[test]
    fn bad_tables_name_the_field() {
        let mut v = json!({
            "reference_point_m": [0.0, 0.0, 0.0],
            "frequencies_hz": [0.2, 0.1],
            "headings_deg": [0.0],
        });
        for d in DOF_NAMES {
            v[d] = zeros(1, 2);
        }
        v["pitch"] = json!({"amplitude": [[1.0]], "phase_deg": [[0.0, 0.0]]});
        v["heave"]["amplitude"][0][1] = json!(-1.0);
        let e = RaoTable::from_json(&v, "/rao").unwrap_err();
        let ptrs: Vec<&str> = e.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert!(ptrs.contains(&"/rao/frequencies_hz/1"), "{ptrs:?}");
        assert!(ptrs.contains(&"/rao/pitch/amplitude/0"), "{ptrs:?}");
        assert!(ptrs.contains(&"/rao/heave/amplitude/0/1"), "{ptrs:?}");
    }
}

//! The input drawing against its stated view transform: a mount appears at the pixel its
//! deck coordinates map to, and mode shapes move the outline the way the rigid-body
//! kinematics say (pure heave only vertically, pitch tips the bow down).

use analysis::cabin::CabinSpec;
use render::drawing::{displaced_corners, input_view_svg, mode_scale, mode_view_svg, Geometry};
use serde_json::json;

/// CoG (0, 0, 1), box 4 × 3 × 2 m, two mounts outside the box in y (so the extents come
/// from both), one named point.
fn spec() -> CabinSpec {
    serde_json::from_value(json!({
        "mass_kg": 3000.0, "cog_m": [0.0, 0.0, 1.0], "box_m": [4.0, 3.0, 2.0],
        "mounts": [
            {"name": "m1", "position_m": [1.0, 2.0, -0.5], "stiffness_n_per_m": [4e5, 4e5, 1e6]},
            {"name": "m2", "position_m": [-1.0, -2.0, -0.5], "stiffness_n_per_m": [4e5, 4e5, 1e6]}],
        "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.5]}]
    }))
    .unwrap()
}

/// `(cx, cy)` of the element whose `data-name` is `name`.
fn circle_at(svg: &str, name: &str) -> (f64, f64) {
    let tag = format!(r#"data-name="{name}" cx=""#);
    let i = svg
        .find(&tag)
        .unwrap_or_else(|| panic!("{name} not drawn: {svg}"))
        + tag.len();
    let rest = &svg[i..];
    let cx: f64 = rest[..rest.find('"').unwrap()].parse().unwrap();
    let j = rest.find(r#"cy=""#).unwrap() + 4;
    let cy: f64 = rest[j..j + rest[j..].find('"').unwrap()].parse().unwrap();
    (cx, cy)
}

/// The numbers of the `d` attribute of the path with `class`.
fn path_numbers(svg: &str, class: &str) -> Vec<f64> {
    let tag = format!(r#"class="{class}" d=""#);
    let i = svg.find(&tag).unwrap() + tag.len();
    let d = &svg[i..i + svg[i..].find('"').unwrap()];
    d.split(['M', 'L', ' '])
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect()
}

fn attr(svg: &str, name: &str) -> f64 {
    let tag = format!(r#"{name}=""#);
    let i = svg.find(&tag).unwrap() + tag.len();
    svg[i..i + svg[i..].find('"').unwrap()].parse().unwrap()
}

#[test]
fn a_mount_appears_at_its_coordinate_under_the_stated_transform() {
    let g = Geometry::of(&spec());
    let (plan, side) = g.views(460.0, 340.0);
    // By hand: the outline's largest side is 4 m, so 0.6 m of padding; plan extents
    // x ∈ [−2.6, 2.6], y ∈ [−2.6, 2.6] (the mounts at y = ±2); side z ∈ [−1.1, 2.6].
    // The plan view limits the common scale: (340 − 2·36) px / 5.2 m.
    let s = 268.0 / 5.2;
    assert!((plan.scale_px_per_m - s).abs() < 1e-9, "{plan:?}");
    assert!((side.scale_px_per_m - s).abs() < 1e-9, "{side:?}");

    let svg = input_view_svg(&g, &plan);
    let (x, y) = circle_at(&svg, "m1");
    // x forward to the right from x = −2.6; y port up the page from y = 2.6.
    assert!((x - (36.0 + s * 3.6)).abs() < 0.006, "{x}");
    assert!((y - (36.0 + s * 0.6)).abs() < 0.006, "{y}");
    // The transform the drawing states is the one it used.
    assert!((attr(&svg, "data-scale-px-per-m") - s).abs() < 1e-9);
    assert_eq!(attr(&svg, "data-u-min-m"), -2.6);
    // m2 at (−1, −2): left of and below m1 on paper, by exactly the scaled differences.
    let (x2, y2) = circle_at(&svg, "m2");
    assert!((x - x2 - 2.0 * s).abs() < 0.011 && (y2 - y - 4.0 * s).abs() < 0.011);

    let svg = input_view_svg(&g, &side);
    let (x, y) = circle_at(&svg, "m1");
    assert!((x - (36.0 + s * 3.6)).abs() < 0.006, "{x}");
    assert!((y - (36.0 + s * 3.1)).abs() < 0.006, "{y}"); // z = −0.5 is 3.1 m below z = 2.6
    assert!(svg.contains(">m1<") && svg.contains("k 400/400/1000 kN/m"));
}

#[test]
fn pure_heave_moves_the_side_view_outline_only_vertically() {
    let g = Geometry::of(&spec());
    let heave = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    // Largest corner motion = 10 % of the 4 m side: 0.4 m for a unit heave.
    let k = mode_scale(&g, &heave);
    assert!((k - 0.4).abs() < 1e-12, "{k}");
    for (c, d) in g.corners_m.iter().zip(displaced_corners(&g, &heave, k)) {
        assert_eq!((c[0], c[1]), (d[0], d[1]));
        assert!((d[2] - c[2] - 0.4).abs() < 1e-12);
    }
    let (plan, side) = g.views(300.0, 220.0);
    let svg = mode_view_svg(&g, &side, &heave, k);
    let (before, after) = (
        path_numbers(&svg, "undisplaced"),
        path_numbers(&svg, "displaced"),
    );
    assert_eq!(before.len(), 48); // 12 edges, 2 points each
    for (i, (b, a)) in before.iter().zip(&after).enumerate() {
        if i % 2 == 0 {
            assert_eq!(a, b, "x moved at {i}");
        } else {
            // Up by 0.4 m: the page's y decreases by 0.4 · scale.
            assert!(
                (b - a - 0.4 * side.scale_px_per_m).abs() < 0.011,
                "{i}: {b} → {a}"
            );
        }
    }
    // Seen from above, heave moves nothing.
    let svg = mode_view_svg(&g, &plan, &heave, k);
    assert_eq!(
        path_numbers(&svg, "undisplaced"),
        path_numbers(&svg, "displaced")
    );
}

#[test]
fn positive_pitch_tips_the_bow_down_in_the_side_view() {
    let g = Geometry::of(&spec());
    // Pitch θ about +y (x forward, z up): u = θ × r, so a corner ahead of the CoG
    // (r_x > 0) moves down, u_z = −θ r_x, and a corner above it moves forward, u_x = θ r_z.
    let pitch = [0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let d = displaced_corners(&g, &pitch, 0.01);
    let bow_top = 1 | 2 | 4; // +x, +y, +z corner: r = (2, 1.5, 1)
    let c = g.corners_m[bow_top];
    assert!((d[bow_top][2] - (c[2] - 0.01 * 2.0)).abs() < 1e-12);
    assert!((d[bow_top][0] - (c[0] + 0.01 * 1.0)).abs() < 1e-12);
    assert_eq!(d[bow_top][1], c[1]);
}

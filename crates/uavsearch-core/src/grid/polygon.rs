//! Polygons of the area's boundary and of the no-fly zones (not in the
//! paper): their checks, and the one crossing rule that decides which points
//! they hold. Coordinates are metres, x along the columns and y along the rows.

use crate::error::ScenarioError;
use crate::scenario::limits::MAX_POLYGON_VERTICES;

/// The vertices of a ring, without a closing copy of the first vertex (as
/// GeoJSON writes rings).
pub fn ring(points: &[[f64; 2]]) -> &[[f64; 2]] {
    match points {
        [first, .., last] if points.len() > 3 && first == last => &points[..points.len() - 1],
        _ => points,
    }
}

/// Where edge a-b crosses the horizontal line at `y`, if it does. An edge
/// crosses when exactly one of its ends lies strictly above the line (the
/// half-open rule: a vertex on the line counts once, a horizontal edge never).
#[inline]
fn crossing(a: [f64; 2], b: [f64; 2], y: f64) -> Option<f64> {
    ((a[1] > y) != (b[1] > y)).then(|| a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
}

/// The x of every crossing of the ring with the line at `y`, ascending. The
/// ring holds [xs[0], xs[1]), [xs[2], xs[3]), ... of the line (even-odd rule).
pub fn crossings(ring: &[[f64; 2]], y: f64, out: &mut Vec<f64>) {
    out.clear();
    for (i, &a) in ring.iter().enumerate() {
        if let Some(x) = crossing(a, ring[(i + 1) % ring.len()], y) {
            out.push(x);
        }
    }
    out.sort_by(f64::total_cmp);
}

/// Whether the ring holds point `p`: an odd number of its crossings with the
/// line through `p` lie at or left of `p` (the same rule as [`crossings`]).
pub fn contains(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    for (i, &a) in ring.iter().enumerate() {
        if crossing(a, ring[(i + 1) % ring.len()], p[1]).is_some_and(|x| x <= p[0]) {
            inside = !inside;
        }
    }
    inside
}

/// Twice the signed area of triangle (a, b, c): > 0 counter-clockwise.
#[inline]
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether c, collinear with a-b, lies on the closed segment a-b.
#[inline]
fn on_segment(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    c[0] >= a[0].min(b[0]) && c[0] <= a[0].max(b[0]) && c[1] >= a[1].min(b[1]) && c[1] <= a[1].max(b[1])
}

/// Whether the closed segments p1-p2 and p3-p4 share a point.
fn segments_meet(p1: [f64; 2], p2: [f64; 2], p3: [f64; 2], p4: [f64; 2]) -> bool {
    let (d1, d2) = (orient(p3, p4, p1), orient(p3, p4, p2));
    let (d3, d4) = (orient(p1, p2, p3), orient(p1, p2, p4));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && on_segment(p3, p4, p1))
        || (d2 == 0.0 && on_segment(p3, p4, p2))
        || (d3 == 0.0 && on_segment(p1, p2, p3))
        || (d4 == 0.0 && on_segment(p1, p2, p4))
}

/// The first pair of edges (i, j), i < j, that meet other than at the vertex
/// adjacent edges share (or that fold back onto each other there); edge i
/// runs from vertex i to vertex i + 1. Edges are swept in order of their
/// left end, so only edges whose x ranges overlap are compared.
pub fn self_intersection(ring: &[[f64; 2]]) -> Option<(usize, usize)> {
    let n = ring.len();
    let edge = |i: usize| (ring[i], ring[(i + 1) % n]);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (edge(i), edge(j));
        a.0[0].min(a.1[0]).total_cmp(&b.0[0].min(b.1[0]))
    });
    let mut found: Option<(usize, usize)> = None;
    for (k, &i) in order.iter().enumerate() {
        let (a, b) = edge(i);
        let x_hi = a[0].max(b[0]);
        for &j in &order[k + 1..] {
            let (c, d) = edge(j);
            if c[0].min(d[0]) > x_hi {
                break;
            }
            if a[1].max(b[1]) < c[1].min(d[1]) || c[1].max(d[1]) < a[1].min(b[1]) {
                continue;
            }
            let (lo, hi) = (i.min(j), i.max(j));
            let meet = if hi == lo + 1 || (lo == 0 && hi == n - 1) {
                // Adjacent: they share one vertex v; they must not fold back
                // onto each other (collinear with the far ends on one side).
                let (p, v, q) = if hi == lo + 1 { (ring[lo], ring[hi], ring[(hi + 1) % n]) } else { (ring[n - 1], ring[0], ring[1]) };
                orient(p, v, q) == 0.0 && (p[0] - v[0]) * (q[0] - v[0]) + (p[1] - v[1]) * (q[1] - v[1]) > 0.0
            } else {
                segments_meet(a, b, c, d)
            };
            if meet && found.is_none_or(|f| (lo, hi) < f) {
                found = Some((lo, hi));
            }
        }
    }
    found
}

/// Twice the area of the ring (shoelace), signed.
fn twice_area(ring: &[[f64; 2]]) -> f64 {
    ring.iter().enumerate().map(|(i, a)| {
        let b = ring[(i + 1) % ring.len()];
        a[0] * b[1] - b[0] * a[1]
    }).sum()
}

fn show(p: [f64; 2]) -> String {
    format!("[{}, {}]", p[0], p[1])
}

/// Check one polygon of a scenario: at least three vertices, each finite and
/// inside the `width` x `height` area, no two consecutive ones equal, a
/// non-zero area, and no edge that crosses or touches another.
pub fn check(field: &str, points: &[[f64; 2]], width: f64, height: f64) -> Result<(), ScenarioError> {
    if points.len() > MAX_POLYGON_VERTICES {
        return Err(ScenarioError::range(field, format!("{} vertices", points.len()), format!("at most {MAX_POLYGON_VERTICES} vertices")));
    }
    let r = ring(points);
    if r.len() < 3 {
        return Err(ScenarioError::range(field, format!("{} vertices", r.len()), "a polygon of at least 3 vertices [[x, y], ...], metres"));
    }
    for (i, p) in points.iter().enumerate() {
        let inside = p[0].is_finite() && p[1].is_finite() && (0.0..=width).contains(&p[0]) && (0.0..=height).contains(&p[1]);
        if !inside {
            return Err(ScenarioError::range(
                format!("{field}[{i}]"),
                show(*p),
                format!("inside the area: x in [0, area.width = {width}], y in [0, area.height = {height}] (metres)"),
            ));
        }
    }
    for (i, p) in r.iter().enumerate() {
        let j = (i + 1) % r.len();
        if *p == r[j] {
            return Err(ScenarioError::inconsistent(format!("{field}[{j}]"), format!("repeats vertex {i} ({}): consecutive vertices must differ", show(*p))));
        }
    }
    let tiny = 1e-12 * width * height;
    if r.iter().all(|&p| orient(r[0], r[1], p).abs() <= tiny) {
        return Err(ScenarioError::inconsistent(field, "the polygon has zero area (its vertices lie on one line)"));
    }
    if let Some((i, j)) = self_intersection(r) {
        let n = r.len();
        return Err(ScenarioError::inconsistent(
            field,
            format!(
                "the polygon intersects itself: edge {i} ({} to {}) meets edge {j} ({} to {}); give the vertices in order around it",
                show(r[i]),
                show(r[(i + 1) % n]),
                show(r[j]),
                show(r[(j + 1) % n])
            ),
        ));
    }
    if twice_area(r).abs() <= tiny {
        return Err(ScenarioError::inconsistent(field, "the polygon has zero area"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];

    #[test]
    fn contains_agrees_with_crossings() {
        let l = [[0.0, 0.0], [10.0, 0.0], [10.0, 4.0], [4.0, 4.0], [4.0, 10.0], [0.0, 10.0]];
        let mut xs = Vec::new();
        for yi in 0..20 {
            let y = yi as f64 * 0.5 + 0.25;
            crossings(&l, y, &mut xs);
            for xi in 0..24 {
                let x = xi as f64 * 0.5 - 0.75;
                let by_spans = xs.chunks(2).any(|s| s.len() == 2 && x >= s[0] && x < s[1]);
                assert_eq!(contains(&l, [x, y]), by_spans, "({x}, {y})");
            }
        }
        assert!(contains(&l, [2.0, 8.0]) && !contains(&l, [8.0, 8.0]) && contains(&l, [8.0, 2.0]));
    }

    #[test]
    fn checks_name_the_fault() {
        assert!(check("b", &SQUARE, 10.0, 10.0).is_ok());
        // A closing vertex is allowed.
        let mut closed = SQUARE.to_vec();
        closed.push(SQUARE[0]);
        assert!(check("b", &closed, 10.0, 10.0).is_ok());
        let bow = [[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]];
        let e = check("b", &bow, 10.0, 10.0).unwrap_err().to_string();
        assert!(e.starts_with("b: the polygon intersects itself: edge 0"), "{e}");
        let e = check("b", &SQUARE, 9.0, 10.0).unwrap_err().to_string();
        assert!(e.starts_with("b[1] = [10, 0] is out of range: must be inside the area"), "{e}");
        assert!(check("b", &SQUARE[..2], 10.0, 10.0).unwrap_err().to_string().contains("at least 3"));
        let flat = [[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]];
        assert!(check("b", &flat, 10.0, 10.0).unwrap_err().to_string().contains("zero area"));
        let dup = [[0.0, 0.0], [10.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        assert!(check("b", &dup, 10.0, 10.0).unwrap_err().to_string().starts_with("b[2]: repeats vertex 1"));
        // A spike that folds back on itself.
        let spike = [[0.0, 0.0], [10.0, 0.0], [5.0, 0.0], [5.0, 5.0]];
        assert!(check("b", &spike, 10.0, 10.0).is_err());
        // A vertex touching a far edge.
        let touch = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [5.0, 0.0], [0.0, 10.0]];
        assert!(check("b", &touch, 10.0, 10.0).is_err());
    }
}

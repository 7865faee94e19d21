//! A point's signed distance from the nearest of a set of segments: the goal's
//! U outline and the field's straight lines share it.

use field::{Point2, Vector2, World};

/// Signed distance of `w` from the nearest of `segments` and its gradient with
/// respect to `w`, with the squared distance of that segment for comparing with
/// other shapes; `None` when there is no segment. Signed across a segment's
/// interior (smooth through zero), unsigned beyond its ends. The nearest segment
/// is found by squared distance, so one square root is taken, for the winner
/// (this runs for every point of every cost evaluation).
pub(crate) fn nearest(
    segments: &[(Point2<World>, Point2<World>)],
    w: Point2<World>,
) -> Option<(f64, Vector2<World>, f64)> {
    let mut best = (f64::INFINITY, 0.0, 0usize);
    for (i, &(a, b)) in segments.iter().enumerate() {
        let e = b - a;
        let t = ((w - a).dot(e) / e.dot(e)).clamp(0.0, 1.0);
        let diff = w - (a + e * t);
        let d2 = diff.dot(diff);
        if d2 < best.0 {
            best = (d2, t, i);
        }
    }
    let (d2, t, i) = best;
    let &(a, b) = segments.get(i)?;
    let e = b - a;
    let n = Vector2::new(-e.y, e.x) * (1.0 / e.dot(e).sqrt());
    let diff = w - (a + e * t);
    let d = d2.sqrt();
    Some(if t > 0.0 && t < 1.0 {
        (diff.dot(n), n, d2)
    } else if d > 1e-12 {
        (d, diff * (1.0 / d), d2)
    } else {
        (0.0, n, d2)
    })
}

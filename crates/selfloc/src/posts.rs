//! Lines from the Hough accumulator, the goal's angular extent, the two posts and
//! the goal's foot points (stages 2–4).

use omnivision::ColourClass;

use crate::config::LocalizerConfig;
use crate::error::LocalizeError;
use crate::polar::{PolarGrid, Segmentation};

/// A line through the image centre: a peak group of the angular histogram.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Robot-frame bearing, radians (vote-weighted over the group).
    pub bearing_rad: f64,
    /// Contour cells voting for it.
    pub votes: u32,
    /// True when the goal colour lies on its counter-clockwise side.
    pub goal_ccw: bool,
    /// First and last boundary index of the group (boundary k lies between
    /// columns k and k+1).
    pub boundaries: (usize, usize),
}

/// One goal post as seen in the frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PostObservation {
    /// Robot-frame bearing, radians.
    pub bearing_rad: f64,
    /// Floor distance of the goal's foot next to the post, metres, if unoccluded.
    pub range_m: Option<f64>,
}

/// A floor point where the goal's inner face meets the floor, robot frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FootPoint {
    pub x: f64,
    pub y: f64,
    /// Radial uncertainty, metres.
    pub sigma_m: f64,
}

/// The goal's angular extent: columns `start ..= start + len − 1` (mod n).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct GoalExtent {
    pub start: usize,
    pub len: usize,
}

/// Stage 2: histogram peaks → lines. `lines` is cleared and refilled.
pub(crate) fn detect_lines(
    seg: &Segmentation,
    config: &LocalizerConfig,
    grid: &PolarGrid,
    lines: &mut Vec<Line>,
) -> Result<(), LocalizeError> {
    lines.clear();
    let n = grid.columns;
    let step = grid.step_rad();
    let half = (config.min_line_votes / 2).max(1);
    for (goal_ccw, votes) in [(true, &seg.votes_ccw), (false, &seg.votes_cw)] {
        // Start scanning just after a boundary below the group threshold, so no
        // group straddles the wrap-around.
        let Some(quiet) = votes.iter().position(|&v| v < half) else {
            continue;
        };
        let mut group: Option<(usize, usize, u32, f64)> = None;
        for i in 1..=n {
            let k = (quiet + i) % n;
            let v = votes[k];
            let angle_index = (quiet + i) as f64 + 1.0; // boundary k at −π + (k+1)·step, unwrapped
            if v >= half {
                let g = group.get_or_insert((k, k, 0, 0.0));
                g.1 = k;
                g.2 += v;
                g.3 += f64::from(v) * angle_index;
            } else if let Some((first, last, total, weighted)) = group.take()
                && total >= config.min_line_votes
            {
                let bearing = field::normalize_angle(
                    -std::f64::consts::PI + weighted / f64::from(total) * step,
                );
                lines.push(Line {
                    bearing_rad: bearing,
                    votes: total,
                    goal_ccw,
                    boundaries: (first, last),
                });
            }
        }
    }
    if lines.len() < 2 {
        return Err(LocalizeError::TooFewLines { found: lines.len() });
    }
    Ok(())
}

fn is_goal(seg: &Segmentation, config: &LocalizerConfig, k: usize) -> bool {
    seg.stats[k].goal_cells >= config.min_goal_cells
}

/// Column `k` holds a black body nearer than `row_limit` (in front of the goal, not
/// a pole behind it).
fn is_occluder(
    seg: &Segmentation,
    config: &LocalizerConfig,
    k: usize,
    row_limit: Option<u16>,
) -> bool {
    seg.count(k, ColourClass::Black) >= config.min_occluder_cells
        && seg
            .first_pair(k, ColourClass::Black)
            .is_some_and(|b| row_limit.is_none_or(|limit| b + 3 < limit))
}

/// The nearest goal foot row among the three columns from `k` going `inward`
/// (+1 counter-clockwise, −1 clockwise): a body hiding the goal starts nearer.
fn foot_row(seg: &Segmentation, k: usize, inward: isize) -> Option<u16> {
    let n = seg.stats.len() as isize;
    (0..3)
        .filter_map(|i| seg.first_goal_row((k as isize + i * inward).rem_euclid(n) as usize))
        .min()
}

/// Stage 3a: the goal's angular extent — the goal-colour columns with the most
/// goal cells, joined across short gaps and across gaps an occluder explains.
pub(crate) fn goal_extent(
    seg: &Segmentation,
    config: &LocalizerConfig,
    runs: &mut Vec<(usize, usize, u32)>,
) -> Result<GoalExtent, LocalizeError> {
    let n = seg.stats.len();
    let Some(empty) = (0..n).position(|k| !is_goal(seg, config, k)) else {
        return Err(LocalizeError::TooFewPosts("goal colour all around"));
    };
    // Runs of goal columns, scanning once around from an empty column.
    runs.clear();
    let mut current: Option<(usize, usize, u32)> = None;
    for i in 1..=n {
        let k = (empty + i) % n;
        if is_goal(seg, config, k) {
            let r = current.get_or_insert((k, 0, 0));
            r.1 += 1;
            r.2 += seg.stats[k].goal_cells;
        } else if let Some(r) = current.take() {
            runs.push(r);
        }
    }
    if runs.is_empty() {
        return Err(LocalizeError::TooFewPosts("no goal-colour columns"));
    }
    // Join neighbouring runs (in scan order) whose gap is short or occluded.
    let joinable = |a: &(usize, usize, u32), b: &(usize, usize, u32)| {
        let gap_start = a.0 + a.1;
        let gap = (b.0 + n - gap_start % n) % n;
        let limit = foot_row(seg, (gap_start + n - 1) % n, -1).max(foot_row(seg, b.0, 1));
        gap <= config.max_gap_columns
            || (0..gap).all(|g| is_occluder(seg, config, (gap_start + g) % n, limit))
    };
    let mut best: Option<(usize, usize, u32)> = None;
    let mut i = 0;
    while i < runs.len() {
        let mut group = runs[i];
        let mut j = i + 1;
        while j < runs.len() && joinable(&runs[j - 1], &runs[j]) {
            let r = runs[j];
            group.1 = (r.0 + r.1 + n - group.0) % n;
            group.2 += r.2;
            j += 1;
        }
        if best.is_none_or(|b| group.2 > b.2) {
            best = Some(group);
        }
        i = j;
    }
    let (start, len, _) = best.ok_or(LocalizeError::TooFewPosts("no goal-colour columns"))?;
    if len + 2 >= n {
        return Err(LocalizeError::TooFewPosts("goal colour all around"));
    }
    Ok(GoalExtent { start, len })
}

/// Stage 3b: the post lines bounding `extent`: (start post, end post), the start
/// being the clockwise end of the goal seen counter-clockwise. A post hidden by an
/// occluder, or without a line, is `None`; at least one must be found.
pub(crate) fn pick_posts(
    seg: &Segmentation,
    config: &LocalizerConfig,
    lines: &[Line],
    extent: GoalExtent,
) -> Result<(Option<Line>, Option<Line>), LocalizeError> {
    let n = seg.stats.len();
    let start_boundary = (extent.start + n - 1) % n;
    let end_column = (extent.start + extent.len - 1) % n;
    let end_boundary = end_column;
    // Circular distance from boundary b to a group of boundaries; 0 inside it.
    let near = |b: usize, group: (usize, usize)| {
        let span = (group.1 + n - group.0) % n;
        let into = (b + n - group.0) % n;
        let circ = |x: usize, y: usize| ((x + n - y) % n).min((y + n - x) % n);
        into <= span || circ(b, group.0).min(circ(b, group.1)) <= 2
    };
    let pick = |b: usize, ccw: bool| {
        lines
            .iter()
            .filter(|l| l.goal_ccw == ccw && near(b, l.boundaries))
            .max_by_key(|l| l.votes)
            .copied()
    };
    let start_hidden = is_occluder(seg, config, start_boundary, foot_row(seg, extent.start, 1));
    let end_hidden = is_occluder(
        seg,
        config,
        (end_column + 1) % n,
        foot_row(seg, end_column, -1),
    );
    let start = if start_hidden {
        None
    } else {
        pick(start_boundary, true)
    };
    let end = if end_hidden {
        None
    } else {
        pick(end_boundary, false)
    };
    if let (Some(s), Some(e)) = (start, end) {
        // The report's rule: at least one empty bin between the two chosen peaks.
        let gap = (e.boundaries.0 + n - s.boundaries.1) % n;
        if gap < 2 {
            return Err(LocalizeError::TooFewPosts(
                "the two peaks have no empty bin between them",
            ));
        }
    }
    if start.is_none() && end.is_none() {
        return Err(LocalizeError::TooFewPosts(if start_hidden || end_hidden {
            "the posts are hidden by occluders"
        } else {
            "no line at either end of the goal"
        }));
    }
    Ok((start, end))
}

fn floor_class(c: ColourClass) -> bool {
    matches!(c, ColourClass::Green | ColourClass::White)
}

/// Foot of column `k`: distance, if the goal there stands on visible floor.
fn foot_distance(seg: &Segmentation, grid: &PolarGrid, k: usize) -> Option<(f64, f64)> {
    let j0 = usize::from(seg.first_goal_row(k)?);
    if j0 < 2 || !floor_class(seg.class(k, j0 - 1)) || !floor_class(seg.class(k, j0 - 2)) {
        return None;
    }
    let row = j0 as f64 - 0.5;
    let d = grid.distance_at_row(row);
    let slope = grid.row_slope_m_per_px.get(j0).copied().unwrap_or(f64::NAN);
    (d.is_finite() && slope.is_finite()).then_some((d, slope))
}

/// Stage 4a: every unoccluded foot point inside the goal's extent.
pub(crate) fn foot_points(
    seg: &Segmentation,
    grid: &PolarGrid,
    config: &LocalizerConfig,
    extent: GoalExtent,
    out: &mut Vec<FootPoint>,
) {
    out.clear();
    let n = grid.columns;
    for i in 0..extent.len {
        let k = (extent.start + i) % n;
        if let Some((d, slope)) = foot_distance(seg, grid, k) {
            let b = PolarGrid::bearing_of(n, k);
            out.push(FootPoint {
                x: d * b.cos(),
                y: d * b.sin(),
                sigma_m: (config.foot_sigma_px * slope).max(0.005),
            });
        }
    }
}

/// Foot of a tall white face (a goal's outer wall) in column `k`: a wall taller
/// than the viewpoint images from its foot out to the horizon at the rim, so the
/// white run must reach the last rows; a floor line seen lengthwise ends sooner.
fn outer_wall_foot(seg: &Segmentation, grid: &PolarGrid, k: usize, min_run: usize) -> Option<f64> {
    const RIM_SLACK: usize = 2; // blur with the black beyond the rim
    let last = grid.rows.checked_sub(1 + RIM_SLACK)?;
    let run = (0..=last)
        .rev()
        .take_while(|&j| seg.class(k, j) == ColourClass::White)
        .count();
    if run < min_run {
        return None;
    }
    let d = grid.distance_at_row((last + 1 - run) as f64 - 0.5);
    d.is_finite().then_some(d)
}

/// Stage 4b: a post's range: the nearest goal foot among the three columns just
/// inside it (the edge column itself may be mixed); when the two nearest disagree
/// the range is unknown.
/// Seen from beside the goal, the goal colour next to the near post is the back
/// wall, farther than the post: there the post stands at the foot of the white
/// outer side wall just outside the edge, and that foot is the range.
pub(crate) fn post_observation(
    seg: &Segmentation,
    grid: &PolarGrid,
    config: &LocalizerConfig,
    line: &Line,
    edge_column: usize,
    inward: isize,
) -> PostObservation {
    let n = grid.columns as isize;
    let (mut nearest, mut second) = (f64::INFINITY, f64::INFINITY);
    for i in 0..3 {
        let k = (edge_column as isize + i * inward).rem_euclid(n) as usize;
        if let Some((d, _)) = foot_distance(seg, grid, k) {
            if d < nearest {
                second = nearest;
                nearest = d;
            } else if d < second {
                second = d;
            }
        }
    }
    // Two feet that disagree give no range (a robot's shadow, a mixed column);
    // the post's bearing still counts.
    if second.is_finite() && second - nearest > config.max_endpoint_spread_m {
        return PostObservation {
            bearing_rad: line.bearing_rad,
            range_m: None,
        };
    }
    let outside = (edge_column as isize - inward).rem_euclid(n) as usize;
    let range = match outer_wall_foot(seg, grid, outside, config.min_outer_wall_cells) {
        Some(wall) if wall < nearest => wall,
        _ => nearest,
    };
    PostObservation {
        bearing_rad: line.bearing_rad,
        range_m: range.is_finite().then_some(range),
    }
}

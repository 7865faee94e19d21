//! The [`Localizer`]: owns the buffers and runs the stages.

use field::{Field, Point2, Pose2, World, angle_difference, normalize_angle};
use nalgebra::Matrix3;
use omnivision::{Calibration, ClassMap, ColourClass, ColourTable, ImageSize, RgbView};

use crate::config::LocalizerConfig;
use crate::error::LocalizeError;
use crate::field_lines::{self, AxisLines, FieldLines};
use crate::polar::{PolarGrid, Segmentation};
use crate::posts::{self, FootPoint, GoalExtent, Line, PostObservation};
use crate::solve::{self, Bearing, Evidence, Fit, GoalModel, LineObservations, State};

/// Foot points used to compare candidate postures.
const COARSE_FEET: usize = 40;
/// Line points used to compare candidate postures, and to polish the winner.
const COARSE_LINE_POINTS: usize = 60;
const FINE_LINE_POINTS: usize = 200;
/// Polar columns of the opponent goal's colour that must be seen, where the
/// posture puts that goal, to accept a posture from the lines alone with the own
/// goal hidden.
const MIN_OPPONENT_GOAL_COLUMNS: u32 = 4;
/// Line points used to scan one coordinate in the search with both posts hidden.
const SCAN_LINE_POINTS: usize = 20;
/// Candidate postures refined per frame at most (two ranges 1, one range 2 + 2,
/// the bearings' arc 3).
const CANDIDATES: usize = 8;
/// A one-post posture on at least this many foot points is not re-fitted with the
/// field lines.
const ONE_POST_FEET_ALONE: usize = 50;

/// An odometry pose offered as a sanity gate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdometryPose {
    /// The odometry pose.
    pub pose: Pose2<World>,
    /// Whether it is trusted enough to reject a disagreeing posture.
    pub trusted: bool,
}

/// Which features a posture rests on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// Own-goal post bearings used (0–2).
    pub own_post_bearings: u8,
    /// Own-goal post ranges available to seed the solution (0–2).
    pub own_post_ranges: u8,
    /// Foot points of the own goal fitted to its outline.
    pub own_goal_foot_points: u16,
    /// White field-line points fitted to the field's lines (0: lines unused).
    pub field_line_points: u16,
}

/// A posture with its uncertainty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Localization {
    /// World-frame pose.
    pub pose: Pose2<World>,
    /// Covariance of (x m, y m, heading rad), from the fit's normal matrix scaled by
    /// the residuals.
    pub covariance: Matrix3<f64>,
    /// RMS distance of the inlying foot points from the goal outline, metres.
    pub rms_residual_m: f64,
    /// Features used.
    pub features: Features,
}

/// What the last frame produced at each stage, for debug images.
#[derive(Clone, Copy, Debug)]
pub struct LocalizerTrace<'a> {
    localizer: &'a Localizer,
}

impl LocalizerTrace<'_> {
    /// The last posture's margin over its mirror image across the long axis
    /// (infinite when the mirror converged back to it or no posture was fitted).
    #[must_use]
    pub fn mirror_margin(&self) -> f64 {
        self.localizer.last_mirror_margin
    }
    /// Polar columns and rows.
    #[must_use]
    pub fn grid_size(&self) -> (usize, usize) {
        (self.localizer.grid.columns, self.localizer.grid.rows)
    }
    /// Robot-frame bearing of a column and radius (pixels) of a row.
    #[must_use]
    pub fn cell_polar(&self, column: usize, row: usize) -> (f64, f64) {
        let g = &self.localizer.grid;
        (
            PolarGrid::bearing_of(g.columns, column),
            g.rho0_px + row as f64,
        )
    }
    /// The colour class of cell (column, row).
    #[must_use]
    pub fn class(&self, column: usize, row: usize) -> ColourClass {
        let l = self.localizer;
        l.seg.class(column, row)
    }
    /// True when cell (column, row) holds the own goal's colour.
    #[must_use]
    pub fn is_goal(&self, column: usize, row: usize) -> bool {
        let l = self.localizer;
        l.seg.class(column, row) == l.goal_class
    }
    /// True when cell (column, row) is on the contour (its counter-clockwise
    /// neighbour differs in goal-ness).
    #[must_use]
    pub fn is_contour(&self, column: usize, row: usize) -> bool {
        let n = self.localizer.grid.columns;
        self.is_goal(column, row) != self.is_goal((column + 1) % n, row)
    }
    /// Hough votes per boundary (goal counter-clockwise, goal clockwise).
    #[must_use]
    pub fn votes(&self) -> (&[u32], &[u32]) {
        (&self.localizer.seg.votes_ccw, &self.localizer.seg.votes_cw)
    }
    /// Lines found (post candidates).
    #[must_use]
    pub fn lines(&self) -> &[Line] {
        &self.localizer.lines
    }
    /// The posts chosen (clockwise end, counter-clockwise end), where found.
    #[must_use]
    pub fn posts(&self) -> [Option<PostObservation>; 2] {
        self.localizer.posts
    }
    /// Foot points (robot frame, metres).
    pub fn foot_points(&self) -> impl Iterator<Item = Point2<field::Robot>> + '_ {
        self.localizer.feet.iter().map(|f| Point2::new(f.x, f.y))
    }
    /// White field-line points extracted (robot frame, metres); empty when the
    /// own goal sufficed.
    pub fn line_points(&self) -> impl Iterator<Item = Point2<field::Robot>> + '_ {
        self.localizer
            .line_points
            .iter()
            .map(|f| Point2::new(f.x, f.y))
    }
}

/// The self-localizer. Build once; call [`Localizer::localize`] per frame.
#[derive(Clone, Debug)]
pub struct Localizer {
    config: LocalizerConfig,
    calibration: Calibration,
    field: Field,
    table: ColourTable,
    /// The classes of a frame handed in as RGB (see [`Self::segment`]).
    own_classes: ClassMap,
    goal_class: ColourClass,
    goal: GoalModel,
    field_lines: FieldLines,
    grid: PolarGrid,
    seg: Segmentation,
    lines: Vec<Line>,
    runs: Vec<(usize, usize, u32)>,
    feet: Vec<FootPoint>,
    coarse_feet: Vec<FootPoint>,
    line_points: Vec<FootPoint>,
    coarse_lines: Vec<FootPoint>,
    scan_lines: Vec<FootPoint>,
    fine_lines: Vec<FootPoint>,
    posts: [Option<PostObservation>; 2],
    extent: Option<GoalExtent>,
    axis_lines: AxisLines,
    /// Margin of the last posture over its mirror image (see `solve::rival_margin`).
    last_mirror_margin: f64,
    /// Whether `seg` holds a frame, and its goal and contour cell counts.
    segmented: bool,
    goal_cells: u32,
    contour_cells: u32,
}

/// The observations of one frame, robot frame, as the tracker fits them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Observations<'a> {
    pub bearings: [Bearing; 2],
    pub bearing_count: usize,
    pub feet: &'a [FootPoint],
    pub line_points: &'a [FootPoint],
    pub goal: &'a GoalModel,
}

impl Observations<'_> {
    /// The own posts' bearings seen.
    pub fn bearings(&self) -> &[Bearing] {
        &self.bearings[..self.bearing_count]
    }
}

impl Localizer {
    /// A localizer for one camera and field. Allocates every buffer it will use.
    pub fn new(
        calibration: Calibration,
        field: Field,
        table: ColourTable,
        config: LocalizerConfig,
    ) -> Result<Self, bounds::BoundError> {
        config.validate()?;
        let grid = PolarGrid::new(&calibration, config.angle_bins);
        let seg = Segmentation::new(&grid);
        let own = field.config().own_goal_colour;
        Ok(Self {
            goal_class: ColourClass::of_goal(own),
            goal: GoalModel::own(&field),
            lines: Vec::with_capacity(2 * grid.columns),
            runs: Vec::with_capacity(grid.columns),
            feet: Vec::with_capacity(grid.columns),
            coarse_feet: Vec::with_capacity(COARSE_FEET + 1),
            line_points: Vec::with_capacity(2 * grid.columns),
            coarse_lines: Vec::with_capacity(COARSE_LINE_POINTS + 1),
            scan_lines: Vec::with_capacity(SCAN_LINE_POINTS + 1),
            fine_lines: Vec::with_capacity(FINE_LINE_POINTS + 1),
            field_lines: FieldLines::new(&field),
            posts: [None, None],
            extent: None,
            axis_lines: AxisLines::new(&field),
            last_mirror_margin: f64::INFINITY,
            segmented: false,
            goal_cells: 0,
            contour_cells: 0,
            own_classes: ClassMap::new(&calibration),
            config,
            calibration,
            field,
            table,
            grid,
            seg,
        })
    }

    /// The calibration in use.
    #[must_use]
    pub const fn calibration(&self) -> &Calibration {
        &self.calibration
    }

    /// The field in use.
    #[must_use]
    pub const fn field(&self) -> &Field {
        &self.field
    }

    /// The configuration in use.
    #[must_use]
    pub const fn config(&self) -> &LocalizerConfig {
        &self.config
    }

    /// The last frame's intermediate results.
    #[must_use]
    pub const fn trace(&self) -> LocalizerTrace<'_> {
        LocalizerTrace { localizer: self }
    }

    /// The last frame's white line points (robot frame, metres), extracted now
    /// when its posture did not need them: for a display that shows them on
    /// every frame. Empty before any frame.
    pub fn line_points_shown(&mut self) -> impl Iterator<Item = Point2<field::Robot>> + '_ {
        if self.segmented && self.line_points.is_empty() {
            self.extract_line_points();
        }
        self.line_points.iter().map(|f| Point2::new(f.x, f.y))
    }

    /// Localizes from one frame. `odometry`, when trusted, gates the result.
    pub fn localize(
        &mut self,
        frame: RgbView<'_>,
        odometry: Option<OdometryPose>,
    ) -> Result<Localization, LocalizeError> {
        self.segment(frame)?;
        self.localize_segmented(odometry)
    }

    /// Stage 1 on a new frame: checks its size, classifies it (into the
    /// localizer's own class map), reads the polar grid and votes the contour;
    /// the later stages (here or in the tracker) work on it.
    pub(crate) fn segment(&mut self, frame: RgbView<'_>) -> Result<(), LocalizeError> {
        self.check_size(frame.size())?;
        self.own_classes.classify(frame, &self.table);
        let (goal_cells, contour_cells) = Self::polar(
            &self.grid,
            &mut self.seg,
            &self.own_classes,
            self.goal_class,
        );
        (self.goal_cells, self.contour_cells, self.segmented) = (goal_cells, contour_cells, true);
        Ok(())
    }

    /// Stage 1 on a frame classified by the caller (one class map shared with
    /// other detectors; it must have been classified with this localizer's
    /// colours to give the same answers as [`Self::segment`]).
    pub(crate) fn segment_classes(&mut self, classes: &ClassMap) -> Result<(), LocalizeError> {
        self.check_size(classes.size())?;
        let (goal_cells, contour_cells) =
            Self::polar(&self.grid, &mut self.seg, classes, self.goal_class);
        (self.goal_cells, self.contour_cells, self.segmented) = (goal_cells, contour_cells, true);
        Ok(())
    }

    /// Clears the last frame's results; an error when a frame of `size` is
    /// not the calibration's size.
    fn check_size(&mut self, size: ImageSize) -> Result<(), LocalizeError> {
        self.clear();
        self.segmented = false;
        Ok(self.calibration.check_size(size)?)
    }

    /// The polar grid's classes and the contour's votes: (goal cells, contour cells).
    fn polar(
        grid: &PolarGrid,
        seg: &mut Segmentation,
        classes: &ClassMap,
        goal: ColourClass,
    ) -> (u32, u32) {
        let goal_cells = seg.segment(grid, classes, goal);
        (goal_cells, seg.vote(grid, goal))
    }

    fn clear(&mut self) {
        self.lines.clear();
        self.feet.clear();
        self.line_points.clear();
        self.coarse_lines.clear();
        self.scan_lines.clear();
        self.fine_lines.clear();
        self.posts = [None, None];
        self.extent = None;
        self.last_mirror_margin = f64::INFINITY;
    }

    /// What the segmented frame shows, for the tracker: the own posts found
    /// (bearings, ranges), the goal's foot points and the field-line points,
    /// without solving for a posture. Nothing is allocated.
    pub(crate) fn observe(&mut self) -> Observations<'_> {
        self.clear();
        if self.segmented && self.goal_cells > 0 && self.contour_cells > 0 {
            // A frame without posts still has the goal's feet and the lines.
            if self.goal_stages().is_err() {
                self.posts = [None, None];
            }
            if self.extent.is_none() {
                self.extent = posts::goal_extent(&self.seg, &self.config, &mut self.runs).ok();
                if let Some(extent) = self.extent {
                    posts::foot_points(&self.seg, &self.grid, &self.config, extent, &mut self.feet);
                }
            }
        }
        if self.segmented {
            self.extract_line_points();
        }
        let (bearings, count) = self.bearings(self.posts[0], self.posts[1]);
        Observations {
            bearings,
            bearing_count: count,
            feet: &self.feet,
            line_points: &self.fine_lines,
            goal: &self.goal,
        }
    }

    /// Stages 2–6 on the frame last segmented.
    pub(crate) fn localize_segmented(
        &mut self,
        odometry: Option<OdometryPose>,
    ) -> Result<Localization, LocalizeError> {
        self.clear();
        if !self.segmented {
            return Err(LocalizeError::NoContour);
        }
        // Stages 2–4, then 5 and 6 on the own goal alone; when that gives no
        // posture (or the own goal is hidden), once more with the field lines.
        let stages = if self.goal_cells == 0 || self.contour_cells == 0 {
            Err(LocalizeError::NoContour)
        } else {
            self.goal_stages()
        };
        let (start, end, goal_only) = match stages {
            Ok((s, e)) => (
                s,
                e,
                self.posture(s, e, false, None)
                    .and_then(|(fit, used)| self.validate(fit, used, odometry)),
            ),
            Err(e) => (None, None, Err(e)),
        };
        match goal_only {
            // One post with a short run of feet pins the pose least; the lines,
            // where they fit, tighten it (refined from that posture, no new
            // search). With a long run the goal alone is accurate enough.
            Ok(goal)
                if self.config.use_field_lines
                    && goal.features.own_post_bearings < 2
                    && usize::from(goal.features.own_goal_foot_points) < ONE_POST_FEET_ALONE =>
            {
                self.extract_line_points();
                let seed = State::new(
                    goal.pose.position.x,
                    goal.pose.position.y,
                    goal.pose.heading(),
                );
                Ok(self
                    .posture(start, end, true, Some(seed))
                    .and_then(|(fit, used)| self.validate(fit, used, odometry))
                    .unwrap_or(goal))
            }
            Err(e)
                if self.config.use_field_lines
                    && !matches!(
                        e,
                        LocalizeError::OutsideField { .. }
                            | LocalizeError::OdometryDisagrees { .. }
                    ) =>
            {
                if self.extent.is_none() {
                    self.extent = posts::goal_extent(&self.seg, &self.config, &mut self.runs).ok();
                    if let Some(extent) = self.extent {
                        posts::foot_points(
                            &self.seg,
                            &self.grid,
                            &self.config,
                            extent,
                            &mut self.feet,
                        );
                    }
                }
                self.extract_line_points();
                // The goal-only failure says why the goal alone gave nothing;
                // a fallback posture refused as ambiguous says more (a posture
                // was found and declined), so that one is reported.
                self.posture(start, end, true, None)
                    .and_then(|(fit, used)| self.validate(fit, used, odometry))
                    .map_err(|lines| match lines {
                        LocalizeError::MirrorAmbiguous { .. }
                        | LocalizeError::RivalAmbiguous { .. } => lines,
                        _ => e,
                    })
            }
            other => other,
        }
    }

    /// Stages 2–4: lines, posts, post positions and the goal's foot points.
    fn goal_stages(
        &mut self,
    ) -> Result<(Option<PostObservation>, Option<PostObservation>), LocalizeError> {
        // Stage 2: lines through the centre.
        posts::detect_lines(&self.seg, &self.config, &self.grid, &mut self.lines)?;
        // Stage 3: posts.
        let extent = posts::goal_extent(&self.seg, &self.config, &mut self.runs)?;
        self.extent = Some(extent);
        posts::foot_points(&self.seg, &self.grid, &self.config, extent, &mut self.feet);
        let (start_line, end_line) =
            posts::pick_posts(&self.seg, &self.config, &self.lines, extent)?;
        // Stage 4: post positions.
        let n = self.grid.columns;
        let last = (extent.start + extent.len - 1) % n;
        let start = start_line.map(|l| {
            posts::post_observation(&self.seg, &self.grid, &self.config, &l, extent.start, 1)
        });
        let end = end_line
            .map(|l| posts::post_observation(&self.seg, &self.grid, &self.config, &l, last, -1));
        self.posts = [start, end];
        Ok((start, end))
    }

    /// White line points, and their thinned sets for the fit.
    fn extract_line_points(&mut self) {
        let c = &self.config;
        field_lines::line_points(
            &self.seg,
            &self.grid,
            c.max_line_distance_m,
            c.max_line_width_m,
            c.line_sigma_px,
            &mut self.line_points,
        );
        for (out, cap) in [
            (&mut self.coarse_lines, COARSE_LINE_POINTS),
            (&mut self.scan_lines, SCAN_LINE_POINTS),
            (&mut self.fine_lines, FINE_LINE_POINTS),
        ] {
            let stride = self.line_points.len().div_ceil(cap).max(1);
            out.clear();
            out.extend(self.line_points.iter().step_by(stride).copied());
        }
    }

    /// Bearing observations of the own posts seen.
    fn bearings(
        &self,
        start: Option<PostObservation>,
        end: Option<PostObservation>,
    ) -> ([Bearing; 2], usize) {
        let mut out = [Bearing {
            at: Point2::origin(),
            bearing_rad: 0.0,
            sigma_rad: 1.0,
        }; 2];
        let mut count = 0;
        for (post, obs) in [(self.goal.start_post, start), (self.goal.end_post, end)] {
            if let Some(o) = obs {
                out[count] = Bearing {
                    at: post,
                    bearing_rad: o.bearing_rad,
                    sigma_rad: self.config.bearing_sigma_rad,
                };
                count += 1;
            }
        }
        (out, count)
    }

    /// Stage 5 from the own goal, and with `use_lines` also from the field lines
    /// (which then stand in for the foot-point minimums). A `seed` replaces the
    /// candidate search.
    fn posture(
        &mut self,
        start: Option<PostObservation>,
        end: Option<PostObservation>,
        use_lines: bool,
        seed: Option<State>,
    ) -> Result<(Fit, Features), LocalizeError> {
        let c = self.config;
        let one_post = start.is_none() || end.is_none();
        let needed = match (use_lines, one_post) {
            (true, _) => 0,
            (false, true) => c.min_foot_points_one_post,
            (false, false) => c.min_foot_points,
        };
        if use_lines && self.line_points.len() < c.min_line_points {
            return Err(LocalizeError::NoSolution("too few field-line points"));
        }
        if self.feet.len() < needed {
            return Err(LocalizeError::NoSolution("too few unoccluded foot points"));
        }
        // With one post, a short straight run of feet fits a side wall as well as
        // the back wall; only a run longer than the goal's depth is unambiguous.
        if one_post && !use_lines && !self.feet.is_empty() {
            let (first, last) = (self.feet[0], self.feet[self.feet.len() - 1]);
            let extent = (first.x - last.x).hypot(first.y - last.y);
            if extent < c.min_foot_extent_one_post_m {
                return Err(LocalizeError::NoSolution(
                    "too little of the goal's foot seen beside one post",
                ));
            }
        }
        // Candidates are compared on an evenly thinned set of foot points (their
        // costs compare on equal terms); the winner is polished on all of them.
        let stride = self.feet.len().div_ceil(COARSE_FEET).max(1);
        self.coarse_feet.clear();
        self.coarse_feet
            .extend(self.feet.iter().step_by(stride).copied());
        let (bearings, nb) = self.bearings(start, end);
        let bearings = &bearings[..nb];
        let g = &self.goal;
        let coarse = &self.coarse_feet;
        let coarse_lines = LineObservations {
            model: &self.field_lines,
            points: if use_lines { &self.coarse_lines } else { &[] },
        };
        let fine_lines = LineObservations {
            model: &self.field_lines,
            points: if use_lines { &self.fine_lines } else { &[] },
        };
        let coarse_ev = Evidence {
            goal: g,
            bearings,
            feet: coarse,
            lines: coarse_lines,
        };
        let fine_ev = Evidence {
            feet: &self.feet,
            lines: fine_lines,
            ..coarse_ev
        };
        let mut candidates = [State::zeros(); CANDIDATES];
        let mut count = 0;
        // Candidates from this index on are the arc's: refined only when no
        // earlier candidate's fit already lies near them.
        let mut arc_from = CANDIDATES;
        match (start, end) {
            _ if seed.is_some() => {
                if let Some(x) = seed {
                    candidates[0] = x;
                    count = 1;
                }
            }
            (Some(s), Some(e)) => {
                if let Some(x) = solve::two_range_candidate(g, &s, &e) {
                    candidates[0] = x;
                    count = 1;
                }
                // Each post's range with the other's bearing.
                for (post, obs, other, other_bearing) in [
                    (g.start_post, &s, g.end_post, e.bearing_rad),
                    (g.end_post, &e, g.start_post, s.bearing_rad),
                ] {
                    count += solve::one_range_candidates(
                        post,
                        obs,
                        other,
                        other_bearing,
                        &mut candidates[count..count + 2],
                    );
                }
                // The bearings alone put the robot on an arc; its minima are
                // candidates too (a wrong range, e.g. the back wall's foot taken
                // for the post's beside the goal, misleads the ones above).
                arc_from = count;
                count +=
                    solve::two_bearing_candidates(&coarse_ev, &mut candidates[count..count + 3]);
            }
            (Some(s), None) => {
                count =
                    solve::one_post_candidates(&coarse_ev, g.start_post, &s, &mut candidates[..3]);
            }
            (None, Some(e)) => {
                count =
                    solve::one_post_candidates(&coarse_ev, g.end_post, &e, &mut candidates[..3]);
            }
            (None, None) => {}
        }
        // No post gave a range (or none is seen): candidates from the lines alone.
        let blind = count == 0 && use_lines;
        if blind {
            count = self.blind_candidates(&mut candidates[..3]);
        }
        let mut fits = [None; CANDIDATES];
        for (i, &candidate) in candidates[..count].iter().enumerate() {
            // A candidate starting where an earlier one started adds nothing.
            let near = |p: &State, m: f64, rad: f64| {
                (p.xy() - candidate.xy()).norm() < m
                    && angle_difference(p.z, candidate.z).abs() < rad
            };
            let repeat = candidates[..i].iter().any(|p| near(p, 0.02, 0.005))
                || (i >= arc_from
                    && fits[..i]
                        .iter()
                        .flatten()
                        .any(|f: &Fit| near(&f.state, 0.3, 0.2)));
            if repeat {
                continue;
            }
            let fit = solve::refine(&coarse_ev, candidate, 8);
            if fit.state.iter().all(|v| v.is_finite()) {
                fits[i] = Some(fit);
            }
        }
        let best = fits
            .iter()
            .flatten()
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .copied()
            .ok_or(LocalizeError::NoSolution("no candidate posture"))?;
        // Another candidate that converged elsewhere and fits nearly as well
        // makes the frame ambiguous (compared on the same thinned points; the
        // mirror test below, more specific, is reported first).
        let rival = fits
            .iter()
            .flatten()
            .map(|f| solve::rival_margin(&best, f, bearings.len()))
            .fold(f64::INFINITY, f64::min);
        let best = solve::refine(&fine_ev, best.state, 4);
        // The field and the goal are symmetric across the long axis: a posture's
        // mirror image (y ↦ −y, heading ↦ −heading) is refined from the same
        // observations and must fit clearly worse, or the frame is ambiguous.
        // Two starts: the heading mirrored too, and the heading that keeps the
        // goal at the bearing it is seen at (beside the goal, where the goal is
        // seen nearly edge-on, that twin is the one that fits).
        let centre = g.start_post + (g.end_post - g.start_post) * 0.5;
        let at = |x: f64, y: f64| (centre - Point2::<World>::new(x, y)).angle();
        let seen = at(best.state.x, best.state.y) - best.state.z;
        let (mx, my) = (best.state.x, -best.state.y);
        self.last_mirror_margin = [-best.state.z, normalize_angle(at(mx, my) - seen)]
            .into_iter()
            .map(|h| {
                let rival = solve::refine(&fine_ev, State::new(mx, my, h), 8);
                solve::rival_margin(&best, &rival, bearings.len())
            })
            .fold(f64::INFINITY, f64::min);
        if self.last_mirror_margin < c.min_mirror_margin {
            return Err(LocalizeError::MirrorAmbiguous {
                margin: self.last_mirror_margin,
                min_margin: c.min_mirror_margin,
            });
        }
        if rival < c.min_mirror_margin {
            return Err(LocalizeError::RivalAmbiguous {
                margin: rival,
                min_margin: c.min_mirror_margin,
            });
        }
        if use_lines {
            let share = best.line_inliers as f64 / fine_lines.points.len().max(1) as f64;
            if best.line_inliers < c.min_line_points.min(fine_lines.points.len())
                || share < c.min_line_inlier_share
                || best.line_rms_normalized > c.max_rms_normalized_lines
            {
                return Err(LocalizeError::NoSolution(
                    "field-line points do not fit the field's lines",
                ));
            }
        }
        if best.inliers < needed {
            return Err(LocalizeError::NoSolution(
                "too few foot points fit the goal outline",
            ));
        }
        let max_rms = if one_post {
            c.max_rms_normalized_one_post
        } else {
            c.max_rms_normalized
        };
        if best.inliers > 0 && best.rms_normalized > max_rms {
            return Err(LocalizeError::NoSolution(
                "foot points do not fit the goal outline",
            ));
        }
        if best.max_bearing_residual_rad > c.max_bearing_residual_rad {
            return Err(LocalizeError::NoSolution("bearings do not fit"));
        }
        if blind && !self.goals_in_view_from(best.state) {
            return Err(LocalizeError::NoSolution(
                "the goal colour is not where the posture puts the goal",
            ));
        }
        let features = Features {
            own_post_bearings: u8::from(start.is_some()) + u8::from(end.is_some()),
            own_post_ranges: u8::from(start.is_some_and(|p| p.range_m.is_some()))
                + u8::from(end.is_some_and(|p| p.range_m.is_some())),
            own_goal_foot_points: best.inliers.min(usize::from(u16::MAX)) as u16,
            field_line_points: if use_lines {
                best.line_inliers.min(usize::from(u16::MAX)) as u16
            } else {
                0
            },
        };
        Ok((best, features))
    }

    /// With both posts hidden: headings from the field lines' orientation (four,
    /// 90° apart), positions from 1-D votes of the line points (and the goal's
    /// feet) for the lines across and along the field; the candidates with the
    /// lowest cost are written to `out`.
    fn blind_candidates(&self, out: &mut [State]) -> usize {
        const STEP: f64 = 0.05;
        const X_BINS: usize = 100;
        const Y_BINS: usize = 140;
        let (x_lo, y_lo) = (
            -self.field.half_length_m() - 0.7,
            -self.field.half_width_m() - 1.0,
        );
        let Some(alpha) = field_lines::dominant_orientation(&self.line_points, 15) else {
            return 0;
        };

        let goal = self.field.config().goal;
        let back_x = -self.field.half_length_m() - goal.depth_m;
        let half_width = goal.width_m / 2.0;
        let axes = self.axis_lines;
        let voted = Evidence {
            goal: &self.goal,
            bearings: &[],
            feet: &self.coarse_feet,
            lines: LineObservations {
                model: &self.field_lines,
                points: &self.coarse_lines,
            },
        };
        // One coordinate from its peak, the other scanned: lines of the other
        // direction may be too few to vote (or only the centre circle's arc is seen).
        let scanned = Evidence {
            lines: LineObservations {
                model: &self.field_lines,
                points: &self.scan_lines,
            },
            ..voted
        };
        let mut best = [(f64::INFINITY, State::zeros()); 3];
        for k in 0..4 {
            let h = normalize_angle(-alpha + f64::from(k) * std::f64::consts::FRAC_PI_2);
            let (s, c) = h.sin_cos();
            let (mut vx, mut vy) = ([0u32; X_BINS], [0u32; Y_BINS]);
            let vote = |v: &mut [u32], at: f64, lo: f64| {
                let i = ((at - lo) / STEP).round();
                if i >= 0.0 && (i as usize) < v.len() {
                    v[i as usize] += 1;
                }
            };
            for p in &self.fine_lines {
                let (qx, qy) = (c * p.x - s * p.y, s * p.x + c * p.y);
                for x in axes.across_x {
                    vote(&mut vx, x - qx, x_lo);
                }
                for y in axes.along_y {
                    vote(&mut vy, y - qy, y_lo);
                }
            }
            for p in &self.feet {
                let (qx, qy) = (c * p.x - s * p.y, s * p.x + c * p.y);
                vote(&mut vx, back_x - qx, x_lo);
                vote(&mut vy, half_width - qy, y_lo);
                vote(&mut vy, -half_width - qy, y_lo);
            }
            let (xs, ys) = (
                field_lines::two_peaks(&vx, x_lo, STEP),
                field_lines::two_peaks(&vy, y_lo, STEP),
            );
            let mut keep = |state: State| {
                let cost = solve::cost(&voted, state);
                solve::keep_lowest(&mut best, cost, state);
            };
            for &(x, nx) in &xs {
                for &(y, ny) in &ys {
                    if nx > 0 && ny > 0 {
                        keep(State::new(x, y, h));
                    }
                }
            }
            let scan = |n: usize, lo: f64, at: &dyn Fn(f64) -> State| {
                (0..n / 2)
                    .map(|i| at(lo + (2 * i) as f64 * STEP))
                    .map(|state| (solve::cost(&scanned, state), state))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
            };
            // The strongest peak of each coordinate, the other scanned.
            if ys[0].1 > 0
                && let Some((_, state)) = scan(X_BINS, x_lo, &|x| State::new(x, ys[0].0, h))
            {
                keep(state);
            }
            if xs[0].1 > 0
                && let Some((_, state)) = scan(Y_BINS, y_lo, &|y| State::new(xs[0].0, y, h))
            {
                keep(state);
            }
        }
        let mut count = 0;
        for (cost, state) in best.iter().take(out.len()) {
            if cost.is_finite() {
                out[count] = *state;
                count += 1;
            }
        }
        count
    }

    /// The lines alone repeat under a half turn; the goals' colours break it.
    /// With the own goal seen, its colour must lie where the posture puts it;
    /// with the own goal hidden, the opponent goal's colour must be seen, and
    /// only between the bearings of its posts from the posture.
    fn goals_in_view_from(&self, x: State) -> bool {
        match self.extent {
            Some(extent) => self.goal_in_view_from(x, extent),
            None => self.opponent_goal_in_view_from(x),
        }
    }

    fn opponent_goal_in_view_from(&self, x: State) -> bool {
        let pos = Point2::<World>::new(x.x, x.y);
        let [a, b] = self.field.posts(field::GoalSide::Opponent);
        let (ba, bb) = ((a - pos).angle() - x.z, (b - pos).angle() - x.z);
        // The goal subtends less than a half turn; a column's offset from one post
        // along the arc to the other decides (3° of slack for the posts' edges).
        let span = angle_difference(bb, ba);
        let slack = 3f64.to_radians();
        let opponent = ColourClass::of_goal(self.field.config().own_goal_colour.other());
        let n = self.grid.columns;
        let (mut inside, mut outside) = (0u32, 0u32);
        for k in 0..n {
            let cells = self
                .seg
                .column(k)
                .iter()
                .filter(|&&c| c == opponent)
                .count();
            if cells < self.config.min_goal_cells as usize {
                continue;
            }
            let off = angle_difference(PolarGrid::bearing_of(n, k), ba) * span.signum();
            if off >= -slack && off <= span.abs() + slack {
                inside += 1;
            } else {
                outside += 1;
            }
        }
        inside >= MIN_OPPONENT_GOAL_COLUMNS && outside * 4 <= inside
    }

    /// True when the middle of the goal-colour extent lies between the bearings
    /// at which the posture sees the goal's corners.
    fn goal_in_view_from(&self, x: State, extent: GoalExtent) -> bool {
        let n = self.grid.columns;
        let mid = (extent.start + extent.len / 2) % n;
        let seen = PolarGrid::bearing_of(n, mid);
        let pos = Point2::<World>::new(x.x, x.y);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (a, b) in self.goal.segments {
            for p in [a, b] {
                let d = angle_difference((p - pos).angle() - x.z, seen);
                lo = lo.min(d);
                hi = hi.max(d);
            }
        }
        lo < 0.0 && hi > 0.0 && hi - lo < std::f64::consts::PI
    }

    fn validate(
        &self,
        fit: Fit,
        features: Features,
        odometry: Option<OdometryPose>,
    ) -> Result<Localization, LocalizeError> {
        let c = &self.config;
        let pose = Pose2::from_xy_heading(fit.state.x, fit.state.y, fit.state.z);
        if !self
            .field
            .within_margin(pose.position, c.max_outside_field_m)
        {
            return Err(LocalizeError::OutsideField {
                position: pose.position,
                margin_m: c.max_outside_field_m,
            });
        }
        if let Some(o) = odometry.filter(|o| o.trusted) {
            let d = o.pose.position.distance(pose.position);
            if d > c.odometry_gate_m {
                return Err(LocalizeError::OdometryDisagrees {
                    distance_m: d,
                    gate_m: c.odometry_gate_m,
                });
            }
        }
        let dof = (fit.inliers + 2).saturating_sub(3).max(1) as f64;
        let covariance = fit.information_inverse * (fit.cost / dof).max(1.0);
        let sigma_m = covariance[(0, 0)].max(covariance[(1, 1)]).max(0.0).sqrt();
        // NaN counts as too uncertain.
        if sigma_m.is_nan() || sigma_m > c.max_position_sigma_m {
            return Err(LocalizeError::Uncertain { sigma_m });
        }
        Ok(Localization {
            pose,
            covariance,
            rms_residual_m: fit.rms_foot_m,
            features,
        })
    }
}

//! The keeper's configuration: one typed, TOML-loadable struct with presets.
//!
//! `GoalkeeperConfig::default()` is our design ([`Preset::Ours`]). A TOML file may
//! name a preset as its base (`preset = "report"`) and override any field;
//! unknown fields are errors. Below everything it configures: the tasks, the
//! laws and the improvements import it, it imports none of them.

pub mod tasks;

use control::{
    ArcLawConfig, FinalApproachConfig, InterceptionConfig, KickerSide, LineLawConfig,
    PostureLawConfig, RadiusAdaptation,
};
use field::Field;
use kinematics::AccelerationLimits;
use serde::{Deserialize, Serialize};

use crate::machine::MachineKind;
use crate::predicates::PredicateConfig;
use crate::tracker::{TrackerConfig, TrackerKind};
use crate::{BehaviourError, MAX_DURATION_S, in_table};
use bounds::ceiling::{FIELD_M, ROBOT_M, ROBOT_SPEED_MPS, SIGMAS, TURN_RATE_RADPS};
use tasks::TaskConfig;

/// The longest switch delay, cycles: 20 s at the report's 5 Hz, a whole
/// attack stood through at every switch.
pub const MAX_SWITCH_DELAY_CYCLES: u32 = 100;

/// The improvements the report asked for, each switchable so a simulator can
/// measure it alone.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Improvements {
    /// InterceptBall defends the line through the keeper's position at entry
    /// (report §7, Fig. 7.2) instead of the fixed line. Default: true.
    pub defending_line_at_entry: bool,
    /// The entry line is clamped to [min, max] (goal frame y), m. Default: 0.3.
    pub entry_line_min_m: f64,
    /// Upper clamp of the entry line, m. Default: 1.5.
    pub entry_line_max_m: f64,
    /// Intercept at the nearest point of the ball's path (§6.5), not on a line. Default: true.
    pub shortest_path_interception: bool,
    /// Position where the body hides most of the mouth from the ball
    /// (angle bisector, depth from the keeper's width in its current orientation). Default: true.
    pub coverage_positioning: bool,
    /// Track the ball on its frames' capture times and predict it to now, then
    /// ball and keeper both forward by `lookahead_s`; off, every frame is taken
    /// as seen now (the report's keeper). Default: true.
    pub latency_compensation: bool,
    /// With latency compensation, track on the frames' capture times; off, each
    /// frame is stamped with its cycle's time and the look-ahead alone stands
    /// for its age (the loop before capture times: right only while the latency
    /// is constant and equal to `lookahead_s`). Default: true.
    pub capture_times: bool,
    /// Look-ahead past now, s: the command acts from now until the next cycle's
    /// (0.2 s at 5 Hz) and the wheels follow late, so the keeper acts on where
    /// it and the ball will be this long from now. The frame's own age is not
    /// in it (the tracker compensates each frame's age). Default: 0.1.
    pub lookahead_s: f64,
    /// Intercept at the first point of the predicted path the keeper can reach in
    /// time under its speed and acceleration limits. Default: true.
    pub feasible_intercept: bool,
    /// The keeper must be there this long before the ball, s (0: the issue's
    /// "reach in time"; the shot simulator measured no significant change for
    /// 0.1–0.3 s). Default: 0.0.
    pub feasible_margin_s: f64,
    /// On a shot, meet the ball where a time-optimal manoeuvre of the
    /// differential drive — a dash along the axis it has, or a turn then a dash
    /// forwards or backwards — first gets its body onto the ball with
    /// `plan_margin_s` to spare (`control::meeting`), driven with bang-bang
    /// set-points; takes precedence over the axis, feasible and shortest-path
    /// choices. Default: true.
    pub planned_intercept: bool,
    /// The planned meeting must be reached this long before the ball, s. Default: 0.2.
    pub plan_margin_s: f64,
    /// The planned meeting shrinks the body's reach by this many standard
    /// deviations of the ball's predicted position across its path. Default: 1.0.
    pub plan_sigmas: f64,
    /// On a shot, first try to meet the ball where its path crosses the keeper's
    /// driving axis, driving straight there without turning
    /// ([`crate::improvements::axis_intercept`]); the other choices apply when
    /// that point cannot be reached in time. Default: false.
    pub axis_intercept: bool,
    /// A keeper waiting for a ball stands still while its tracker holds an
    /// unconfirmed one (a candidate detection or a tentative track) instead
    /// of running GO_CENTER or Wait4Ball's walk to the safe spot: at the
    /// start (our machine's), and in a game after losing the last ball (a
    /// save, a kick the track could not follow). The ball it is about to
    /// confirm is most likely where it already looks, and a turn started now
    /// has to be undone when the track confirms (0.3–0.5 s lost at 5 Hz).
    /// Default: true.
    pub hold_for_tentative: bool,
    /// With `hold_for_tentative` and `planned_intercept`: a tentative pair that
    /// is already a shot on target (the predicate `ball_moving_towards_goal` on
    /// its unconfirmed velocity) is met with the planned intercept instead of
    /// held — blind at a restart, or the next shot after the last ball was
    /// lost, is met from its second frame, not its third; a ghost pair that happens to look like a shot moves the keeper
    /// for a cycle, until the pair fails to confirm. Default: true.
    pub tentative_shots: bool,
    /// FOLLOW_ARC (and GO_CENTER) off the arc by more than `return_off_arc_m`
    /// or turned from its heading there by more than `return_heading_rad` —
    /// after a save, a rebound, a dash — goes back with the bang-bang
    /// turn-then-dash of the planned intercept (`control::return_to`): turn to
    /// face the arc point, dash, turn to the arc's heading; on the arc, the arc
    /// law alone (no posture-law finish: at 5 Hz on the Scout's acceleration
    /// limits it overshoots and spins the keeper in place). WAIT4BALL and
    /// GO2AREA go to their spot with the same manoeuvre instead of the
    /// posture law, for the same reason (a keeper waiting for the next ball
    /// after a save). Default: true.
    pub return_to_arc: bool,
    /// Radial distance off the arc beyond which the keeper returns, m; it
    /// arrives within half of it and, turned to within `return_heading_rad`
    /// of the target's heading, stays arrived within the whole of it
    /// (`control::Arrival`; also WAIT4BALL's and GO2AREA's spot). Default: 0.1.
    pub return_off_arc_m: f64,
    /// Heading error on the arc beyond which the keeper returns, rad; also
    /// the heading band of the arrival's hysteresis. Default: 0.3.
    pub return_heading_rad: f64,
    /// InterceptBall with no shot on target and the ball no threat — not even
    /// its mean velocity brings it at the goal faster than
    /// `predicates.towards_release_mps`: a rebound rolling across or away
    /// after a save, a ball lying in the danger zone — covers the goal from
    /// the arc as FOLLOW_ARC does (with `return_to_arc`, by its return
    /// manoeuvre) instead of standing on the defending line by the line law:
    /// traced in series, the line law's posture-law finish spun the keeper
    /// through the rebound (5–6 rad/s asked for at 5 Hz), and the next shot
    /// found it off its arc and turned. A ball coming on that is not (yet) a
    /// shot keeps the line law, and so does a ball with no velocity estimate
    /// yet (the report's tracker before its third frame). Default: true.
    pub cover_from_arc: bool,
    /// The return manoeuvre and FOLLOW_ARC take the arc's heading (and
    /// WAIT4BALL's and GO2AREA's spot's) either way round, whichever is
    /// nearer: the body covers and dashes along its axis forwards or
    /// backwards alike, and a keeper turned more than a right angle from the
    /// heading turned the long way round before (traced in series: turning
    /// from 2.2 rad to 0.2 rad through the radial heading, it was kicked
    /// facing the shooter). On its arc turned round it runs the arc law for
    /// the kicker on the other side; KICK_BALL turns the kicker to the ball
    /// as before. Default: true.
    pub return_either_way: bool,
    /// FOLLOW_ARC's return manoeuvre dashes towards the target's foot on its
    /// axis once turned to within this of facing the target (or of putting
    /// its back to it), rad, turning on as it goes; beyond it, it turns on the
    /// spot. WAIT4BALL's and GO2AREA's walk to their spot dashes within at
    /// most 0.3 of it (no ball to hurry for). Wider (45°, 0.785: the foot is
    /// then 71 % of the way) wins in series at short gaps (docs/simulation.md
    /// In-game item 9). Default: 0.3.
    pub return_dash_heading_rad: f64,
    /// FOLLOW_ARC's return counts as arrived within this of its target, m:
    /// it then turns to the arc's heading, dashing to the target's foot on
    /// its axis as it turns, instead of facing the point to close the last
    /// of the distance and turning after (a keeper kicked turned far from the
    /// arc's heading on its way back concedes more than one kicked off its
    /// point: docs/simulation.md In-game item 12). WAIT4BALL's and GO2AREA's
    /// walk arrives within half of `return_off_arc_m`. Default: 0.15 (0.05,
    /// half of `return_off_arc_m`'s default, is the return before the option).
    pub return_arc_arrive_m: f64,
    /// FOLLOW_ARC (and INTERCEPT's cover from the arc) with the ball leaving
    /// the goal — moving away from the goal's centre faster than
    /// `predicates.towards_release_mps` — drives no faster than the keeper
    /// can stop in one cycle (its linear acceleration times the cycle period:
    /// 0.2 m/s at 5 Hz on the Scout's 1 m/s²). Traced in series with the
    /// keeper's motion carried through, it chased a rebound's bearing along
    /// the arc at 0.8–1 m/s and needed most of a 1 s gap to shed that speed
    /// before it could return for the next ball (docs/simulation.md In-game
    /// item 14); a leaving ball is no shot until someone turns it, and a
    /// keeper at rest then has nothing to undo. Default: true.
    pub brake_for_leaving_ball: bool,
    /// The hold lasts at most this long per unconfirmed run, s: a stream of
    /// ghosts that never confirms cannot keep the keeper standing (a shot
    /// faster than 8 m/s confirms on its fourth frame, 0.6 s at 5 Hz). Default: 0.8.
    pub hold_max_s: f64,
    /// With no ball of its own this cycle, use the freshest teammate ball that
    /// passes the two gates below (docs/team.md). Default: true.
    pub team_ball: bool,
    /// A teammate ball older than this is not used, s. Default: 0.3.
    pub team_ball_max_age_s: f64,
    /// A teammate ball with a larger (or unknown) spread is not used, m. Default: 0.15.
    pub team_ball_max_spread_m: f64,
}

impl Improvements {
    /// Everything off: the report's keeper.
    pub const NONE: Self = Self {
        defending_line_at_entry: false,
        entry_line_min_m: 0.3,
        entry_line_max_m: 1.5,
        shortest_path_interception: false,
        coverage_positioning: false,
        latency_compensation: false,
        capture_times: true,
        lookahead_s: 0.1,
        feasible_intercept: false,
        feasible_margin_s: 0.0,
        axis_intercept: false,
        planned_intercept: false,
        plan_margin_s: 0.2,
        plan_sigmas: 1.0,
        hold_for_tentative: false,
        tentative_shots: false,
        return_to_arc: false,
        return_off_arc_m: 0.1,
        return_heading_rad: 0.3,
        cover_from_arc: false,
        return_either_way: false,
        return_dash_heading_rad: 0.3,
        return_arc_arrive_m: 0.15,
        brake_for_leaving_ball: false,
        hold_max_s: 0.8,
        team_ball: false,
        team_ball_max_age_s: 0.3,
        team_ball_max_spread_m: 0.15,
    };

    /// Everything on.
    pub const ALL: Self = Self {
        defending_line_at_entry: true,
        shortest_path_interception: true,
        coverage_positioning: true,
        latency_compensation: true,
        feasible_intercept: true,
        planned_intercept: true,
        hold_for_tentative: true,
        tentative_shots: true,
        return_to_arc: true,
        cover_from_arc: true,
        return_either_way: true,
        brake_for_leaving_ball: true,
        team_ball: true,
        ..Self::NONE
    };

    fn validate(self) -> Result<Self, BehaviourError> {
        bounds::fields!(self, "improvements.", positive_at_most(FIELD_M): entry_line_min_m,
            entry_line_max_m, team_ball_max_spread_m, return_off_arc_m, return_arc_arrive_m)?;
        bounds::fields!(self, "improvements.", positive_at_most(std::f64::consts::PI):
            return_heading_rad, return_dash_heading_rad)?;
        bounds::require(
            "improvements.entry_line_max_m",
            self.entry_line_max_m,
            self.entry_line_max_m >= self.entry_line_min_m,
            "must be at least entry_line_min_m",
        )?;
        bounds::fields!(self, "improvements.", finite_in(0.0..=MAX_DURATION_S): lookahead_s,
            feasible_margin_s, hold_max_s, plan_margin_s)?;
        bounds::fields!(self, "improvements.", non_negative_at_most(SIGMAS): plan_sigmas)?;
        bounds::fields!(self, "improvements.", positive_at_most(MAX_DURATION_S):
            team_ball_max_age_s)?;
        Ok(self)
    }
}

impl Default for Improvements {
    fn default() -> Self {
        Self::ALL
    }
}

/// The keeper's body and drive limits, for coverage and reachability.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodyConfig {
    /// Extent along the driving direction, bumpers included, m (ASSUMPTION: the
    /// Scout's 0.41 m plus side bumpers, 0.6 m). Default: 0.6.
    pub length_m: f64,
    /// Extent across the driving direction, m (ASSUMPTION: 0.42 m). Default: 0.42.
    pub width_m: f64,
    /// Top linear speed, m/s (report §5.1.3: 1 m/s). Default: 1.0.
    pub max_speed_mps: f64,
    /// Top turn rate, rad/s (ASSUMPTION: 3 rad/s). Default: 3.0.
    pub max_turn_radps: f64,
    /// Acceleration limits (report: 1 m/s²).
    pub acceleration: AccelerationLimits,
    /// Motor lag time constant, s (ASSUMPTION: 0.1 s, the simulator's): a planned
    /// turn comes to rest this much later than its bang-bang profile. Default: 0.1.
    pub motor_lag_s: f64,
}

impl Default for BodyConfig {
    fn default() -> Self {
        Self {
            length_m: 0.6,
            width_m: 0.42,
            max_speed_mps: 1.0,
            max_turn_radps: 3.0,
            acceleration: AccelerationLimits::default(),
            motor_lag_s: 0.1,
        }
    }
}

impl BodyConfig {
    fn validate(self) -> Result<Self, BehaviourError> {
        bounds::fields!(self, "body.", positive_at_most(ROBOT_M): length_m, width_m)?;
        bounds::fields!(self, "body.", positive_at_most(ROBOT_SPEED_MPS): max_speed_mps)?;
        bounds::fields!(self, "body.", positive_at_most(TURN_RATE_RADPS): max_turn_radps)?;
        self.acceleration.validate_as(
            "body.acceleration.linear_mps2",
            "body.acceleration.angular_radps2",
        )?;
        bounds::fields!(self, "body.", finite_in(0.0..=MAX_DURATION_S): motor_lag_s)?;
        Ok(self)
    }
}

/// Named starting points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The report's keeper as implemented: Fig. 3.4, `checkBallMovement`, fixed
    /// line y = 0.5 m, arc r = 1.2 m, switches two cycles late, no improvements.
    Report,
    /// The report's design (Fig. 3.1) with its own tracker and laws; the
    /// behaviours it never built use our tasks.
    ReportOriginal,
    /// The report's chapter-6 model: FollowBall ⇄ InterceptBall on the danger
    /// zone only, perfect ball knowledge, no self-localization, no BLOCK.
    Chapter6,
    /// Our design with every improvement on.
    #[default]
    Ours,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Self; 4] = [
        Self::Report,
        Self::ReportOriginal,
        Self::Chapter6,
        Self::Ours,
    ];

    /// The configuration of this preset.
    #[must_use]
    pub fn config(self) -> GoalkeeperConfig {
        let ours = GoalkeeperConfig::ours();
        let report = GoalkeeperConfig {
            machine: MachineKind::ReportImplemented,
            switch_delay_cycles: 2,
            tracker: TrackerConfig {
                kind: TrackerKind::Report,
                ..TrackerConfig::default()
            },
            predicates: PredicateConfig::report(),
            tasks: TaskConfig::report(),
            improvements: Improvements::NONE,
            ..ours
        };
        match self {
            Self::Ours => ours,
            Self::Report => report,
            Self::ReportOriginal => GoalkeeperConfig {
                machine: MachineKind::ReportOriginal,
                ..report
            },
            Self::Chapter6 => GoalkeeperConfig {
                switch_delay_cycles: 0,
                tracker: TrackerConfig {
                    kind: TrackerKind::PassThrough,
                    ..TrackerConfig::default()
                },
                predicates: PredicateConfig {
                    go_localize: 0,
                    danger_hysteresis_m: 0.0,
                    ..PredicateConfig::report()
                },
                tasks: TaskConfig {
                    block: false,
                    ..TaskConfig::report()
                },
                ..report
            },
        }
    }
}

/// Everything the keeper is configured by.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalkeeperConfig {
    /// Which behaviour machine runs (default `ours`). Default: `ours`.
    pub machine: MachineKind,
    /// The side the kicker (and front camera) faces: one setting for the arc
    /// and line laws, `ball_in_front` and KICK_BALL. Default: `left`.
    pub kicker: KickerSide,
    /// Cycles a decided switch waits before it takes effect, the keeper standing
    /// still meanwhile (the report's blackboard: 2 samples, 0.4 s at 5 Hz; ours: 0),
    /// at most [`MAX_SWITCH_DELAY_CYCLES`]. Default: 0.
    pub switch_delay_cycles: u32,
    /// The field.
    pub field: Field,
    /// The ball tracker.
    pub tracker: TrackerConfig,
    /// Predicate parameters (danger zone, hysteresis, goLocalize, …).
    pub predicates: PredicateConfig,
    /// Primitive-task parameters.
    pub tasks: TaskConfig,
    /// The improvements. Default: its type's, except `coverage_positioning = false`.
    pub improvements: Improvements,
    /// FollowBall's arc law.
    pub arc: ArcLawConfig,
    /// InterceptBall's line law.
    pub line: LineLawConfig,
    /// Posture law for Go2Area, Wait4Ball and interception points.
    pub posture: PostureLawConfig,
    /// Posture-law finish of the path laws (when `tasks.final_approach`).
    pub final_approach: FinalApproachConfig,
    /// When a ball counts as a shot for the line prediction (report: 0.8 m/s).
    pub interception: InterceptionConfig,
    /// The report's `newRadius` (when `tasks.radius_adaptation`).
    pub radius: RadiusAdaptation,
    /// Body and drive limits.
    pub body: BodyConfig,
}

impl Default for GoalkeeperConfig {
    fn default() -> Self {
        Self::ours()
    }
}

impl GoalkeeperConfig {
    /// Our design.
    #[must_use]
    pub fn ours() -> Self {
        Self {
            machine: MachineKind::Ours,
            kicker: KickerSide::Left,
            switch_delay_cycles: 0,
            field: Field::default(),
            tracker: TrackerConfig::default(),
            predicates: PredicateConfig::default(),
            tasks: TaskConfig::default(),
            // Coverage positioning off: with a keeper that has watched the ball
            // before the kick it cost 1.4–4.4 points of saves on every shot set
            // (docs/simulation.md); its geometry stays for measuring.
            improvements: Improvements {
                coverage_positioning: false,
                ..Improvements::ALL
            },
            arc: ArcLawConfig::default(),
            line: LineLawConfig::default(),
            posture: PostureLawConfig::default(),
            final_approach: FinalApproachConfig::default(),
            interception: InterceptionConfig::default(),
            radius: RadiusAdaptation::default(),
            body: BodyConfig::default(),
        }
    }

    /// A preset.
    #[must_use]
    pub fn preset(p: Preset) -> Self {
        p.config()
    }

    /// Parses TOML: an optional `preset = "…"` names the base (default `ours`),
    /// every other key overrides it. Validates the result.
    pub fn from_toml_str(text: &str) -> Result<Self, BehaviourError> {
        let mut table: toml::Table = toml::from_str(text)?;
        let preset = match table.remove("preset") {
            None => Preset::Ours,
            Some(v) => Preset::deserialize(v)?,
        };
        let base = toml::Table::try_from(preset.config())
            .map_err(|e| BehaviourError::Serialize(e.to_string()))?;
        let merged = merge(base, table);
        // The field's sizes first, so that a bad one is a bound error naming
        // it (`field.width_m`) rather than a parse error of the whole table.
        if let Some(f) = merged.get("field") {
            let sizes = field::FieldConfig::deserialize(f.clone())?;
            if let Err(field::FieldError::Bound(b)) = Field::new(sizes) {
                return Err(b.into());
            }
        }
        let config: Self = Self::deserialize(merged)?;
        config.validate()
    }

    /// Checks the parameters that are not a control law's or the tracker's
    /// (those validate themselves when built), and the rules between tables;
    /// [`Self::validate`], defined with the keeper, checks all.
    pub(crate) fn check_parameters(self) -> Result<Self, BehaviourError> {
        bounds::count_in(
            "switch_delay_cycles",
            u64::from(self.switch_delay_cycles),
            0..=u64::from(MAX_SWITCH_DELAY_CYCLES),
        )?;
        self.predicates.validate()?;
        self.tasks.validate()?;
        self.improvements.validate()?;
        self.body.validate()?;
        self.radius
            .validate(&self.predicates.danger_zone)
            .map_err(in_table("radius"))?;
        // A keeper standing on its own arc must not be "far from the goal", or
        // Go2Area would pull it off the arc at the first outward centimetre.
        let widest_arc = if self.tasks.radius_adaptation {
            self.arc.radius_m.max(self.radius.r_max_m)
        } else {
            self.arc.radius_m
        };
        bounds::require(
            "predicates.far_m",
            self.predicates.far_m,
            self.predicates.far_m > widest_arc,
            "must exceed the arc radius (arc.radius_m, and radius.r_max_m with tasks.radius_adaptation)",
        )?;
        Ok(self)
    }
}

/// Overrides `base` with `over`, recursing into tables: a key of `over`
/// replaces that key only, the rest of its table stays `base`'s (the
/// robot's configuration layers its file and `--set` the same way).
#[must_use]
pub fn merge(mut base: toml::Table, over: toml::Table) -> toml::Table {
    for (k, v) in over {
        match (base.remove(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                base.insert(k, toml::Value::Table(merge(b, o)));
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
    base
}

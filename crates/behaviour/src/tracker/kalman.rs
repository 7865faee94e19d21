//! A gated constant-velocity Kalman filter for the ball.
//!
//! State (x, y, vₓ, v_y) in the world frame, white-acceleration process noise,
//! position measurements with isotropic noise. A detection updates the track
//! only when its Mahalanobis distance passes the gate (and it lies within
//! `max_innovation_m`), so one ghost never moves the estimate.
//!
//! Starting a track: a detection with no track becomes a candidate; a second one
//! that a ball could have reached (`max_ball_speed_mps`) starts a tentative track
//! with the two-point velocity; a third that passes the gate confirms it. A 4 m/s
//! shot entering the view is therefore confirmed on its third frame, where
//! `checkBallMovement` never accepts it.
//!
//! While a confirmed track rejects detections, they feed a challenger track in
//! the same way; a confirmed challenger replaces a track that got no update
//! meanwhile (a deflection or a kick). A track with no update for `lost_after_s`
//! is lost; a young one (fewer than five detections) after `max_pair_gap_s`.
//!
//! Re-acquiring a ball that reappears at rest (`reacquire_at_rest`): a ball is
//! picked up and put down for the next kick, or uncovered by a robot, and lies
//! still elsewhere. The challenger's third frame comes 0.4 s after its first
//! at 5 Hz, and meanwhile the keeper acts on a track of a ball that is gone.
//! So a challenger whose first two detections are a still pair (no farther
//! apart than `still_speed_mps`·Δt + 3σ) is confirmed at its second when the
//! last track — held, or dropped, and last supported within `lost_after_s`
//! (a dropped one is in practice a young track) — got no detection
//! since the pair began and would now lie more than `max_innovation_m` from
//! it. A track still being seen never yields early, nor does the first track
//! (no track before it: a pair of ghosts at startup needs a third), nor a
//! track the pair lies beside (its own ball, noisy). A pair taken so starts
//! as a ball at rest: velocity zero, with the variance of what counts as at
//! rest (`still_speed_mps`² per axis), not the pair's differenced velocity,
//! which is noise there (σ√2/Δt: 0.7 m/s at 8 m at 5 Hz) and would keep the
//! kick test from the rest on a kick right after. That needs two frames that
//! can tell a still ball from a rolling one: a pair is a still pair only if
//! its gate admits no ball faster than `still_pair_max_speed_mps` (at 30 Hz
//! the 3σ slack dominates Δt, and a ball rolling at 5 m/s 3 m out would pass;
//! there the third frame is 33 ms away anyway).
//!
//! A ball that slows down (`max_deceleration_mps2`): a pass is stopped by its
//! receiver, a ball rolled back to a shooter comes to rest at the kick point.
//! The constant-velocity prediction overshoots it, and its detections fall
//! behind the gate: a tentative track is never confirmed, a confirmed one
//! coasts past the ball. A detection that a moving track refuses but that
//! lies behind it along its heading is offered once more to the track with
//! the covariance of a constant deceleration since its last update (the one
//! that would bring it there, at most `max_deceleration_mps2` and no more than
//! stops it), which moves position and velocity together as such a
//! deceleration would; it passes the same gate or is refused.
//!
//! A kick from rest (`kick_from_rest`): while the confirmed track is of a ball at
//! rest, every detection may be a kick's first frame. One that fits the rest
//! poorly (beyond `kick_gate_chi2`, though perhaps inside the gate) does not
//! move the still track; one that fits is taken, as before. Either way, if the
//! next detection and it make a pair whose line runs back through the rest
//! position at a kick time after the last frame that showed the ball at rest,
//! the pair replaces the track at once, confirmed: the rest position is the
//! third point. So a kicked ball the keeper watched is acted on from its second
//! frame after the kick, not its third or fourth (the still track used to
//! swallow the first kicked frame as a slow start, and a challenger needed
//! three more). The rest is known only as well as the still track knows it —
//! after two frames of a ball just put down, to the noise of one frame — so
//! the test takes it where the track's last update left it (not predicted on
//! with a still track's velocity, which is noise there) and allows the pair's
//! line that track's variance.
//!
//! A kick from a frame the still track took (`kick_from_taken_frame`): a ball
//! kicked just before a capture has moved less than the noise, and a still
//! track at range (its gate widened by the noise of its velocity) takes even a
//! frame a tenth of a second after the kick as rest. The kick test then puts
//! the kick before the last rest frame and refuses the pair, and the refused
//! frame starts a challenger that needs two more: the kick is known a frame
//! later than by a keeper that never saw the ball lie. So the test also runs
//! back to the rest as it stood before the frame the track took last, and a
//! refused frame pairs with that taken one as a challenger's start (unless
//! the two lie as close as a still ball's frames).
//!
//! A detection's noise grows with its range from the camera (an omni mirror
//! resolves the floor ever more coarsely outwards): σ = `measurement_std_m` +
//! `measurement_std_per_m` × range, the range from the observer the keeper
//! gives with each frame (its own position). Every gate, pairing slack and
//! kick test uses the σ of the detections it compares, so a near ball is
//! judged on centimetres and a far one is not refused for its noise.
//!
//! All of it runs on capture times (see [`super::CaptureClock`]): the track
//! stays at its last detection's capture, and each estimate is a copy of it
//! predicted to now.

use field::{Point2, Vector2, World};
use nalgebra::{Matrix2, Matrix2x4, Matrix4, Vector4};
use serde::{Deserialize, Serialize};

use super::CaptureClock;
use crate::{BehaviourError, MAX_DURATION_S};
use kinematics::Rolling;
use messages::BallDetection;
use messages::{BallEstimate, TrackStatus, VelocityEstimate};

/// The largest white-acceleration density, m²/s³: over a 0.2 s cycle it is
/// a 70 m/s² (7 g) random acceleration, more than a kick gives a ball; past
/// it the tracker follows nothing but the newest detection.
pub const MAX_PROCESS_NOISE_M2PS3: f64 = 1000.0;

/// Parameters of the Kalman tracker.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KalmanConfig {
    /// Standard deviation of a detection at range 0, m (omni-vision on the
    /// 2002 Scout: an ASSUMPTION, see `measurement_std_per_m`). Default: 0.02.
    pub measurement_std_m: f64,
    /// Growth of a detection's standard deviation with its range from the
    /// observer, m per m (an ASSUMPTION: 2 cm + 1 cm/m is 5 cm at 3 m, the
    /// constant 5 cm assumed before, and 10 cm at 8 m; 0 gives a constant σ).
    /// Default: 0.01.
    pub measurement_std_per_m: f64,
    /// White-acceleration spectral density, m²/s³ (bounces, bumps), at most
    /// [`MAX_PROCESS_NOISE_M2PS3`]. Default: 0.5.
    pub process_noise_m2ps3: f64,
    /// Mahalanobis gate on the innovation (χ², 2 dof; 11.8 ≈ 99.7 %). Default: 11.8.
    pub gate_chi2: f64,
    /// Tighter gate for the detection that confirms a tentative track (χ², 2 dof; 9.21 ≈ 99 %). Default: 9.21.
    pub confirm_gate_chi2: f64,
    /// Hard cap on the innovation, m: a coasting track's growing covariance never
    /// opens the gate wider than this. Default: 0.5.
    pub max_innovation_m: f64,
    /// Fastest ball believed, m/s: two detections Δt apart pair into a track when
    /// at most `max_ball_speed_mps`·Δt + 3σ apart (12 m/s: a hard MSL kick; at
    /// 5 Hz the gate is 2.55 m, so shots up to ~12.7 m/s can start a track).
    /// Default: 12.0.
    pub max_ball_speed_mps: f64,
    /// A pair farther apart than this speed allows (`…`·Δt + 3σ) needs one more
    /// detection to confirm: the wide fast-ball gate pairs orange ghosts often
    /// enough that a third lucky ghost would confirm some, m/s. Default: 8.0.
    pub fast_pair_speed_mps: f64,
    /// Longest gap between two detections that may start a track, s. Default: 0.25.
    pub max_pair_gap_s: f64,
    /// A confirmed track with no update for this long is lost, s. Default: 1.0.
    pub lost_after_s: f64,
    /// Rolling deceleration in the prediction, m/s² (0: constant velocity). Default: 0.0.
    pub rolling_friction_mps2: f64,
    /// Hardest deceleration along its heading by which a moving track may
    /// explain a detection behind it, m/s² (module docs; 0: none): a ball at
    /// 4 m/s stopped within 1 m (rolling on carpet is ~0.5), at most 1 g.
    /// Default: 8.0.
    pub max_deceleration_mps2: f64,
    /// Detect a kick of a still ball (module docs). Default: `true`.
    pub kick_from_rest: bool,
    /// A frame the still track took may have been a kick's first (module
    /// docs): the kick test also runs back to the rest before it, and the next
    /// frame it refuses pairs with it. Default: `false`.
    pub kick_from_taken_frame: bool,
    /// A confirmed track slower than this counts as a ball at rest, m/s. Default: 0.5.
    pub still_speed_mps: f64,
    /// A detection this poorly fitting a track at rest (χ², 2 dof; 4.61 ≈ 90 %)
    /// does not update it (it may be a kick's first frame; a still track's
    /// velocity is uncertain enough at 5 Hz that a kicked frame 0.24 m off
    /// scores only 5.3 against the 11.8 gate). Default: 4.61.
    pub kick_gate_chi2: f64,
    /// Re-acquire a ball that reappears at rest elsewhere (module docs): the
    /// last track (held, or dropped, and last supported within
    /// `lost_after_s`), unsupported since a still pair beyond
    /// `max_innovation_m` of it began, yields to that pair at its second
    /// detection, not its third. Default: `true`.
    pub reacquire_at_rest: bool,
    /// Two detections make a still pair (for `reacquire_at_rest`) only if
    /// their still gate (`still_speed_mps`·Δt + 3σ) admits no ball faster
    /// than this, m/s: two frames that cannot tell a rolling ball from a
    /// still one do not start a ball at rest. At 30 Hz the 3σ slack admits
    /// a ball rolling at 5 m/s 3 m out (and the third frame is 33 ms away);
    /// at 5 Hz the default admits pairs out to 8 m (σ = 10 cm). Default: 2.0.
    pub still_pair_max_speed_mps: f64,
}

impl Default for KalmanConfig {
    fn default() -> Self {
        Self {
            measurement_std_m: 0.02,
            measurement_std_per_m: 0.01,
            process_noise_m2ps3: 0.5,
            gate_chi2: 11.8,
            confirm_gate_chi2: 9.21,
            max_innovation_m: 0.5,
            max_ball_speed_mps: 12.0,
            fast_pair_speed_mps: 8.0,
            max_pair_gap_s: 0.25,
            lost_after_s: 1.0,
            rolling_friction_mps2: 0.0,
            max_deceleration_mps2: 8.0,
            kick_from_rest: true,
            kick_from_taken_frame: false,
            still_speed_mps: 0.5,
            kick_gate_chi2: 4.61,
            reacquire_at_rest: true,
            still_pair_max_speed_mps: 2.0,
        }
    }
}

/// Detections needed to confirm a track (two to start it, one more to confirm).
const CONFIRM_HITS: u32 = 3;
/// Detections after which a track coasts for the full `lost_after_s`.
const ESTABLISHED_HITS: u32 = 5;

/// A detection as the filter takes it: when and where, and how noisy.
#[derive(Clone, Copy, Debug)]
struct Seen {
    time_s: f64,
    position: Point2<World>,
    /// Its standard deviation (from its range), m.
    sigma_m: f64,
}

#[derive(Clone, Copy, Debug)]
struct Track {
    x: Vector4<f64>,
    p: Matrix4<f64>,
    time_s: f64,
    last_update_s: f64,
    /// Its position as the last update left it (at `last_update_s`).
    updated_at: Point2<World>,
    /// That position's variance per axis (the larger), m².
    updated_var_m2: f64,
    started_s: f64,
    hits: u32,
    /// Detections needed to confirm it.
    confirm_hits: u32,
    /// Started by two detections no farther apart than a still ball's
    /// (`still_speed_mps`·Δt + 3σ).
    still_pair: bool,
}

/// A covariance of the state (x, y, vₓ, v_y) with the same 2 × 2 block
/// [[pos, cross], [cross, vel]] on each axis and no coupling between the axes.
#[rustfmt::skip]
fn per_axis(pos: f64, cross: f64, vel: f64) -> Matrix4<f64> {
    Matrix4::new(
        pos, 0.0, cross, 0.0,
        0.0, pos, 0.0, cross,
        cross, 0.0, vel, 0.0,
        0.0, cross, 0.0, vel,
    )
}

impl Track {
    fn start(first: Seen, second: Seen, confirm_hits: u32) -> Self {
        let dt = second.time_s - first.time_s;
        let v = (second.position - first.position) * (1.0 / dt);
        let (s1, s2) = (first.sigma_m.powi(2), second.sigma_m.powi(2));
        let vel_var = (s1 + s2) / (dt * dt);
        let cov = s2 / dt;
        let p = per_axis(s2, cov, vel_var);
        Self {
            x: Vector4::new(second.position.x, second.position.y, v.x, v.y),
            p,
            time_s: second.time_s,
            last_update_s: second.time_s,
            updated_at: second.position,
            updated_var_m2: s2,
            started_s: first.time_s,
            hits: 2,
            confirm_hits,
            still_pair: false,
        }
    }

    /// A kick from rest: the pair (`first`, `second`) on the line through the
    /// rest position that fits them best (its direction from the two points'
    /// offsets from the rest, the farther weighing more), positions projected
    /// onto it. The rest is known to many frames, so the direction is better
    /// than the pair's alone (at 5 Hz about half its error), the speed the same.
    fn kicked(anchor: RestAnchor, first: Seen, second: Seen) -> Self {
        let (a, b) = (
            first.position - anchor.position,
            second.position - anchor.position,
        );
        // The principal axis of a aᵀ + b bᵀ: the line through the rest that
        // minimises the two points' squared distances from it.
        let (sxx, syy, sxy) = (
            a.x * a.x + b.x * b.x,
            a.y * a.y + b.y * b.y,
            a.x * a.y + b.x * b.y,
        );
        let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let mut dir = Vector2::<World>::new(angle.cos(), angle.sin());
        if dir.dot(b) < 0.0 {
            dir = -dir;
        }
        let (along_a, along_b) = (a.dot(dir), b.dot(dir));
        let mut track = Self::start(first, second, 2);
        let dt = second.time_s - first.time_s;
        let v = dir * ((along_b - along_a) / dt);
        let p = anchor.position + dir * along_b;
        track.x = Vector4::new(p.x, p.y, v.x, v.y);
        track.updated_at = p;
        track
    }

    fn predict(&mut self, time_s: f64, c: &KalmanConfig) {
        let dt = time_s - self.time_s;
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        #[rustfmt::skip]
        let f = Matrix4::new(
            1.0, 0.0, dt, 0.0,
            0.0, 1.0, 0.0, dt,
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
        );
        let q = c.process_noise_m2ps3;
        let (a, b, d) = (q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt);
        let qm = per_axis(a, b, d);
        let v = Vector2::<World>::new(self.x[2], self.x[3]);
        let rolling = Rolling::new(c.rolling_friction_mps2);
        let disp = rolling.displacement(v, dt);
        let speed = v.norm();
        let new_speed = rolling.speed_mps(speed, dt);
        let scale = if speed > 0.0 { new_speed / speed } else { 1.0 };
        self.x = Vector4::new(
            self.x[0] + disp.x,
            self.x[1] + disp.y,
            v.x * scale,
            v.y * scale,
        );
        self.p = f * self.p * f.transpose() + qm;
        self.time_s = time_s;
    }

    fn position(&self) -> Point2<World> {
        Point2::new(self.x[0], self.x[1])
    }

    /// The position's variance per axis (the larger), m².
    fn position_var(&self) -> f64 {
        self.p[(0, 0)].max(self.p[(1, 1)])
    }

    /// The squared Mahalanobis distance of `z` from the (predicted) track, with
    /// the innovation and its inverse covariance; `None` beyond `max_innovation_m`.
    fn mahalanobis(
        &self,
        z: Seen,
        c: &KalmanConfig,
    ) -> Option<(f64, nalgebra::Vector2<f64>, Matrix2<f64>)> {
        let h = Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        let r = Matrix2::identity() * (z.sigma_m * z.sigma_m);
        let innovation = nalgebra::Vector2::new(z.position.x - self.x[0], z.position.y - self.x[1]);
        if innovation.norm() > c.max_innovation_m {
            return None;
        }
        let s_inv = (h * self.p * h.transpose() + r).try_inverse()?;
        let d2 = (innovation.transpose() * s_inv * innovation)[(0, 0)];
        (!d2.is_nan()).then_some((d2, innovation, s_inv))
    }

    /// A confirmed track of a ball at rest (below `still_speed_mps`).
    fn at_rest(&self, c: &KalmanConfig) -> bool {
        self.confirmed() && self.x[2].hypot(self.x[3]) < c.still_speed_mps
    }

    /// Gates and applies a measurement; true when it was accepted. A tentative
    /// track uses the tighter confirmation gate. A moving track that `z`
    /// lies behind may take it as a deceleration ([`Self::slowed`]).
    fn correct(&mut self, z: Seen, c: &KalmanConfig) -> bool {
        if self.correct_as_is(z, c) {
            return true;
        }
        let Some(mut slowed) = self.slowed(z, c) else {
            return false;
        };
        let taken = slowed.correct_as_is(z, c);
        if taken {
            *self = slowed;
        }
        taken
    }

    /// The (predicted) track with the covariance of a deceleration along its
    /// heading since its last update, the one that would put it at `z` (at
    /// most `max_deceleration_mps2`, and no more than stops it): `None` when
    /// `z` is not behind it or it is not moving. A constant deceleration a
    /// over Δt moves the ball a·Δt²/2 back and slows it by a·Δt, both along
    /// the heading u: the covariance a² g gᵀ, g = (u Δt²/2, u Δt), lets the
    /// filter weigh the two as such a deceleration would.
    fn slowed(&self, z: Seen, c: &KalmanConfig) -> Option<Self> {
        let dt = self.time_s - self.last_update_s;
        let v = Vector2::<World>::new(self.x[2], self.x[3]);
        let speed = v.norm();
        if !(dt > 0.0 && speed > c.still_speed_mps && c.max_deceleration_mps2 > 0.0) {
            return None;
        }
        let u = v * (1.0 / speed);
        let behind = -(z.position - self.position()).dot(u);
        if behind <= 0.0 {
            return None;
        }
        let a = (2.0 * behind / (dt * dt))
            .min(c.max_deceleration_mps2)
            .min(speed / dt);
        let g = Vector4::new(0.5 * dt * dt * u.x, 0.5 * dt * dt * u.y, dt * u.x, dt * u.y);
        let mut slowed = *self;
        slowed.p += g * g.transpose() * (a * a);
        Some(slowed)
    }

    /// Gates and applies a measurement as the track stands.
    fn correct_as_is(&mut self, z: Seen, c: &KalmanConfig) -> bool {
        let gate = if self.confirmed() {
            c.gate_chi2
        } else {
            c.confirm_gate_chi2
        };
        let h = Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        let r = Matrix2::identity() * (z.sigma_m * z.sigma_m);
        let Some((d2, innovation, s_inv)) = self.mahalanobis(z, c) else {
            return false;
        };
        if d2 > gate {
            return false;
        }
        let k = self.p * h.transpose() * s_inv;
        self.x += k * innovation;
        // Joseph form: stays symmetric positive semi-definite.
        let i_kh = Matrix4::identity() - k * h;
        self.p = i_kh * self.p * i_kh.transpose() + k * r * k.transpose();
        self.last_update_s = self.time_s;
        self.updated_at = self.position();
        self.updated_var_m2 = self.position_var();
        self.hits = self.hits.saturating_add(1);
        true
    }

    fn confirmed(&self) -> bool {
        self.hits >= self.confirm_hits
    }
}

/// Where a still ball lay before a suspected kick.
#[derive(Clone, Copy, Debug)]
struct RestAnchor {
    /// The rest position, world frame: the still track's as its last update
    /// left it.
    position: Point2<World>,
    /// Its variance per axis (the larger) as that update left it, m²: not
    /// predicted on, which would widen the kick line's slack with every
    /// frame the ball is not seen (a ghost pair through a rest left long ago
    /// would pass for a kick).
    var_m2: f64,
    /// The capture time of the last frame that showed it there, s.
    seen_s: f64,
}

/// A detection seen while the ball lay at rest: a kick's first frame, perhaps.
#[derive(Clone, Copy, Debug)]
struct KickWatch {
    /// The rest before it.
    anchor: RestAnchor,
    /// The rest before the frame the still track took last, if it took the
    /// one before `first`: a ball kicked just before a capture has moved less
    /// than the noise, so that frame may have been the kick's first.
    before: Option<RestAnchor>,
    /// The detection.
    first: Seen,
    /// Whether the still track took `first` (it fitted the rest).
    taken: bool,
}

impl KickWatch {
    /// The rest `second` and `first` run back to as a kick
    /// ([`kicked_from`]): the latest, or the one before a frame the still
    /// track took.
    fn kicked_by(&self, second: Seen, c: &KalmanConfig) -> Option<RestAnchor> {
        std::iter::once(self.anchor)
            .chain(self.before)
            .find(|&a| kicked_from(a, self.first, second, c))
    }
}

/// A pair-then-confirm track starter (one candidate detection, one track).
#[derive(Clone, Copy, Debug, Default)]
struct Starter {
    candidate: Option<Seen>,
    track: Option<Track>,
    /// The candidate is a frame the still track took ([`Self::seed`]), for
    /// the next offer only.
    seeded: bool,
}

impl Starter {
    /// Offers a detection; the tentative track is predicted to `time_s` first.
    fn offer(&mut self, det: Seen, c: &KalmanConfig) {
        if let Some(t) = self.track.as_mut() {
            t.predict(det.time_s, c);
            if t.correct(det, c) {
                return;
            }
            self.track = None;
        }
        let seeded = std::mem::take(&mut self.seeded);
        if let Some(prev) = self.candidate.replace(det) {
            let dt = det.time_s - prev.time_s;
            let slack = 3.0 * prev.sigma_m.max(det.sigma_m);
            let gap = prev.position.distance(det.position);
            if dt > 0.0 && dt <= c.max_pair_gap_s && gap <= c.max_ball_speed_mps * dt + slack {
                let fast = gap > c.fast_pair_speed_mps * dt + slack;
                let hits = CONFIRM_HITS + u32::from(fast);
                let mut track = Track::start(prev, det, hits);
                let still_gate = c.still_speed_mps * dt + slack;
                track.still_pair =
                    gap <= still_gate && still_gate <= c.still_pair_max_speed_mps * dt;
                if seeded && gap <= still_gate {
                    // Two frames of the ball at rest, as the still track has
                    // it: no kick (the noise of a still ball is no challenger).
                    return;
                }
                self.track = Some(track);
                self.candidate = None;
            }
        }
    }

    /// A frame the still track took (it fitted the rest) before one it
    /// refuses may have been a kicked ball's first: with no challenger under
    /// way, it becomes the candidate the refused one pairs with, unless the
    /// two lie as close as a still ball's frames.
    fn seed(&mut self, taken: Option<Seen>) {
        if self.candidate.is_none() && self.track.is_none() && taken.is_some() {
            self.candidate = taken;
            self.seeded = true;
        }
    }

    /// Forgets everything older than the pairing gap.
    fn expire(&mut self, time_s: f64, c: &KalmanConfig) {
        if self
            .candidate
            .is_some_and(|d| time_s - d.time_s > c.max_pair_gap_s)
        {
            self.candidate = None;
        }
        if self
            .track
            .is_some_and(|t| time_s - t.last_update_s > c.max_pair_gap_s)
        {
            self.track = None;
        }
    }

    /// The track if confirmed, or — with `early` — if it is a still pair at
    /// its second detection: it is then confirmed as a ball at rest, its
    /// velocity zero with a still ball's variance (`still_speed_mps`² per
    /// axis). The pair's own velocity is noise there (σ√2/Δt: 0.7 m/s at 8 m
    /// at 5 Hz), which would keep the track from counting as at rest, and so
    /// the kick test from using its rest, on a kick right after.
    fn take_confirmed(&mut self, early: bool, c: &KalmanConfig) -> Option<Track> {
        if let Some(t) = self.track.as_mut()
            && early
            && t.still_pair
            && t.hits == 2
        {
            t.confirm_hits = 2;
            t.x[2] = 0.0;
            t.x[3] = 0.0;
            t.p = per_axis(t.p[(0, 0)], 0.0, c.still_speed_mps.powi(2));
        }
        if self.track.is_some_and(|t| t.confirmed()) {
            self.candidate = None;
            self.track.take()
        } else {
            None
        }
    }
}

/// Does the pair (`first`, `second`) run back through the rest position at a
/// kick time after the last frame that showed the ball there? The pair is
/// faster than a still ball and than four standard deviations of a pair's
/// velocity noise (σ√2/Δt: at 5 Hz 1.4 m/s, at 30 Hz 8.5 m/s, so a slower kick
/// takes the ordinary three frames there) and no faster than a ball, its first
/// detection is more than 3σ from the rest position, its line passes the anchor within three standard
/// deviations of the first detection, of the pair's direction carried back
/// to the anchor and of the anchor itself (√(σ²(1 + 2(d/g)²) + σₐ²), d the
/// distance to the anchor, g the pair's gap), the ball moves away from it, and
/// the kick time (first's time less the distance covered at the pair's speed)
/// lies in [anchor seen − 3σ/speed, first's time].
fn kicked_from(anchor: RestAnchor, first: Seen, second: Seen, c: &KalmanConfig) -> bool {
    let dt = second.time_s - first.time_s;
    if !(dt > 0.0 && dt <= c.max_pair_gap_s) {
        return false;
    }
    let v = (second.position - first.position) * (1.0 / dt);
    let speed = v.norm();
    let sigma = first.sigma_m.max(second.sigma_m);
    let slow = c
        .still_speed_mps
        .max(4.0 * sigma * std::f64::consts::SQRT_2 / dt);
    if speed <= slow || speed > c.max_ball_speed_mps + 3.0 * sigma / dt {
        return false;
    }
    let dir = v * (1.0 / speed);
    let out = first.position - anchor.position;
    if out.norm() <= 3.0 * sigma {
        // The first frame must itself show the ball gone from its rest (else
        // any ghost after a rest frame would pair with it as a "kick").
        return false;
    }
    let along = out.dot(dir);
    let across = (out.x * dir.y - out.y * dir.x).abs();
    let kick_s = first.time_s - along / speed;
    let carried = out.norm() / (speed * dt);
    let across_var = sigma * sigma * (1.0 + 2.0 * carried * carried) + anchor.var_m2;
    along > -sigma
        && across <= 3.0 * across_var.sqrt()
        && kick_s >= anchor.seen_s - 3.0 * sigma / speed
        && kick_s <= first.time_s
}

/// The gated constant-velocity Kalman tracker.
#[derive(Clone, Debug)]
pub struct KalmanTracker {
    config: KalmanConfig,
    main: Option<Track>,
    starter: Starter,
    /// The last detection taken while the ball lay at rest (`kick_from_rest`).
    kick: Option<KickWatch>,
    /// The still track a kick replaced, until a detection fits the kick track:
    /// one that fits the rest instead restores it (the "kick" was noise).
    before_kick: Option<Track>,
    last_position: Point2<World>,
    /// Cycle time at which the last detection was accepted, s.
    last_accept_s: Option<f64>,
    /// The last track that was dropped (timed out), as it was then.
    dropped: Option<Track>,
    clock: CaptureClock,
}

impl KalmanTracker {
    /// Validates the parameters.
    pub fn new(config: KalmanConfig) -> Result<Self, BehaviourError> {
        let c = &config;
        use bounds::ceiling::{
            BALL_DECELERATION_MPS2, BALL_SPEED_MPS, CHI2, FIELD_M, POSITION_SD_M,
        };
        bounds::fields!(c, "tracker.kalman.", positive_at_most(POSITION_SD_M): measurement_std_m)?;
        bounds::fields!(c, "tracker.kalman.", non_negative_at_most(1.0): measurement_std_per_m)?;
        bounds::fields!(c, "tracker.kalman.", positive_at_most(CHI2): gate_chi2, confirm_gate_chi2,
            kick_gate_chi2)?;
        bounds::fields!(c, "tracker.kalman.", positive_at_most(FIELD_M): max_innovation_m)?;
        bounds::fields!(c, "tracker.kalman.", positive_at_most(BALL_SPEED_MPS): max_ball_speed_mps,
            fast_pair_speed_mps, still_pair_max_speed_mps)?;
        bounds::fields!(c, "tracker.kalman.", non_negative_at_most(MAX_PROCESS_NOISE_M2PS3):
            process_noise_m2ps3)?;
        bounds::fields!(c, "tracker.kalman.", non_negative_at_most(BALL_DECELERATION_MPS2):
            rolling_friction_mps2, max_deceleration_mps2)?;
        bounds::fields!(c, "tracker.kalman.", non_negative_at_most(BALL_SPEED_MPS):
            still_speed_mps)?;
        // Below the still speed no pair could be a still pair: that is
        // `reacquire_at_rest = false`, said so, not a speed.
        bounds::require(
            "tracker.kalman.still_pair_max_speed_mps",
            c.still_pair_max_speed_mps,
            c.still_pair_max_speed_mps >= c.still_speed_mps,
            "must be at least still_speed_mps",
        )?;
        bounds::fields!(c, "tracker.kalman.", positive_at_most(MAX_DURATION_S): max_pair_gap_s,
            lost_after_s)?;
        Ok(Self {
            config,
            main: None,
            starter: Starter::default(),
            kick: None,
            before_kick: None,
            last_position: Point2::origin(),
            last_accept_s: None,
            dropped: None,
            clock: CaptureClock::default(),
        })
    }

    /// The parameters.
    #[must_use]
    pub const fn config(&self) -> &KalmanConfig {
        &self.config
    }

    /// Offers `det` to the confirmed track; true when taken. While that track is
    /// of a ball at rest (and `kick_from_rest`), `det` is watched as a possible
    /// kick's first frame, and a poor fit does not update the track.
    /// `last` is the watch the previous detection left.
    fn accept_or_watch(&mut self, det: Seen, last: Option<KickWatch>, c: &KalmanConfig) -> bool {
        let Some(t) = self.main.as_mut() else {
            return false;
        };
        t.predict(det.time_s, c);
        if !(c.kick_from_rest && t.at_rest(c)) {
            return t.correct(det, c);
        }
        let fits = t
            .mahalanobis(det, c)
            .is_some_and(|(d2, ..)| d2 <= c.kick_gate_chi2);
        let anchor = RestAnchor {
            position: t.updated_at,
            var_m2: t.updated_var_m2,
            seen_s: t.last_update_s,
        };
        let taken = fits && t.correct(det, c);
        self.kick = Some(KickWatch {
            anchor,
            before: last
                .filter(|w| c.kick_from_taken_frame && w.taken)
                .map(|w| w.anchor),
            first: det,
            taken,
        });
        taken
    }

    /// Does the last track (held, or dropped) yield to the challenger `det`
    /// just joined, should it be a still pair? Only if no detection supported
    /// that track since the challenger began, it was supported within
    /// `lost_after_s`, and `det` lies beyond `max_innovation_m` of where it
    /// would be now: the ball is gone from there and lies elsewhere.
    fn yields_at_once(&self, det: Seen, c: &KalmanConfig) -> bool {
        let Some(challenger) = self.starter.track else {
            return false;
        };
        self.main.or(self.dropped).is_some_and(|mut last| {
            let unsupported = last.last_update_s < challenger.started_s
                && det.time_s - last.last_update_s <= c.lost_after_s;
            last.predict(det.time_s, c);
            unsupported && last.position().distance(det.position) > c.max_innovation_m
        })
    }

    /// A detection's standard deviation at `position` seen from `observer`
    /// (unknown: at range 0), m.
    fn sigma_m(&self, position: Point2<World>, observer: Option<Point2<World>>) -> f64 {
        let c = &self.config;
        let range = observer.map_or(0.0, |o| o.distance(position));
        let sigma = c.measurement_std_m + c.measurement_std_per_m * range;
        // A non-finite observer is no observer.
        if sigma.is_finite() {
            sigma.min(bounds::ceiling::POSITION_SD_M)
        } else {
            c.measurement_std_m
        }
    }

    /// Feeds one frame at `now_s`, seen from `observer` (the camera's
    /// position, world frame; `None`: unknown, every detection taken at range
    /// 0): the track is updated at the detection's capture time, the estimate
    /// predicted to now.
    pub fn update(
        &mut self,
        now_s: f64,
        detection: Option<BallDetection>,
        observer: Option<Point2<World>>,
    ) -> BallEstimate {
        let c = self.config;
        let frame = self.clock.admit(now_s, detection);
        let frame_s = frame.captured_s;
        let mut accepted = false;
        self.starter.expire(frame_s, &c);
        if let Some(d) = frame.detection {
            let det = Seen {
                time_s: d.captured_s,
                position: d.position,
                sigma_m: self.sigma_m(d.position, observer),
            };
            let watch = self.kick.take();
            if let Some((w, anchor)) = watch.and_then(|w| Some((w, w.kicked_by(det, &c)?))) {
                // A kick from rest: the pair, with the rest as its third point.
                self.before_kick = self.main;
                self.main = Some(Track::kicked(anchor, w.first, det));
                self.starter = Starter::default();
                accepted = true;
            } else {
                accepted = self.accept_or_watch(det, watch, &c);
                if let Some(mut rest) = self.before_kick.take()
                    && !accepted
                {
                    rest.predict(det.time_s, &c);
                    if rest.correct(det, &c) {
                        self.main = Some(rest);
                        accepted = true;
                    }
                }
            }
            if !accepted {
                self.starter.seed(
                    watch
                        .filter(|w| c.kick_from_taken_frame && w.taken)
                        .map(|w| w.first),
                );
                self.starter.offer(det, &c);
                let early = c.reacquire_at_rest && self.yields_at_once(det, &c);
                if let Some(new) = self.starter.take_confirmed(early, &c) {
                    // A confirmed challenger wins over a track it has outlived.
                    let replace = self.main.is_none_or(|m| m.last_update_s <= new.started_s);
                    if replace {
                        self.main = Some(new);
                        accepted = true;
                    }
                }
            }
        }
        // A young track that stops getting detections was most likely a run of
        // ghosts: it coasts only as long as a pairing gap, an established one
        // for the full timeout (both on capture times).
        if self.main.is_some_and(|t| {
            let timeout = if t.hits < ESTABLISHED_HITS {
                c.max_pair_gap_s
            } else {
                c.lost_after_s
            };
            frame_s - t.last_update_s > timeout
        }) {
            self.dropped = self.main.take();
        }
        if accepted {
            self.last_accept_s = Some(now_s);
        }
        let age_s = self.last_accept_s.map_or(0.0, |t0| (now_s - t0).max(0.0));
        match self.main {
            Some(mut t) => {
                // Predicted on a copy: the track itself stays at its last capture.
                t.predict(now_s, &c);
                self.last_position = t.position();
                let pos_var = t.position_var();
                let vel_var = t.p[(2, 2)].max(t.p[(3, 3)]);
                BallEstimate {
                    status: if accepted {
                        TrackStatus::Tracking
                    } else {
                        TrackStatus::Coasting
                    },
                    position: t.position(),
                    position_std_m: Some(pos_var.sqrt()),
                    velocity: Some(VelocityEstimate {
                        velocity_mps: Vector2::new(t.x[2], t.x[3]),
                        std_mps: Some(vel_var.sqrt()),
                    }),
                    age_s,
                    accepted_detection: accepted,
                }
            }
            // A tentative pair is reported with its (unconfirmed) motion, for a
            // keeper that may act on an unconfirmed shot (`tentative_shots`).
            None => match self.starter.track {
                Some(mut t) => {
                    t.predict(now_s, &c);
                    BallEstimate {
                        status: TrackStatus::Tentative,
                        position: t.position(),
                        position_std_m: Some(t.position_var().sqrt()),
                        velocity: Some(VelocityEstimate {
                            velocity_mps: Vector2::new(t.x[2], t.x[3]),
                            std_mps: Some(t.p[(2, 2)].max(t.p[(3, 3)]).sqrt()),
                        }),
                        age_s,
                        accepted_detection: false,
                    }
                }
                None => BallEstimate {
                    status: if self.starter.candidate.is_some() {
                        TrackStatus::Tentative
                    } else {
                        TrackStatus::Lost
                    },
                    position: self.last_position,
                    position_std_m: None,
                    velocity: None,
                    age_s,
                    accepted_detection: false,
                },
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    const REST: Point2<World> = Point2::new(1.0, 2.0);
    /// The camera, 3 m from the rest: the default noise model's σ there is the
    /// 5 cm the tests draw.
    const OBSERVER: Option<Point2<World>> = Some(Point2::new(1.0, -1.0));

    /// A tracker that has watched a still ball for 1 s at 5 Hz (frames 0.1 s old).
    fn warmed(config: KalmanConfig) -> KalmanTracker {
        let mut t = KalmanTracker::new(config).unwrap();
        for k in 1..=5 {
            let now = f64::from(k) * 0.2;
            t.update(now, Some(detection(REST, now - 0.1)), OBSERVER);
        }
        t
    }

    fn detection(position: Point2<World>, captured_s: f64) -> BallDetection {
        BallDetection {
            position,
            velocity_mps: None,
            captured_s,
        }
    }

    /// Of 500 kicks (2–4 m/s, random frame phase, σ = 5 cm noise as the filter
    /// assumes), how many have a velocity by the second and by the third frame
    /// after the kick.
    fn known_by_frame(config: KalmanConfig) -> [usize; 2] {
        let [second, third, _] = kicks_known(config, 0.01..0.2, 2.0..4.0);
        [second, third]
    }

    /// Of 500 kicks at 5 Hz (σ = 5 cm noise as the filter assumes), the first
    /// frame captured `phase_s` after the kick, at `speed_mps` along +x: how
    /// many have a velocity past 1 m/s by the second, third and fourth frame.
    fn kicks_known(
        config: KalmanConfig,
        phase_s: std::ops::Range<f64>,
        speed_mps: std::ops::Range<f64>,
    ) -> [usize; 3] {
        let mut rng = ChaCha8Rng::seed_from_u64(24);
        let noise = Normal::new(0.0, 0.05).unwrap();
        let mut known = [0; 3];
        for _ in 0..500 {
            let mut t = warmed(config);
            let phase = rng.random_range(phase_s.clone());
            let speed = rng.random_range(speed_mps.clone());
            let mut first = None;
            for k in 0..4 {
                let captured = 1.0 + phase + 0.2 * f64::from(k);
                let z = Point2::new(
                    REST.x + speed * (captured - 1.0) + noise.sample(&mut rng),
                    REST.y + noise.sample(&mut rng),
                );
                let e = t.update(captured + 0.1, Some(detection(z, captured)), OBSERVER);
                if first.is_none() && e.velocity.is_some_and(|v| v.velocity_mps.x > 1.0) {
                    first = Some(k);
                }
            }
            for (by, n) in known.iter_mut().enumerate() {
                *n += usize::from(first.is_some_and(|k: u32| k as usize <= by + 1));
            }
        }
        known
    }

    /// Frames at 5 Hz (each 0.1 s old) of a ball lying at `at`, from cycle
    /// `from` on, seen from the default observer; the estimates.
    fn lying(
        t: &mut KalmanTracker,
        at: Point2<World>,
        from: u32,
        frames: u32,
    ) -> Vec<BallEstimate> {
        (from..from + frames)
            .map(|k| {
                let now = f64::from(k) * 0.2;
                t.update(now, Some(detection(at, now - 0.1)), OBSERVER)
            })
            .collect()
    }

    /// Is `e` a confirmed track of a ball lying at `at`?
    fn holds(e: &BallEstimate, at: Point2<World>) -> bool {
        e.status == TrackStatus::Tracking && e.position.distance(at) < 0.05
    }

    #[test]
    fn a_ball_that_reappears_at_rest_elsewhere_is_taken_on_its_second_frame() {
        let next = Point2::new(3.0, 4.0);
        let off = KalmanConfig {
            reacquire_at_rest: false,
            ..KalmanConfig::default()
        };
        // The still ball is picked up and put down 2.8 m away (frames 6-8).
        let on_frames = lying(&mut warmed(KalmanConfig::default()), next, 6, 3);
        let off_frames = lying(&mut warmed(off), next, 6, 3);
        assert!(!holds(&on_frames[0], next), "{:?}", on_frames[0]);
        assert!(holds(&on_frames[1], next), "{:?}", on_frames[1]);
        // Before, the old track held the keeper for the challenger's third frame.
        assert!(
            !holds(&off_frames[1], next) && holds(&off_frames[2], next),
            "{off_frames:?}"
        );
        // So does a track that was dropped: a shot's young track, into the goal
        // (four frames at 4 m/s, then gone: dropped after a pairing gap), the
        // next ball put down 0.4 s after its last frame.
        let mut t = KalmanTracker::new(KalmanConfig::default()).unwrap();
        for k in 1..=4 {
            let now = f64::from(k) * 0.2;
            let z = Point2::new(1.0, 4.0 - 4.0 * (now - 0.1));
            t.update(now, Some(detection(z, now - 0.1)), OBSERVER);
        }
        let e = t.update(1.0, None, OBSERVER);
        assert_eq!(e.status, TrackStatus::Coasting, "{e:?}");
        let frames = lying(&mut t, next, 6, 2);
        assert!(holds(&frames[1], next), "{frames:?}");
    }

    #[test]
    fn a_ball_put_down_far_away_is_taken_at_rest() {
        // A still ball 2 m from the camera for 1 s, then gone; the next one put
        // down 6 m out (σ = 8 cm there), its two frames 0.15 m apart (noise: a
        // pair's velocity of 0.75 m/s), kicked at 4 m/s right after them.
        let camera = Some(Point2::<World>::origin());
        let mut t = KalmanTracker::new(KalmanConfig::default()).unwrap();
        let frame = |t: &mut KalmanTracker, k: u32, at: Point2<World>| {
            let now = f64::from(k) * 0.2;
            t.update(now, Some(detection(at, now - 0.1)), camera)
        };
        for k in 1..=5 {
            frame(&mut t, k, Point2::new(2.0, 0.0));
        }
        frame(&mut t, 6, Point2::new(6.0, 1.0));
        let put = frame(&mut t, 7, Point2::new(6.15, 1.0));
        assert_eq!(put.status, TrackStatus::Tracking, "{put:?}");
        assert!(
            put.velocity.is_some_and(|v| v.velocity_mps.norm() < 0.5),
            "taken as a ball at rest: {put:?}"
        );
        // Kicked at capture time 1.35 s towards −x (frames at 1.5 and 1.7 s): the
        // kick test has the rest (here the moving start's gate took it too).
        frame(&mut t, 8, Point2::new(5.55, 1.0));
        let e = frame(&mut t, 9, Point2::new(4.75, 1.0));
        assert!(
            e.velocity.is_some_and(|v| v.velocity_mps.x < -3.0),
            "the kick known on its second frame: {e:?}"
        );
    }

    /// A ball watched at rest at 30 Hz (frames 0.1 s old) at (2, 0), gone;
    /// then a ball rolling towards −x at 4 m/s from (3, 1) m, seen from the
    /// origin (σ = 5 cm: its 13 cm frame gap is inside the still gate's
    /// 17 cm). The estimates at the rolling ball's first three frames.
    fn rolling_at_30_hz(config: KalmanConfig) -> Vec<BallEstimate> {
        let camera = Some(Point2::<World>::origin());
        let mut t = KalmanTracker::new(config).unwrap();
        let dt = 1.0 / 30.0;
        for k in 1..=30 {
            let now = f64::from(k) * dt;
            t.update(
                now,
                Some(detection(Point2::new(2.0, 0.0), now - 0.1)),
                camera,
            );
        }
        (0..3)
            .map(|k| {
                let captured = 1.1 + f64::from(k) * dt;
                let at = Point2::new(3.0 - 4.0 * (captured - 1.1), 1.0);
                t.update(captured + 0.1, Some(detection(at, captured)), camera)
            })
            .collect()
    }

    #[test]
    fn two_frames_that_cannot_tell_a_rolling_ball_from_a_still_one_are_no_still_pair() {
        let rolling = |e: &BallEstimate| {
            e.status == TrackStatus::Tracking
                && e.velocity
                    .is_some_and(|v| (v.velocity_mps.x + 4.0).abs() < 1.0)
        };
        // Not taken early at rest: confirmed on its third frame, rolling.
        let frames = rolling_at_30_hz(KalmanConfig::default());
        assert!(
            frames[1].position.distance(Point2::new(2.0, 0.0)) < 0.1,
            "{frames:?}"
        );
        assert!(rolling(&frames[2]), "{frames:?}");
        // Without the speed limit on a still pair's gate, the pair is taken
        // as a ball at rest, and its third frame still does not show it moving.
        let frames = rolling_at_30_hz(KalmanConfig {
            still_pair_max_speed_mps: 12.0,
            ..KalmanConfig::default()
        });
        assert!(
            holds(&frames[1], Point2::new(2.0 - 4.0 / 30.0 + 1.0, 1.0)),
            "{frames:?}"
        );
        assert!(!rolling(&frames[2]), "{frames:?}");
    }

    /// A ball passed at 5 m/s along +y from (1, 0) m, slowing at 7 m/s² to
    /// rest at (1, 1.79) m (in 0.71 s), then lying there; frames at 5 Hz (0.1 s
    /// old, the first captured 0.05 s after the pass), seen from the default
    /// observer (σ ≈ 4 cm). The estimates of its first seven frames.
    fn passed_to_rest(config: KalmanConfig) -> Vec<BallEstimate> {
        let (speed, decel) = (5.0, 7.0);
        let mut t = KalmanTracker::new(config).unwrap();
        (0..7)
            .map(|k| {
                let captured = 0.05 + 0.2 * f64::from(k);
                let s = captured.min(speed / decel);
                let at = Point2::new(1.0, speed * s - 0.5 * decel * s * s);
                t.update(captured + 0.1, Some(detection(at, captured)), OBSERVER)
            })
            .collect()
    }

    #[test]
    fn a_ball_that_decelerates_to_rest_is_followed_there() {
        let frames = passed_to_rest(KalmanConfig::default());
        // Confirmed on its third frame and never let go; at rest on the second
        // frame after the stop, where a kick test can use the rest.
        assert!(
            frames[2..]
                .iter()
                .all(|e| e.status == TrackStatus::Tracking),
            "{frames:?}"
        );
        let last = frames[5];
        assert!(
            last.position.distance(Point2::new(1.0, 25.0 / 14.0)) < 0.05
                && last.velocity.is_some_and(|v| v.velocity_mps.norm() < 0.5),
            "{last:?}"
        );
        // Constant velocity alone refuses the fourth frame (behind the
        // prediction, beyond the gate): the track coasts past the ball.
        let frames = passed_to_rest(KalmanConfig {
            max_deceleration_mps2: 0.0,
            ..KalmanConfig::default()
        });
        assert_eq!(frames[3].status, TrackStatus::Coasting, "{frames:?}");
    }

    #[test]
    fn a_still_pair_never_replaces_a_track_early_unless_its_ball_is_gone() {
        // With no track before it (a pair of ghosts at startup): a third frame.
        let mut t = KalmanTracker::new(KalmanConfig::default()).unwrap();
        let frames = lying(&mut t, REST, 1, 3);
        assert!(
            !holds(&frames[1], REST) && holds(&frames[2], REST),
            "{frames:?}"
        );
        // Beside the still ball (0.45 m: refused, but where its own ball may
        // be): the track stays, and takes the ball's next frame.
        let mut t = warmed(KalmanConfig::default());
        let beside = Point2::new(REST.x + 0.45, REST.y);
        let frames = lying(&mut t, beside, 6, 2);
        assert!(
            frames.iter().all(|e| e.position.distance(REST) < 0.05),
            "{frames:?}"
        );
        assert!(holds(&lying(&mut t, REST, 8, 1)[0], REST));
        // A track that is still being seen: a still pair elsewhere, each
        // frame a second detection beside the ball's, never takes over.
        let mut t = warmed(KalmanConfig::default());
        for k in 6..=9 {
            let now = f64::from(k) * 0.2;
            t.update(
                now,
                Some(detection(Point2::new(3.0, 4.0), now - 0.15)),
                OBSERVER,
            );
            let e = t.update(now + 0.01, Some(detection(REST, now - 0.1)), OBSERVER);
            assert!(holds(&e, REST), "{e:?}");
        }
    }

    #[test]
    fn a_kick_whose_first_frame_fits_the_rest_is_known_by_its_third() {
        // Captured a few hundredths of a second after the kick the ball has
        // moved less than the noise, and the still track takes that frame as
        // rest: the kick test then runs back to the rest before it, and a kick
        // too slow for the test pairs that frame with the next. Without
        // `kick_from_taken_frame` (when written) 463 and 228 of 500 by the
        // third frame, with it 498 and 391.
        let on = KalmanConfig {
            kick_from_taken_frame: true,
            ..KalmanConfig::default()
        };
        let fast = kicks_known(on, 0.03..0.08, 2.0..3.0);
        let slow = kicks_known(on, 0.01..0.04, 1.0..1.4);
        assert!(fast[1] >= 490, "{fast:?} of 500 at 2–3 m/s");
        assert!(slow[1] >= 380, "{slow:?} of 500 at 1–1.4 m/s");
        let off = KalmanConfig::default();
        let (fast_off, slow_off) = (
            kicks_known(off, 0.03..0.08, 2.0..3.0),
            kicks_known(off, 0.01..0.04, 1.0..1.4),
        );
        assert!(
            fast_off[1] <= 470 && slow_off[1] <= 240,
            "{fast_off:?} {slow_off:?} without it"
        );
    }

    #[test]
    fn a_kick_from_rest_is_known_on_its_second_or_third_frame() {
        let on = known_by_frame(KalmanConfig::default());
        let off = known_by_frame(KalmanConfig {
            kick_from_rest: false,
            ..KalmanConfig::default()
        });
        // The second frame when the first already shows the ball gone from its
        // rest, mostly the third otherwise ([393, 482] of 500 when written, with the camera 3 m away;
        // [392, 487] with the kick test's rest predicted on and taken as exact).
        assert!(
            on[0] >= 375 && on[1] >= 465,
            "{on:?} of 500 with the kick test"
        );
        // Without it the still track swallows the frames and only sometimes
        // gets past 1 m/s by the second (125 of 500 when written).
        assert!(off[0] <= 150, "{off:?} of 500 without it");
    }

    /// Of 500 balls put down 6 m from the camera (σ = 8 cm there, drawn as
    /// the camera's), seen at rest for `frames` frames at 5 Hz (taken at the
    /// second, `reacquire_at_rest`) and kicked towards −x at 2–4 m/s at a
    /// random phase: how many are known moving (faster than 1 m/s along −x)
    /// by the second frame after the kick, and the RMS error of their
    /// direction then, rad.
    fn kicked_after_put_down(frames: u32) -> (usize, f64) {
        let camera = Some(Point2::<World>::origin());
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let at = Point2::<World>::new(6.0, 1.0);
        let noise = Normal::new(0.0, 0.02 + 0.01 * at.distance(Point2::origin())).unwrap();
        let (mut known, mut sq) = (0, 0.0);
        for _ in 0..500 {
            let mut t = KalmanTracker::new(KalmanConfig::default()).unwrap();
            let frame =
                |t: &mut KalmanTracker, rng: &mut ChaCha8Rng, captured: f64, z: Point2<World>| {
                    let z = Point2::new(z.x + noise.sample(rng), z.y + noise.sample(rng));
                    t.update(captured + 0.1, Some(detection(z, captured)), camera)
                };
            // A ball watched 2 m out for 1 s, then gone (a shot's end).
            for k in 1..=5 {
                frame(
                    &mut t,
                    &mut rng,
                    f64::from(k) * 0.2 - 0.1,
                    Point2::new(2.0, 0.0),
                );
            }
            for k in 0..frames {
                frame(&mut t, &mut rng, 1.1 + 0.2 * f64::from(k), at);
            }
            let last_rest = 1.1 + 0.2 * f64::from(frames - 1);
            let kick = last_rest + rng.random_range(0.01..0.2);
            let speed = rng.random_range(2.0..4.0);
            let mut e = None;
            for k in 1..=2 {
                let captured = last_rest + 0.2 * f64::from(k);
                e = Some(frame(
                    &mut t,
                    &mut rng,
                    captured,
                    Point2::new(at.x - speed * (captured - kick), at.y),
                ));
            }
            if let Some(v) = e
                .and_then(|e| e.velocity)
                .filter(|v| v.velocity_mps.x < -1.0)
            {
                known += 1;
                sq += v.velocity_mps.y.atan2(-v.velocity_mps.x).powi(2);
            }
        }
        (known, (sq / known.max(1) as f64).sqrt())
    }

    #[test]
    fn a_kick_from_a_rest_known_from_few_frames_points_where_the_ball_goes() {
        // The kick test's rest is where the still track's last update left
        // it, not predicted on with that track's velocity (noise at rest),
        // and the pair's line is allowed its variance.
        // When written: RMS 0.137, 0.124, 0.115 rad after 3, 5, 8 frames at
        // rest (303, 260, 292 kicks known), and 0.155, 0.150, 0.138 rad
        // (311, 254, 283 known) before.
        for (frames, most) in [(3, 0.145), (5, 0.14), (8, 0.13)] {
            let (known, rms) = kicked_after_put_down(frames);
            assert!(
                known >= 250,
                "{frames} frames at rest: {known} of 500 known"
            );
            assert!(
                rms < most,
                "{frames} frames at rest: direction RMS {rms:.3} rad"
            );
        }
    }

    #[test]
    fn a_kick_track_takes_its_direction_from_the_rest_position() {
        // 500 kicks along +x (2–4 m/s, random phase, σ = 5 cm): the direction
        // of the velocity when the kick is known on its second frame, against
        // the direction of the two detections alone.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let noise = Normal::new(0.0, 0.05).unwrap();
        let (mut tracked, mut pair, mut n) = (0.0, 0.0, 0);
        for _ in 0..500 {
            let mut t = warmed(KalmanConfig::default());
            let phase = rng.random_range(0.01..0.2);
            let speed = rng.random_range(2.0..4.0);
            let mut seen = Vec::new();
            for k in 0..2 {
                let captured = 1.0 + phase + 0.2 * f64::from(k);
                let z = Point2::new(
                    REST.x + speed * (captured - 1.0) + noise.sample(&mut rng),
                    REST.y + noise.sample(&mut rng),
                );
                seen.push(z);
                let e = t.update(captured + 0.1, Some(detection(z, captured)), OBSERVER);
                if let (1, Some(v)) = (k, e.velocity.filter(|v| v.velocity_mps.x > 1.0)) {
                    let d = seen[1] - seen[0];
                    tracked += v.velocity_mps.y.atan2(v.velocity_mps.x).powi(2);
                    pair += d.y.atan2(d.x).powi(2);
                    n += 1;
                }
            }
        }
        let (tracked, pair) = (
            (tracked / f64::from(n)).sqrt(),
            (pair / f64::from(n)).sqrt(),
        );
        assert!(n >= 300, "{n} kicks known on the second frame");
        assert!(
            tracked < 0.75 * pair,
            "direction error {tracked:.3} rad with the rest, {pair:.3} from the pair"
        );
    }

    #[test]
    fn a_noisy_still_ball_is_not_kicked() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let noise = Normal::new(0.0, 0.05).unwrap();
        let mut moving = 0;
        for config in [
            KalmanConfig::default(),
            KalmanConfig {
                kick_from_taken_frame: true,
                ..KalmanConfig::default()
            },
        ] {
            for _ in 0..100 {
                let mut t = warmed(config);
                for k in 6..=55 {
                    let now = f64::from(k) * 0.2;
                    let z = Point2::new(
                        REST.x + noise.sample(&mut rng),
                        REST.y + noise.sample(&mut rng),
                    );
                    let e = t.update(now, Some(detection(z, now - 0.1)), OBSERVER);
                    moving += usize::from(e.velocity.is_some_and(|v| v.velocity_mps.norm() > 1.0));
                }
            }
        }
        assert_eq!(
            moving, 0,
            "frames believing a still ball moves faster than 1 m/s"
        );
    }

    #[test]
    fn a_ghost_beside_a_still_ball_does_not_move_it() {
        let mut t = warmed(KalmanConfig::default());
        // A ghost 1 m away, then the ball where it lay, twice.
        t.update(1.2, Some(detection(Point2::new(2.0, 2.0), 1.1)), OBSERVER);
        for (now, cap) in [(1.4, 1.3), (1.6, 1.5)] {
            let e = t.update(now, Some(detection(REST, cap)), OBSERVER);
            assert!(e.position.distance(REST) < 0.05, "{e:?}");
            assert!(
                e.velocity.is_some_and(|v| v.velocity_mps.norm() < 0.5),
                "{e:?}"
            );
        }
    }

    /// Of 40 runs × 50 frames at 5 Hz of a still ball `range_m` from the
    /// camera with the camera's noise there (2 cm + 1 cm/m, as the simulator
    /// draws it), how many frames the tracker did not take (a break in the
    /// track: a rejected detection, or a challenger starting over).
    fn refused_frames(config: KalmanConfig, range_m: f64) -> usize {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let noise = Normal::new(0.0, 0.02 + 0.01 * range_m).unwrap();
        let ball = Point2::<World>::new(range_m, 0.0);
        let mut refused = 0;
        for _ in 0..40 {
            let mut t = KalmanTracker::new(config).unwrap();
            for k in 1..=50 {
                let now = f64::from(k) * 0.2;
                let z = Point2::new(
                    ball.x + noise.sample(&mut rng),
                    ball.y + noise.sample(&mut rng),
                );
                let e = t.update(now, Some(detection(z, now - 0.1)), Some(Point2::origin()));
                refused += usize::from(k > 3 && !e.accepted_detection);
            }
        }
        refused
    }

    #[test]
    fn a_far_ball_is_judged_on_its_own_noise() {
        let constant = KalmanConfig {
            measurement_std_m: 0.05,
            measurement_std_per_m: 0.0,
            ..KalmanConfig::default()
        };
        // 8 m out the camera's noise is 10 cm: a filter that assumes 5 cm
        // refuses many of its frames, the range model few (58 against 457 of
        // 1880 when written).
        let (ranged, fixed) = (
            refused_frames(KalmanConfig::default(), 8.0),
            refused_frames(constant, 8.0),
        );
        assert!(
            ranged * 4 < fixed,
            "{ranged} frames refused with the range model, {fixed} at 5 cm"
        );
    }
}

//! The kicker's valve in the loop, over a fake GPIO line that records every
//! level with its wall time: the simulated robot paced in real time (a cycle
//! is a 33 ms frame), a brain that kicks with a 1 s pulse, then a STOP, a
//! starved watchdog, a caught panic, the loop's end — each must close the
//! valve long before the pulse would have ended, and a STOP within one cycle.

mod common;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use blackboard::{GlobalEntry, InProcess, RobotId};
use field::{Goal, Point2, Pose2};
use gpiokicker::{GpioKicker, LineError, ValveLine};
use hardware::{Clock, Timestamp};
use kinematics::Twist;
use messages::{CycleOutput, GameEvent, KickCommand, PoseEstimate, StopCause};
use perception::Referee;
use runtime::backend;
use runtime::config::Config;
use runtime::cycle::{CycleCore, RoleBrain, Sensed};
use runtime::run::{self, Devices, LoopEvent, RunStats};
use simrobot::Script;

/// Every level the fake line was driven to, with the wall time.
#[derive(Clone, Default)]
struct Line(Arc<Mutex<Vec<(Instant, bool)>>>);

impl Line {
    fn levels(&self) -> Vec<(Instant, bool)> {
        self.0.lock().unwrap().clone()
    }
    fn is_open(&self) -> bool {
        self.levels().last().is_some_and(|l| l.1)
    }
    /// When the valve was first opened, and when it was next closed.
    fn pulse(&self) -> Option<(Instant, Option<Instant>)> {
        let l = self.levels();
        let open = l.iter().position(|x| x.1)?;
        Some((l[open].0, l[open + 1..].iter().find(|x| !x.1).map(|x| x.0)))
    }
}

struct FakeLine(Line);

impl ValveLine for FakeLine {
    fn set_open(&mut self, open: bool) -> Result<(), LineError> {
        self.0.0.lock().unwrap().push((Instant::now(), open));
        Ok(())
    }
}

/// What the test brain does after its first kick.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Then {
    /// Goes on as the keeper.
    Play,
    /// Commands a non-finite twist: the base refuses, the watchdog starves.
    Starve,
    /// Panics once.
    Panic,
}

/// The keeper, asking for a kick at its first cycle, then `then`.
struct Kicking {
    core: CycleCore,
    then: Then,
    kicked: bool,
    /// Set when it panics.
    panicked: Arc<AtomicBool>,
}

impl RoleBrain for Kicking {
    fn step(&mut self, sensed: &Sensed) -> CycleOutput {
        let mut out = self.core.step(sensed);
        if !self.kicked {
            out.kick = KickCommand::Kick;
            self.kicked = true;
            return out;
        }
        match self.then {
            Then::Play => {}
            Then::Starve => out.twist = Twist::new(f64::NAN, 0.0),
            Then::Panic if !self.panicked.swap(true, Ordering::SeqCst) => {
                panic!("the test brain panics once");
            }
            Then::Panic => {}
        }
        out
    }
    fn reset(&mut self, now: Timestamp) {
        self.core.reset(now);
    }
    fn pose_estimate(&self) -> Option<PoseEstimate> {
        self.core.pose_estimate()
    }
    fn posed_at_start(&self) -> bool {
        true
    }
    fn team_entry(&self, robot: RobotId, sensed: &Sensed, out: &CycleOutput) -> GlobalEntry {
        self.core.team_entry(robot, sensed, out)
    }
}

/// The simulated referee, with a STOP at `stop_at` of simulated time.
struct StopAt {
    inner: Box<dyn Referee>,
    clock: Arc<dyn Clock>,
    stop_at: Option<Timestamp>,
}

impl Referee for StopAt {
    fn poll(&mut self) -> Option<GameEvent> {
        if let Some(t) = self.stop_at
            && self.clock.now() >= t
        {
            self.stop_at = None;
            return Some(GameEvent::Stop(StopCause::Stop));
        }
        self.inner.poll()
    }
}

fn secs(s: f64) -> Timestamp {
    Timestamp::from_duration(Duration::from_secs_f64(s))
}

/// A ball lying 5 m out, the keeper on its line: the game never ends by itself.
fn placed(c: &Config) -> Script {
    let to_world = c.keeper.field.goal_to_world();
    Script::PlacedBall {
        ball: to_world.point(Point2::<Goal>::new(0.6, 5.0)),
        keeper: to_world.pose(Pose2::<Goal>::from_xy_heading(0.0, 1.0, 0.0)),
    }
}

/// Devices with the valve on `line` (a 1 s pulse), the loop run for
/// `seconds` of real-time-paced simulation; the STOP at `stop_at`. Returns the
/// stats and, for every cycle after the STOP or the brain's panic, whether the
/// valve was open then.
fn play(then: Then, stop_at: Option<f64>, seconds: f64, line: &Line) -> (RunStats, Vec<bool>) {
    let max_time = format!("max_time_s={seconds}");
    let c = common::config(&[
        "sim.pace=real_time",
        "kicker.pulse_ms=1000",
        "pose_source=truth",
        &max_time,
    ]);
    let (_robot, dev, core) = common::sim(&c, placed(&c));
    let l = line.clone();
    let valve = GpioKicker::with_opener(
        c.robot.kicker.gpio(),
        Box::new(move || Ok(Box::new(FakeLine(l.clone())) as Box<dyn ValveLine>)),
    )
    .unwrap();
    let clock = Arc::clone(&dev.clock);
    let mut dev = Devices {
        kicker: Some(Box::new(valve)),
        mouse: None,
        referee: dev.referee.map(|inner| {
            Box::new(StopAt {
                inner,
                clock: Arc::clone(&clock),
                stop_at: stop_at.map(secs),
            }) as Box<dyn Referee>
        }),
        ..dev
    };
    let panicked = Arc::new(AtomicBool::new(false));
    let mut brain = Kicking {
        core,
        then,
        kicked: false,
        panicked: Arc::clone(&panicked),
    };
    let mut after_stop = None::<Vec<bool>>;
    let mut board = InProcess::alone(1);
    let stop = AtomicBool::new(false);
    let stats = run::run(
        &mut dev,
        &mut brain,
        &backend::loop_config(&c),
        None,
        &mut board,
        &stop,
        &mut |e| match e {
            LoopEvent::Game(GameEvent::Stop(_)) => after_stop = Some(Vec::new()),
            LoopEvent::Cycle(_) => {
                if after_stop.is_none() && panicked.load(Ordering::SeqCst) {
                    after_stop = Some(Vec::new());
                }
                if let Some(v) = after_stop.as_mut() {
                    v.push(line.is_open());
                }
            }
            LoopEvent::Game(_) => {}
        },
    )
    .unwrap();
    (stats, after_stop.unwrap_or_default())
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

#[test]
fn a_stop_mid_pulse_closes_the_valve_within_one_cycle() {
    let line = Line::default();
    let (stats, after) = play(Then::Play, Some(0.3), 0.6, &line);
    assert_eq!(stats.kicks, 1, "{stats:?}");
    let (opened, closed) = line.pulse().expect("the valve opened");
    let closed = closed.expect("the valve closed");
    eprintln!(
        "STOP 0.3 s into a 1 s pulse: closed {:.0} ms after it opened; open at the cycles after the STOP: {after:?}",
        ms(closed - opened)
    );
    // The first cycle after the STOP finds the valve closed, and every one after.
    assert!(
        !after.is_empty() && after.iter().all(|open| !open),
        "{after:?}"
    );
    assert!(stats.valve_closes >= 1);
    // Cut at the STOP (0.3 s paced in real time), far from the pulse's 1 s.
    assert!(
        closed - opened < Duration::from_millis(700),
        "{:?}",
        closed - opened
    );
}

#[test]
fn without_a_stop_the_pulse_runs_its_length() {
    // The check above can fail: without the STOP the valve stays open for its
    // 1 s pulse (the loop's end at 1.5 s is after it).
    let line = Line::default();
    let (stats, _) = play(Then::Play, None, 1.5, &line);
    let (opened, closed) = line.pulse().unwrap();
    let held = closed.unwrap() - opened;
    assert!(held >= Duration::from_millis(1000), "{held:?} {stats:?}");
}

#[test]
fn the_watchdog_closes_the_valve_when_it_stops_the_motors() {
    let line = Line::default();
    let (stats, _) = play(Then::Starve, None, 0.8, &line);
    assert_eq!(stats.watchdog_stops, 1, "{stats:?}");
    assert!(stats.valve_closes >= 1);
    let (opened, closed) = line.pulse().unwrap();
    let held = closed.unwrap() - opened;
    eprintln!(
        "watchdog (200 ms): valve closed {:.0} ms after it opened",
        ms(held)
    );
    // The watchdog is due 200 ms after the last valid command (the kick's
    // cycle); the valve closes in that iteration, long before the 1 s pulse
    // or the loop's end at 0.8 s.
    assert!(
        held >= Duration::from_millis(190) && held < Duration::from_millis(500),
        "{held:?}"
    );
}

#[test]
fn a_caught_panic_and_the_loops_end_close_the_valve() {
    let line = Line::default();
    let (stats, after) = play(Then::Panic, None, 0.5, &line);
    assert_eq!(stats.panics, 1, "{stats:?}");
    // The panic comes one frame (33 ms) after the kick; the first cycle after
    // it finds the valve closed. (In wall time the close comes after the
    // panic hook has printed, which with a backtrace takes longer than the
    // pulse: timed from the kick it says nothing.)
    assert!(
        !after.is_empty() && after.iter().all(|open| !open),
        "{after:?}"
    );
    let (_, closed) = line.pulse().unwrap();
    assert!(closed.is_some());
    // And the loop's end: a kick fired just before it is closed when it returns.
    let line = Line::default();
    let (stats, _) = play(Then::Play, None, 0.2, &line);
    assert_eq!(stats.kicks, 1);
    std::thread::sleep(Duration::from_millis(50));
    assert!(!line.is_open(), "{:?}", line.levels());
    let (opened, closed) = line.pulse().unwrap();
    assert!(closed.unwrap() - opened < Duration::from_millis(600));
}

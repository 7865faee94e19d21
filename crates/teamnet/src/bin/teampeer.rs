//! `teampeer`: one robot (or one attacker) on the team network, for the
//! multi-process tests and the latency/loss bench. Talks to the endpoints it
//! is given only (tests give 127.0.0.1).
//!
//! ```text
//! teampeer run     --id N --listen EP [--connect EP]... [--rate-hz 30] [--seconds 3]
//!                  [--key-env VAR | --key-file F] [--team T] [--stale-ms 500]
//! teampeer replay  --listen EP --connect EP... [--seconds 3] [--delay-ms 100]   (no key)
//! teampeer inject  --listen EP --connect EP... [--seconds 2]                    (no key)
//! teampeer bench   [--rate-hz 30] [--seconds 5]
//! ```
//!
//! `run` prints `sent`, one `heard` line per teammate and a `counters` line;
//! `bench` runs two `run` processes on 127.0.0.1 and prints their latency and loss.

use std::collections::BTreeMap;
use std::process::{Command, ExitCode};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use blackboard::{BallBelief, Blackboard, GlobalEntry, RobotId, Role};
use field::Point2;
use hardware::Timestamp;
use teamnet::{TeamKey, TeamSettings, ZenohBoard};
use zenoh::Wait;

type Args = BTreeMap<String, Vec<String>>;

fn parse(args: &[String]) -> Result<Args, String> {
    let mut out = Args::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let k = a
            .strip_prefix("--")
            .ok_or_else(|| format!("unexpected {a:?}"))?;
        let v = it.next().ok_or_else(|| format!("--{k} needs a value"))?;
        out.entry(k.into()).or_default().push(v.clone());
    }
    Ok(out)
}

fn one<T: std::str::FromStr>(a: &Args, k: &str, default: T) -> Result<T, String> {
    match a.get(k).and_then(|v| v.last()) {
        None => Ok(default),
        Some(v) => v.parse().map_err(|_| format!("--{k} {v:?} is not valid")),
    }
}

fn many(a: &Args, k: &str) -> Vec<String> {
    a.get(k).cloned().unwrap_or_default()
}

fn key(a: &Args) -> Result<TeamKey, String> {
    match (a.get("key-file"), a.get("key-env")) {
        (Some(f), _) => TeamKey::from_file(std::path::Path::new(&f[0])),
        (None, Some(v)) => TeamKey::from_env(&v[0]),
        (None, None) => TeamKey::from_env("SOCROB_TEAM_KEY"),
    }
    .map_err(|e| e.to_string())
}

fn settings(a: &Args, robot: RobotId) -> Result<TeamSettings, String> {
    Ok(TeamSettings {
        team: one(a, "team", "socrob".to_string())?,
        robot,
        connect: many(a, "connect"),
        listen: many(a, "listen"),
        multicast_scouting: false,
        stale: Duration::from_millis(one(a, "stale-ms", 500)?),
    })
}

fn seconds(a: &Args, default: f64) -> Result<Duration, String> {
    let s: f64 = one(a, "seconds", default)?;
    Duration::try_from_secs_f64(s)
        .ok()
        .filter(|d| *d <= Duration::from_secs(3600))
        .ok_or_else(|| format!("--seconds {s} must be in [0, 3600]"))
}

/// The `q`-quantile of sorted `v` (nearest rank).
fn quantile(v: &[u64], q: f64) -> u64 {
    if v.is_empty() {
        return 0;
    }
    let i = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[i]
}

#[derive(Default)]
struct Seen {
    latencies_us: Vec<u64>,
    first_seq: u64,
    last_seq: u64,
    last_receipt: Option<Instant>,
}

fn run(a: &Args) -> Result<(), String> {
    let id: RobotId = one(a, "id", 1)?;
    let rate: f64 = one(a, "rate-hz", 30.0)?;
    if !(rate.is_finite() && (0.0..=1000.0).contains(&rate)) {
        return Err(format!("--rate-hz {rate} must be in [0, 1000]"));
    }
    let duration = seconds(a, 3.0)?;
    let seen: Arc<Mutex<BTreeMap<RobotId, Seen>>> = Arc::default();
    let sink = Arc::clone(&seen);
    let mut board = ZenohBoard::open_observed(
        settings(a, id)?,
        key(a)?,
        Some(Box::new(move |acc| {
            let mut m = sink.lock().unwrap_or_else(PoisonError::into_inner);
            let s = m.entry(acc.entry.robot).or_default();
            if s.latencies_us.is_empty() {
                s.first_seq = acc.seq;
            }
            s.last_seq = acc.seq;
            s.latencies_us
                .push(u64::try_from(acc.age_on_arrival.as_micros()).unwrap_or(u64::MAX));
            s.last_receipt = Some(Instant::now());
        })),
    )
    .map_err(|e| e.to_string())?;
    let start = Instant::now();
    let period = (rate > 0.0).then(|| Duration::from_secs_f64(1.0 / rate));
    let mut next_pub = start;
    let mut sent = 0u64;
    let mut last_fresh: BTreeMap<RobotId, Instant> = BTreeMap::new();
    let mut mates = Vec::new();
    while start.elapsed() < duration {
        if let Some(p) = period
            && Instant::now() >= next_pub
        {
            board.publish(GlobalEntry {
                robot: id,
                stamp: Timestamp::from_duration(start.elapsed()),
                pose: None,
                ball: Some(BallBelief {
                    position: Point2::new(f64::from(id), sent as f64 * 1e-3),
                    velocity_mps: None,
                    age_s: 0.0,
                    spread_m: None,
                }),
                role: Role::Defender,
                behaviour: None,
            });
            sent += 1;
            next_pub += p;
        }
        board.teammates(&mut mates);
        let now = Instant::now();
        for m in &mates {
            last_fresh.insert(m.robot, now);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    board.teammates(&mut mates);
    println!("sent robot={id} count={sent}");
    let seen = seen.lock().unwrap_or_else(PoisonError::into_inner);
    for (robot, s) in seen.iter() {
        let mut l = s.latencies_us.clone();
        l.sort_unstable();
        let span = s.last_seq - s.first_seq + 1;
        let fresh_after_ms = match (last_fresh.get(robot), s.last_receipt) {
            (Some(f), Some(r)) => f.saturating_duration_since(r).as_secs_f64() * 1e3,
            _ => -1.0,
        };
        println!(
            "heard robot={robot} accepted={} span={span} span_lost={} latency_median_us={} latency_p99_us={} latency_max_us={} fresh_after_last_receipt_ms={fresh_after_ms:.1} fresh_at_end={}",
            l.len(),
            span.saturating_sub(l.len() as u64),
            quantile(&l, 0.5),
            quantile(&l, 0.99),
            l.last().copied().unwrap_or(0),
            u8::from(mates.iter().any(|m| m.robot == *robot)),
        );
    }
    println!("counters {}", board.counters());
    Ok(())
}

/// A keyless zenoh peer on the given endpoints only.
fn raw_session(a: &Args) -> Result<zenoh::Session, String> {
    let s = settings(a, 0)?;
    s.validate().map_err(|e| e.to_string())?;
    let list = |v: &[String]| format!("{v:?}");
    let mut c = zenoh::Config::default();
    for (k, v) in [
        ("mode", "\"peer\"".to_string()),
        ("connect/endpoints", list(&s.connect)),
        ("listen/endpoints", list(&s.listen)),
        ("scouting/multicast/enabled", "false".into()),
    ] {
        c.insert_json5(k, &v).map_err(|e| e.to_string())?;
    }
    zenoh::open(c).wait().map_err(|e| e.to_string())
}

/// A recorded message: when, on which key, the bytes.
type Captured = (Instant, String, Vec<u8>);

/// Records every team message and sends it again at once and `delay-ms` later.
fn replay(a: &Args) -> Result<(), String> {
    let session = raw_session(a)?;
    let delay = Duration::from_millis(one(a, "delay-ms", 100)?);
    let team: String = one(a, "team", "socrob".to_string())?;
    let captured: Arc<Mutex<Vec<Captured>>> = Arc::default();
    let sink = Arc::clone(&captured);
    let _sub = session
        .declare_subscriber(format!("{team}/robot/*/global"))
        .callback(move |s| {
            sink.lock().unwrap_or_else(PoisonError::into_inner).push((
                Instant::now(),
                s.key_expr().as_str().to_string(),
                s.payload().to_bytes().to_vec(),
            ));
        })
        .wait()
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    let duration = seconds(a, 3.0)?;
    let (mut done, mut resent) = (0usize, 0u64);
    let mut immediate = 0usize;
    while start.elapsed() < duration {
        let batch: Vec<_> = {
            let c = captured.lock().unwrap_or_else(PoisonError::into_inner);
            let now = Instant::now();
            let fresh = c[immediate..].to_vec();
            immediate = c.len();
            let due: Vec<_> = c[done..]
                .iter()
                .take_while(|(t, _, _)| now.duration_since(*t) >= delay)
                .cloned()
                .collect();
            done += due.len();
            fresh.into_iter().chain(due).collect()
        };
        for (_, k, bytes) in batch {
            if session.put(k, bytes).wait().is_ok() {
                resent += 1;
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    println!("replayed count={resent}");
    Ok(())
}

/// Sends garbage, truncated and oversized messages on robot 2's key.
fn inject(a: &Args) -> Result<(), String> {
    let session = raw_session(a)?;
    let team: String = one(a, "team", "socrob".to_string())?;
    let key = format!("{team}/robot/2/global");
    let start = Instant::now();
    let duration = seconds(a, 2.0)?;
    let mut n = 0u64;
    while start.elapsed() < duration {
        for bytes in [
            b"SRTB".to_vec(),
            vec![0xA5; 80],
            vec![0x5A; 4000],
            Vec::new(),
        ] {
            if session.put(key.as_str(), bytes).wait().is_ok() {
                n += 1;
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    println!("injected count={n}");
    Ok(())
}

fn free_port() -> Result<u16, String> {
    loopback::free_port().map_err(|e| format!("no free port on 127.0.0.1: {e}"))
}

/// Two robots on 127.0.0.1 at `rate-hz` for `seconds`; prints their figures.
fn bench(a: &Args) -> Result<(), String> {
    let rate: f64 = one(a, "rate-hz", 30.0)?;
    let secs: f64 = one(a, "seconds", 5.0)?;
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let (p1, p2) = (free_port()?, free_port()?);
    // A throwaway key for this run only.
    let key = format!("bench-{}", teamnet::unix_now_ns());
    let spawn = |id: u8, listen: u16, connect: u16| {
        Command::new(&exe)
            .args([
                "run",
                "--id",
                &id.to_string(),
                "--rate-hz",
                &rate.to_string(),
            ])
            .args(["--seconds", &(secs + 1.0).to_string()])
            .args(["--listen", &format!("tcp/127.0.0.1:{listen}")])
            .args(["--connect", &format!("tcp/127.0.0.1:{connect}")])
            .env("SOCROB_TEAM_KEY", &key)
            .output()
    };
    let (r1, r2) = std::thread::scope(|s| {
        let h = s.spawn(|| spawn(2, p2, p1));
        let r1 = spawn(1, p1, p2);
        (r1, h.join())
    });
    let r2 = r2.map_err(|_| "bench thread panicked".to_string())?;
    println!("teampeer bench: 2 processes on 127.0.0.1, {rate} Hz, {secs} s (+1 s start-up)");
    for r in [r1, r2] {
        let o = r.map_err(|e| e.to_string())?;
        print!("{}", String::from_utf8_lossy(&o.stdout));
        if !o.status.success() {
            return Err(String::from_utf8_lossy(&o.stderr).into_owned());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let result = match argv.split_first() {
        Some((cmd, rest)) => parse(rest).and_then(|a| match cmd.as_str() {
            "run" => run(&a),
            "replay" => replay(&a),
            "inject" => inject(&a),
            "bench" => bench(&a),
            other => Err(format!("unknown command {other:?}")),
        }),
        None => Err("usage: teampeer run|replay|inject|bench [--option value]...".into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("teampeer: {e}");
            ExitCode::FAILURE
        }
    }
}

//! What `--view` costs the control loop, with no viewer, a stalled one and a
//! slow one, against no telemetry at all. Per case and repeat: the simulated
//! game of 100 shots at full speed; measured are the wall time of the loop's
//! telemetry call per cycle (the call is timed the same way when it does
//! nothing) and the loop's wall time per cycle. Cases are interleaved, five
//! repeats; the figures are medians over the repeats. Then the hand-off alone
//! under the worst contention: a consumer taking the slot in a tight loop.
//!
//! `cargo bench -p runtime --bench view_cost`

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use blackboard::InProcess;
use runtime::backend;
use runtime::config::Config;
use runtime::recording::Scene;
use runtime::run::{self, LoopEvent, median_ns};
use runtime::view::{Publisher, ViewStats};
use simrobot::Script;
use telemetry::{Latest, Offer};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Case {
    NoView,
    NoViewer,
    StalledViewer,
    SlowViewer,
}

struct Sample {
    call_ns: u64,
    p99_call_ns: u64,
    loop_ns_per_cycle: f64,
    view: Option<ViewStats>,
}

fn game(c: &Config, dest: Option<SocketAddr>) -> Sample {
    let (_robot, mut dev, mut core) =
        backend::simulated_game(c, Script::Shots(c.robot.shots.shots().unwrap())).unwrap();
    let mut view =
        dest.map(|d| Publisher::start(d, Scene::new(core.keeper_config()).unwrap()).unwrap());
    let mut calls = Vec::with_capacity(8000);
    let stop = AtomicBool::new(false);
    let started = Instant::now();
    let stats = run::run(
        &mut dev,
        &mut core,
        &backend::loop_config(c),
        None,
        &mut InProcess::alone(1),
        &stop,
        &mut |e| {
            let t = Instant::now();
            if let (LoopEvent::Cycle(c), Some(v)) = (e, view.as_mut()) {
                std::hint::black_box(v.offer(&c, None));
            }
            calls.push(u64::try_from(t.elapsed().as_nanos()).unwrap_or(u64::MAX));
        },
    )
    .unwrap();
    let wall = started.elapsed();
    calls.sort_unstable();
    Sample {
        call_ns: median_ns(&calls).unwrap_or(0),
        p99_call_ns: calls[calls.len() * 99 / 100],
        loop_ns_per_cycle: wall.as_nanos() as f64 / stats.cycles as f64,
        view: view.map(Publisher::finish),
    }
}

fn median_f(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let c = Config::load(None, &["shots.limit=100".to_string()]).unwrap();
    viewers(&c);
    hand_off();
}

/// The loop's cost with no view and with a view to an absent, a stalled and a
/// slow viewer.
fn viewers(c: &Config) {
    // No viewer: a port that was just free (sends are refused on loopback).
    let absent = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap();
    // Stalled: bound, never read (the kernel drops what overflows its buffer).
    let stalled = UdpSocket::bind("127.0.0.1:0").unwrap();
    // Slow: reads one datagram every 50 ms.
    let slow = UdpSocket::bind("127.0.0.1:0").unwrap();
    let slow_addr = slow.local_addr().unwrap();
    std::thread::spawn(move || {
        let mut buf = vec![0u8; 65536];
        loop {
            let _ = slow.recv(&mut buf);
            std::thread::sleep(Duration::from_millis(50));
        }
    });
    let cases = [
        (Case::NoView, None),
        (Case::NoViewer, Some(absent)),
        (Case::StalledViewer, Some(stalled.local_addr().unwrap())),
        (Case::SlowViewer, Some(slow_addr)),
    ];
    let mut samples: Vec<Vec<Sample>> = cases.iter().map(|_| Vec::new()).collect();
    let _ = game(c, None); // warm-up
    for _ in 0..5 {
        for (i, (_, dest)) in cases.iter().enumerate() {
            samples[i].push(game(c, *dest));
        }
    }
    let base = {
        let mut v: Vec<f64> = samples[0].iter().map(|s| s.loop_ns_per_cycle).collect();
        median_f(&mut v)
    };
    println!("loop over 100 simulated shots at full speed, 5 interleaved repeats, medians:");
    for ((case, _), s) in cases.iter().zip(&samples) {
        let mut call: Vec<f64> = s.iter().map(|x| x.call_ns as f64).collect();
        let mut p99: Vec<f64> = s.iter().map(|x| x.p99_call_ns as f64).collect();
        let mut per: Vec<f64> = s.iter().map(|x| x.loop_ns_per_cycle).collect();
        let per = median_f(&mut per);
        let v = s.last().and_then(|x| x.view);
        println!(
            "  {case:?}: telemetry call median {:.0} ns (p99 {:.0} ns); loop {:.2} us per cycle = {:.3} x no view{}",
            median_f(&mut call),
            median_f(&mut p99),
            per / 1e3,
            per / base,
            v.map_or_else(String::new, |v| format!(
                "; last run: {} offered, {} sent, {} refused, {} replaced, {} busy",
                v.offered, v.sent, v.send_failures, v.replaced, v.busy
            )),
        );
    }
}

/// The hand-off alone, with a consumer taking the slot as fast as it can; one
/// offer every 2 us once the consumer runs.
fn hand_off() {
    let slot = Arc::new(Latest::new(vec![0u8; 400]));
    let done = Arc::new(AtomicBool::new(false));
    let running = Arc::new(AtomicBool::new(false));
    let consumer = {
        let (slot, done, running) = (Arc::clone(&slot), Arc::clone(&done), Arc::clone(&running));
        std::thread::spawn(move || {
            let mut out = Vec::new();
            let mut taken = 0u64;
            running.store(true, Ordering::Relaxed);
            while !done.load(Ordering::Relaxed) {
                taken += u64::from(slot.take(&mut out));
            }
            taken
        })
    };
    while !running.load(Ordering::Relaxed) {
        std::hint::spin_loop();
    }
    let value = vec![7u8; 400];
    let mut ns = Vec::with_capacity(200_000);
    let mut busy = 0;
    for _ in 0..200_000 {
        let t = Instant::now();
        busy += u64::from(slot.offer(&value) == Offer::Busy);
        ns.push(u64::try_from(t.elapsed().as_nanos()).unwrap_or(u64::MAX));
        while t.elapsed() < Duration::from_micros(2) {
            std::hint::spin_loop();
        }
    }
    done.store(true, Ordering::Relaxed);
    let taken = consumer.join().unwrap();
    ns.sort_unstable();
    println!(
        "hand-off alone, 400-byte value, consumer spinning on the slot: offer median {} ns, p99 {} ns, max {} ns; {busy} of 200000 dropped as busy, {taken} taken",
        median_ns(&ns).unwrap_or(0),
        ns[ns.len() * 99 / 100],
        ns[ns.len() - 1],
    );
}

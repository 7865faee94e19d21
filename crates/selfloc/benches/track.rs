//! The tracker per frame (image stages — polar segmentation, posts, feet, line
//! points — plus prediction and correction, and the single-frame check every
//! `check_every_frames`) on a rendered 640 × 480 driven path with robots crossing,
//! run forwards and back so the track never jumps when the bench wraps around.
//! Criterion gives the mean per frame; the per-frame median and p95 over three
//! passes are printed after it.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use field::Field;
use messages::PoseTrackStatus;
use omnirender::{CameraModel, Renderer, SequenceSpec, render_sequence, sequence};
use omnivision::RgbView;
use selfloc::{OdometryStep, PoseTrackerConfig, Tracker};

fn bench(c: &mut Criterion) {
    let camera = CameraModel::default_2002();
    let field = Field::default();
    let path = sequence(
        &field,
        &SequenceSpec {
            seed: 5,
            duration_s: 3.0,
            max_occluders: 3,
            kidnap_m: 0.0,
            ..SequenceSpec::default()
        },
    );
    let renderer = Renderer::new(camera);
    let lighting = common::dim_lighting();
    let images = render_sequence(&renderer, field, &path, &lighting, 0);
    let mut frames: Vec<_> = path
        .iter()
        .zip(images)
        .map(|(f, img)| (f.odometry, img.expect("bench scene renders")))
        .collect();
    let back: Vec<_> = frames.iter().rev().cloned().collect();
    frames.extend(back);
    let steps: Vec<OdometryStep> = (0..frames.len())
        .map(|i| {
            let prev = &frames[(i + frames.len() - 1) % frames.len()].0;
            OdometryStep::between(*prev, frames[i].0, true)
        })
        .collect();
    let localizer = common::localizer(&camera, field);
    let mut single = localizer.clone();
    let mut tracker = Tracker::new(localizer, PoseTrackerConfig::default()).expect("valid config");
    let dt = 1.0 / 30.0;
    for _ in 0..2 {
        tracker.track(RgbView::from(&frames[0].1), None, dt);
    }
    let mut i = 0;
    c.bench_function("track/frame_640x480_driven_path", |b| {
        b.iter(|| {
            i = (i + 1) % frames.len();
            tracker.track(RgbView::from(&frames[i].1), Some(steps[i]), dt)
        })
    });
    let mut times = Vec::with_capacity(3 * frames.len());
    let mut checked = Vec::with_capacity(frames.len());
    let mut lost = 0;
    for _ in 0..3 {
        for _ in 0..frames.len() {
            i = (i + 1) % frames.len();
            let started = Instant::now();
            let e = tracker.track(RgbView::from(&frames[i].1), Some(steps[i]), dt);
            let us = started.elapsed().as_secs_f64() * 1e6;
            times.push(us);
            if e.localizer_ran {
                checked.push(us);
            }
            lost += usize::from(e.status != PoseTrackStatus::Tracking);
        }
    }
    // The single-frame localizer on the same frames in the same run, for the ratio.
    let mut single_times = Vec::with_capacity(times.len());
    for _ in 0..3 {
        for (_, img) in &frames {
            let started = Instant::now();
            let _ = std::hint::black_box(single.localize(RgbView::from(img), None));
            single_times.push(started.elapsed().as_secs_f64() * 1e6);
        }
    }
    let quantiles = |mut v: Vec<f64>| {
        if v.is_empty() {
            return (f64::NAN, f64::NAN, f64::NAN);
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((q * v.len() as f64) as usize).min(v.len() - 1)];
        (at(0.5), at(0.95), at(1.0))
    };
    let (n, (med, p95, max)) = (times.len(), quantiles(times));
    let (smed, sp95, _) = quantiles(single_times);
    let checks = checked.len();
    let (cmed, cp95, _) = quantiles(checked);
    println!(
        "track per frame over {n} frames: median {med:.0} µs, p95 {p95:.0} µs, max {max:.0} µs; frames not tracked {lost}"
    );
    println!(
        "of which {checks} frames with the single-frame check: median {cmed:.0} µs, p95 {cp95:.0} µs"
    );
    println!(
        "single-frame localize on the same frames: median {smed:.0} µs, p95 {sp95:.0} µs; tracker / localizer medians {:.2}",
        med / smed
    );
}

// criterion's macros generate undocumented items.
#[allow(missing_docs)]
mod harness {
    use super::{bench, criterion_group};
    criterion_group!(benches, bench);
}
criterion_main!(harness::benches);

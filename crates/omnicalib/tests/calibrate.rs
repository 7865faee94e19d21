//! The calibration on rendered frames: a camera whose stated calibration is
//! off (centre 3–6 px, table 3–7 % too long) under another carpet and goal
//! shade and light, three frames at the marked spots placed ±5 cm / ±5° off.

use field::{Field, Point2, Pose2, World};
use image::RgbImage;
use omnicalib::poses::marked_spots;
use omnicalib::{CalibrateError, Shot, calibrate, fit_geometry};
use omnirender::{
    CameraModel, Lighting, MirrorProfile, Miscalibration, Palette, Renderer, Scene, Surface,
};
use omnivision::{
    Calibration, CameraCalibration, ColourClass, ColourTable, ColourThresholds, ImagePoint,
    ImageSize, SizeMismatch,
};

/// How each frame's robot stands off its spot: (x m, y m, heading °).
const PLACING: [(f64, f64, f64); 5] = [
    (0.04, -0.03, 4.0),
    (-0.05, 0.02, -5.0),
    (0.03, 0.05, 3.0),
    (-0.02, -0.04, -4.0),
    (0.05, 0.01, 5.0),
];

const ERROR: Miscalibration = Miscalibration {
    centre_offset_px: [4.2, -2.9],
    table_scale: 1.06,
};

/// A venue's shades: a bluish carpet, a darker blue goal, under a dim light.
const SHADES: Palette = Palette {
    carpet: [40, 120, 88],
    blue: [30, 50, 140],
    ..Palette::NOMINAL
};

struct Frames {
    truth: Calibration,
    stated: Calibration,
    images: Vec<RgbImage>,
    truths: Vec<Pose2<World>>,
    spots: Vec<(Pose2<World>, Point2<World>)>,
}

fn lighting(gain: f64, k: usize) -> Lighting {
    Lighting {
        gain,
        tint: [1.0 + 0.03 * k as f64, 1.0, 1.0 - 0.02 * k as f64],
        vignetting: 0.1 * k as f64,
        blur_sigma_px: 0.5,
        noise_sigma: 3.0,
    }
}

fn render(profile: MirrorProfile, palette: Palette, gain: f64, count: usize) -> Frames {
    let field = Field::default();
    let camera = CameraModel::with_profile(profile).with_centre_moved(ERROR.centre_offset_px);
    let renderer = Renderer::with_palette(camera, palette);
    let mut out = Frames {
        truth: camera.calibration().unwrap(),
        stated: camera.stated_calibration(&ERROR).unwrap(),
        images: vec![],
        truths: vec![],
        spots: vec![],
    };
    for (k, spot) in marked_spots(&field).iter().take(count).enumerate() {
        let (dx, dy, dh) = PLACING[k];
        let p = spot.pose;
        let truth = Pose2::from_xy_heading(
            p.position.x + dx,
            p.position.y + dy,
            p.heading() + dh.to_radians(),
        );
        let ball = Point2::new(spot.ball.x - dy, spot.ball.y + dx);
        let scene = Scene {
            field,
            robot: truth,
            obstacles: vec![],
            ball: Some(ball),
        };
        out.images.push(
            renderer
                .render(&scene, &lighting(gain, k), k as u64)
                .unwrap(),
        );
        out.truths.push(truth);
        out.spots.push((p, spot.ball));
    }
    out
}

fn shots<'a>(f: &'a Frames, names: &'a [String]) -> Vec<Shot<'a>> {
    f.images
        .iter()
        .zip(&f.spots)
        .zip(names)
        .map(|((img, (pose, ball)), name)| Shot {
            file: name,
            frame: img.into(),
            placed: *pose,
            ball: Some(*ball),
        })
        .collect()
}

fn names(n: usize) -> Vec<String> {
    (0..n).map(|k| format!("spot_{k}.png")).collect()
}

/// Largest relative floor-distance error over the pixels that see 0.3–4 m.
fn distance_error(fit: &Calibration, truth: &Calibration) -> f64 {
    let mut worst: f64 = 0.0;
    for v in (0..480).step_by(3) {
        for u in (0..640).step_by(3) {
            let p = ImagePoint {
                u: f64::from(u),
                v: f64::from(v),
            };
            let Some(d) = truth.pixel_to_floor(p).map(|q| q.coords().norm()) else {
                continue;
            };
            if (0.3..=4.0).contains(&d) {
                let got = fit
                    .distance_at_radius(fit.pixel_polar(p).0)
                    .unwrap_or(f64::INFINITY);
                worst = worst.max((got / d - 1.0).abs());
            }
        }
    }
    worst
}

#[test]
fn three_frames_recover_the_centre_and_the_floor_distances_on_both_mirrors() {
    for profile in [
        MirrorProfile::Exponential { scale_m: 1.8 },
        MirrorProfile::Rational {
            half_distance_m: 1.5,
        },
    ] {
        let frames = render(profile, SHADES, 0.6, 3);
        let names = names(3);
        let start = CameraCalibration {
            geometry: frames.stated.clone(),
            colours: None,
        };
        let (g, camera, _) = calibrate(
            &shots(&frames, &names),
            &start,
            &Field::default(),
            &mut |_| {},
        )
        .unwrap();
        let (c, t) = (g.calibration.centre(), frames.truth.centre());
        let centre = (c.u - t.u).hypot(c.v - t.v);
        let distance = distance_error(&g.calibration, &frames.truth);
        let before = distance_error(&frames.stated, &frames.truth);
        eprintln!(
            "{profile:?}: centre {centre:.3} px off, distances within {:.2} % (start {:.1} %)",
            100.0 * distance,
            100.0 * before
        );
        assert!(centre < 0.5, "centre {centre} px off");
        assert!(distance < 0.02, "distances {distance}");
        assert!(before > 0.05, "the start was off");
        assert!(g.mirrored.0, "mirrored as rendered");
        // The own body's edge as rendered (a body measured too large hides
        // the floor next to the robot from the localizer: the goal line's
        // foot when it stands on it).
        let body = g.calibration.body_radius_px() - frames.truth.body_radius_px();
        assert!(body.abs() < 0.5, "body radius {body:+.2} px off");
        // And the rim, where the image halves its light (the outermost lit
        // pixel alone lay 0.35 px inside here): a rim inside loses the vision,
        // which classifies the pixels whose centre lies within it, the
        // mirror's last ring, where the far goal is a sliver.
        let rim = g.calibration.rim_radius_px() - frames.truth.rim_radius_px();
        assert!((-0.05..0.35).contains(&rim), "rim radius {rim:+.2} px off");
        // Every pixel the mirror lights is in the fitted annulus, whose
        // centre is the optical centre as fitted, a few hundredths of a pixel
        // off (with the rim's own radius about it, the rational mirror's
        // far side lost 2 of the rim's pixels here).
        let (w, h) = (frames.truth.width_px(), frames.truth.height_px());
        let lost = (0..h)
            .flat_map(|v| (0..w).map(move |u| (u, v)))
            .filter(|&(u, v)| {
                let t = frames.truth.centre();
                let rho = (f64::from(u) - t.u).hypot(f64::from(v) - t.v);
                rho > frames.truth.rim_radius_px() - 2.0
                    && frames.truth.pixel_in_annulus(u, v)
                    && !g.calibration.pixel_in_annulus(u, v)
            })
            .count();
        assert_eq!(lost, 0, "{profile:?}: lit pixels beyond the fitted rim");
        for (f, truth) in g.frames.iter().zip(&frames.truths) {
            assert!(f.pose.position.distance(truth.position) < 0.02, "{f:?}");
        }
        // What is written reads back.
        let text = camera.to_toml_string().unwrap();
        assert_eq!(CameraCalibration::from_toml_str(&text).unwrap(), camera);
    }
}

/// The classes scored: carpet, lines, the own goal, the ball.
const SCORED: [ColourClass; 4] = [
    ColourClass::Green,
    ColourClass::White,
    ColourClass::Blue,
    ColourClass::Orange,
];

/// Per scored class, the share of its pixels (by the renderer) that `table`
/// gives it (recall) and the share of the pixels `table` gives it that are it
/// (precision; every pixel of the annulus counts, the grey floor too).
fn scores(frames: &[(RgbImage, Vec<Surface>)], table: &ColourTable) -> [[f64; 2]; 4] {
    let (mut both, mut truth, mut given) = ([0u64; 4], [0u64; 4], [0u64; 4]);
    for (img, surfaces) in frames {
        for (p, s) in img.pixels().zip(surfaces) {
            if matches!(
                s,
                Surface::OwnBody | Surface::OutsideMirror | Surface::Kicker
            ) {
                continue;
            }
            let got = table.class(p.0[0], p.0[1], p.0[2]);
            for (k, c) in SCORED.iter().enumerate() {
                truth[k] += u64::from(s.class() == *c);
                given[k] += u64::from(got == *c);
                both[k] += u64::from(s.class() == *c && got == *c);
            }
        }
    }
    std::array::from_fn(|k| {
        [
            both[k] as f64 / truth[k].max(1) as f64,
            both[k] as f64 / given[k].max(1) as f64,
        ]
    })
}

/// Fresh scenes (not the calibration's) with a ball, rendered in `palette`.
fn held_out(palette: Palette, gain: f64) -> Vec<(RgbImage, Vec<Surface>)> {
    let camera = CameraModel::default_2002();
    let renderer = Renderer::with_palette(camera, palette);
    [
        (-3.8, 0.4, 2.8, (-3.0, 0.9)),
        (-4.0, -1.2, 0.3, (-3.2, -0.7)),
        (-2.6, 1.6, -2.2, (-3.4, 0.8)),
    ]
    .iter()
    .enumerate()
    .map(|(k, &(x, y, h, (bx, by)))| {
        let scene = Scene {
            field: Field::default(),
            robot: Pose2::from_xy_heading(x, y, h),
            obstacles: vec![Point2::new(x + 1.0, y - 0.6)],
            ball: Some(Point2::new(bx, by)),
        };
        let light = lighting(gain, (k + 1) % 3);
        (
            renderer.render(&scene, &light, 9 + k as u64).unwrap(),
            renderer.surfaces(&scene).unwrap(),
        )
    })
    .collect()
}

/// The fitted colours of a venue in `palette` under `gain`, from three spots
/// on the default mirror.
fn venue_colours(palette: Palette, gain: f64) -> (ColourThresholds, omnicalib::ColourFit) {
    let frames = render(
        MirrorProfile::Exponential { scale_m: 1.8 },
        palette,
        gain,
        3,
    );
    let names = names(3);
    let start = CameraCalibration {
        geometry: frames.stated.clone(),
        colours: None,
    };
    let (_, camera, fit) = calibrate(
        &shots(&frames, &names),
        &start,
        &Field::default(),
        &mut |_| {},
    )
    .unwrap();
    (camera.colours.unwrap(), fit)
}

#[test]
fn fitted_colours_classify_a_venue_as_well_as_the_fixed_thresholds_classify_nominal_frames() {
    let (colours, fit) = venue_colours(SHADES, 0.55);
    let fitted = ColourTable::new(colours).unwrap();
    let fixed = ColourTable::new(ColourThresholds::default()).unwrap();
    let at_venue = scores(&held_out(SHADES, 0.55), &fitted);
    let fixed_at_venue = scores(&held_out(SHADES, 0.55), &fixed);
    let nominal = scores(&held_out(Palette::NOMINAL, 1.0), &fixed);
    eprintln!(
        "recall, precision: fitted at the venue {at_venue:.4?}, fixed at the venue {fixed_at_venue:.4?}, fixed on nominal frames {nominal:.4?}; {fit:?}"
    );
    // Recall within half a point; precision within a tenth (a tinted grey
    // given the ball's colour costs it a fifth of a point here: the ball is
    // small).
    for k in 0..4 {
        for (m, (what, slack)) in [("recall", 0.005), ("precision", 0.001)].iter().enumerate() {
            assert!(
                at_venue[k][m] >= nominal[k][m] - slack,
                "{:?} {what}: {} vs {}",
                SCORED[k],
                at_venue[k][m],
                nominal[k][m]
            );
        }
    }
    // The fixed thresholds lose the dim lines: the fit is what finds them.
    assert!(
        fixed_at_venue[1][0] < at_venue[1][0] - 0.2,
        "{fixed_at_venue:?}"
    );
}

#[test]
fn bad_input_gets_a_named_error() {
    let frames = render(
        MirrorProfile::Exponential { scale_m: 1.8 },
        Palette::NOMINAL,
        1.0,
        3,
    );
    let names = names(3);
    let field = Field::default();
    let good = shots(&frames, &names);
    let fit = |s: &[Shot<'_>]| fit_geometry(s, &frames.stated, &field, &mut |_| {});
    assert!(matches!(
        fit(&good[..2]),
        Err(CalibrateError::TooFewFrames { found: 2 })
    ));
    let mut off = good.clone();
    off[1].placed = Pose2::from_xy_heading(7.5, 0.0, 0.0);
    assert!(
        matches!(fit(&off), Err(CalibrateError::PoseOffField { .. })),
        "{:?}",
        fit(&off).err()
    );
    // The second frame was taken at another spot than POSES.csv says.
    let mut elsewhere = good.clone();
    elsewhere[1].placed = Pose2::from_xy_heading(-2.5, 0.8, 2.0);
    let e = fit(&elsewhere).unwrap_err();
    assert!(
        matches!(&e, CalibrateError::ModelDoesNotFit { file, .. } if file == "spot_1.png"),
        "{e}"
    );
    let small = RgbImage::new(320, 240);
    let mut wrong_size = good.clone();
    wrong_size[0].frame = (&small).into();
    assert!(
        matches!(
            fit(&wrong_size),
            Err(CalibrateError::WrongSize {
                size: SizeMismatch {
                    got: ImageSize {
                        width: 320,
                        height: 240
                    },
                    ..
                },
                ..
            })
        ),
        "{:?}",
        fit(&wrong_size).err()
    );
    let many: Vec<Shot<'_>> = good.iter().cycle().take(21).copied().collect();
    assert!(matches!(
        fit(&many),
        Err(CalibrateError::TooFewFrames { found: 21 })
    ));
    let blank = RgbImage::new(640, 480);
    let mut dark = good.clone();
    dark[2].frame = (&blank).into();
    let e = fit(&dark).unwrap_err();
    assert!(
        matches!(&e, CalibrateError::ModelDoesNotFit { file, .. } if file == "spot_2.png"),
        "{e}"
    );
}

/// Pixels of the surfaces other than the yellow goal that `table` gives the
/// yellow goal's class, and the yellow goal's own pixels it gives it.
fn yellow_given(frames: &[(RgbImage, Vec<Surface>)], table: &ColourTable) -> (u64, u64) {
    let (mut wrong, mut right) = (0, 0);
    for (img, surfaces) in frames {
        for (p, s) in img.pixels().zip(surfaces) {
            if table.class(p.0[0], p.0[1], p.0[2]) == ColourClass::Yellow {
                if *s == Surface::YellowGoal {
                    right += 1;
                } else if !matches!(s, Surface::OwnBody | Surface::OutsideMirror) {
                    wrong += 1;
                }
            }
        }
    }
    (wrong, right)
}

#[test]
fn the_balls_rim_on_a_yellowish_carpet_is_no_yellow_goal() {
    // A venue's yellowish-green carpet: blurred into the orange ball, its
    // edge takes the yellow goal's hue at the carpet's brightness.
    let venue = Palette {
        carpet: [53, 103, 26],
        yellow: [228, 182, 17],
        ..Palette::NOMINAL
    };
    let (fitted, _) = venue_colours(venue, 1.2);
    let models = fitted.fitted.expect("calibrate fits colour models");
    // From three spots the far goal is a sliver at the rim: no model of its own.
    assert!(!models.has(ColourClass::Yellow) && models.has(ColourClass::Orange));
    let held = held_out(venue, 1.2);
    let (wrong, right) = yellow_given(&held, &ColourTable::new(fitted).unwrap());
    let thresholds_only = ColourThresholds {
        fitted: None,
        ..fitted
    };
    let (wrong_t, right_t) = yellow_given(&held, &ColourTable::new(thresholds_only).unwrap());
    eprintln!(
        "not the yellow goal given yellow: {wrong} (thresholds alone {wrong_t}); the goal's: {right} ({right_t})"
    );
    assert!(wrong_t >= 50, "{wrong_t}: the case does not arise");
    assert!(4 * wrong <= wrong_t, "{wrong} vs {wrong_t}");
    // The price: the goal's own pixels blended with the carpet at the rim
    // look the same (228 of the thresholds' 283 stay the goal's here); the
    // thresholds' class without a model of its own is not swallowed by the
    // blends (without `KEPT_COST` a few per cent would stay).
    assert!(4 * right >= 3 * right_t, "{right} vs {right_t}");
}

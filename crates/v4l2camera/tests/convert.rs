//! Conversion of camera buffers to RGB.

use std::path::Path;

use image::{ImageEncoder, Rgb, RgbImage};
use v4l2camera::convert::{ConvertError, mjpeg_to_rgb, yuyv_to_rgb};

fn close(a: Rgb<u8>, b: [u8; 3], tol: u8) -> bool {
    a.0.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tol)
}

#[test]
fn committed_yuyv_sample_gives_black_white_red_green() {
    // testdata/camera/yuyv_4x2.bin: four YUYV pairs (BT.601 limited range) of
    // black, white, red and green.
    let data = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/camera/yuyv_4x2.bin"),
    )
    .unwrap();
    let mut out = RgbImage::new(0, 0);
    yuyv_to_rgb(&data, 4, 2, &mut out).unwrap();
    assert_eq!(out.dimensions(), (4, 2));
    let want = [[0, 0, 0], [255, 255, 255], [255, 0, 0], [0, 255, 0]];
    for (i, w) in want.iter().enumerate() {
        // Pair i covers pixels 2i and 2i+1 of the row-major 4x2 frame.
        for p in [2 * i, 2 * i + 1] {
            let px = *out.get_pixel((p % 4) as u32, (p / 4) as u32);
            assert!(close(px, *w, 2), "pixel {p}: {px:?}, want {w:?}");
        }
    }
}

#[test]
fn yuyv_errors_are_named_and_padding_is_ignored() {
    let mut out = RgbImage::new(0, 0);
    let e = yuyv_to_rgb(&[0; 10], 4, 2, &mut out).unwrap_err();
    assert_eq!(
        e,
        ConvertError::Short {
            width: 4,
            height: 2,
            needed: 16,
            got: 10
        }
    );
    assert_eq!(
        yuyv_to_rgb(&[0; 16], 3, 2, &mut out).unwrap_err(),
        ConvertError::OddWidth(3)
    );
    // Drivers pad buffers: extra bytes are not part of the frame.
    assert!(yuyv_to_rgb(&[128; 32], 4, 2, &mut out).is_ok());
}

/// A 32x16 frame with a red left half and a blue right half, as JPEG.
fn jpeg_sample() -> Vec<u8> {
    let img = RgbImage::from_fn(32, 16, |x, _| {
        if x < 16 {
            Rgb([250, 10, 10])
        } else {
            Rgb([10, 10, 250])
        }
    });
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 95)
        .write_image(img.as_raw(), 32, 16, image::ExtendedColorType::Rgb8)
        .unwrap();
    bytes
}

#[test]
fn mjpeg_frames_decode_and_bad_ones_are_named() {
    let bytes = jpeg_sample();
    let img = mjpeg_to_rgb(&bytes, 32, 16).unwrap();
    assert!(
        close(*img.get_pixel(4, 8), [250, 10, 10], 12),
        "{:?}",
        img.get_pixel(4, 8)
    );
    assert!(
        close(*img.get_pixel(28, 8), [10, 10, 250], 12),
        "{:?}",
        img.get_pixel(28, 8)
    );
    assert!(matches!(
        mjpeg_to_rgb(&bytes, 64, 48),
        Err(ConvertError::WrongSize {
            got_w: 32,
            got_h: 16,
            ..
        })
    ));
    assert!(matches!(
        mjpeg_to_rgb(&bytes[..bytes.len() / 3], 32, 16),
        Err(ConvertError::Jpeg(_))
    ));
    assert!(matches!(
        mjpeg_to_rgb(b"not a jpeg", 32, 16),
        Err(ConvertError::Jpeg(_))
    ));
}

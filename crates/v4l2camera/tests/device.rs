//! The real V4L2 device layer (feature `v4l2`): open errors, and a capture from
//! a real camera when one is plugged in.
#![cfg(feature = "v4l2")]

use std::time::Duration;

use v4l2camera::{Device, DeviceError, PixelFormat, StreamFormat, V4l2Device};

const VGA_YUYV: StreamFormat = StreamFormat {
    format: PixelFormat::Yuyv,
    width: 640,
    height: 480,
};

fn open(path: &str) -> Result<StreamFormat, DeviceError> {
    V4l2Device::new(path, VGA_YUYV, Duration::from_millis(200)).open()
}

#[test]
fn a_missing_device_is_named() {
    let e = open("/dev/video-that-does-not-exist").unwrap_err();
    assert_eq!(
        e,
        DeviceError::NoSuchDevice {
            path: "/dev/video-that-does-not-exist".into()
        }
    );
}

#[test]
fn a_file_that_is_no_v4l2_device_is_named() {
    // /dev/null opens, but answers no V4L2 ioctl.
    let e = open("/dev/null").unwrap_err();
    assert!(matches!(e, DeviceError::NotACaptureDevice { .. }), "{e}");
    assert!(e.to_string().contains("/dev/null"), "{e}");
    let dir = std::env::temp_dir();
    let e = open(dir.to_str().unwrap()).unwrap_err();
    assert!(matches!(e, DeviceError::NotACaptureDevice { .. }), "{e}");
}

#[test]
#[ignore = "needs a real camera at /dev/video0 (none on CI); run with --ignored on the robot"]
fn a_real_camera_delivers_a_frame() {
    let mut d = V4l2Device::new("/dev/video0", VGA_YUYV, Duration::from_secs(2));
    d.open().unwrap();
    let mut got = 0;
    d.capture(&mut |raw| got = raw.data.len()).unwrap();
    assert!(got >= 640 * 480 * 2, "{got} bytes");
}

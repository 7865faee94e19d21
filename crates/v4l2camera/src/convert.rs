//! Camera pixel formats to RGB.
//!
//! YUYV (YUV 4:2:2, bytes Y0 U Y1 V for two pixels) uses the BT.601
//! limited-range matrix, what UVC webcams send:
//! R = 1.164 (Y − 16) + 1.596 (V − 128),
//! G = 1.164 (Y − 16) − 0.392 (U − 128) − 0.813 (V − 128),
//! B = 1.164 (Y − 16) + 2.017 (U − 128), in fixed point (× 1024).
//! MJPEG frames are single JPEG images (decoded by the `image` crate's JPEG
//! decoder, zune-jpeg).

use image::{ImageFormat, RgbImage};

/// A pixel format the backend converts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelFormat {
    /// YUV 4:2:2, `YUYV` FourCC.
    Yuyv,
    /// Motion JPEG, `MJPG` FourCC.
    Mjpeg,
}

impl PixelFormat {
    /// The V4L2 FourCC code.
    #[must_use]
    pub const fn fourcc(self) -> [u8; 4] {
        match self {
            Self::Yuyv => *b"YUYV",
            Self::Mjpeg => *b"MJPG",
        }
    }
}

/// A buffer that is not a frame of the expected format and size.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ConvertError {
    /// Fewer bytes than the size needs.
    #[error("YUYV frame of {width}x{height} needs {needed} bytes, got {got}")]
    Short {
        /// Frame width, px.
        width: u32,
        /// Frame height, px.
        height: u32,
        /// Bytes needed.
        needed: usize,
        /// Bytes received.
        got: usize,
    },
    /// YUYV needs an even width.
    #[error("YUYV needs an even width, got {0}")]
    OddWidth(u32),
    /// The JPEG does not decode.
    #[error("MJPEG frame does not decode: {0}")]
    Jpeg(String),
    /// The JPEG decodes to another size than the stream's.
    #[error("MJPEG frame is {got_w}x{got_h}, the stream is {width}x{height}")]
    WrongSize {
        /// Stream width.
        width: u32,
        /// Stream height.
        height: u32,
        /// Decoded width.
        got_w: u32,
        /// Decoded height.
        got_h: u32,
    },
}

fn clamp(v: i32) -> u8 {
    // In range after the clamp, so the cast is exact.
    v.clamp(0, 255) as u8
}

/// One YUV sample to RGB (BT.601 limited range).
#[must_use]
pub fn yuv_to_rgb(y: u8, u: u8, v: u8) -> [u8; 3] {
    let c = 1192 * (i32::from(y) - 16);
    let d = i32::from(u) - 128;
    let e = i32::from(v) - 128;
    [
        clamp((c + 1634 * e + 512) >> 10),
        clamp((c - 401 * d - 832 * e + 512) >> 10),
        clamp((c + 2066 * d + 512) >> 10),
    ]
}

/// Converts a YUYV frame of `width` × `height` into `out` (resized to fit).
///
/// # Errors
/// An odd width, or a buffer shorter than the frame (extra bytes — drivers pad
/// buffers — are ignored).
pub fn yuyv_to_rgb(
    data: &[u8],
    width: u32,
    height: u32,
    out: &mut RgbImage,
) -> Result<(), ConvertError> {
    if !width.is_multiple_of(2) {
        return Err(ConvertError::OddWidth(width));
    }
    let needed = width as usize * height as usize * 2;
    if data.len() < needed {
        return Err(ConvertError::Short {
            width,
            height,
            needed,
            got: data.len(),
        });
    }
    if out.dimensions() != (width, height) {
        *out = RgbImage::new(width, height);
    }
    for (quad, px) in data[..needed]
        .chunks_exact(4)
        .zip(out.as_mut().chunks_exact_mut(6))
    {
        let (y0, u, y1, v) = (quad[0], quad[1], quad[2], quad[3]);
        px[..3].copy_from_slice(&yuv_to_rgb(y0, u, v));
        px[3..].copy_from_slice(&yuv_to_rgb(y1, u, v));
    }
    Ok(())
}

/// Decodes an MJPEG frame, checking it has the stream's size.
///
/// # Errors
/// A JPEG that does not decode, or of another size.
pub fn mjpeg_to_rgb(data: &[u8], width: u32, height: u32) -> Result<RgbImage, ConvertError> {
    let img = image::load_from_memory_with_format(data, ImageFormat::Jpeg)
        .map_err(|e| ConvertError::Jpeg(e.to_string()))?
        .to_rgb8();
    if img.dimensions() != (width, height) {
        return Err(ConvertError::WrongSize {
            width,
            height,
            got_w: img.width(),
            got_h: img.height(),
        });
    }
    Ok(img)
}

/// Converts a frame of `format` (MJPEG allocates a new image; YUYV reuses `out`).
///
/// # Errors
/// See [`yuyv_to_rgb`] and [`mjpeg_to_rgb`].
pub fn to_rgb(
    format: PixelFormat,
    data: &[u8],
    width: u32,
    height: u32,
    out: &mut RgbImage,
) -> Result<(), ConvertError> {
    match format {
        PixelFormat::Yuyv => yuyv_to_rgb(data, width, height, out),
        PixelFormat::Mjpeg => {
            *out = mjpeg_to_rgb(data, width, height)?;
            Ok(())
        }
    }
}

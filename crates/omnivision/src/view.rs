//! A borrowed, packed RGB8 frame, and the size every reader of a frame checks.

use std::fmt;

/// The size of a frame, pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ImageSize {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl fmt::Display for ImageSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}x{}", self.width, self.height)
    }
}

/// A frame of another size than the calibration it is read with
/// ([`crate::Calibration::check_size`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{got} frame, the calibration says {want}")]
pub struct SizeMismatch {
    /// The frame's size.
    pub got: ImageSize,
    /// The calibration's.
    pub want: ImageSize,
}

/// A frame that cannot be viewed as packed RGB8 of its stated size.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ViewError {
    /// The buffer length is not width × height × 3.
    #[error("buffer holds {len} bytes, a {width}x{height} RGB frame needs {needed}")]
    Length {
        /// Stated width, pixels.
        width: u32,
        /// Stated height, pixels.
        height: u32,
        /// Bytes given.
        len: usize,
        /// Bytes needed.
        needed: usize,
    },
}

/// A packed, row-major RGB8 frame borrowed from a decoder or camera buffer.
#[derive(Debug, Clone, Copy)]
pub struct RgbView<'a> {
    width: u32,
    height: u32,
    data: &'a [u8],
}

impl<'a> RgbView<'a> {
    /// Wraps `data` (row-major, 3 bytes per pixel) as a `width` × `height` frame.
    pub fn new(width: u32, height: u32, data: &'a [u8]) -> Result<Self, ViewError> {
        let needed = width as usize * height as usize * 3;
        if data.len() != needed {
            return Err(ViewError::Length {
                width,
                height,
                len: data.len(),
                needed,
            });
        }
        Ok(Self {
            width,
            height,
            data,
        })
    }

    /// Width, pixels.
    #[must_use]
    pub const fn width(&self) -> u32 {
        self.width
    }

    /// Height, pixels.
    #[must_use]
    pub const fn height(&self) -> u32 {
        self.height
    }

    /// Width and height.
    #[must_use]
    pub const fn size(&self) -> ImageSize {
        ImageSize {
            width: self.width,
            height: self.height,
        }
    }

    /// The packed bytes.
    #[must_use]
    pub const fn data(&self) -> &'a [u8] {
        self.data
    }

    /// The pixel at byte offset `3·(v·width + u)`; `None` outside the frame.
    #[must_use]
    pub fn pixel(&self, u: u32, v: u32) -> Option<[u8; 3]> {
        if u >= self.width || v >= self.height {
            return None;
        }
        let i = 3 * (v as usize * self.width as usize + u as usize);
        Some([self.data[i], self.data[i + 1], self.data[i + 2]])
    }
}

impl<'a> From<&'a image::RgbImage> for RgbView<'a> {
    fn from(img: &'a image::RgbImage) -> Self {
        // An RgbImage's buffer holds at least width × height × 3 bytes by construction.
        let needed = img.width() as usize * img.height() as usize * 3;
        Self {
            width: img.width(),
            height: img.height(),
            data: img.as_raw().get(..needed).unwrap_or_default(),
        }
    }
}

//! PNG in and out. Outputs go to a temporary file beside the target and are
//! renamed into place, so a failed run never leaves a half-written image.

use crate::model::{Frame, Rgb};
use std::path::Path;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum ImageError {
    #[error("cannot read image {path}: {source}")]
    Read {
        path: String,
        source: image::ImageError,
    },
    #[error("cannot write image {path}: {msg}")]
    Write { path: String, msg: String },
}

pub fn load_rgb(path: &Path) -> Result<Frame<Rgb>, ImageError> {
    let img = image::open(path)
        .map_err(|e| ImageError::Read {
            path: path.display().to_string(),
            source: e,
        })?
        .to_rgb8();
    let (w, h) = img.dimensions();
    Ok(Frame {
        w: w as usize,
        h: h as usize,
        data: img.pixels().map(|p| p.0).collect(),
    })
}

/// 8-bit grey image as stored (disparity ground truth, masks).
pub fn load_grey(path: &Path) -> Result<Frame<u8>, ImageError> {
    let img = image::open(path)
        .map_err(|e| ImageError::Read {
            path: path.display().to_string(),
            source: e,
        })?
        .to_luma8();
    let (w, h) = img.dimensions();
    Ok(Frame {
        w: w as usize,
        h: h as usize,
        data: img.into_raw(),
    })
}

fn write_atomic(
    path: &Path,
    encode: impl FnOnce(&Path) -> Result<(), image::ImageError>,
    encode_to_special: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), ImageError> {
    let werr = |msg: String| ImageError::Write {
        path: path.display().to_string(),
        msg,
    };
    // A device or pipe (e.g. -o /dev/null) is written in place: renaming a
    // temporary file over it would replace the device.
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() {
            return encode_to_special(path).map_err(werr);
        }
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| werr(e.to_string()))?;
    let tmp = tempfile::Builder::new()
        .prefix(".dwt-stereo-")
        .suffix(".png")
        .tempfile_in(&dir)
        .map_err(|e| werr(e.to_string()))?;
    encode(tmp.path()).map_err(|e| werr(e.to_string()))?;
    // A temporary file is private (0600); the image is an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o644))
            .map_err(|e| werr(e.to_string()))?;
    }
    tmp.persist(path).map_err(|e| werr(e.to_string()))?;
    Ok(())
}

pub fn save_grey(path: &Path, f: &Frame<u8>) -> Result<(), ImageError> {
    let img = image::GrayImage::from_raw(f.w as u32, f.h as u32, f.data.clone())
        .expect("frame size matches its data");
    write_atomic(
        path,
        |p| img.save_with_format(p, image::ImageFormat::Png),
        |p| write_png_stream(p, &img),
    )
}

/// Encode straight into an existing non-regular file (device, FIFO).
fn write_png_stream<I>(path: &Path, img: &I) -> Result<(), String>
where
    I: image::GenericImageView + Clone,
    image::DynamicImage: From<I>,
{
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|e| e.to_string())?;
    image::DynamicImage::from(img.clone())
        .write_to(&mut std::io::BufWriter::new(f), image::ImageFormat::Png)
        .map_err(|e| e.to_string())
}

pub fn save_rgb(path: &Path, f: &Frame<Rgb>) -> Result<(), ImageError> {
    let raw: Vec<u8> = f.data.iter().flat_map(|p| p.iter().copied()).collect();
    let img = image::RgbImage::from_raw(f.w as u32, f.h as u32, raw)
        .expect("frame size matches its data");
    write_atomic(
        path,
        |p| img.save_with_format(p, image::ImageFormat::Png),
        |p| write_png_stream(p, &img),
    )
}

/// Disparity scaled to the full grey range for viewing (d * 255 / (dmax - 1)).
pub fn disparity_view(d: &Frame<u8>, dmax: usize) -> Frame<u8> {
    let den = (dmax.max(2) - 1) as u32;
    d.map(|v| ((v as u32 * 255 + den / 2) / den).min(255) as u8)
}

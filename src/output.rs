//! Writing images. The format follows the file extension (`.png`, `.ppm` as binary P6, `.tga`),
//! checked before rendering starts. Files are written to a temporary name in the target
//! directory and renamed into place, so a failed write never leaves a truncated image.

use crate::film::Film;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
use image::codecs::tga::TgaEncoder;
use image::{ExtendedColorType, ImageEncoder};
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// An image file format, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG (`.png`).
    Png,
    /// Binary PPM, P6 (`.ppm`).
    Ppm,
    /// Truevision TGA (`.tga`).
    Tga,
}

/// Why an image could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The extension names no format Glint writes.
    #[error("cannot tell the image format of '{0}': use a .png, .ppm or .tga file name")]
    UnknownExtension(PathBuf),
    /// Reading or writing the file failed.
    #[error("cannot write '{path}': {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// Encoding the image failed.
    #[error("cannot encode '{path}': {source}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// The encoder's error.
        #[source]
        source: image::ImageError,
    },
}

impl ImageFormat {
    /// The format an output path's extension names.
    pub fn from_path(path: &Path) -> Result<Self, OutputError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(ImageFormat::Png),
            Some("ppm") => Ok(ImageFormat::Ppm),
            Some("tga") => Ok(ImageFormat::Tga),
            _ => Err(OutputError::UnknownExtension(path.to_path_buf())),
        }
    }
}

/// Checks, before any rendering, that `path` has a known extension and that its directory
/// accepts a new file (by creating and removing the temporary file the write will use).
pub fn check_writable(path: &Path) -> Result<ImageFormat, OutputError> {
    let format = ImageFormat::from_path(path)?;
    let tmp = temp_path(path);
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    if path.is_dir() {
        return Err(io(std::io::Error::other("it is a directory")));
    }
    fs::File::create(&tmp).map_err(io)?;
    let _ = fs::remove_file(&tmp);
    Ok(format)
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}

/// Encodes the film in `format` into any writer.
pub fn encode(
    film: &Film,
    format: ImageFormat,
    out: &mut dyn Write,
) -> Result<(), image::ImageError> {
    encode_rgb8(&film.to_rgb8(), film.width, film.height, format, out)
}

/// Encodes 8-bit RGB pixels (row-major from the top-left) in `format`.
pub fn encode_rgb8(
    rgb: &[u8],
    w: u32,
    h: u32,
    format: ImageFormat,
    out: &mut dyn Write,
) -> Result<(), image::ImageError> {
    match format {
        ImageFormat::Png => {
            PngEncoder::new_with_quality(out, CompressionType::Fast, FilterType::Adaptive)
                .write_image(rgb, w, h, ExtendedColorType::Rgb8)
        }
        ImageFormat::Ppm => PnmEncoder::new(out)
            .with_subtype(PnmSubtype::Pixmap(SampleEncoding::Binary))
            .write_image(rgb, w, h, ExtendedColorType::Rgb8),
        ImageFormat::Tga => TgaEncoder::new(out).write_image(rgb, w, h, ExtendedColorType::Rgb8),
    }
}

/// Writes the film to `path` atomically: a complete image replaces the old file or nothing does.
pub fn write_image(film: &Film, path: &Path) -> Result<(), OutputError> {
    write_rgb8(&film.to_rgb8(), film.width, film.height, path)
}

/// Writes 8-bit RGB pixels to `path` atomically, in the format its extension names.
pub fn write_rgb8(rgb: &[u8], w: u32, h: u32, path: &Path) -> Result<(), OutputError> {
    let format = ImageFormat::from_path(path)?;
    let tmp = temp_path(path);
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let result = (|| {
        let file = fs::File::create(&tmp).map_err(io)?;
        let mut writer = BufWriter::new(file);
        encode_rgb8(rgb, w, h, format, &mut writer).map_err(|source| OutputError::Encode {
            path: path.to_path_buf(),
            source,
        })?;
        let file = writer.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        fs::rename(&tmp, path).map_err(io)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    #[test]
    fn format_follows_extension() {
        assert_eq!(
            ImageFormat::from_path(Path::new("a.PNG")).unwrap(),
            ImageFormat::Png
        );
        assert_eq!(
            ImageFormat::from_path(Path::new("a.ppm")).unwrap(),
            ImageFormat::Ppm
        );
        assert_eq!(
            ImageFormat::from_path(Path::new("dir/a.tga")).unwrap(),
            ImageFormat::Tga
        );
        assert!(ImageFormat::from_path(Path::new("a.jpg")).is_err());
        assert!(ImageFormat::from_path(Path::new("a")).is_err());
    }

    #[test]
    fn ppm_is_binary_p6() {
        let mut film = Film::new(2, 1);
        film.pixels[0] = Vec3::new(1.0, 0.0, 0.5);
        let mut bytes = Vec::new();
        encode(&film, ImageFormat::Ppm, &mut bytes).unwrap();
        assert!(bytes.starts_with(b"P6"));
        assert_eq!(&bytes[bytes.len() - 6..], &[255, 0, 127, 0, 0, 0]);
    }
}

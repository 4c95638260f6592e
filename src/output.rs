//! Writing images. The format follows the file extension (`.png`, `.ppm` as binary P6, `.tga`,
//! `.bmp`, `.jpg`), and every limit of the format is checked before rendering starts. Files
//! are written to a short temporary name in the target directory and renamed into place, so a
//! failed or killed write never leaves a truncated image: an existing image is only ever
//! replaced by a complete one, keeps its permissions, and a symbolic link is followed (the file
//! it points to is replaced, the link stays). Temporary files that a killed process left
//! behind are removed by the next write into the same directory.

use crate::film::Film;
use image::codecs::bmp::BmpEncoder;
use image::codecs::jpeg::JpegEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
use image::{ExtendedColorType, ImageEncoder};
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// An image file format, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG (`.png`).
    Png,
    /// Binary PPM, P6 (`.ppm`).
    Ppm,
    /// Truevision TGA (`.tga`), run-length encoded within scan lines.
    Tga,
    /// Windows bitmap (`.bmp`), 24 bits a pixel.
    Bmp,
    /// JPEG (`.jpg`, `.jpeg`), quality 95.
    Jpeg,
    /// OpenEXR (`.exr`), 32-bit float RGB: the film's linear values, without gamma or clamping.
    Exr,
    /// Radiance RGBE (`.hdr`): linear, without gamma or clamping.
    Hdr,
    /// Portable float map (`.pfm`): linear 32-bit floats, without gamma or clamping.
    Pfm,
}

/// The extensions Glint writes, for messages.
pub const EXTENSIONS: &str = ".png, .ppm, .tga, .bmp, .jpg, .exr, .hdr or .pfm";

/// What is wrong with an output file name's extension.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ExtensionError {
    /// The name has no extension.
    Missing,
    /// The extension names no format Glint writes.
    Unknown(String),
}

/// Why an image could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The extension names no format Glint writes.
    #[error("cannot tell the image format of '{0}': use a {EXTENSIONS} file name")]
    UnknownExtension(PathBuf),
    /// The image is larger than the format can hold.
    #[error("cannot write '{path}': {reason}")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Which limit.
        reason: String,
    },
    /// The output would replace the scene file it was rendered from.
    #[error("'{0}' is the scene file itself; writing the image there would destroy it")]
    IsInput(PathBuf),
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
    /// The format a file name's extension names (in any case).
    pub fn from_extension(path: &Path) -> Result<Self, ExtensionError> {
        let Some(ext) = path.extension() else {
            return Err(ExtensionError::Missing);
        };
        let ext = ext.to_string_lossy().to_ascii_lowercase();
        match ext.as_str() {
            "png" => Ok(ImageFormat::Png),
            "ppm" => Ok(ImageFormat::Ppm),
            "tga" => Ok(ImageFormat::Tga),
            "bmp" => Ok(ImageFormat::Bmp),
            "jpg" | "jpeg" => Ok(ImageFormat::Jpeg),
            "exr" => Ok(ImageFormat::Exr),
            "hdr" => Ok(ImageFormat::Hdr),
            "pfm" => Ok(ImageFormat::Pfm),
            _ => Err(ExtensionError::Unknown(ext)),
        }
    }

    /// The format an output path's extension names.
    pub fn from_path(path: &Path) -> Result<Self, OutputError> {
        Self::from_extension(path).map_err(|_| OutputError::UnknownExtension(path.to_path_buf()))
    }

    /// The largest width and height the format holds.
    pub fn max_dimension(self) -> u32 {
        match self {
            // The PNG specification limits both to 2^31 - 1.
            ImageFormat::Png => i32::MAX as u32,
            ImageFormat::Ppm | ImageFormat::Pfm => u32::MAX,
            ImageFormat::Exr | ImageFormat::Hdr => i32::MAX as u32,
            // Sixteen-bit fields in TGA's header and in JPEG's frame header.
            ImageFormat::Tga | ImageFormat::Jpeg => u16::MAX as u32,
            // Signed 32-bit fields, and a row of 3 bytes a pixel must fit them too.
            ImageFormat::Bmp => (i32::MAX / 4) as u32,
        }
    }

    /// Whether a `width` x `height` image fits the format; the reason when not.
    pub fn check_size(self, width: u32, height: u32) -> Result<(), String> {
        let max = self.max_dimension();
        if width > max || height > max {
            return Err(format!(
                "{width}x{height} is too large for {}, which holds at most {max} pixels a side",
                self.name()
            ));
        }
        Ok(())
    }

    /// The format's name for messages.
    pub fn name(self) -> &'static str {
        match self {
            ImageFormat::Png => "PNG",
            ImageFormat::Ppm => "PPM",
            ImageFormat::Tga => "TGA",
            ImageFormat::Bmp => "BMP",
            ImageFormat::Jpeg => "JPEG",
            ImageFormat::Exr => "OpenEXR",
            ImageFormat::Hdr => "Radiance HDR",
            ImageFormat::Pfm => "PFM",
        }
    }

    /// Whether the format holds the film's linear floating-point values (no gamma, no clamp).
    pub fn is_linear(self) -> bool {
        matches!(self, ImageFormat::Exr | ImageFormat::Hdr | ImageFormat::Pfm)
    }
}

/// Whether `a` and `b` name the same existing file (the same inode, whatever the path).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (fs::metadata(a), fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (fs::canonicalize(a), fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// The file a write to `path` replaces: `path` itself, or where its chain of symbolic links
/// ends (which need not exist yet).
pub fn write_target(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => match fs::read_link(&p) {
                Ok(next) => {
                    p = match p.parent() {
                        Some(dir) if next.is_relative() => dir.join(next),
                        _ => next,
                    }
                }
                Err(_) => break,
            },
            _ => break,
        }
    }
    p
}

/// Where an interrupted render of `path` is written instead, so that an existing image is
/// never replaced by an unfinished one: `NAME.partial.EXT` beside it.
pub fn partial_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    match path.extension() {
        Some(ext) => path.with_file_name(format!("{stem}.partial.{}", ext.to_string_lossy())),
        None => path.with_file_name(format!("{stem}.partial")),
    }
}

/// Checks, before any rendering, that `path` has a known extension, that a `width` x `height`
/// image fits its format, that it is not the scene file `input`, and that its directory
/// accepts a new file (by creating and removing a temporary file there).
pub fn check_writable(
    path: &Path,
    width: u32,
    height: u32,
    input: Option<&Path>,
) -> Result<ImageFormat, OutputError> {
    let format = ImageFormat::from_path(path)?;
    format
        .check_size(width, height)
        .map_err(|reason| OutputError::TooLarge {
            path: path.to_path_buf(),
            reason,
        })?;
    if input.is_some_and(|i| same_file(i, path)) {
        return Err(OutputError::IsInput(path.to_path_buf()));
    }
    let target = write_target(path);
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    if target.is_dir() {
        return Err(io(std::io::Error::other("it is a directory")));
    }
    if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            let what = if dir.exists() {
                "is not a folder"
            } else {
                "does not exist"
            };
            let msg = format!("its folder '{}' {what}", dir.display());
            return Err(io(std::io::Error::new(std::io::ErrorKind::NotFound, msg)));
        }
    }
    let tmp = temp_path(&target);
    fs::File::create(&tmp).map_err(io)?;
    let _ = fs::remove_file(&tmp);
    Ok(format)
}

/// Temporary files are `.glint-PID-N.tmp`: short whatever the output's name, and naming the
/// process that made them, so that a later run can tell a dead one's leftovers.
const TEMP_PREFIX: &str = ".glint-";
const TEMP_SUFFIX: &str = ".tmp";

fn temp_path(target: &Path) -> PathBuf {
    static COUNT: AtomicU32 = AtomicU32::new(0);
    let n = COUNT.fetch_add(1, Ordering::Relaxed);
    target.with_file_name(format!(
        "{TEMP_PREFIX}{}-{n}{TEMP_SUFFIX}",
        std::process::id()
    ))
}

/// Removes the temporary files in `dir` of processes that no longer run (where the system
/// says which do: Linux's /proc).
fn remove_stale_temps(dir: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(rest) = name
            .strip_prefix(TEMP_PREFIX)
            .and_then(|r| r.strip_suffix(TEMP_SUFFIX))
        else {
            continue;
        };
        let Some((pid, n)) = rest.split_once('-') else {
            continue;
        };
        if pid.parse::<u32>().is_err() || n.parse::<u32>().is_err() {
            continue;
        }
        if !Path::new("/proc").join(pid).exists() {
            let _ = fs::remove_file(e.path());
        }
    }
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
        ImageFormat::Tga => write_tga(rgb, w, h, out).map_err(image::ImageError::IoError),
        ImageFormat::Bmp => BmpEncoder::new(&mut BufWriter::new(out)).write_image(
            rgb,
            w,
            h,
            ExtendedColorType::Rgb8,
        ),
        ImageFormat::Jpeg => {
            JpegEncoder::new_with_quality(out, 95).write_image(rgb, w, h, ExtendedColorType::Rgb8)
        }
        ImageFormat::Exr | ImageFormat::Hdr | ImageFormat::Pfm => {
            let f: Vec<f32> = rgb.iter().map(|&b| f32::from(b) / 255.0).collect();
            encode_linear(&f, w, h, format, out)
        }
    }
}

/// Encodes linear RGB floats (row-major from the top-left) in a linear format.
pub fn encode_linear(
    rgb: &[f32],
    w: u32,
    h: u32,
    format: ImageFormat,
    out: &mut dyn Write,
) -> Result<(), image::ImageError> {
    match format {
        ImageFormat::Exr => {
            // The encoder needs to seek: encode in memory, then copy.
            let mut buf = std::io::Cursor::new(Vec::new());
            image::codecs::openexr::OpenExrEncoder::new(&mut buf).write_image(
                bytemuck_f32(rgb),
                w,
                h,
                ExtendedColorType::Rgb32F,
            )?;
            out.write_all(buf.get_ref())
                .map_err(image::ImageError::IoError)
        }
        ImageFormat::Hdr => {
            let px: Vec<image::Rgb<f32>> = rgb
                .chunks_exact(3)
                .map(|c| image::Rgb([c[0].max(0.0), c[1].max(0.0), c[2].max(0.0)]))
                .collect();
            image::codecs::hdr::HdrEncoder::new(out).encode(&px, w as usize, h as usize)
        }
        ImageFormat::Pfm => {
            // Header, then rows bottom to top, little-endian (a negative scale says so).
            let mut b = format!("PF\n{w} {h}\n-1.0\n").into_bytes();
            for row in rgb.chunks_exact(w as usize * 3).rev() {
                for v in row {
                    b.extend_from_slice(&v.to_le_bytes());
                }
            }
            out.write_all(&b).map_err(image::ImageError::IoError)
        }
        other => {
            let bytes: Vec<u8> = rgb.iter().map(|&v| crate::film::quantize(v)).collect();
            encode_rgb8(&bytes, w, h, other, out)
        }
    }
}

/// Floats as the bytes the encoders take (native order, as `image` expects for `Rgb32F`).
fn bytemuck_f32(v: &[f32]) -> &[u8] {
    // SAFETY: any f32 is four initialised bytes; u8 has no alignment requirement.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u8>(), std::mem::size_of_val(v)) }
}

/// A run-length encoded true-colour TGA (type 10), top-left origin. Packets never cross a scan
/// line, as TGA 2.0 asks of writers (readers such as Pillow refuse packets that do).
fn write_tga(rgb: &[u8], w: u32, h: u32, out: &mut dyn Write) -> std::io::Result<()> {
    let (w16, h16) = match (u16::try_from(w), u16::try_from(h)) {
        (Ok(a), Ok(b)) => (a, b),
        _ => {
            return Err(std::io::Error::other(
                "TGA holds at most 65535 pixels a side",
            ));
        }
    };
    let mut header = [0u8; 18];
    header[2] = 10;
    header[12..14].copy_from_slice(&w16.to_le_bytes());
    header[14..16].copy_from_slice(&h16.to_le_bytes());
    header[16] = 24;
    header[17] = 0x20; // top-left origin
    out.write_all(&header)?;
    let mut packet = Vec::with_capacity(w as usize * 3 + w as usize / 128 + 1);
    for row in rgb.chunks_exact(w as usize * 3) {
        packet.clear();
        let px: Vec<[u8; 3]> = row.chunks_exact(3).map(|c| [c[2], c[1], c[0]]).collect();
        let mut i = 0;
        while i < px.len() {
            let mut run = 1;
            while i + run < px.len() && run < 128 && px[i + run] == px[i] {
                run += 1;
            }
            if run >= 2 {
                packet.push(0x80 | (run - 1) as u8);
                packet.extend_from_slice(&px[i]);
                i += run;
                continue;
            }
            // A raw packet: up to 128 pixels, until two equal neighbours start a run.
            let start = i;
            while i < px.len() && i - start < 128 && !(i + 1 < px.len() && px[i + 1] == px[i]) {
                i += 1;
            }
            if i == start {
                i += 1;
            }
            packet.push((i - start - 1) as u8);
            for p in &px[start..i] {
                packet.extend_from_slice(p);
            }
        }
        out.write_all(&packet)?;
    }
    // The TGA 2.0 footer: no extension or developer area.
    out.write_all(&[0u8; 8])?;
    out.write_all(b"TRUEVISION-XFILE.\0")
}

/// Writes the film to `path` atomically: a complete image replaces the old file or nothing does.
/// Linear formats get the film's floating-point values; the others its 8-bit image.
pub fn write_image(film: &Film, path: &Path) -> Result<(), OutputError> {
    if ImageFormat::from_path(path)?.is_linear() {
        let f: Vec<f32> = film.pixels.iter().flat_map(|p| p.to_array()).collect();
        return write_with(path, film.width, film.height, |format, out| {
            encode_linear(&f, film.width, film.height, format, out)
        });
    }
    let rgb = film.try_to_rgb8().ok_or_else(|| OutputError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(
            std::io::ErrorKind::OutOfMemory,
            "not enough memory for the 8-bit copy of the image",
        ),
    })?;
    write_rgb8(&rgb, film.width, film.height, path)
}

/// Writes 8-bit RGB pixels to `path` atomically, in the format its extension names. A
/// symbolic link is followed; an existing file keeps its permissions.
pub fn write_rgb8(rgb: &[u8], w: u32, h: u32, path: &Path) -> Result<(), OutputError> {
    write_with(path, w, h, |format, out| {
        encode_rgb8(rgb, w, h, format, out)
    })
}

/// Writes `bytes` to `path` atomically (a temporary file beside it, renamed into place), with
/// the same care as an image: symlinks followed, the mode kept, dead processes' leftovers
/// removed.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomic(path, |mut file| {
        file.write_all(bytes).map_err(io_error(path))?;
        Ok(file)
    })
}

/// The atomic write of a `w` x `h` image that `encode` produces.
fn write_with(
    path: &Path,
    w: u32,
    h: u32,
    encode: impl Fn(ImageFormat, &mut dyn Write) -> Result<(), image::ImageError>,
) -> Result<(), OutputError> {
    let format = ImageFormat::from_path(path)?;
    format
        .check_size(w, h)
        .map_err(|reason| OutputError::TooLarge {
            path: path.to_path_buf(),
            reason,
        })?;
    write_atomic(path, |file| {
        let io = io_error(path);
        let mut writer = BufWriter::new(file);
        encode(format, &mut writer).map_err(|source| match source {
            // A write that failed (a full disk) is a write error, not an encoding one.
            image::ImageError::IoError(e) => io(e),
            source => OutputError::Encode {
                path: path.to_path_buf(),
                source,
            },
        })?;
        writer.into_inner().map_err(|e| io(e.into_error()))
    })
}

/// An I/O error while writing `path`.
fn io_error(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `path` atomically: `fill` writes the contents into a temporary file beside the
/// target (symlinks followed; leftovers of dead processes removed first), which is synced,
/// given the replaced file's mode and renamed into place; on any error it is removed.
fn write_atomic(
    path: &Path,
    fill: impl FnOnce(fs::File) -> Result<fs::File, OutputError>,
) -> Result<(), OutputError> {
    let target = write_target(path);
    if let Some(dir) = target.parent() {
        remove_stale_temps(if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        });
    }
    let tmp = temp_path(&target);
    let io = io_error(path);
    let previous = fs::metadata(&target).ok().map(|m| m.permissions());
    let result = (|| {
        let file = fill(fs::File::create(&tmp).map_err(&io)?)?;
        file.sync_all().map_err(&io)?;
        if let Some(p) = previous {
            fs::set_permissions(&tmp, p).map_err(&io)?;
        }
        fs::rename(&tmp, &target).map_err(&io)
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
        let f = |p: &str| ImageFormat::from_extension(Path::new(p));
        assert_eq!(f("a.PNG"), Ok(ImageFormat::Png));
        assert_eq!(f("a.ppm"), Ok(ImageFormat::Ppm));
        assert_eq!(f("dir/a.tga"), Ok(ImageFormat::Tga));
        assert_eq!(f("a.bmp"), Ok(ImageFormat::Bmp));
        assert_eq!(f("a.JPEG"), Ok(ImageFormat::Jpeg));
        assert_eq!(f("a.gif"), Err(ExtensionError::Unknown("gif".into())));
        assert_eq!(f("a"), Err(ExtensionError::Missing));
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

    /// Decodes our TGA by the specification: RLE packets, top-left origin, BGR.
    fn decode_tga(b: &[u8]) -> (u32, u32, Vec<u8>) {
        assert_eq!(b[2], 10);
        let w = u16::from_le_bytes([b[12], b[13]]) as usize;
        let h = u16::from_le_bytes([b[14], b[15]]) as usize;
        let mut out = Vec::new();
        let mut i = 18;
        for _ in 0..h {
            let mut row = 0;
            while row < w {
                let head = b[i];
                i += 1;
                let n = usize::from(head & 0x7f) + 1;
                assert!(row + n <= w, "a packet crosses the scan line");
                if head & 0x80 != 0 {
                    for _ in 0..n {
                        out.extend_from_slice(&[b[i + 2], b[i + 1], b[i]]);
                    }
                    i += 3;
                } else {
                    for k in 0..n {
                        let p = i + 3 * k;
                        out.extend_from_slice(&[b[p + 2], b[p + 1], b[p]]);
                    }
                    i += 3 * n;
                }
                row += n;
            }
        }
        (w as u32, h as u32, out)
    }

    #[test]
    fn tga_packets_stay_within_scan_lines() {
        // Runs that would cross rows, long runs, and alternating pixels.
        let (w, h) = (300u32, 3u32);
        let mut rgb = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let v = if y == 1 {
                    (x % 2) as u8 * 200
                } else {
                    (x / 150) as u8 * 90
                };
                rgb.extend_from_slice(&[v, 7, 255 - v]);
            }
        }
        let mut bytes = Vec::new();
        encode_rgb8(&rgb, w, h, ImageFormat::Tga, &mut bytes).unwrap();
        assert_eq!(decode_tga(&bytes), (w, h, rgb));
        assert!(bytes.ends_with(b"TRUEVISION-XFILE.\0"));
    }

    #[test]
    fn partial_names_sit_beside_the_output() {
        assert_eq!(
            partial_path(Path::new("out/good.png")),
            Path::new("out/good.partial.png")
        );
        assert_eq!(partial_path(Path::new("x")), Path::new("x.partial"));
    }

    #[test]
    fn format_limits() {
        assert!(ImageFormat::Tga.check_size(65535, 10).is_ok());
        assert!(ImageFormat::Tga.check_size(65536, 10).is_err());
        assert!(ImageFormat::Jpeg.check_size(10, 70000).is_err());
        assert!(ImageFormat::Png.check_size(70000, 70000).is_ok());
    }
}

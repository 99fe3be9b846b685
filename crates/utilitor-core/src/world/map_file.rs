//! ROS map_server map files, read exactly as Nav2's map_server reads them.
//!
//! ```yaml
//! image: map.pgm          # PGM (P5 or P2, comments allowed) or PNG; relative to this file
//! resolution: 0.05        # m per cell
//! origin: [-10.0, -10.0, 0.0]   # pose of the lower-left pixel: x, y, yaw (yaw turns the map)
//! negate: 0               # 1: white is occupied
//! occupied_thresh: 0.65
//! free_thresh: 0.196
//! mode: trinary           # trinary (default) | scale | raw
//! ```
//! A pixel's shade s ∈ [0, 1] is its value over the maximum (the mean of the colour channels in a
//! colour image); p = 1 − s, or s when `negate` is 1. `trinary`: occupied (100) when
//! p > occupied_thresh, free (0) when p < free_thresh, unknown (−1) otherwise. `scale`: the same,
//! but between the thresholds the value is round(100·(p − free)/(occupied − free)), and a pixel
//! that is not opaque is unknown. `raw`: the pixel value v = round(255·s) itself when 0 ≤ v ≤ 100,
//! unknown otherwise. Image row 0 is the top of the map (largest y).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::occupancy::OccupancyGrid;
use crate::math::Pose;
use crate::scenario::{Check, Document, FieldPath, Issue, LoadError, Validate};

/// How pixel shades become cell values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapMode {
    /// Occupied, free or unknown.
    #[default]
    Trinary,
    /// Occupied, free, or a percentage in between.
    Scale,
    /// The pixel value is the cell value.
    Raw,
}

/// A map_server YAML file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFileSpec {
    /// The image, relative to the YAML file.
    pub image: String,
    /// Cell size, m.
    pub resolution: f64,
    /// Pose (x, y, yaw) of the lower-left pixel's corner in the world, m and rad.
    pub origin: [f64; 3],
    /// 1 when white means occupied.
    #[serde(default)]
    pub negate: u8,
    /// Occupancy above which a cell is occupied.
    pub occupied_thresh: f64,
    /// Occupancy below which a cell is free.
    pub free_thresh: f64,
    /// How shades become values.
    #[serde(default)]
    pub mode: MapMode,
}

impl Validate for MapFileSpec {
    fn validate(&self, path: &FieldPath, issues: &mut Vec<Issue>) {
        let mut c = Check::new(path, issues);
        c.positive("resolution", self.resolution);
        for v in self.origin {
            c.finite("origin", v);
        }
        if self.negate > 1 {
            c.fail("negate", format!("must be 0 or 1, got {}", self.negate));
        }
        c.within("occupied_thresh", self.occupied_thresh, 0.0, 1.0);
        c.within("free_thresh", self.free_thresh, 0.0, 1.0);
        if self.free_thresh >= self.occupied_thresh {
            c.fail(
                "free_thresh",
                format!(
                    "must be below occupied_thresh ({}), got {}",
                    self.occupied_thresh, self.free_thresh
                ),
            );
        }
    }
}

/// A decoded image: shades in [0, 1] row by row from the top, and whether each pixel is opaque.
struct Image {
    width: usize,
    height: usize,
    shade: Vec<f64>,
    opaque: Vec<bool>,
}

/// Maps shipped with utilitor, named `builtin:NAME` in files: (name, YAML, image).
pub const BUILTIN: [(&str, &str, &[u8]); 1] = [(
    "turtlebot3_world",
    include_str!("../../data/maps/turtlebot3_world/map.yaml"),
    include_bytes!("../../data/maps/turtlebot3_world/map.pgm"),
)];

/// Loads a map_server YAML file and its image; `builtin:NAME` names a map shipped with utilitor.
pub fn load(path: &Path, unknown_is_obstacle: bool) -> Result<OccupancyGrid, LoadError> {
    let text = path.to_string_lossy();
    if let Some(name) = text.strip_prefix("builtin:") {
        let Some((_, yaml, image)) = BUILTIN.iter().find(|(n, _, _)| *n == name) else {
            let names = BUILTIN.iter().map(|(n, _, _)| *n);
            let hint = crate::scenario::did_you_mean(name, names.clone())
                .map(|n| format!(" (did you mean 'builtin:{n}'?)"))
                .unwrap_or_default();
            let all: Vec<String> = names.map(|n| format!("builtin:{n}")).collect();
            return Err(LoadError::single(
                text.as_ref(),
                Issue::at(
                    FieldPath::root(),
                    format!("no such built-in map{hint}; built-in maps: {}", all.join(", ")),
                ),
            ));
        };
        let doc = Document::from_text(&text, yaml, PathBuf::new())?;
        return from_parts(&doc, |_| Ok(image.to_vec()), unknown_is_obstacle);
    }
    let doc = Document::from_file(path)?;
    let read = |image: &Path| {
        std::fs::read(image).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => "no such image file; `image` is relative to the map's YAML file".to_owned(),
            _ => format!("cannot read: {e}"),
        })
    };
    from_parts(&doc, read, unknown_is_obstacle)
}

/// Reads the YAML of `doc` and decodes the image `read` returns for its `image` path.
fn from_parts(
    doc: &Document,
    read: impl FnOnce(&Path) -> Result<Vec<u8>, String>,
    unknown_is_obstacle: bool,
) -> Result<OccupancyGrid, LoadError> {
    let spec: MapFileSpec = doc.read(&doc.root, &FieldPath::root())?;
    let image_path = doc.dir.join(&spec.image);
    let image = read(&image_path).and_then(|b| decode(&b)).map_err(|message| {
        doc.invalid(vec![Issue::at(
            FieldPath::root().key("image"),
            format!("{}: {message}", image_path.display()),
        )])
    })?;
    Ok(grid(&spec, &image, unknown_is_obstacle))
}

fn grid(spec: &MapFileSpec, image: &Image, unknown_is_obstacle: bool) -> OccupancyGrid {
    let (w, h) = (image.width, image.height);
    let mut data = vec![-1i8; w * h];
    for row in 0..h {
        for col in 0..w {
            let k = row * w + col;
            let s = image.shade[k];
            let p = if spec.negate == 1 { s } else { 1.0 - s };
            let value = match spec.mode {
                MapMode::Trinary | MapMode::Scale if p > spec.occupied_thresh => 100,
                MapMode::Trinary | MapMode::Scale if p < spec.free_thresh => 0,
                MapMode::Trinary => -1,
                MapMode::Scale if !image.opaque[k] => -1,
                MapMode::Scale => {
                    (100.0 * (p - spec.free_thresh) / (spec.occupied_thresh - spec.free_thresh)).round() as i8
                }
                MapMode::Raw => {
                    let v = (255.0 * s).round();
                    if (0.0..=100.0).contains(&v) {
                        v as i8
                    } else {
                        -1
                    }
                }
            };
            // Image row 0 is the top of the map: grid row h − 1.
            data[(h - 1 - row) * w + col] = value;
        }
    }
    let [x, y, yaw] = spec.origin;
    OccupancyGrid::new(w, h, spec.resolution, Pose::new(x, y, yaw), data, unknown_is_obstacle)
}

fn decode(bytes: &[u8]) -> Result<Image, String> {
    match bytes.get(..2) {
        Some(b"P5") | Some(b"P2") => read_pgm(bytes),
        _ if bytes.starts_with(b"\x89PNG") => read_png(bytes),
        _ => Err("not a PGM (P5/P2) or PNG image".to_owned()),
    }
}

/// PGM, binary (P5, 8 or 16 bits) or plain (P2), with `#` comments in the header.
fn read_pgm(bytes: &[u8]) -> Result<Image, String> {
    let plain = &bytes[..2] == b"P2";
    let mut pos = 2;
    let mut header = [0usize; 3];
    for field in &mut header {
        loop {
            while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
                pos += 1;
            }
            if pos < bytes.len() && bytes[pos] == b'#' {
                while pos < bytes.len() && bytes[pos] != b'\n' {
                    pos += 1;
                }
            } else {
                break;
            }
        }
        let start = pos;
        while pos < bytes.len() && bytes[pos].is_ascii_digit() {
            pos += 1;
        }
        *field = std::str::from_utf8(&bytes[start..pos])
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or("corrupt PGM header: expected width, height and maximum value")?;
    }
    let [width, height, maxval] = header;
    if width == 0 || height == 0 || maxval == 0 || maxval > 65535 {
        return Err(format!("corrupt PGM header: {width} × {height}, maximum {maxval}"));
    }
    let n = width * height;
    let values: Vec<f64> = if plain {
        let text = std::str::from_utf8(&bytes[pos..]).map_err(|_| "corrupt P2 data: not text")?;
        let v: Result<Vec<f64>, _> = text.split_ascii_whitespace().take(n).map(str::parse::<f64>).collect();
        let v = v.map_err(|_| "corrupt P2 data: a pixel is not a number")?;
        if v.len() < n {
            return Err(format!(
                "truncated: {width} × {height} = {n} pixels expected, {} found",
                v.len()
            ));
        }
        v
    } else {
        let data = bytes.get(pos + 1..).unwrap_or(&[]); // one whitespace byte ends the header
        let size = if maxval > 255 { 2 } else { 1 };
        if data.len() < n * size {
            return Err(format!(
                "truncated: {width} × {height} = {n} pixels expected, {} found",
                data.len() / size
            ));
        }
        if size == 1 {
            data[..n].iter().map(|&b| f64::from(b)).collect()
        } else {
            data[..2 * n]
                .chunks(2)
                .map(|c| f64::from(u16::from_be_bytes([c[0], c[1]])))
                .collect()
        }
    };
    let maxval = maxval as f64;
    Ok(Image {
        width,
        height,
        shade: values.iter().map(|v| (v / maxval).min(1.0)).collect(),
        opaque: vec![true; n],
    })
}

fn read_png(bytes: &[u8]) -> Result<Image, String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(|e| format!("corrupt PNG: {e}"))?;
    let mut buf = vec![0; reader.output_buffer_size().ok_or("PNG too large")?];
    let info = reader.next_frame(&mut buf).map_err(|e| format!("corrupt PNG: {e}"))?;
    let (width, height) = (info.width as usize, info.height as usize);
    let channels = info.color_type.samples();
    let has_alpha = matches!(info.color_type, png::ColorType::GrayscaleAlpha | png::ColorType::Rgba);
    let colour = channels - usize::from(has_alpha);
    let (mut shade, mut opaque) = (Vec::with_capacity(width * height), Vec::with_capacity(width * height));
    for row in buf[..info.buffer_size()].chunks(info.line_size).take(height) {
        for px in row.chunks(channels).take(width) {
            shade.push(px[..colour].iter().map(|&v| f64::from(v)).sum::<f64>() / (255.0 * colour as f64));
            opaque.push(!has_alpha || px[channels - 1] == 255);
        }
    }
    Ok(Image {
        width,
        height,
        shade,
        opaque,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(dir: &Path, yaml: &str, image: &[u8]) -> Result<OccupancyGrid, LoadError> {
        std::fs::write(dir.join("m.pgm"), image).unwrap();
        std::fs::write(dir.join("m.yaml"), yaml).unwrap();
        load(&dir.join("m.yaml"), true)
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("utilitor-map-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    const YAML: &str = "image: m.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

    #[test]
    fn image_row_zero_is_the_top_and_thresholds_classify() {
        // 3 × 2, plain PGM with a comment. Top row: black (occupied), mid grey (unknown), white.
        let d = tmp("rows");
        let m = map(&d, YAML, b"P2\n# a comment\n3 2\n255\n0 128 255\n255 255 255\n").unwrap();
        // grid row 1 is image row 0
        assert_eq!(&m.data[3..6], &[100, -1, 0]);
        assert_eq!(&m.data[0..3], &[0, 0, 0]);
        // The black pixel, cell (0, 1), spans x ∈ [1, 1.5], y ∈ [2.5, 3].
        assert_eq!(m.cell_at(crate::math::Vec2::new(1.2, 2.7)), Some((0, 1)));
        let negated = map(
            &d,
            &YAML.replace("negate: 0", "negate: 1"),
            b"P5\n3 2\n255\n\x00\x80\xff\xff\xff\xff",
        )
        .unwrap();
        assert_eq!(&negated.data[3..6], &[0, -1, 100]);
    }

    #[test]
    fn scale_and_raw_modes() {
        let d = tmp("modes");
        // p = 1 − 100/255 = 0.608: between the thresholds → round(100·(0.608 − 0.196)/(0.65 − 0.196)) = 91
        let scale = map(&d, &format!("{YAML}mode: scale\n"), b"P2 1 1 255 100").unwrap();
        assert_eq!(scale.data, [91]);
        let raw = map(&d, &format!("{YAML}mode: raw\n"), b"P2 2 1 255 100 200").unwrap();
        assert_eq!(raw.data, [100, -1]);
    }

    #[test]
    fn bad_maps_say_what_is_wrong() {
        let d = tmp("bad");
        let e = map(&d, YAML, b"P5\n4 4\n255\n\x00\x00").unwrap_err().to_string();
        assert!(
            e.contains("m.yaml:1:8: image:") && e.contains("truncated: 4 × 4 = 16 pixels expected, 2 found"),
            "{e}"
        );
        let e = map(&d, YAML, b"GIF89a").unwrap_err().to_string();
        assert!(e.contains("not a PGM (P5/P2) or PNG image"), "{e}");
        let e = map(
            &d,
            &YAML.replace("free_thresh: 0.196", "free_thresh: 0.7"),
            b"P2 1 1 255 0",
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("free_thresh: must be below occupied_thresh (0.65), got 0.7"),
            "{e}"
        );
        let e = map(
            &d,
            &YAML.replace("resolution: 0.5", "resolution: -0.05"),
            b"P2 1 1 255 0",
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("m.yaml:2:13: resolution: must be > 0, got -0.05"),
            "{e}"
        );
        let e = map(&d, &YAML.replace("image: m.pgm", "image: gone.pgm"), b"P2 1 1 255 0").unwrap_err();
        assert!(e.to_string().contains("no such image file"), "{e}");
    }
}

//! Measured ommatidia: CSV `x,y,z[,nx,ny,nz[,r]]` (header optional, or named columns in any order)
//! or a CompoundRay `.eye` file (`x y z dx dy dz acceptance_angle focal_offset` per line, in mm; the
//! last two are not used by this optical model but are kept, so that an export gives them back).

use glam::DVec3;
use std::path::{Path, PathBuf};

/// One imported lens before it is projected onto the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportedLens {
    pub position: DVec3,
    /// Optical axis, if the file gives one.
    pub axis: Option<DVec3>,
    /// Lens radius, if the file gives one.
    pub radius: Option<f64>,
    /// CompoundRay's acceptance angle (radians) and focal-point offset, if the file gives them.
    pub compound_ray: Option<[f64; 2]>,
    /// The rhabdomere pattern's x axis (unit) and mirror (±1), if the file gives them (CSV columns
    /// `ox,oy,oz[,mirror]`, as `bake --export-csv` writes them).
    pub orientation: Option<(DVec3, f64)>,
    /// The line of the file it was read from (1-based), for error messages.
    pub line: usize,
}

/// What went wrong reading a lens file.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: line {line}: {detail}")]
    Parse {
        path: PathBuf,
        line: usize,
        detail: String,
    },
    #[error("{path}: no lenses in the file")]
    Empty { path: PathBuf },
}

/// Whether `path` names a CompoundRay `.eye` file (any case), whose lengths are millimetres.
pub fn is_eye_file(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("eye"))
}

/// Reads a lens file; the format follows the extension (`.eye` is CompoundRay, anything else CSV).
pub fn read_lenses(path: &Path) -> Result<Vec<ImportedLens>, ImportError> {
    let bytes = std::fs::read(path).map_err(|source| ImportError::Io {
        path: path.into(),
        source,
    })?;
    parse_lenses(path, &bytes)
}

/// Parses a lens file's bytes; `path` chooses the format (as [`read_lenses`]) and names the file in
/// errors.
pub fn parse_lenses(path: &Path, bytes: &[u8]) -> Result<Vec<ImportedLens>, ImportError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        parse_error(path, line, "not UTF-8 text")
    })?;
    let lenses = if is_eye_file(path) {
        parse_eye(path, text)?
    } else {
        parse_csv(path, text)?
    };
    if lenses.is_empty() {
        return Err(ImportError::Empty { path: path.into() });
    }
    Ok(lenses)
}

fn parse_error(path: &Path, line: usize, detail: impl Into<String>) -> ImportError {
    ImportError::Parse {
        path: path.into(),
        line,
        detail: detail.into(),
    }
}

fn numbers(path: &Path, line: usize, fields: &[&str]) -> Result<Vec<f64>, ImportError> {
    fields
        .iter()
        .map(|f| {
            f.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    parse_error(path, line, format!("'{}' is not a finite number", f.trim()))
                })
        })
        .collect()
}

fn axis_from(v: &[f64], path: &Path, line: usize) -> Result<DVec3, ImportError> {
    let axis = DVec3::new(v[0], v[1], v[2]);
    let length = axis.length();
    if length < 1e-12 {
        return Err(parse_error(path, line, "the axis has zero length"));
    }
    // An axis already unit to the file's own precision is kept as written, so that an export can
    // give it back digit for digit.
    Ok(if (length - 1.0).abs() < 1e-9 {
        axis
    } else {
        axis / length
    })
}

fn parse_eye(path: &Path, text: &str) -> Result<Vec<ImportedLens>, ImportError> {
    let mut lenses = Vec::new();
    for (k, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 8 {
            return Err(parse_error(
                path,
                k + 1,
                format!(
                    "a .eye line has 8 values (x y z dx dy dz acceptance focal_offset), found {}",
                    fields.len()
                ),
            ));
        }
        let v = numbers(path, k + 1, &fields)?;
        let axis = axis_from(&v[3..6], path, k + 1)?;
        if v[6] <= 0.0 {
            return Err(parse_error(
                path,
                k + 1,
                format!("the acceptance angle must be positive, not {}", v[6]),
            ));
        }
        lenses.push(ImportedLens {
            position: DVec3::new(v[0], v[1], v[2]),
            axis: Some(axis),
            radius: None,
            compound_ray: Some([v[6], v[7]]),
            orientation: None,
            line: k + 1,
        });
    }
    Ok(lenses)
}

/// Column positions of x, y, z and the optional nx, ny, nz, r, ox, oy, oz, mirror.
struct Columns {
    position: [usize; 3],
    axis: Option<[usize; 3]>,
    radius: Option<usize>,
    orientation: Option<[usize; 3]>,
    mirror: Option<usize>,
    /// How many fields each row has (the header's count; `None` without a header).
    width: Option<usize>,
}

fn parse_csv(path: &Path, text: &str) -> Result<Vec<ImportedLens>, ImportError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .peekable();
    let split = |l: &str| -> Vec<String> {
        l.split(',')
            .map(|f| f.trim().to_ascii_lowercase())
            .collect()
    };
    let mut columns = None;
    if let Some((k, first)) = lines.peek().copied() {
        let fields = split(first);
        if fields.iter().any(|f| f.parse::<f64>().is_err()) {
            let find = |names: &[&str]| fields.iter().position(|f| names.contains(&f.as_str()));
            let position = [find(&["x", "px"]), find(&["y", "py"]), find(&["z", "pz"])];
            let [Some(x), Some(y), Some(z)] = position else {
                return Err(parse_error(
                    path,
                    k + 1,
                    "the header names no x, y and z columns",
                ));
            };
            let axis = match [
                find(&["nx", "dx", "ax"]),
                find(&["ny", "dy", "ay"]),
                find(&["nz", "dz", "az"]),
            ] {
                [Some(a), Some(b), Some(c)] => Some([a, b, c]),
                _ => None,
            };
            columns = Some(Columns {
                position: [x, y, z],
                axis,
                radius: find(&["r", "radius"]),
                orientation: match [find(&["ox"]), find(&["oy"]), find(&["oz"])] {
                    [Some(a), Some(b), Some(c)] => Some([a, b, c]),
                    _ => None,
                },
                mirror: find(&["mirror"]),
                width: Some(fields.len()),
            });
            lines.next();
        }
    }
    let mut lenses = Vec::new();
    for (k, line) in lines {
        let fields: Vec<&str> = line.split(',').collect();
        let v = numbers(path, k + 1, &fields)?;
        let cols = match &columns {
            Some(c) => c,
            None => match v.len() {
                3 | 6 | 7 => &Columns {
                    position: [0, 1, 2],
                    axis: (v.len() >= 6).then_some([3, 4, 5]),
                    radius: (v.len() == 7).then_some(6),
                    orientation: None,
                    mirror: None,
                    width: None,
                },
                n => {
                    return Err(parse_error(
                        path,
                        k + 1,
                        format!("expected 3, 6 or 7 values (x,y,z[,nx,ny,nz[,r]]), found {n}"),
                    ))
                }
            },
        };
        if let Some(width) = cols.width.filter(|w| *w != v.len()) {
            return Err(parse_error(
                path,
                k + 1,
                format!("the header names {width} columns, this row has {}", v.len()),
            ));
        }
        let get = |c: usize| {
            v.get(c)
                .copied()
                .ok_or_else(|| parse_error(path, k + 1, format!("missing column {}", c + 1)))
        };
        let position = DVec3::new(
            get(cols.position[0])?,
            get(cols.position[1])?,
            get(cols.position[2])?,
        );
        let axis = match cols.axis {
            Some(a) => Some(axis_from(
                &[get(a[0])?, get(a[1])?, get(a[2])?],
                path,
                k + 1,
            )?),
            None => None,
        };
        let radius = match cols.radius {
            Some(r) => Some(get(r)?)
                .filter(|r| *r > 0.0)
                .map(Some)
                .unwrap_or_else(|| None),
            None => None,
        };
        if cols.radius.is_some() && radius.is_none() {
            return Err(parse_error(path, k + 1, "the radius must be positive"));
        }
        let orientation = match cols.orientation {
            Some(o) => {
                let x = DVec3::new(get(o[0])?, get(o[1])?, get(o[2])?);
                if x.length() <= 1e-12 {
                    return Err(parse_error(
                        path,
                        k + 1,
                        "the orientation (ox,oy,oz) has zero length",
                    ));
                }
                let mirror = match cols.mirror {
                    Some(m) => get(m)?,
                    None => 1.0,
                };
                if mirror != 1.0 && mirror != -1.0 {
                    return Err(parse_error(
                        path,
                        k + 1,
                        format!("the mirror is {mirror}; it must be 1 or -1"),
                    ));
                }
                Some((x.normalize(), mirror))
            }
            None => None,
        };
        lenses.push(ImportedLens {
            position,
            axis,
            radius,
            compound_ray: None,
            orientation,
            line: k + 1,
        });
    }
    Ok(lenses)
}

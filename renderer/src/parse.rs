//! The text forms of vectors, colours, cell counts and sizes — `X,Y,Z`, `R,G,B`, `NU,NV`, `WxH` —
//! that `render`'s flags and the viewer's flags and fields share. Each returns a message naming
//! the text it could not read.

use glam::DVec3;

fn numbers(text: &str, n: usize) -> Result<Vec<f64>, String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("'{text}': {e}"))?;
    if v.len() != n || v.iter().any(|x| !x.is_finite()) {
        return Err(format!(
            "'{text}': expected {n} comma-separated finite numbers"
        ));
    }
    Ok(v)
}

pub fn parse_vec3(text: &str) -> Result<DVec3, String> {
    numbers(text, 3).map(|v| DVec3::new(v[0], v[1], v[2]))
}

pub fn parse_color(text: &str) -> Result<[f32; 3], String> {
    let v = numbers(text, 3)?;
    if v.iter().any(|c| !(0.0..=1.0).contains(c)) {
        return Err(format!("'{text}': colour components must lie in [0, 1]"));
    }
    Ok([v[0] as f32, v[1] as f32, v[2] as f32])
}

pub fn parse_cells(text: &str) -> Result<(u32, u32), String> {
    let v = numbers(text, 2)?;
    let ok = |x: f64| x.fract() == 0.0 && (1.0..=1e6).contains(&x);
    if !(ok(v[0]) && ok(v[1])) {
        return Err(format!(
            "'{text}': expected two whole numbers of cells, 1 to 1000000"
        ));
    }
    Ok((v[0] as u32, v[1] as u32))
}

pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let parts: Vec<&str> = text.split('x').collect();
    let parse = |t: &str| t.parse::<u32>().ok().filter(|v| (1..=16384).contains(v));
    match parts[..] {
        [s] => parse(s).map(|s| (s, s)),
        [w, h] => parse(w).zip(parse(h)),
        _ => None,
    }
    .ok_or_else(|| format!("'{text}': expected WxH or N, each 1 to 16384"))
}

//! sRGB encoding and luminance, shared by the CPU tracer, the statistics and the comparisons.

/// Linear to sRGB-encoded 8 bits, as an sRGB render target stores it.
pub fn encode_srgb(linear: f64) -> u8 {
    let c = linear.clamp(0.0, 1.0);
    let s = if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// sRGB-encoded 8 bits to linear.
pub fn decode_srgb(encoded: u8) -> f64 {
    let s = encoded as f64 / 255.0;
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// Luminance (Rec. 709 weights) of a linear RGB colour.
pub fn linear_luminance(rgb: [f32; 3]) -> f64 {
    0.2126 * rgb[0] as f64 + 0.7152 * rgb[1] as f64 + 0.0722 * rgb[2] as f64
}

/// Linear luminance (Rec. 709 weights) of an sRGB-encoded pixel.
pub fn luminance(rgba: &[u8]) -> f64 {
    let [r, g, b] = [0, 1, 2].map(|k| decode_srgb(rgba[k]));
    0.2126 * r + 0.7152 * g + 0.0722 * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_every_code() {
        for v in 0..=255u8 {
            assert_eq!(encode_srgb(decode_srgb(v)), v);
        }
    }
}

//! The ground's procedural texture: tileable value noise made at start-up (no image file, so
//! nothing with a licence to ask about), sampled in world coordinates by the shader to grain
//! the asphalt, mottle the grass and speckle the gravel. Its mipmaps average the noise away
//! with distance, so the far ground keeps its plain colour instead of shimmering.

/// The texture's side, texels.
pub(crate) const DETAIL_TEXELS: u32 = 256;

/// A 32-bit hash of a lattice point and a channel (a few rounds of multiply and xor-shift):
/// the same noise on every machine.
fn hash(x: u32, y: u32, channel: u32) -> u32 {
    let mut h = x
        .wrapping_mul(0x8da6_b343)
        .wrapping_add(y.wrapping_mul(0xd816_3841))
        .wrapping_add(channel.wrapping_mul(0xcb1a_b31f));
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297a_2d39);
    h ^= h >> 15;
    h
}

/// Value noise at texel (`x`, `y`) of the tile with `cells` lattice cells across it (wrapping,
/// so the tile repeats seamlessly), 0 to 1, smoothly interpolated.
fn value_noise(x: u32, y: u32, cells: u32, channel: u32) -> f32 {
    let per_cell = DETAIL_TEXELS as f32 / cells as f32;
    let (fx, fy) = (x as f32 / per_cell, y as f32 / per_cell);
    let (cx, cy) = (fx.floor() as u32, fy.floor() as u32);
    let (tx, ty) = (fx - cx as f32, fy - cy as f32);
    let smooth = |t: f32| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (smooth(tx), smooth(ty));
    let at = |i: u32, j: u32| (hash(i % cells, j % cells, channel) >> 8) as f32 / 16_777_216.0;
    let top = at(cx, cy) * (1.0 - sx) + at(cx + 1, cy) * sx;
    let bottom = at(cx, cy + 1) * (1.0 - sx) + at(cx + 1, cy + 1) * sx;
    top * (1.0 - sy) + bottom * sy
}

/// The texture's levels, largest first, as RGBA8: red the fine grain (64 cells across, and a
/// speckle of single texels), green blotches (8 cells and 16, summed); blue and alpha unused.
/// Each smaller level is the average of four texels of the one before.
pub(crate) fn levels() -> Vec<Vec<u8>> {
    let n = DETAIL_TEXELS;
    let mut base = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let speckle = (hash(x, y, 7) >> 8) as f32 / 16_777_216.0;
            let fine = 0.6 * value_noise(x, y, 64, 1) + 0.4 * speckle;
            let blotch = 0.65 * value_noise(x, y, 8, 2) + 0.35 * value_noise(x, y, 16, 3);
            let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
            base.extend_from_slice(&[byte(fine), byte(blotch), 128, 255]);
        }
    }
    let mut levels = vec![base];
    let mut side = n;
    while side > 1 {
        let half = side / 2;
        let above = levels.last().map(Vec::as_slice).unwrap_or(&[]);
        let mut level = Vec::with_capacity((half * half * 4) as usize);
        for y in 0..half {
            for x in 0..half {
                for c in 0..4 {
                    let texel = |dx: u32, dy: u32| {
                        u32::from(above[(((2 * y + dy) * side + 2 * x + dx) * 4 + c) as usize])
                    };
                    let sum = texel(0, 0) + texel(1, 0) + texel(0, 1) + texel(1, 1);
                    level.push(((sum + 2) / 4) as u8);
                }
            }
        }
        levels.push(level);
        side = half;
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_tiles_seamlessly_averages_a_half_and_its_mipmaps_end_in_one_texel() {
        let levels = levels();
        assert_eq!(levels.len(), 9, "256 down to 1");
        assert_eq!(levels.last().map(Vec::len), Some(4));
        let n = DETAIL_TEXELS;
        // Across the tile's edge the noise goes on as within it: no seam.
        for channel in [1, 2] {
            for y in (0..n).step_by(17) {
                let across =
                    (value_noise(n - 1, y, 8, channel) - value_noise(0, y, 8, channel)).abs();
                let within = (value_noise(1, y, 8, channel) - value_noise(0, y, 8, channel)).abs();
                assert!(
                    across < within + 0.05,
                    "channel {channel}, row {y}: {across} against {within}"
                );
            }
        }
        // The smallest level, the whole tile's average, is about half: textured ground keeps
        // its colour on average.
        let mean = levels.last().unwrap();
        for (c, &byte) in mean.iter().take(2).enumerate() {
            let v = f32::from(byte) / 255.0;
            assert!((v - 0.5).abs() < 0.08, "channel {c}: {v}");
        }
    }
}

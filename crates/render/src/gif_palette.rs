//! One 256-colour palette for a whole GIF clip, and a cached nearest-colour lookup.
//!
//! The palette itself is color_quant's NeuQuant (the crate the `gif` crate uses); what is
//! written here is only the reuse. `gif::Frame::from_rgb_speed` trains a new NeuQuant network
//! on every frame and then searches it for each of the frame's pixels: at 1280×720 that was
//! the largest single cost of a GIF clip (it ran beside the renderer on the second core).
//! A clip of this program shows the same parts in the same light all through, and its
//! changing colours (the pressures) come from one colour map, so one palette trained on
//! the first frame plus that colour map (at the light levels the shading gives it) serves
//! every frame, and a lookup table over 6 bits a channel answers each pixel in one read.
//! The frames then share the GIF's global palette (the file is smaller, too).

use hydropos_scene::colormap::viridis_srgb;

/// Bits kept of each channel for the lookup (the palette has 256 entries, so finer keys
/// would not change which entry is nearest by more than a step of the palette).
const BITS: u32 = 6;
const UNSET: u16 = u16::MAX;

pub struct GifPalette {
    nq: color_quant::NeuQuant,
    /// Palette index by the pixel's top `BITS` bits of r, g, b; `UNSET` until asked.
    lut: Vec<u16>,
}

impl GifPalette {
    /// Trains the palette on `first` (RGB, 3 bytes a pixel) and the pressure colour map.
    pub fn train(first: &[u8]) -> Self {
        let mut training = Vec::with_capacity(first.len() / 3 * 4 + 64 * 8 * 300 * 4);
        for p in first.chunks_exact(3) {
            training.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
        // The colour map in steps, lit from a third to full: every pressure a part may show
        // later, weighted like a small part of the picture (300 pixels each).
        for i in 0..64 {
            let c = viridis_srgb(i as f64 / 63.0);
            for shade in [0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.93, 1.0] {
                let px = c.map(|v| (v * shade * 255.0).round().clamp(0.0, 255.0) as u8);
                for _ in 0..300 {
                    training.extend_from_slice(&[px[0], px[1], px[2], 255]);
                }
            }
        }
        // Speed 10 of 1..30: the gif crate's own compromise, paid once per clip here.
        let nq = color_quant::NeuQuant::new(10, 256, &training);
        Self {
            nq,
            lut: vec![UNSET; 1 << (3 * BITS)],
        }
    }

    /// The palette as r, g, b bytes (256 entries), for the GIF's global colour table.
    pub fn rgb(&self) -> Vec<u8> {
        self.nq.color_map_rgb()
    }

    /// The palette index of each pixel of an RGB frame.
    pub fn indices(&mut self, rgb: &[u8]) -> Vec<u8> {
        let shift = 8 - BITS;
        rgb.chunks_exact(3)
            .map(|p| {
                let key = ((p[0] as usize >> shift) << (2 * BITS))
                    | ((p[1] as usize >> shift) << BITS)
                    | (p[2] as usize >> shift);
                let slot = &mut self.lut[key];
                if *slot == UNSET {
                    // the middle of the key's cell, so every pixel of the cell gets the same
                    let mid = |v: u8| (v >> shift << shift) | (1 << (shift - 1));
                    *slot = self.nq.index_of(&[mid(p[0]), mid(p[1]), mid(p[2]), 255]) as u16;
                }
                *slot as u8
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_maps_close_to_itself() {
        // a gradient and the colour map: each pixel's palette colour is near the pixel
        let (w, h) = (256usize, 64usize);
        let mut rgb = Vec::with_capacity(w * h * 3);
        for y in 0..h {
            for x in 0..w {
                let c = viridis_srgb(x as f64 / 255.0).map(|v| (v * 255.0) as u8);
                if y < 32 {
                    rgb.extend_from_slice(&c);
                } else {
                    rgb.extend_from_slice(&[x as u8, x as u8, x as u8]);
                }
            }
        }
        let mut pal = GifPalette::train(&rgb);
        let idx = pal.indices(&rgb);
        let table = pal.rgb();
        assert_eq!(table.len(), 256 * 3);
        let (mut worst, mut sum) = (0i32, 0i64);
        for (p, &i) in rgb.chunks_exact(3).zip(&idx) {
            let q = &table[i as usize * 3..i as usize * 3 + 3];
            for c in 0..3 {
                let d = (p[c] as i32 - q[c] as i32).abs();
                worst = worst.max(d);
                sum += d as i64;
            }
        }
        // 256 entries for 256 greys and the colour map: a few steps off on average
        let mean = sum as f64 / rgb.len() as f64;
        assert!(mean <= 4.0, "a channel is off by {mean} on average");
        assert!(worst <= 24, "a channel is off by {worst}");
        // the same pixel always gets the same index
        assert_eq!(pal.indices(&rgb), idx);
    }
}

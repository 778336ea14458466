//! Images larger than the device's largest 2D image, rendered in tiles and stitched.
//!
//! A tile is the same scene seen through an off-centre projection: the full image's projection
//! followed by a scale and a translation of clip x and y that map the tile's rectangle of the
//! full image's normalized device coordinates onto the whole viewport. The tile's pixel
//! (i, j) then samples exactly where the full image's pixel (x₀ + i, y₀ + j) does (pixel centres
//! at + 0.5 in both), so a stitched image equals the direct render up to the rounding of f32
//! clip coordinates (in the tests: at most one 8-bit step, or 6e-6 in float, on a few pixels).
//! The outline pass (`shaders/outline.vert`) pushes along the screen-space derivative of the
//! projected normal, which a tile's translation cancels out of, so outlines stitch too.

use crate::image::{FloatImage, Rendered, Srgb8Image};
use crate::render::{AovImages, Frame, RenderError, RenderOptions, Renderer, TargetFormat, budget};
use crate::scene::{Region, Scene};

/// The tile size used when an image exceeds the device's limit and no `--tile` was given.
pub const DEFAULT_TILE: u32 = 4096;

/// The tiles of a `width` × `height` image, `tile` × `tile` pixels at most, row by row.
pub fn regions(width: u32, height: u32, tile: u32) -> Vec<Region> {
    let (tw, th) = (tile.max(1), tile.max(1));
    let mut out = Vec::new();
    for y in (0..height).step_by(th as usize) {
        for x in (0..width).step_by(tw as usize) {
            out.push(Region {
                x,
                y,
                width: tw.min(width - x),
                height: th.min(height - y),
                full_width: width,
                full_height: height,
            });
        }
    }
    out
}

/// Why a tiled render could not be done.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TileError {
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Write(#[from] crate::image::ImageIoError),
}

/// The tile size a render of `scene` needs: `None` when the whole frame fits the device (its
/// size within the largest 2D image, its attachments within the largest heap), else the largest
/// of 4096, 2048, … (at most the device's largest image) whose attachments fit.
pub fn automatic_tile(
    renderer: &Renderer,
    scene: &Scene,
    options: RenderOptions,
) -> Result<Option<u32>, RenderError> {
    let (width, height) = (scene.image.width, scene.image.height);
    let msaa = scene.image.msaa;
    let depth_copy = budget::copies_depth(scene, options);
    match renderer.check_size(width, height, options, msaa, depth_copy) {
        Ok(()) => return Ok(None),
        Err(RenderError::ImageTooLarge { .. } | RenderError::OutOfMemory { .. }) => {}
        Err(other) => return Err(other),
    }
    let max = renderer.device().limits().max_image_dimension_2d;
    let mut tile = DEFAULT_TILE.min(max);
    loop {
        match renderer.check_size(tile.min(width), tile.min(height), options, msaa, depth_copy) {
            Ok(()) => return Ok(Some(tile)),
            Err(e) if tile <= 64 => return Err(e),
            Err(_) => tile /= 2,
        }
    }
}

/// Checks every tile of `regions` against the device before the first is allocated.
fn check_tiles(
    renderer: &Renderer,
    scene: &Scene,
    options: RenderOptions,
    regions: &[Region],
) -> Result<(), RenderError> {
    let depth_copy = budget::copies_depth(scene, options);
    for r in regions {
        renderer.check_size(r.width, r.height, options, scene.image.msaa, depth_copy)?;
    }
    Ok(())
}

/// Renders `scene` as [`Renderer::render_frame`] does, in tiles of at most `tile` pixels, or,
/// with `None`, directly when it fits the device and in [`automatic_tile`]s when it does not.
pub fn render(
    renderer: &mut Renderer,
    scene: &Scene,
    options: RenderOptions,
    tile: Option<u32>,
) -> Result<Frame, TileError> {
    let max = renderer.device().limits().max_image_dimension_2d;
    let tile = match tile {
        Some(tile) => tile.min(max),
        None => match automatic_tile(renderer, scene, options)? {
            Some(tile) => tile,
            None => return Ok(renderer.render_frame(scene, options)?),
        },
    };
    render_tiled(renderer, scene, options, tile)
}

/// Renders `scene` tile by tile and stitches the tiles; refuses before allocating when the
/// stitched image would not fit in host memory.
pub fn render_tiled(
    renderer: &mut Renderer,
    scene: &Scene,
    options: RenderOptions,
    tile: u32,
) -> Result<Frame, TileError> {
    let (width, height) = (scene.image.width, scene.image.height);
    let whole = budget::estimate(scene, options, width, height)?;
    budget::check_host(scene, &whole)?;
    let pixels = u64::from(width) * u64::from(height);
    let regions = regions(width, height, tile);
    check_tiles(renderer, scene, options, &regions)?;
    let pixel_count = pixels as usize;
    let float = || FloatImage {
        width,
        height,
        pixels: vec![[0.0; 4]; pixel_count],
    };
    let mut color = match options.format {
        TargetFormat::Srgb8 => Rendered::Srgb8(Srgb8Image {
            width,
            height,
            pixels: vec![[0; 4]; pixel_count],
        }),
        TargetFormat::Float32 => Rendered::Float(float()),
    };
    let mut aovs = options.aovs.then(|| AovImages {
        position: float(),
        normal: float(),
        emission: float(),
        ambient: float(),
        diffuse: float(),
        specular: float(),
        cosines: float(),
    });
    for region in regions {
        let frame = renderer.prepare_region(scene, options, Some(region))?;
        renderer.draw(&frame)?;
        let part = frame.read();
        match (&mut color, &part.color) {
            (Rendered::Srgb8(full), Rendered::Srgb8(tile)) => {
                paste(&mut full.pixels, width, &tile.pixels, region)
            }
            (Rendered::Float(full), Rendered::Float(tile)) => {
                paste(&mut full.pixels, width, &tile.pixels, region)
            }
            _ => unreachable!("a tile has the format of its frame"),
        }
        if let (Some(full), Some(tile)) = (&mut aovs, &part.aovs) {
            for (full, tile) in full.images_mut().into_iter().zip(tile.images()) {
                paste(&mut full.pixels, width, &tile.pixels, region);
            }
        }
    }
    Ok(Frame { color, aovs })
}

/// Renders `scene` in tiles of at most `tile` pixels straight into the PNG at `path`, one band
/// of tiles at a time: host memory holds one band (the image's width × one tile's height),
/// however tall the image. Same pixels as [`render_tiled`]; the file is RGBA (the rows are
/// written before all alpha is known). `options` are an 8-bit frame's with no per-term images
/// (others are drawn as 8-bit colour only).
pub fn render_png_streamed(
    renderer: &mut Renderer,
    scene: &Scene,
    options: RenderOptions,
    tile: u32,
    path: &std::path::Path,
    text: &[(&str, String)],
    compression: crate::image::PngCompression,
) -> Result<(), TileError> {
    let options = RenderOptions {
        format: TargetFormat::Srgb8,
        aovs: false,
        ..options
    };
    let (width, height) = (scene.image.width, scene.image.height);
    let mut band = budget::estimate(scene, options, width, tile.min(height))?;
    band.frame = format!(
        "one band ({width}x{}) of the {width}x{height} image",
        tile.min(height)
    );
    budget::check_host(scene, &band)?;
    let regions = regions(width, height, tile);
    check_tiles(renderer, scene, options, &regions)?;
    let mut png = crate::image::PngStream::begin(path, width, height, text, compression)?;
    for row in regions.chunk_by(|a, b| a.y == b.y) {
        let band_height = row[0].height;
        let mut pixels = vec![[0u8; 4]; width as usize * band_height as usize];
        for &region in row {
            let frame = renderer.prepare_region(scene, options, Some(region))?;
            renderer.draw(&frame)?;
            let Rendered::Srgb8(part) = frame.read().color else {
                unreachable!("an 8-bit frame reads back bytes");
            };
            let in_band = Region { y: 0, ..region };
            paste(&mut pixels, width, &part.pixels, in_band);
        }
        png.write_rows(&pixels)?;
    }
    png.finish()?;
    Ok(())
}

/// Copies a tile's rows into the full image's.
fn paste<T: Copy>(full: &mut [T], full_width: u32, tile: &[T], region: Region) {
    let (w, fw) = (region.width as usize, full_width as usize);
    for (row, src) in tile.chunks_exact(w).enumerate() {
        let start = (region.y as usize + row) * fw + region.x as usize;
        full[start..start + w].copy_from_slice(src);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tiles_cover_the_image_once() {
        let tiles = regions(131, 70, 64);
        assert_eq!(tiles.len(), 3 * 2);
        let area: u32 = tiles.iter().map(|r| r.width * r.height).sum();
        assert_eq!(area, 131 * 70);
        assert_eq!((tiles[2].x, tiles[2].width), (128, 3));
        assert_eq!((tiles[5].y, tiles[5].height), (64, 6));
    }

    /// A point that lands on full-image pixel centre (px, py) lands on the tile's pixel centre
    /// (px − x₀, py − y₀).
    #[test]
    fn a_tile_projection_selects_its_rectangle() {
        use crate::scene::Camera;
        use glam::DVec4;
        let camera = Camera::default();
        let (fw, fh) = (300u32, 200u32);
        let full = camera.frame_projection(fw, fh, None);
        let region = Region {
            x: 128,
            y: 64,
            width: 64,
            height: 50,
            full_width: fw,
            full_height: fh,
        };
        let tile = camera.frame_projection(0, 0, Some(region));
        let p = DVec4::new(0.3, -0.2, -2.0, 1.0);
        let (a, b) = (full * p, tile * p);
        let fx = (a.x / a.w + 1.0) * f64::from(fw) / 2.0;
        let fy = (a.y / a.w + 1.0) * f64::from(fh) / 2.0;
        let tx = (b.x / b.w + 1.0) * f64::from(region.width) / 2.0;
        let ty = (b.y / b.w + 1.0) * f64::from(region.height) / 2.0;
        assert!((fx - f64::from(region.x) - tx).abs() < 1e-9, "{fx} {tx}");
        assert!((fy - f64::from(region.y) - ty).abs() < 1e-9, "{fy} {ty}");
        assert!((a.z / a.w - b.z / b.w).abs() < 1e-12);
    }
}

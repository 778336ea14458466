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
use crate::render::{
    AovImages, Frame, PreparedFrame, RenderError, RenderOptions, Renderer, TargetFormat, budget,
};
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
    /// A signal asked the render to stop (`crate::interrupt`); nothing was written.
    #[error("interrupted before the image was complete: nothing written")]
    Interrupted,
    /// The streamed image would not fit on the output's file system.
    #[error(
        "{}: the image needs about {} MiB ({}), but only {} MiB are free in {}",
        crate::escape::path(path),
        crate::host::mib(*needed),
        how,
        crate::host::mib(*free),
        crate::escape::path(folder)
    )]
    DiskFull {
        path: std::path::PathBuf,
        folder: std::path::PathBuf,
        needed: u64,
        how: String,
        free: u64,
    },
}

/// Fails with [`TileError::Interrupted`] once a signal asked for a stop.
fn stop_if_asked() -> Result<(), TileError> {
    if crate::interrupt::requested() {
        return Err(TileError::Interrupted);
    }
    Ok(())
}

/// How a render of a scene goes, decided before anything is allocated by [`plan`]: one frame, or
/// tiles, stitched in host memory or streamed into a PNG one band of tiles at a time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    pub width: u32,
    pub height: u32,
    /// The tiles' size; `None`: one frame.
    pub tile: Option<u32>,
    /// Tiles written into a PNG band by band (host memory holds one band).
    pub streamed: bool,
    /// What the host must hold at once: the meshes, and the frame, the stitched image or one band.
    pub host: budget::Estimate,
}

impl Plan {
    /// The tile size, the whole image's larger side for one frame.
    fn side(&self) -> u32 {
        self.tile.unwrap_or(self.width.max(self.height)).max(1)
    }

    /// How many tiles across and down.
    fn grid(&self) -> (u64, u64) {
        let tile = u64::from(self.side());
        (
            u64::from(self.width).div_ceil(tile),
            u64::from(self.height).div_ceil(tile),
        )
    }

    /// The tile `index` of [`tile_count`](Self::tile_count), row by row (as [`regions`] lists
    /// them, without listing them all: a plan may have billions).
    pub fn region(&self, index: u64) -> Region {
        let across = self.grid().0.max(1);
        let tile = self.side();
        let (x, y) = (
            (index % across) as u32 * tile,
            (index / across) as u32 * tile,
        );
        Region {
            x,
            y,
            width: tile.min(self.width - x),
            height: tile.min(self.height - y),
            full_width: self.width,
            full_height: self.height,
        }
    }

    /// The number of tiles (1 for one frame).
    pub fn tile_count(&self) -> u64 {
        let (across, down) = self.grid();
        across * down
    }

    /// The number of bands (rows of tiles).
    pub fn bands(&self) -> u64 {
        self.grid().1
    }

    /// How many tiles a streamed render renders first, to estimate its time and its file's size
    /// ([`StreamedPng::sample`]); they are kept, and pasted in when their band comes.
    pub fn samples(&self) -> usize {
        let tiles = self.tile_count();
        if !self.streamed || tiles < 4 {
            return 0;
        }
        (tiles / 16).clamp(1, 4) as usize
    }
}

/// Decides how `scene` is rendered under `options` and checks it, before anything is allocated:
/// `render` and `check` both call it. In tiles of at most `tile` pixels when it is given; else
/// one frame when it fits the device (its size within the largest 2D image, its attachments
/// within the largest heap) and the host, and otherwise tiles of the largest of 4096, 2048, …
/// whose attachments fit. With `stream` (the output is a PNG file, no per-term images) a tiled
/// render is streamed: the host holds one band; otherwise the stitched image. The host's memory
/// is checked for that; the device's (its meshes, each tile's size) only with a `renderer`:
/// without one (`check`), the device is taken to hold whatever the host does.
pub fn plan(
    renderer: Option<&Renderer>,
    scene: &Scene,
    options: RenderOptions,
    tile: Option<u32>,
    stream: bool,
) -> Result<Plan, RenderError> {
    let stream = stream && options.format == TargetFormat::Srgb8 && !options.aovs;
    let (width, height) = (scene.image.width, scene.image.height);
    let (msaa, frame_plan) = (scene.image.msaa, budget::frame_plan(scene, options)?);
    let fits_device = |w: u32, h: u32| match renderer {
        Some(r) => r.check_size(w, h, options, msaa, frame_plan),
        None => Ok(()),
    };
    let whole = budget::estimate(scene, options, width, height)?;
    if let Some(r) = renderer {
        budget::check_device_meshes(scene, &whole, r.device().largest_heap())?;
    }
    let max = renderer.map_or(u32::MAX, |r| r.device().limits().max_image_dimension_2d);
    let tile = match tile {
        Some(tile) => Some(tile.clamp(1, max)),
        None => match fits_device(width, height) {
            // A PNG whose whole frame the host cannot hold is streamed in tiles instead.
            Ok(()) if !stream || budget::check_host(scene, &whole).is_ok() => None,
            Ok(()) | Err(RenderError::ImageTooLarge { .. } | RenderError::OutOfMemory { .. }) => {
                let mut tile = DEFAULT_TILE.min(max);
                loop {
                    match fits_device(tile.min(width), tile.min(height)) {
                        Ok(()) => break Some(tile),
                        Err(e) if tile <= 64 => return Err(e),
                        Err(_) => tile /= 2,
                    }
                }
            }
            Err(other) => return Err(other),
        },
    };
    let streamed = stream && tile.is_some();
    let host = match tile.filter(|_| streamed) {
        Some(tile) => {
            let band_height = tile.min(height);
            let mut band = budget::estimate(scene, options, width, band_height)?;
            band.frame = format!("one band ({width}x{band_height}) of the {width}x{height} image");
            band
        }
        None => whole,
    };
    let mut plan = Plan {
        width,
        height,
        tile,
        streamed,
        host,
    };
    // The sample tiles are kept until their band is written.
    if let Some(tile) = tile {
        let kept = plan.samples() as u64 * u64::from(tile.min(width)) * u64::from(tile.min(height));
        plan.host.host += kept * 4;
    }
    budget::check_host(scene, &plan.host)?;
    // Each size of tile there is (at most four: whole, and cut at the right or bottom edge).
    if let Some(tile) = tile {
        let (tw, th) = (tile.min(width), tile.min(height));
        let (rw, rh) = (
            width - (width - 1) / tw * tw,
            height - (height - 1) / th * th,
        );
        for (w, h) in [(tw, th), (rw, th), (tw, rh), (rw, rh)] {
            fits_device(w, h)?;
        }
    }
    Ok(plan)
}

/// Renders `scene` as [`Renderer::render_frame`] does, in tiles of at most `tile` pixels, or,
/// with `None`, directly when it fits the device and in automatic tiles ([`plan`]) when it does
/// not.
pub fn render(
    renderer: &mut Renderer,
    scene: &Scene,
    options: RenderOptions,
    tile: Option<u32>,
) -> Result<Frame, TileError> {
    let plan = plan(Some(renderer), scene, options, tile, false)?;
    render_planned(renderer, scene, options, &plan)
}

/// Renders `scene` into memory as `plan` (from [`plan`], not streamed) says: one frame, or tiles
/// stitched.
pub fn render_planned(
    renderer: &mut Renderer,
    scene: &Scene,
    options: RenderOptions,
    plan: &Plan,
) -> Result<Frame, TileError> {
    match plan.tile {
        None => Ok(renderer.render_frame(scene, options)?),
        Some(tile) => render_tiled(renderer, scene, options, tile),
    }
}

/// Renders `scene` tile by tile and stitches the tiles; refuses before allocating when the
/// stitched image would not fit in host memory. Stops between tiles when a signal asks
/// ([`TileError::Interrupted`]).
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
    let mut frames = TileFrames::default();
    for region in regions {
        stop_if_asked()?;
        let frame = frames.frame(renderer, scene, options, region)?;
        renderer.draw(frame)?;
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
    stop_if_asked()?;
    Ok(Frame { color, aovs })
}

/// Checks every tile of `regions` against the device before the first is allocated.
fn check_tiles(
    renderer: &Renderer,
    scene: &Scene,
    options: RenderOptions,
    regions: &[Region],
) -> Result<(), RenderError> {
    let frame_plan = budget::frame_plan(scene, options)?;
    let mut sizes: Vec<(u32, u32)> = regions.iter().map(|r| (r.width, r.height)).collect();
    sizes.sort_unstable();
    sizes.dedup();
    for (w, h) in sizes {
        renderer.check_size(w, h, options, scene.image.msaa, frame_plan)?;
    }
    Ok(())
}

/// What a streamed render will cost, from the tiles it rendered first ([`StreamedPng::sample`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Forecast {
    pub tiles: u64,
    pub bands: u64,
    /// The tiles it is estimated from (0: none, the render is short).
    pub sampled: usize,
    /// Seconds the whole render should take (rendering and encoding), where there were samples.
    pub seconds: Option<f64>,
    /// Bytes of the PNG, where there were samples: their compressed bytes per pixel × the pixels.
    pub bytes: Option<u64>,
    /// Bytes of the PNG at most (its rows uncompressed).
    pub raw_bytes: u64,
    /// Bytes free on the output's file system, where that can be read.
    pub free: Option<u64>,
}

/// How far a streamed render is, after each band.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub bands_done: u64,
    pub bands: u64,
    pub tiles_done: u64,
    pub tiles: u64,
    pub elapsed: std::time::Duration,
}

/// A streamed render under way: the tiles rendered first for the [`Forecast`], then the file.
pub struct StreamedPng<'a> {
    scene: &'a Scene,
    options: RenderOptions,
    plan: &'a Plan,
    compression: crate::image::PngCompression,
    /// The sample tiles, by their index in the plan's regions.
    kept: Vec<(u64, Srgb8Image)>,
    forecast: Forecast,
}

/// The frames a tiled render draws its tiles with: one prepared frame, pointed at each tile
/// of its size in turn (only the projection changes), prepared again when the size changes.
#[derive(Default)]
struct TileFrames {
    last: Option<PreparedFrame>,
}

impl TileFrames {
    /// A frame of `region` of `scene`.
    fn frame(
        &mut self,
        renderer: &mut Renderer,
        scene: &Scene,
        options: RenderOptions,
        region: Region,
    ) -> Result<&PreparedFrame, RenderError> {
        let reusable = self.last.as_mut().is_some_and(|f| f.set_region(region));
        if !reusable {
            // The last frame's memory goes before the next is allocated.
            self.last = None;
            self.last = Some(renderer.prepare_region(scene, options, Some(region))?);
        }
        Ok(self.last.as_ref().expect("a frame was just prepared"))
    }
}

/// Renders one tile as 8-bit colour.
fn render_tile(
    renderer: &mut Renderer,
    frames: &mut TileFrames,
    scene: &Scene,
    options: RenderOptions,
    region: Region,
) -> Result<Srgb8Image, TileError> {
    let frame = frames.frame(renderer, scene, options, region)?;
    renderer.draw(frame)?;
    let Rendered::Srgb8(part) = frame.read().color else {
        unreachable!("an 8-bit frame reads back bytes");
    };
    Ok(part)
}

impl<'a> StreamedPng<'a> {
    /// Renders the plan's sample tiles (spread over the image) and times and compresses each, to
    /// forecast the render's time and its file's size; `output` is where the file will go (for
    /// its file system's free space). `plan` must be streamed (from [`plan`] with `stream`).
    pub fn sample(
        renderer: &mut Renderer,
        scene: &'a Scene,
        options: RenderOptions,
        plan: &'a Plan,
        output: &std::path::Path,
        compression: crate::image::PngCompression,
    ) -> Result<StreamedPng<'a>, TileError> {
        let options = RenderOptions {
            format: TargetFormat::Srgb8,
            aovs: false,
            ..options
        };
        let (width, height) = (u64::from(plan.width), u64::from(plan.height));
        let (k, tiles) = (plan.samples(), plan.tile_count());
        let mut kept = Vec::with_capacity(k);
        let (mut render_s, mut encode_s, mut bytes, mut pixels) = (0.0, 0.0, 0u64, 0u64);
        let mut frames = TileFrames::default();
        for j in 0..k {
            stop_if_asked()?;
            let index = ((2 * j as u128 + 1) * u128::from(tiles) / (2 * k as u128)) as u64;
            let started = std::time::Instant::now();
            let part = render_tile(renderer, &mut frames, scene, options, plan.region(index))?;
            let rendered = std::time::Instant::now();
            bytes += crate::image::rgba_png_size(&part, compression).map_err(|message| {
                crate::image::ImageIoError::Io {
                    path: output.to_path_buf(),
                    message,
                }
            })?;
            render_s += (rendered - started).as_secs_f64();
            encode_s += rendered.elapsed().as_secs_f64();
            pixels += part.pixels.len() as u64;
            kept.push((index, part));
        }
        let all = (width * height) as f64;
        let per_pixel = |x: f64| x / pixels.max(1) as f64 * all;
        // A filter byte per row, and deflate's stored blocks: 5 bytes per 64 KiB at most (in
        // u128: 4 bytes × 2³² × 2³² pixels overflows u64; saturated where it does).
        let rows = u128::from(width * 4 + 1) * u128::from(height);
        let raw = rows + rows / 65535 * 5;
        let forecast = Forecast {
            tiles,
            bands: plan.bands(),
            sampled: k,
            seconds: (k > 0).then(|| render_s / k as f64 * tiles as f64 + per_pixel(encode_s)),
            // f64 to u64 saturates.
            bytes: (k > 0).then(|| per_pixel(bytes as f64) as u64),
            raw_bytes: u64::try_from(raw).unwrap_or(u64::MAX),
            free: crate::host::free_space(folder_of(output)),
        };
        Ok(StreamedPng {
            scene,
            options,
            plan,
            compression,
            kept,
            forecast,
        })
    }

    /// What the render will cost.
    pub fn forecast(&self) -> &Forecast {
        &self.forecast
    }

    /// Writes the PNG at `path` with `text` chunks, band by band, calling `progress` after each;
    /// refuses first, in one line, when the forecast size does not fit the free space. Between
    /// tiles, and between slices of a band as it is compressed, a signal's request stops it: the
    /// temporary file is removed and nothing is written ([`TileError::Interrupted`]).
    pub fn write(
        self,
        renderer: &mut Renderer,
        path: &std::path::Path,
        text: &[(&str, String)],
        mut progress: impl FnMut(Progress),
    ) -> Result<(), TileError> {
        let forecast = &self.forecast;
        if let (Some(needed), Some(free)) = (forecast.bytes, forecast.free)
            && needed > free
        {
            return Err(TileError::DiskFull {
                path: path.to_path_buf(),
                folder: folder_of(path).to_path_buf(),
                needed,
                how: format!("estimated from {} sample tile(s)", forecast.sampled),
                free,
            });
        }
        stop_if_asked()?;
        let started = std::time::Instant::now();
        let (width, height) = (self.plan.width, self.plan.height);
        let (tiles, bands) = (self.plan.tile_count(), self.plan.bands());
        let across = tiles / bands.max(1);
        let mut kept = self.kept;
        let mut png = crate::image::PngStream::begin(path, width, height, text, self.compression)?;
        // A band is compressed in slices of about 4 MiB, so that a signal waits for one slice.
        let slice_rows = ((4usize << 20) / (width as usize * 4)).max(1);
        let mut index = 0u64;
        let mut frames = TileFrames::default();
        for band in 0..bands {
            let band_height = self.plan.region(band * across).height;
            let mut pixels = vec![[0u8; 4]; width as usize * band_height as usize];
            for _ in 0..across {
                stop_if_asked()?;
                let region = self.plan.region(index);
                let part = match kept.iter().position(|(i, _)| *i == index) {
                    Some(at) => kept.swap_remove(at).1,
                    None => render_tile(renderer, &mut frames, self.scene, self.options, region)?,
                };
                let in_band = Region { y: 0, ..region };
                paste(&mut pixels, width, &part.pixels, in_band);
                index += 1;
            }
            for slice in pixels.chunks(slice_rows * width as usize) {
                stop_if_asked()?;
                png.write_rows(slice)?;
            }
            progress(Progress {
                bands_done: band + 1,
                bands,
                tiles_done: index,
                tiles,
                elapsed: started.elapsed(),
            });
        }
        stop_if_asked()?;
        png.finish()?;
        Ok(())
    }
}

/// The folder a file at `path` is written in.
fn folder_of(path: &std::path::Path) -> &std::path::Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    }
}

/// Renders `scene` in tiles of at most `tile` pixels straight into the PNG at `path`, one band
/// of tiles at a time: host memory holds one band (the image's width × one tile's height),
/// however tall the image. Same pixels as [`render_tiled`]; the file is RGBA (the rows are
/// written before all alpha is known). `options` are an 8-bit frame's with no per-term images
/// (others are drawn as 8-bit colour only). [`StreamedPng`] does the same, with a forecast first
/// and progress after each band.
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
    let plan = plan(Some(renderer), scene, options, Some(tile), true)?;
    let streamed = StreamedPng::sample(renderer, scene, options, &plan, path, compression)?;
    streamed.write(renderer, path, text, |_| {})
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

    #[test]
    fn a_plans_regions_are_the_listed_tiles() {
        let plan = Plan {
            width: 131,
            height: 70,
            tile: Some(64),
            streamed: true,
            host: budget::Estimate::default(),
        };
        let listed = regions(131, 70, 64);
        assert_eq!(plan.tile_count(), listed.len() as u64);
        assert_eq!(plan.bands(), 2);
        for (i, region) in listed.iter().enumerate() {
            assert_eq!(plan.region(i as u64), *region, "tile {i}");
        }
    }

    /// `check` plans without a device: a PNG the host cannot hold whole is streamed in tiles of
    /// 4096 (one band in memory), a float image of that size is refused, a small one is one frame.
    #[test]
    fn without_a_device_a_png_too_large_for_the_host_is_planned_as_streamed_tiles() {
        use crate::scene::{MeshSource, Object};
        let mut scene = Scene::default();
        scene
            .objects
            .push(Object::new("ball", MeshSource::Cube { size: 1.0 }));
        scene.image.width = 4096;
        scene.image.height = 1_000_000_000;
        let png = RenderOptions::new(TargetFormat::Srgb8);
        let plan = plan(None, &scene, png, None, true).expect("one band fits");
        assert_eq!((plan.tile, plan.streamed), (Some(4096), true));
        assert_eq!((plan.tile_count(), plan.bands()), (244_141, 244_141));
        let last = plan.region(plan.tile_count() - 1);
        assert_eq!(
            (last.y, last.height),
            (244_140 * 4096, 1_000_000_000 - 244_140 * 4096)
        );
        assert!(
            plan.host.frame.starts_with("one band (4096x4096)"),
            "{}",
            plan.host.frame
        );
        let e = super::plan(
            None,
            &scene,
            RenderOptions::new(TargetFormat::Float32),
            None,
            true,
        )
        .unwrap_err();
        assert!(e.to_string().contains("MiB of host memory"), "{e}");
        let e = super::plan(None, &scene, png, None, false).unwrap_err();
        assert!(
            e.to_string().contains("MiB of host memory"),
            "not streamed: {e}"
        );
        scene.image.height = 64;
        let small = super::plan(None, &scene, png, None, true).unwrap();
        assert_eq!(
            (small.tile, small.streamed, small.tile_count()),
            (None, false, 1)
        );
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

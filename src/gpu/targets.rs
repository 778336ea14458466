//! The images one offscreen frame renders into — colour attachments that are read back (and,
//! with multisampling, the multisampled images that resolve into them), surface images that later
//! steps read, one depth attachment — and the buffer the colours are read back through.

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::error::GpuError;
use super::resources::{Buffer, DEPTH_BYTES, DEPTH_FORMAT, Format, Image};

/// What a frame renders into.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetDesc {
    pub width: u32,
    pub height: u32,
    /// Each read-back colour attachment's format and the colour it is cleared to (location 0,
    /// 1, …).
    pub colors: Vec<(Format, [f32; 4])>,
    /// Samples per pixel: 1, or a count the device supports (the samples are averaged into the
    /// attachments that are read back).
    pub samples: u32,
    /// Images that draws render into (locations 0, 1, … of [`Attachments::Surfaces`]) and later
    /// steps read as storage images, each cleared to its colour before the first draw into it
    /// (`None`: left undefined where no draw writes, for images read only where another says
    /// a draw wrote); single-sampled, never read back.
    pub surfaces: Vec<(Format, Option<[f32; 4]>)>,
    /// Whether a [`Step::CopyDepth`](super::Step::CopyDepth) may copy the depth into a buffer
    /// (single-sampled frames only).
    pub depth_copyable: bool,
}

impl TargetDesc {
    /// About how many bytes of device memory the targets take: each attachment and its readback,
    /// with multisampling the multisampled images too, the surfaces, and depth.
    pub fn bytes(&self) -> u64 {
        let pixels = u64::from(self.width) * u64::from(self.height);
        let samples = u64::from(self.samples.max(1));
        let multisampled = |bytes: u64| if samples > 1 { bytes * samples } else { 0 };
        let colors: u64 = self
            .colors
            .iter()
            .map(|(format, _)| {
                let bytes = format.bytes_per_pixel() as u64;
                2 * bytes + multisampled(bytes)
            })
            .sum();
        let surfaces: u64 = self
            .surfaces
            .iter()
            .map(|(format, _)| format.bytes_per_pixel() as u64)
            .sum();
        pixels * (colors + surfaces + DEPTH_BYTES as u64 * samples)
    }
}

/// Which of a frame's images a draw renders into (always with the depth attachment).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Attachments {
    /// The colour attachments that are read back.
    Colors,
    /// The surface images ([`TargetDesc::surfaces`]).
    Surfaces,
}

/// The attachments of an offscreen frame and its readback buffer.
pub struct OffscreenTargets {
    /// The single-sampled colour attachments that are read back.
    pub(crate) colors: Vec<Image>,
    /// With multisampling: the multisampled attachments that resolve into `colors`.
    pub(crate) multisampled: Vec<Image>,
    pub(crate) surfaces: Vec<Image>,
    pub(crate) depth: Image,
    pub(crate) depth_copyable: bool,
    pub(crate) readback: Buffer,
    /// Where each colour attachment's pixels start in `readback`, and how many bytes they take.
    pub(crate) ranges: Vec<(usize, usize)>,
    pub(crate) clears: Vec<[f32; 4]>,
    pub(crate) surface_clears: Vec<Option<[f32; 4]>>,
    width: u32,
    height: u32,
}

impl OffscreenTargets {
    pub fn new(device: &Arc<Device>, desc: &TargetDesc) -> Result<OffscreenTargets, GpuError> {
        let (width, height) = (desc.width, desc.height);
        if desc.colors.is_empty() {
            return Err(GpuError::Invalid(
                "a frame without a colour attachment".into(),
            ));
        }
        let samples = vk::SampleCountFlags::from_raw(desc.samples.max(1));
        let single = samples == vk::SampleCountFlags::TYPE_1;
        if !single && (desc.depth_copyable || !desc.surfaces.is_empty()) {
            return Err(GpuError::Invalid(
                "a multisampled frame with surfaces or a depth copy".into(),
            ));
        }
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let colors = desc
            .colors
            .iter()
            .map(|(f, _)| Image::new_attachment(device, f.vk(), width, height, usage))
            .collect::<Result<Vec<_>, _>>()?;
        let multisampled = if single {
            Vec::new()
        } else {
            desc.colors
                .iter()
                .map(|(f, _)| {
                    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT;
                    Image::new_multisampled(device, f.vk(), width, height, usage, samples)
                })
                .collect::<Result<Vec<_>, _>>()?
        };
        let surface_usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::STORAGE;
        let surfaces = desc
            .surfaces
            .iter()
            .map(|(f, _)| Image::new_attachment(device, f.vk(), width, height, surface_usage))
            .collect::<Result<Vec<_>, _>>()?;
        let depth_usage = if desc.depth_copyable {
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC
        } else {
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
        };
        let depth =
            Image::new_multisampled(device, DEPTH_FORMAT, width, height, depth_usage, samples)?;
        let pixels = width as usize * height as usize;
        let mut ranges = Vec::new();
        let mut size = 0;
        for (format, _) in &desc.colors {
            let bytes = pixels * format.bytes_per_pixel();
            ranges.push((size, bytes));
            size += bytes;
        }
        Ok(OffscreenTargets {
            colors,
            multisampled,
            surfaces,
            depth,
            depth_copyable: desc.depth_copyable,
            readback: Buffer::readback(device, size)?,
            ranges,
            clears: desc.colors.iter().map(|(_, clear)| *clear).collect(),
            surface_clears: desc.surfaces.iter().map(|(_, clear)| *clear).collect(),
            width,
            height,
        })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Bytes of a copy of the depth ([`Step::CopyDepth`](super::Step::CopyDepth)): one f32 per
    /// pixel, row after row.
    pub fn depth_copy_bytes(&self) -> usize {
        self.width as usize * self.height as usize * DEPTH_BYTES
    }

    /// The pixels of colour attachment `index` as the last frame recorded into these targets
    /// left them (row-major, row 0 at the top).
    pub fn read(&self, index: usize) -> &[u8] {
        let (start, len) = self.ranges[index];
        &self.readback.bytes()[start..start + len]
    }
}

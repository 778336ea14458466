//! Recording and submitting work: one reusable command buffer and a fence.

use std::sync::Arc;
use std::time::Duration;

use ash::vk;

use super::device::Device;
use super::error::{GpuError, VkResultExt};
use super::steps::Step;
use super::targets::OffscreenTargets;

/// How long a submission may take before vkshade gives up on the GPU (by default: see
/// [`Device::set_submit_timeout`]).
pub const GPU_TIMEOUT: Duration = Duration::from_secs(120);

/// The device's submission timeout in nanoseconds, as `vkWaitForFences` takes it.
fn timeout_ns(device: &Device) -> u64 {
    u64::try_from(device.submit_timeout().as_nanos()).unwrap_or(u64::MAX)
}

/// How often a wait looks at the device's abandon flag ([`Device::abandon_waits_when`]).
const ABANDON_POLL: Duration = Duration::from_millis(50);

/// Waits for `fence` up to the device's submission timeout, in slices of [`ABANDON_POLL`] while
/// the device watches an abandon flag: `TIMEOUT` once the flag is set or the time is up.
fn wait_for(device: &Device, fence: vk::Fence) -> Result<(), vk::Result> {
    let timeout = timeout_ns(device);
    if !device.watches_abandon() {
        // SAFETY: the fence belongs to the device.
        return unsafe { device.raw.wait_for_fences(&[fence], true, timeout) };
    }
    let started = std::time::Instant::now();
    let slice = ABANDON_POLL.as_nanos() as u64;
    loop {
        let waited = started.elapsed().as_nanos().min(u128::from(u64::MAX)) as u64;
        let left = timeout.saturating_sub(waited);
        // SAFETY: as above.
        match unsafe { device.raw.wait_for_fences(&[fence], true, left.min(slice)) } {
            Err(vk::Result::TIMEOUT) if left > slice && !device.abandoning() => continue,
            other => return other,
        }
    }
}

/// A command pool with one primary command buffer, reset and reused for every submission.
///
/// Where the queue has timestamps, every submission is bracketed by two of them (at the top of
/// the command buffer and after all of its commands), and [`last_gpu_time`](Self::last_gpu_time)
/// gives the time between them.
pub struct CommandRecorder {
    pool: vk::CommandPool,
    pub(crate) buffer: vk::CommandBuffer,
    fence: vk::Fence,
    /// Two timestamp queries, if the queue has timestamps.
    timestamps: Option<vk::QueryPool>,
    last_gpu_time: Option<Duration>,
    /// A pipeline statistics query, while [`count_invocations`](Self::count_invocations) is on.
    statistics: Option<vk::QueryPool>,
    last_statistics: Option<PipelineStatistics>,
    /// A submission whose fence has not been seen signalled (only after a failed wait).
    pending: bool,
    device: Arc<Device>,
}

impl CommandRecorder {
    pub fn new(device: &Arc<Device>) -> Result<CommandRecorder, GpuError> {
        let d = &device.raw;
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid device and create infos; failures destroy what was made.
        unsafe {
            let pool = d
                .create_command_pool(&pool_info, None)
                .vk("vkCreateCommandPool")?;
            let alloc = vk::CommandBufferAllocateInfo::default()
                .command_pool(pool)
                .level(vk::CommandBufferLevel::PRIMARY)
                .command_buffer_count(1);
            let made = d
                .allocate_command_buffers(&alloc)
                .vk("vkAllocateCommandBuffers")
                .and_then(|buffers| {
                    d.create_fence(&vk::FenceCreateInfo::default(), None)
                        .vk("vkCreateFence")
                        .map(|f| (buffers[0], f))
                });
            match made {
                Ok((buffer, fence)) => Ok(CommandRecorder {
                    pool,
                    buffer,
                    fence,
                    // Without a query pool, frames are simply not timed on the GPU.
                    timestamps: timestamp_pool(device),
                    last_gpu_time: None,
                    statistics: None,
                    last_statistics: None,
                    pending: false,
                    device: device.clone(),
                }),
                Err(e) => {
                    d.destroy_command_pool(pool, None);
                    Err(e)
                }
            }
        }
    }

    /// Records and runs one frame: `steps` in order (each sees what the ones before it wrote,
    /// the barriers derived from what each declares it reads and writes: see
    /// [`steps`](super::steps)), then the copy of every colour attachment into the readback
    /// buffer; waits for it (see [`submit_and_wait`](Self::submit_and_wait)). Attachments no draw
    /// renders into are cleared.
    pub fn record(&mut self, targets: &OffscreenTargets, steps: &[Step]) -> Result<(), GpuError> {
        super::steps::check(targets, steps)?;
        self.submit_and_wait(|d, cb| {
            // SAFETY: `cb` is recording; every object used is borrowed for the call, and
            // `submit_and_wait` waits for the GPU before returning (a timeout leaks them instead).
            unsafe { super::steps::record_checked(d, cb, targets, steps) }
        })
    }

    /// Records with `record`, submits to the graphics queue and waits (with a timeout).
    pub(crate) fn submit_and_wait(
        &mut self,
        record: impl FnOnce(&ash::Device, vk::CommandBuffer),
    ) -> Result<(), GpuError> {
        let d = &self.device.raw;
        if self.pending {
            // The last submission never finished: the buffer may still be in use.
            return Err(GpuError::Timeout(
                self.device.submit_timeout().as_secs(),
                "an earlier submission",
            ));
        }
        // SAFETY: the previous submission was waited for, so the buffer is not pending.
        unsafe {
            d.reset_command_buffer(self.buffer, vk::CommandBufferResetFlags::empty())
                .vk("vkResetCommandBuffer")?;
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            d.begin_command_buffer(self.buffer, &begin)
                .vk("vkBeginCommandBuffer")?;
            if let Some(queries) = self.timestamps {
                d.cmd_reset_query_pool(self.buffer, queries, 0, 2);
                d.cmd_write_timestamp2(
                    self.buffer,
                    vk::PipelineStageFlags2::TOP_OF_PIPE,
                    queries,
                    0,
                );
            }
            if let Some(query) = self.statistics {
                d.cmd_reset_query_pool(self.buffer, query, 0, 1);
                d.cmd_begin_query(self.buffer, query, 0, vk::QueryControlFlags::empty());
            }
            record(d, self.buffer);
            if let Some(query) = self.statistics {
                d.cmd_end_query(self.buffer, query, 0);
            }
            if let Some(queries) = self.timestamps {
                d.cmd_write_timestamp2(
                    self.buffer,
                    vk::PipelineStageFlags2::ALL_COMMANDS,
                    queries,
                    1,
                );
            }
            self.last_gpu_time = None;
            self.last_statistics = None;
            d.end_command_buffer(self.buffer).vk("vkEndCommandBuffer")?;
            let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.buffer)];
            let submit = [vk::SubmitInfo2::default().command_buffer_infos(&buffers)];
            d.reset_fences(&[self.fence]).vk("vkResetFences")?;
            super::fault::check("vkQueueSubmit2")
                .and_then(|()| d.queue_submit2(self.device.queue, &submit, self.fence))
                .vk("vkQueueSubmit2")?;
            self.pending = true;
            // An injected fault is reported after the real wait, so that the driver's state is
            // what the fault says (a lost device's work is over; a hung one's is not, see below).
            let waited = wait_for(&self.device, self.fence)
                .and_then(|()| super::fault::check("vkWaitForFences"));
            match waited {
                Ok(()) => {
                    self.pending = false;
                    self.last_gpu_time = self.read_timestamps();
                    self.last_statistics = self.read_statistics();
                    Ok(())
                }
                Err(vk::Result::TIMEOUT) if self.device.abandoning() => {
                    // As after a timeout: the GPU may still be drawing.
                    self.device.mark_hung();
                    Err(GpuError::Abandoned)
                }
                Err(vk::Result::TIMEOUT) => {
                    // The GPU may still use this frame's objects: destroying them would be
                    // undefined behaviour, so from now on they are left to the process's end.
                    self.device.mark_hung();
                    Err(GpuError::Timeout(
                        self.device.submit_timeout().as_secs(),
                        "vkWaitForFences",
                    ))
                }
                Err(result) => {
                    // After VK_ERROR_DEVICE_LOST objects may be destroyed; after anything else
                    // the submission's state is unknown.
                    if result != vk::Result::ERROR_DEVICE_LOST {
                        self.device.mark_hung();
                    }
                    Err(GpuError::vk("vkWaitForFences", result))
                }
            }
        }
    }
}

impl CommandRecorder {
    /// The GPU time of the last completed submission, from the first of its commands to the end
    /// of the last (timestamps); `None` where the queue has no timestamps.
    pub fn last_gpu_time(&self) -> Option<Duration> {
        self.last_gpu_time
    }

    /// Turns counting of shader invocations on or off for the following submissions (it may cost
    /// a little time, so frames that are timed leave it off). Returns whether the device can
    /// count them at all.
    pub fn count_invocations(&mut self, on: bool) -> bool {
        if !self.device.info.pipeline_statistics {
            return false;
        }
        match (on, self.statistics) {
            (true, None) => {
                let info = vk::QueryPoolCreateInfo::default()
                    .query_type(vk::QueryType::PIPELINE_STATISTICS)
                    .query_count(1)
                    .pipeline_statistics(STATISTICS);
                // SAFETY: valid device and create info; the feature was enabled.
                self.statistics = unsafe { self.device.raw.create_query_pool(&info, None) }.ok();
            }
            // SAFETY: no submission is pending between submit_and_wait calls, or the recorder
            // refuses to record again (see `pending`), so the pool is idle.
            (false, Some(pool)) if !self.pending => {
                unsafe { self.device.raw.destroy_query_pool(pool, None) };
                self.statistics = None;
            }
            _ => {}
        }
        self.last_statistics = None;
        self.statistics.is_some() == on
    }

    /// What the last completed submission's shaders did, if invocations were being counted.
    pub fn last_statistics(&self) -> Option<PipelineStatistics> {
        self.last_statistics
    }

    fn read_statistics(&self) -> Option<PipelineStatistics> {
        let query = self.statistics?;
        let mut counts = [0u64; 4];
        // SAFETY: the submission that wrote the query has completed (its fence signalled); the
        // four counters come in the order of their bits in STATISTICS.
        unsafe {
            self.device.raw.get_query_pool_results(
                query,
                0,
                std::slice::from_mut(&mut counts),
                vk::QueryResultFlags::TYPE_64,
            )
        }
        .ok()?;
        Some(PipelineStatistics {
            vertex_invocations: counts[0],
            clipping_invocations: counts[1],
            clipping_primitives: counts[2],
            fragment_invocations: counts[3],
        })
    }

    fn read_timestamps(&self) -> Option<Duration> {
        let queries = self.timestamps?;
        let mut ticks = [0u64; 2];
        // SAFETY: the submission that wrote both queries has completed (its fence signalled).
        unsafe {
            self.device.raw.get_query_pool_results(
                queries,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64,
            )
        }
        .ok()?;
        let bits = self.device.info.timestamp_bits;
        let mask = if bits >= 64 {
            u64::MAX
        } else {
            (1u64 << bits) - 1
        };
        let elapsed = ticks[1].wrapping_sub(ticks[0]) & mask;
        let period = f64::from(self.device.limits().timestamp_period_ns);
        Some(Duration::from_secs_f64(elapsed as f64 * period * 1e-9))
    }
}

/// The counters vkshade asks for, in the order the query returns them (the order of the bits).
const STATISTICS: vk::QueryPipelineStatisticFlags = vk::QueryPipelineStatisticFlags::from_raw(
    vk::QueryPipelineStatisticFlags::VERTEX_SHADER_INVOCATIONS.as_raw()
        | vk::QueryPipelineStatisticFlags::CLIPPING_INVOCATIONS.as_raw()
        | vk::QueryPipelineStatisticFlags::CLIPPING_PRIMITIVES.as_raw()
        | vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS.as_raw(),
);

/// Shader work of one submission, as the driver counts it (a driver may count fragment shader
/// invocations per pixel group rather than per pixel; lavapipe counts every lane it runs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct PipelineStatistics {
    /// Vertex shader runs: one per vertex the driver shades, so a vertex shared by triangles
    /// counts once per time the driver shades it again.
    pub vertex_invocations: u64,
    /// Primitives that reached the clipping stage (after the vertex shader).
    pub clipping_invocations: u64,
    /// Primitives that left it (for the rasterizer; culled ones may be counted or not).
    pub clipping_primitives: u64,
    /// Fragment shader runs.
    pub fragment_invocations: u64,
}

/// A pool of two timestamp queries, where the device times graphics work.
fn timestamp_pool(device: &Device) -> Option<vk::QueryPool> {
    let limits = device.limits();
    if !limits.timestamps || device.info.timestamp_bits == 0 {
        return None;
    }
    let info = vk::QueryPoolCreateInfo::default()
        .query_type(vk::QueryType::TIMESTAMP)
        .query_count(2);
    // SAFETY: valid device and create info.
    unsafe { device.raw.create_query_pool(&info, None) }.ok()
}

impl Drop for CommandRecorder {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: wait for anything still pending, then the buffer goes with its pool.
        unsafe {
            if self.pending {
                let timeout = timeout_ns(&self.device);
                let _ = self
                    .device
                    .raw
                    .wait_for_fences(&[self.fence], true, timeout);
            }
            if let Some(queries) = self.timestamps {
                self.device.raw.destroy_query_pool(queries, None);
            }
            if let Some(query) = self.statistics {
                self.device.raw.destroy_query_pool(query, None);
            }
            self.device.raw.destroy_fence(self.fence, None);
            self.device.raw.destroy_command_pool(self.pool, None);
        }
    }
}

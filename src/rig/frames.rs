//! Timing a pass list: warm-up frames, then measured frames whose passes a
//! [`PassTimer`] records (CPU clock around glFinish, [`crate::measure::timing`]).

use crate::measure::timing::{PassTime, PassTimer};
use crate::passes::ao::{AoParams, AoPipeline};
use crate::passes::geometry::GeometryPass;
use crate::passes::FrameParams;
use crate::render::Gpu;
use crate::scene::AoMethod;
use anyhow::{bail, Result};

/// How many frames to render before measuring and how many to measure: shared by `run` and
/// `sweep`. The defaults are the command line's (`--frames 5 --warmup 2`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameOptions {
    /// Measured frames (the median is reported).
    pub frames: usize,
    /// Frames rendered before measuring.
    pub warmup: usize,
}

impl Default for FrameOptions {
    fn default() -> Self {
        FrameOptions {
            frames: 5,
            warmup: 2,
        }
    }
}

/// Where a frame is in the loop.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    /// 0-based, warm-up frames first.
    pub index: usize,
    pub total: usize,
    /// False during warm-up: timers record only measured frames.
    pub measured: bool,
}

impl FrameOptions {
    /// An error unless at least one frame is measured.
    pub fn validate(&self) -> Result<()> {
        if self.frames == 0 {
            bail!("--frames must be at least 1");
        }
        Ok(())
    }

    /// Render `warmup` frames and then `frames` measured ones.
    pub fn run(&self, mut frame: impl FnMut(Frame) -> Result<()>) -> Result<()> {
        let total = self.warmup + self.frames;
        for index in 0..total {
            frame(Frame {
                index,
                total,
                measured: index >= self.warmup,
            })?;
        }
        Ok(())
    }
}

/// One AO configuration to time on a drawn G-buffer.
#[derive(Debug, Clone, Copy)]
pub struct AoTiming<'a> {
    pub method: AoMethod,
    pub params: &'a AoParams,
    pub frames: FrameOptions,
    /// Read the AO back after the last frame.
    pub read: bool,
}

/// A configuration's AO read back: before and after the blur, rows top-down.
#[derive(Debug, Clone, Default)]
pub struct AoImages {
    pub raw: Vec<f32>,
    pub blurred: Vec<f32>,
}

/// Build `timing.method`'s pipeline over `geometry`'s G-buffer, time its passes over the frames
/// and give back their times (and the AO images when `read`). Frees the pipeline's targets before
/// returning (HBAO+ at 1080p holds ~230 MB), so many configurations fit one context.
pub fn time_ao(
    gpu: &mut dyn Gpu,
    geometry: &GeometryPass,
    frame: &FrameParams,
    timing: &AoTiming<'_>,
) -> Result<(Option<AoImages>, Vec<PassTime>)> {
    let ao = AoPipeline::new(
        gpu,
        timing.method,
        timing.params,
        frame.width,
        frame.height,
        geometry,
    )?;
    let mut timer = PassTimer::new();
    timing.frames.run(|f| {
        timer.recording = f.measured;
        ao.draw(gpu, geometry, frame, &mut timer)
    })?;
    let image = if timing.read {
        Some(AoImages {
            raw: ao.read_unblurred_ao(gpu)?,
            blurred: ao.read_ao(gpu)?,
        })
    } else {
        None
    };
    ao.delete(gpu);
    Ok((image, timer.summary()))
}

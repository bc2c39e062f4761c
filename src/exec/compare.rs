//! `--compare-every K`: what the tier does to the program's picture. The program runs twice
//! with the same inputs: under the gate (ANGLE's translation, the tier's precision model, the
//! rules), and natively (the interposer counting and forwarding only: the program's own
//! shaders, the driver's precision and limits, nothing refused). In both, the interposer reads
//! the draw surface back before every Kth eglSwapBuffers, and answers `gettimeofday` with a
//! virtual clock (the interposer's `clock`: a fixed start, one 60 Hz frame per swap, 1 µs per
//! read) so that a program animating by the time shows the same scene at frame K in both.
//! Here each pair is compared with FLIP (the native frame the reference) and the images, their
//! FLIP map and the figures go into the output folder.

use super::record::{self, ProcessRecord};
use super::ProgramExit;
use crate::measure::image_diff::{self, Image};
use crate::measure::metrics;
use crate::output::{png_bytes, StagedDir};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::Path;

/// The two runs' records folders and records.
pub struct Runs<'a> {
    pub gate: (&'a Path, &'a [ProcessRecord]),
    pub native: (&'a Path, &'a [ProcessRecord]),
    pub native_exit: ProgramExit,
}

/// exec.json's `comparison`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// K: every Kth frame (eglSwapBuffers, from 1) compared.
    pub every: u64,
    /// How the native run went.
    pub native: NativeRun,
    pub clock: Clock,
    /// Every compared frame, by process (in process-id order within each run) and frame.
    pub frames: Vec<ComparedFrame>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NativeRun {
    pub exit: ProgramExit,
    pub frames: u64,
    pub gl_calls: u64,
}

/// The virtual clock both runs read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// The functions it answers; the others tell the real time.
    pub functions: Vec<String>,
    pub start_s: u64,
    pub frame_us: u64,
    pub read_us: u64,
    /// The program's reads of it in each run (0: it animates by another clock, or not at all).
    pub gate_reads: u64,
    pub native_reads: u64,
}

/// One frame of both runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparedFrame {
    /// The process's index among the run's GL processes (0 for a program of one process).
    pub process: usize,
    pub frame: u64,
    /// The images in the output folder (None: that run has no such frame).
    pub gate: Option<String>,
    pub native: Option<String>,
    /// The FLIP map (native against gate), when both have the frame at one size.
    pub flip_map: Option<String>,
    pub figures: Option<FrameFigures>,
    /// Why there are no figures: a run without the frame, or sizes apart.
    pub unmatched: Option<String>,
}

/// The gate's frame against the native one (the reference), RGB (alpha left out).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameFigures {
    pub width: u32,
    pub height: u32,
    pub flip_mean: f64,
    pub flip_p99: f64,
    /// Largest channel difference in [0, 1] (×255 for 8-bit steps).
    pub max_abs: f64,
    pub pixels_differing: usize,
    pub pixels: usize,
}

/// Compare the runs' frames, writing the images under `frames/` of `out`.
pub fn compare(every: u64, runs: &Runs, out: &StagedDir) -> Result<Comparison> {
    let (gate_dir, gate) = runs.gate;
    let (native_dir, native) = runs.native;
    let mut frames = Vec::new();
    for process in 0..gate.len().max(native.len()) {
        let g = gate.get(process);
        let n = native.get(process);
        let numbers: BTreeSet<u64> = g
            .into_iter()
            .chain(n)
            .flat_map(|p| p.captured_frames.iter().map(|f| f.frame))
            .collect();
        for frame in numbers {
            let find = |p: Option<&ProcessRecord>| {
                p.and_then(|p| p.captured_frames.iter().find(|f| f.frame == frame))
                    .cloned()
            };
            let stem = match process {
                0 => format!("frames/frame-{frame:04}"),
                i => format!("frames/process-{i}-frame-{frame:04}"),
            };
            let mut images = Vec::new();
            for (run, dir, captured) in
                [("gate", gate_dir, find(g)), ("native", native_dir, find(n))]
            {
                images.push(match captured {
                    Some(c) => {
                        let path = dir.join(&c.file);
                        let img = Image::read_png(&path)?;
                        let rel = format!("{stem}-{run}.png");
                        out.write(&rel, &std::fs::read(&path)?)?;
                        Some((rel, img))
                    }
                    None => None,
                });
            }
            let native_image = images.pop().flatten();
            let gate_image = images.pop().flatten();
            let mut f = ComparedFrame {
                process,
                frame,
                gate: gate_image.as_ref().map(|(r, _)| r.clone()),
                native: native_image.as_ref().map(|(r, _)| r.clone()),
                flip_map: None,
                figures: None,
                unmatched: None,
            };
            match (&gate_image, &native_image) {
                (Some((_, t)), Some((_, r))) if (t.width, t.height) == (r.width, r.height) => {
                    let (m, heat) = metrics::compare_with_heat(r, t)?;
                    let d = image_diff::diff(r, t)?;
                    let rel = format!("{stem}-flip.png");
                    out.write(&rel, &png_bytes(r.width, r.height, &heat.rgba())?)?;
                    f.flip_map = Some(rel);
                    f.figures = Some(FrameFigures {
                        width: r.width,
                        height: r.height,
                        flip_mean: m.flip_mean,
                        flip_p99: m.flip_p99,
                        max_abs: m.max_abs,
                        pixels_differing: d.pixels_differing,
                        pixels: d.pixels,
                    });
                }
                (Some((_, t)), Some((_, r))) => {
                    f.unmatched = Some(format!(
                        "the gate's frame is {}x{}, the native one {}x{}",
                        t.width, t.height, r.width, r.height
                    ))
                }
                (None, _) => f.unmatched = Some("the gate's run has no such frame".into()),
                (_, None) => f.unmatched = Some("the native run has no such frame".into()),
            }
            frames.push(f);
        }
    }
    Ok(Comparison {
        every,
        native: NativeRun {
            exit: runs.native_exit.clone(),
            frames: native.iter().map(|p| p.frames).sum(),
            gl_calls: native.iter().map(|p| p.gl_calls).sum(),
        },
        clock: Clock {
            functions: record::VIRTUAL_CLOCK_FUNCTIONS
                .iter()
                .map(|s| s.to_string())
                .collect(),
            start_s: record::VIRTUAL_CLOCK_START_S,
            frame_us: record::VIRTUAL_CLOCK_FRAME_US,
            read_us: record::VIRTUAL_CLOCK_READ_US,
            gate_reads: gate.iter().map(|p| p.clock_reads).sum(),
            native_reads: native.iter().map(|p| p.clock_reads).sum(),
        },
        frames,
    })
}

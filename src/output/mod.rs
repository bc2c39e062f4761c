//! Outputs: written into a staging directory and swapped in whole, so a failed run leaves the
//! previous output intact (never a half-written report over a good one); single files likewise
//! ([`write_file_atomically`]). [`run_folder`] is `portloss run`'s folder.

/// The stiff catalogue's record in `portloss stiff --out`'s folder, and its format: what
/// `portloss report` reads beside run and sweep records.
pub const STIFF_JSON: &str = "stiff.json";
pub const STIFF_FORMAT: &str = "portloss-stiff";

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// A staging directory beside `final_dir`; [`StagedDir::commit`] replaces `final_dir` with it.
/// Dropped without commit, it is removed and `final_dir` is untouched.
pub struct StagedDir {
    staging: PathBuf,
    final_dir: PathBuf,
    committed: bool,
    /// The PNGs of [`StagedDir::write_png`] being encoded (started with the first).
    pngs: Mutex<Option<PngEncoders>>,
}

impl StagedDir {
    pub fn new(final_dir: &Path) -> Result<StagedDir> {
        let parent = match final_dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).with_context(|| {
            format!(
                "cannot create the output's parent folder {}",
                parent.display()
            )
        })?;
        let name = final_dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "portloss-out".into());
        clear_abandoned_staging(&parent, &name, final_dir);
        let staging = parent.join(format!(".{name}.staging-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).ok();
        }
        std::fs::create_dir_all(&staging)
            .with_context(|| format!("cannot create the staging folder {}", staging.display()))?;
        Ok(StagedDir {
            staging,
            final_dir: final_dir.to_path_buf(),
            committed: false,
            pngs: Mutex::new(None),
        })
    }

    /// The staging folder itself (what the files written so far are under).
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// Where a file of the output goes while staged (`rel` may contain sub-folders).
    pub fn path(&self, rel: &str) -> Result<PathBuf> {
        let p = self.staging.join(rel);
        if let Some(dir) = p.parent() {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        Ok(p)
    }

    pub fn write(&self, rel: &str, bytes: &[u8]) -> Result<()> {
        let p = self.path(rel)?;
        std::fs::write(&p, bytes).with_context(|| format!("cannot write {}", p.display()))
    }

    /// RGBA8 pixels (rows top-down) as a PNG file, encoded on another thread: encoding is most of
    /// what writing a run folder costs (a 1920×1080 one holds ~60 images), and the images are
    /// independent, so they are encoded side by side on the machine's cores while the caller
    /// goes on. At most a few wait (memory stays bounded); [`StagedDir::wait_for_pngs`] and
    /// [`StagedDir::commit`] wait for them all and report the first failure.
    pub fn write_png(&self, rel: &str, width: u32, height: u32, rgba: Vec<u8>) -> Result<()> {
        let path = self.path(rel)?;
        let shown = path.display().to_string();
        let mut pngs = self.pngs.lock().expect("the PNG encoders");
        let job = PngJob {
            path,
            width,
            height,
            rgba,
        };
        if pngs
            .get_or_insert_with(PngEncoders::start)
            .queue
            .send(job)
            .is_err()
        {
            // Every encoder stopped at an error: that error is the one to report.
            pngs.take().map_or(Ok(()), PngEncoders::finish)?;
            anyhow::bail!("cannot write {shown}: the PNG encoders stopped");
        }
        Ok(())
    }

    /// Wait until every PNG of [`StagedDir::write_png`] is in the folder (before reading them
    /// back), and report the first that could not be written.
    pub fn wait_for_pngs(&self) -> Result<()> {
        let pending = self.pngs.lock().expect("the PNG encoders").take();
        pending.map_or(Ok(()), PngEncoders::finish)
    }

    /// Replace the final folder with the staged one: old folder moved aside, new one renamed in,
    /// old one removed. Both renames are within one parent folder.
    pub fn commit(mut self) -> Result<PathBuf> {
        self.wait_for_pngs()?;
        let aside = self.staging.with_extension("previous");
        if self.final_dir.exists() {
            if aside.exists() {
                std::fs::remove_dir_all(&aside).ok();
            }
            std::fs::rename(&self.final_dir, &aside).with_context(|| {
                format!(
                    "cannot move the previous output {} aside",
                    self.final_dir.display()
                )
            })?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.final_dir) {
            // Put the previous output back before reporting.
            if aside.exists() {
                std::fs::rename(&aside, &self.final_dir).ok();
            }
            return Err(e).with_context(|| {
                format!("cannot move the new output to {}", self.final_dir.display())
            });
        }
        if aside.exists() {
            std::fs::remove_dir_all(&aside).ok();
        }
        self.committed = true;
        Ok(self.final_dir.clone())
    }
}

/// What runs killed before their commit (a SIGKILL skips [`Drop`]) left beside `final_dir`:
/// their staging folders are removed, so they do not pile up; a previous output that a commit
/// killed between its two renames had moved aside is put back when `final_dir` is gone (the
/// new one never committed). Only folders of processes no longer running are touched, and only
/// where `/proc` tells which run (Linux); elsewhere nothing is.
fn clear_abandoned_staging(parent: &Path, name: &str, final_dir: &Path) {
    let processes = Path::new("/proc");
    if !processes.join("self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    let prefix = format!(".{name}.staging-");
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = file.strip_prefix(&prefix) else {
            continue;
        };
        let (pid, moved_aside) = match rest.strip_suffix(".previous") {
            Some(pid) => (pid, true),
            None => (rest, false),
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if pid == std::process::id() || processes.join(pid.to_string()).exists() {
            continue;
        }
        let path = entry.path();
        if moved_aside && !final_dir.exists() {
            std::fs::rename(&path, final_dir).ok();
        } else {
            std::fs::remove_dir_all(&path).ok();
        }
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        // No encoder may write into the folder after it is removed.
        let _ = self.wait_for_pngs();
        if !self.committed {
            std::fs::remove_dir_all(&self.staging).ok();
        }
    }
}

/// Write one file whole or not at all: into a temporary file beside it, then renamed over it.
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .with_context(|| format!("{}: not a file name", path.display()))?;
    let temp = dir.join(format!(".{name}.partial-{}", std::process::id()));
    std::fs::write(&temp, bytes).with_context(|| format!("cannot write {}", temp.display()))?;
    std::fs::rename(&temp, path).map_err(|e| {
        std::fs::remove_file(&temp).ok();
        anyhow::anyhow!("cannot write {}: {e}", path.display())
    })
}

/// One PNG for [`PngEncoders`] to encode and write.
struct PngJob {
    path: PathBuf,
    width: u32,
    height: u32,
    rgba: Vec<u8>,
}

/// One encoder thread per core, taking [`PngJob`]s from a short queue.
struct PngEncoders {
    queue: SyncSender<PngJob>,
    workers: Vec<JoinHandle<Result<()>>>,
}

impl PngEncoders {
    fn start() -> PngEncoders {
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        let (queue, jobs) = mpsc::sync_channel::<PngJob>(threads);
        let jobs = Arc::new(Mutex::new(jobs));
        let workers = (0..threads)
            .map(|_| {
                let jobs = Arc::clone(&jobs);
                std::thread::spawn(move || PngEncoders::work(&jobs))
            })
            .collect();
        PngEncoders { queue, workers }
    }

    /// Encode and write jobs until the queue closes, or stop at the first failure.
    fn work(jobs: &Mutex<Receiver<PngJob>>) -> Result<()> {
        loop {
            let next = jobs.lock().expect("the PNG queue").recv();
            let Ok(job) = next else { return Ok(()) };
            let bytes = png_bytes(job.width, job.height, &job.rgba)
                .with_context(|| format!("cannot encode {}", job.path.display()))?;
            std::fs::write(&job.path, bytes)
                .with_context(|| format!("cannot write {}", job.path.display()))?;
        }
    }

    /// Close the queue, wait for the encoders, and give the first failure.
    fn finish(self) -> Result<()> {
        drop(self.queue);
        let mut first = Ok(());
        for w in self.workers {
            let done = w
                .join()
                .unwrap_or_else(|_| Err(anyhow::anyhow!("a PNG encoder panicked")));
            if first.is_ok() {
                first = done;
            }
        }
        first
    }
}

/// Encode RGBA8 (rows top-down) as PNG bytes.
pub fn png_bytes(width: u32, height: u32, rgba: &[u8]) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
        .context("PNG encoding failed")?;
    Ok(out)
}

use image::ImageEncoder as _;

/// Images side by side with a 4-pixel gap, left to right; all must share one height.
pub fn side_by_side(images: &[(u32, u32, &[u8])]) -> (u32, u32, Vec<u8>) {
    const GAP: u32 = 4;
    let height = images.iter().map(|i| i.1).max().unwrap_or(0);
    let width =
        images.iter().map(|i| i.0).sum::<u32>() + GAP * images.len().saturating_sub(1) as u32;
    let mut out = vec![255u8; width as usize * height as usize * 4];
    let mut x0 = 0usize;
    for &(w, h, px) in images {
        for y in 0..h as usize {
            let src = &px[y * w as usize * 4..(y + 1) * w as usize * 4];
            let dst = (y * width as usize + x0) * 4;
            out[dst..dst + src.len()].copy_from_slice(src);
        }
        x0 += (w + GAP) as usize;
    }
    (width, height, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The PNGs encoded on other threads are all in the folder when it is committed, each the
    /// image it was given; one that cannot be written fails the commit with its path, and the
    /// previous output stays.
    #[test]
    fn staged_pngs_are_whole_at_commit_and_a_failed_one_fails_it() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let staged = StagedDir::new(&out).unwrap();
        let image =
            |i: u32| -> Vec<u8> { (0..32 * 8 * 4).map(|k| (k as u32 * 7 + i) as u8).collect() };
        for i in 0..20 {
            staged
                .write_png(&format!("sub/{i}.png"), 32, 8, image(i))
                .unwrap();
        }
        staged.commit().unwrap();
        for i in 0..20 {
            let read = image::open(out.join(format!("sub/{i}.png")))
                .unwrap()
                .to_rgba8();
            assert_eq!(read.dimensions(), (32, 8));
            assert_eq!(read.into_raw(), image(i), "{i}.png");
        }

        let staged = StagedDir::new(&out).unwrap();
        // A folder where the file should go: it cannot be written.
        std::fs::create_dir_all(staged.dir().join("blocked.png")).unwrap();
        staged.write_png("blocked.png", 32, 8, image(0)).unwrap();
        let err = format!("{:#}", staged.commit().unwrap_err());
        assert!(err.contains("blocked.png"), "{err}");
        assert!(out.join("sub/0.png").is_file(), "the previous output stays");
    }

    #[test]
    fn failed_run_leaves_previous_output_and_commit_replaces_it() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("run.json"), "old").unwrap();

        {
            let staged = StagedDir::new(&out).unwrap();
            staged.write("run.json", b"half").unwrap();
            // dropped: the run failed
        }
        assert_eq!(
            std::fs::read_to_string(out.join("run.json")).unwrap(),
            "old"
        );
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "staging folder left behind"
        );

        let staged = StagedDir::new(&out).unwrap();
        staged.write("gl4/final.png", b"png").unwrap();
        staged.write("run.json", b"new").unwrap();
        staged.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("run.json")).unwrap(),
            "new"
        );
        assert!(out.join("gl4/final.png").exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    /// A run killed between the two renames of its commit left the previous output moved aside
    /// and its own staging folder; another killed while writing left a staging folder. The next
    /// run puts the previous output back and removes the rest, but not a running process's.
    #[test]
    fn a_new_run_clears_what_killed_runs_left_and_restores_the_previous_output() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        // No process has these ids (Linux's pid_max is at most 2^22); pid 1 always runs.
        let (dead, also_dead, running) = (4_294_967_000u32, 4_294_967_001u32, 1);
        let aside = dir.path().join(format!(".out.staging-{dead}.previous"));
        std::fs::create_dir_all(&aside).unwrap();
        std::fs::write(aside.join("run.json"), "previous").unwrap();
        for pid in [dead, also_dead, running] {
            let staging = dir.path().join(format!(".out.staging-{pid}"));
            std::fs::create_dir_all(&staging).unwrap();
            std::fs::write(staging.join("run.json"), "half").unwrap();
        }
        let staged = StagedDir::new(&out).unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("run.json")).unwrap(),
            "previous"
        );
        drop(staged);
        let mut left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, [".out.staging-1", "out"]);
    }

    #[test]
    fn a_file_written_atomically_replaces_the_old_one_and_leaves_nothing_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("browser-check.json");
        std::fs::write(&f, "old").unwrap();
        write_file_atomically(&f, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let e = write_file_atomically(&dir.path().join("no/such/dir/x"), b"x").unwrap_err();
        assert!(e.to_string().contains("no/such/dir"), "{e}");
    }

    #[test]
    fn side_by_side_places_images_left_to_right() {
        let red = [255u8, 0, 0, 255];
        let blue = [0u8, 0, 255, 255];
        let (w, h, px) = side_by_side(&[(1, 1, &red), (1, 1, &blue)]);
        assert_eq!((w, h), (6, 1));
        assert_eq!(&px[0..4], &red);
        assert_eq!(&px[20..24], &blue);
    }
}

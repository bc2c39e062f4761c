//! Headless Chromium for the replay page: where it is, the flags that keep it off the network,
//! and its stderr, where it logs the page's console (WebGL's own warnings included) with
//! `--enable-logging=stderr --v=0`.

use super::process::{find_in_path, fresh_profile_dir, remove_profile_dir, Process};
use super::PageMessages;
use anyhow::{bail, Result};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// Chromium's WebGL backend (its ANGLE backend), `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Backend {
    /// ANGLE on SwiftShader (Vulkan on the CPU): fp32 for every precision qualifier.
    Swiftshader,
    /// ANGLE on the system's EGL/GLES driver (Mesa llvmpipe here).
    GlesEgl,
}

impl Backend {
    pub fn name(self) -> &'static str {
        match self {
            Backend::Swiftshader => "swiftshader",
            Backend::GlesEgl => "gles-egl",
        }
    }

    fn flags(self) -> &'static [&'static str] {
        match self {
            Backend::Swiftshader => &["--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
            Backend::GlesEgl => &["--use-angle=gles-egl"],
        }
    }
}

/// Flags for every run: headless, no sandbox (this runs as root in containers), the GPU
/// blocklist ignored, and everything that would reach the network off (this machine refuses
/// outside connections, and a check must not depend on them), console to stderr.
pub const COMMON_FLAGS: [&str; 13] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu-sandbox",
    "--ignore-gpu-blocklist",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--disable-extensions",
    "--mute-audio",
    "--enable-logging=stderr",
    "--v=0",
];

/// The names `--chromium` defaults to, looked up in PATH in this order.
pub const DEFAULT_NAMES: [&str; 3] = ["chromium", "chromium-browser", "google-chrome"];

/// `explicit`, or the first of [`DEFAULT_NAMES`] in PATH; an error says how to get one.
pub fn locate(explicit: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = explicit {
        if p.is_file() {
            return Ok(p.to_path_buf());
        }
        bail!("--chromium {}: no such file", p.display());
    }
    if let Some(found) = find_in_path(&DEFAULT_NAMES) {
        return Ok(found);
    }
    bail!(
        "Chromium not found (looked for {} in PATH): install it (scripts/setup.sh does: \
         apt-get install -y chromium) or name it with --chromium PATH",
        DEFAULT_NAMES.join(", ")
    )
}

/// Sort Chromium's stderr lines into [`PageMessages`], without their `[pid:tid:time:LEVEL:file]`
/// prefix; everything else it logs (D-Bus, sandbox, ...) is not about the page.
pub fn page_messages(stderr: &[String]) -> PageMessages {
    let mut out = PageMessages::default();
    for l in stderr {
        let about_page = l.contains(":CONSOLE")
            || l.contains("GL_INVALID")
            || l.contains("GL_OUT_OF_MEMORY")
            || l.contains("CONTEXT_LOST");
        if !about_page {
            continue;
        }
        let text = match l.find("] ") {
            Some(i) => l[i + 2..].to_string(),
            None => l.clone(),
        };
        if text.contains("GL Driver Message (OpenGL, Performance,") {
            out.notes.push(text);
        } else {
            out.warnings.push(text);
        }
    }
    out
}

/// A running headless Chromium showing one URL; stopped (its whole process group) when dropped.
pub struct Chromium {
    process: Process,
    profile: PathBuf,
}

impl Chromium {
    /// Start `chromium` on `url` with `backend`, a fresh profile folder, and the flags above.
    pub fn launch(chromium: &Path, backend: Backend, url: &str) -> Result<Chromium> {
        let profile = fresh_profile_dir("chromium")?;
        let process = Process::spawn(
            Command::new(chromium)
                .args(COMMON_FLAGS)
                .args(backend.flags())
                .arg(format!("--user-data-dir={}", profile.display()))
                .arg(url)
                .stdout(Stdio::null()),
            &chromium.display().to_string(),
            // Its profile is thrown away: nothing to shut down cleanly.
            Duration::ZERO,
        );
        match process {
            Ok(process) => Ok(Chromium { process, profile }),
            Err(e) => {
                remove_profile_dir(&profile);
                Err(e)
            }
        }
    }

    /// Whether Chromium has exited (it should not, before the page is done).
    pub fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.process.exited()
    }

    /// Stop Chromium and return everything it wrote to stderr.
    pub fn stop(mut self) -> Vec<String> {
        self.process.stop()
    }
}

impl Drop for Chromium {
    fn drop(&mut self) {
        self.process.stop();
        remove_profile_dir(&self.profile);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn console_lines_and_gl_errors_are_the_page_messages() {
        let stderr = [
            "[1:2:1216/150333.9:ERROR:dbus/bus.cc:405] Failed to connect to the bus".to_string(),
            "[1:1:1216/150334.8:INFO:CONSOLE:3] \"WebGL: INVALID_ENUM: bindTexture: invalid target\", source: http://127.0.0.1:1/replay.js (3)".to_string(),
            "[9:9:1216/1.0:ERROR:gpu/x.cc:1] [.WebGL-0x1]GL_INVALID_OPERATION: glDrawArrays: bad".to_string(),
            "[1:1:1216/1.0:INFO:CONSOLE:0] \"[.WebGL-0x2]GL Driver Message (OpenGL, Performance, GL_CLOSE_PATH_NV, High): GPU stall due to ReadPixels\"".to_string(),
        ];
        let m = page_messages(&stderr);
        assert_eq!(
            m.warnings,
            [
                "\"WebGL: INVALID_ENUM: bindTexture: invalid target\", source: http://127.0.0.1:1/replay.js (3)",
                "[.WebGL-0x1]GL_INVALID_OPERATION: glDrawArrays: bad"
            ]
        );
        assert_eq!(m.notes.len(), 1);
        assert!(m.notes[0].contains("GPU stall due to ReadPixels"));
    }

    #[test]
    fn a_missing_chromium_says_how_to_get_one() {
        let e = locate(Some(Path::new("/nonexistent/chromium")))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/nonexistent/chromium") && e.contains("no such file"),
            "{e}"
        );
    }
}

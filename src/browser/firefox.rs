//! Firefox for the replay page: a WebGL implementation independent of Chromium's (Gecko's own
//! validator and shader translator, drawing with the desktop GL driver, where Chromium's WebGL
//! is ANGLE). Its `--headless` mode gives no WebGL on this machine, so it runs under an X server
//! of portloss's own — Xvfb, on a display number Xvfb picks free itself (`-displayfd`), stopped
//! with Firefox — with a fresh profile whose `user.js` ([`USER_PREFS`]) turns WebGL on and keeps
//! Firefox off the network.
//!
//! Firefox has no console logging of Chromium's kind. With `browser.dom.window.dump.enabled` it
//! writes JavaScript warnings and errors to stderr as `JavaScript warning: SOURCE, line N: TEXT`,
//! WebGL's own ("WebGL warning: …") among them; [`page_messages`] reads those. The page's
//! `getError` results and failed calls reach portloss by its POSTs, as with Chromium.

use super::process::{find_in_path, fresh_profile_dir, remove_profile_dir, Process};
use super::PageMessages;
use anyhow::{bail, Context, Result};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// The names `--firefox` defaults to, looked up in PATH in this order.
pub const DEFAULT_NAMES: [&str; 2] = ["firefox-esr", "firefox"];

/// The profile's preferences (name, value as a JavaScript literal), written as its `user.js`.
pub const USER_PREFS: &[(&str, &str)] = &[
    // WebGL on whatever GL it finds (llvmpipe is on Firefox's blocklist), the renderer named in
    // full for the report, and every WebGL warning reported (the default stops at 32).
    ("webgl.force-enabled", "true"),
    ("webgl.sanitize-unmasked-renderer", "false"),
    ("webgl.max-warnings-per-context", "100000"),
    // JavaScript warnings and errors, WebGL's among them, to stderr.
    ("browser.dom.window.dump.enabled", "true"),
    // Off the network: every connection but to 127.0.0.1 (never proxied) goes to a proxy on
    // 127.0.0.1:1, where nothing listens, and names are never looked up (no DNS over HTTPS,
    // no prefetch, no HTTPS records).
    ("network.proxy.type", "1"),
    ("network.proxy.http", "\"127.0.0.1\""),
    ("network.proxy.http_port", "1"),
    ("network.proxy.ssl", "\"127.0.0.1\""),
    ("network.proxy.ssl_port", "1"),
    ("network.proxy.share_proxy_settings", "true"),
    ("network.proxy.no_proxies_on", "\"127.0.0.1\""),
    ("network.trr.mode", "5"),
    ("network.dns.disablePrefetch", "true"),
    ("network.dns.use_https_rr_as_altsvc", "false"),
    ("network.dns.echconfig.enabled", "false"),
    ("network.prefetch-next", "false"),
    ("network.http.speculative-parallel-limit", "0"),
    ("network.captive-portal-service.enabled", "false"),
    ("network.connectivity-service.enabled", "false"),
    // ... and nothing that would try: Remote Settings (read from a data: URL, which
    // MOZ_REMOTE_SETTINGS_DEVTOOLS lets a profile set), updates, telemetry, experiments, safe
    // browsing, add-on and plugin updates, certificate revocation, location, accounts.
    ("services.settings.server", "\"data:,#remote-settings-off\""),
    ("app.update.disabledForTesting", "true"),
    ("app.normandy.enabled", "false"),
    ("messaging-system.rsexperimentloader.enabled", "false"),
    ("datareporting.policy.dataSubmissionEnabled", "false"),
    ("datareporting.policy.firstRunURL", "\"\""),
    ("datareporting.healthreport.uploadEnabled", "false"),
    ("toolkit.telemetry.enabled", "false"),
    ("toolkit.telemetry.unified", "false"),
    ("toolkit.telemetry.archive.enabled", "false"),
    ("toolkit.telemetry.reportingpolicy.firstRun", "false"),
    ("browser.ping-centre.telemetry", "false"),
    ("browser.safebrowsing.malware.enabled", "false"),
    ("browser.safebrowsing.phishing.enabled", "false"),
    ("browser.safebrowsing.downloads.enabled", "false"),
    ("browser.safebrowsing.update.enabled", "false"),
    ("extensions.update.enabled", "false"),
    ("extensions.getAddons.cache.enabled", "false"),
    ("extensions.blocklist.enabled", "false"),
    ("extensions.systemAddon.update.enabled", "false"),
    ("media.gmp-manager.updateEnabled", "false"),
    ("security.OCSP.enabled", "0"),
    ("security.remote_settings.crlite_filters.enabled", "false"),
    ("browser.search.update", "false"),
    ("browser.region.network.url", "\"\""),
    ("geo.provider.network.url", "\"\""),
    ("identity.fxaccounts.enabled", "false"),
    ("browser.discovery.enabled", "false"),
    // A first start like any other: no default-browser question, welcome page, new-tab feeds or
    // crash recovery.
    ("browser.shell.checkDefaultBrowser", "false"),
    ("browser.startup.page", "0"),
    ("browser.startup.homepage_override.mstone", "\"ignore\""),
    ("startup.homepage_welcome_url", "\"\""),
    ("browser.aboutwelcome.enabled", "false"),
    ("browser.newtabpage.enabled", "false"),
    ("browser.newtabpage.activity-stream.feeds.topsites", "false"),
    (
        "browser.newtabpage.activity-stream.feeds.system.topsites",
        "false",
    ),
    ("browser.topsites.contile.enabled", "false"),
    ("toolkit.startup.max_resumed_crashes", "-1"),
    ("browser.sessionstore.resume_from_crash", "false"),
];

/// `user.js` of [`USER_PREFS`].
pub fn user_js() -> String {
    USER_PREFS
        .iter()
        .map(|(name, value)| format!("user_pref(\"{name}\", {value});\n"))
        .collect()
}

/// The X server's arguments: the display number it picks is written to fd 1 once it accepts
/// connections; no TCP.
pub const XVFB_ARGS: [&str; 7] = [
    "-displayfd",
    "1",
    "-screen",
    "0",
    "1280x1024x24",
    "-nolisten",
    "tcp",
];

/// How long Xvfb may take to accept connections.
const XVFB_START: Duration = Duration::from_secs(20);

/// `explicit`, or the first of [`DEFAULT_NAMES`] in PATH; an error says how to get one.
pub fn locate(explicit: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = explicit {
        if p.is_file() {
            return Ok(p.to_path_buf());
        }
        bail!("--firefox {}: no such file", p.display());
    }
    if let Some(found) = find_in_path(&DEFAULT_NAMES) {
        return Ok(found);
    }
    bail!(
        "Firefox not found (looked for {} in PATH): install it (scripts/setup.sh does: \
         apt-get install -y firefox-esr xvfb xauth) or name it with --firefox PATH",
        DEFAULT_NAMES.join(", ")
    )
}

/// Sort Firefox's stderr into [`PageMessages`]: the JavaScript warnings and errors whose source
/// is the page (a URL starting with `origin`) or that are WebGL's (Gecko reports those without a
/// source); the rest (Firefox's own scripts, GLib, D-Bus) is not about the page. Firefox's notice
/// that `WEBGL_debug_renderer_info` is deprecated is a note: the page's description of its
/// context asks for that extension, no call of the trace does.
pub fn page_messages(stderr: &[String], origin: &str) -> PageMessages {
    let mut out = PageMessages::default();
    for l in stderr {
        let Some(rest) = l
            .strip_prefix("JavaScript warning: ")
            .or_else(|| l.strip_prefix("JavaScript error: "))
        else {
            continue;
        };
        // SOURCE, line N: TEXT
        let (source, text) = match rest.split_once(", line ") {
            Some((source, after)) => (
                source,
                after.split_once(": ").map(|(_, t)| t).unwrap_or(after),
            ),
            None => ("", rest),
        };
        if !(source.starts_with(origin) || text.starts_with("WebGL")) {
            continue;
        }
        if text.contains("WEBGL_debug_renderer_info is deprecated") {
            out.notes.push(l.clone());
        } else {
            out.warnings.push(l.clone());
        }
    }
    out
}

/// Xvfb on a display of its own choosing; stopped (SIGTERM first) when dropped.
struct Xvfb {
    process: Process,
    display: u32,
}

impl Xvfb {
    fn start() -> Result<Xvfb> {
        let Some(exe) = find_in_path(&["Xvfb"]) else {
            bail!(
                "Xvfb not found in PATH: Firefox needs an X server for WebGL (its --headless \
                 mode has none here); install it (scripts/setup.sh does: apt-get install -y \
                 xvfb xauth)"
            );
        };
        let mut process = Process::spawn(
            Command::new(&exe).args(XVFB_ARGS).stdout(Stdio::piped()),
            &exe.display().to_string(),
            // SIGTERM first: Xvfb removes its lock file and socket on it.
            Duration::from_secs(2),
        )?;
        let stdout = process.take_stdout().expect("stdout is piped");
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let read = BufReader::new(stdout).read_line(&mut line);
            tx.send(read.map(|_| line)).ok();
        });
        let failed = |process: &mut Process, why: String| -> anyhow::Error {
            let stderr = process.stop();
            anyhow::anyhow!(
                "Xvfb ({}) did not start: {why}{}",
                XVFB_ARGS.join(" "),
                if stderr.is_empty() {
                    String::new()
                } else {
                    format!("; it said:\n{}", stderr.join("\n"))
                }
            )
        };
        match rx.recv_timeout(XVFB_START) {
            Ok(Ok(line)) => match line.trim().parse() {
                Ok(display) => Ok(Xvfb { process, display }),
                Err(_) if line.is_empty() => {
                    Err(failed(&mut process, "it exited without a display".into()))
                }
                Err(_) => Err(failed(
                    &mut process,
                    format!("it wrote {line:?} for its display number"),
                )),
            },
            Ok(Err(e)) => Err(failed(&mut process, format!("reading its display: {e}"))),
            Err(_) => Err(failed(
                &mut process,
                format!("no display after {} s", XVFB_START.as_secs()),
            )),
        }
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        self.process.stop();
    }
}

/// A running Firefox showing one URL under an Xvfb of its own; both stopped (Firefox's whole
/// process group, then Xvfb) and the profile removed when dropped.
pub struct Firefox {
    // Field order is drop order: Firefox before its X server.
    process: Process,
    xvfb: Xvfb,
    profile: PathBuf,
}

impl Firefox {
    /// Start Xvfb, then `firefox` on `url` with a fresh profile of [`USER_PREFS`].
    pub fn launch(firefox: &Path, url: &str) -> Result<Firefox> {
        let xvfb = Xvfb::start()?;
        let profile = fresh_profile_dir("firefox")?;
        let started = std::fs::write(profile.join("user.js"), user_js())
            .with_context(|| format!("cannot write {}", profile.join("user.js").display()))
            .and_then(|()| {
                Process::spawn(
                    Command::new(firefox)
                        .arg("--profile")
                        .arg(&profile)
                        .args(["--no-remote", "--new-instance", url])
                        .env("DISPLAY", format!(":{}", xvfb.display))
                        // Headless Firefox has no WebGL here; Wayland is not what it should use.
                        .env_remove("MOZ_HEADLESS")
                        .env_remove("WAYLAND_DISPLAY")
                        .env("MOZ_CRASHREPORTER_DISABLE", "1")
                        // Lets user.js's services.settings.server take effect (see USER_PREFS).
                        .env("MOZ_REMOTE_SETTINGS_DEVTOOLS", "1")
                        // Its stdout is its own scripts' console, nothing about the page.
                        .stdout(Stdio::null()),
                    &firefox.display().to_string(),
                    // Its profile is thrown away: nothing to shut down cleanly.
                    Duration::ZERO,
                )
            });
        match started {
            Ok(process) => Ok(Firefox {
                process,
                xvfb,
                profile,
            }),
            Err(e) => {
                remove_profile_dir(&profile);
                Err(e)
            }
        }
    }

    /// The X display Firefox draws on (`:N`).
    pub fn display(&self) -> String {
        format!(":{}", self.xvfb.display)
    }

    /// Whether Firefox has exited (it should not, before the page is done).
    pub fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.process.exited()
    }

    /// Stop Firefox and return everything it wrote to stderr.
    pub fn stop(mut self) -> Vec<String> {
        self.process.stop()
    }
}

impl Drop for Firefox {
    fn drop(&mut self) {
        self.process.stop();
        remove_profile_dir(&self.profile);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pages_javascript_warnings_and_webgls_are_the_page_messages() {
        let origin = "http://127.0.0.1:4242/";
        let stderr = [
            "[Parent 1, Main Thread] WARNING: Failed to create DBus proxy for org.a11y.Bus",
            "JavaScript warning: http://127.0.0.1:4242/replay.js, line 71: WEBGL_debug_renderer_info is deprecated in Firefox and will be removed. Please use RENDERER.",
            "JavaScript warning: , line 0: WebGL warning: bindTexture: Bad `texTarget`: 0x8c1a",
            "JavaScript error: resource://gre/modules/X.sys.mjs, line 3: NetworkError",
            "JavaScript error: http://127.0.0.1:4242/replay.js, line 9: TypeError: x is null",
            "JavaScript warning: http://127.0.0.1:9999/other.js, line 1: not this page",
        ]
        .map(String::from);
        let m = page_messages(&stderr, origin);
        assert_eq!(
            m.warnings,
            [
                "JavaScript warning: , line 0: WebGL warning: bindTexture: Bad `texTarget`: 0x8c1a",
                "JavaScript error: http://127.0.0.1:4242/replay.js, line 9: TypeError: x is null",
            ]
        );
        assert_eq!(m.notes.len(), 1);
        assert!(m.notes[0].contains("WEBGL_debug_renderer_info"));
    }

    #[test]
    fn user_js_has_webgl_on_and_every_connection_on_a_dead_local_proxy() {
        let js = user_js();
        for line in [
            "user_pref(\"webgl.force-enabled\", true);",
            "user_pref(\"network.proxy.type\", 1);",
            "user_pref(\"network.proxy.http\", \"127.0.0.1\");",
            "user_pref(\"network.proxy.http_port\", 1);",
            "user_pref(\"network.trr.mode\", 5);",
            "user_pref(\"app.update.disabledForTesting\", true);",
        ] {
            assert!(js.lines().any(|l| l == line), "{line} not in:\n{js}");
        }
        let names: Vec<_> = USER_PREFS.iter().map(|(n, _)| n).collect();
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), names.len(), "a preference set twice");
    }

    #[test]
    fn a_missing_firefox_says_how_to_name_one() {
        let e = locate(Some(Path::new("/nonexistent/firefox")))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--firefox /nonexistent/firefox") && e.contains("no such file"),
            "{e}"
        );
    }
}

//! Records bound to one driver's bits: a checksum or a figure written to 7 digits holds only on
//! the driver it was taken on, so it carries that driver's GL_RENDERER and GL_VERSION (of the
//! gl4 context). A test asks [`Driver::applies`] before it compares with the record; on another
//! driver it says the record does not apply and checks its independent bounds instead.

use portloss::context::Headless;
use portloss::profile::ProfileKind;
use std::sync::OnceLock;

/// The driver a record was taken on, as its gl4 context reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Driver {
    pub renderer: &'static str,
    pub version: &'static str,
}

/// Mesa 22.3 llvmpipe (Debian 12), where the records of `ao/pipeline.rs` and `tess/vs.rs` were
/// taken.
pub const MESA_22_3_LLVMPIPE: Driver = Driver {
    renderer: "llvmpipe (LLVM 15.0.6, 256 bits)",
    version: "4.5 (Core Profile) Mesa 22.3.6",
};

/// This machine's gl4 context: (GL_RENDERER, GL_VERSION), asked once.
pub fn this_machine() -> &'static (String, String) {
    static DRIVER: OnceLock<(String, String)> = OnceLock::new();
    DRIVER.get_or_init(|| {
        let headless = Headless::open().unwrap_or_else(|e| panic!("no EGL display: {e:#}"));
        let gl4 = headless
            .create(ProfileKind::Gl4)
            .unwrap_or_else(|e| panic!("no gl4 context: {e:#}"));
        (gl4.renderer.clone(), gl4.version.clone())
    })
}

impl Driver {
    /// Whether `record` (named in the message) was taken on this machine's driver; when not,
    /// says on stderr that it does not apply and that the test checks its bounds instead.
    pub fn applies(&self, record: &str) -> bool {
        self.applies_to(this_machine(), record)
    }

    fn applies_to(&self, (renderer, version): &(String, String), record: &str) -> bool {
        let same = renderer == self.renderer && version == self.version;
        if !same {
            eprintln!(
                "{record} was recorded on {} / {}; this machine is {renderer} / {version}: the \
                 record does not apply here, checking the independent bounds instead",
                self.renderer, self.version
            );
        }
        same
    }
}

#[test]
fn a_record_applies_only_on_its_own_driver() {
    let d = MESA_22_3_LLVMPIPE;
    let on = |r: &str, v: &str| d.applies_to(&(r.into(), v.into()), "a record");
    assert!(on(d.renderer, d.version));
    assert!(!on("llvmpipe (LLVM 16.0.6, 256 bits)", d.version));
    assert!(!on(d.renderer, "4.5 (Core Profile) Mesa 23.2.1"));
}

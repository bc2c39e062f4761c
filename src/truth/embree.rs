//! The scene's triangles in Embree 3 (Debian's `libembree-dev`, 3.13; Apache-2.0), for
//! closest-hit queries: a minimal binding of the few C functions used (`rtcore.h`), checked
//! against the 3.13.5 headers.
//!
//! Embree is the truth's tracer because it is 3–4× faster than the obvhs CWBVH that served
//! before on this machine's CPUs (`portloss bench truth` measures both on the same rays); the
//! docs/results.md gives the figures. The BVH is built on one thread ([`EmbreeScene::build`] says why),
//! and queries are made from the estimator's threads, which Embree allows on a committed scene.

use std::ffi::{c_char, c_uint, c_void};
use std::ptr;

use anyhow::{bail, Result};
use glam::Vec3;

use super::bvh::{Hit, Triangles};

type RtcDevice = *mut c_void;
type RtcScene = *mut c_void;
type RtcGeometry = *mut c_void;

const RTC_GEOMETRY_TYPE_TRIANGLE: c_uint = 0;
const RTC_BUFFER_TYPE_INDEX: c_uint = 0;
const RTC_BUFFER_TYPE_VERTEX: c_uint = 1;
const RTC_FORMAT_UINT3: c_uint = 0x5003;
const RTC_FORMAT_FLOAT3: c_uint = 0x9003;
const RTC_BUILD_QUALITY_HIGH: c_uint = 2;
const RTC_INVALID_GEOMETRY_ID: c_uint = u32::MAX;
const RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT: c_uint = 0;

/// `struct RTCRay` (16-byte aligned).
#[repr(C, align(16))]
#[derive(Clone, Copy)]
struct RtcRay {
    org: [f32; 3],
    tnear: f32,
    dir: [f32; 3],
    time: f32,
    tfar: f32,
    mask: c_uint,
    id: c_uint,
    flags: c_uint,
}

/// `struct RTCHit` (16-byte aligned; RTC_MAX_INSTANCE_LEVEL_COUNT is 1 in Debian's build).
#[repr(C, align(16))]
#[derive(Clone, Copy)]
struct RtcHit {
    ng: [f32; 3],
    u: f32,
    v: f32,
    prim_id: c_uint,
    geom_id: c_uint,
    inst_id: [c_uint; 1],
}

#[repr(C)]
#[derive(Clone, Copy)]
struct RtcRayHit {
    ray: RtcRay,
    hit: RtcHit,
}

/// Rays in a packet ([`EmbreeScene::closest_hits`]).
pub const PACKET: usize = 16;

/// `struct RTCRayHit16`: `struct RTCRay16` then `struct RTCHit16`, structure of arrays,
/// 64-byte aligned.
#[repr(C, align(64))]
struct RtcRayHit16 {
    org: [[f32; PACKET]; 3],
    tnear: [f32; PACKET],
    dir: [[f32; PACKET]; 3],
    time: [f32; PACKET],
    tfar: [f32; PACKET],
    mask: [c_uint; PACKET],
    id: [c_uint; PACKET],
    flags: [c_uint; PACKET],
    ng: [[f32; PACKET]; 3],
    u: [f32; PACKET],
    v: [f32; PACKET],
    prim_id: [c_uint; PACKET],
    geom_id: [c_uint; PACKET],
    inst_id: [c_uint; PACKET],
}

/// `struct RTCIntersectContext` (RTC_MIN_WIDTH 0, one instance level).
#[repr(C)]
struct RtcIntersectContext {
    flags: c_uint,
    filter: *const c_void,
    inst_id: [c_uint; 1],
}

#[link(name = "embree3")]
extern "C" {
    fn rtcNewDevice(config: *const c_char) -> RtcDevice;
    fn rtcReleaseDevice(device: RtcDevice);
    fn rtcGetDeviceError(device: RtcDevice) -> c_uint;
    fn rtcNewScene(device: RtcDevice) -> RtcScene;
    fn rtcReleaseScene(scene: RtcScene);
    fn rtcSetSceneBuildQuality(scene: RtcScene, quality: c_uint);
    fn rtcCommitScene(scene: RtcScene);
    fn rtcNewGeometry(device: RtcDevice, kind: c_uint) -> RtcGeometry;
    fn rtcReleaseGeometry(geometry: RtcGeometry);
    fn rtcSetNewGeometryBuffer(
        geometry: RtcGeometry,
        kind: c_uint,
        slot: c_uint,
        format: c_uint,
        byte_stride: usize,
        item_count: usize,
    ) -> *mut c_void;
    fn rtcCommitGeometry(geometry: RtcGeometry);
    fn rtcAttachGeometry(scene: RtcScene, geometry: RtcGeometry) -> c_uint;
    fn rtcIntersect1(scene: RtcScene, context: *mut RtcIntersectContext, rayhit: *mut RtcRayHit);
    fn rtcIntersect16(
        valid: *const i32,
        scene: RtcScene,
        context: *mut RtcIntersectContext,
        rayhit: *mut RtcRayHit16,
    );
    fn rtcGetDeviceProperty(device: RtcDevice, prop: c_uint) -> isize;
}

const RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED: c_uint = 34;

/// The mesh's usable triangles in a committed Embree scene.
pub struct EmbreeScene {
    device: RtcDevice,
    scene: RtcScene,
    /// Mesh triangle index of each Embree primitive.
    source: Vec<u32>,
}

// A committed scene is read-only and Embree allows queries on it from any number of threads.
unsafe impl Send for EmbreeScene {}
unsafe impl Sync for EmbreeScene {}

fn device_error(device: RtcDevice, what: &str) -> Result<()> {
    // SAFETY: `device` is a live device.
    let code = unsafe { rtcGetDeviceError(device) };
    if code != 0 {
        let name = match code {
            2 => "invalid argument",
            3 => "invalid operation",
            4 => "out of memory",
            5 => "unsupported CPU",
            6 => "cancelled",
            _ => "unknown error",
        };
        bail!("Embree: {what} failed: {name} (RTCError {code})");
    }
    Ok(())
}

impl EmbreeScene {
    /// A scene of `tris` (empty is allowed: nothing is ever hit). Built at high quality (SAH
    /// with spatial splits) on one build thread (device config `threads=1`): Embree's
    /// multi-threaded high-quality build is not deterministic, and a different BVH can pick
    /// another triangle at a shared edge; built alone it is, and `portloss bench truth` checks
    /// it every run. On the hall's AO rays it traced 11 % faster than the medium-quality
    /// (multi-threaded SAH) build that served before, with the same hits to 1.2e-7 of t (436
    /// of 7.4 million rays on the other triangle of an edge), and built in 0.08 s. Without the
    /// robust flag: its watertight triangle test cost 27 % of the rays/s on the hall's AO rays
    /// and changed the hit of about 1 ray in 7 million there, far below the truth's noise.
    pub fn build(tris: &Triangles) -> Result<EmbreeScene> {
        let config = c"verbose=0,threads=1";
        // SAFETY: plain C calls; every pointer passed is live for the call, the buffers
        // Embree allocates are written within the sizes asked for.
        unsafe {
            let device = rtcNewDevice(config.as_ptr());
            if device.is_null() {
                bail!("Embree: rtcNewDevice failed (is libembree3 3.13 installed? scripts/setup.sh installs it)");
            }
            let scene = rtcNewScene(device);
            let out = EmbreeScene {
                device,
                scene,
                source: tris.source.clone(),
            };
            device_error(device, "creating the scene")?;
            rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
            if !tris.corners.is_empty() {
                let geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
                device_error(device, "creating the triangle geometry")?;
                let n = tris.corners.len();
                let vb = rtcSetNewGeometryBuffer(
                    geom,
                    RTC_BUFFER_TYPE_VERTEX,
                    0,
                    RTC_FORMAT_FLOAT3,
                    12,
                    3 * n,
                ) as *mut f32;
                let ib = rtcSetNewGeometryBuffer(
                    geom,
                    RTC_BUFFER_TYPE_INDEX,
                    0,
                    RTC_FORMAT_UINT3,
                    12,
                    n,
                ) as *mut u32;
                if vb.is_null() || ib.is_null() {
                    rtcReleaseGeometry(geom);
                    device_error(device, "allocating the triangle buffers")?;
                    bail!("Embree: allocating the triangle buffers failed");
                }
                // Three corners of its own per triangle (no shared vertices: the corners are
                // the ones the mesh's indices name, after the skipping of unusable triangles).
                let verts = std::slice::from_raw_parts_mut(vb, 9 * n);
                let idx = std::slice::from_raw_parts_mut(ib, 3 * n);
                for (i, t) in tris.corners.iter().enumerate() {
                    for (c, p) in t.iter().enumerate() {
                        verts[9 * i + 3 * c..9 * i + 3 * c + 3].copy_from_slice(&p.to_array());
                        idx[3 * i + c] = (3 * i + c) as u32;
                    }
                }
                rtcCommitGeometry(geom);
                rtcAttachGeometry(scene, geom);
                rtcReleaseGeometry(geom);
                device_error(device, "attaching the triangles")?;
            }
            rtcCommitScene(scene);
            device_error(device, "building the BVH")?;
            Ok(out)
        }
    }

    /// The closest hit of the ray `origin + t·dir`, `tmin ≤ t ≤ tmax`, both faces (the caller
    /// checks that origin and direction are finite).
    #[inline]
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> Option<Hit> {
        let mut rh = RtcRayHit {
            ray: RtcRay {
                org: origin.to_array(),
                tnear: tmin,
                dir: dir.to_array(),
                time: 0.0,
                tfar: tmax,
                mask: u32::MAX,
                id: 0,
                flags: 0,
            },
            hit: RtcHit {
                ng: [0.0; 3],
                u: 0.0,
                v: 0.0,
                prim_id: RTC_INVALID_GEOMETRY_ID,
                geom_id: RTC_INVALID_GEOMETRY_ID,
                inst_id: [RTC_INVALID_GEOMETRY_ID],
            },
        };
        let mut ctx = RtcIntersectContext {
            flags: RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
            filter: ptr::null(),
            inst_id: [RTC_INVALID_GEOMETRY_ID],
        };
        // SAFETY: the scene is committed and alive; `rh` and `ctx` are valid for the call.
        unsafe { rtcIntersect1(self.scene, &mut ctx, &mut rh) };
        (rh.hit.geom_id != RTC_INVALID_GEOMETRY_ID).then(|| Hit {
            t: rh.ray.tfar,
            triangle: self.source[rh.hit.prim_id as usize],
        })
    }
}

impl EmbreeScene {
    /// The closest hits of up to [`PACKET`] rays from one origin, `dirs[j]` for j < `dirs.len()`,
    /// `tmin ≤ t ≤ tmax`, into `out[j]`, as one packet (`rtcIntersect16`). The same hits as
    /// [`EmbreeScene::closest_hit`] ray by ray, faster for the AO rays of a point, which share
    /// the BVH nodes near it.
    #[inline]
    pub fn closest_hits(
        &self,
        origin: Vec3,
        dirs: &[Vec3],
        tmin: f32,
        tmax: f32,
        out: &mut [Option<Hit>],
    ) {
        /// rtcIntersect16's lane mask, 64-byte aligned.
        #[repr(C, align(64))]
        struct Valid([i32; PACKET]);
        let n = dirs.len().min(PACKET);
        let mut valid = Valid([0; PACKET]);
        let mut rh = RtcRayHit16 {
            org: [[origin.x; PACKET], [origin.y; PACKET], [origin.z; PACKET]],
            tnear: [tmin; PACKET],
            dir: [[0.0; PACKET]; 3],
            time: [0.0; PACKET],
            tfar: [tmax; PACKET],
            mask: [u32::MAX; PACKET],
            id: [0; PACKET],
            flags: [0; PACKET],
            ng: [[0.0; PACKET]; 3],
            u: [0.0; PACKET],
            v: [0.0; PACKET],
            prim_id: [RTC_INVALID_GEOMETRY_ID; PACKET],
            geom_id: [RTC_INVALID_GEOMETRY_ID; PACKET],
            inst_id: [RTC_INVALID_GEOMETRY_ID; PACKET],
        };
        for (j, d) in dirs.iter().take(n).enumerate() {
            valid.0[j] = -1;
            rh.dir[0][j] = d.x;
            rh.dir[1][j] = d.y;
            rh.dir[2][j] = d.z;
        }
        let mut ctx = RtcIntersectContext {
            flags: RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
            filter: ptr::null(),
            inst_id: [RTC_INVALID_GEOMETRY_ID],
        };
        // SAFETY: the scene is committed and alive; `valid` and `rh` are 64-byte aligned
        // 16-lane arrays as rtcIntersect16 requires.
        unsafe { rtcIntersect16(valid.0.as_ptr(), self.scene, &mut ctx, &mut rh) };
        for (j, o) in out.iter_mut().take(n).enumerate() {
            *o = (rh.geom_id[j] != RTC_INVALID_GEOMETRY_ID).then(|| Hit {
                t: rh.tfar[j],
                triangle: self.source[rh.prim_id[j] as usize],
            });
        }
    }

    /// Whether this CPU and build trace 16-ray packets natively (else Embree splits them).
    pub fn native_packets(&self) -> bool {
        // SAFETY: `device` is live.
        unsafe {
            rtcGetDeviceProperty(self.device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) == 1
        }
    }
}

impl Drop for EmbreeScene {
    fn drop(&mut self) {
        // SAFETY: both handles are live and owned by this value.
        unsafe {
            rtcReleaseScene(self.scene);
            rtcReleaseDevice(self.device);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_binding_matches_the_c_layout() {
        // Sizes from embree3/rtcore_ray.h and rtcore_common.h (3.13.5, x86_64).
        assert_eq!(std::mem::size_of::<RtcRay>(), 48);
        assert_eq!(std::mem::size_of::<RtcHit>(), 32);
        assert_eq!(std::mem::size_of::<RtcRayHit>(), 80);
        assert_eq!(std::mem::size_of::<RtcIntersectContext>(), 24);
        assert_eq!(std::mem::size_of::<RtcRayHit16>(), 20 * 64);
        assert_eq!(std::mem::align_of::<RtcRayHit16>(), 64);
    }
}

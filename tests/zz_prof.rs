// TEMPORARY profiling harness (to be deleted).
use portloss::tess::{TessMesh, Tessellator};
use std::time::Instant;
#[test]
#[ignore]
fn prof() {
    let (meshes, _) = portloss::tess::bench::standard_meshes(std::path::Path::new("../shared/assets"));
    let level: u32 = std::env::var("L").map(|s| s.parse().unwrap()).unwrap_or(3);
    let runs: usize = std::env::var("RUNS").map(|s| s.parse().unwrap()).unwrap_or(60);
    for (name, m) in &meshes {
        if name != "sibenik" { continue; }
        let t = Tessellator::new(m).unwrap();
        let mut out = TessMesh::default();
        t.run_into(level, 1, &mut out).unwrap();
        let reference = out.clone();
        let mut v = Vec::new();
        for _ in 0..runs {
            let s = Instant::now();
            t.run_into(level, 1, &mut out).unwrap();
            v.push(s.elapsed().as_secs_f64() * 1e3);
        }
        v.sort_by(|a, b| a.total_cmp(b));
        let bytes = out.vertex_count() * 24 + out.indices.len() * 4;
        let mut buf = vec![1u64; bytes / 8];
        let mut f = Vec::new();
        for r in 0..runs { let s = Instant::now(); buf.fill(r as u64 * 0x9E3779B97F4A7C15); std::hint::black_box(&mut buf); f.push(s.elapsed().as_secs_f64()*1e3); }
        f.sort_by(|a, b| a.total_cmp(b));
        println!("{name} L{level}: eval min {:.3} median {:.3} ms; floor min {:.3} median {:.3}; ratio(median) {:.2}", v[0], v[v.len()/2], f[0], f[f.len()/2], v[v.len()/2]/f[f.len()/2]);
        let h = |o: &TessMesh| { let mut x = 0u64; for p in o.positions.iter().chain(&o.normals) { for c in p.to_array() { x = x.wrapping_mul(31).wrapping_add(c.to_bits() as u64);} } for &i in &o.indices { x = x.wrapping_mul(31).wrapping_add(i as u64);} x };
        println!("hash {:016x} same-as-first {}", h(&out), out == reference);
    }
}

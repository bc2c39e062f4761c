//! WGSL's uniformity analysis on its corpus (tests/data/wgsl-uniformity/: cases of the WebGPU
//! CTS's uniformity tests and the WGSL specification's examples, and portloss's own, each with
//! the verdict it expects in a `// verdict:` header): `portloss check` gives every case that
//! verdict, with the line and the rule when it refuses, and Chromium's WebGPU (Tint) agrees.

use std::path::{Path, PathBuf};

/// One corpus file and the verdict its header states.
struct Case {
    path: PathBuf,
    name: String,
    source: String,
    refused: bool,
}

fn corpus() -> Vec<Case> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/wgsl-uniformity");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|path| {
            let source = std::fs::read_to_string(&path).unwrap();
            let verdict = source
                .lines()
                .find_map(|l| l.strip_prefix("// verdict: "))
                .unwrap_or_else(|| panic!("{}: no `// verdict:` header", path.display()));
            let refused = match verdict.trim() {
                "refused" => true,
                "accepted" => false,
                v => panic!("{}: verdict `{v}`", path.display()),
            };
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            Case {
                path,
                name,
                source,
                refused,
            }
        })
        .collect()
}

/// `portloss check` over the whole corpus: each file's line says ok or rejected as its header
/// expects; a rejection names the line, the built-in and WGSL's rule; the exit status is 1.
#[test]
fn check_gives_every_corpus_case_its_verdict() {
    let cases = corpus();
    assert!(cases.len() >= 100, "{} cases", cases.len());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_portloss"))
        .arg("check")
        .args(cases.iter().map(|c| &c.path))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let mut wrong = Vec::new();
    for case in &cases {
        let prefix = format!("{}: ", case.path.display());
        let line = stdout
            .lines()
            .find_map(|l| l.strip_prefix(&prefix))
            .unwrap_or_else(|| panic!("no line for {}:\n{stdout}", case.name));
        let refused = line.starts_with("rejected: ");
        if refused != case.refused {
            wrong.push(format!("{}: {line}", case.name));
        } else if refused {
            assert!(line.starts_with("rejected: line "), "{}: {line}", case.name);
            assert!(
                line.contains("must only be called from uniform control flow"),
                "{}: {line}",
                case.name
            );
            assert!(
                line.contains("[rule: WGSL uniformity analysis (§ 15.2 Uniformity)"),
                "{}: {line}",
                case.name
            );
        } else {
            assert!(line.starts_with("ok (wgsl"), "{}: {line}", case.name);
        }
    }
    let refused = cases.iter().filter(|c| c.refused).count();
    println!(
        "{} cases ({refused} refused, {} accepted), {} with another verdict",
        cases.len(),
        cases.len() - refused,
        wrong.len()
    );
    assert!(wrong.is_empty(), "verdicts differ:\n{}", wrong.join("\n"));
}

/// The page: each case through `createShaderModule`; its error messages from
/// `getCompilationInfo` (warnings are not refusals).
const VERDICTS_SCRIPT: &str = r#"
(async () => {
  const r = {errors: {}};
  try {
    const adapter = await navigator.gpu.requestAdapter();
    const device = await adapter.requestDevice();
    for (const [name, code] of Object.entries(DATA.cases)) {
      const m = device.createShaderModule({label: name, code});
      r.errors[name] = (await m.getCompilationInfo()).messages
        .filter(msg => msg.type === 'error')
        .map(msg => `${msg.lineNum}:${msg.linePos}: ${msg.message}`);
    }
  } catch (e) { r.error = String(e); }
  console.log('PORTLOSS_RESULT ' + JSON.stringify(r));
})();
"#;

/// Chromium's WebGPU (Tint, SwiftShader adapter, headless) refuses exactly the corpus cases
/// portloss refuses, and each case's header states that verdict. Measured here (Chromium 156):
/// see the printed agreement count.
#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn chromium_refuses_the_corpus_cases_portloss_refuses() {
    let cases = corpus();
    let sources: serde_json::Map<String, serde_json::Value> = cases
        .iter()
        .map(|c| (c.name.clone(), c.source.clone().into()))
        .collect();
    let data = serde_json::json!({ "cases": sources });
    let result =
        crate::webgpu::in_chromiums_webgpu(&format!("const DATA = {data};\n{VERDICTS_SCRIPT}"));
    assert!(result.get("error").is_none(), "{result}");
    let mut disagree = Vec::new();
    for case in &cases {
        let errors = result["errors"][&case.name]
            .as_array()
            .unwrap_or_else(|| panic!("no verdict for {}: {result}", case.name));
        let chromium_refuses = !errors.is_empty();
        let portloss = portloss::webgpu::wgsl::check_source(&case.name, &case.source);
        if chromium_refuses != portloss.is_err() || chromium_refuses != case.refused {
            disagree.push(format!(
                "{} (header: {}): Chromium {errors:?}, portloss {:?}",
                case.name,
                if case.refused { "refused" } else { "accepted" },
                portloss.err().map(|e| e.to_string())
            ));
        }
    }
    println!(
        "Chromium's WebGPU and portloss agree on {} of {} corpus cases",
        cases.len() - disagree.len(),
        cases.len()
    );
    assert!(
        disagree.is_empty(),
        "disagreements:\n{}",
        disagree.join("\n")
    );
}

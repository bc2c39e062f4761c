//! The thesis' own figures, as printed, to be shown beside portloss's: Chenyang Li, "Evaluating
//! Tessellation and Screen-Space Ambient Occlusion in WebGL-Based Real-Time Application", M.S.
//! thesis, Arizona State University, May 2017, Chapter 5 (Tables 2–6, pp. 38–40) and Chapter 6.
//! Its rows are the thesis' scenes: "Church" (Sibenik), "Monkey + tessellation" and "Monkey no
//! tessellation" (Suzanne); its columns SSAO, HBAO, HBAO+.

/// Where the figures come from, for the report.
pub const SOURCE: &str = "C. Li, Evaluating Tessellation and Screen-Space Ambient Occlusion in \
     WebGL-Based Real-Time Application, M.S. thesis, Arizona State University, 2017, Chapter 5";

/// The thesis' scene rows, in its order, with the portloss scene each maps to.
pub const SCENES: [(&str, &str); 3] = [
    ("Church", "sibenik"),
    ("Monkey + tessellation", "suzanne-tess"),
    ("Monkey no tessellation", "suzanne"),
];

/// A table of the thesis: per API (OpenGL, WebGL), per scene row of [`SCENES`], SSAO, HBAO,
/// HBAO+.
pub struct ApiTable {
    pub title: &'static str,
    pub page: u32,
    pub unit: &'static str,
    pub opengl: [[f64; 3]; 3],
    pub webgl: [[f64; 3]; 3],
}

/// Table 2, p. 38: the survey's mean quality score (1–10), images judged by eye.
pub const QUALITY_SCORE: ApiTable = ApiTable {
    title: "Table 2 Quality Score",
    page: 38,
    unit: "score 1-10",
    opengl: [[7.0, 8.1, 7.7], [7.0, 8.3, 7.9], [6.6, 7.9, 7.7]],
    webgl: [[7.6, 6.6, 5.1], [6.1, 8.0, 4.4], [6.0, 7.7, 4.4]],
};

/// Table 3, p. 39: frame rates on a GTX 970 (WebGL capped at 60 by the browser).
pub const GTX970_FPS: ApiTable = ApiTable {
    title: "Table 3 GTX 970 Framerates",
    page: 39,
    unit: "FPS",
    opengl: [
        [250.0, 125.0, 270.0],
        [200.0, 121.0, 212.0],
        [256.0, 142.0, 278.0],
    ],
    webgl: [[60.0; 3]; 3],
};

/// Table 5, p. 40: frame rates on a GTX 960M.
pub const GTX960M_FPS: ApiTable = ApiTable {
    title: "Table 5 GTX 960M Framerates",
    page: 40,
    unit: "FPS",
    opengl: [
        [102.0, 80.0, 103.0],
        [83.0, 50.0, 83.0],
        [105.0, 57.0, 106.0],
    ],
    webgl: [[43.0, 47.0, 60.0], [58.0, 56.0, 59.0], [59.0, 58.0, 60.0]],
};

/// A copies table of the thesis (WebGL only): per mesh (original, tessellated), per FPS band
/// (54–60, 45–50, 30–34), SSAO, HBAO, HBAO+.
pub struct CopiesTable {
    pub title: &'static str,
    pub page: u32,
    pub original: [[u32; 3]; 3],
    pub tessellated: [[u32; 3]; 3],
}

/// Table 4, p. 39.
pub const GTX970_COPIES: CopiesTable = CopiesTable {
    title: "Table 4 GTX 970 WebGL Additional Evaluation",
    page: 39,
    original: [[1374, 159, 243], [1669, 206, 305], [2376, 338, 456]],
    tessellated: [[320, 93, 225], [392, 125, 291], [592, 231, 438]],
};

/// Table 6, p. 39 (listed; printed on p. 40).
pub const GTX960M_COPIES: CopiesTable = CopiesTable {
    title: "Table 6 GTX 960M WebGL Additional Evaluation",
    page: 40,
    original: [[163, 61, 218], [792, 123, 330], [1325, 203, 525]],
    tessellated: [[116, 26, 80], [153, 78, 170], [242, 137, 291]],
};

/// How the thesis' set-up differs from portloss's reproduction, for the report.
pub const SETUP_DIFFERENCES: [&str; 7] = [
    "GPU: the thesis timed a GTX 970 and a GTX 960M; portloss times whatever this machine has \
     (on llvmpipe, a CPU rasterizer: compare ratios, not absolute times).",
    "Clock: the thesis counted frames per second (OpenGL uncapped, WebGL capped at 60 FPS by the \
     browser); portloss times each pass with the CPU clock around glFinish (median of the \
     measured frames).",
    "WebGL: the thesis ran Chrome and Firefox on the GPU; portloss's webgl1 profile emulates \
     WebGL 1 through its gate on the host's GL ES (tiers `desktop` and `min`).",
    "Quality: the thesis asked people to score the images (Table 2); portloss measures each image \
     against a ray-traced ground truth of the same obscurance.",
    "Algorithms: the thesis' code has the faults listed under `--thesis-fault`; portloss's \
     passes are correct, and the faults can be switched on one by one.",
    "Copies (Tables 4/6): the thesis counted objects while the browser's frame rate stayed in a \
     band; portloss adds copies until the frame time passes the band's midpoint as a ratio of \
     one copy's frame time.",
    "Tessellation: the thesis' WebGL used CPU levels 0-3 and OpenGL hardware levels up to 200; \
     portloss pairs the webgl1 lattice level with the gl4 hardware level of nearest triangle \
     count.",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_read_as_printed() {
        // Spot checks against the thesis' text (Chapter 5).
        assert_eq!(QUALITY_SCORE.webgl[1][2], 4.4);
        assert_eq!(GTX970_FPS.opengl[0], [250.0, 125.0, 270.0]);
        assert_eq!(GTX960M_FPS.webgl[0], [43.0, 47.0, 60.0]);
        assert_eq!(GTX970_COPIES.original[2], [2376, 338, 456]);
        assert_eq!(GTX960M_COPIES.tessellated[0], [116, 26, 80]);
    }
}

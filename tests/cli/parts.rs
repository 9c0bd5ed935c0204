//! `panelnav render --parts` and the `stagnation` layer: a bad part is refused naming the
//! option; each part alone renders a different picture from the sum, the default is the sum,
//! and the stagnation layer adds its marks. The rendering half needs a GPU adapter: without
//! one it fails when `CI=true` and is skipped (loudly) otherwise.

use std::process::Command;

fn panelnav(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_panelnav"))
        .args(args)
        .output()
        .expect("run panelnav");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn an_unknown_part_is_refused_naming_the_option() {
    let (ok, err) = panelnav(&[
        "render",
        "paper-fig4",
        "--out",
        "x.png",
        "--parts",
        "vortex",
    ]);
    assert!(!ok);
    assert!(err.contains("--parts") && err.contains("vortex"), "{err}");
}

#[test]
fn each_part_renders_its_own_picture_and_the_default_is_the_sum() {
    if pollster::block_on(panelnav::render::headless::HeadlessGpu::new()).is_err() {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "CI=true and no GPU adapter"
        );
        eprintln!("SKIPPED: no GPU adapter");
        return;
    }
    let dir = std::env::temp_dir().join(format!("panelnav-cli-parts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let render = |name: &str, extra: &[&str]| -> Vec<u8> {
        let out = dir.join(format!("{name}.png"));
        let out_s = out.to_string_lossy().to_string();
        let mut args = vec!["render", "paper-fig4", "--size", "120x160", "--out", &out_s];
        args.extend_from_slice(extra);
        let (ok, err) = panelnav(&args);
        assert!(ok, "{name}: {err}");
        std::fs::read(&out).expect("png written")
    };
    let default = render("default", &[]);
    assert_eq!(render("sum", &["--parts", "sum"]), default);
    for part in ["freestream", "sink", "panels"] {
        assert_ne!(render(part, &["--parts", part]), default, "{part}");
    }
    let layers = "speed,streamlines,obstacles,contours,robots,target";
    let without = render("without", &["--layers", layers]);
    let with = render("with", &["--layers", &format!("{layers},stagnation")]);
    assert_ne!(with, without, "the stagnation layer draws something");
    std::fs::remove_dir_all(&dir).ok();
}

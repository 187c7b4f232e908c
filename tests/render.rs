//! Off-screen render tests: they read the rendered pixels of the same scene renderer the
//! window uses. They need a wgpu adapter; on a machine without a GPU, software Vulkan
//! (`mesa-vulkan-drivers`, lavapipe) or GL (llvmpipe) provides one. No display is needed.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use hydropos::model::geometry::{OpeningKind, Target};
use hydropos::model::Params;
use hydropos::render::{Headless, RenderStyle};
use hydropos::scene::{Camera, CameraPreset, Part, SceneMeshes, SceneState};
use hydropos::sim::{SimConfig, Simulation, Snapshot};
use image::RgbaImage;

const SIZE: [u32; 2] = [320, 180];

fn setup() -> (SceneMeshes, Headless, Snapshot) {
    let p = Params::paper().unwrap();
    let scene = SceneMeshes::build(&p);
    let gpu = Headless::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let snap = Simulation::at_rest(p, Target::T3, false, SimConfig::default())
        .unwrap()
        .snapshot();
    (scene, gpu, snap)
}

/// The pixel a world point projects to.
fn pixel_of(cam: &Camera, size: [u32; 2], p: [f64; 3]) -> (u32, u32) {
    let m = cam.view_proj(size[0] as f64 / size[1] as f64);
    let v = [p[0] as f32, p[1] as f32, p[2] as f32, 1.0];
    let mut o = [0f32; 4];
    for (c, col) in m.iter().enumerate() {
        for r in 0..4 {
            o[r] += col[r] * v[c];
        }
    }
    let (x, y) = (o[0] / o[3], o[1] / o[3]);
    let px = ((x + 1.0) * 0.5 * size[0] as f32).floor() as u32;
    let py = ((1.0 - y) * 0.5 * size[1] as f32).floor() as u32;
    (px.min(size[0] - 1), py.min(size[1] - 1))
}

/// Mean colour of the 3x3 pixels around (x, y), as floats 0..255.
fn around(img: &RgbaImage, (x, y): (u32, u32)) -> [f32; 3] {
    let mut s = [0f32; 3];
    let mut n = 0.0;
    for dy in -1i32..=1 {
        for dx in -1i32..=1 {
            let px = img.get_pixel(
                (x as i32 + dx).clamp(0, img.width() as i32 - 1) as u32,
                (y as i32 + dy).clamp(0, img.height() as i32 - 1) as u32,
            );
            for k in 0..3 {
                s[k] += px[k] as f32;
            }
            n += 1.0;
        }
    }
    s.map(|v| v / n)
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn luma(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// The oil colour a chamber's section face shows: the map's colour at p, dimmed as the shader
/// dims section faces, in sRGB 0..255.
fn oil_face_srgb(state: &SceneState, part: Part) -> [f32; 3] {
    let c = state.part(part).color;
    [c[0], c[1], c[2]].map(|v| hydropos::scene::colormap::linear_to_srgb(v * 0.9) * 255.0)
}

#[test]
fn piston_image_moves_when_z_goes_from_40_mm_to_0() {
    let (scene, mut gpu, mut snap) = setup();
    let cam = scene.camera(CameraPreset::Section);
    let l = &scene.layout;
    let style = RenderStyle::dark();
    // a point in the section plane, halfway between rod and bore, 20 mm left of the axis origin:
    // chamber 1 oil with the piston at 40 mm, the piston land with the piston at 0
    let probe = [-0.020, 0.5 * (l.r_rod + l.r_bore), 0.0];
    let px = pixel_of(&cam, SIZE, probe);

    snap.state.z = 0.040;
    let at40 = SceneState::from_snapshot(&scene, &snap);
    let img40 = gpu.render(&at40, &cam, SIZE, &style).unwrap();
    snap.state.z = 0.0;
    let at0 = SceneState::from_snapshot(&scene, &snap);
    let img0 = gpu.render(&at0, &cam, SIZE, &style).unwrap();

    let c40 = around(&img40, px);
    let c0 = around(&img0, px);
    let oil = oil_face_srgb(&at40, Part::Chamber1);
    assert!(
        dist(c40, oil) < 25.0,
        "at z = 40 mm the probe shows oil {oil:?}, got {c40:?}"
    );
    assert!(
        dist(c0, oil) > 60.0,
        "at z = 0 the piston covers the probe, got {c0:?}"
    );
    // the land is grey steel: no strong hue
    let spread =
        c0.iter().cloned().fold(f32::MIN, f32::max) - c0.iter().cloned().fold(f32::MAX, f32::min);
    assert!(spread < 30.0, "the piston land should be grey, got {c0:?}");

    // and the whole picture changed along the stroke, not just one pixel
    let changed = img40
        .pixels()
        .zip(img0.pixels())
        .filter(|(a, b)| (0..3).any(|k| (a[k] as i32 - b[k] as i32).abs() > 40))
        .count();
    assert!(changed > 500, "only {changed} pixels changed");
}

#[test]
fn chamber_colour_follows_its_pressure() {
    let (scene, mut gpu, mut snap) = setup();
    let cam = scene.camera(CameraPreset::Section);
    let l = &scene.layout;
    let style = RenderStyle::dark();
    // chamber 1 with the piston at 40 mm: x = 0 is in it
    let px = pixel_of(&cam, SIZE, [0.0, 0.5 * (l.r_rod + l.r_bore), 0.0]);
    let mut shots = Vec::new();
    for p1 in [1e6, 7e6, 14e6] {
        snap.state.p1 = p1;
        let st = SceneState::from_snapshot(&scene, &snap);
        let img = gpu.render(&st, &cam, SIZE, &style).unwrap();
        let c = around(&img, px);
        let want = oil_face_srgb(&st, Part::Chamber1);
        assert!(
            dist(c, want) < 25.0,
            "p1 = {p1} Pa: want {want:?}, got {c:?}"
        );
        shots.push(c);
    }
    assert!(dist(shots[0], shots[2]) > 100.0);
    // viridis: lighter means higher pressure
    assert!(luma(shots[0]) < luma(shots[1]) && luma(shots[1]) < luma(shots[2]));
}

#[test]
fn sleeve_slots_move_with_the_sleeve_angle() {
    let (scene, mut gpu, mut snap) = setup();
    let l = &scene.layout;
    let style = RenderStyle::dark();
    // target 3's travel hole, which at sleeve 0 deg lies in the back wall facing the viewer
    let hole = l
        .openings
        .iter()
        .find(|o| o.target == Target::T3 && o.kind == OpeningKind::HoleRight)
        .unwrap();
    let xc = 0.5 * (hole.s0 + hole.s1);
    let r_mid = 0.5 * (l.r_bore + l.r_sleeve);
    let cam = Camera {
        target: [xc, 0.0, -r_mid],
        yaw: 0.0,
        pitch: 0.0,
        distance: 0.05,
        fovy: 30f64.to_radians(),
    };
    let centre = (SIZE[0] / 2, SIZE[1] / 2);
    let only_sleeve = |st: &mut SceneState| {
        for (k, ps) in st.parts.iter_mut().enumerate() {
            ps.visible = k == Part::Sleeve.index();
        }
        st.arrows.clear();
    };
    snap.controls.sleeve_deg = 0.0;
    let mut a = SceneState::from_snapshot(&scene, &snap);
    only_sleeve(&mut a);
    let img_a = gpu.render(&a, &cam, SIZE, &style).unwrap();
    snap.controls.sleeve_deg = 90.0;
    let mut b = SceneState::from_snapshot(&scene, &snap);
    only_sleeve(&mut b);
    let img_b = gpu.render(&b, &cam, SIZE, &style).unwrap();

    let bg = style
        .background
        .map(|v| hydropos::scene::colormap::linear_to_srgb(v) * 255.0);
    let ca = around(&img_a, centre);
    let cb = around(&img_b, centre);
    assert!(
        dist(ca, bg) < 12.0,
        "at 0 deg the hole shows the background, got {ca:?}"
    );
    assert!(
        dist(cb, bg) > 60.0,
        "at 90 deg the sleeve wall is there, got {cb:?}"
    );
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

/// Compares with a committed golden image: mean absolute error ≤ 1.5/255 and at most 0.5 % of
/// the pixels off by more than 48/255 in a channel (lavapipe and llvmpipe-GL differ in a few
/// edge pixels). `UPDATE_GOLDEN=1` rewrites the golden file.
fn check_golden(img: &RgbaImage, name: &str) {
    let path = golden_path(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        img.save(&path).unwrap();
        return;
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| {
            let new = path.with_extension("new.png");
            let _ = img.save(&new);
            panic!(
                "golden image {} cannot be read ({e}); wrote {}; create it with UPDATE_GOLDEN=1 cargo test --test render",
                path.display(),
                new.display()
            )
        })
        .to_rgba8();
    assert_eq!(golden.dimensions(), img.dimensions());
    let mut sum = 0u64;
    let mut bad = 0usize;
    for (a, b) in img.pixels().zip(golden.pixels()) {
        let d: Vec<u64> = (0..3)
            .map(|k| (a[k] as i64 - b[k] as i64).unsigned_abs())
            .collect();
        sum += d.iter().sum::<u64>();
        if d.iter().any(|&v| v > 48) {
            bad += 1;
        }
    }
    let n = (img.width() * img.height()) as f64;
    let mean = sum as f64 / (3.0 * n);
    let frac = bad as f64 / n;
    if mean > 1.5 || frac > 0.005 {
        let new = path.with_extension("new.png");
        let _ = img.save(&new);
        panic!(
            "{name}: mean error {mean:.3}/255, {:.3} % pixels off; the new picture is {}",
            frac * 100.0,
            new.display()
        );
    }
}

#[test]
fn golden_section_view_at_rest() {
    let (scene, mut gpu, snap) = setup();
    let st = SceneState::from_snapshot(&scene, &snap);
    let img = gpu
        .render(
            &st,
            &scene.camera(CameraPreset::Section),
            SIZE,
            &RenderStyle::dark(),
        )
        .unwrap();
    check_golden(&img, "section_at_rest_320x180.png");
}

#[test]
fn golden_isometric_view_during_the_move() {
    let (scene, mut gpu, mut snap) = setup();
    snap.state.z = 0.012;
    snap.state.p1 = 4e6;
    snap.state.p2 = 12e6;
    snap.controls.valve_1 = true;
    snap.controls.valve_2 = false;
    let st = SceneState::from_snapshot(&scene, &snap);
    let img = gpu
        .render(
            &st,
            &scene.camera(CameraPreset::Isometric),
            SIZE,
            &RenderStyle::light(),
        )
        .unwrap();
    check_golden(&img, "isometric_moving_320x180.png");
}

#[test]
fn sizes_outside_the_limits_are_refused() {
    let (scene, mut gpu, snap) = setup();
    let st = SceneState::from_snapshot(&scene, &snap);
    let e = gpu
        .render(
            &st,
            &scene.camera(CameraPreset::Section),
            [0, 10],
            &RenderStyle::dark(),
        )
        .unwrap_err();
    assert!(e.to_string().contains("1 to 8192"));
}

#[test]
fn the_window_multisamples_on_a_gpu_only() {
    let (_, gpu, _) = setup();
    let here = &gpu.adapter_info;
    let mut discrete = here.clone();
    discrete.device_type = wgpu::DeviceType::DiscreteGpu;
    discrete.name = "Some GPU".into();
    assert_eq!(hydropos::render::window_samples(&discrete), 4);
    assert_eq!(
        hydropos::render::describe_adapter(&discrete),
        "3D: Some GPU, 4× multisampling"
    );
    if here.device_type == wgpu::DeviceType::Cpu {
        // lavapipe, as on CI
        assert_eq!(hydropos::render::window_samples(here), 1);
        let d = hydropos::render::describe_adapter(here);
        assert!(
            d.contains(&here.name) && d.ends_with("software rasteriser, no multisampling"),
            "{d}"
        );
    }
}

#[test]
fn a_ghost_is_a_translucent_piston_drawn_over_the_scene() {
    let (scene, mut gpu, mut snap) = setup();
    let cam = scene.camera(CameraPreset::Section);
    let l = &scene.layout;
    let style = RenderStyle::dark();
    snap.state.z = 0.040;
    let live = SceneState::from_snapshot(&scene, &snap);
    // a ghost at z = 0: over chamber 1's oil, the live piston is 40 mm away
    let mut ghosted = live.clone();
    let orange = [1.0, 0.35, 0.05, 0.35];
    ghosted.add_ghost(&scene, 0.0, None, orange);
    assert_eq!(ghosted.ghosts.len(), 1, "no spool ghost without the damper");
    let plain = gpu.render(&live, &cam, SIZE, &style).unwrap();
    let with = gpu.render(&ghosted, &cam, SIZE, &style).unwrap();
    let probe = pixel_of(&cam, SIZE, [0.0, 0.5 * (l.r_rod + l.r_bore), 0.0]);
    let (under, over) = (around(&plain, probe), around(&with, probe));
    let pure = [1.0f32, 0.35, 0.05].map(|v| hydropos::scene::colormap::linear_to_srgb(v) * 255.0);
    // translucent: towards the ghost's colour, but the oil still shows through
    assert!(
        dist(over, pure) < dist(under, pure) - 30.0,
        "{under:?} → {over:?}"
    );
    assert!(dist(over, pure) > 20.0, "opaque: {over:?}");
    assert!(over[0] > over[2] + 40.0, "orange: {over:?}");
    // only where the ghost is: 10 mm beyond its end along the axis the picture is the same
    let x_away = -(0.5 * l.land_length + 0.010);
    let away = pixel_of(&cam, SIZE, [x_away, 0.5 * (l.r_rod + l.r_bore), 0.0]);
    let (a, b) = (around(&plain, away), around(&with, away));
    assert!(dist(a, b) < 2.0, "at x = {x_away} m: {a:?} → {b:?}");
    // the opaque scene is the same under it: the ghost writes no depth, draws after it
    let same = SceneState::from_snapshot(&scene, &snap);
    let again = gpu.render(&same, &cam, SIZE, &style).unwrap();
    assert_eq!(plain, again);
}

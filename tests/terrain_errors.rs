//! Bad input to `[topography]` and `processing.dem*` (issue 18): each case exits 2 with one
//! line naming the key (and the file, where there is one); a relative path is taken against
//! the scene file's folder.

mod support {
    pub mod cli;
}
use support::cli::{input_error, temp_dir, write_npy_f32 as write_npy};

/// A scene file `dir/sub/scene.toml`: `terrain` with its `[topography]` table replaced by
/// `topography` (TOML lines).
fn scene_with(name: &str, topography: &str) -> (std::path::PathBuf, String) {
    let dir = temp_dir(name).join("sub");
    std::fs::create_dir_all(&dir).unwrap();
    let text = sarmoco::scene::BUILTIN_SCENES
        .iter()
        .find(|(n, _, _)| *n == "terrain")
        .unwrap()
        .2
        .replace(
            "height = \"builtin:hill\"\nhill_height_m = 300.0\nhill_width_m = 500.0\n\
             hill_centre_m = [2250.0, 8900.0]",
            topography,
        );
    assert!(
        text.contains(topography),
        "the scene's [topography] was replaced"
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path.to_string_lossy().to_string())
}

const GRID: &str = "origin_m = [0.0, 8000.0]\npixel_m = [100.0, 100.0]";

#[test]
fn a_missing_height_file_names_the_key_and_the_file_next_to_the_scene() {
    let (dir, scene) = scene_with("missing-dem", &format!("height = \"hill.npy\"\n{GRID}"));
    let want = dir.join("hill.npy").to_string_lossy().to_string();
    input_error(
        "missing-dem-run",
        &["run", &scene],
        &["topography.height", &want],
    );
}

#[test]
fn an_8_bit_png_is_refused_and_a_16_bit_one_with_its_scale_loads() {
    let (dir, scene) = scene_with(
        "png-depth",
        "height = \"hill.png\"\norigin_m = [0.0, 8000.0]\npixel_m = [250.0, 100.0]\n\
         height_scale_m = 30.0",
    );
    let grey8 = image::GrayImage::from_pixel(45, 20, image::Luma([10]));
    grey8.save(dir.join("hill.png")).unwrap();
    input_error(
        "png-depth-run",
        &["run", &scene],
        &["topography.height", "hill.png", "16-bit"],
    );
    let grey16 =
        image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_pixel(45, 20, image::Luma([65535]));
    grey16.save(dir.join("hill.png")).unwrap();
    // 30 m everywhere lowers the far flank's target to 10456 m of slant range: widen the swath.
    let wide = ["swath.far_range_m=10500".to_string()];
    let s = sarmoco::scene::load(&scene, &wide).expect("a 16-bit PNG next to the scene");
    // Every pixel at full scale: 30 m inside the grid, 0 outside it.
    let inside = s.topography.height_m(1000.0, 9000.0);
    assert!((inside - 30.0).abs() < 1e-9, "height {inside} m, want 30 m");
    assert_eq!(s.topography.height_m(1000.0, 7999.0), 0.0);
}

#[test]
fn a_png_without_its_scale_names_the_scale_key() {
    let (_, scene) = scene_with("png-scale", &format!("height = \"hill.png\"\n{GRID}"));
    input_error(
        "png-scale-run",
        &["run", &scene],
        &["topography.height_scale_m", "is missing"],
    );
}

#[test]
fn a_non_finite_height_names_the_key_the_file_and_the_pixel() {
    let (dir, scene) = scene_with("nan-height", &format!("height = \"hill.npy\"\n{GRID}"));
    let mut v = vec![1.0f32; 6];
    v[4] = f32::NAN;
    write_npy(&dir.join("hill.npy"), 2, 3, &v);
    input_error(
        "nan-height-run",
        &["run", &scene],
        &["topography.height", "hill.npy", "row 1, column 1", "finite"],
    );
}

#[test]
fn a_bad_pixel_size_and_a_missing_origin_name_their_keys() {
    let (dir, scene) = scene_with(
        "bad-pixel",
        "height = \"hill.npy\"\norigin_m = [0.0, 8000.0]\npixel_m = [100.0, 0.0]",
    );
    write_npy(&dir.join("hill.npy"), 2, 3, &[0.0; 6]);
    input_error(
        "bad-pixel-run",
        &["run", &scene],
        &["topography.pixel_m", "greater than zero"],
    );
    let (dir, scene) = scene_with("no-origin", "height = \"hill.npy\"\npixel_m = [1.0, 1.0]");
    write_npy(&dir.join("hill.npy"), 2, 3, &[0.0; 6]);
    input_error(
        "no-origin-run",
        &["run", &scene],
        &["topography.origin_m", "is missing"],
    );
}

#[test]
fn hill_and_dem_keys_are_checked() {
    for (set, needles) in [
        (
            "topography.height=builtin:mountain",
            &["topography.height", "builtin:hill"][..],
        ),
        (
            "topography.hill_width_m=-5",
            &["topography.hill_width_m", "> 0"][..],
        ),
        (
            "topography.origin_m=[0.0, 0.0]",
            &["topography.origin_m", "no grid"][..],
        ),
        (
            "processing.dem=moon",
            &["processing.dem", "flat, scene"][..],
        ),
        (
            "processing.dem_error_std_m=-1",
            &["processing.dem_error_std_m", "0 to 1000"][..],
        ),
        (
            "processing.dem_pixel_m=[1.0, 1.0]",
            &["processing.dem_pixel_m", "reads no file"][..],
        ),
        (
            "topography.hill_height_m=4000",
            &["topography.height", "half the platform altitude"][..],
        ),
    ] {
        let name = format!("keys-{}", set.split('=').next().unwrap());
        input_error(&name, &["run", "terrain", "--set", set], needles);
    }
}

#[test]
fn ffbp_on_a_dem_and_z_with_on_terrain_are_refused() {
    input_error(
        "ffbp-dem",
        &[
            "run",
            "terrain",
            "--set",
            "processing.dem=scene",
            "--focuser",
            "ffbp",
        ],
        &["processing.dem", "ffbp", "use bp"],
    );
    input_error(
        "z-on-terrain",
        &[
            "run",
            "terrain",
            "--set",
            "targets.0.position_m=[2250.0, 8900.0, 5.0]",
        ],
        &["targets[0].position_m", "on_terrain"],
    );
}

/// The DEM error is seeded and smooth: the same seed gives the same field, its standard
/// deviation over the scene is the one asked, and neighbours a tenth of the correlation
/// length apart differ by much less than the field itself (Gaussian covariance:
/// `E[(e(p) − e(p + d))²] = 2σ² (1 − exp(−d²/2L²))`, 0.01 σ² at d = L/10, so an RMS
/// difference of 0.1 σ; 0.2 σ is the bound).
#[test]
fn the_dem_error_is_seeded_smooth_and_of_the_asked_size() {
    let load = |seed: &str| {
        sarmoco::scene::load(
            "terrain",
            &[
                "processing.dem=flat".into(),
                "processing.dem_error_std_m=20".into(),
                format!("seed={seed}"),
            ],
        )
        .unwrap()
    };
    let (a, b, c) = (load("1"), load("1"), load("2"));
    let (mut s2, mut d2, mut n, mut other) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..200 {
        for j in 0..40 {
            let (x, y) = (100.0 + 20.0 * i as f64, 8000.0 + 25.0 * j as f64);
            let e = a.processing.dem.height_m(x, y);
            assert_eq!(e, b.processing.dem.height_m(x, y), "same seed, other field");
            other += (e - c.processing.dem.height_m(x, y)).powi(2);
            s2 += e * e;
            d2 += (e - a.processing.dem.height_m(x + 20.0, y)).powi(2);
            n += 1.0;
        }
    }
    let (std, step_rms) = ((s2 / n).sqrt(), (d2 / n).sqrt());
    eprintln!(
        "DEM error: std {std:.2} m over the scene (asked 20), RMS step over 20 m {step_rms:.2} m, \
         RMS difference between seeds {:.2} m",
        (other / n).sqrt()
    );
    assert!((std - 20.0).abs() < 4.0, "std {std:.2} m, asked 20 m");
    assert!(
        step_rms < 0.2 * 20.0,
        "RMS step {step_rms:.2} m over a tenth of L"
    );
    assert!(
        (other / n).sqrt() > 5.0,
        "another seed gives the same field"
    );
}

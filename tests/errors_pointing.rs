//! Bad input on the beam's pointing and the Doppler centroid (`radar.squint_deg`,
//! `processing.doppler_centroid`): every case exits 2 with one line on stderr that names the
//! key. The other keys' cases are in `errors.rs`.

mod support {
    pub mod cli;
}
use support::cli::input_error;

/// `sarmoco run ideal --set KEY=VALUE` exits 2 with one line naming `key` and `needle`.
fn value_refused(key: &str, name: &str, value: &str, needle: &str) {
    input_error(
        name,
        &["run", "ideal", "--set", &format!("{key}={value}")],
        &[key, needle],
    );
}

/// `radar.squint_deg`: finite, within ±30°, the main lobe short of grazing; the targets must
/// be seen by the squinted lobe within the flight; the parts that assume zero Doppler centroid
/// (FFBP, autofocus, SATA) refuse it. Each a one-line error naming the key, exit 2.
#[test]
fn squint_out_of_range_or_unsupported_names_radar_squint_deg() {
    let squint = |v: &str| format!("radar.squint_deg={v}");
    for (name, value, needles) in [
        ("sq-nan", "nan", &["radar.squint_deg", "finite"][..]),
        ("sq-big", "45", &["radar.squint_deg", "±30°"][..]),
        ("sq-neg", "-31", &["radar.squint_deg", "±30°"][..]),
    ] {
        input_error(name, &["run", "ideal", "--set", &squint(value)], needles);
    }
    // At L band a 0.3 m antenna (λ/La = 0.77) and sin 20° reach a direction cosine of 1.11.
    input_error(
        "sq-lobe",
        &[
            "run",
            "ideal",
            "--set",
            &squint("20"),
            "--set",
            "radar.carrier_hz=1.3e9",
            "--set",
            "radar.antenna_length_m=0.3",
            "--set",
            "radar.prf_hz=2400",
        ],
        &["radar.squint_deg", "main lobe", "radar.antenna_length_m"],
    );
    // The ideal scene's targets sit 1.8 km too early for a 10° forward beam.
    input_error(
        "sq-span",
        &["run", "ideal", "--set", &squint("10")],
        &[
            "targets[0].position_m",
            "not fully illuminated",
            "squint 10°",
        ],
    );
    for (name, extra, needle) in [
        ("sq-sata", "processing.moco=\"sata\"", "sata"),
        ("sq-pga", "strategies=[\"truth+pga\"]", "autofocus"),
        ("sq-ffbp", "strategies=[\"truth/ffbp\"]", "factorised"),
    ] {
        input_error(
            name,
            &[
                "run",
                "ideal",
                "--set",
                &squint("10"),
                "--set",
                "platform.duration_s=16",
                "--set",
                "targets=[{name = \"c\", position_m = [2250.0, 8660.254, 0.0]}]",
                "--set",
                extra,
            ],
            &["radar.squint_deg", needle],
        );
    }
}

/// `processing.doppler_centroid`: `"estimate"`, `"zero"` or a finite number within the
/// centroid of a ±30° squint (2 v sin 30° / λ = 4803 Hz on `ideal`). Each a one-line error
/// naming the key, exit 2.
#[test]
fn doppler_centroid_unknown_or_out_of_range_names_the_key() {
    let key = "processing.doppler_centroid";
    for (name, value, needle) in [
        (
            "dc-word",
            "\"estimated\"",
            "'estimated' is not a Doppler centroid",
        ),
        ("dc-nan", "nan", "finite"),
        ("dc-inf", "-inf", "finite"),
        ("dc-big", "5000.0", "beyond ±4803 Hz"),
        ("dc-bool", "true", "a number in Hz"),
    ] {
        value_refused(key, name, value, needle);
    }
}

/// `radar.antenna_steering`: `"zero-doppler"` or `"body"`; with `"body"` the parts that assume
/// a beam about a fixed Doppler centroid (FFBP, autofocus, SATA) refuse it, from the scene
/// file and from `--strategies`. Each a one-line error naming the key, exit 2.
#[test]
fn antenna_steering_unknown_or_unsupported_names_the_key() {
    let key = "radar.antenna_steering";
    for (name, value, needle) in [
        ("st-word", "\"yaw\"", "'yaw' is not an antenna steering"),
        ("st-case", "\"Body\"", "'Body' is not an antenna steering"),
        ("st-num", "1", "radar.antenna_steering"),
    ] {
        value_refused(key, name, value, needle);
    }
    let body = format!("{key}=\"body\"");
    for (name, extra, needle) in [
        ("st-sata", "processing.moco=\"sata\"", "sata"),
        ("st-pga", "strategies=[\"truth+pga\"]", "autofocus"),
        ("st-ffbp", "strategies=[\"truth/ffbp\"]", "factorised"),
        ("st-focuser", "processing.focuser=\"ffbp\"", "ffbp"),
    ] {
        input_error(
            name,
            &["run", "ideal", "--set", &body, "--set", extra],
            &[key, needle, "zero-doppler"],
        );
    }
    input_error(
        "st-cli",
        &["run", "ideal", "--set", &body, "--strategies", "truth+me"],
        &[key, "autofocus"],
    );
}

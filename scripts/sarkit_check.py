"""sarkit reads sarmoco's files: the checks of scripts/sarkit-check (README, "SICD and CPHD").

Usage (inside the venv that scripts/sarkit-check makes):
  python sarkit_check.py cphd RAW_DIR TRACK.csv   # simulate --format cphd's raw.cphd
  python sarkit_check.py backproject RAW_DIR   # a numpy backprojection of raw.cphd alone
  python sarkit_check.py wiggle TRUTH.csv OUT.csv   # a perturbed track for simulate --track
  python sarkit_check.py write-cphd IN.cphd OUT.cphd   # sarkit writes raw.cphd again
  python sarkit_check.py same-slc A.npy B.npy   # two images are the same bits
  python sarkit_check.py sicd RAW_DIR IMG_DIR   # focus --format sicd's slc.nitf against slc.npy
  python sarkit_check.py write-sicd IMG_DIR OUT.nitf   # sarkit writes slc.npy as a SICD
  python sarkit_check.py same-scores NPY_REPORT SICD_REPORT   # score's two paths agree

Every check prints the measured value next to its bound and exits 1 on failure.
"""

import json
import math
import sys

import numpy as np
import sarkit.cphd as skcphd
import sarkit.sicd as sksicd
import sarkit.wgs84
from sarkit.verification._cphd_consistency import CphdConsistency
from sarkit.verification._sicd_consistency import SicdConsistency

C = 299792458.0

FAILED = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        FAILED.append(what)


def local_frame(raw):
    """The scene's local frame on WGS-84 (README "Scene reference", [geo]; src/geodesy.rs),
    computed here independently of sarmoco: origin ECEF and the rows x, y, z in ECEF."""
    geo = raw["scene"].get("geo", {})
    lat = geo.get("lat_deg", 39.0)
    lon = geo.get("lon_deg", 116.0)
    hae = geo.get("height_m", 0.0)
    psi = math.radians(geo.get("heading_deg", 90.0))
    origin = sarkit.wgs84.geodetic_to_cartesian([lat, lon, hae])
    east = sarkit.wgs84.east([lat, lon, hae])
    north = sarkit.wgs84.north([lat, lon, hae])
    up = sarkit.wgs84.up([lat, lon, hae])
    x = math.sin(psi) * east + math.cos(psi) * north
    y = -math.cos(psi) * east + math.sin(psi) * north
    return origin, np.stack([x, y, up])


def to_ecef(origin, axes, local):
    return origin + np.asarray(local) @ axes


def consistency_errors(path, kind=SicdConsistency, **kw):
    with open(path, "rb") as f:
        con = kind.from_file(f, **kw)
        con.check()
    errors, warnings = [], []
    for name, result in con.failures().items():
        for d in result["details"]:
            if not d["passed"]:
                (errors if d["severity"] == "Error" else warnings).append(
                    f"{name}: {d['details']} {d['message']}"
                )
    return errors, warnings, len(con.all())


def check_sicd(raw_dir, img_dir):
    raw = json.load(open(f"{raw_dir}/raw.json"))
    targets = json.load(open(f"{raw_dir}/targets.json"))["targets"]
    path = f"{img_dir}/slc.nitf"
    errors, warnings, n = consistency_errors(path)
    for e in errors + warnings:
        print("   ", e)
    check(not errors, f"{path}: sarkit's SICD consistency checks: {n} run, "
          f"{len(errors)} errors, {len(warnings)} warnings (bound: 0 errors)")

    with open(path, "rb") as f, sksicd.NitfReader(f) as r:
        sicd = r.read_image()
        xmltree = r.metadata.xmltree
    slc = np.load(f"{img_dir}/slc.npy")
    want = slc[::-1, :].T
    check(sicd.dtype.kind == "c" and sicd.dtype.itemsize == 8 and sicd.shape == want.shape,
          f"pixels: {sicd.dtype} {sicd.shape}, slc.npy[::-1, :].T is {want.dtype} {want.shape}")
    sicd = sicd.astype(np.complex64)  # big-endian as stored; the conversion is exact
    same = sicd.shape == want.shape and np.array_equal(sicd.view(np.uint64), want.view(np.uint64))
    check(same, "pixels equal slc.npy[::-1, :].T bit for bit")

    xml = sksicd.XmlHelper(xmltree)
    scp = xml.load("./{*}GeoData/{*}SCP/{*}ECF")
    origin, axes = local_frame(raw)
    plat, swath = raw["platform"], raw["swath"]
    h, r_ref = plat["altitude_m"], swath["reference_range_m"]
    ref_local = [0.5 * plat["speed_mps"] * plat["duration_s"], math.sqrt(r_ref**2 - h**2), 0.0]
    d_scp = float(np.linalg.norm(scp - to_ecef(origin, axes, ref_local)))
    check(d_scp < 1.0, f"SCP is {d_scp:.4f} m from the scene's reference point (bound 1 m)")

    # Every target's expected image position, projected by sarkit onto the scene's ground
    # plane z = 0, lands on the target: the Grid, INCA and Position agree with the scene.
    meta = json.load(open(f"{img_dir}/slc.json"))
    n_az = meta["n_az"]
    scp_row = xml.load("./{*}ImageData/{*}SCPPixel")
    for t in targets:
        k = (t["azimuth_m"] - meta["azimuth_origin_m"]) / meta["azimuth_spacing_m"]
        j = (t["slant_range_m"] - meta["range_origin_m"]) / meta["range_spacing_m"]
        row, col = j, (n_az - 1) - k
        xrow = (row - scp_row[0]) * meta["range_spacing_m"]
        ycol = (col - scp_row[1]) * meta["azimuth_spacing_m"]
        gpp, _, ok = sksicd.image_to_ground_plane(xmltree, [xrow, ycol], origin, axes[2])
        local = (np.asarray(gpp) - origin) @ axes.T
        miss = float(np.linalg.norm(local - np.asarray(t["position_m"])))
        check(ok and miss < 0.01,
              f"target {t['name']}: sarkit projects its image position to {np.round(local, 4)}, "
              f"{miss * 1e3:.4f} mm from {t['position_m']} (bound 10 mm)")


def write_sicd(img_dir, out):
    """sarkit's own writer: the metadata of sarmoco's slc.nitf, the pixels of slc.npy."""
    with open(f"{img_dir}/slc.nitf", "rb") as f, sksicd.NitfReader(f) as r:
        xmltree = r.metadata.xmltree
    sec = sksicd.NitfSecurityFields(clas="U")
    meta = sksicd.NitfMetadata(
        xmltree=xmltree,
        file_header_part=sksicd.NitfFileHeaderPart(ostaid="sarkit", security=sec),
        im_subheader_part=sksicd.NitfImSubheaderPart(isorce="sarkit", security=sec),
        de_subheader_part=sksicd.NitfDeSubheaderPart(security=sec),
    )
    pixels = np.ascontiguousarray(np.load(f"{img_dir}/slc.npy")[::-1, :].T)
    with open(out, "wb") as f, sksicd.NitfWriter(f, meta) as w:
        w.write_image(pixels)
    print(f"ok      sarkit wrote {out} from {img_dir}/slc.npy")


def same_scores(npy_report, sicd_report):
    """Every target metric, the entropy and the contrast agree within 1e-6 relative. The
    peak loss needs the processing gains, which a SICD does not carry: null on its side."""
    a = json.load(open(npy_report))["strategies"][0]
    b = json.load(open(sicd_report))["strategies"][0]
    worst, compared = 0.0, 0
    for key in ("entropy", "contrast"):
        worst = max(worst, abs(a[key] - b[key]) / max(abs(a[key]), 1e-300))
        compared += 1
    for ta, tb in zip(a["targets"], b["targets"], strict=True):
        for key, va in ta.items():
            vb = tb[key]
            if key == "peak_loss_db":
                check(vb is None, f"{ta['name']}: peak_loss_db is null from the SICD ({vb})")
                continue
            if isinstance(va, float) and isinstance(vb, float):
                worst = max(worst, abs(va - vb) / max(abs(va), abs(vb), 1e-300))
                compared += 1
            elif va != vb:
                check(False, f"{ta['name']}: {key} is {vb!r} from the SICD, {va!r} from slc.npy")
    check(compared > 10 and worst <= 1e-6,
          f"score of sarkit's SICD vs slc.npy: {compared} numbers, worst relative "
          f"difference {worst:.3e} (bound 1e-6)")


def read_track(path):
    rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return rows[:, 0], rows[:, 1:4]


def read_cphd(path):
    with open(path, "rb") as f, skcphd.Reader(f) as r:
        ch = r.metadata.xmltree.findtext("{*}Data/{*}Channel/{*}Identifier")
        signal, pvp = r.read_channel(ch)
        return r.metadata.xmltree, signal.astype(np.complex64), pvp


def cphd_reference(raw_dir, pvp):
    """raw.npy after the transform of README "CPHD" (src/output/cphd/signal.rs), in f64:
    FFT of each pulse, divided by the FFT of the chirp replica, times
    exp(+j2pi((f0 + f) TOA_SRP - f tau0)), the in-band bins |f| <= B/2 in increasing f."""
    meta = json.load(open(f"{raw_dir}/raw.json"))
    g, rd = meta["grid"], meta["radar"]
    n, fs, tau0 = g["n_samples"], g["sample_rate_hz"], g["fast_time_start_s"]
    f0, bw, tp, kr = rd["carrier_hz"], rd["bandwidth_hz"], rd["pulse_len_s"], rd["chirp_rate_hz_per_s"]
    reach = int(math.floor(0.5 * tp * fs))
    replica = np.zeros(n, complex)
    for i in range(-reach, reach + 1):
        tau = i / fs
        if abs(tau) <= 0.5 * tp:
            replica[i % n] += np.exp(1j * math.pi * kr * tau * tau)
    spec = np.fft.fft(replica)
    df = fs / n
    q = np.arange(math.ceil(-0.5 * bw / df), math.floor(0.5 * bw / df) + 1)
    m = q % n
    f = q * df
    toa = (np.linalg.norm(pvp["TxPos"] - pvp["SRPPos"], axis=-1)
           + np.linalg.norm(pvp["RcvPos"] - pvp["SRPPos"], axis=-1)) / C
    raw = np.load(f"{raw_dir}/raw.npy").astype(np.complex128)
    x = np.fft.fft(raw, axis=1)[:, m] / spec[m]
    cycles = (f0 + f)[None, :] * toa[:, None] - f[None, :] * tau0
    return x * np.exp(2j * np.pi * cycles), f0 + f


def check_cphd(raw_dir, track_csv):
    path = f"{raw_dir}/raw.cphd"
    errors, warnings, n = consistency_errors(path, CphdConsistency, thorough=True)
    for e in errors + warnings:
        print("   ", e)
    check(not errors, f"{path}: sarkit's CPHD consistency checks (thorough): {n} run, "
          f"{len(errors)} errors, {len(warnings)} warnings (bound: 0 errors)")
    xmltree, signal, pvp = read_cphd(path)
    ref, fx = cphd_reference(raw_dir, pvp)
    check(signal.shape == ref.shape, f"signal {signal.shape}, raw.npy's in-band spectrum {ref.shape}")
    # Float32 rounding: each component within 2^-24 of its own size; the two f64 paths
    # (rustfft, pocketfft) differ by ~1e-15 of a row's rms, covered by 1e-12.
    rms = np.sqrt(np.mean(np.abs(ref) ** 2, axis=1, keepdims=True))
    bound = 2.0**-24 * np.abs(ref) + 1e-12 * rms + 1e-300  # pulses that see no target: 0
    ratio = float(np.max(np.abs(signal - ref) / bound))
    zero_rows = int(np.count_nonzero(rms == 0))
    check(ratio <= 1.0, f"signal vs raw.npy after the documented transform: worst |diff| is "
          f"{ratio:.3f} of float32 rounding (2^-24 |s| + 1e-12 rms; bound 1; "
          f"{zero_rows} vectors see no target and are 0 in both)")
    sc0, scss = pvp["SC0"], pvp["SCSS"]
    dfx = float(np.max(np.abs(sc0[:, None] + np.arange(signal.shape[1])[None, :] * scss[:, None] - fx)))
    check(dfx <= 1e-3, f"SC0 + i SCSS are the FFT bins' frequencies to {dfx:.2e} Hz (bound 1 mHz)")

    raw = json.load(open(f"{raw_dir}/raw.json"))
    origin, axes = local_frame(raw)
    t, local = read_track(track_csv)
    prf = raw["grid"]["prf_hz"]
    k = np.arange(len(pvp))
    dt = float(np.max(np.abs(pvp["TxTime"] - k / prf)))
    check(dt <= 1e-12, f"TxTime = k / PRF to {dt:.1e} s (bound 1e-12 s)")
    want = to_ecef(origin, axes, local)
    check(len(want) == len(pvp), f"{track_csv}: {len(want)} rows for {len(pvp)} vectors")
    d_pos = float(np.max(np.linalg.norm(pvp["TxPos"] - want, axis=-1)))
    check(d_pos <= 1e-6, f"TxPos is {track_csv} in ECF to {d_pos:.2e} m (sarkit's WGS-84; bound 1e-6 m)")
    same = np.array_equal(pvp["RcvPos"], pvp["TxPos"]) and np.array_equal(pvp["RcvVel"], pvp["TxVel"])
    check(same, "RcvPos = TxPos and RcvVel = TxVel (stop-and-go)")
    vel = np.gradient(local, t, axis=0, edge_order=1) @ axes
    d_vel = float(np.max(np.linalg.norm(pvp["TxVel"] - vel, axis=-1)))
    check(d_vel <= 1e-6, f"TxVel is the track's central difference to {d_vel:.2e} m/s (bound 1e-6)")
    plat, swath = raw["platform"], raw["swath"]
    y_ref = math.sqrt(swath["reference_range_m"] ** 2 - plat["altitude_m"] ** 2)
    srp = np.stack([plat["speed_mps"] * pvp["TxTime"], np.full(len(pvp), y_ref), np.zeros(len(pvp))], 1)
    d_srp = float(np.max(np.linalg.norm(pvp["SRPPos"] - to_ecef(origin, axes, srp), axis=-1)))
    check(d_srp <= 1e-6, f"SRPPos is (v t, y_ref, 0) in ECF to {d_srp:.2e} m (bound 1e-6 m)")
    toa = np.linalg.norm(pvp["TxPos"] - pvp["SRPPos"], axis=-1) * 2 / C
    d_rcv = float(np.max(np.abs(pvp["RcvTime"] - pvp["TxTime"] - toa)))
    check(d_rcv <= 1e-12, f"RcvTime - TxTime is the SRP's two-way delay to {d_rcv:.1e} s (bound 1e-12)")


def backproject(raw_dir):
    """A processor other than sarmoco: time-domain backprojection of raw.cphd's FX vectors,
    from the PVPs and the signal alone, on a fine grid in the CPHD's reference plane (uIAX,
    uIAY) around each target of targets.json. The peak must be within one resolution cell
    (c/2B in slant range, v/B_a along track) of the target's true position."""
    xmltree, signal, pvp = read_cphd(f"{raw_dir}/raw.cphd")
    xml = skcphd.XmlHelper(xmltree)
    sgn = xml.load("{*}Global/{*}SGN")
    uiax = xml.load("{*}SceneCoordinates/{*}ReferenceSurface/{*}Planar/{*}uIAX")
    uiay = xml.load("{*}SceneCoordinates/{*}ReferenceSurface/{*}Planar/{*}uIAY")
    raw = json.load(open(f"{raw_dir}/raw.json"))
    origin, axes = local_frame(raw)
    rd, plat = raw["radar"], raw["platform"]
    lam, la = rd["wavelength_m"], rd["antenna_length_m"]
    cell_r = C / (2 * rd["bandwidth_hz"])
    cell_a = plat["speed_mps"] / raw["processing"]["azimuth_band_hz"]
    n_s = signal.shape[1]
    up = 16
    n_up = up * n_s
    i_c = n_s // 2
    # Baseband profiles h_v(Δ) = Σ_i s_i exp(j2π (i − i_c) SCSS Δ) at Δ = n / (n_up SCSS).
    padded = np.zeros((len(pvp), n_up), complex)
    padded[:, (np.arange(n_s) - i_c) % n_up] = signal
    profiles = np.fft.ifft(padded, axis=1) * n_up
    toa_srp = (np.linalg.norm(pvp["TxPos"] - pvp["SRPPos"], axis=-1)
               + np.linalg.norm(pvp["RcvPos"] - pvp["SRPPos"], axis=-1)) / C
    arp = 0.5 * (pvp["TxPos"] + pvp["RcvPos"])
    vhat = pvp["TxVel"] / np.linalg.norm(pvp["TxVel"], axis=-1, keepdims=True)
    fc = pvp["SC0"] + i_c * pvp["SCSS"]
    grid_a = np.arange(-1.5, 1.5 + 1e-9, 0.05)
    grid_c = np.arange(-2.0, 2.0 + 1e-9, 0.05)
    for t in json.load(open(f"{raw_dir}/targets.json"))["targets"]:
        p_t = to_ecef(origin, axes, t["position_m"])
        los = p_t - arp
        rng = np.linalg.norm(los, axis=-1)
        # The vectors whose main lobe (|sin φ| <= λ/La, MODEL.md §3) sees the target.
        seen = np.abs(np.einsum("ij,ij->i", los, vhat) / rng) <= lam / la
        a, c = np.meshgrid(grid_a, grid_c, indexing="ij")
        pix = p_t + a[..., None] * uiax + c[..., None] * uiay
        img = np.zeros(a.shape, complex)
        for v in np.flatnonzero(seen):
            delta = (np.linalg.norm(pix - pvp["TxPos"][v], axis=-1)
                     + np.linalg.norm(pix - pvp["RcvPos"][v], axis=-1)) / C - toa_srp[v]
            pos = (delta * n_up * pvp["SCSS"][v]) % n_up
            i0 = np.floor(pos).astype(int)
            w = pos - i0
            h = profiles[v, i0] * (1 - w) + profiles[v, (i0 + 1) % n_up] * w
            # The signal's phase is SGN 2π fx ΔTOA: backprojection multiplies by its conjugate.
            img += h * np.exp(-sgn * 2j * np.pi * fc[v] * delta)
        mag = np.abs(img)
        ia, ic = np.unravel_index(np.argmax(mag), img.shape)
        inside = 0 < ia < len(grid_a) - 1 and 0 < ic < len(grid_c) - 1
        # The peak between grid points: a parabola through the three around it, per axis.
        def vertex(m0, m1, m2):
            den = m0 - 2 * m1 + m2
            return 0.5 * (m0 - m2) / den if den != 0 else 0.0
        fa = vertex(*mag[ia - 1:ia + 2, ic]) if inside else 0.0
        fc_ = vertex(*mag[ia, ic - 1:ic + 2]) if inside else 0.0
        step_a, step_c = grid_a[1] - grid_a[0], grid_c[1] - grid_c[0]
        peak = p_t + (grid_a[ia] + fa * step_a) * uiax + (grid_c[ic] + fc_ * step_c) * uiay
        k_ca = np.argmin(np.abs(np.einsum("ij,ij->i", los, vhat)))
        d_az = float(np.dot(peak - p_t, vhat[k_ca]))
        d_rg = float(np.linalg.norm(peak - arp[k_ca]) - rng[k_ca])
        check(inside and abs(d_az) <= cell_a and abs(d_rg) <= cell_r,
              f"backprojected {t['name']} ({np.count_nonzero(seen)} vectors): peak "
              f"{d_az:+.4f} m along track, {d_rg:+.4f} m in slant range from targets.json "
              f"(bounds {cell_a:.3f} m, {cell_r:.3f} m)")


def wiggle(truth_csv, out_csv):
    """A track that is not the truth, for simulate --track: 0.4 m of cross-track sinusoid."""
    t, p = read_track(truth_csv)
    p = p.copy()
    p[:, 1] += 0.4 * np.sin(2 * np.pi * 0.3 * t)
    with open(out_csv, "w") as f:
        f.write("t_s,x_m,y_m,z_m\n")
        for ti, (x, y, z) in zip(t, p):
            f.write(f"{float(ti)!r},{float(x)!r},{float(y)!r},{float(z)!r}\n")
    print(f"ok      wrote {out_csv}")


def write_cphd(src, out):
    """sarkit's own writer: the metadata, PVPs and signal of sarmoco's raw.cphd."""
    with open(src, "rb") as f, skcphd.Reader(f) as r:
        xmltree = r.metadata.xmltree
        ch = xmltree.findtext("{*}Data/{*}Channel/{*}Identifier")
        signal, pvp = r.read_channel(ch)
    meta = skcphd.Metadata(xmltree=xmltree)
    with open(out, "wb") as f, skcphd.Writer(f, meta) as w:
        w.write_signal(ch, signal.astype(np.complex64))
        w.write_pvp(ch, pvp)
    print(f"ok      sarkit wrote {out} from {src}")


def same_slc(a, b):
    x, y = np.load(a), np.load(b)
    same = x.shape == y.shape and np.array_equal(x.view(np.uint64), y.view(np.uint64))
    check(same, f"{a} and {b} are the same {x.shape} image bit for bit")


def main(argv):
    if len(argv) == 3 and argv[0] == "sicd":
        check_sicd(argv[1], argv[2])
    elif len(argv) == 3 and argv[0] == "write-sicd":
        write_sicd(argv[1], argv[2])
    elif len(argv) == 3 and argv[0] == "cphd":
        check_cphd(argv[1], argv[2])
    elif len(argv) == 2 and argv[0] == "backproject":
        backproject(argv[1])
    elif len(argv) == 3 and argv[0] == "wiggle":
        wiggle(argv[1], argv[2])
    elif len(argv) == 3 and argv[0] == "write-cphd":
        write_cphd(argv[1], argv[2])
    elif len(argv) == 3 and argv[0] == "same-slc":
        same_slc(argv[1], argv[2])
    elif len(argv) == 3 and argv[0] == "same-scores":
        same_scores(argv[1], argv[2])
    else:
        print(__doc__)
        return 2
    if FAILED:
        print(f"sarkit-check: {len(FAILED)} check(s) FAILED")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

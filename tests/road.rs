//! Road profiles: shapes, rear delay, sides, ISO 8608 spectra and coherence
//! (by a Welch estimate written here), CSV parsing and spec validation.

use fullcar::road::{MeasuredProfile, Road, RoadContext, RoadSpec};
use num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

const WHEELBASE_M: f64 = 2.8;
const TRACK_M: f64 = 1.5;

fn ctx() -> RoadContext {
    RoadContext::new(WHEELBASE_M, TRACK_M)
}

fn road(toml: &str) -> Road {
    RoadSpec::from_toml_str(toml, "<road>").unwrap().resolve(&ctx()).unwrap()
}

fn err(toml: &str) -> String {
    match RoadSpec::from_toml_str(toml, "scenario.toml").and_then(|s| s.resolve(&ctx())) {
        Ok(r) => panic!("accepted invalid road: {r:?}"),
        Err(e) => e.to_string(),
    }
}

fn heights(r: &Road, t: f64) -> [f64; 4] {
    let mut z = [0.0; 4];
    r.heights(t, &mut z);
    z
}

fn rates(r: &Road, t: f64) -> [f64; 4] {
    let mut v = [0.0; 4];
    r.rates(t, &mut v);
    v
}

/// Rear wheels at t equal the front wheels at t - wheelbase/speed, left and right.
fn assert_rear_is_delayed_front(r: &Road, speed: f64, t_end: f64) {
    let delay = WHEELBASE_M / speed;
    assert!((r.rear_delay_s() - delay).abs() < 1e-15);
    for i in 0..2000 {
        let t = delay + t_end * i as f64 / 2000.0;
        let (now, before) = (heights(r, t), heights(r, t - delay));
        let (vnow, vbefore) = (rates(r, t), rates(r, t - delay));
        for (rear, front) in [(2, 0), (3, 1)] {
            assert!((now[rear] - before[front]).abs() < 1e-9, "t {t}: rear {} vs front {}", now[rear], before[front]);
            assert!((vnow[rear] - vbefore[front]).abs() < 1e-6, "t {t}: rear rate {} vs front {}", vnow[rear], vbefore[front]);
        }
    }
}

const BUMP: &str = "kind = \"bump\"\nheight_m = 0.08\nstart_s = 0.5\nwidth_s = 0.2\nspeed_mps = 14.0";

#[test]
fn bump_shape_is_raised_cosine() {
    let r = road(BUMP);
    let (h, t0, w) = (0.08, 0.5, 0.2);
    assert_eq!(heights(&r, t0)[0], 0.0);
    assert!((heights(&r, t0 + w / 2.0)[0] - h).abs() < 1e-15);
    assert!((heights(&r, t0 + w / 4.0)[1] - h / 2.0).abs() < 1e-15);
    assert!(heights(&r, t0 + w)[0].abs() < 1e-15);
    assert_eq!(heights(&r, t0 - 1e-9), [0.0; 4]);
    assert_eq!(heights(&r, t0 + w + 1e-9)[..2], [0.0, 0.0]);
    for k in 1..40 {
        let t = t0 + w * k as f64 / 40.0;
        let tau = t - t0;
        let z = h / 2.0 * (1.0 - (2.0 * PI * tau / w).cos());
        let dz = h / 2.0 * (2.0 * PI / w) * (2.0 * PI * tau / w).sin();
        assert!((heights(&r, t)[0] - z).abs() < 1e-15);
        assert!((rates(&r, t)[0] - dz).abs() < 1e-12);
        let fd = (heights(&r, t + 1e-6)[0] - heights(&r, t - 1e-6)[0]) / 2e-6;
        assert!((rates(&r, t)[1] - fd).abs() < 1e-6 * h / w * 10.0, "rate {} vs finite difference {fd}", rates(&r, t)[1]);
    }
    // The rear axle meets it wheelbase/speed = 0.2 s later.
    assert!((heights(&r, t0 + w / 2.0 + WHEELBASE_M / 14.0)[2] - h).abs() < 1e-12);
    assert_rear_is_delayed_front(&r, 14.0, 1.5);
    assert!((r.duration_hint_s().unwrap() - (t0 + w + WHEELBASE_M / 14.0)).abs() < 1e-12);
}

#[test]
fn sides_select_the_wheels() {
    let left = road(&format!("{BUMP}\nsides = \"left\""));
    let right = road(&format!("{BUMP}\nsides = \"right\""));
    let t = 0.6;
    let z = heights(&left, t);
    assert!(z[0] > 0.07 && z[1] == 0.0);
    let z = heights(&right, t);
    assert!(z[1] > 0.07 && z[0] == 0.0);
    let t_rear = t + WHEELBASE_M / 14.0;
    assert!(heights(&left, t_rear)[2] > 0.07 && heights(&left, t_rear)[3] == 0.0);
    assert!(heights(&right, t_rear)[3] > 0.07 && heights(&right, t_rear)[2] == 0.0);
}

#[test]
fn double_bump_is_the_sum() {
    let r = road(
        "kind = \"double_bump\"\nspeed_mps = 10.0\nbumps = [ { height_m = 0.05, start_s = 0.5, width_s = 0.2 },\n { height_m = -0.03, start_s = 0.6, width_s = 0.4, sides = \"right\" } ]",
    );
    let b = |h: f64, s: f64, w: f64, t: f64| if (s..=s + w).contains(&t) { h / 2.0 * (1.0 - (2.0 * PI * (t - s) / w).cos()) } else { 0.0 };
    for k in 0..100 {
        let t = 0.4 + k as f64 * 0.01;
        let z = heights(&r, t);
        assert!((z[0] - b(0.05, 0.5, 0.2, t)).abs() < 1e-15);
        assert!((z[1] - b(0.05, 0.5, 0.2, t) - b(-0.03, 0.6, 0.4, t)).abs() < 1e-15);
    }
    assert_rear_is_delayed_front(&r, 10.0, 1.5);
}

#[test]
fn step_and_sine() {
    let s = road("kind = \"step\"\nheight_m = -0.02\nstart_s = 0.3\nspeed_mps = 7.0");
    assert_eq!(heights(&s, 0.29), [0.0; 4]);
    assert_eq!(heights(&s, 0.31)[..2], [-0.02, -0.02]);
    assert_eq!(heights(&s, 0.31 + WHEELBASE_M / 7.0)[2..], [-0.02, -0.02]);
    assert_eq!(rates(&s, 0.31), [0.0; 4]);

    let sine = road("kind = \"sine\"\namplitude_m = 0.01\nfrequency_hz = 2.0\nstart_s = 0.25\nspeed_mps = 10.0");
    let t = 0.25 + 0.1;
    assert!((heights(&sine, t)[0] - 0.01 * (2.0 * PI * 2.0 * 0.1).sin()).abs() < 1e-15);
    assert!((rates(&sine, t)[1] - 0.01 * 4.0 * PI * (2.0 * PI * 2.0 * 0.1).cos()).abs() < 1e-14);
    assert_eq!(heights(&sine, 0.2), [0.0; 4]);
    assert_rear_is_delayed_front(&sine, 10.0, 2.0);
    assert_eq!(sine.duration_hint_s(), None);
    let rig = road("kind = \"sine\"\namplitude_m = 0.01\nfrequency_hz = 2.0\nspeed_mps = 10.0\nin_phase_rear = true");
    let z = heights(&rig, 0.33);
    assert_eq!(z[0], z[2]);
}

fn iso(class: &str, seed: u64, length_m: f64) -> Road {
    road(&format!("kind = \"iso8608\"\nclass = \"{class}\"\nspeed_mps = 20.0\nseed = {seed}\nlength_m = {length_m}"))
}

/// The left and right tracks of the front axle sampled every `dx` metres.
fn tracks(r: &Road, dx: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    let speed = r.speed_mps();
    (0..n).map(|i| { let z = heights(r, i as f64 * dx / speed); (z[0], z[1]) }).unzip()
}

/// Welch estimate (Hann windows, 50 % overlap) of the one-sided auto and
/// cross spectra of x and y sampled every dx: (n, Pxx, Pyy, Pxy).
fn welch(x: &[f64], y: &[f64], dx: f64, seg: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<Complex64>) {
    let w: Vec<f64> = (0..seg).map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg as f64).cos()).collect();
    let u: f64 = w.iter().map(|v| v * v).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(seg);
    let bins = seg / 2 + 1;
    let (mut pxx, mut pyy, mut pxy) = (vec![0.0; bins], vec![0.0; bins], vec![Complex64::new(0.0, 0.0); bins]);
    let mut count = 0;
    let mut start = 0;
    while start + seg <= x.len() {
        let mut a: Vec<Complex64> = (0..seg).map(|i| Complex64::new(x[start + i] * w[i], 0.0)).collect();
        let mut b: Vec<Complex64> = (0..seg).map(|i| Complex64::new(y[start + i] * w[i], 0.0)).collect();
        fft.process(&mut a);
        fft.process(&mut b);
        for k in 0..bins {
            pxx[k] += a[k].norm_sqr();
            pyy[k] += b[k].norm_sqr();
            pxy[k] += a[k] * b[k].conj();
        }
        count += 1;
        start += seg / 2;
    }
    let scale = 2.0 * dx / (u * count as f64);
    let n: Vec<f64> = (0..bins).map(|k| k as f64 / (seg as f64 * dx)).collect();
    (n, pxx.iter().map(|v| v * scale).collect(), pyy.iter().map(|v| v * scale).collect(), pxy.iter().map(|v| v * scale).collect())
}

fn class_level(class: &str) -> f64 {
    let i = ["A", "B", "C", "D", "E", "F", "G", "H"].iter().position(|c| *c == class).unwrap();
    16e-6 * 4f64.powi(i as i32)
}

/// Octave bands from 0.05 to 2 cycles/m: the mean Welch PSD over the band
/// against the mean of Gd(n) = Gd(0.1) (n / 0.1)^-2 over the same bins.
#[test]
fn iso8608_psd_matches_class_level() {
    let (dx, n) = (0.05, 100_000); // 5 km
    for class in ["A", "C"] {
        let r = iso(class, if class == "A" { 11 } else { 12 }, 5000.0);
        let (left, right) = tracks(&r, dx, n);
        let (nf, pl, pr, _) = welch(&left, &right, dx, 2048);
        let mut lo = 0.05;
        while lo < 2.0 {
            let hi = (lo * 2.0f64).min(2.0);
            let idx: Vec<usize> = (0..nf.len()).filter(|&k| nf[k] >= lo && nf[k] < hi).collect();
            let want = idx.iter().map(|&k| class_level(class) * (nf[k] / 0.1).powi(-2)).sum::<f64>() / idx.len() as f64;
            for (side, p) in [("left", &pl), ("right", &pr)] {
                let got = idx.iter().map(|&k| p[k]).sum::<f64>() / idx.len() as f64;
                println!("class {class} {side} {lo:.3}-{hi:.3} cycles/m: {:.3} of Gd", got / want);
                assert!((got / want - 1.0).abs() < 0.25, "class {class} {side} band {lo}-{hi}: {got:e} vs {want:e}");
            }
            lo = hi;
        }
    }
}

/// Coherence model coh(n) = exp(-2 n track): near 1 at long wavelengths,
/// about 0.55 at 0.2 cycles/m, near 0 above 1 cycle/m.
#[test]
fn iso8608_left_right_coherence_follows_the_model() {
    let (dx, n) = (0.05, 100_000);
    let r = iso("C", 5, 5000.0);
    let (left, right) = tracks(&r, dx, n);
    let (nf, pl, pr, pxy) = welch(&left, &right, dx, 4096);
    let band = |lo: f64, hi: f64| -> (f64, f64) {
        let idx: Vec<usize> = (0..nf.len()).filter(|&k| nf[k] >= lo && nf[k] < hi).collect();
        let got = idx.iter().map(|&k| pxy[k].norm_sqr() / (pl[k] * pr[k])).sum::<f64>() / idx.len() as f64;
        let model = idx.iter().map(|&k| (-2.0 * nf[k] * TRACK_M).exp()).sum::<f64>() / idx.len() as f64;
        (got, model)
    };
    for (lo, hi, tol) in [(0.02, 0.05, 0.1), (0.15, 0.25, 0.12), (1.0, 2.0, 0.05)] {
        let (got, model) = band(lo, hi);
        println!("coherence {lo}-{hi} cycles/m: measured {got:.3}, model {model:.3}");
        assert!((got - model).abs() < tol, "band {lo}-{hi}: {got} vs {model}");
    }
    assert!(band(0.02, 0.05).0 > 0.8 && band(1.0, 2.0).0 < 0.1);
}

#[test]
fn iso8608_is_reproducible_and_rear_is_delayed() {
    let (a, b, c) = (iso("B", 3, 400.0), iso("B", 3, 400.0), iso("B", 4, 400.0));
    let (mut same, mut differ) = (true, 0);
    for i in 0..5000 {
        let t = i as f64 * 0.003;
        same &= heights(&a, t) == heights(&b, t) && rates(&a, t) == rates(&b, t);
        differ += (heights(&a, t)[0] != heights(&c, t)[0]) as usize;
    }
    assert!(same, "the same seed must give the same road bit for bit");
    assert!(differ > 4900, "another seed must give another road ({differ} of 5000 differ)");
    assert_rear_is_delayed_front(&a, 20.0, 15.0);
    // Rates against finite differences of the heights (profile sampled every 3.5 cm).
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for i in 0..2000 {
        let t = 0.5 + i as f64 * 0.0031;
        let fd = (heights(&a, t + 1e-3)[0] - heights(&a, t - 1e-3)[0]) / 2e-3;
        worst = worst.max((rates(&a, t)[0] - fd).abs());
        scale = scale.max(fd.abs());
    }
    assert!(worst < 0.1 * scale, "rates vs finite differences: worst {worst}, scale {scale}");
    assert!((a.duration_hint_s().unwrap() - 20.0).abs() < 1e-12);
}

#[test]
fn iso8608_length_from_duration_and_errors() {
    let spec = RoadSpec::from_toml_str("kind = \"iso8608\"\nclass = \"D\"\nspeed_mps = 25.0", "<road>").unwrap();
    let r = spec.resolve(&ctx().with_duration_s(20.0)).unwrap();
    assert!((r.duration_hint_s().unwrap() - (25.0 * 20.0 + WHEELBASE_M) / 25.0).abs() < 1e-12);
    assert_eq!(spec.resolve(&ctx()).unwrap_err().to_string(), "road.length_m is needed when the scenario duration is not known");
    assert!(err("kind = \"iso8608\"\nclass = \"Z\"\nspeed_mps = 25.0\nlength_m = 100.0").contains("unknown variant `Z`"));
    assert_eq!(
        err("kind = \"iso8608\"\nclass = \"A\"\nspeed_mps = 25.0\nlength_m = 100.0\nn_max_cycles_per_m = 0.005"),
        "road.n_max_cycles_per_m must be > road.n_min_cycles_per_m = 0.011, got 0.005"
    );
    assert_eq!(err("kind = \"iso8608\"\nclass = \"A\"\nspeed_mps = 25.0\nlength_m = -1.0"), "road.length_m must be > 0, got -1");
}

const CSV_OK: &str = "distance_m,left_m,right_m\n# a comment\n0.0,0.0,0.0\n1.0,0.01,-0.01\n\n3.0,0.03,0.01\n";

#[test]
fn csv_road_interpolates_holds_and_delays() {
    let dir = std::env::temp_dir().join(format!("fullcar-road-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("lane.csv"), CSV_OK).unwrap();
    let spec = RoadSpec::from_toml_str("kind = \"csv\"\npath = \"lane.csv\"\nspeed_mps = 2.0", "<road>").unwrap();
    let r = spec.resolve(&ctx().with_base_dir(&dir)).unwrap();
    let z = heights(&r, 0.25); // front at 0.5 m
    assert!((z[0] - 0.005).abs() < 1e-15 && (z[1] + 0.005).abs() < 1e-15);
    assert!((rates(&r, 0.25)[0] - 0.01 * 2.0).abs() < 1e-15);
    let z = heights(&r, 1.0); // front at 2 m: half way from 1 to 3
    assert!((z[0] - 0.02).abs() < 1e-15 && (z[1] - 0.0).abs() < 1e-15);
    assert_eq!(heights(&r, 10.0)[..2], [0.03, 0.01]); // held after the end
    assert_eq!(rates(&r, 10.0)[..2], [0.0, 0.0]);
    assert_eq!(heights(&r, 0.5)[2..], [0.0, 0.0]); // rear still before the start
    assert_rear_is_delayed_front(&r, 2.0, 3.0);
    assert_eq!(r.duration_hint_s(), Some(1.5));
    let missing = RoadSpec::from_toml_str("kind = \"csv\"\npath = \"none.csv\"\nspeed_mps = 2.0", "<road>").unwrap();
    assert!(missing.resolve(&ctx().with_base_dir(&dir)).unwrap_err().to_string().contains("none.csv"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn csv_errors_name_the_line() {
    let e = |text: &str| MeasuredProfile::parse_csv(text, "road.csv").unwrap_err().to_string();
    assert!(MeasuredProfile::parse_csv(CSV_OK, "road.csv").is_ok());
    assert_eq!(e("distance_m,left_m,right_m\n0,0,0\n1.5,0,0\n1.5,0,0\n"), "road.csv line 4: distance_m must increase, got 1.5 after 1.5");
    assert_eq!(e("distance_m,left_m,right_m\n0,0,0\n1,NaN,0\n"), "road.csv line 3: left_m must be finite, got NaN");
    assert_eq!(e("distance_m,left_m,right_m\n0,0,0\n1,0,inf\n"), "road.csv line 3: right_m must be finite, got inf");
    assert_eq!(e("distance_m,left_m,right_m\n0,0,0\n1,0,abc\n"), "road.csv line 3: right_m is not a number: 'abc'");
    assert_eq!(e("distance_m,left_m,right_m\n0,0,0\n1,0\n"), "road.csv line 3: expected 3 fields (distance_m,left_m,right_m), got 2");
    assert_eq!(e("x,left_m,right_m\n0,0,0\n1,0,0\n"), "road.csv line 1: header must be distance_m,left_m,right_m, got x,left_m,right_m");
    assert_eq!(e("distance_m,left_m,right_m\n0,0,0\n"), "road.csv line 2: at least 2 data rows are needed, got 1");
    assert_eq!(e(""), "road.csv line 1: empty file, expected the header distance_m,left_m,right_m");
}

#[test]
fn bad_specs_give_clear_errors() {
    assert_eq!(err("kind = \"bump\"\nheight_m = 0.1\nwidth_s = 0.1\nspeed_mps = -3"), "road.speed_mps must be > 0, got -3");
    assert_eq!(err("kind = \"bump\"\nheight_m = 0.1\nwidth_s = 0\nspeed_mps = 3"), "road.width_s must be > 0, got 0");
    assert_eq!(err("kind = \"bump\"\nheight_m = nan\nwidth_s = 0.1\nspeed_mps = 3"), "road.height_m must be finite, got NaN");
    assert_eq!(err("kind = \"bump\"\nheight_m = 0.1\nstart_s = -1\nwidth_s = 0.1\nspeed_mps = 3"), "road.start_s must be >= 0, got -1");
    assert_eq!(
        err("kind = \"double_bump\"\nspeed_mps = 3\nbumps = [{ height_m = 0.1, width_s = 0.1 }, { height_m = 0.1, width_s = -0.2 }]"),
        "road.bumps[1].width_s must be > 0, got -0.2"
    );
    assert_eq!(err("kind = \"double_bump\"\nspeed_mps = 3\nbumps = []"), "road.bumps must list at least one bump");
    assert_eq!(err("kind = \"sine\"\namplitude_m = 0.1\nfrequency_hz = 0\nspeed_mps = 3"), "road.frequency_hz must be > 0, got 0");
    let unknown_kind = err("kind = \"cobbles\"\nspeed_mps = 3");
    assert!(unknown_kind.contains("unknown variant `cobbles`") && unknown_kind.starts_with("scenario.toml: "), "{unknown_kind}");
    let unknown_key = err("kind = \"bump\"\nheight_m = 0.1\nwidth_s = 0.1\nspeed_mps = 3\nwidht_s = 0.2");
    assert!(unknown_key.contains("unknown field `widht_s`"), "{unknown_key}");
    let unknown_side = err("kind = \"step\"\nheight_m = 0.1\nspeed_mps = 3\nsides = \"middle\"");
    assert!(unknown_side.contains("unknown variant `middle`"), "{unknown_side}");
    let missing = err("kind = \"bump\"\nheight_m = 0.1\nspeed_mps = 3");
    assert!(missing.contains("missing field `width_s`"), "{missing}");
    let bad_ctx = RoadSpec::from_toml_str(BUMP, "<road>").unwrap().resolve(&RoadContext::new(0.0, 1.5)).unwrap_err();
    assert_eq!(bad_ctx.to_string(), "wheelbase_m must be > 0, got 0");
}

#[test]
fn random_and_measured_roads_start_at_zero_under_every_wheel() {
    // A car starts at rest in equilibrium on a flat road at height 0: the
    // road must meet it there, not centimetres off (a step at t = 0).
    for (class, seed) in [("C", 1), ("E", 7), ("H", 3)] {
        let r = iso(class, seed, 400.0);
        assert_eq!(heights(&r, 0.0), [0.0; 4], "class {class} seed {seed}");
        // The rear wheels stay on the flat start until they reach distance 0.
        let delay = WHEELBASE_M / 20.0;
        assert_eq!(heights(&r, 0.9 * delay)[2..], [0.0, 0.0]);
        // Continuous from there: 2 mm past the start, millimetres at most (a slope), not a step.
        let (z, z_rear) = (heights(&r, 1e-4), heights(&r, delay + 1e-4));
        for h in z.iter().take(2).chain(&z_rear[2..]) {
            assert!(h.abs() < 2e-3, "a jump of {h} m at the start");
        }
        // Still rough: the shift is a constant, not a fade.
        let (left, _) = tracks(&r, 0.05, 2000);
        let rms = (left.iter().map(|v| v * v).sum::<f64>() / left.len() as f64).sqrt();
        assert!(rms > 1e-4, "class {class}: rms {rms}");
    }
    // Identical tracks (no decorrelation) stay identical after the shift.
    let flat = road("kind = \"iso8608\"\nclass = \"C\"\nspeed_mps = 20.0\nseed = 1\nlength_m = 400.0\ncoherence_decay = 0.0");
    let z = heights(&flat, 2.0);
    assert_eq!(z[0], z[1]);
    // A measured profile that starts off zero is shifted by its first row.
    let dir = std::env::temp_dir().join(format!("fullcar-road-start-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("off.csv"), "distance_m,left_m,right_m\n0,0.02,-0.01\n1,0.03,-0.01\n2,0.01,0.0\n").unwrap();
    let spec = RoadSpec::from_toml_str("kind = \"csv\"\npath = \"off.csv\"\nspeed_mps = 1.0", "<road>").unwrap();
    let r = spec.resolve(&ctx().with_base_dir(&dir)).unwrap();
    assert_eq!(heights(&r, 0.0), [0.0; 4]);
    let z = heights(&r, 1.0);
    assert!((z[0] - 0.01).abs() < 1e-15 && z[1].abs() < 1e-15, "{z:?}");
    assert!((heights(&r, 9.0)[1] - 0.01).abs() < 1e-15, "the end is held, shifted");
    // fade_in_m blends it in with a raised cosine: half way, half the height.
    let spec = RoadSpec::from_toml_str("kind = \"csv\"\npath = \"off.csv\"\nspeed_mps = 1.0\nfade_in_m = 2.0", "<road>").unwrap();
    let r = spec.resolve(&ctx().with_base_dir(&dir)).unwrap();
    assert!((heights(&r, 1.0)[0] - 0.5 * 0.01).abs() < 1e-15);
    std::fs::remove_dir_all(&dir).unwrap();
}

//! Every optical function the shaders define (`common.wgsl`), run in a compute kernel on 16,384
//! random inputs each and held to its Rust twin (`renderer::optics`, in f64): Fresnel, refraction,
//! sphere entry, the whole passage through a lens, the pigment plane and floor, the rhabdom disk,
//! the camera ray and the sample offsets, and the passage through a facet lens. Grazing, tangent
//! and total-internal-reflection cases are drawn on purpose, and counted. (Past 500 lines: a case
//! generator, a reference and an allowance for each of seven functions, around one comparison.)
//!
//! How near is near enough: the kernel runs in f32, so it must agree with f64 to within what
//! rounding its inputs to f32 alone could change. Each case's reference is also evaluated with each
//! input moved up and down by 1e-6 of itself (about eight f32 units in the last place), and with
//! all of them moved at random a few times; the GPU may differ from the reference by four times the largest such change, plus a
//! small floor. Where those copies disagree on a yes/no answer (hit or miss, total reflection or
//! not, on the rhabdom or off), the case sits on an edge that f32 cannot resolve: it is set aside,
//! and at most 1% of cases may be.

mod kernel;

use glam::DVec3;
use kernel::Kernel;
use renderer::optics::{self, LensFrame, RhabdomPattern};
use renderer::raw::GlobalsRaw;
use renderer::{Camera, LayoutFrame, Optics, Quality, ThinLens};

const CASES: usize = 16_384;
const _: () = assert!(CASES >= 10_000);

/// How far each input is moved to see what its f32 rounding could change: about eight units in
/// the last place.
const MOVE: f64 = 1e-6;

const KERNEL: &str = r#"
struct Case {
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
    d: vec4<f32>,
}
struct Out {
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
    d: vec4<f32>,
    e: vec4<f32>,
    f: vec4<f32>,
    g: vec4<f32>,
}
@group(0) @binding(1) var<storage, read> cases: array<Case>;
@group(0) @binding(2) var<storage, read_write> outs: array<Out>;

// Lens (c.xyz, c.w) with axis d.xyz and spacing d.w.
fn case_lens(c: Case) -> Lens {
    return Lens(c.c.xyz, c.c.w, c.d.xyz, c.d.w);
}

@compute @workgroup_size(64)
fn fresnel_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) { return; }
    let c = cases[id.x];
    var o: Out;
    o.a.x = fresnel(c.a.x, c.a.y, c.a.z);
    outs[id.x] = o;
}

@compute @workgroup_size(64)
fn refract_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) { return; }
    let c = cases[id.x];
    var o: Out;
    o.a = vec4<f32>(refract(c.a.xyz, c.b.xyz, c.a.w), 0.0);
    o.b = vec4<f32>(reflect(c.a.xyz, c.b.xyz), 0.0);
    outs[id.x] = o;
}

@compute @workgroup_size(64)
fn sphere_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) { return; }
    let c = cases[id.x];
    var o: Out;
    o.a = vec4<f32>(sphere_hit(c.a.xyz, c.b.xyz, case_lens(c), c.b.w), 0.0, 0.0);
    outs[id.x] = o;
}

@compute @workgroup_size(64)
fn passage_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) { return; }
    let c = cases[id.x];
    let p = through_lens(case_lens(c), c.a.xyz, c.b.xyz);
    var o: Out;
    o.a = vec4<f32>(p.origin, p.reflected);
    o.b = vec4<f32>(p.dir, p.transmitted);
    o.c = vec4<f32>(p.reflected_dir, p.internal);
    o.d = vec4<f32>(p.internal_origin, f32(p.escaped));
    o.e = vec4<f32>(p.internal_dir, 0.0);
    o.f = vec4<f32>(p.multiple_dir, p.multiple);
    o.g = vec4<f32>(p.multiple_origin, 0.0);
    outs[id.x] = o;
}

// Facet lens: the case's reach in d.w's place is the lens's spacing; reach a.w.
@compute @workgroup_size(64)
fn facet_passage_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) { return; }
    let c = cases[id.x];
    let p = through_facet_lens(case_lens(c), c.a.w, case_lens(c), c.a.w, c.a.xyz, c.b.xyz);
    var o: Out;
    o.a = vec4<f32>(p.origin, p.reflected);
    o.b = vec4<f32>(p.dir, p.transmitted);
    o.c = vec4<f32>(p.reflected_dir, p.internal);
    o.d = vec4<f32>(p.internal_origin, 0.0);
    o.e = vec4<f32>(p.internal_dir, 0.0);
    outs[id.x] = o;
}

@compute @workgroup_size(64)
fn pigment_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) { return; }
    let c = cases[id.x];
    let lens = case_lens(c);
    var o: Out;
    // The pattern turned across the axis by the case's ray, mirrored by a.w.
    let orientation = vec4<f32>(normalize(cross(lens.axis, c.b.xyz)), c.a.w);
    o.a = vec4<f32>(pigment_foot(lens), f32(on_rhabdom(c.a.xyz, lens, orientation)));
    o.b = vec4<f32>(plane_t(c.a.xyz, c.b.xyz, lens), floor_t(c.a.xyz, c.b.xyz, lens), layer_t(c.a.xyz, c.b.xyz, lens), 0.0);
    outs[id.x] = o;
}

@compute @workgroup_size(64)
fn camera_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) { return; }
    let c = cases[id.x];
    var o: Out;
    o.a = vec4<f32>(camera_ray(c.a.xy), 0.0);
    o.b = vec4<f32>(sample_offset(u32(c.a.z), u32(c.a.w)), aperture_offset(u32(c.a.z)));
    let ray = camera_sample(camera_ray(c.a.xy), u32(c.a.z));
    o.c = vec4<f32>(ray.origin, 0.0);
    o.d = vec4<f32>(ray.dir, 0.0);
    outs[id.x] = o;
}
"#;

type Case = [f32; 16];
type Out = [f32; 28];

/// One output of a function: a number, a yes/no, or nothing (a miss, total reflection); or, from
/// a reference, `Free`: a value that f32 arithmetic cannot determine (the test says why).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    Num(f64),
    Flag(bool),
    None,
    Free,
}

/// The shaders' "none": their INFINITY, 3e38.
fn num_or_none(v: f32) -> Value {
    if v >= 1e38 {
        Value::None
    } else {
        Value::Num(v as f64)
    }
}

fn some_or_none(v: Option<f64>) -> Value {
    v.map_or(Value::None, Value::Num)
}

fn nums(v: DVec3) -> [Value; 3] {
    [Value::Num(v.x), Value::Num(v.y), Value::Num(v.z)]
}

/// A small deterministic generator (SplitMix64), so every run draws the same cases.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn unit(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }
    /// A cosine in (0, 1], a third of them within 1e-3 of grazing (0).
    fn cosine(&mut self) -> f64 {
        if self.next() < 1.0 / 3.0 {
            10f64.powf(self.range(-7.0, -3.0))
        } else {
            self.range(1e-3, 1.0)
        }
    }
}

/// Unit `d` at angle acos(`cos`) to unit `n`, in a random azimuth.
fn at_angle(rng: &mut Rng, n: DVec3, cos: f64) -> DVec3 {
    let t = n.cross(rng.unit()).normalize();
    n * cos + t * (1.0 - cos * cos).max(0.0).sqrt()
}

fn put(case: &mut Case, at: usize, v: DVec3) {
    case[at..at + 3].copy_from_slice(&v.as_vec3().to_array());
}

fn get(case: &[f64; 16], at: usize) -> DVec3 {
    DVec3::new(case[at], case[at + 1], case[at + 2])
}

/// The lens a case holds in c and d.
fn lens_of(case: &[f64; 16]) -> LensFrame {
    LensFrame {
        center: get(case, 8),
        radius: case[11],
        axis: get(case, 12),
        spacing: case[15],
        // The pigment kernel's orientation, which only it reads.
        pattern_x: DVec3::new(case[12], case[13], case[14])
            .cross(DVec3::new(case[4], case[5], case[6]))
            .normalize_or_zero(),
        mirror: case[3],
    }
}

/// A random lens: centre within 10 units of the origin, radius 0.01 to 2, spacing twice that.
fn random_lens(rng: &mut Rng, case: &mut Case) -> LensFrame {
    let lens = LensFrame {
        center: rng.unit() * rng.range(0.0, 10.0),
        radius: rng.range(0.01, 2.0),
        axis: rng.unit(),
        spacing: 0.0,
        pattern_x: DVec3::X,
        mirror: 1.0,
    };
    put(case, 8, lens.center);
    case[11] = lens.radius as f32;
    put(case, 12, lens.axis);
    case[15] = (2.0 * lens.radius * rng.range(0.9, 1.2)) as f32;
    lens_of(&case.map(f64::from))
}

struct Tally {
    checked: usize,
    edge: usize,
    worst: f64,
}

/// Holds every case's GPU outputs (`gpu`, decoded) to the f64 reference, within what f32 rounding
/// of the inputs could change (see the file's docs) plus `floor(case)`, one per output.
fn compare(
    name: &str,
    cases: &[Case],
    outs: &[Out],
    gpu: impl Fn(&Out) -> Vec<Value>,
    reference: impl Fn(&[f64; 16]) -> Vec<Value>,
    floor: impl Fn(&[f64; 16]) -> Vec<f64>,
) -> Tally {
    let mut rng = Rng(0x5eed);
    let mut tally = Tally {
        checked: 0,
        edge: 0,
        worst: 0.0,
    };
    'case: for (case, out) in cases.iter().zip(outs) {
        let exact_in = case.map(f64::from);
        let exact = reference(&exact_in);
        let mut spread = vec![0.0f64; exact.len()];
        // Each input moved up and down alone, then all at once at random.
        let moves = (0..32).map(|m| {
            let mut moved = exact_in;
            moved[m / 2] *= if m % 2 == 0 { 1.0 + MOVE } else { 1.0 - MOVE };
            moved
        });
        let random = (0..4).map(|_| exact_in.map(|v| v * (1.0 + MOVE * rng.range(-1.0, 1.0))));
        for moved in moves.chain(random).collect::<Vec<_>>() {
            for (k, (a, b)) in reference(&moved).iter().zip(&exact).enumerate() {
                match (a, b) {
                    (Value::Num(a), Value::Num(b)) => spread[k] = spread[k].max((a - b).abs()),
                    (a, b) if a == b => {}
                    _ => {
                        tally.edge += 1;
                        continue 'case;
                    }
                }
            }
        }
        tally.checked += 1;
        let got = gpu(out);
        let floor = floor(&exact_in);
        for (k, (g, e)) in got.iter().zip(&exact).enumerate() {
            match (g, e) {
                (_, Value::Free) => {}
                (Value::Num(g), Value::Num(e)) => {
                    let allowed = floor[k] + 4.0 * spread[k];
                    let error = (g - e).abs();
                    assert!(
                        error <= allowed,
                        "{name}, output {k}: GPU {g}, Rust {e} (error {error:e}, allowed \
                         {allowed:e}) for inputs {case:?}"
                    );
                    tally.worst = tally.worst.max(error / allowed);
                }
                (g, e) => assert_eq!(g, e, "{name}, output {k}, for inputs {case:?}"),
            }
        }
    }
    assert!(
        tally.edge * 100 <= cases.len(),
        "{name}: {} of {} cases on an edge f32 cannot resolve",
        tally.edge,
        cases.len()
    );
    eprintln!(
        "{name}: {} cases checked, {} on an edge, worst error {:.2} of its allowance",
        tally.checked, tally.edge, tally.worst
    );
    tally
}

fn globals(ior: f64) -> GlobalsRaw {
    let optics = Optics::DEFAULT.with_ior(ior);
    GlobalsRaw {
        ior: ior as f32,
        depth: optics.depth_in_radii() as f32,
        rhabdom: optics.rhabdom as f32,
        ..Default::default()
    }
}

#[test]
fn fresnel_is_the_rust_fresnel_into_and_out_of_glass_past_the_critical_angle() {
    let mut rng = Rng(1);
    let mut total_reflections = 0;
    let cases: Vec<Case> = (0..CASES)
        .map(|i| {
            let n = rng.range(1.3, 1.8);
            let (n1, n2) = if i % 2 == 0 { (1.0, n) } else { (n, 1.0) };
            let cos = rng.cosine();
            total_reflections += (n1 > n2 && n1 * (1.0 - cos * cos).sqrt() >= n2) as usize;
            let mut case = [0.0; 16];
            case[..3].copy_from_slice(&[cos as f32, n1 as f32, n2 as f32]);
            case
        })
        .collect();
    assert!(
        total_reflections > CASES / 5,
        "{total_reflections} TIR cases"
    );
    let outs = Kernel::new(KERNEL, "fresnel_kernel").run(&globals(1.491), &cases);
    compare(
        "fresnel",
        &cases,
        &outs,
        |o| vec![Value::Num(o[0] as f64)],
        |c| vec![Value::Num(optics::fresnel(c[0], c[1], c[2]))],
        |_| vec![1e-6],
    );
}

#[test]
fn refract_and_reflect_are_the_rust_ones_total_reflection_included() {
    let mut rng = Rng(2);
    let mut total_reflections = 0;
    let cases: Vec<Case> = (0..CASES)
        .map(|i| {
            let n = rng.range(1.3, 1.8);
            let eta = if i % 2 == 0 { 1.0 / n } else { n };
            let normal = rng.unit();
            let cos = rng.cosine();
            let d = at_angle(&mut rng, -normal, cos);
            total_reflections += optics::refract(d, normal, eta).is_none() as usize;
            let mut case = [0.0; 16];
            put(&mut case, 0, d);
            case[3] = eta as f32;
            put(&mut case, 4, normal);
            case
        })
        .collect();
    assert!(
        total_reflections > CASES / 5,
        "{total_reflections} TIR cases"
    );
    let outs = Kernel::new(KERNEL, "refract_kernel").run(&globals(1.491), &cases);
    compare(
        "refract, reflect",
        &cases,
        &outs,
        |o| {
            let refracted = DVec3::new(o[0] as f64, o[1] as f64, o[2] as f64);
            let reflected = DVec3::new(o[4] as f64, o[5] as f64, o[6] as f64);
            // WGSL's refract gives a zero vector past the critical angle.
            let mut v = if refracted == DVec3::ZERO {
                vec![Value::None; 3]
            } else {
                nums(refracted).to_vec()
            };
            v.extend(nums(reflected));
            v
        },
        |c| {
            let (d, n) = (get(c, 0).normalize(), get(c, 4).normalize());
            let mut v = match optics::refract(d, n, c[3]) {
                Some(r) => nums(r).to_vec(),
                None => vec![Value::None; 3],
            };
            v.extend(nums(optics::reflect(d, n)));
            v
        },
        |_| vec![2e-6; 6],
    );
}

#[test]
fn sphere_hit_is_the_rust_sphere_entry_from_near_far_and_tangent() {
    let mut rng = Rng(3);
    let cases: Vec<Case> = (0..CASES)
        .map(|_| {
            let mut case = [0.0; 16];
            let lens = random_lens(&mut rng, &mut case);
            // From 1.01 to 10,000 radii away, aimed at impact parameters up to 1.2 radii, a third
            // of them within 3e-2 radii of tangent.
            let distance = lens.radius * 10f64.powf(rng.range(0.005, 4.0));
            let from = lens.center + rng.unit() * distance;
            let toward = (lens.center - from).normalize();
            let side = toward.cross(rng.unit()).normalize();
            let b = if rng.next() < 1.0 / 3.0 {
                1.0 + rng.range(-3e-2, 3e-2)
            } else {
                rng.range(0.0, 1.2)
            };
            let aim = lens.center + side * (b * lens.radius);
            put(&mut case, 0, from);
            put(&mut case, 4, (aim - from).normalize());
            case
        })
        .collect();
    let outs: Vec<Out> = Kernel::new(KERNEL, "sphere_kernel").run(&globals(1.491), &cases);
    let hits = outs.iter().filter(|o| o[0] < 1e38).count();
    assert!(hits > CASES / 3 && hits < CASES, "{hits} hits");
    compare(
        "sphere_hit",
        &cases,
        &outs,
        |o| vec![num_or_none(o[0]), Value::Num(o[1] as f64)],
        |c| {
            let (origin, dir, lens) = (get(c, 0), get(c, 4).normalize(), lens_of(c));
            let oc = origin - lens.center;
            let closest = oc - oc.dot(dir) * dir;
            vec![
                some_or_none(optics::sphere_entry(
                    origin,
                    dir,
                    lens.center,
                    lens.radius,
                    c[7],
                )),
                Value::Num(closest.length_squared() / (lens.radius * lens.radius)),
            ]
        },
        // The entry distance to within f32 of the distance travelled; the approach (a ratio near
        // 1) to f32.
        |c| vec![2e-6 * (get(c, 0) - get(c, 8)).length().max(c[11]) + 2e-6; 2],
    );
}

/// Where a ray leaves a sphere it entered at incidence `i`, it meets the wall at the angle it
/// refracted to, so Snell's `k = 1 − n² sin² t` there is exactly `cos² i`: at grazing entry the
/// ray leaves at the critical angle. f32 computes that `k` to about 4e-7 `s` (a few units in the
/// last place of `n² cos² t`, times `s`, the lens's distance from the origin over its radius, since
/// the wall's normals are differences of coordinates that large: [`coarseness`]), so `√k`, the
/// cosine of the ray that leaves, to 2e-7 `s` / cos i, and the exit's Fresnel reflectance (whose
/// slope in that cosine is about −5 near the critical angle) to 1e-6 `s` / cos i. Where `cos² i`
/// is below this times `s`, the sign of `k` (whether the ray leaves or reflects totally) is
/// rounding's choice.
const EXIT_UNRESOLVED: f64 = 1e-5;

/// A passage case's incidence cosine at entry.
fn cos_in(c: &[f64; 16]) -> f64 {
    -get(c, 4)
        .normalize()
        .dot((get(c, 0) - get(c, 8)).normalize())
}

/// How much coarser than a unit-scale lens f32 resolves this one: (|centre| + r) / r.
fn coarseness(c: &[f64; 16]) -> f64 {
    (get(c, 8).length() + c[11]) / c[11]
}

/// Whether which way a passage case's ray leaves is rounding's choice (see [`EXIT_UNRESOLVED`]).
fn exit_unresolved(c: &[f64; 16]) -> bool {
    cos_in(c).powi(2) < EXIT_UNRESOLVED * coarseness(c)
}

#[test]
fn through_lens_is_the_rust_passage_grazing_entries_included() {
    let mut rng = Rng(4);
    let mut grazing = 0;
    let mut runs = Vec::new();
    for ior in [1.333, 1.491, 1.7] {
        let cases: Vec<Case> = (0..CASES / 3 + 1)
            .map(|_| {
                let mut case = [0.0; 16];
                let lens = random_lens(&mut rng, &mut case);
                let normal = rng.unit();
                let cos = rng.cosine();
                grazing += (cos < 1e-3) as usize;
                put(&mut case, 0, lens.center + normal * lens.radius);
                put(&mut case, 4, at_angle(&mut rng, -normal, cos));
                case
            })
            .collect();
        let outs: Vec<Out> = Kernel::new(KERNEL, "passage_kernel").run(&globals(ior), &cases);
        runs.push((ior, cases, outs));
    }
    assert!(grazing > CASES / 4, "{grazing} grazing entries");
    // Where the exit is rounding's choice, whatever the GPU chose leaves from the wall, finite,
    // and carries no more than the light that the entry does not reflect.
    let mut unresolved = 0;
    for (ior, cases, outs) in &runs {
        for (case, o) in cases.iter().zip(outs) {
            let c = case.map(f64::from);
            if !exit_unresolved(&c) {
                continue;
            }
            unresolved += 1;
            let at = |k: usize| DVec3::new(o[k] as f64, o[k + 1] as f64, o[k + 2] as f64);
            let lens = lens_of(&c);
            let wall = (at(0) - lens.center).length() / lens.radius;
            assert!(
                o.iter().all(|v| v.is_finite()),
                "n = {ior}: {o:?} for {case:?}"
            );
            assert!(
                (wall - 1.0).abs() < 1e-3,
                "n = {ior}: leaves at {wall} radii for {case:?}"
            );
            let entering = 1.0 - optics::fresnel(cos_in(&c), 1.0, *ior);
            assert!(
                (o[7] + o[11] + o[23]) as f64 <= entering + 1e-5,
                "n = {ior}: {} + {} + {} leaves of the {entering} that entered, for {case:?}",
                o[7],
                o[11],
                o[23]
            );
        }
    }
    assert!(unresolved > CASES / 4, "{unresolved} unresolved exits");
    for (ior, cases, outs) in &runs {
        compare(
            &format!("through_lens, n = {ior}"),
            cases,
            outs,
            |o| {
                let mut v: Vec<Value> = o[..15].iter().map(|&x| Value::Num(x as f64)).collect();
                v.push(Value::Flag(o[15] == 1.0));
                v.extend(o[16..19].iter().map(|&x| Value::Num(x as f64)));
                v.extend(o[20..27].iter().map(|&x| Value::Num(x as f64)));
                v
            },
            |c| {
                let lens = lens_of(c);
                let (p, dir) = (get(c, 0), get(c, 4).normalize());
                let out = optics::through_lens(lens.center, p, dir, *ior, true);
                let mut v = Vec::new();
                v.extend(nums(out.origin));
                v.push(Value::Num(out.reflected));
                v.extend(nums(out.dir));
                v.push(Value::Num(out.transmitted));
                v.extend(nums(out.reflected_dir));
                v.push(Value::Num(out.internal));
                v.extend(nums(out.internal_origin));
                v.push(Value::Flag(out.escaped));
                v.extend(nums(out.internal_dir));
                v.extend(nums(out.multiple_dir));
                v.push(Value::Num(out.multiple));
                v.extend(nums(out.multiple_origin));
                if exit_unresolved(c) {
                    // Which way the ray leaves is rounding's choice: only the reflection at entry
                    // is determined (what leaves is checked below).
                    for k in [
                        0, 1, 2, 4, 5, 6, 7, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23,
                        24, 25,
                    ] {
                        v[k] = Value::Free;
                    }
                }
                v
            },
            |c| {
                let scale = 4e-6 * (get(c, 8).length() + c[11]).max(1.0);
                // What leaves carries the error of √k at the exit (see EXIT_UNRESOLVED): the
                // directions as it is, the Fresnel fractions about five times it; the light
                // reflected inside meets its exit after one more reflection and chord, each
                // adding its rounding to k.
                let exit = 2e-7 * coarseness(c) / cos_in(c);
                let mut floor = vec![scale; 26];
                for k in [4, 5, 6] {
                    floor[k] = 4e-6 + 5.0 * exit;
                }
                for k in [16, 17, 18] {
                    floor[k] = 4e-6 + 10.0 * exit;
                }
                for k in [7, 11] {
                    floor[k] = 4e-6 + 20.0 * exit;
                }
                // The twice-reflected light: one more reflection and chord again.
                for k in [19, 20, 21] {
                    floor[k] = 4e-6 + 15.0 * exit;
                }
                floor[22] = 4e-6 + 30.0 * exit;
                for k in [23, 24, 25] {
                    floor[k] = scale + 15.0 * exit;
                }
                floor
            },
        );
    }
}

#[test]
fn through_facet_lens_is_the_rust_passage() {
    let mut rng = Rng(7);
    for model in placement::FacetLens::ALL {
        let d = model.diameter;
        let g = GlobalsRaw {
            ior: model.ior as f32,
            facet_r1: (model.r1 / d) as f32,
            facet_r2: (model.r2 / d) as f32,
            facet_thickness: (model.thickness / d) as f32,
            cone_ior: model.cone_ior as f32,
            facet_depth: (model.rhabdom_depth() / d) as f32,
            ..Default::default()
        };
        let cases: Vec<Case> = (0..CASES / 2)
            .map(|_| {
                let mut case = [0.0; 16];
                let lens = random_lens(&mut rng, &mut case);
                // A facet out to 0.6 spacings (a third of them past Drosophila's outer radius,
                // where FACET_COVER flattens the surface); an entry point on the outer surface
                // within it, from a direction in front of the surface's normal there.
                let reach = lens.spacing * rng.range(0.45, 0.8);
                case[3] = reach as f32;
                let lens = lens_of(&case.map(f64::from));
                let caps = optics::FacetCaps::of(&lens, &model, reach);
                let (t1, t2) = placement::facet_frame(lens.axis);
                let (a, r) = (
                    rng.range(0.0, std::f64::consts::TAU),
                    reach * rng.next().sqrt(),
                );
                let lateral = (t1 * a.cos() + t2 * a.sin()) * r.min(0.99 * caps.outer_radius);
                let h = (caps.outer_radius.powi(2) - lateral.length_squared()).sqrt();
                let normal = (lateral + lens.axis * h) / caps.outer_radius;
                put(&mut case, 0, caps.outer_center + normal * caps.outer_radius);
                let cos = rng.range(0.2, 1.0);
                put(&mut case, 4, at_angle(&mut rng, -normal, cos));
                case
            })
            .collect();
        let outs: Vec<Out> = Kernel::new(KERNEL, "facet_passage_kernel").run(&g, &cases);
        compare(
            &format!("through_facet_lens, {}", model.name),
            &cases,
            &outs,
            |o| {
                let mut v: Vec<Value> = o[..15].iter().map(|&x| Value::Num(x as f64)).collect();
                v.extend(o[16..19].iter().map(|&x| Value::Num(x as f64)));
                v
            },
            |c| {
                let lens = lens_of(c);
                let caps = optics::FacetCaps::of(&lens, &model, c[3]);
                let (p, dir) = (get(c, 0), get(c, 4).normalize());
                let out = optics::through_facet_lens(&caps, &caps, p, dir, true);
                let mut v = Vec::new();
                v.extend(nums(out.origin));
                v.push(Value::Num(out.reflected));
                v.extend(nums(out.dir));
                v.push(Value::Num(out.transmitted));
                v.extend(nums(out.reflected_dir));
                v.push(Value::Num(out.internal));
                v.extend(nums(out.internal_origin));
                v.extend(nums(out.internal_dir));
                v
            },
            |c| vec![4e-6 * (get(c, 8).length() + c[15]).max(1.0) / c[15].min(1.0); 18],
        );
    }
}

#[test]
fn the_pigment_plane_floor_and_rhabdom_are_the_rust_ones() {
    let mut rng = Rng(5);
    let optics_model = Optics::DEFAULT;
    let (depth, rhabdom) = (optics_model.depth_in_radii(), optics_model.rhabdom);
    // The fly's tips lie within 0.3 spacings of the axis: points are drawn nearer for it.
    for (pattern, reach) in [(RhabdomPattern::Disk, 1.0), (RhabdomPattern::Fly, 0.3)] {
        let cases: Vec<Case> = (0..CASES)
            .map(|_| {
                let mut case = [0.0; 16];
                let lens = random_lens(&mut rng, &mut case);
                let foot = optics::pigment_foot(&lens, depth);
                // Points from just below the layer to a few radii above the lens, up to `reach`
                // spacings off the axis, so that some sit on the rhabdom; rays in every direction.
                let lateral =
                    lens.axis.cross(rng.unit()).normalize() * rng.range(0.0, reach) * lens.spacing;
                let up = lens.axis * rng.range(-1.5, 5.0) * lens.radius;
                let origin = foot + lateral + up;
                put(&mut case, 0, origin);
                put(&mut case, 4, rng.unit());
                case[3] = if rng.next() < 0.5 { 1.0 } else { -1.0 };
                case
            })
            .collect();
        let constants = [("RHABDOM_PATTERN", pattern.code() as f64)];
        let outs: Vec<Out> = Kernel::with_constants(KERNEL, "pigment_kernel", &constants)
            .run(&globals(Optics::DEFAULT.ior), &cases);
        let on = outs.iter().filter(|o| o[3] == 1.0).count();
        let floors = outs.iter().filter(|o| o[5] < 1e38).count();
        // The layer is met from behind too (a camera behind an open eye).
        let from_behind = cases
            .iter()
            .zip(&outs)
            .filter(|(c, o)| {
                o[5] < 1e38 && {
                    let c = c.map(f64::from);
                    get(&c, 4).dot(lens_of(&c).axis) > 0.0
                }
            })
            .count();
        assert!(
            on > CASES / 20 && floors > CASES / 20 && from_behind > CASES / 50,
            "{on} on rhabdoms, {floors} on floors, {from_behind} of them from behind"
        );
        compare(
            &format!(
                "pigment_foot, on_rhabdom ({}), plane_t, floor_t, layer_t",
                pattern.name()
            ),
            &cases,
            &outs,
            |o| {
                let mut v: Vec<Value> = o[..3].iter().map(|&x| Value::Num(x as f64)).collect();
                v.push(Value::Flag(o[3] == 1.0));
                v.push(num_or_none(o[4]));
                v.push(num_or_none(o[5]));
                v.push(num_or_none(o[6]));
                v
            },
            |c| {
                let (origin, dir, lens) = (get(c, 0), get(c, 4).normalize(), lens_of(c));
                let lens = LensFrame {
                    axis: lens.axis.normalize(),
                    ..lens
                };
                let mut v = nums(optics::pigment_foot(&lens, depth)).to_vec();
                v.push(Value::Flag(optics::on_rhabdom(
                    origin, &lens, depth, rhabdom, pattern,
                )));
                v.push(some_or_none(optics::plane_t(origin, dir, &lens, depth)));
                v.push(some_or_none(optics::floor_t(origin, dir, &lens, depth)));
                v.push(some_or_none(optics::layer_t(origin, dir, &lens, depth)));
                v
            },
            |c| vec![4e-6 * (get(c, 0).length() + get(c, 8).length() + c[11]).max(1.0); 7],
        );
    }
}

#[test]
fn camera_rays_and_sample_offsets_are_the_rust_ones() {
    let mut rng = Rng(6);
    for view in 0..4 {
        let (width, height) = [(640, 480), (97, 1013), (4096, 4096), (1, 1)][view];
        let from = rng.unit() * rng.range(1.0, 1e3);
        let at = rng.unit();
        // Three of the views focus, at the target and nearer or farther, NA 0.01 to 0.9.
        let thin_lens = (view > 0).then(|| {
            ThinLens::from_na(
                from.distance(at) * rng.range(0.3, 3.0),
                rng.range(0.01, 0.9),
            )
        });
        let camera = Camera {
            from,
            at,
            up: rng.unit(),
            fov: rng.range(1.0, 120.0),
            thin_lens,
        };
        let frame = LayoutFrame {
            origin: DVec3::ZERO,
            grid: Default::default(),
            max_radius: 1.0,
        };
        let globals = renderer::globals(
            &frame,
            &camera,
            &Optics::DEFAULT,
            &Quality::DEFAULT,
            width,
            height,
        );
        let rays = camera.pixel_rays(DVec3::ZERO, width, height);
        let cases: Vec<Case> = (0..CASES / 4)
            .map(|_| {
                let spp = 1 + (rng.next() * 256.0) as u32;
                let mut case = [0.0; 16];
                case[0] = rng.range(0.0, width as f64) as f32;
                case[1] = rng.range(0.0, height as f64) as f32;
                case[2] = (rng.next() * spp as f64) as u32 as f32;
                case[3] = spp as f32;
                case
            })
            .collect();
        let aperture = [("APERTURE", thin_lens.is_some() as u32 as f64)];
        let outs = Kernel::with_constants(KERNEL, "camera_kernel", &aperture).run(&globals, &cases);
        let scale = from.length();
        compare(
            &format!("camera_ray {width}x{height}, sample_offset, aperture_offset, camera_sample"),
            &cases,
            &outs,
            |o| {
                o[..3]
                    .iter()
                    .chain(&o[4..8])
                    .chain(&o[8..11])
                    .chain(&o[12..15])
                    .map(|&x| Value::Num(x as f64))
                    .collect()
            },
            |c| {
                let mut v = nums(rays.dir(c[0], c[1])).to_vec();
                // Sample numbers are integers: the moved copies round back to them.
                let (i, spp) = (c[2].round() as u32, c[3].round() as u32);
                let (x, y) = renderer::sample_offset(i, spp);
                let (u, w) = renderer::aperture_offset(i);
                v.extend([x, y, u, w].map(Value::Num));
                // The sample through the pixel position the case names (the Rust call takes
                // the pixel's corner and adds the offset itself).
                let (origin, dir) = rays.sample_at(c[0], c[1], i);
                v.extend(nums(origin));
                v.extend(nums(dir));
                v
            },
            // The origin is the camera's position, up to `scale` from the layout origin.
            move |_| [vec![2e-6; 7], vec![2e-6 * scale.max(1.0); 3], vec![2e-6; 3]].concat(),
        );
    }
}

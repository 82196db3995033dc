//! The shader's own optics (`common.wgsl`), run in a compute kernel on the GPU adapter and checked
//! against hand-computed answers: Snell's law through a sphere, Fresnel reflectance, the onset of
//! total internal reflection at asin(1/n), and entries at grazing and tangent incidence.
//! (`optics_differential.rs` holds every WGSL function to its Rust twin on random inputs.)

mod kernel;

use glam::Vec3;
use kernel::Kernel;
use renderer::raw::GlobalsRaw;

const IOR: f32 = 1.491;

const KERNEL: &str = r#"
struct Case {
    // kind 0: a passage through the lens (center, radius) entered at `p` along `dir`;
    // kind 1: fresnel(cos_i = p.x, n1 = p.y, n2 = p.z).
    p: vec3<f32>,
    kind: u32,
    dir: vec3<f32>,
    radius: f32,
    center: vec3<f32>,
    pad: f32,
}
struct Out {
    origin: vec3<f32>,
    reflected: f32,
    dir: vec3<f32>,
    transmitted: f32,
    escaped: u32,
    value: f32,
    pad0: f32,
    pad1: f32,
}
@group(0) @binding(1) var<storage, read> cases: array<Case>;
@group(0) @binding(2) var<storage, read_write> outs: array<Out>;

@compute @workgroup_size(64)
fn run(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&cases)) {
        return;
    }
    let c = cases[id.x];
    var o: Out;
    if (c.kind == 0u) {
        let passage = through_lens(Lens(c.center, c.radius, vec3<f32>(0.0, 0.0, 1.0), 2.0 * c.radius), c.p, c.dir);
        o.origin = passage.origin;
        o.dir = passage.dir;
        o.reflected = passage.reflected;
        o.transmitted = passage.transmitted;
        o.escaped = u32(passage.escaped);
    } else {
        o.value = fresnel(c.p.x, c.p.y, c.p.z);
    }
    outs[id.x] = o;
}
"#;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct Case {
    p: [f32; 3],
    kind: u32,
    dir: [f32; 3],
    radius: f32,
    center: [f32; 3],
    pad: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct Out {
    origin: [f32; 3],
    reflected: f32,
    dir: [f32; 3],
    transmitted: f32,
    escaped: u32,
    value: f32,
    pad: [f32; 2],
}

/// Runs the cases through the shader's optics with n = 1.491 and Fresnel on (the `FRESNEL`
/// override's default).
fn run(cases: &[Case]) -> Vec<Out> {
    let globals = GlobalsRaw {
        ior: IOR,
        ..Default::default()
    };
    Kernel::new(KERNEL, "run").run(&globals, cases)
}

/// Unpolarised reflectance from air into index `n` at incidence `i` (Fresnel's equations, in f64).
fn fresnel_reference(i: f32, n: f32) -> f32 {
    let (i, n) = (i as f64, n as f64);
    let t = (i.sin() / n).asin();
    let rs = (i.cos() - n * t.cos()) / (i.cos() + n * t.cos());
    let rp = (t.cos() - n * i.cos()) / (t.cos() + n * i.cos());
    (0.5 * (rs * rs + rp * rp)) as f32
}

/// A ray along -z entering the unit sphere at the origin with impact parameter `b` (in x).
fn passage_case(b: f32) -> Case {
    let z = (1.0 - b * b).max(0.0).sqrt();
    Case {
        p: [b, 0.0, z],
        kind: 0,
        dir: [0.0, 0.0, -1.0],
        radius: 1.0,
        ..Default::default()
    }
}

fn fresnel_case(cos_i: f32, n1: f32, n2: f32) -> Case {
    Case {
        p: [cos_i, n1, n2],
        kind: 1,
        ..Default::default()
    }
}

#[test]
fn deviation_through_a_sphere_follows_snell() {
    // A ray at impact parameter b enters at sin(i) = b, refracts to sin(t) = b / n, and leaves
    // deviated by 2 (i - t) toward the axis, at the mirror point of its entry across the chord.
    for b in [0.0f32, 0.1, 0.3, 0.5, 0.7, 0.9] {
        let out = run(&[passage_case(b)])[0];
        let (i, t) = (b.asin(), (b / IOR).asin());
        let deviation = 2.0 * (i - t);
        let expected = Vec3::new(-deviation.sin(), 0.0, -deviation.cos());
        let dir = Vec3::from(out.dir);
        assert_eq!(out.escaped, 1, "b = {b}");
        assert!(
            dir.distance(expected) < 1e-4,
            "b = {b}: exit direction {dir}, Snell says {expected}"
        );
        assert!(
            (Vec3::from(out.origin).length() - 1.0).abs() < 1e-5,
            "b = {b}: leaves from the wall"
        );
    }
}

#[test]
fn fresnel_at_normal_incidence_is_the_textbook_value() {
    let out = run(&[fresnel_case(1.0, 1.0, IOR), fresnel_case(1.0, IOR, 1.0)]);
    let expected = ((IOR - 1.0) / (IOR + 1.0)).powi(2);
    for o in out {
        assert!(
            (o.value - expected).abs() < 1e-6,
            "{} vs ((n-1)/(n+1))^2 = {expected}",
            o.value
        );
    }
    // And the passage of a ray along the axis loses exactly that at each wall.
    let axial = run(&[passage_case(0.0)])[0];
    assert!((axial.reflected - expected).abs() < 1e-6);
    assert!((axial.transmitted - (1.0 - expected).powi(2)).abs() < 1e-5);
}

#[test]
fn total_internal_reflection_starts_at_the_critical_angle() {
    let critical = (1.0 / IOR).asin();
    let below = critical - 1e-3;
    let above = critical + 1e-3;
    let out = run(&[
        fresnel_case(below.cos(), IOR, 1.0),
        fresnel_case(above.cos(), IOR, 1.0),
        fresnel_case(below.cos(), 1.0, IOR),
    ]);
    assert!(
        out[0].value < 1.0,
        "just below asin(1/n) some light leaves: {}",
        out[0].value
    );
    assert_eq!(out[1].value, 1.0, "just above asin(1/n) all of it reflects");
    assert!(
        out[2].value < 0.2,
        "from air there is no critical angle: {}",
        out[2].value
    );
}

#[test]
fn grazing_and_tangent_entries_stay_finite_and_leave_through_the_wall() {
    for b in [0.99f32, 0.9999, 0.999_999, 1.0] {
        let out = run(&[passage_case(b)])[0];
        let (origin, dir) = (Vec3::from(out.origin), Vec3::from(out.dir));
        assert!(
            origin.is_finite()
                && dir.is_finite()
                && out.reflected.is_finite()
                && out.transmitted.is_finite(),
            "b = {b}: {out:?}"
        );
        assert!(
            (origin.length() - 1.0).abs() < 1e-3,
            "b = {b}: the ray leaves from the sphere's wall, not through it: {origin}"
        );
        assert!(
            dir.dot(origin.normalize()) >= -1e-4,
            "b = {b}: it leaves outward: {dir}"
        );
        let expected = fresnel_reference(b.asin(), IOR);
        assert!(
            (out.reflected - expected).abs() < 2e-3,
            "b = {b}: reflects {} where Fresnel's equations give {expected}",
            out.reflected
        );
    }
}

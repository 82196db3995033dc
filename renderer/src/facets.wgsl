// The hashed method's first pass (after common.wgsl): the camera ray's first lens at every pixel
// centre, found by the rasteriser instead of a walk through the hash. Each lens draws two quads:
// one facing the camera that holds its sphere's outline, and the disk of pigment layer around its
// axis (FLOOR_REACH spacings). Each fragment tests its own pixel's ray against that one sphere or
// disk and writes the exact depth of the hit, so the depth test keeps the nearest: a sphere before
// the layer behind it, and the near side's layer before a closed eye's far side.

@group(0) @binding(1) var<storage, read> lenses: array<Lens>;
// Per pixel: the sphere tests its fragments made (bits 0-15) and the disk tests (bits 16-31).
@group(0) @binding(2) var<storage, read_write> facet_tests: array<atomic<u32>>;

struct FacetVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) lens: u32,
    // 0: the sphere; 1: its disk of pigment layer.
    @location(1) @interpolate(flat) part: u32,
}

// How much larger than the sphere's outline its quad is drawn, for rounding.
const OUTLINE_MARGIN: f32 = 1.01;

// Six vertices of the sphere's quad, then six of its disk's, per lens (one instance each).
@vertex
fn vs_facet(@builtin(vertex_index) vertex: u32, @builtin(instance_index) id: u32) -> FacetVertex {
    let lens = lenses[id];
    // Two triangles over the corners (0, 1, 2) and (2, 1, 3) of a square.
    let k = vertex % 6u;
    let q = select(k, select(select(3u, 1u, k == 4u), 2u, k == 3u), k >= 3u);
    let corner = vec2<f32>(f32(q & 1u), f32(q >> 1u)) * 2.0 - 1.0;
    let part = vertex / 6u;
    var centre = lens.center;
    var normal = lens.center - globals.eye;
    // The section through the centre of the cone tangent to the sphere from the eye; nothing
    // when the eye is inside the sphere (no ray enters it from outside).
    let d2 = dot(normal, normal);
    let r2 = lens.radius * lens.radius;
    var half = select(0.0, OUTLINE_MARGIN * lens.radius * sqrt(d2 / (d2 - r2)), d2 > r2);
    if (part == 1u) {
        centre = pigment_foot(lens);
        normal = lens.axis;
        half = FLOOR_REACH * lens.spacing;
    }
    let n = normalize(normal);
    let u = normalize(cross(n, select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.7)));
    let v = cross(n, u);
    var out: FacetVertex;
    out.clip = project(centre + (u * corner.x + v * corner.y) * half);
    out.lens = id;
    out.part = part;
    return out;
}

struct Facet {
    // The lens, with FLOOR_FACET set when the ray met its pigment disk rather than its sphere.
    @location(0) facet: u32,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs_facet(in: FacetVertex) -> Facet {
    let pixel = vec2<u32>(in.clip.xy);
    atomicAdd(&facet_tests[pixel.x + pixel.y * u32(globals.width)], select(1u, 1u << DISK_TESTS_SHIFT, in.part == 1u));
    let dir = camera_ray(in.clip.xy);
    let lens = lenses[in.lens];
    let t = select(sphere_hit(globals.eye, dir, lens, 0.0).x, floor_t(globals.eye, dir, lens), in.part == 1u);
    if (t == INFINITY) {
        discard;
    }
    let at = project(globals.eye + dir * t);
    return Facet(in.lens | select(0u, FLOOR_FACET, in.part == 1u), at.z / at.w);
}

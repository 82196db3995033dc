// The hashed method's first pass (after common.wgsl): the camera ray's first lens at every pixel
// centre, found by the rasteriser instead of a walk through the hash. Each lens draws two
// triangles: one facing the camera that holds its sphere's outline (or its facet lens's prism),
// and, in a second draw after every lens's first, the disk of pigment layer around its axis
// (FLOOR_REACH spacings). Each fragment tests its own pixel's ray against that one sphere or disk;
// a sphere's writes the exact depth of the hit, and a disk's triangle lies in the disk's plane, so
// the depth test keeps the nearest: a sphere before the layer behind it, and the near side's layer
// before a closed eye's far side.

@group(0) @binding(1) var<storage, read> lenses: array<Lens>;
// Per pixel: the sphere tests its fragments made (the disks count theirs in a target, `fs_disk`).
@group(0) @binding(2) var<storage, read_write> facet_tests: array<atomic<u32>>;

struct FacetVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) lens: u32,
    // The layer drawn: that sample's ray through each pixel (layer 0 the pixel centre's).
    @location(1) @interpolate(flat) layer: u32,
}

// Layer `layer` holds the first lens of each pixel's sample `layer`, so the pixel centre the
// rasteriser tests stands for the sample's position: this far from it, in pixels.
fn layer_shift(layer: u32) -> vec2<f32> {
    return sample_offset(layer, globals.spp) - 0.5;
}

// `clip` moved so that a point seen at a sample's position is rasterised at its pixel's centre.
fn shifted(clip: vec4<f32>, layer: u32) -> vec4<f32> {
    let s = layer_shift(layer) * vec2<f32>(-2.0 / globals.width, 2.0 / globals.height);
    return vec4<f32>(clip.xy + s * clip.w, clip.zw);
}

// How much larger than the sphere's outline its triangle is drawn, for rounding.
const OUTLINE_MARGIN: f32 = 1.01;

// Corner `vertex % 3` of the equilateral triangle around the unit circle: one triangle a disk
// rather than a square's two (on llvmpipe a layer of 20,000 lenses at 512 x 512 took 27 ms
// against 37-40 ms, though the triangles cover more pixels).
fn disk_corner(vertex: u32) -> vec2<f32> {
    let k = vertex % 3u;
    return select(select(vec2<f32>(1.7320508, -1.0), vec2<f32>(-1.7320508, -1.0), k == 1u), vec2<f32>(0.0, 2.0), k == 0u);
}

// Clip position of `corner` about `centre` at scale `half`, facing `normal`.
fn facing_clip(centre: vec3<f32>, normal: vec3<f32>, half: f32, corner: vec2<f32>) -> vec4<f32> {
    let n = normalize(normal);
    let u = normalize(cross(n, select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.7)));
    let v = cross(n, u);
    return project(centre + (u * corner.x + v * corner.y) * half);
}

// The disk of pigment layer around the axis of `lens` (FLOOR_REACH spacings).
fn disk_clip(lens: Lens, corner: vec2<f32>) -> vec4<f32> {
    return facing_clip(pigment_foot(lens), lens.axis, FLOOR_REACH * lens.spacing, corner);
}

// Three vertices of the triangle around a lens's sphere, lens after lens (a draw of all of them a
// layer; the instance is the layer).
@vertex
fn vs_facet(@builtin(vertex_index) index: u32, @builtin(instance_index) layer: u32) -> FacetVertex {
    let id = index / 3u;
    let lens = lenses[id];
    var out: FacetVertex;
    out.lens = id;
    out.layer = layer;
    // The section through the centre of the cone tangent to the sphere from the eye; nothing
    // when the eye is inside the sphere (no ray enters it from outside).
    let normal = lens.center - globals.eye;
    let d2 = dot(normal, normal);
    let r2 = lens.radius * lens.radius;
    let half = select(0.0, OUTLINE_MARGIN * lens.radius * sqrt(d2 / (d2 - r2)), d2 > r2);
    out.clip = shifted(facing_clip(lens.center, normal, half, disk_corner(index)), layer);
    return out;
}

// Three vertices of the triangle around a lens's pigment disk, lens after lens, drawn after every
// sphere or prism (`fs_disk`).
@vertex
fn vs_disk(@builtin(vertex_index) index: u32, @builtin(instance_index) layer: u32) -> FacetVertex {
    let id = index / 3u;
    var out: FacetVertex;
    out.lens = id;
    out.layer = layer;
    out.clip = shifted(disk_clip(lenses[id], disk_corner(index)), layer);
    return out;
}

struct Facet {
    @location(0) facet: u32,
    @builtin(frag_depth) depth: f32,
}

// The nearest hit of the pixel's ray: a sphere, or with FACET_LENS a facet lens's outer surface
// within its facet.
@fragment
fn fs_facet(in: FacetVertex) -> Facet {
    let pixel = vec2<u32>(in.clip.xy);
    atomicAdd(&facet_tests[pixel.x + pixel.y * u32(globals.width)], 1u);
    let dir = camera_ray(in.clip.xy + layer_shift(in.layer));
    let lens = lenses[in.lens];
    var t = sphere_hit(globals.eye, dir, lens, 0.0).x;
    if (FACET_LENS) {
        t = facet_entry(globals.eye, dir, lens, in.lens, 0.0);
    }
    if (t == INFINITY) {
        discard;
    }
    let at = project(globals.eye + dir * t);
    return Facet(in.lens, at.z / at.w);
}

struct Disk {
    // The lens, with FLOOR_FACET set: the ray met its pigment disk.
    @location(0) facet: u32,
    // 1, added up by the target's blending: the pixel's disk tests.
    @location(1) test: f32,
}

// A pixel's ray on a lens's pigment disk: the triangle lies in the disk's plane, so the
// rasteriser's depth is the hit's, and with no depth written and nothing stored the depth test
// runs before the shader, which then runs only where no sphere, prism or nearer disk was drawn.
// (Tested after the shader, as a sphere's must be, the disks, their triangles two spacings across
// against a sphere's one, took most of the pass: `high`'s 16 layers of 20,000 lenses at 512²
// measured 439-454 ms against 250-339 ms now, alternating.)
@fragment
fn fs_disk(in: FacetVertex) -> Disk {
    let dir = camera_ray(in.clip.xy + layer_shift(in.layer));
    if (floor_t(globals.eye, dir, lenses[in.lens]) == INFINITY) {
        discard;
    }
    return Disk(in.lens | FLOOR_FACET, 1.0);
}

// With facet lenses: the prism over the lens's facet that holds its outer surface: the facet
// polygon at the apex, the same polygon one sag deeper and the sides between, 4 K - 4 triangles
// for a polygon of K vertices. The draw gives every lens the layout's largest K; a smaller polygon
// leaves the rest of its triangles degenerate.
@vertex
fn vs_facet_lens(@builtin(vertex_index) vertex: u32, @builtin(instance_index) id: u32) -> FacetVertex {
    let lens = lenses[id];
    var out: FacetVertex;
    out.lens = id;
    out.layer = 0u;
    let range = facet_ranges[id];
    let n = range.count;
    let tri = vertex / 3u;
    let corner = vertex % 3u;
    if (n < 3u || tri >= 4u * n - 4u) {
        out.clip = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        return out;
    }
    // This corner's polygon vertex, and whether it is on the deep copy.
    let fan = n - 2u;
    var k = 0u;
    var deep = false;
    if (tri < 2u * fan) {
        let j = tri % fan;
        deep = tri >= fan;
        if (corner == 1u) {
            k = j + 1u;
        } else if (corner == 2u) {
            k = j + 2u;
        }
    } else {
        // Side s, between vertices s and s + 1: (top s, deep s, deep s+1), (top s, deep s+1, top s+1).
        let side = tri - 2u * fan;
        let s0 = side / 2u;
        let s1 = select(s0 + 1u, 0u, s0 + 1u == n);
        let odd = side % 2u == 1u;
        k = select(select(select(s0, s1, odd), s1, corner == 2u), s0, corner == 0u);
        deep = corner == 1u || (corner == 2u && !odd);
    }
    let h = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(lens.axis.x) > 0.7);
    let t1 = normalize(cross(lens.axis, h));
    let t2 = cross(lens.axis, t1);
    // The outer surface sinks below the apex by its sag at the farthest vertex.
    let r1 = facet_caps(lens, range.reach).outer.radius;
    let sag = r1 - sqrt(max(r1 * r1 - range.reach * range.reach, 0.0));
    let v = facet_vertices[range.start + k] * OUTLINE_MARGIN;
    out.clip = project(lens.center + t1 * v.x + t2 * v.y - lens.axis * select(-0.01, OUTLINE_MARGIN, deep) * sag);
    return out;
}

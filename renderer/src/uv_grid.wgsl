// The published baseline (after common.wgsl): sphere centres on a regular grid in UV space, mapped
// onto the surface through each triangle's U and V axes; the sphere a ray hits is estimated by
// intersecting the ray with copies of the tangent plane translated along the normal at regular
// steps, and looking up the UV cell under each intersection. UV seams and stretch therefore break
// the lens pattern, which is what this method is kept for: to compare against.

struct UvGrid {
    // Grid cells along u and v.
    cells: vec2<f32>,
    // Sphere radius (half the grid spacing) and that spacing, in world units.
    radius: f32,
    spacing: f32,
    // Planes stepped through, from +radius down to -radius along the normal.
    steps: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(1) var<uniform> uv_grid: UvGrid;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) surface: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    // The triangle's dP/du and dP/dv (the same at its three corners).
    @location(3) @interpolate(flat) tangent_u: vec3<f32>,
    @location(4) @interpolate(flat) tangent_v: vec3<f32>,
}

@vertex
fn vs_main(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tangent_u: vec3<f32>,
    @location(4) tangent_v: vec3<f32>,
) -> VertexOut {
    var out: VertexOut;
    out.clip = project(position + normal * uv_grid.radius);
    out.surface = position;
    out.normal = normal;
    out.uv = uv;
    out.tangent_u = tangent_u;
    out.tangent_v = tangent_v;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> FragmentOut {
    let dir = camera_ray(in.clip.xy);
    let n = normalize(in.normal);
    let tu = in.tangent_u;
    let tv = in.tangent_v;
    // Inverse of the triangle's UV-to-tangent-plane map, through its Gram matrix.
    let g = mat2x2<f32>(dot(tu, tu), dot(tu, tv), dot(tu, tv), dot(tv, tv));
    let det = determinant(g);
    var color = globals.pigment;
    var steps_taken = 0u;
    var sphere = NO_LENS;
    if (abs(det) > 0.0 && abs(dot(dir, n)) > 1e-6) {
        let r = uv_grid.radius;
        for (var k = 0u; k < uv_grid.steps; k = k + 1u) {
            steps_taken = k + 1u;
            let h = r - 2.0 * r * f32(k) / f32(max(uv_grid.steps - 1u, 1u));
            let t = dot(in.surface + n * h - globals.eye, n) / dot(dir, n);
            let q = globals.eye + dir * t;
            let w = q - in.surface - n * h;
            let rhs = vec2<f32>(dot(tu, w), dot(tv, w));
            let duv = vec2<f32>(g[1][1] * rhs.x - g[1][0] * rhs.y, g[0][0] * rhs.y - g[0][1] * rhs.x) / det;
            let uv = in.uv + duv;
            let cell = floor(uv * uv_grid.cells);
            let cell_uv = (cell + 0.5) / uv_grid.cells;
            let centre = in.surface + tu * (cell_uv.x - in.uv.x) + tv * (cell_uv.y - in.uv.y);
            if (distance(q, centre) > r) {
                continue;
            }
            // The estimated sphere: the exact entry point on it.
            let oc = globals.eye - centre;
            let b = dot(oc, dir);
            let disc = b * b - (dot(oc, oc) - r * r);
            if (disc < 0.0) {
                continue;
            }
            // The sphere's id is its cell, wrapped into the grid: a periodic seam's two sides name
            // the same sphere.
            let n_cells = vec2<i32>(uv_grid.cells);
            let wrapped = ((vec2<i32>(cell) % n_cells) + n_cells) % n_cells;
            sphere = u32(wrapped.x) + u32(wrapped.y) * u32(n_cells.x);
            let lens = Lens(centre, r, n, uv_grid.spacing);
            let passage = through_lens(lens, globals.eye + dir * (-b - sqrt(disc)), dir);
            color = passage.reflected * environment(passage.reflected_dir);
            if (passage.escaped) {
                color = color + passage.transmitted * pigment_at(passage.origin, passage.dir, lens, vec4<f32>(0.0));
            }
            break;
        }
    }
    // The info target records the grid sphere (not a layout lens) and the steps taken.
    return FragmentOut(vec4<f32>(color, 1.0), vec4<u32>(sphere, steps_taken, 0u, 0u));
}

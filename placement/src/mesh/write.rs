//! Writing meshes as OBJ and GLB (for the asset generator and tests).

use super::Mesh;
use std::fmt::Write as _;
use std::path::Path;

impl Mesh {
    /// The mesh as OBJ text: one `o` per part (parts must not overlap), `vt` when it has UVs.
    pub fn to_obj(&self) -> String {
        let mut s = String::from("# compound-eye procedural mesh\n");
        for p in &self.positions {
            let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
        }
        if let Some(uvs) = &self.uvs {
            for t in uvs {
                let _ = writeln!(s, "vt {} {}", t[0], t[1]);
            }
        }
        let parts = if self.parts.is_empty() {
            vec![super::Part {
                name: "mesh".into(),
                faces: 0..self.indices.len(),
            }]
        } else {
            self.parts.clone()
        };
        for part in &parts {
            let _ = writeln!(s, "o {}", part.name);
            for t in &self.indices[part.faces.clone()] {
                let [a, b, c] = t.map(|i| i + 1);
                if self.uvs.is_some() {
                    let _ = writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}");
                } else {
                    let _ = writeln!(s, "f {a} {b} {c}");
                }
            }
        }
        s
    }

    /// The mesh as a binary glTF: one node and mesh per part, named after it.
    pub fn to_glb(&self) -> Vec<u8> {
        let mut bin: Vec<u8> = Vec::new();
        let mut views = Vec::new();
        let mut accessors = Vec::new();
        let mut meshes = Vec::new();
        let mut nodes = Vec::new();
        let mut push_view = |bin: &mut Vec<u8>, data: &[u8], target: u32| {
            while bin.len() % 4 != 0 {
                bin.push(0);
            }
            views.push(serde_json::json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": data.len(), "target": target}));
            bin.extend_from_slice(data);
            views.len() - 1
        };
        let names: Vec<String> = self.part_names().into_iter().map(String::from).collect();
        let names = if names.is_empty() {
            vec![String::new()]
        } else {
            names
        };
        for name in &names {
            let part = if name.is_empty() {
                self.clone()
            } else {
                self.select(name).expect("a part of this mesh")
            };
            let positions: Vec<[f32; 3]> = part
                .positions
                .iter()
                .map(|p| p.as_vec3().to_array())
                .collect();
            let (lo, hi) = positions
                .iter()
                .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
                    (
                        std::array::from_fn(|k| lo[k].min(p[k])),
                        std::array::from_fn(|k| hi[k].max(p[k])),
                    )
                });
            let view = push_view(&mut bin, bytemuck::cast_slice(&positions), 34962);
            accessors.push(serde_json::json!({"bufferView": view, "componentType": 5126, "count": positions.len(), "type": "VEC3", "min": lo, "max": hi}));
            let mut attributes = serde_json::json!({"POSITION": accessors.len() - 1});
            if let Some(uvs) = &part.uvs {
                let view = push_view(&mut bin, bytemuck::cast_slice(uvs), 34962);
                accessors.push(serde_json::json!({"bufferView": view, "componentType": 5126, "count": uvs.len(), "type": "VEC2"}));
                attributes["TEXCOORD_0"] = serde_json::json!(accessors.len() - 1);
            }
            let view = push_view(&mut bin, bytemuck::cast_slice(&part.indices), 34963);
            accessors.push(serde_json::json!({"bufferView": view, "componentType": 5125, "count": 3 * part.indices.len(), "type": "SCALAR"}));
            meshes.push(serde_json::json!({"name": name, "primitives": [{"attributes": attributes, "indices": accessors.len() - 1, "mode": 4}]}));
            nodes.push(serde_json::json!({"name": name, "mesh": meshes.len() - 1}));
        }
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let json = serde_json::json!({
            "asset": {"version": "2.0", "generator": "compound-eye placement"},
            "scene": 0,
            "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
            "nodes": nodes, "meshes": meshes, "accessors": accessors, "bufferViews": views,
            "buffers": [{"byteLength": bin.len()}],
        });
        let mut json = serde_json::to_vec(&json).expect("JSON serialises");
        while json.len() % 4 != 0 {
            json.push(b' ');
        }
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }

    /// Writes OBJ or GLB by the extension of `path`, atomically.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let bytes = match path.extension().and_then(|e| e.to_str()) {
            Some("glb") => self.to_glb(),
            _ => self.to_obj().into_bytes(),
        };
        crate::layout::write_atomically(path, &bytes)
    }
}

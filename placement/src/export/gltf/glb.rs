//! The binary glTF container: one buffer (the GLB's BIN chunk), a buffer view and accessor per
//! array, and the JSON chunk around them (glTF 2.0 §4.4).

use serde_json::{json, Value};

/// `bufferView.target` for vertex attributes and for indices.
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
/// `accessor.componentType` codes.
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

/// Arrays laid into one binary buffer, each behind its own accessor.
#[derive(Default)]
pub struct Glb {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

/// What an array is for: vertex attributes and indices name their GPU target; instance
/// attributes (`EXT_mesh_gpu_instancing`) have none.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Use {
    Vertex,
    Instance,
}

impl Glb {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        // Every element here is 4-byte components; keeping views 4-aligned satisfies §3.6.2.4.
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut view =
            json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(target) = target {
            view["target"] = json!(target);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(view);
        self.views.len() - 1
    }

    /// A float vector array (`N` = 2, 3 or 4); positions carry the min and max the spec requires.
    pub fn floats<const N: usize>(&mut self, data: &[[f32; N]], usage: Use, bounds: bool) -> usize {
        let target = (usage == Use::Vertex).then_some(ARRAY_BUFFER);
        let view = self.view(bytemuck::cast_slice(data.as_flattened()), target);
        let mut accessor = json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": data.len(),
            "type": format!("VEC{N}"),
        });
        if bounds {
            let (lo, hi) = data.iter().fold(
                ([f32::INFINITY; N], [f32::NEG_INFINITY; N]),
                |(mut lo, mut hi), v| {
                    for k in 0..N {
                        lo[k] = lo[k].min(v[k]);
                        hi[k] = hi[k].max(v[k]);
                    }
                    (lo, hi)
                },
            );
            accessor["min"] = json!(lo.as_slice());
            accessor["max"] = json!(hi.as_slice());
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// Triangle indices.
    pub fn indices(&mut self, triangles: &[[u32; 3]]) -> usize {
        let view = self.view(bytemuck::cast_slice(triangles), Some(ELEMENT_ARRAY_BUFFER));
        self.accessors.push(json!({
            "bufferView": view,
            "componentType": UNSIGNED_INT,
            "count": triangles.len() * 3,
            "type": "SCALAR",
        }));
        self.accessors.len() - 1
    }

    /// The `.glb` bytes: `document` (everything but buffers, views and accessors, which this
    /// adds) as the JSON chunk, then the BIN chunk.
    pub fn finish(mut self, mut document: Value) -> Result<Vec<u8>, super::GltfError> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        document["buffers"] = json!([{"byteLength": self.bin.len()}]);
        document["bufferViews"] = Value::Array(self.views);
        document["accessors"] = Value::Array(self.accessors);
        let mut text = serde_json::to_vec(&document).expect("a JSON value serialises");
        // The JSON chunk is padded with spaces, the BIN chunk with zeros (§4.4.3).
        while text.len() % 4 != 0 {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + 8 + self.bin.len();
        if total > u32::MAX as usize {
            return Err(super::GltfError::TooLarge {
                bytes: total as u64,
            });
        }
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        Ok(out)
    }
}

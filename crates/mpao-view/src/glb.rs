//! A small glTF 2.0 binary writer over the `gltf` crate's JSON types: meshes with per-vertex
//! colours, materials, nodes and one linear TRS animation, packed into a single GLB.

use std::borrow::Cow;
use std::collections::BTreeMap;

use gltf::json::accessor::{ComponentType, GenericComponentType, Type};
use gltf::json::animation::{Channel, Interpolation, Property, Sampler, Target};
use gltf::json::buffer::{Target as BufferTarget, View};
use gltf::json::material::{AlphaMode, PbrBaseColorFactor, PbrMetallicRoughness, StrengthFactor};
use gltf::json::mesh::{Mode, Primitive, Semantic};
use gltf::json::scene::UnitQuaternion;
use gltf::json::validation::{Checked, USize64};
use gltf::json::{self, Index};
use nalgebra::{UnitQuaternion as Quaternion, Vector3};

use crate::ViewError;

/// One drawable piece of geometry: indexed triangles (or a line strip) with per-vertex
/// normals and colours, in the frame of the node that will hold it.
#[derive(Clone, Debug, Default)]
pub struct MeshData {
    /// Vertex positions (m).
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals (empty for lines).
    pub normals: Vec<[f32; 3]>,
    /// Linear RGB vertex colours in 0–1 (empty: the material's colour alone).
    pub colors: Vec<[f32; 3]>,
    /// Triangle (or line-strip) vertex indices.
    pub indices: Vec<u32>,
}

impl MeshData {
    /// Appends flat-shaded triangles (three fresh vertices each, normal from the winding), each
    /// with one colour.
    pub fn push_triangle(&mut self, vertices: [Vector3<f64>; 3], color: [f64; 3]) {
        let n = (vertices[1] - vertices[0]).cross(&(vertices[2] - vertices[0]));
        let n = n.try_normalize(1e-18).unwrap_or_else(Vector3::z);
        for v in vertices {
            self.indices.push(self.positions.len() as u32);
            self.positions.push(to_f32(&v));
            self.normals.push(to_f32(&n));
            self.colors.push(color.map(|c| c as f32));
        }
    }

    /// Appends a sphere of `radius` at `center` (indexed, smooth normals), in one colour.
    pub fn push_sphere(&mut self, center: &Vector3<f64>, radius: f64, color: [f64; 3]) {
        const RINGS: usize = 8;
        const SEGMENTS: usize = 12;
        let first = self.positions.len() as u32;
        for ring in 0..=RINGS {
            let polar = std::f64::consts::PI * ring as f64 / RINGS as f64;
            for segment in 0..=SEGMENTS {
                let azimuth = std::f64::consts::TAU * segment as f64 / SEGMENTS as f64;
                let n = Vector3::new(
                    polar.sin() * azimuth.cos(),
                    polar.sin() * azimuth.sin(),
                    polar.cos(),
                );
                self.positions.push(to_f32(&(center + n * radius)));
                self.normals.push(to_f32(&n));
                self.colors.push(color.map(|c| c as f32));
            }
        }
        let row = SEGMENTS as u32 + 1;
        for ring in 0..RINGS as u32 {
            for segment in 0..SEGMENTS as u32 {
                let a = first + ring * row + segment;
                let b = a + row;
                self.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
            }
        }
    }

    /// Whether nothing would be drawn.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }
}

/// A point as f32 (glTF stores single precision).
pub fn to_f32(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// How a material is blended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Blend {
    /// Opaque.
    Opaque,
    /// See-through with this opacity (0–1).
    Translucent(f32),
}

/// Builds one GLB: add materials, meshes, nodes and animation tracks, then [`GlbBuilder::finish`].
#[derive(Default)]
pub struct GlbBuilder {
    root: json::Root,
    blob: Vec<u8>,
    samplers: Vec<Sampler>,
    channels: Vec<Channel>,
    times: Option<Index<json::Accessor>>,
}

impl GlbBuilder {
    /// An empty document saying who made it.
    pub fn new(generator: &str) -> Self {
        let mut b = Self::default();
        b.root.asset.generator = Some(generator.to_string());
        b
    }

    /// Adds a material: a base colour (multiplied by vertex colours), rough and non-metallic.
    pub fn material(&mut self, name: &str, rgb: [f32; 3], blend: Blend) -> Index<json::Material> {
        let (alpha, mode) = match blend {
            Blend::Opaque => (1.0, AlphaMode::Opaque),
            Blend::Translucent(a) => (a, AlphaMode::Blend),
        };
        self.root.push(json::Material {
            name: Some(name.to_string()),
            alpha_mode: Checked::Valid(mode),
            double_sided: true,
            pbr_metallic_roughness: PbrMetallicRoughness {
                base_color_factor: PbrBaseColorFactor([rgb[0], rgb[1], rgb[2], alpha]),
                metallic_factor: StrengthFactor(0.0),
                roughness_factor: StrengthFactor(0.85),
                ..Default::default()
            },
            ..Default::default()
        })
    }

    /// Adds a mesh of one primitive per `(data, material, mode)` part; empty parts are left out.
    pub fn mesh(
        &mut self,
        name: &str,
        parts: &[(&MeshData, Index<json::Material>, Mode)],
    ) -> Option<Index<json::Mesh>> {
        let mut primitives = Vec::new();
        for (data, material, mode) in parts {
            if data.is_empty() {
                continue;
            }
            primitives.push(self.primitive(data, *material, *mode));
        }
        (!primitives.is_empty()).then(|| {
            self.root.push(json::Mesh {
                name: Some(name.to_string()),
                primitives,
                extensions: None,
                extras: Default::default(),
                weights: None,
            })
        })
    }

    fn primitive(
        &mut self,
        data: &MeshData,
        material: Index<json::Material>,
        mode: Mode,
    ) -> Primitive {
        let mut attributes = BTreeMap::new();
        let positions = self.vec3_accessor(&data.positions, true, Some(BufferTarget::ArrayBuffer));
        attributes.insert(Checked::Valid(Semantic::Positions), positions);
        if !data.normals.is_empty() {
            let normals = self.vec3_accessor(&data.normals, false, Some(BufferTarget::ArrayBuffer));
            attributes.insert(Checked::Valid(Semantic::Normals), normals);
        }
        if !data.colors.is_empty() {
            let colors = self.vec3_accessor(&data.colors, false, Some(BufferTarget::ArrayBuffer));
            attributes.insert(Checked::Valid(Semantic::Colors(0)), colors);
        }
        let bytes: Vec<u8> = data.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(BufferTarget::ElementArrayBuffer));
        let indices = self.accessor(
            view,
            data.indices.len(),
            ComponentType::U32,
            Type::Scalar,
            None,
        );
        Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Checked::Valid(mode),
            targets: None,
        }
    }

    /// Adds a node under the document's scene or under `parent`.
    pub fn node(
        &mut self,
        node: json::Node,
        parent: Option<Index<json::Node>>,
    ) -> Index<json::Node> {
        let index = self.root.push(node);
        match parent {
            Some(p) => self.root.nodes[p.value()]
                .children
                .get_or_insert_with(Vec::new)
                .push(index),
            None => {
                if self.root.scenes.is_empty() {
                    self.root.scenes.push(json::Scene {
                        extensions: None,
                        extras: Default::default(),
                        name: Some("mpao".to_string()),
                        nodes: Vec::new(),
                    });
                    self.root.scene = Some(Index::new(0));
                }
                self.root.scenes[0].nodes.push(index);
            }
        }
        index
    }

    /// Sets the keyframe times (s) every animation track shares.
    pub fn keyframe_times(&mut self, times: &[f32]) {
        let bytes: Vec<u8> = times.iter().flat_map(|t| t.to_le_bytes()).collect();
        let view = self.view(&bytes, None);
        let (lo, hi) = (times.first().copied(), times.last().copied());
        let bounds = lo.zip(hi).map(|(lo, hi)| (vec![lo], vec![hi]));
        self.times =
            Some(self.accessor(view, times.len(), ComponentType::F32, Type::Scalar, bounds));
    }

    /// Animates `node` through `translations` and `rotations` (one per keyframe time).
    pub fn track(
        &mut self,
        node: Index<json::Node>,
        translations: &[Vector3<f64>],
        rotations: &[Quaternion<f64>],
    ) -> Result<(), ViewError> {
        let Some(times) = self.times else {
            return Err(ViewError::Internal("keyframe times are set before tracks"));
        };
        let n = self.root.accessors[times.value()].count.0 as usize;
        if translations.len() != n || rotations.len() != n {
            return Err(ViewError::Internal("one pose per keyframe"));
        }
        let t: Vec<[f32; 3]> = translations.iter().map(to_f32).collect();
        let translation = self.vec3_accessor(&t, false, None);
        let r = continuous_quaternions(rotations);
        let bytes: Vec<u8> = r.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, None);
        let rotation = self.accessor(view, n, ComponentType::F32, Type::Vec4, None);
        for (output, path) in [
            (translation, Property::Translation),
            (rotation, Property::Rotation),
        ] {
            self.samplers.push(Sampler {
                extensions: None,
                extras: Default::default(),
                input: times,
                interpolation: Checked::Valid(Interpolation::Linear),
                output,
            });
            self.channels.push(Channel {
                sampler: Index::new(self.samplers.len() as u32 - 1),
                target: Target {
                    extensions: None,
                    extras: Default::default(),
                    node,
                    path: Checked::Valid(path),
                },
                extensions: None,
                extras: Default::default(),
            });
        }
        Ok(())
    }

    /// The GLB bytes: the JSON chunk and the binary chunk holding every buffer view.
    pub fn finish(mut self, animation_name: &str) -> Result<Vec<u8>, ViewError> {
        if !self.channels.is_empty() {
            self.root.push(json::Animation {
                extensions: None,
                extras: Default::default(),
                channels: std::mem::take(&mut self.channels),
                name: Some(animation_name.to_string()),
                samplers: std::mem::take(&mut self.samplers),
            });
        }
        while !self.blob.len().is_multiple_of(4) {
            self.blob.push(0);
        }
        self.root.push(json::Buffer {
            byte_length: USize64::from(self.blob.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        let text = json::serialize::to_vec(&self.root)
            .map_err(|e| ViewError::Internal(if e.is_io() { "json i/o" } else { "json" }))?;
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                length: 0,
            },
            json: Cow::Owned(text),
            bin: Some(Cow::Owned(self.blob)),
        };
        glb.to_vec().map_err(|_| ViewError::Internal("glb packing"))
    }

    fn view(&mut self, bytes: &[u8], target: Option<BufferTarget>) -> Index<View> {
        while !self.blob.len().is_multiple_of(4) {
            self.blob.push(0);
        }
        let offset = self.blob.len();
        self.blob.extend_from_slice(bytes);
        self.root.push(View {
            buffer: Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: Default::default(),
        })
    }

    fn vec3_accessor(
        &mut self,
        values: &[[f32; 3]],
        bounds: bool,
        target: Option<BufferTarget>,
    ) -> Index<json::Accessor> {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let view = self.view(&bytes, target);
        let bounds = bounds.then(|| {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for v in values {
                for k in 0..3 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            (lo.to_vec(), hi.to_vec())
        });
        self.accessor(view, values.len(), ComponentType::F32, Type::Vec3, bounds)
    }

    fn accessor(
        &mut self,
        view: Index<View>,
        count: usize,
        component: ComponentType,
        kind: Type,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
    ) -> Index<json::Accessor> {
        let (min, max) = match bounds {
            Some((lo, hi)) => (Some(json::Value::from(lo)), Some(json::Value::from(hi))),
            None => (None, None),
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Checked::Valid(GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(kind),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }
}

/// Rotations as glTF quaternions `[x, y, z, w]`, each on the same side as the one before, so
/// linear interpolation between keyframes turns the short way.
fn continuous_quaternions(rotations: &[Quaternion<f64>]) -> Vec<[f32; 4]> {
    let mut previous: Option<nalgebra::Quaternion<f64>> = None;
    rotations
        .iter()
        .map(|q| {
            let mut c = *q.quaternion();
            if let Some(p) = previous {
                if p.dot(&c) < 0.0 {
                    c = -c;
                }
            }
            previous = Some(c);
            [c.i as f32, c.j as f32, c.k as f32, c.w as f32]
        })
        .collect()
}

/// A node holding `mesh` with no transform of its own.
pub fn mesh_node(name: &str, mesh: Option<Index<json::Mesh>>) -> json::Node {
    json::Node {
        name: Some(name.to_string()),
        mesh,
        ..Default::default()
    }
}

/// The glTF rotation turning the scene's z-up frame into glTF's y-up one (−90° about x).
pub fn z_up_to_y_up() -> UnitQuaternion {
    let h = std::f32::consts::FRAC_1_SQRT_2;
    UnitQuaternion([-h, 0.0, 0.0, h])
}

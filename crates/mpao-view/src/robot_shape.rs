//! What the robot looks like in a 3D view: the Panda's simplified visual meshes, or any robot's
//! collision spheres.

use mpao_check::SphereModel;
use mpao_robot::SerialChain;
use nalgebra::Vector3;

use crate::glb::MeshData;
use crate::ViewError;

/// The Panda's visual meshes, one node per link in the link's frame, simplified from
/// franka_description's (Apache-2.0) by `tools/make_panda_visual.py`.
pub const PANDA_VISUAL_GLB: &[u8] = include_bytes!("../assets/panda_visual.glb");

/// The colour of the robot's shell, as in the renders (`mpao_render::materials::Material::Robot`).
pub const ROBOT_COLOR: [f32; 3] = [0.93, 0.55, 0.15];
/// The colour of its joint rings and grey parts.
pub const ROBOT_DARK_COLOR: [f32; 3] = [0.18, 0.18, 0.2];

/// The shape of one chain frame.
#[derive(Clone, Debug)]
pub struct LinkShape {
    /// Index into [`SerialChain::frames`] of the frame the geometry is expressed in.
    pub frame: usize,
    /// The link's name.
    pub name: String,
    /// Surfaces drawn in [`ROBOT_COLOR`].
    pub shell: MeshData,
    /// Surfaces drawn in [`ROBOT_DARK_COLOR`].
    pub dark: MeshData,
}

/// The robot's drawable links.
#[derive(Clone, Debug)]
pub struct RobotShape {
    /// One entry per drawn frame.
    pub links: Vec<LinkShape>,
}

impl RobotShape {
    /// The Panda's visual meshes bound to `chain` (which must hold the Panda's link frames).
    pub fn panda(chain: &SerialChain) -> Result<Self, ViewError> {
        let gltf = gltf::Gltf::from_slice(PANDA_VISUAL_GLB)
            .map_err(|e| ViewError::Asset(format!("panda_visual.glb: {e}")))?;
        let blob = gltf.blob.as_deref().unwrap_or(&[]);
        let mut links = Vec::new();
        for node in gltf.document.nodes() {
            let (Some(name), Some(mesh)) = (node.name(), node.mesh()) else {
                continue;
            };
            let Some(frame) = chain.frame_index(name) else {
                return Err(ViewError::Asset(format!(
                    "panda_visual.glb: link {name} is not in the chain {}–{}",
                    chain.base_link, chain.tip_link
                )));
            };
            let mut shape = LinkShape {
                frame,
                name: name.to_string(),
                shell: MeshData::default(),
                dark: MeshData::default(),
            };
            for primitive in mesh.primitives() {
                let reader = primitive.reader(|b| (b.index() == 0).then_some(blob));
                let positions: Vec<[f32; 3]> = reader
                    .read_positions()
                    .ok_or_else(|| {
                        ViewError::Asset(format!("panda_visual.glb: {name} has no positions"))
                    })?
                    .collect();
                let indices: Vec<u32> = reader
                    .read_indices()
                    .ok_or_else(|| {
                        ViewError::Asset(format!("panda_visual.glb: {name} has no indices"))
                    })?
                    .into_u32()
                    .collect();
                let target = if primitive.material().name() == Some("dark") {
                    &mut shape.dark
                } else {
                    &mut shape.shell
                };
                append_smooth(target, &positions, &indices);
            }
            links.push(shape);
        }
        Ok(Self { links })
    }

    /// How `robot` is drawn: the built-in Panda with its meshes, another robot as its collision
    /// spheres.
    pub fn of_robot(robot: &mpao_check::Robot) -> Result<Self, ViewError> {
        if robot.is_builtin_panda() {
            Self::panda(&robot.chain)
        } else {
            Ok(Self::spheres(&robot.chain, &robot.spheres))
        }
    }

    /// Any robot drawn as its collision spheres (each link's spheres in its frame).
    pub fn spheres(chain: &SerialChain, model: &SphereModel) -> Self {
        let links = model
            .links
            .iter()
            .map(|link| {
                let mut shell = MeshData::default();
                for (c, r) in link.centers.iter().zip(&link.radii) {
                    shell.push_sphere(c, *r, [1.0; 3]);
                }
                LinkShape {
                    frame: link.frame,
                    name: chain.frames()[link.frame].name.clone(),
                    shell,
                    dark: MeshData::default(),
                }
            })
            .collect();
        Self { links }
    }
}

/// Appends an indexed mesh with area-weighted vertex normals.
fn append_smooth(out: &mut MeshData, positions: &[[f32; 3]], indices: &[u32]) {
    let first = out.positions.len() as u32;
    let mut normals = vec![Vector3::<f64>::zeros(); positions.len()];
    let point = |i: u32| {
        let p = positions[i as usize];
        Vector3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))
    };
    for t in indices.chunks_exact(3) {
        if t.iter().any(|&i| i as usize >= positions.len()) {
            continue;
        }
        let n = (point(t[1]) - point(t[0])).cross(&(point(t[2]) - point(t[0])));
        if n.norm_squared() < 1e-24 {
            continue; // degenerate: the decimation leaves a few
        }
        for &i in t {
            normals[i as usize] += n;
        }
        out.indices.extend(t.iter().map(|i| first + i));
    }
    out.positions.extend_from_slice(positions);
    out.normals.extend(normals.iter().map(|n| {
        let n = n.try_normalize(1e-18).unwrap_or_else(Vector3::z);
        [n.x as f32, n.y as f32, n.z as f32]
    }));
}

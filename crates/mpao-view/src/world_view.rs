//! `mpao world show --glb`: a whole scene as glTF — every static box (walls translucent), every
//! object closed with its front coloured by articulation type as in the PNG overview, hinge
//! axes (yellow), handles (red) and the opening direction from each handle (black).

use gltf::json::mesh::Mode;
use mpao_render::overview::type_color;
use mpao_render::rgbd::part_triangles;
use mpao_world::Scene;

use crate::glb::{mesh_node, to_f32, z_up_to_y_up, Blend, GlbBuilder, MeshData};
use crate::scene_mesh::{linear, static_meshes};
use crate::ViewError;

/// Length of the opening-direction mark (m), as in the overview.
const APPROACH_MARK: f64 = 0.12;
/// Radius of the handle markers (m).
const HANDLE_RADIUS: f64 = 0.02;

/// The GLB of `scene`.
pub fn scene_glb(scene: &Scene) -> Result<Vec<u8>, ViewError> {
    let mut b = GlbBuilder::new("mpao world show");
    let surfaces = b.material("surfaces", [1.0; 3], Blend::Opaque);
    let walls = b.material("walls", [1.0; 3], Blend::Translucent(0.22));
    let axes = b.material("hinge axes", linear_rgb([230, 200, 0]), Blend::Opaque);
    let handles = b.material("handles", linear_rgb([220, 30, 30]), Blend::Opaque);
    let approach = b.material("opening direction", [0.01, 0.01, 0.01], Blend::Opaque);
    let root = b.node(
        gltf::json::Node {
            name: Some(format!("scene {} (z up)", scene.id)),
            rotation: Some(z_up_to_y_up()),
            ..Default::default()
        },
        None,
    );
    let statics = static_meshes(scene, |_| true);
    let mesh = b.mesh(
        "static",
        &[
            (&statics.solid, surfaces, Mode::Triangles),
            (&statics.walls, walls, Mode::Triangles),
        ],
    );
    b.node(mesh_node("static", mesh), Some(root));
    for o in &scene.objects {
        let mut front = MeshData::default();
        let color = linear_rgb(type_color(o.articulation)).map(f64::from);
        for t in part_triangles(o, 0.0, 0) {
            front.push_triangle(t.vertices, color);
        }
        let mut marks = MeshData::default();
        marks.push_sphere(&o.handle.position, HANDLE_RADIUS, [1.0; 3]);
        let mut axis = MeshData::default();
        if let Some(hinge) = o.hinge_axis() {
            let half = if o.articulation == mpao_world::ArticulationType::VerticalHinge {
                o.face.height
            } else {
                o.face.width
            } / 2.0;
            let d = hinge.direction.normalize() * half;
            axis.positions = vec![to_f32(&(hinge.point - d)), to_f32(&(hinge.point + d))];
            axis.indices = vec![0, 1];
        }
        let line = MeshData {
            positions: vec![
                to_f32(&o.handle.position),
                to_f32(&(o.handle.position + o.face.normal * APPROACH_MARK)),
            ],
            indices: vec![0, 1],
            ..Default::default()
        };
        let mesh = b.mesh(
            &o.id,
            &[
                (&front, surfaces, Mode::Triangles),
                (&marks, handles, Mode::Triangles),
                (&axis, axes, Mode::Lines),
                (&line, approach, Mode::Lines),
            ],
        );
        b.node(mesh_node(&o.id, mesh), Some(root));
    }
    b.finish("none")
}

/// An sRGB byte colour as glTF's linear RGB.
fn linear_rgb(c: [u8; 3]) -> [f32; 3] {
    linear(c.map(|v| f64::from(v) / 255.0)).map(|v| v as f32)
}

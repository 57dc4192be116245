//! A scene's boxes and moving parts as coloured meshes, with the renders' materials.

use mpao_render::materials::{albedo, Material, Palette};
use mpao_render::rgbd::{box_triangles, part_triangles, Triangle};
use mpao_world::{ArticulatedObject, ElementKind, Scene, StaticElement};
use nalgebra::Vector3;

use crate::glb::MeshData;

/// Static geometry split by how it is drawn.
#[derive(Clone, Debug, Default)]
pub struct StaticMeshes {
    /// Everything but the walls, opaque.
    pub solid: MeshData,
    /// The walls, drawn translucent so they never hide the robot.
    pub walls: MeshData,
}

/// The display colour (linear RGB, as glTF wants) of an sRGB-encoded colour in 0–1.
pub fn linear(srgb: [f64; 3]) -> [f64; 3] {
    srgb.map(|c| {
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    })
}

/// Appends triangles coloured by their material's albedo at their centroid, as the renderer
/// textures them.
pub fn push_triangles(out: &mut MeshData, triangles: &[Triangle], palette: &Palette) {
    for t in triangles {
        let [a, b, c] = t.vertices;
        let normal = (b - a)
            .cross(&(c - a))
            .try_normalize(1e-18)
            .unwrap_or_else(Vector3::z);
        let centroid = (a + b + c) / 3.0;
        out.push_triangle(
            t.vertices,
            linear(albedo(palette, t.material, &centroid, &normal)),
        );
    }
}

/// The static elements that `keep` accepts, walls apart from the rest.
pub fn static_meshes(scene: &Scene, keep: impl Fn(&StaticElement) -> bool) -> StaticMeshes {
    let palette = Palette::for_scene(&scene.id);
    let mut out = StaticMeshes::default();
    for (i, e) in scene.static_elements.iter().enumerate() {
        if !keep(e) {
            continue;
        }
        let material = Material::of_element(e);
        let triangles = box_triangles(&e.shape, 1 + i as u16, material);
        let target = if e.kind == ElementKind::Wall {
            &mut out.walls
        } else {
            &mut out.solid
        };
        if material == Material::Clutter {
            // Clutter's colour varies with position: one colour per box, from its centre.
            let color = linear(albedo(&palette, material, &e.shape.center, &Vector3::z()));
            for t in &triangles {
                target.push_triangle(t.vertices, color);
            }
        } else {
            push_triangles(target, &triangles, &palette);
        }
    }
    out
}

/// An object's moving part and handle, closed, in the scene frame.
pub fn part_mesh(scene: &Scene, object: &ArticulatedObject) -> MeshData {
    let mut out = MeshData::default();
    let palette = Palette::for_scene(&scene.id);
    push_triangles(&mut out, &part_triangles(object, 0.0, 0), &palette);
    out
}

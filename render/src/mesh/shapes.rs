//! Built-in shapes for gift objects, each about one unit in size around the origin so an
//! object's `size` scales it directly: a box, a ball, a billboard quad and the cartoon
//! "10 t" weight (a trapezoid block with a handle; its front face carries the label).

use glam::{Vec2, Vec3};

use super::{MeshData, Vertex};

/// A unit cube (−0.5..0.5 on every axis); every face maps the whole texture.
pub fn unit_box() -> MeshData {
    let mut mesh = MeshData::default();
    push_box(&mut mesh, Vec3::ZERO, Vec3::splat(0.5), FaceUv::Full);
    mesh
}

/// A ball of diameter 1.
pub fn unit_ball() -> MeshData {
    const RINGS: u32 = 16;
    const SEGMENTS: u32 = 32;
    let mut mesh = MeshData::default();
    for ring in 0..=RINGS {
        let v = ring as f32 / RINGS as f32;
        let theta = v * std::f32::consts::PI;
        for segment in 0..=SEGMENTS {
            let u = segment as f32 / SEGMENTS as f32;
            let phi = u * std::f32::consts::TAU;
            let normal = Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            let mut vertex = Vertex::rigid((normal * 0.5).to_array(), normal.to_array(), [u, v]);
            vertex.tangent = [phi.cos(), 0.0, -phi.sin(), 1.0];
            mesh.vertices.push(vertex);
        }
    }
    let row = SEGMENTS + 1;
    for ring in 0..RINGS {
        for segment in 0..SEGMENTS {
            let a = ring * row + segment;
            let b = a + row;
            // The pole rings collapse to a point: skip their degenerate halves.
            if ring + 1 < RINGS {
                mesh.indices.extend_from_slice(&[a + 1, b, b + 1]);
            }
            if ring > 0 {
                mesh.indices.extend_from_slice(&[a, b, a + 1]);
            }
        }
    }
    mesh
}

/// A 1×1 quad in the XY plane facing +Z (a billboard: the renderer turns it to the camera).
pub fn unit_quad() -> MeshData {
    let mut mesh = MeshData::default();
    push_quad(
        &mut mesh,
        [
            Vec3::new(-0.5, -0.5, 0.0),
            Vec3::new(0.5, -0.5, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(-0.5, 0.5, 0.0),
        ],
        FaceUv::Full,
    );
    mesh
}

/// The cartoon "10 t" weight in a unit bounding box: a trapezoid block (bottom 1.0 wide,
/// top 0.7, 0.7 high, 0.6 deep) with a handle on top. Its front (+Z) face maps the whole
/// label texture; every other face samples the texture's plain border at [`PLAIN_UV`].
pub fn ten_ton_weight() -> MeshData {
    let mut mesh = MeshData::default();
    let (bottom, top) = (-0.5, 0.2);
    let (wb, wt, d) = (0.5, 0.35, 0.3);
    let c = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    // Front and back.
    push_quad(
        &mut mesh,
        [
            c(-wb, bottom, d),
            c(wb, bottom, d),
            c(wt, top, d),
            c(-wt, top, d),
        ],
        FaceUv::Label,
    );
    push_quad(
        &mut mesh,
        [
            c(wb, bottom, -d),
            c(-wb, bottom, -d),
            c(-wt, top, -d),
            c(wt, top, -d),
        ],
        FaceUv::Plain,
    );
    // Slanted sides.
    push_quad(
        &mut mesh,
        [
            c(wb, bottom, d),
            c(wb, bottom, -d),
            c(wt, top, -d),
            c(wt, top, d),
        ],
        FaceUv::Plain,
    );
    push_quad(
        &mut mesh,
        [
            c(-wb, bottom, -d),
            c(-wb, bottom, d),
            c(-wt, top, d),
            c(-wt, top, -d),
        ],
        FaceUv::Plain,
    );
    // Top and bottom.
    push_quad(
        &mut mesh,
        [
            c(-wt, top, d),
            c(wt, top, d),
            c(wt, top, -d),
            c(-wt, top, -d),
        ],
        FaceUv::Plain,
    );
    push_quad(
        &mut mesh,
        [
            c(-wb, bottom, -d),
            c(wb, bottom, -d),
            c(wb, bottom, d),
            c(-wb, bottom, d),
        ],
        FaceUv::Plain,
    );
    // Handle: two posts and a bar.
    let post = Vec3::new(0.05, 0.12, 0.05);
    push_box(
        &mut mesh,
        Vec3::new(-0.18, top + post.y, 0.0),
        post,
        FaceUv::Plain,
    );
    push_box(
        &mut mesh,
        Vec3::new(0.18, top + post.y, 0.0),
        post,
        FaceUv::Plain,
    );
    push_box(
        &mut mesh,
        Vec3::new(0.0, 0.45, 0.0),
        Vec3::new(0.23, 0.05, 0.05),
        FaceUv::Plain,
    );
    mesh
}

/// A UV on the label texture's plain (unlettered) border.
pub const PLAIN_UV: [f32; 2] = [0.02, 0.02];

#[derive(Clone, Copy)]
enum FaceUv {
    /// The whole texture, upright.
    Full,
    /// The whole texture, for a trapezoid face (u along the bottom edge).
    Label,
    /// One plain texel.
    Plain,
}

/// A box centred at `centre` with half extents `half`.
fn push_box(mesh: &mut MeshData, centre: Vec3, half: Vec3, uv: FaceUv) {
    let p = |x: f32, y: f32, z: f32| centre + half * Vec3::new(x, y, z);
    let faces = [
        [
            p(-1., -1., 1.),
            p(1., -1., 1.),
            p(1., 1., 1.),
            p(-1., 1., 1.),
        ],
        [
            p(1., -1., -1.),
            p(-1., -1., -1.),
            p(-1., 1., -1.),
            p(1., 1., -1.),
        ],
        [
            p(1., -1., 1.),
            p(1., -1., -1.),
            p(1., 1., -1.),
            p(1., 1., 1.),
        ],
        [
            p(-1., -1., -1.),
            p(-1., -1., 1.),
            p(-1., 1., 1.),
            p(-1., 1., -1.),
        ],
        [
            p(-1., 1., 1.),
            p(1., 1., 1.),
            p(1., 1., -1.),
            p(-1., 1., -1.),
        ],
        [
            p(-1., -1., -1.),
            p(1., -1., -1.),
            p(1., -1., 1.),
            p(-1., -1., 1.),
        ],
    ];
    for face in faces {
        push_quad(mesh, face, uv);
    }
}

/// A planar quad with corners counter-clockwise seen from outside: bottom-left,
/// bottom-right, top-right, top-left.
fn push_quad(mesh: &mut MeshData, corners: [Vec3; 4], uv: FaceUv) {
    let normal = (corners[1] - corners[0])
        .cross(corners[3] - corners[0])
        .normalize_or(Vec3::Y);
    let tangent = (corners[1] - corners[0]).normalize_or(Vec3::X);
    let uvs: [Vec2; 4] = match uv {
        FaceUv::Full | FaceUv::Label => [
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ],
        FaceUv::Plain => [Vec2::from(PLAIN_UV); 4],
    };
    let base = mesh.vertices.len() as u32;
    for (corner, uv) in corners.iter().zip(uvs) {
        let mut v = Vertex::rigid(corner.to_array(), normal.to_array(), uv.to_array());
        v.tangent = [tangent.x, tangent.y, tangent.z, 1.0];
        mesh.vertices.push(v);
    }
    mesh.indices
        .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_winding_outward(mesh: &MeshData) {
        // Every triangle's geometric normal agrees with its vertex normals (so back-face
        // culling keeps the outside).
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] =
                [tri[0], tri[1], tri[2]].map(|i| Vec3::from(mesh.vertices[i as usize].position));
            let geometric = (b - a).cross(c - a);
            if geometric.length() < 1e-9 {
                continue;
            }
            let n = Vec3::from(mesh.vertices[tri[0] as usize].normal);
            assert!(geometric.dot(n) > 0.0, "inward triangle {tri:?}");
        }
    }

    #[test]
    fn shapes_are_unit_sized_and_wound_outward() {
        for mesh in [unit_box(), unit_ball(), unit_quad(), ten_ton_weight()] {
            assert_eq!(mesh.indices.len() % 3, 0);
            assert!(
                mesh.indices
                    .iter()
                    .all(|&i| (i as usize) < mesh.vertices.len())
            );
            for v in &mesh.vertices {
                assert!(Vec3::from(v.position).abs().max_element() <= 0.5 + 1e-6);
            }
            check_winding_outward(&mesh);
        }
    }
}

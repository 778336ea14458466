//! How one vertex is laid out in a vertex buffer: the one place that says which attributes each
//! kind of draw reads, at which shader locations (`docs/shader-interface.md`), in which order.
//! Meshes interleave their data by it, the pipelines describe their vertex input by it, the
//! Gouraud compute pass gets its strides from it, and students' vertex shaders are checked
//! against it.

/// One vertex attribute: a `vec3` of f32 at a shader location, as the shaders name it (a `vec4`
/// for [`CLIP_POSITION`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Attribute {
    pub location: u32,
    /// The name of the vertex shader's input (`in_position`, …).
    pub name: &'static str,
    /// Its floats: 3, or 4 for a clip-space position.
    pub components: usize,
}

/// Where an attribute of a [`VertexLayout`] lies in the vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AttributeOffset {
    pub location: u32,
    /// Its byte offset in the vertex.
    pub offset: u32,
    /// Its floats: 3, or 4 for a clip-space position.
    pub components: u32,
}

pub const POSITION: Attribute = Attribute {
    location: 0,
    name: "in_position",
    components: 3,
};
pub const NORMAL: Attribute = Attribute {
    location: 1,
    name: "in_normal",
    components: 3,
};
pub const SHADE: Attribute = Attribute {
    location: 2,
    name: "in_shade",
    components: 3,
};
pub const BACK_SHADE: Attribute = Attribute {
    location: 3,
    name: "in_back_shade",
    components: 3,
};
/// The flat pipeline's face normal takes the normal's location.
pub const FACE_NORMAL: Attribute = Attribute {
    location: 1,
    name: "in_face_normal",
    components: 3,
};
pub const CENTROID: Attribute = Attribute {
    location: 4,
    name: "in_centroid",
    components: 3,
};
pub const OUTLINE_NORMAL: Attribute = Attribute {
    location: 5,
    name: "in_outline_normal",
    components: 3,
};
/// A vertex already in clip space (a `vec4`): the outline's hull, pushed in a compute pass.
pub const CLIP_POSITION: Attribute = Attribute {
    location: 0,
    name: "in_clip_position",
    components: 4,
};

/// The vertex layouts of vkshade's draws: `vec3` attributes (one `vec4`), one after the other.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VertexLayout {
    /// Position only (the unlit raster floor).
    Position,
    /// Position and normal (Gouraud, Phong and toon shading; the Gouraud compute pass's input).
    PositionNormal,
    /// Position, the triangle's face normal and centroid (flat shading: every triangle has its
    /// own three vertices).
    Flat,
    /// Position and the vertex shade (vertex colours lit on the CPU, Gouraud lit in a compute
    /// pass).
    Shaded,
    /// Position, the front and the back shade (the same, two-sided).
    ShadedTwoSided,
    /// Position and the normal smoothed over welded vertices (the outline's inverted hull).
    Outline,
    /// The outline's hull pushed in a compute pass: its clip-space position (a `vec4`).
    ClipPosition,
}

impl VertexLayout {
    /// The attributes, in their order in the vertex.
    pub const fn attributes(self) -> &'static [Attribute] {
        match self {
            VertexLayout::Position => &[POSITION],
            VertexLayout::PositionNormal => &[POSITION, NORMAL],
            VertexLayout::Flat => &[POSITION, FACE_NORMAL, CENTROID],
            VertexLayout::Shaded => &[POSITION, SHADE],
            VertexLayout::ShadedTwoSided => &[POSITION, SHADE, BACK_SHADE],
            VertexLayout::Outline => &[POSITION, OUTLINE_NORMAL],
            VertexLayout::ClipPosition => &[CLIP_POSITION],
        }
    }

    /// The floats of one vertex.
    pub const fn floats(self) -> usize {
        let attributes = self.attributes();
        let mut floats = 0;
        let mut i = 0;
        while i < attributes.len() {
            floats += attributes[i].components;
            i += 1;
        }
        floats
    }

    /// The bytes of one vertex.
    pub const fn stride(self) -> u32 {
        4 * self.floats() as u32
    }

    /// Each attribute's location, byte offset in the vertex and components.
    pub fn offsets(self) -> Vec<AttributeOffset> {
        let mut offset = 0;
        self.attributes()
            .iter()
            .map(|a| {
                let at = AttributeOffset {
                    location: a.location,
                    offset,
                    components: a.components as u32,
                };
                offset += 4 * a.components as u32;
                at
            })
            .collect()
    }

    /// The shaded layout that carries front (and, `two_sided`, back) shades.
    pub const fn shaded(two_sided: bool) -> VertexLayout {
        if two_sided {
            VertexLayout::ShadedTwoSided
        } else {
            VertexLayout::Shaded
        }
    }
}

/// Interleaves per-vertex `vec3` columns into one vertex buffer of `layout` (the columns in the
/// layout's order, each as long as the first).
pub fn interleave(layout: VertexLayout, columns: &[&[[f32; 3]]]) -> Vec<f32> {
    assert_eq!(
        columns.len(),
        layout.attributes().len(),
        "one column per attribute of {layout:?}"
    );
    let count = columns.first().map_or(0, |c| c.len());
    let mut out = Vec::with_capacity(count * layout.floats());
    for i in 0..count {
        for column in columns {
            out.extend_from_slice(&column[i]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strides_offsets_and_interleaving_agree() {
        assert_eq!(VertexLayout::PositionNormal.stride(), 24);
        assert_eq!(VertexLayout::Flat.floats(), 9);
        assert_eq!(
            VertexLayout::Flat
                .offsets()
                .iter()
                .map(|a| (a.location, a.offset, a.components))
                .collect::<Vec<_>>(),
            vec![(0, 0, 3), (1, 12, 3), (4, 24, 3)]
        );
        assert_eq!(VertexLayout::ClipPosition.stride(), 16);
        let positions = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let normals = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]];
        let data = interleave(VertexLayout::PositionNormal, &[&positions, &normals]);
        assert_eq!(
            data,
            vec![1.0, 2.0, 3.0, 0.0, 0.0, 1.0, 4.0, 5.0, 6.0, 0.0, 1.0, 0.0]
        );
        assert_eq!(data.len(), 2 * VertexLayout::PositionNormal.floats());
    }
}

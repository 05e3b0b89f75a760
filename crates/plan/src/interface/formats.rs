//! wgpu's vertex formats as the shader sees them: scalar kind, component count, byte size.

/// The scalar a shader input of this format must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    /// `f32` (also what normalised and half formats arrive as).
    Float,
    /// `u32`.
    Uint,
    /// `i32`.
    Sint,
}

impl Scalar {
    /// As WGSL spells it.
    pub fn wgsl(self) -> &'static str {
        match self {
            Scalar::Float => "f32",
            Scalar::Uint => "u32",
            Scalar::Sint => "i32",
        }
    }
}

/// `(scalar, components, bytes)` of a `VertexFormat` variant; `None` for names not known here.
pub fn format(name: &str) -> Option<(Scalar, u32, u64)> {
    let (base, n) = match name.split_once('x') {
        Some((b, n)) => (b, n.parse().ok()?),
        None => (name, 1),
    };
    let (scalar, bits) = match base {
        "Float32" => (Scalar::Float, 32),
        "Float16" => (Scalar::Float, 16),
        "Float64" => (Scalar::Float, 64),
        "Uint32" => (Scalar::Uint, 32),
        "Uint16" => (Scalar::Uint, 16),
        "Uint8" => (Scalar::Uint, 8),
        "Sint32" => (Scalar::Sint, 32),
        "Sint16" => (Scalar::Sint, 16),
        "Sint8" => (Scalar::Sint, 8),
        "Unorm8" | "Snorm8" => (Scalar::Float, 8),
        "Unorm16" | "Snorm16" => (Scalar::Float, 16),
        _ => return None,
    };
    Some((scalar, n, (bits / 8) * n as u64))
}

/// The format the course would use for a WGSL input of this scalar and size.
pub fn suggest(scalar: Scalar, components: u32) -> String {
    let base = match scalar {
        Scalar::Float => "Float32",
        Scalar::Uint => "Uint32",
        Scalar::Sint => "Sint32",
    };
    if components == 1 {
        base.to_string()
    } else {
        format!("{base}x{components}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_have_their_sizes() {
        assert_eq!(format("Float32x3"), Some((Scalar::Float, 3, 12)));
        assert_eq!(format("Unorm8x4"), Some((Scalar::Float, 4, 4)));
        assert_eq!(format("Uint32"), Some((Scalar::Uint, 1, 4)));
        assert_eq!(format("Nonsense"), None);
        assert_eq!(suggest(Scalar::Float, 2), "Float32x2");
    }
}

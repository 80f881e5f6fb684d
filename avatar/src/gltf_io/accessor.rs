//! Reading accessor data with every offset, length and index checked.
//!
//! The `gltf` crate's reader trusts a validated document (and panics on an empty accessor or
//! a short stride in debug builds); the loader parses without validation, so it reads the
//! bytes itself.

use gltf::json::{
    self, Root,
    accessor::{ComponentType, Type},
    validation::Checked,
};

use super::LoadError;

/// The binary data of every buffer, in `buffers` order.
pub(crate) struct BufferData(pub Vec<Vec<u8>>);

/// Decoded accessor values, flattened: `count * components` numbers.
pub(crate) struct Values<T> {
    pub components: usize,
    pub data: Vec<T>,
}

impl<T: Copy + Default> Values<T> {
    /// Number of elements.
    pub fn count(&self) -> usize {
        self.data.len().checked_div(self.components).unwrap_or(0)
    }

    /// The values as fixed-size arrays (`N` must equal the component count).
    pub fn arrays<const N: usize>(&self) -> Vec<[T; N]> {
        self.data
            .chunks_exact(N)
            .map(|c| {
                let mut out = [T::default(); N];
                out.copy_from_slice(c);
                out
            })
            .collect()
    }
}

fn accessor_error(index: usize, reason: impl Into<String>) -> LoadError {
    LoadError::Accessor {
        index,
        reason: reason.into(),
    }
}

fn component_count(ty: Type) -> usize {
    match ty {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

fn component_size(ct: ComponentType) -> usize {
    match ct {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

/// A checked byte window: `count` elements of `elem_size` bytes, `stride` apart.
struct Window<'a> {
    bytes: &'a [u8],
    stride: usize,
}

fn view_window<'a>(
    root: &Root,
    buffers: &'a BufferData,
    view_index: usize,
    byte_offset: usize,
    count: usize,
    elem_size: usize,
    accessor: usize,
) -> Result<Window<'a>, LoadError> {
    let view = root.buffer_views.get(view_index).ok_or_else(|| {
        accessor_error(
            accessor,
            format!(
                "buffer view {view_index} does not exist (the file has {})",
                root.buffer_views.len()
            ),
        )
    })?;
    let buffer_index = view.buffer.value();
    let buffer = buffers
        .0
        .get(buffer_index)
        .ok_or_else(|| LoadError::BufferView {
            index: view_index,
            reason: format!("buffer {buffer_index} does not exist"),
        })?;
    let view_start = view.byte_offset.map_or(0, |o| o.0) as usize;
    let view_len = view.byte_length.0 as usize;
    let view_bytes = view_start
        .checked_add(view_len)
        .and_then(|end| buffer.get(view_start..end))
        .ok_or_else(|| LoadError::BufferView {
            index: view_index,
            reason: format!(
                "bytes {view_start}..+{view_len} lie outside buffer {buffer_index} ({} bytes)",
                buffer.len()
            ),
        })?;
    let stride = match view.byte_stride {
        Some(json::buffer::Stride(s)) if s < elem_size => {
            return Err(accessor_error(
                accessor,
                format!("byte stride {s} is smaller than its {elem_size}-byte elements"),
            ));
        }
        Some(json::buffer::Stride(s)) => s,
        None => elem_size,
    };
    if count == 0 {
        return Ok(Window { bytes: &[], stride });
    }
    let needed = stride
        .checked_mul(count - 1)
        .and_then(|n| n.checked_add(elem_size))
        .and_then(|n| n.checked_add(byte_offset));
    match needed {
        Some(end) if end <= view_bytes.len() => Ok(Window {
            bytes: &view_bytes[byte_offset..end],
            stride,
        }),
        _ => Err(accessor_error(
            accessor,
            format!(
                "{count} elements of {elem_size} bytes (stride {stride}, offset {byte_offset}) do not fit in buffer view {view_index} ({} bytes)",
                view_bytes.len()
            ),
        )),
    }
}

fn read_component(bytes: &[u8], ct: ComponentType, normalized: bool) -> f32 {
    match ct {
        ComponentType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        ComponentType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
        ComponentType::U8 if normalized => f32::from(bytes[0]) / 255.0,
        ComponentType::U8 => f32::from(bytes[0]),
        ComponentType::I8 if normalized => (f32::from(bytes[0] as i8) / 127.0).max(-1.0),
        ComponentType::I8 => f32::from(bytes[0] as i8),
        ComponentType::U16 if normalized => {
            f32::from(u16::from_le_bytes([bytes[0], bytes[1]])) / 65535.0
        }
        ComponentType::U16 => f32::from(u16::from_le_bytes([bytes[0], bytes[1]])),
        ComponentType::I16 if normalized => {
            (f32::from(i16::from_le_bytes([bytes[0], bytes[1]])) / 32767.0).max(-1.0)
        }
        ComponentType::I16 => f32::from(i16::from_le_bytes([bytes[0], bytes[1]])),
    }
}

fn read_index(bytes: &[u8], ct: ComponentType) -> u32 {
    match ct {
        ComponentType::U8 | ComponentType::I8 => u32::from(bytes[0]),
        ComponentType::U16 | ComponentType::I16 => {
            u32::from(u16::from_le_bytes([bytes[0], bytes[1]]))
        }
        ComponentType::U32 | ComponentType::F32 => {
            u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]])
        }
    }
}

fn decode<T: Copy + Default>(
    window: &Window<'_>,
    count: usize,
    components: usize,
    size: usize,
    out: &mut Vec<T>,
    read: impl Fn(&[u8]) -> T,
) {
    for i in 0..count {
        let elem = &window.bytes[i * window.stride..];
        for c in 0..components {
            out.push(read(&elem[c * size..]));
        }
    }
}

/// Reads an accessor as numbers, `f32` for floats and normalized integers, or the integer
/// value converted when `integer` is set (`JOINTS_0`, indices).
fn read_generic<T: Copy + Default>(
    root: &Root,
    buffers: &BufferData,
    index: usize,
    allowed: &[Type],
    read: impl Fn(&[u8], ComponentType, bool) -> T + Copy,
) -> Result<Values<T>, LoadError> {
    let accessor = root.accessors.get(index).ok_or_else(|| {
        accessor_error(
            index,
            format!("does not exist (the file has {})", root.accessors.len()),
        )
    })?;
    let (Checked::Valid(ty), Checked::Valid(ct)) = (accessor.type_, accessor.component_type) else {
        return Err(accessor_error(index, "unknown type or component type"));
    };
    let ct = ct.0;
    if !allowed.contains(&ty) {
        return Err(accessor_error(
            index,
            format!("has type {ty:?}, expected one of {allowed:?}"),
        ));
    }
    let components = component_count(ty);
    let size = component_size(ct);
    let elem_size = components * size;
    let count = accessor.count.0 as usize;
    let byte_offset = accessor.byte_offset.map_or(0, |o| o.0) as usize;
    if !byte_offset.is_multiple_of(size) {
        return Err(accessor_error(
            index,
            format!("byte offset {byte_offset} is not aligned to {size}"),
        ));
    }
    let normalized = accessor.normalized;
    let reader = |bytes: &[u8]| read(bytes, ct, normalized);
    let mut data: Vec<T> = Vec::new();
    match accessor.buffer_view {
        Some(view) => {
            let window = view_window(
                root,
                buffers,
                view.value(),
                byte_offset,
                count,
                elem_size,
                index,
            )?;
            data.reserve_exact(count * components);
            decode(&window, count, components, size, &mut data, reader);
        }
        None => {
            // No view: all zeros, possibly patched by sparse values. Bound the allocation by
            // what sparse data could justify, so a huge `count` cannot exhaust memory.
            if accessor.sparse.is_none() {
                return Err(accessor_error(
                    index,
                    "has neither a buffer view nor sparse data",
                ));
            }
            let total = count
                .checked_mul(components)
                .filter(|&n| n <= 1 << 24)
                .ok_or_else(|| accessor_error(index, format!("count {count} is too large")))?;
            data.resize(total, T::default());
        }
    }
    if let Some(sparse) = &accessor.sparse {
        let sparse_count = sparse.count.0 as usize;
        let Checked::Valid(index_type) = sparse.indices.component_type else {
            return Err(accessor_error(
                index,
                "sparse indices have an unknown component type",
            ));
        };
        let index_ct = index_type.0;
        let index_size = component_size(index_ct);
        let indices_window = view_window(
            root,
            buffers,
            sparse.indices.buffer_view.value(),
            sparse.indices.byte_offset.0 as usize,
            sparse_count,
            index_size,
            index,
        )?;
        let values_window = view_window(
            root,
            buffers,
            sparse.values.buffer_view.value(),
            sparse.values.byte_offset.0 as usize,
            sparse_count,
            elem_size,
            index,
        )?;
        for i in 0..sparse_count {
            let target =
                read_index(&indices_window.bytes[i * indices_window.stride..], index_ct) as usize;
            if target >= count {
                return Err(accessor_error(
                    index,
                    format!("sparse index {target} is out of range (count {count})"),
                ));
            }
            let elem = &values_window.bytes[i * values_window.stride..];
            for c in 0..components {
                data[target * components + c] = reader(&elem[c * size..]);
            }
        }
    }
    Ok(Values { components, data })
}

/// Reads float (or normalized integer) data of one of the allowed types.
pub(crate) fn read_f32(
    root: &Root,
    buffers: &BufferData,
    index: usize,
    allowed: &[Type],
) -> Result<Values<f32>, LoadError> {
    let values = read_generic(root, buffers, index, allowed, read_component)?;
    if let Some(bad) = values.data.iter().position(|v| !v.is_finite()) {
        return Err(accessor_error(
            index,
            format!(
                "element {} is not a finite number",
                bad / values.components.max(1)
            ),
        ));
    }
    Ok(values)
}

/// Reads unsigned integer data (indices, joint indices) of one of the allowed types.
pub(crate) fn read_u32(
    root: &Root,
    buffers: &BufferData,
    index: usize,
    allowed: &[Type],
) -> Result<Values<u32>, LoadError> {
    read_generic(root, buffers, index, allowed, |bytes, ct, _| match ct {
        ComponentType::F32 => {
            let v = f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
            if v.is_finite() && v >= 0.0 {
                v as u32
            } else {
                u32::MAX
            }
        }
        ComponentType::I8 => (bytes[0] as i8).max(0) as u32,
        ComponentType::I16 => i16::from_le_bytes([bytes[0], bytes[1]]).max(0) as u32,
        other => read_index(bytes, other),
    })
}

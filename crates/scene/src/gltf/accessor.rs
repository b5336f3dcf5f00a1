//! Reading glTF accessors as floats, with KHR_mesh_quantization's integer and normalized
//! component types dequantized as the glTF 2.0 spec defines, and sparse accessors applied.

use gltf::accessor::{DataType, Dimensions};
use modnav_core::InputError;
use std::path::Path;

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

fn dims(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 | Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// One component as f32: normalized integers map to [−1, 1] / [0, 1] (glTF §3.11), others are cast.
fn component(bytes: &[u8], t: DataType, normalized: bool) -> f32 {
    match t {
        DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
        DataType::U16 => {
            let v = u16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U8 => {
            let v = bytes[0] as f32;
            if normalized {
                v / 255.0
            } else {
                v
            }
        }
        DataType::I8 => {
            let v = bytes[0] as i8 as f32;
            if normalized {
                (v / 127.0).max(-1.0)
            } else {
                v
            }
        }
    }
}

fn view_bytes<'a>(
    view: &gltf::buffer::View<'_>,
    buffers: &'a [Vec<u8>],
    file: &Path,
    field: &str,
) -> Result<&'a [u8], InputError> {
    let data = &buffers[view.buffer().index()];
    let (start, len) = (view.offset(), view.length());
    data.get(start..start.saturating_add(len)).ok_or_else(|| {
        InputError::new(file, format!("bufferViews[{}]", view.index()), "a range inside its buffer").found(format!(
            "{start}..{} of {} bytes (for {field})",
            start.saturating_add(len),
            data.len()
        ))
    })
}

/// Reads `count × n` components of `accessor` as floats, where `n` is the accessor's width.
pub fn read_f32(
    accessor: &gltf::Accessor<'_>,
    buffers: &[Vec<u8>],
    file: &Path,
) -> Result<(Vec<f32>, usize), InputError> {
    let field = format!("accessors[{}]", accessor.index());
    let n = dims(accessor.dimensions());
    let t = accessor.data_type();
    let csize = component_size(t);
    let count = accessor.count();
    let mut out = vec![0f32; count.checked_mul(n).ok_or_else(|| InputError::new(file, &field, "a sane count"))?];
    if let Some(view) = accessor.view() {
        let bytes = view_bytes(&view, buffers, file, &field)?;
        let elem = n * csize;
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(InputError::new(file, &field, format!("a byteStride ≥ {elem}")).found(stride));
        }
        let off = accessor.offset();
        if count > 0 {
            let need = off + stride * (count - 1) + elem;
            if need > bytes.len() {
                return Err(InputError::new(file, &field, "data inside its bufferView")
                    .found(format!("{need} bytes needed, view holds {}", bytes.len())));
            }
        }
        for i in 0..count {
            let base = off + i * stride;
            for c in 0..n {
                let at = base + c * csize;
                out[i * n + c] = component(&bytes[at..at + csize], t, accessor.normalized());
            }
        }
    }
    if let Some(sparse) = accessor.sparse() {
        let k = sparse.count();
        let idx = sparse.indices();
        let ib = view_bytes(&idx.view(), buffers, file, &field)?;
        let it = match idx.index_type() {
            gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        let isz = component_size(it);
        let vals = sparse.values();
        let vb = view_bytes(&vals.view(), buffers, file, &field)?;
        for j in 0..k {
            let ia = idx.offset() + j * isz;
            let va = vals.offset() + j * n * csize;
            let (Some(ibytes), Some(vbytes)) = (ib.get(ia..ia + isz), vb.get(va..va + n * csize)) else {
                return Err(InputError::new(file, format!("{field}.sparse"), "indices and values inside their views"));
            };
            let target = component(ibytes, it, false) as usize;
            if target >= count {
                return Err(InputError::new(file, format!("{field}.sparse.indices"), format!("indices < {count}"))
                    .found(target));
            }
            for c in 0..n {
                out[target * n + c] = component(&vbytes[c * csize..(c + 1) * csize], t, accessor.normalized());
            }
        }
    }
    if let Some(v) = out.iter().find(|v| !v.is_finite()) {
        return Err(InputError::new(file, field, "finite values").found(v));
    }
    Ok((out, n))
}

/// Reads an index accessor (u8/u16/u32 scalars) as u32.
pub fn read_indices(accessor: &gltf::Accessor<'_>, buffers: &[Vec<u8>], file: &Path) -> Result<Vec<u32>, InputError> {
    let field = format!("accessors[{}]", accessor.index());
    if accessor.dimensions() != Dimensions::Scalar
        || !matches!(accessor.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
    {
        return Err(InputError::new(file, field, "indices as unsigned integer scalars"));
    }
    let (v, _) = read_f32(accessor, buffers, file)?;
    // u32 indices above 2^24 would lose precision through f32; read those exactly.
    if accessor.data_type() == DataType::U32 && accessor.sparse().is_none() {
        if let Some(view) = accessor.view() {
            let bytes = view_bytes(&view, buffers, file, &field)?;
            let stride = view.stride().unwrap_or(4);
            return Ok((0..accessor.count())
                .map(|i| {
                    let a = accessor.offset() + i * stride;
                    u32::from_le_bytes([bytes[a], bytes[a + 1], bytes[a + 2], bytes[a + 3]])
                })
                .collect());
        }
    }
    Ok(v.into_iter().map(|x| x as u32).collect())
}

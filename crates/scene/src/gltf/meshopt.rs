//! EXT_meshopt_compression: decodes compressed bufferViews into their fallback buffer, so that the
//! rest of the loader reads plain (possibly quantized) accessors.

use modnav_core::InputError;
use serde_json::Value;
use std::path::Path;

/// Decodes every bufferView that carries `EXT_meshopt_compression` into `buffers` (in place,
/// at the view's own `byteOffset` in its — usually fallback — buffer).
pub fn decode_views(root: &gltf::json::Root, buffers: &mut [Vec<u8>], file: &Path) -> Result<usize, InputError> {
    let mut decoded = 0;
    for (i, view) in root.buffer_views.iter().enumerate() {
        let Some(ext) = view.extensions.as_ref().and_then(|e| e.others.get("EXT_meshopt_compression")) else {
            continue;
        };
        let field = format!("bufferViews[{i}].extensions.EXT_meshopt_compression");
        let get = |k: &str| ext.get(k).and_then(Value::as_u64).map(|v| v as usize);
        let (Some(src_buf), Some(len), Some(stride), Some(count)) =
            (get("buffer"), get("byteLength"), get("byteStride"), get("count"))
        else {
            return Err(InputError::new(file, field, "buffer, byteLength, byteStride and count"));
        };
        let src_off = get("byteOffset").unwrap_or(0);
        let mode = ext.get("mode").and_then(Value::as_str).unwrap_or("");
        let filter = ext.get("filter").and_then(Value::as_str).unwrap_or("NONE");
        let src = buffers
            .get(src_buf)
            .and_then(|b| b.get(src_off..src_off.saturating_add(len)))
            .ok_or_else(|| InputError::new(file, format!("{field}.byteOffset"), "a range inside the source buffer"))?
            .to_vec();
        let size =
            count.checked_mul(stride).ok_or_else(|| InputError::new(file, format!("{field}.count"), "a sane count"))?;
        if size > 1 << 31 || stride == 0 {
            return Err(InputError::new(
                file,
                format!("{field}.count"),
                "a decoded size under 2 GiB and a non-zero stride",
            ));
        }
        let mut out = vec![0u8; size];
        // SAFETY: `out` holds exactly `count * stride` bytes; the decoder reads at most `src.len()`.
        let rc = unsafe {
            match mode {
                "ATTRIBUTES" => {
                    if stride % 4 != 0 || stride > 256 {
                        return Err(InputError::new(file, format!("{field}.byteStride"), "a multiple of 4 up to 256")
                            .found(stride));
                    }
                    ::meshopt::ffi::meshopt_decodeVertexBuffer(
                        out.as_mut_ptr().cast(),
                        count,
                        stride,
                        src.as_ptr(),
                        src.len(),
                    )
                }
                "TRIANGLES" | "INDICES" => {
                    if stride != 2 && stride != 4 {
                        return Err(
                            InputError::new(file, format!("{field}.byteStride"), "2 or 4 for indices").found(stride)
                        );
                    }
                    if mode == "TRIANGLES" {
                        if count % 3 != 0 {
                            return Err(InputError::new(file, format!("{field}.count"), "a multiple of 3").found(count));
                        }
                        ::meshopt::ffi::meshopt_decodeIndexBuffer(
                            out.as_mut_ptr().cast(),
                            count,
                            stride,
                            src.as_ptr(),
                            src.len(),
                        )
                    } else {
                        ::meshopt::ffi::meshopt_decodeIndexSequence(
                            out.as_mut_ptr().cast(),
                            count,
                            stride,
                            src.as_ptr(),
                            src.len(),
                        )
                    }
                }
                other => {
                    return Err(
                        InputError::new(file, format!("{field}.mode"), "ATTRIBUTES, TRIANGLES or INDICES").found(other)
                    )
                }
            }
        };
        if rc != 0 {
            return Err(
                InputError::new(file, field, "valid meshopt-compressed data").found(format!("decoder error {rc}"))
            );
        }
        // SAFETY: filters rewrite `count` elements of `stride` bytes in place; strides are checked first.
        unsafe {
            match filter {
                "NONE" => {}
                "OCTAHEDRAL" if stride == 4 || stride == 8 => {
                    ::meshopt::ffi::meshopt_decodeFilterOct(out.as_mut_ptr().cast(), count, stride)
                }
                "QUATERNION" if stride == 8 => {
                    ::meshopt::ffi::meshopt_decodeFilterQuat(out.as_mut_ptr().cast(), count, stride)
                }
                "EXPONENTIAL" if stride % 4 == 0 => {
                    ::meshopt::ffi::meshopt_decodeFilterExp(out.as_mut_ptr().cast(), count, stride)
                }
                "COLOR" if stride == 4 || stride == 8 => {
                    ::meshopt::ffi::meshopt_decodeFilterColor(out.as_mut_ptr().cast(), count, stride)
                }
                other => {
                    return Err(InputError::new(
                        file,
                        format!("{field}.filter"),
                        "NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL or COLOR with a matching stride",
                    )
                    .found(format!("{other} with stride {stride}")))
                }
            }
        }
        let dst = view.buffer.value();
        let off = view.byte_offset.map(|o| o.0 as usize).unwrap_or(0);
        let vlen = view.byte_length.0 as usize;
        let target = buffers
            .get_mut(dst)
            .and_then(|b| b.get_mut(off..off.saturating_add(vlen)))
            .ok_or_else(|| InputError::new(file, format!("bufferViews[{i}]"), "a range inside its fallback buffer"))?;
        let n = vlen.min(out.len());
        target[..n].copy_from_slice(&out[..n]);
        decoded += 1;
    }
    Ok(decoded)
}

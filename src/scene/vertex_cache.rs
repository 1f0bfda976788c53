//! Reordering a mesh for the post-transform vertex cache: Tipsify (Sander,
//! Nehab and Barczak, "Fast Triangle Reordering for Vertex Locality and
//! Reduced Overdraw", 2007), written from the paper's description, then
//! the vertices renumbered in the order the triangles first use them.
//!
//! llvmpipe shades a draw's vertices in segments of about a thousand
//! indices, each with its own small cache keyed by index value, so a
//! vertex is shaded again whenever its triangles lie far apart in the
//! index stream: the UV sphere's ring-by-ring order shades each of its
//! vertices about twice (docs/performance.md). The reorder changes the
//! order triangles are drawn in, and with it which of two triangles at
//! the same depth wins a pixel; it is a measurement (`bench
//! --vertex-cache`), not something a render does by itself.

use super::Mesh;

/// `mesh` with its triangles in Tipsify's order for a FIFO cache of
/// `cache` vertices and its vertices numbered by first use; the same
/// triangles (each keeps its own vertex order, so its winding and
/// provoking vertex), attributes moved with their vertices.
pub fn reordered(mesh: &Mesh, cache: usize) -> Mesh {
    let order = tipsify(&mesh.indices, mesh.positions.len(), cache);
    let mut new_index = vec![u32::MAX; mesh.positions.len()];
    let mut old_of_new: Vec<u32> = Vec::with_capacity(mesh.positions.len());
    let mut indices = Vec::with_capacity(mesh.indices.len());
    for &t in &order {
        for &v in &mesh.indices[3 * t as usize..3 * t as usize + 3] {
            if new_index[v as usize] == u32::MAX {
                new_index[v as usize] = old_of_new.len() as u32;
                old_of_new.push(v);
            }
            indices.push(new_index[v as usize]);
        }
    }
    // Vertices no triangle uses keep a place at the end.
    for (v, slot) in new_index.iter_mut().enumerate() {
        if *slot == u32::MAX {
            *slot = old_of_new.len() as u32;
            old_of_new.push(v as u32);
        }
    }
    fn gather<T: Copy>(values: &[T], order: &[u32]) -> Vec<T> {
        if values.is_empty() {
            return Vec::new();
        }
        order.iter().map(|&v| values[v as usize]).collect()
    }
    Mesh {
        positions: gather(&mesh.positions, &old_of_new),
        normals: gather(&mesh.normals, &old_of_new),
        indices,
        colours: gather(&mesh.colours, &old_of_new),
        texcoords: mesh.texcoords.clone().map(|set| gather(&set, &old_of_new)),
    }
}

/// The triangles of `indices` (three per triangle, below `vertices`) in
/// Tipsify's order: fans around one vertex at a time, the next fanning
/// vertex a neighbour still in the cache that will stay there, else the
/// most recent dead end, else the next vertex with triangles left.
pub fn tipsify(indices: &[u32], vertices: usize, cache: usize) -> Vec<u32> {
    let triangles = indices.len() / 3;
    // Each vertex's triangles, in one array (offsets by vertex).
    let mut live = vec![0u32; vertices];
    for &v in indices {
        live[v as usize] += 1;
    }
    let mut start = vec![0usize; vertices + 1];
    for v in 0..vertices {
        start[v + 1] = start[v] + live[v] as usize;
    }
    let mut fill = start.clone();
    let mut adjacent = vec![0u32; indices.len()];
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        for &v in tri {
            adjacent[fill[v as usize]] = t as u32;
            fill[v as usize] += 1;
        }
    }
    let cache = cache as u64;
    let mut stamp = vec![0u64; vertices];
    let mut time = cache + 1;
    let mut emitted = vec![false; triangles];
    let mut dead_ends: Vec<u32> = Vec::new();
    let mut order = Vec::with_capacity(triangles);
    let mut candidates: Vec<u32> = Vec::new();
    let mut cursor = 0usize;
    let mut fanning = (0..vertices).find(|&v| live[v] > 0);
    while let Some(f) = fanning {
        candidates.clear();
        for &t in &adjacent[start[f]..start[f + 1]] {
            if emitted[t as usize] {
                continue;
            }
            emitted[t as usize] = true;
            order.push(t);
            for &v in &indices[3 * t as usize..3 * t as usize + 3] {
                dead_ends.push(v);
                candidates.push(v);
                live[v as usize] -= 1;
                if time - stamp[v as usize] > cache {
                    stamp[v as usize] = time;
                    time += 1;
                }
            }
        }
        // The candidate that is in the cache now and will still be after
        // its remaining triangles are emitted, the oldest such first.
        let mut best: Option<(u64, u32)> = None;
        for &v in &candidates {
            let l = u64::from(live[v as usize]);
            if l == 0 {
                continue;
            }
            let age = time - stamp[v as usize];
            let priority = if age + 2 * l <= cache { age } else { 0 };
            if best.is_none_or(|(p, _)| priority > p) {
                best = Some((priority, v));
            }
        }
        fanning = match best {
            Some((_, v)) => Some(v as usize),
            None => loop {
                match dead_ends.pop() {
                    Some(d) if live[d as usize] > 0 => break Some(d as usize),
                    Some(_) => continue,
                    None => {
                        while cursor < vertices && live[cursor] == 0 {
                            cursor += 1;
                        }
                        break (cursor < vertices).then_some(cursor);
                    }
                }
            },
        };
    }
    order
}

/// Vertex shader runs a cache of `size` entries keyed by `index % size`,
/// cleared every `segment` indices, would make for `indices`: a model of
/// llvmpipe's (Mesa's draw module, `draw_pt_vsplit.c`: 256 entries,
/// segments of up to 1,024 indices, cut on whole triangles).
pub fn direct_mapped_misses(indices: &[u32], size: usize, segment: usize) -> usize {
    let per_segment = segment / 3 * 3;
    let mut slots = vec![u32::MAX; size];
    let mut misses = 0;
    for chunk in indices.chunks(per_segment.max(3)) {
        slots.fill(u32::MAX);
        for &v in chunk {
            let slot = &mut slots[v as usize % size];
            if *slot != v {
                *slot = v;
                misses += 1;
            }
        }
    }
    misses
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::MeshSpec;

    #[test]
    fn the_reorder_keeps_every_triangle_and_attribute() {
        // Rings longer than a segment, as on the million-triangle sphere.
        let mesh = MeshSpec::UvSphere {
            slices: 400,
            stacks: 11,
        }
        .build()
        .unwrap();
        let reordered = reordered(&mesh, 32);
        reordered.validate().unwrap();
        // Each triangle's corners, position and normal, in its own order.
        let corners = |m: &Mesh| {
            let corner = |v: u32| {
                let (p, n) = (m.positions[v as usize], m.normals[v as usize]);
                [p.x, p.y, p.z, n.x, n.y, n.z].map(f32::to_bits)
            };
            let mut all: Vec<[[u32; 6]; 3]> = m
                .indices
                .chunks_exact(3)
                .map(|t| [corner(t[0]), corner(t[1]), corner(t[2])])
                .collect();
            all.sort_unstable();
            all
        };
        assert_eq!(corners(&mesh), corners(&reordered));
        assert_eq!(reordered.texcoords[0].len(), mesh.texcoords[0].len());
        // Fewer vertex shader runs under llvmpipe's cache model.
        let before = direct_mapped_misses(&mesh.indices, 256, 1024);
        let after = direct_mapped_misses(&reordered.indices, 256, 1024);
        assert!(after * 10 < before * 8, "{before} -> {after}");
    }

    #[test]
    fn the_cache_model_counts_by_segment_and_slot() {
        // 0 and 256 share a slot; a new segment starts empty.
        assert_eq!(direct_mapped_misses(&[0, 1, 2, 0, 1, 2], 256, 1024), 3);
        assert_eq!(direct_mapped_misses(&[0, 256, 0], 256, 1024), 3);
        assert_eq!(direct_mapped_misses(&[0, 1, 2, 0, 1, 2], 256, 3), 6);
    }
}

//! The ray-query path's acceleration structures (`--accel rayquery`),
//! built on the device from the vertex buffer the shader reads: the plain
//! meshes' triangles in one bottom-level structure, whose vertices are
//! already placed (relative to the eye), under an identity instance; each
//! shared mesh in one of its own, in its own frame, under one instance per
//! object that places it. A primitive's index in a structure, plus where
//! the structure's run of `prims` starts, is its index in `prims`, where
//! the shader looks it up.

use wgpu::util::DeviceExt;

use super::device::Gpu;
use super::encode::Encoded;

/// What the driver offers for ray queries, for `vitrum info` and the
/// choice of path.
pub fn offered(adapter: &wgpu::Adapter) -> bool {
    adapter
        .features()
        .contains(wgpu::Features::EXPERIMENTAL_RAY_QUERY)
}

/// The structures a ray-query render binds, with the index buffer they
/// were built from (both kept alive with the render's buffers).
pub struct AccelStructures {
    pub tlas: wgpu::Tlas,
    /// One per run of [`Encoded::blas`], with its size and first index.
    blas: Vec<(wgpu::Blas, wgpu::BlasTriangleGeometrySizeDescriptor, u32)>,
    indices: wgpu::Buffer,
}

/// The custom index of the plain meshes' instance (an instance's is its
/// object record).
const PLAIN: u32 = 0xff_ffff;

impl AccelStructures {
    /// Creates the structures for `encoded`'s mesh triangles over
    /// `vertices` (which must carry `BLAS_INPUT`) and builds them.
    pub fn build(gpu: &Gpu, encoded: &Encoded, vertices: &wgpu::Buffer) -> Self {
        let device = &gpu.device;
        let index: Vec<u32> = encoded.prims.iter().flat_map(|p| [p.a, p.b, p.c]).collect();
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh triangle indices"),
            contents: bytemuck::cast_slice(&index),
            usage: wgpu::BufferUsages::BLAS_INPUT,
        });
        let blas = encoded
            .blas
            .iter()
            .map(|&[first, count]| {
                let size = wgpu::BlasTriangleGeometrySizeDescriptor {
                    vertex_format: wgpu::VertexFormat::Float32x3,
                    vertex_count: encoded.vertices.len() as u32,
                    index_format: Some(wgpu::IndexFormat::Uint32),
                    index_count: Some(3 * count),
                    // Opaque: the driver may skip any-hit work; the query
                    // forces every triangle to be reported all the same
                    // (ray_query.wgsl).
                    flags: wgpu::AccelerationStructureGeometryFlags::OPAQUE,
                };
                let b = device.create_blas(
                    &wgpu::CreateBlasDescriptor {
                        label: Some("mesh triangles"),
                        flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
                        update_mode: wgpu::AccelerationStructureUpdateMode::Build,
                    },
                    wgpu::BlasGeometrySizeDescriptors::Triangles {
                        descriptors: vec![size.clone()],
                    },
                );
                (b, size, 3 * first)
            })
            .collect();
        let tlas = device.create_tlas(&wgpu::CreateTlasDescriptor {
            label: Some("scene instances"),
            max_instances: encoded.placements.len().max(1) as u32,
            flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
            update_mode: wgpu::AccelerationStructureUpdateMode::Build,
        });
        let mut built = Self {
            tlas,
            blas,
            indices,
        };
        built.rebuild(gpu, encoded, vertices);
        built
    }

    /// Builds the structures again from `vertices` and `encoded`'s
    /// placements (a frame of an animation moved the eye they are
    /// relative to).
    pub fn rebuild(&mut self, gpu: &Gpu, encoded: &Encoded, vertices: &wgpu::Buffer) {
        for (k, p) in encoded.placements.iter().enumerate() {
            let custom = if p.object == super::layout::NONE {
                PLAIN
            } else {
                p.object
            };
            self.tlas[k] = Some(wgpu::TlasInstance::new(
                &self.blas[p.blas as usize].0,
                p.transform,
                custom,
                0xff,
            ));
        }
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("acceleration structure build"),
            });
        let entries: Vec<wgpu::BlasBuildEntry> = self
            .blas
            .iter()
            .map(|(blas, size, first)| wgpu::BlasBuildEntry {
                blas,
                geometry: wgpu::BlasGeometries::TriangleGeometries(vec![
                    wgpu::BlasTriangleGeometry {
                        size,
                        vertex_buffer: vertices,
                        first_vertex: 0,
                        // The vertices are vec4 (u in w).
                        vertex_stride: 16,
                        index_buffer: Some(&self.indices),
                        first_index: Some(*first),
                        transform_buffer: None,
                        transform_buffer_offset: None,
                    },
                ]),
            })
            .collect();
        encoder.build_acceleration_structures(entries.iter(), std::iter::once(&self.tlas));
        gpu.queue.submit([encoder.finish()]);
    }
}

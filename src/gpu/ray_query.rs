//! The ray-query path's acceleration structures (`--accel rayquery`): every
//! mesh triangle in one bottom-level structure built on the device from the
//! vertex buffer the shader reads, and a top-level structure of one
//! instance over it. The vertices are already placed (relative to the eye),
//! so the instance's transform is the identity; a primitive's index in the
//! structure is its index in `prims`, where the shader looks it up.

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
    blas: wgpu::Blas,
    indices: wgpu::Buffer,
    size: wgpu::BlasTriangleGeometrySizeDescriptor,
}

/// The identity as a TLAS instance's 3x4 row-major transform.
const IDENTITY: [f32; 12] = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];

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
        let size = wgpu::BlasTriangleGeometrySizeDescriptor {
            vertex_format: wgpu::VertexFormat::Float32x3,
            vertex_count: encoded.vertices.len() as u32,
            index_format: Some(wgpu::IndexFormat::Uint32),
            index_count: Some(index.len() as u32),
            // Opaque: the driver may skip any-hit work; the query forces
            // every triangle to be reported all the same (ray_query.wgsl).
            flags: wgpu::AccelerationStructureGeometryFlags::OPAQUE,
        };
        let blas = device.create_blas(
            &wgpu::CreateBlasDescriptor {
                label: Some("mesh triangles"),
                flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
                update_mode: wgpu::AccelerationStructureUpdateMode::Build,
            },
            wgpu::BlasGeometrySizeDescriptors::Triangles {
                descriptors: vec![size.clone()],
            },
        );
        let mut tlas = device.create_tlas(&wgpu::CreateTlasDescriptor {
            label: Some("scene instances"),
            max_instances: 1,
            flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
            update_mode: wgpu::AccelerationStructureUpdateMode::Build,
        });
        tlas[0] = Some(wgpu::TlasInstance::new(&blas, IDENTITY, 0, 0xff));
        let built = Self {
            tlas,
            blas,
            indices,
            size,
        };
        built.rebuild(gpu, vertices);
        built
    }

    /// Builds the structures again from `vertices` (a frame of an
    /// animation rewrote them).
    pub fn rebuild(&self, gpu: &Gpu, vertices: &wgpu::Buffer) {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("acceleration structure build"),
            });
        encoder.build_acceleration_structures(
            std::iter::once(&wgpu::BlasBuildEntry {
                blas: &self.blas,
                geometry: wgpu::BlasGeometries::TriangleGeometries(vec![
                    wgpu::BlasTriangleGeometry {
                        size: &self.size,
                        vertex_buffer: vertices,
                        first_vertex: 0,
                        // The vertices are vec4 (u in w).
                        vertex_stride: 16,
                        index_buffer: Some(&self.indices),
                        first_index: Some(0),
                        transform_buffer: None,
                        transform_buffer_offset: None,
                    },
                ]),
            }),
            std::iter::once(&self.tlas),
        );
        gpu.queue.submit([encoder.finish()]);
    }
}

//! Setting up a render on the GPU, in three steps: the `Plan` (tile, buffer
//! sizes and the device limits they need), the `Pipelines` (the scene's
//! composed shader, compiled) and the `Buffers` (the scene uploaded, the
//! tile's outputs and their readback copies, bound together).

use std::path::PathBuf;

use wgpu::util::DeviceExt;

use super::device::{Gpu, Needs};
use super::encode::Encoded;
use super::error::GpuError;
use super::layout::{self, Access, GpuParams, GpuPixel, GpuSample, Slot};
use super::lists::SceneLists;
use super::render::{GpuOptions, tile_defaults, trace_groups};
use super::shader::Variant;
use crate::Error;
use crate::scene::Scene;

/// A buffer holding `items`; a binding may not be empty, so an absent list
/// gets one unused element.
fn filled<T: bytemuck::Pod + Default>(
    device: &wgpu::Device,
    label: &str,
    items: &[T],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let one = [T::default()];
    let items = if items.is_empty() { &one[..] } else { items };
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(items),
        usage,
    })
}

/// A scene record buffer: storage, or a uniform copy for unrolled lists
/// (whose WGSL arrays have exactly the records' count, at least 1).
fn records<T: bytemuck::Pod + Default>(
    device: &wgpu::Device,
    label: &str,
    items: &[T],
    uniform: bool,
) -> wgpu::Buffer {
    // COPY_DST: a frame of an animation writes its camera-relative records.
    let usage = if uniform {
        wgpu::BufferUsages::UNIFORM
    } else {
        wgpu::BufferUsages::STORAGE
    } | wgpu::BufferUsages::COPY_DST;
    filled(device, label, items, usage)
}

fn tile_side(requested: u32, samples: u32, device_type: wgpu::DeviceType) -> u32 {
    let (default, budget) = tile_defaults(device_type);
    let by_budget = ((budget / (samples * samples)) as f64).sqrt() as u32;
    let requested = if requested == 0 { default } else { requested };
    requested.min(by_budget).max(1)
}

fn byte_len<T>(n: usize) -> u64 {
    (n.max(1) * size_of::<T>()) as u64
}

/// The scene's unrolled lists, unless the options ask for a fixed variant
/// or for the loops.
fn lists_for(encoded: &Encoded, options: &GpuOptions) -> Option<SceneLists> {
    if options.variant.is_none() && !options.loops && !encoded.bvh && !encoded.ray_query {
        SceneLists::new(encoded)
    } else {
        None
    }
}

/// The WGSL a render of `scene` with `options` compiles (what `vitrum
/// shader` prints, for bug reports).
pub fn scene_source(scene: &Scene, options: &GpuOptions) -> String {
    let encoded = super::encode::encode_with(scene, options.accel, &|_, _| {});
    let lists = lists_for(&encoded, options);
    let mut variant = options.variant.unwrap_or_else(|| Variant::for_scene(scene));
    variant.bvh = encoded.bvh;
    variant.ray_query = encoded.ray_query;
    variant.source_with(lists.as_ref())
}

/// What a render needs before a device is opened: its tile, its largest
/// buffers and the limits those ask of the adapter.
#[derive(Clone)]
pub struct Plan {
    pub tile: u32,
    pub sample_bytes: u64,
    /// The scene's unrolled lists, where it is small enough and the options
    /// allow them.
    pub lists: Option<SceneLists>,
    pub needs: Needs,
}

impl Plan {
    pub fn new(
        scene: &Scene,
        encoded: &Encoded,
        options: &GpuOptions,
        device_type: wgpu::DeviceType,
    ) -> Self {
        let samples = scene.render.samples;
        let tile = tile_side(options.tile, samples, device_type);
        let tile_samples = tile * tile * samples * samples;
        let sample_bytes = u64::from(tile_samples) * size_of::<GpuSample>() as u64;
        let records = "the scene records";
        let mesh = "the BVH and mesh buffers";
        let (largest, largest_name) = [
            (
                byte_len::<layout::GpuObject>(encoded.objects.len()),
                records,
            ),
            (
                byte_len::<layout::GpuMaterial>(encoded.materials.len()),
                records,
            ),
            (byte_len::<layout::GpuLight>(encoded.lights.len()), records),
            (
                byte_len::<layout::GpuTexture>(encoded.textures.len()),
                records,
            ),
            (byte_len::<u32>(encoded.texels.len()), "the texture texels"),
            (byte_len::<layout::GpuNode>(encoded.nodes.len()), mesh),
            (byte_len::<layout::GpuPrim>(encoded.prims.len()), mesh),
            (byte_len::<[f32; 4]>(encoded.vertices.len()), mesh),
            (byte_len::<[f32; 4]>(encoded.normals.len()), mesh),
            (sample_bytes, "the samples of a tile"),
        ]
        .into_iter()
        .max_by_key(|&(bytes, _)| bytes)
        .expect("non-empty list");
        let lists = lists_for(encoded, options);
        let uniform = lists.is_some();
        let needs = Needs {
            largest_buffer: largest,
            largest_name,
            workgroups: trace_groups(tile, tile, samples),
            workgroup_size: layout::WORKGROUP_SIZE,
            storage_buffers: Slot::ALL.iter().filter(|s| !s.uniform(uniform)).count() as u32,
            blas_primitives: encoded
                .blas
                .iter()
                .map(|&[_, count]| u64::from(count))
                .max()
                .unwrap_or(0),
            tlas_instances: encoded.placements.len() as u64,
        };
        Self {
            tile,
            sample_bytes,
            lists,
            needs,
        }
    }
}

/// The compiled entry points and the bind group layout they share.
pub struct Pipelines {
    /// The composed WGSL they were built from (the probe adds to it).
    pub source: String,
    pub bind_group_layout: wgpu::BindGroupLayout,
    pub trace: wgpu::ComputePipeline,
    pub resolve: wgpu::ComputePipeline,
    /// Adaptive antialiasing's second pass, made only for a scene that
    /// asks for it (a pipeline costs its own compile on lavapipe).
    pub trace_marked: Option<wgpu::ComputePipeline>,
}

/// Writes a shader that failed to compile where a bug report can take it.
fn compile_error(message: &str, source: &str) -> GpuError {
    let source_file =
        std::env::temp_dir().join(format!("vitrum-shader-{}.wgsl", std::process::id()));
    let source_file = match std::fs::write(&source_file, source) {
        Ok(()) => source_file,
        Err(_) => PathBuf::from("(could not be written)"),
    };
    GpuError::Compile {
        message: message.to_string(),
        source_file,
    }
}

impl Pipelines {
    /// Composes the variant's WGSL (with the scene's lists, if any) and
    /// builds both pipelines, or takes those built for the same WGSL by an
    /// earlier render on the device.
    pub fn compile(
        gpu: &Gpu,
        variant: &Variant,
        lists: Option<&SceneLists>,
        adaptive: bool,
    ) -> Result<std::sync::Arc<Self>, Error> {
        let source = variant.source_with(lists);
        let key = format!("{source}\n// adaptive pass: {adaptive}\n");
        gpu.compiled(&key, || {
            Self::build(
                gpu,
                source.clone(),
                lists.is_some(),
                adaptive,
                variant.ray_query,
            )
        })
    }

    fn build(
        gpu: &Gpu,
        source: String,
        uniform: bool,
        adaptive: bool,
        ray_query: bool,
    ) -> Result<Self, Error> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        // The checked module: wgpu's trusted one without its index clamps
        // and loop bounds measured 5 % faster on lavapipe, within the noise
        // (BENCHMARKS.md, "Ray queries and the compute walk"): not worth
        // giving up the guarantee.
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("trace.wgsl"),
            source: wgpu::ShaderSource::Wgsl(source.as_str().into()),
        });
        let mut layout_entries: Vec<wgpu::BindGroupLayoutEntry> = Slot::ALL
            .map(|slot| wgpu::BindGroupLayoutEntry {
                binding: slot.binding(),
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: match slot.access() {
                        _ if slot.uniform(uniform) => wgpu::BufferBindingType::Uniform,
                        Access::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                        Access::Read | Access::Record => {
                            wgpu::BufferBindingType::Storage { read_only: true }
                        }
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .into();
        if ray_query {
            layout_entries.push(wgpu::BindGroupLayoutEntry {
                binding: layout::ACCEL_BINDING,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::AccelerationStructure {
                    vertex_return: false,
                },
                count: None,
            });
        }
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("trace bind group layout"),
            entries: &layout_entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("trace pipeline layout"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let pipeline = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: gpu.cache.as_ref().map(|(c, _)| c),
            })
        };
        let trace = pipeline("trace_samples");
        let resolve = pipeline("resolve");
        let trace_marked = adaptive.then(|| pipeline("trace_marked"));
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(compile_error(&e.to_string(), &source).into());
        }
        Ok(Self {
            source,
            bind_group_layout,
            trace,
            resolve,
            trace_marked,
        })
    }
}

/// Tiles in flight: while the host waits for one tile's pixels and places
/// them, the device traces the next (BENCHMARKS.md, "The overheads").
pub const IN_FLIGHT: usize = 2;

/// What one tile in flight writes: its settings, samples and pixels, the
/// pixels' readback copy, and the bind group over them and the scene.
pub struct TileSlot {
    pub params: wgpu::Buffer,
    /// Separate from `pixels`, because MAP_READ can only be combined with
    /// COPY_DST.
    pub readback: wgpu::Buffer,
    pub pixels: wgpu::Buffer,
    /// Adaptive antialiasing's marked pixels for this slot's dispatch.
    pub marked: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
}

/// The buffers a render reads and writes, bound as group 0: the scene's,
/// shared, and one set of tile outputs per tile in flight.
pub struct Buffers {
    pub slots: Vec<TileSlot>,
    /// The scene buffers whose contents depend on the camera (positions
    /// are eye-relative), rewritten in place for each frame of an
    /// animation (`GpuRenderer::set_frame`).
    pub objects: wgpu::Buffer,
    pub lights: wgpu::Buffer,
    pub nodes: wgpu::Buffer,
    pub vertices: wgpu::Buffer,
    /// The meshes' acceleration structures (ray queries), built from
    /// `vertices` and rebuilt when a frame rewrites them.
    pub accel: Option<super::ray_query::AccelStructures>,
}

impl Buffers {
    /// Uploads the encoded scene and makes the tiles' output buffers.
    pub fn upload(
        gpu: &Gpu,
        encoded: &Encoded,
        plan: &Plan,
        bind_group_layout: &wgpu::BindGroupLayout,
    ) -> Self {
        let device = &gpu.device;
        let uniform = plan.lists.is_some();
        let storage = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        let objects = records(device, "objects", &encoded.objects, uniform);
        let materials = records(device, "materials", &encoded.materials, uniform);
        let lights = records(device, "lights", &encoded.lights, uniform);
        let textures = records(device, "textures", &encoded.textures, uniform);
        let texels = filled(device, "texels", &encoded.texels, U::STORAGE);
        let nodes = filled(device, "nodes", &encoded.nodes, U::STORAGE | U::COPY_DST);
        let prims = filled(device, "prims", &encoded.prims, U::STORAGE);
        // The driver's acceleration structure reads the vertices as built.
        let blas_input = if encoded.ray_query {
            U::BLAS_INPUT
        } else {
            U::empty()
        };
        let vertices = filled(
            device,
            "vertices",
            &encoded.vertices,
            U::STORAGE | U::COPY_DST | blas_input,
        );
        let accel = encoded
            .ray_query
            .then(|| super::ray_query::AccelStructures::build(gpu, encoded, &vertices));
        let normals = filled(device, "normals", &encoded.normals, U::STORAGE);
        let photons = filled(device, "photons", &encoded.photons, U::STORAGE);
        let cells = filled(device, "photon cells", &encoded.cells, U::STORAGE);
        let pixel_bytes = u64::from(plan.tile * plan.tile) * size_of::<GpuPixel>() as u64;
        let slots = (0..IN_FLIGHT)
            .map(|_| {
                let params = storage(
                    "params",
                    size_of::<GpuParams>() as u64,
                    U::STORAGE | U::COPY_DST,
                );
                let samples = storage("samples", plan.sample_bytes, U::STORAGE);
                let pixels = storage("pixels", pixel_bytes, U::STORAGE | U::COPY_SRC);
                let readback = storage("pixels readback", pixel_bytes, U::MAP_READ | U::COPY_DST);
                let marked = storage(
                    "marked pixels",
                    u64::from(plan.tile * plan.tile).max(1) * 4,
                    U::STORAGE | U::COPY_DST,
                );
                // In `Slot::ALL` order.
                let bound = [
                    &params, &objects, &materials, &lights, &textures, &texels, &samples, &pixels,
                    &nodes, &prims, &vertices, &normals, &marked, &photons, &cells,
                ];
                let mut entries: Vec<wgpu::BindGroupEntry> = Slot::ALL
                    .iter()
                    .zip(bound)
                    .map(|(slot, buffer)| wgpu::BindGroupEntry {
                        binding: slot.binding(),
                        resource: buffer.as_entire_binding(),
                    })
                    .collect();
                if let Some(a) = &accel {
                    entries.push(wgpu::BindGroupEntry {
                        binding: layout::ACCEL_BINDING,
                        resource: wgpu::BindingResource::AccelerationStructure(&a.tlas),
                    });
                }
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("trace bind group"),
                    layout: bind_group_layout,
                    entries: &entries,
                });
                TileSlot {
                    params,
                    readback,
                    pixels,
                    marked,
                    bind_group,
                }
            })
            .collect();
        Self {
            slots,
            objects,
            lights,
            nodes,
            vertices,
            accel,
        }
    }
}

//! Runs one WGSL expression of a scene's composed shader over a buffer of
//! rays: how the unit tests beside the CPU's primitives (src/cpu) run the
//! same literal rays through their WGSL twins.

use glam::DVec3;
use wgpu::util::DeviceExt;

use super::error::GpuError;
use super::render::GpuRenderer;
use crate::Error;

/// Storage bindings the probe adds (its rays and its results), in group 1.
pub(super) const PROBE_BINDINGS: u32 = 2;

/// A ray for [`GpuRenderer::probe`], in world coordinates.
#[derive(Clone, Copy, Debug)]
pub struct ProbeRay {
    pub origin: DVec3,
    pub dir: DVec3,
    pub t_max: f64,
}

/// The entry point appended to the scene's shader: `o`, `d` (relative to
/// the eye, as every GPU position) and `t_max` are in scope for `EXPR`.
const PROBE: &str = "
struct ProbeRay {
    o: vec4<f32>,
    d: vec4<f32>,
}
@group(1) @binding(0) var<storage, read> probe_rays: array<ProbeRay>;
@group(1) @binding(1) var<storage, read_write> probe_out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn probe(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_in;
    if id.x >= arrayLength(&probe_rays) {
        return;
    }
    let o = probe_rays[id.x].o.xyz;
    let d = probe_rays[id.x].d.xyz;
    let t_max = probe_rays[id.x].d.w;
    probe_out[id.x] = EXPR;
}
";

impl GpuRenderer {
    /// A pipeline for `entry` of `source` (the scene's shader and more)
    /// with group 0 the scene's bindings and group 1 one storage buffer per
    /// entry of `read_only`; the probe's and the photon pass's.
    pub(super) fn extra_pipeline(
        &self,
        label: &str,
        source: &str,
        entry: &str,
        read_only: &[bool],
    ) -> Result<(wgpu::ComputePipeline, wgpu::BindGroupLayout), Error> {
        let device = &self.gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let entries: Vec<wgpu::BindGroupLayoutEntry> = read_only
            .iter()
            .enumerate()
            .map(|(binding, &read_only)| wgpu::BindGroupLayoutEntry {
                binding: binding as u32,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &entries,
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(&self.pipelines.bind_group_layout), Some(&group_layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(&layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Reported(format!("the {label} failed to compile: {e}")).into());
        }
        Ok((pipeline, group_layout))
    }

    /// Evaluates `expr`, a WGSL expression of type `vec4<f32>` over the
    /// shader's functions (`disk_basic(0u, o, d, t_max)` padded to four
    /// components, say), once per ray; object indices are the GPU's order
    /// (sorted by kind). The renderer must come from
    /// [`GpuRenderer::for_probes`].
    pub fn probe(&self, expr: &str, rays: &[ProbeRay]) -> Result<Vec<[f32; 4]>, Error> {
        let device = &self.gpu.device;
        let source = format!("{}\n{}", self.pipelines.source, PROBE.replace("EXPR", expr));
        let (pipeline, probe_layout) =
            self.extra_pipeline("probe", &source, "probe", &[true, false])?;
        let packed: Vec<[f32; 8]> = rays
            .iter()
            .map(|r| {
                let o = (r.origin - self.eye).as_vec3();
                let d = r.dir.as_vec3();
                [o.x, o.y, o.z, 0.0, d.x, d.y, d.z, r.t_max as f32]
            })
            .collect();
        let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("probe rays"),
            contents: bytemuck::cast_slice(&packed),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let bytes = (rays.len().max(1) * 16) as u64;
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe results"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        // A separate buffer, because MAP_READ can only be combined with COPY_DST.
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe readback"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("probe bind group"),
            layout: &probe_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: input.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: output.as_entire_binding(),
                },
            ],
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("probe"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("probe"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &self.buffers.slots[0].bind_group, &[]);
            pass.set_bind_group(1, &group, &[]);
            pass.dispatch_workgroups((rays.len() as u32).div_ceil(64).max(1), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, bytes);
        self.gpu.queue.submit([encoder.finish()]);
        let raw = self.read(&readback, bytes)?;
        let values: &[[f32; 4]] = bytemuck::cast_slice(&raw);
        Ok(values[..rays.len()].to_vec())
    }
}
